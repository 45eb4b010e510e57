"""Every figure and table listed in README.md's figure table exists in figures/.

A row of the table names its files in backquotes, e.g.
``| Figure 6 ... | `figures/fig6_loci_A_bar.png` (`.pdf`) | `notebooks/05_loci.ipynb` |``;
a figure (``.png``) must exist as PNG and PDF, a table file (``.csv``, ``.md``) as itself.
"""
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
FIGURES = ROOT / "figures"
_ROW = re.compile(r"^\|.*\|\s*$")
_FILE = re.compile(r"`figures/([A-Za-z0-9_.\-]+)`")


def listed_files(readme_text: str) -> list:
    """File names (in figures/) named in the table rows of a README text, in order."""
    names = []
    for line in readme_text.splitlines():
        if _ROW.match(line.strip()):
            for name in _FILE.findall(line):
                if name not in names:
                    names.append(name)
    return names


def expected_files(names) -> list:
    """Each figure (.png) stands for its PNG and PDF; other files for themselves."""
    out = []
    for name in names:
        stem, _, ext = name.rpartition(".")
        out += [f"{stem}.png", f"{stem}.pdf"] if ext in ("png", "pdf") else [name]
    return sorted(set(out))


def test_listed_files_parses_table_rows():
    text = ("intro `figures/not_a_row.png`\n| fig | `figures/a.png` (`.pdf`) | nb |\n"
            "| table | `figures/t.csv`, `figures/t.md` | nb |\n")
    assert listed_files(text) == ["a.png", "t.csv", "t.md"]
    assert expected_files(listed_files(text)) == ["a.pdf", "a.png", "t.csv", "t.md"]


def test_readme_has_a_figure_table():
    names = listed_files((ROOT / "README.md").read_text(encoding="utf-8"))
    assert names, "README.md has no figure table (rows like | ... | `figures/NAME.png` ... |)"


@pytest.mark.parametrize("name", expected_files(listed_files((ROOT / "README.md").read_text(encoding="utf-8"))))
def test_listed_file_exists(name):
    path = FIGURES / name
    assert path.is_file(), f"{name} is listed in README.md but missing from figures/"
    assert path.stat().st_size > 0
