"""Table 1: the command line's JSON, the paper protocol against the paper, the atomic writer."""
import json
import os
import subprocess
import sys

import pytest

import prr3
from prr3.analysis.table1 import Table1

MATRIX_KEYS = {"A_bar", "B", "K_bar"}
ENTRY_KEYS = {"paper", "paper_protocol", "exact"}


@pytest.fixture(scope="module")
def table1_json():
    res = subprocess.run([sys.executable, "-m", "prr3", "table1", "--json"], capture_output=True,
                         text=True, timeout=300, check=False)
    assert res.returncode == 0, res.stderr
    return json.loads(res.stdout)


def test_table1_json_shape(table1_json):
    assert set(table1_json) == {"1", "2"}
    for mode in ("1", "2"):
        assert set(table1_json[mode]) == MATRIX_KEYS
        for name in MATRIX_KEYS:
            entry = table1_json[mode][name]
            assert set(entry) == ENTRY_KEYS
            for key in ENTRY_KEYS:
                assert isinstance(entry[key], float)
                assert 0.0 <= entry[key] <= 1.0


def test_table1_paper_protocol_matches_paper(table1_json):
    for mode, row in prr3.PAPER_TABLE1.items():
        for name, paper in row.items():
            entry = table1_json[str(mode)][name]
            assert entry["paper"] == pytest.approx(paper)
            assert abs(entry["paper_protocol"] - paper) <= 0.01, (mode, name, entry)


def _small_table():
    rows = ((1, "A_bar", 0.354, 0.3567, 0.3847), (1, "B", 0.709, 0.7057, 0.7109),
            (2, "K_bar", None, 0.4577, 0.4598))
    return Table1(rows=rows, design=prr3.PAPER_DESIGN, protocol_step=10.0, protocol_n_theta=24,
                  exact_step=2.5, exact_n_theta=360)


def test_table1_write_is_atomic_and_complete(tmp_path):
    t = _small_table()
    out = tmp_path / "new" / "figures"
    paths = t.write(out)
    assert [p.name for p in paths] == ["table1.csv", "table1.md"]
    assert (out / "table1.csv").read_text(encoding="utf-8") == t.csv()
    assert (out / "table1.md").read_text(encoding="utf-8") == t.markdown()
    assert sorted(p.name for p in out.iterdir()) == ["table1.csv", "table1.md"]  # no temporary left
    # rewriting replaces the files and leaves nothing else behind
    (out / "table1.csv").write_text("stale", encoding="utf-8")
    t.write(out)
    assert (out / "table1.csv").read_text(encoding="utf-8") == t.csv()
    assert sorted(p.name for p in out.iterdir()) == ["table1.csv", "table1.md"]
    header = t.csv().splitlines()[0]
    assert header == "mode,matrix,paper,paper_protocol,exact"
    assert t.csv().splitlines()[3].startswith("2,K_bar,,")  # no paper value: empty field


def test_table1_write_failure_leaves_no_temporary(tmp_path, monkeypatch):
    t = _small_table()

    def boom(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(OSError):
        t.write(tmp_path)
    assert list(tmp_path.iterdir()) == []
