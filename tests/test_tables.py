"""prr3.tables: result tables as Markdown pipe tables."""
from __future__ import annotations

import pytest

from prr3.tables import markdown_table


def test_markdown_table_lays_out_the_cells_as_given():
    t = markdown_table([["1", "0.50"], ["10", "0.125"]], ["mode", "1/kappa"], align=("left", "right"))
    lines = t.splitlines()
    assert lines[0].startswith("| mode") and lines[1].startswith("|:-") and lines[1].endswith("-:|")
    assert len(lines) == 4 and len({len(ln) for ln in lines}) == 1  # one width: aligned columns
    assert "0.50" in lines[2] and "0.125" in lines[3]  # the caller's digits, not re-parsed numbers


def test_markdown_table_right_aligns_by_default_and_shows_non_strings():
    t = markdown_table([[1, None]], ["a", "b"])
    assert t.splitlines()[1] == "|----:|-----:|" and "None" in t


@pytest.mark.parametrize("rows, headers, align, match", [
    ([["1"]], ["a", "b"], None, "row 0 has 1 cells, the headers 2"),
    ([["1", "2"]], ["a", "b"], ("left",), "one alignment per column"),
])
def test_markdown_table_refuses_ragged_input(rows, headers, align, match):
    with pytest.raises(ValueError, match=match):
        markdown_table(rows, headers, align=align)
