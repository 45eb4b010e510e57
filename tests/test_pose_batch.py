"""``pose --csv``: a batch of poses, one JSON line per row, each the single pose's answer."""
import io
import re
import json

import numpy as np
import pytest

from prr3 import checks
from prr3.cli import main


def _run(capsys, *args, stdin=None, monkeypatch=None):
    if stdin is not None:
        monkeypatch.setattr("sys.stdin", io.StringIO(stdin))
    rc = main(list(args))
    out, err = capsys.readouterr()
    return rc, out, err


@pytest.mark.parametrize("arch, extra", [("3-PRR", []), ("3-RRR", ["--l1", "160"]), ("3-RPR", [])])
def test_each_line_is_the_single_pose_answer(tmp_path, capsys, arch, extra):
    rng = np.random.default_rng(7)
    modes = (1,) if arch == "3-RPR" else (1, 2, 5, 8)
    rows = []
    for k in range(12):
        x, y = rng.uniform(-150, 150, 2)
        theta = "" if k % 3 == 0 else repr(float(rng.uniform(-7, 7)))  # outside (-pi, pi] too: reduced
        rows.append((repr(float(x)), repr(float(y)), theta, str(modes[k % len(modes)])))
    f = tmp_path / "poses.csv"
    f.write_text("mode,x,theta,y,comment\n" + "\n".join(f"{m},{x},{t},{y},row" for x, y, t, m in rows) + "\n")
    rc, out, err = _run(capsys, "pose", "--csv", str(f), "--arch", arch, *extra)
    assert rc == 0, err
    lines = out.splitlines()
    assert len(lines) == len(rows)
    assert any(not json.loads(s)["reachable"] for s in lines) and any(json.loads(s)["reachable"] for s in lines)
    for line, (x, y, t, m) in zip(lines, rows):
        single = ["pose", "--x", x, "--y", y, "--mode", m, "--arch", arch, "--json", *extra]
        rc, one, err = _run(capsys, *single, *(["--theta", t] if t else []))
        assert rc == 0, err
        assert json.loads(line) == json.loads(one)  # the same numbers, bit for bit


def test_standard_input_and_the_default_mode(capsys, monkeypatch):
    rc, out, err = _run(capsys, "pose", "--csv", "-", "--mode", "2", stdin="x,y,theta\n0,0,0.5\n10,20,\n",
                        monkeypatch=monkeypatch)
    assert rc == 0, err
    a, b = map(json.loads, out.splitlines())
    rc, one, _ = _run(capsys, "pose", "--x", "0", "--y", "0", "--theta", "0.5", "--mode", "2", "--json")
    assert a == json.loads(one)
    assert set(b) == {"arch", "reachable", "inverse_condition", "theta"}


def test_the_batch_is_computed_in_pieces(capsys, monkeypatch, tmp_path):
    from prr3.analysis import poses
    f = tmp_path / "p.csv"
    f.write_text("x,y,theta,mode\n" + "".join(f"{k},{-k},{0.1 * k if k % 2 else ''},{1 + k % 8}\n"
                                               for k in range(25)))
    rc, whole, _ = _run(capsys, "pose", "--csv", str(f))
    monkeypatch.setattr(poses, "CHUNK", 4)
    rc2, pieces, _ = _run(capsys, "pose", "--csv", str(f))
    assert rc == rc2 == 0 and whole == pieces and len(whole.splitlines()) == 25


@pytest.mark.parametrize("text, args, match", [
    ("x,y,mode\n1,2,9\n", [], r"<stdin>, pose 1: mode must be an integer working mode in 1\.\.8, got 9$"),
    ("x,y\n1,2\n3,4\n", [], r"<stdin>, pose 1: no mode; give the file a mode column or the command --mode"),
    ("x,y\n0,0\n2e7,0\n", ["--mode", "1"], r"<stdin>, pose 2: x must be a coordinate in mm, \|x\| <= 1e\+07"),
    ("x,theta\n1,2\n", ["--mode", "1"], r"<stdin>, line 1: the header must name the columns x, y; missing y"),
    ("", ["--mode", "1"], r"<stdin>: empty file; expected a header line x,y\[,theta\]\[,mode\]"),
    ("x,y,theta\n1,2,abc\n", ["--mode", "1"], r"<stdin>, line 2: theta must be a number, got 'abc'"),
    ("x,y,theta\n1,2,inf\n", ["--mode", "1"], r"<stdin>, line 2: theta must be finite"),
    ("x,y,mode\n1,2,2\n", ["--arch", "3-RPR"], r"<stdin>, pose 1: mode must be 1: the 3-RPR has one working mode"),
    ("x,y\n1,2\n", ["--mode", "1", "--x", "3"], r"--csv takes the poses from the file; --x cannot be given"),
])
def test_bad_input_is_one_line_before_any_output(capsys, monkeypatch, text, args, match):
    rc, out, err = _run(capsys, "pose", "--csv", "-", *args, stdin=text, monkeypatch=monkeypatch)
    assert rc == 2 and out == ""
    assert len(err.strip().splitlines()) == 1
    assert re.search(match, err.strip()), err


def test_a_bad_row_late_in_the_file_stops_the_batch_before_the_first_line(capsys, monkeypatch):
    text = "x,y,theta,mode\n" + "0,0,0,1\n" * 50 + "0,0,0,3.5\n"
    rc, out, err = _run(capsys, "pose", "--csv", "-", stdin=text, monkeypatch=monkeypatch)
    assert rc == 2 and out == "" and "pose 51: mode must be" in err


def test_too_many_rows_are_refused_with_the_limit(capsys, monkeypatch):
    monkeypatch.setattr(checks, "POSE_ROWS_MAX", 3)
    rc, out, err = _run(capsys, "pose", "--csv", "-", "--mode", "1", stdin="x,y\n" + "1,2\n" * 4,
                        monkeypatch=monkeypatch)
    assert rc == 2 and out == "" and "more than 3e+00 poses" in err


def test_a_batch_beyond_a_week_is_refused_with_its_estimate(capsys, monkeypatch):
    monkeypatch.setattr(checks, "RATE", {"exact": 1e-4, "grid": 1e-4})
    rc, out, err = _run(capsys, "pose", "--csv", "-", "--mode", "1", stdin="x,y\n1,2\n",
                        monkeypatch=monkeypatch)
    assert rc == 2 and out == ""
    assert "1 poses (1 of them best over 360 theta samples) would need" in err and "at most" in err


def test_single_pose_still_needs_its_position(capsys):
    rc, out, err = _run(capsys, "pose", "--x", "1", "--mode", "1")
    assert rc == 2 and "the following arguments are required: --y" in err
