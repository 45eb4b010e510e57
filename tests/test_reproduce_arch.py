"""``python -m prr3 reproduce --arch 3-RRR``: the paper's chapters for another architecture.

The run of the six chapters (a few minutes of one core) starts in the background when the
session's collection ends (``tests/conftest.py``), so that it uses the second core while the
other tests run; :func:`test_the_3rrr_chapters_write_every_figure_and_table` waits for it.
"""
from __future__ import annotations

import io
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from prr3 import reproduce as rp

COARSE = ["-p", "step", "20", "-p", "exact_step", "20", "-p", "n_theta", "72", "-p", "aspect_step", "20",
          "-p", "scan_grid_steps", "20"]
BACKGROUND: dict = {}


def start_background_run() -> None:
    """Start the 3-RRR chapters at a coarse step in a new process (called by tests/conftest.py)."""
    out = Path(tempfile.mkdtemp(prefix="prr3-arch-"))
    log = open(out / "log.txt", "w+")
    proc = subprocess.Popen([sys.executable, "-m", "prr3", "reproduce", "--arch", "3-RRR", "--out", str(out / "run"),
                             *COARSE], stdout=log, stderr=subprocess.STDOUT, cwd=str(rp.ROOT), start_new_session=True,
                            env={**os.environ, "PYTHONHASHSEED": "0"})
    BACKGROUND.update(out=out, log=log, proc=proc)


def stop_background_run() -> None:
    proc = BACKGROUND.get("proc")
    if proc is not None and proc.poll() is None:
        proc.kill()
        proc.wait()
    if "log" in BACKGROUND:
        BACKGROUND["log"].close()
        import shutil
        shutil.rmtree(BACKGROUND["out"], ignore_errors=True)


def _chapter_files() -> set:
    """Figure and table files the README's table lists for notebooks 01-06 (the 3-PRR's names)."""
    names = set()
    for line in (rp.ROOT / "README.md").read_text().splitlines():
        if re.search(r"`notebooks/0[1-6]_", line):
            names |= set(re.findall(r"`figures/([\w.]+\.(?:png|csv|md))`", line))
    return names


def test_the_3rrr_chapters_write_every_figure_and_table():
    if "proc" not in BACKGROUND:
        start_background_run()  # this file run alone
    proc, out = BACKGROUND["proc"], BACKGROUND["out"]
    rc = proc.wait(timeout=1800)
    BACKGROUND["log"].seek(0)
    log = BACKGROUND["log"].read()
    assert rc == 0, log[-3000:]
    assert "reproduced 6 notebooks" in log
    expected = _chapter_files()
    assert len(expected) >= 15, expected
    written = {p.name for p in (out / "run" / "figures").iterdir()}
    assert expected <= written, sorted(expected - written)
    for nb in sorted((out / "run").glob("0[1-6]_*.ipynb")):
        cells = json.loads(nb.read_text())["cells"]
        text = "".join("".join(o.get("text", "")) + "".join(o.get("data", {}).get("text/plain", ""))
                       for c in cells if c["cell_type"] == "code" for o in c["outputs"])
        assert not any(o.get("output_type") == "error" for c in cells if c["cell_type"] == "code" for o in c["outputs"])
        assert "RRRDesign" in text or "3-RRR" in text, nb.name
    md = (out / "run" / "figures" / "table1.md").read_text()
    assert "design: 3-RRR, R = 200, r = 100, l1 = 150, l2 = 150" in md
    rows = [r for r in md.splitlines() if r.startswith("| 1 |") or r.startswith("| 2 |")]
    assert len(rows) == 6 and all(r.split("|")[3].strip() == "" for r in rows)  # six entries, no paper values


@pytest.mark.parametrize("args, match", [
    ({"arch": "3-RRR"}, r"--arch 3-RRR needs --out DIR"),
    ({"arch": "3-RRR", "out": "OUT", "parameters": [("l", "200")]}, r"parameter l is not a parameter of the 3-RRR"),
    ({"arch": "3-RPR", "out": "OUT", "only": ["07"]}, r"--only 07: --arch 3-RPR runs the paper's chapters only"),
    ({"arch": "3-XYZ", "out": "OUT"}, r"arch must be one of 3-PRR, 3-RPR, 3-RRR"),
    ({"arch": "3-RRR", "out": "OUT", "parameters": [("l1", "-5")]}, r"parameter l1"),
])
def test_bad_input_to_reproduce_arch_is_one_line(tmp_path, args, match):
    if args.get("out") == "OUT":
        args = dict(args, out=tmp_path / "o")
    with pytest.raises(ValueError, match=match) as e:
        rp.reproduce(log=io.StringIO(), **args)
    assert "\n" not in str(e.value)
    assert not (tmp_path / "o").exists()


def test_the_command_line_refuses_reproduce_arch_without_out():
    r = subprocess.run([sys.executable, "-m", "prr3", "reproduce", "--arch", "3-RPR"], capture_output=True, text=True,
                       cwd=str(rp.ROOT), timeout=300)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and "--out" in r.stderr


def test_a_paper_scan_without_the_10mm_grid_is_refused_before_any_notebook_runs(tmp_path):
    # notebook 06 compares the protocol scan with the paper protocol's 10 mm grid
    with pytest.raises(ValueError, match=r"scan_grid_steps must include 10"):
        rp.reproduce(out=tmp_path / "o", parameters=[("scan_grid_steps", "20")], log=io.StringIO())
    assert not (tmp_path / "o").exists()
