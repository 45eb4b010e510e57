"""A hostile user's test suite: interruption, degenerate designs, hostile input (issue 13).

One section per class of the issue.  Real signals are sent to real processes
at the worst moments: during a save (``PRR3_TEST_HOLD_BEFORE_REPLACE`` makes
:func:`prr3.files.atomic_path` pause between writing a temporary and renaming
it, so the moment is hit every time), in the middle of a compiled computation,
between two notebooks.  Every run writes under ``tmp_path``; the last test
checks that the checkout's tracked files are whole and unchanged, that no stray
file was left, and that ``pytest --collect-only`` still works.
"""
from __future__ import annotations

import contextlib
import hashlib
import io
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import prr3
from prr3 import checks
from prr3.cli import COMMANDS, Command, main
from prr3.errors import Interrupted, StrictJSONError, UsageError, run_command, strict_json, to_json
from prr3.files import (REDIRECT_ENV, TMP_MARK, FolderBusy, atomic_path, destination, is_temporary, locked_dir,
                        sweep_temporaries)

ROOT = Path(__file__).resolve().parent.parent
HOLD = "PRR3_TEST_HOLD_BEFORE_REPLACE"


def _tracked_digests() -> dict:
    """sha256 of every tracked file where a prr3 command writes by default (figures/, notebooks/)."""
    names = subprocess.run(["git", "ls-files", "-z", "figures", "notebooks"], cwd=ROOT, capture_output=True,
                           check=True).stdout
    out = {}
    for n in names.decode().split("\0"):
        if n and (ROOT / n).is_file():
            out[n] = hashlib.sha256((ROOT / n).read_bytes()).hexdigest()
    return out


def _untracked() -> set:
    out = subprocess.run(["git", "status", "--porcelain", "--untracked-files=all"], cwd=ROOT,
                         capture_output=True, text=True, check=True).stdout
    return {line[3:] for line in out.splitlines() if line.startswith("??")}


# taken when this module is imported (collection), compared by the last test of the module
_BEFORE = {"tracked": _tracked_digests(), "untracked": _untracked()}


# --- helpers ------------------------------------------------------------------------------------

def cli(*args):
    """``python -m prr3 args`` in this process: (exit status, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main([str(a) for a in args])
    return rc, out.getvalue(), err.getvalue()


def one_line_error(rc, out, err, *words, status=2):
    assert rc == status, (rc, out, err)
    assert "Traceback" not in err, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]


def _env(**extra):
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    env.pop(REDIRECT_ENV, None)  # the real behaviour: nothing redirects a write into the checkout
    env.pop(HOLD, None)
    env.update({k: str(v) for k, v in extra.items()})
    return env


class Proc:
    """A real ``python -m prr3`` process in its own process group; stderr read as it comes."""

    def __init__(self, *args, **env):
        self.p = subprocess.Popen([sys.executable, "-m", "prr3", *map(str, args)], cwd=ROOT, env=_env(**env),
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)
        self.err = b""
        self._t = threading.Thread(target=self._read, daemon=True)
        self._t.start()

    def _read(self):
        while True:
            b = self.p.stderr.read1(4096)
            if not b:
                return
            self.err += b

    @property
    def stderr(self) -> str:
        return self.err.decode(errors="replace")

    def wait_for(self, cond, timeout=120.0, what="condition"):
        t = time.monotonic() + timeout
        while time.monotonic() < t:
            if cond():
                return
            if self.p.poll() is not None:
                self._t.join(5)
                raise AssertionError(f"process ended ({self.p.returncode}) before {what}: {self.stderr}")
            time.sleep(0.02)
        raise AssertionError(f"timed out waiting for {what}: {self.stderr}")

    def signal(self, sig, group=False):
        (os.killpg if group else os.kill)(self.p.pid, sig)

    def finish(self, timeout=60.0):
        """Exit status after the process ends (at most ``timeout`` s later, else the test fails)."""
        try:
            rc = self.p.wait(timeout)
        except subprocess.TimeoutExpired:
            os.killpg(self.p.pid, signal.SIGKILL)
            self.p.wait()
            raise AssertionError(f"the process did not stop within {timeout} s: {self.stderr}") from None
        self._t.join(5)
        self.out = self.p.stdout.read().decode(errors="replace")
        return rc

    def descendants(self) -> list:
        """Process ids of every descendant (the notebook kernel, a worker), from /proc."""
        kids = {}
        for d in Path("/proc").iterdir():
            if d.name.isdigit():
                try:
                    ppid = int((d / "stat").read_text().rsplit(")", 1)[1].split()[1])
                except (OSError, IndexError, ValueError):
                    continue
                kids.setdefault(ppid, []).append(int(d.name))
        out, todo = [], [self.p.pid]
        while todo:
            for k in kids.get(todo.pop(), []):
                out.append(k)
                todo.append(k)
        return out


def alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state != "Z"


def gone(pids, timeout=10.0) -> bool:
    t = time.monotonic() + timeout
    while time.monotonic() < t:
        if not any(alive(p) for p in pids):
            return True
        time.sleep(0.05)
    return False


def temporaries(folder: Path) -> list:
    return sorted(p.name for p in Path(folder).rglob("*") if TMP_MARK in p.name or p.name.startswith(".prr3-probe-"))


def whole(path: Path) -> bool:
    """A PNG, PDF or notebook that is complete (not cut off in the middle of a write)."""
    b = path.read_bytes()
    if path.suffix == ".png":
        return b.startswith(b"\x89PNG\r\n\x1a\n") and b.endswith(b"IEND\xaeB`\x82")
    if path.suffix == ".pdf":
        return b.startswith(b"%PDF") and b.rstrip().endswith(b"%%EOF")
    if path.suffix == ".ipynb":
        import nbformat
        nbformat.validate(nbformat.reads(b.decode(), as_version=4))
        return True
    return len(b) > 0


def _marker_written(marker: Path):
    return lambda: marker.is_file() and marker.read_text().strip() != ""


# --- 1. the one error path ------------------------------------------------------------------------

@pytest.mark.parametrize("exc, status, words", [
    (ValueError("n must be an integer in 3..9, got '2'\nsecond line"), 2, ["n must be an integer"]),
    (UsageError("python -m prr3 pose: argument --x: bad"), 2, ["argument --x"]),
    (FileNotFoundError(2, "No such file or directory", "/nowhere/x.npz"), 2, ["/nowhere/x.npz", "No such file"]),
    (PermissionError(13, "Permission denied", "/etc/x"), 2, ["Permission denied"]),
    (StrictJSONError("cannot write a complex as JSON"), 2, ["JSON"]),
    (MemoryError(), 2, ["out of memory"]),
    (KeyboardInterrupt(), 130, ["interrupted"]),
    (Interrupted(signal.SIGTERM), 143, ["SIGTERM"]),
    (Interrupted(signal.SIGHUP), 129, ["SIGHUP"]),
])
def test_expected_failures_are_one_line(exc, status, words):
    def cmd():
        raise exc
    err = io.StringIO()
    rc = run_command(cmd, stderr=err)
    one_line_error(rc, "", err.getvalue(), *words, status=status)


def test_a_bug_in_prr3_gives_the_traceback_and_says_so(monkeypatch):
    def boom(a):
        return {}["no such key"]
    monkeypatch.setitem(COMMANDS, "boom", Command("boom", "raises", lambda p: None, boom))
    rc, out, err = cli("boom")
    assert rc == 1
    assert "Traceback" in err and "KeyError" in err
    assert "bug in prr3" in err.strip().splitlines()[-1]


def test_broken_pipe_is_quiet():
    def cmd():
        raise BrokenPipeError(32, "Broken pipe")
    err = io.StringIO()
    stdout = sys.stdout
    try:
        assert run_command(cmd, stderr=err) == 128 + signal.SIGPIPE
    finally:
        sys.stdout = stdout
    assert err.getvalue() == ""


def test_signal_handlers_are_restored():
    before = signal.getsignal(signal.SIGTERM)
    run_command(lambda: 0)
    assert signal.getsignal(signal.SIGTERM) is before


def test_registered_command_gets_the_error_path(monkeypatch):
    """A new subcommand (index, atlas, fk, path, pdf, app, ...) gets one-line errors by registering."""
    def args(p):
        p.add_argument("--n", type=prr3.cli.arg(checks.integer, "n", 3, 9), default=5)
    monkeypatch.setitem(COMMANDS, "frob", Command("frob", "test", args, lambda a: print(a.n) or 0))
    assert cli("frob", "--n", "7")[:2] == (0, "7\n")
    one_line_error(*cli("frob", "--n", "10"), "n must be an integer in 3..9")
    one_line_error(*cli("frob", "--m", "1"), "unrecognized arguments")


# --- 2. interruption ------------------------------------------------------------------------------

@pytest.mark.parametrize("sig, status", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_loci_interrupted_while_saving_keeps_the_old_file(tmp_path, sig, status):
    out = tmp_path / "loci.npz"
    out.write_bytes(b"the old file")
    marker = tmp_path / "marker"
    p = Proc("loci", "--n", 31, "--n-theta", 24, "--out", out, "--quiet", **{HOLD: marker})
    p.wait_for(_marker_written(marker), what="the save")
    tmp = Path(marker.read_text().split()[0])
    assert tmp.parent == tmp_path and tmp.stat().st_size > 0  # the new content is written, not yet renamed
    p.signal(sig)
    assert p.finish() == status
    one_line_error(status, "", p.stderr, "interrupted", status=status)
    assert out.read_bytes() == b"the old file"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["loci.npz", "marker"]


def test_loci_ctrl_c_during_the_computation_stops_at_once(tmp_path):
    out = tmp_path / "big.npz"
    # about 30 s of work on 2 cores; computed in blocks of ~0.25 s, so a signal is acted on at once
    p = Proc("loci", "--n", 1001, "--n-theta", 720, "--out", out)
    p.wait_for(lambda: "loci [" in p.stderr, what="the progress bar")
    at_signal = _progress(p.stderr)
    p.signal(signal.SIGINT)
    assert p.finish(timeout=120) == 130
    # "at once" measured in work, not seconds (a busy machine slows both alike): after the signal the
    # command finishes the block it is in; ten blocks (5 % of the run) leave room for lines not yet read
    from prr3 import checks
    from prr3.cli.loci import LOCI_BLOCK_SECONDS
    rows = max(1, int(LOCI_BLOCK_SECONDS / checks.grid_cost(1001, 720, 2, "exact").seconds))
    block = 100.0 * rows / 1001  # percent of the run a block is (0.5 %)
    assert _progress(p.stderr) - at_signal <= 10 * block + 0.1, p.stderr[-500:]
    assert "interrupted" in p.stderr.strip().splitlines()[-1]
    assert list(tmp_path.iterdir()) == []


def _progress(text) -> float:
    """The last percentage a progress bar printed, 0 if none."""
    found = re.findall(r"(\d+(?:\.\d+)?)%", text)
    return float(found[-1]) if found else 0.0


def test_table1_sigterm_during_the_computation_kills_its_worker(tmp_path):
    p = Proc("table1", "--exact-step", 0.5)  # ~1 min of compiled work
    p.wait_for(lambda: len(p.descendants()) > 0, what="the worker process")
    time.sleep(1.0)
    kids = p.descendants()
    p.signal(signal.SIGTERM)
    assert p.finish(timeout=20) == 143
    lines = [ln for ln in p.stderr.strip().splitlines() if not ln.startswith("table1: ")]  # the estimate
    assert len(lines) == 1 and "interrupted by SIGTERM" in lines[0], p.stderr
    assert p.out == ""
    assert gone(kids), "the worker process outlived the command"


def test_reproduce_sigterm_while_the_kernel_saves_a_figure(tmp_path):
    """The worst moment: the notebook's kernel holds a half-done save; and a second run into the same
    folder, meanwhile, is refused instead of mixing its files with the first one's."""
    out, marker = tmp_path / "o", tmp_path / "marker"
    p = Proc("reproduce", "--only", "01", "--out", out, **{HOLD: marker})
    p.wait_for(_marker_written(marker), what="the kernel's save")
    assert temporaries(out / "figures"), "the kernel should be holding a temporary"
    kernels = p.descendants()
    assert kernels
    second = Proc("reproduce", "--only", "01", "--out", out)
    assert second.finish() == 2
    one_line_error(2, "", second.stderr, "another prr3 run is writing into")
    p.signal(signal.SIGTERM)
    assert p.finish(timeout=30) == 143
    assert "interrupted by SIGTERM" in p.stderr.strip().splitlines()[-1]
    assert "Traceback" not in p.stderr
    assert gone(kernels), "the notebook kernel outlived the run"
    assert temporaries(tmp_path) == []
    assert [f for f in out.rglob("*") if f.is_file()] == []  # nothing half-done, nothing at all


def test_reproduce_sigterm_between_notebooks(tmp_path):
    out = tmp_path / "o"
    p = Proc("reproduce", "--only", "01", "04", "--out", out)
    p.wait_for(lambda: "[2/2]" in p.stderr, what="the second notebook")
    kernels = p.descendants()
    p.signal(signal.SIGTERM)
    assert p.finish(timeout=30) == 143
    assert gone(kernels)
    assert (out / "01_kinematics.ipynb").is_file() and not (out / "04_working_modes.ipynb").exists()
    files = [f for f in out.rglob("*") if f.is_file()]
    assert files and all(whole(f) for f in files)
    assert temporaries(tmp_path) == []


def test_reproduce_ctrl_c_to_the_process_group(tmp_path):
    """Ctrl-C in a terminal reaches the run and its kernel at once."""
    out = tmp_path / "o"
    p = Proc("reproduce", "--only", "01", "--out", out)
    p.wait_for(lambda: "[1/1]" in p.stderr and p.descendants(), what="the kernel")
    time.sleep(1.5)  # inside the notebook
    kernels = p.descendants()
    p.signal(signal.SIGINT, group=True)
    assert p.finish(timeout=30) == 130
    assert "interrupted" in p.stderr.strip().splitlines()[-1] and "Traceback" not in p.stderr
    assert gone(kernels)
    assert temporaries(tmp_path) == []
    assert all(whole(f) for f in out.rglob("*") if f.is_file())


def test_reproduce_killed_outright_leaves_only_harmless_temporaries(tmp_path):
    """SIGKILL (a CI timeout) cannot be cleaned up after: what is left must not break collection,
    and the next run removes it."""
    out, marker = tmp_path / "o", tmp_path / "marker"
    p = Proc("reproduce", "--only", "01", "--out", out, **{HOLD: marker})
    p.wait_for(_marker_written(marker), what="the kernel's save")
    kernels = p.descendants()  # the kernel runs in a session of its own
    p.signal(signal.SIGKILL, group=True)
    for k in kernels:
        os.kill(k, signal.SIGKILL)
    p.finish()
    assert gone(kernels)
    left = temporaries(out)
    assert left and all(is_temporary(n) and n.startswith(".") for n in left)
    assert not any(n.endswith((".ipynb", ".png", ".pdf", ".py")) for n in left)
    # the next run sweeps the dead run's temporaries and writes the committed figure, byte for byte
    q = Proc("reproduce", "--only", "01", "--out", out)
    assert q.finish(timeout=180) == 0, q.stderr
    assert temporaries(out) == []
    for name in ("fig1_manipulator.png", "fig1_manipulator.pdf"):
        assert (out / "figures" / name).read_bytes() == (ROOT / "figures" / name).read_bytes(), name


def test_html_sigterm_while_saving_keeps_the_old_pages(tmp_path):
    site, marker = tmp_path / "site", tmp_path / "marker"
    site.mkdir()
    (site / "index.html").write_text("old index")
    p = Proc("html", "--out", site, **{HOLD: marker})
    p.wait_for(_marker_written(marker), what="the first save")
    p.signal(signal.SIGTERM)
    assert p.finish() == 143
    one_line_error(143, "", p.stderr, "interrupted by SIGTERM", status=143)
    assert (site / "index.html").read_text() == "old index"
    assert temporaries(tmp_path) == []


def test_stale_temporaries_do_not_break_collection(tmp_path):
    """What killed runs of this and of earlier versions leave in notebooks/ is not collected."""
    proj = tmp_path / "proj"
    (proj / "notebooks").mkdir(parents=True)
    shutil.copy(ROOT / "conftest.py", proj / "conftest.py")
    (proj / "pyproject.toml").write_text("[tool.pytest.ini_options]\naddopts = \"-p no:cacheprovider\"\n")
    shutil.copy(ROOT / "notebooks" / "01_kinematics.ipynb", proj / "notebooks")
    (proj / "notebooks" / ".01_kinematics.k2j3h4_x.ipynb").write_bytes(b"")  # an earlier version's, empty
    (proj / "notebooks" / ".01_kinematics.ipynb.prr3-tmp-999999-abcdef01").write_bytes(b"{")
    r = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", "--nbval", "notebooks"],
                       cwd=proj, capture_output=True, text=True, env=_env(), timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "01_kinematics.ipynb::Cell 0" in r.stdout and ".01_kinematics" not in r.stdout
    # and the sweep removes both, keeping a live process's temporary
    live = proj / "notebooks" / f".x.ipynb{TMP_MARK}{os.getppid()}-0123abcd"
    live.write_bytes(b"")
    removed = sweep_temporaries(proj / "notebooks")
    assert sorted(p.name for p in removed) == [".01_kinematics.ipynb.prr3-tmp-999999-abcdef01",
                                               ".01_kinematics.k2j3h4_x.ipynb"]
    assert live.exists() and (proj / "notebooks" / "01_kinematics.ipynb").exists()


def test_atomic_path_interrupted_leaves_the_old_file(tmp_path):
    p = tmp_path / "t.csv"
    p.write_text("old\n")
    with pytest.raises(Interrupted):
        with atomic_path(p) as tmp:
            tmp.write_text("half")
            raise Interrupted(signal.SIGTERM)
    assert p.read_text() == "old\n" and sorted(x.name for x in tmp_path.iterdir()) == ["t.csv"]


def test_locked_dir_refuses_a_second_holder(tmp_path):
    with locked_dir(tmp_path / "o"):
        with pytest.raises(FolderBusy, match="another prr3 run is writing into"):
            with locked_dir(tmp_path / "o"):
                pass
    with locked_dir(tmp_path / "o"):  # released
        pass
    assert list((tmp_path / "o").iterdir()) == []  # the lock leaves no file


# --- 3. parameter runs never touch committed files --------------------------------------------------

@pytest.mark.parametrize("args, words", [
    (["-p", "l", "250"], ["-p needs --out"]),
    (["-p", "l", "250", "--out", "."], ["must not be the checkout itself"]),
    (["-p", "l", "250", "--out", "notebooks"], ["must not be inside notebooks/"]),
    (["-p", "l", "250", "--out", "notebooks/run"], ["must not be inside notebooks/"]),
    (["-p", "l", "250", "--out", "figures"], ["must not be inside figures/"]),
    (["-p", "l", "250", "--out", "tests/run"], ["must not be inside tests/"]),
    (["--out", "notebooks"], ["must not be inside notebooks/"]),
])
def test_reproduce_refuses_to_rewrite_committed_files(args, words):
    line = one_line_error(*cli("reproduce", *args), *words)
    assert "Traceback" not in line


# --- 4. valid designs the notebooks cannot handle -------------------------------------------------

@pytest.mark.parametrize("params, words", [
    ({"r": 20, "l": 5}, ["the workspace is empty in this design"]),
    ({"R": 200, "r": 50, "l": 40}, ["the workspace is empty"]),
    ({"r": 300}, ["isotropic pose", "not reachable"]),
    ({"R": 60, "r": 100, "l": 50}, ["isotropic pose", "not reachable"]),
    ({"R": 50}, ["no characteristic length", "working mode 2"]),
    ({"r": 250}, ["no characteristic length", "working mode 2"]),
])
def test_reproduce_refuses_designs_before_anything_runs(tmp_path, params, words):
    args = [a for k, v in params.items() for a in ("-p", k, str(v))]
    one_line_error(*cli("reproduce", "--out", tmp_path / "o", *args), *words, "-p")
    assert not (tmp_path / "o").exists()


def test_designs_the_preflight_accepts_have_what_it_promises():
    """Independent facts behind the pre-flight's refusals: no reachable pose in the empty design
    (the three slider lines are R/2 from O, farther than l + r from any point near O), and the
    isotropic pose exists in the paper's design."""
    from prr3.reproduce import check_design
    d = prr3.Design(200.0, 20.0, 5.0)
    xs = np.linspace(-300, 300, 61)
    X, Y = np.meshgrid(xs, xs)
    assert not np.any(prr3.best_over_theta(d, X, Y, modes=(1,), n_theta=72, method="grid").reachable)
    check_design({"l": 200.0})  # the paper's: passes
    check_design({"l": 50.0})


def test_reproduce_runs_the_other_notebooks_after_one_fails(tmp_path, monkeypatch):
    import nbformat
    from nbformat.v4 import new_code_cell, new_notebook

    import prr3.reproduce as rp
    nbdir = tmp_path / "nb"
    nbdir.mkdir()
    for name, body in (("01_bad", "raise IndexError('index 0 is out of bounds')"), ("02_good", "print(l)")):
        nb = new_notebook()
        params = new_code_cell("l = 200.0\nout_dir = 'figs'")
        params.metadata["tags"] = ["parameters"]
        nb.cells = [params, new_code_cell(body)]
        for i, c in enumerate(nb.cells):
            c.id = f"c{i}"
        nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
        nbformat.write(nb, str(nbdir / f"{name}.ipynb"))
    monkeypatch.setattr(rp, "NOTEBOOK_DIR", nbdir)
    log = io.StringIO()
    assert rp.reproduce(out=tmp_path / "o", parameters=[("l", "250")], log=log) == 1
    text = log.getvalue()
    assert re.search(r"01_bad.ipynb: cell c1 \(execution count \d+\) raised IndexError: index 0", text), text
    assert "1 of 2 notebooks failed" in text and "02_good.ipynb ... done" in text
    assert (tmp_path / "o" / "02_good.ipynb").is_file() and not (tmp_path / "o" / "01_bad.ipynb").exists()


def test_notebook_02_runs_through_a_short_leg_design(tmp_path):
    """l = 50 mm: the workspace lies inside the ray search's first step; the search refines."""
    p = Proc("reproduce", "--only", "02", "--out", tmp_path / "o", "-p", "l", "50")
    assert p.finish(timeout=300) == 0, p.stderr


def test_notebook_03_runs_through_a_design_near_the_preflight_limit(tmp_path):
    """r = 150 mm: just inside the limit where mode 2 loses its characteristic length (about 152 mm)."""
    p = Proc("reproduce", "--only", "03", "--out", tmp_path / "o", "-p", "r", "150")
    assert p.finish(timeout=300) == 0, p.stderr
    assert all(whole(f) for f in (tmp_path / "o").rglob("*") if f.is_file())


# --- 5. strict JSON --------------------------------------------------------------------------------

def _strict(text):
    def refuse(tok):
        raise AssertionError(f"non-standard JSON token {tok}")
    return json.loads(text, parse_constant=refuse)


def test_strict_json_helper():
    v = {"a": float("nan"), "b": [1.0, float("inf"), -float("inf")], "c": np.float64("nan"),
         "d": np.array([1.0, np.nan]), "e": (np.int64(3), True, None, "x"), 4: np.bool_(False)}
    assert _strict(to_json(v)) == {"a": None, "b": [1.0, None, None], "c": None, "d": [1.0, None],
                                   "e": [3, True, None, "x"], "4": False}
    with pytest.raises(StrictJSONError):
        strict_json(1j)


def test_table1_json_of_an_empty_workspace_is_strict():
    r = subprocess.run([sys.executable, "-m", "prr3", "table1", "--r", "20", "--l", "5", "--json"], cwd=ROOT,
                       capture_output=True, text=True, env=_env(), timeout=300)
    assert r.returncode == 0 and r.stderr == "", r.stderr
    d = _strict(r.stdout)
    assert all(v is None for mode in d.values() for row in mode.values() for v in row.values())


@pytest.mark.parametrize("args", [
    ["--x", "2000", "--y", "0", "--theta", "0"],            # unreachable pose
    ["--x", "2000", "--y", "0"],                            # unreachable position
    ["--x", "0", "--y", "0", "--theta", "0", "--l", "1e6", "--r", "1e-3"],   # extreme lengths
    ["--x", "1e7", "--y", "-1e7", "--R", "1e6", "--l", "1e6"],              # extreme coordinates
])
def test_pose_json_is_strict(args):
    rc, out, err = cli("pose", *args, "--mode", "1", "--json")
    assert rc == 0, err
    _strict(out)


# --- 6. no tracebacks at the edges of the accepted range ------------------------------------------

@pytest.mark.parametrize("design", [
    ["--R", "1e6", "--r", "1e-3", "--l", "1e6"], ["--R", "1e-3", "--r", "1e-3", "--l", "1e-3"],
    ["--R", "1e-3", "--r", "1e6", "--l", "1e6"], ["--R", "1e6", "--r", "1e6", "--l", "1e-3", "--L", "1e-3"],
])
@pytest.mark.parametrize("theta", [["--theta", "0"], ["--theta", "0.3"], []])
def test_pose_text_at_extreme_lengths(design, theta):
    rc, out, err = cli("pose", "--x", "0", "--y", "0", "--mode", "1", *theta, *design)
    assert rc == 0 and err == "" and "Traceback" not in out, err


@pytest.mark.parametrize("R, r, l", [(1e6, 1e-3, 1e6), (1e-3, 1e-3, 1e6), (1e-3, 1e6, 1e6), (1e6, 1e6, 1e6),
                                     (1e-3, 1e-3, 1e-3), (1e6, 1e6, 1e-3)])
def test_extreme_designs_compute_right(R, r, l):
    """At P = O every m_i is equal (three-fold symmetry), so B = m I and K_bar = A_bar / m:
    1/kappa(K_bar) = 1/kappa(A_bar) exactly, at every accepted length (at l = 1e154 it was not)."""
    d = prr3.Design(R, r, l)
    for th in (0.0, 0.3):
        ik = prr3.inverse_kinematics(d, 0.0, 0.0, th, 1)
        if not bool(ik.reachable):
            continue
        assert np.allclose(ik.m, ik.m[0], rtol=1e-12, atol=0)
        c = prr3.inverse_conditions(d, 0.0, 0.0, th, 1)
        assert np.isfinite(float(c.A_bar)) and float(c.A_bar) > 0
        assert float(c.K_bar) == pytest.approx(float(c.A_bar), rel=1e-12)


@pytest.mark.parametrize("args, words", [
    (["--R", "1e300"], ["R must be", "1e+06"]), (["--l", "1e154"], ["l must be", "1e+06"]),
    (["--r", "1e-4"], ["r must be", "0.001"]), (["--L", "2e6"], ["L must be"]),
    (["--x", "1e8"], ["x must be a coordinate"]), (["--n-theta", "100001"], ["n-theta must be an integer"]),
    (["--mode", "1.5"], ["mode must be an integer in 1..8"]),
])
def test_values_outside_the_computable_range_are_refused(args, words):
    base = {"--x": "0", "--y": "0", "--mode": "1"}
    for k, v in zip(args[::2], args[1::2]):
        base[k] = v
    flat = [a for kv in base.items() for a in kv]
    one_line_error(*cli("pose", *flat), *words)


@pytest.mark.parametrize("cmd", ["reproduce", "html"])
def test_output_folders_that_cannot_be_used(tmp_path, cmd):
    f = tmp_path / "a_file"
    f.write_text("x")
    one_line_error(*cli(cmd, "--out", f), "--out must be a folder")
    one_line_error(*cli(cmd, "--out", f / "sub"), "is a file")
    one_line_error(*cli(cmd, "--out", "/proc/prr3-out"), "--out: cannot write into")
    one_line_error(*cli(cmd, "--out", ""), "--out must be a path")
    assert f.read_text() == "x"


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
@pytest.mark.parametrize("cmd", ["reproduce", "html", "loci"])
def test_read_only_folder(tmp_path, cmd):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        out = ro / "x.npz" if cmd == "loci" else ro / "site"
        extra = ["--n", "5"] if cmd == "loci" else []
        one_line_error(*cli(cmd, *extra, "--out", out), "cannot write into")
    finally:
        ro.chmod(0o755)


# --- 7. output paths checked before any computation -----------------------------------------------

@pytest.mark.parametrize("out, words", [
    ("{tmp}/missing/x.npz", ["does not exist"]),
    ("", ["--out must be a path"]),
    ("{tmp}", ["is a folder"]),
    ("{tmp}/", ["is a folder"]),
    ("{tmp}/no_suffix", ["ending in .npz"]),
    ("{tmp}/file/x.npz", ["is not a folder"]),
    ("/proc/x.npz", ["cannot write into"]),
])
def test_loci_out_is_checked_before_computing(tmp_path, out, words):
    (tmp_path / "file").write_text("x")
    out = out.format(tmp=tmp_path)
    # n = 2001 would take minutes: the one error line comes first, with no progress bar before it
    rc, stdout, err = cli("loci", "--n", "2001", "--out", out)
    one_line_error(rc, stdout, err, *words)
    assert "loci [" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def test_loci_writes_exactly_the_name_given(tmp_path):
    out = tmp_path / "grid.npz"
    rc, _, err = cli("loci", "--n", "9", "--n-theta", "8", "--out", out, "--quiet")
    assert rc == 0, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["grid.npz"]
    z = np.load(out)
    assert z["best_A_bar_mode1"].shape == (9, 9)


def test_loci_in_blocks_equals_one_call():
    """The CLI's interruptible block computation gives the same arrays as compute_loci."""
    from prr3.cli import compute_loci_interruptibly
    d = prr3.PAPER_DESIGN
    g = prr3.position_grid(d, n=23)
    a = prr3.compute_loci(d, grid=g, modes=(1, 3), n_theta=36)
    b = compute_loci_interruptibly(d, g, (1, 3), 36, "exact", block_seconds=1e-9)  # one row per block
    for f in ("best", "theta", "at_edge", "reachable"):
        np.testing.assert_array_equal(getattr(a.optimum, f), getattr(b.optimum, f))


# --- 8. sizes that cannot run -----------------------------------------------------------------------

@pytest.mark.parametrize("args, words", [
    (["loci", "--n", "20001", "--out", "{tmp}/x.npz"], ["loci --n 20001", "GB of memory", "the limit is"]),
    (["loci", "--n", "10001", "--modes", "1", "2", "3", "4", "5", "6", "7", "8", "--out", "{tmp}/x.npz"],
     ["GB of memory"]),
    (["table1", "--step", "0.05"], ["table1 --step 0.05", "GB of memory"]),
    (["table1", "--exact-step", "0.1"], ["GB of memory"]),
    (["table1", "--exact-step", "0.01"], ["--exact-step", "0.05 <= step"]),
    (["reproduce", "--out", "{tmp}/o", "-p", "step", "0.1"], ["-p step 0.1", "notebook 05", "GB of memory"]),
    (["reproduce", "--out", "{tmp}/o", "-p", "exact_step", "0.01"], ["parameter exact_step", "0.05 <= step"]),
    (["index", "--step", "0.05"], ["index --step 0.05", "GB of memory"]),
])
def test_sizes_that_cannot_run_are_refused_with_an_estimate(tmp_path, args, words):
    args = [a.format(tmp=tmp_path) for a in args]
    line = one_line_error(*cli(*args), *words)
    if "memory" in line:
        assert any(u in line for u in (" h", " min", " s;")), line  # and how long it would take
    assert list(tmp_path.iterdir()) == []


def test_grid_cost_scales_as_its_parts():
    a = checks.grid_cost(10_000, 360, 2, "exact")
    b = checks.grid_cost(20_000, 360, 2, "exact")
    assert b.poses == 2 * a.poses and b.seconds == pytest.approx(2 * a.seconds)
    assert b.bytes - a.bytes == a.bytes - checks.BYTES_BASE
    assert checks.grid_cost(10_000, 360, 2, "grid").seconds < a.seconds
    with pytest.raises(ValueError, match="would need .* positions, about .* of memory"):
        checks.check_grid_cost("test", checks.grid_cost(10**10, 8, 1))


# --- 9. silent wrong answers at the edge --------------------------------------------------------------

@pytest.mark.parametrize("theta", [1e12, -1e12, 1e6 + 0.1, 2.5e15, 7.0])
def test_cli_theta_is_reduced_exactly(theta):
    reduced = math.atan2(math.sin(theta), math.cos(theta))
    a = json.loads(cli("pose", "--x", "10", "--y", "5", "--theta", repr(theta), "--mode", "1", "--json")[1])
    b = json.loads(cli("pose", "--x", "10", "--y", "5", "--theta", repr(reduced), "--mode", "1", "--json")[1])
    assert a == b


@pytest.mark.parametrize("theta", [1e12, -3e9, 123456.789, 2.5e15])
def test_checks_angle_keeps_sin_and_cos(theta):
    t = float(checks.angle("theta", theta))
    assert -math.pi < t <= math.pi
    assert math.sin(t) == pytest.approx(math.sin(theta), abs=1e-15)
    assert math.cos(t) == pytest.approx(math.cos(theta), abs=1e-15)


def test_inverse_kinematics_reduces_theta():
    """theta = 1e12 means what it says in the API too (1e12 + phi_i alone would lose ~1e-4 rad)."""
    d = prr3.PAPER_DESIGN
    t = 1e12
    a = prr3.inverse_kinematics(d, 10.0, 5.0, t, 1)
    b = prr3.inverse_kinematics(d, 10.0, 5.0, math.atan2(math.sin(t), math.cos(t)), 1)
    np.testing.assert_allclose(a.rho, b.rho, rtol=0, atol=1e-9)


# --- 10. numbers people type ------------------------------------------------------------------------

@pytest.mark.parametrize("args", [
    ["--x", "0", "--y", "0", "--theta", "-1e-3"], ["--x", "-1E+1", "--y", "-.5", "--theta", "-0.3"],
    ["--x", "-5", "--y", "-2.", "--theta", "-1e12"], ["--x=-1e-3", "--y", "1_0", "--theta", "-3"],
    ["--x", " 5 ", "--y", "0", "--theta", "-1.5e+0"],
])
def test_negative_and_scientific_numbers(args):
    rc, out, err = cli("pose", *args, "--mode", "1", "--json")
    assert rc == 0, err
    assert set(_strict(out)) >= {"reachable"}


@pytest.mark.parametrize("args, words", [
    (["--x", "-inf", "--y", "0"], ["x must be finite"]),
    (["--x", "0", "--y", "-nan"], ["y must be finite"]),
    (["--x", "0", "--y", "0", "--theta", "-Infinity"], ["theta must be finite"]),
    (["--x", "0", "--y", "0", "--R", "-1e-3"], ["R must be a positive finite length"]),
    (["--x", "\u22121", "--y", "0"], ["x must be a finite number"]),
    (["--x", "1,5", "--y", "0"], ["x must be a finite number"]),
])
def test_bad_numbers_name_the_parameter(args, words):
    one_line_error(*cli("pose", *args, "--mode", "1"), *words)


def test_reproduce_parameter_values_as_typed(tmp_path):
    one_line_error(*cli("reproduce", "--out", tmp_path / "o", "-p", "l", "-1e-3"),
                   "parameter l must be a positive finite length")
    one_line_error(*cli("reproduce", "--out", tmp_path / "o", "-p", "n_theta", "7"), "parameter n_theta")
    one_line_error(*cli("reproduce", "--out", tmp_path / "o", "-p", "out_dir", "/tmp"), "unknown parameter")
    one_line_error(*cli("reproduce", "--only", "99"), "--only: no notebook matches 99")
    one_line_error(*cli("reproduce", "--only", ""), "--only: an empty name matches every notebook")
    one_line_error(*cli("reproduce", "--only", "01", " "), "--only: an empty name matches every notebook")


def test_index_json_still_prints_its_estimate_on_stderr(monkeypatch):
    import json
    monkeypatch.setattr(checks, "RATE", {"exact": 1.0, "grid": 1.0})  # so that a small grid "takes" hours
    rc, out, err = cli("index", "--step", "25", "--n-theta", "36", "--modes", "1", "--json")
    assert rc == 0 and err.startswith("index: ") and "rough estimate" in err, err
    assert set(json.loads(out)["modes"]) == {"1"}  # stdout is the JSON alone


# --- 11. figure drift is visible, and the tests write nowhere in the checkout -------------------------

def test_writes_into_the_checkout_are_redirected_under_tests(tmp_path, monkeypatch):
    monkeypatch.setenv(REDIRECT_ENV, str(tmp_path / "r"))
    assert destination(ROOT / "figures" / "x.png") == tmp_path / "r" / "figures" / "x.png"
    assert destination(ROOT / "notebooks" / "01_x.ipynb") == tmp_path / "r" / "notebooks" / "01_x.ipynb"
    assert destination(tmp_path / "y.png") == tmp_path / "y.png"
    monkeypatch.delenv(REDIRECT_ENV)
    assert destination(ROOT / "figures" / "x.png") == ROOT / "figures" / "x.png"


def test_a_changed_figure_fails_the_notebook_tests(tmp_path):
    """nbval ignores images; the conftest's figure check must not.  A grey axes background (a
    matplotlibrc the kernel reads) changes fig1's pixels but no text output: only the figure check can fail."""
    rc = tmp_path / "matplotlibrc"
    rc.write_text("axes.facecolor: 0.9\n")
    r = subprocess.run([sys.executable, "-m", "pytest", "-q", "--nbval", "notebooks/01_kinematics.ipynb",
                        "-p", "no:randomly"], cwd=ROOT, capture_output=True, text=True,
                       env=_env(MATPLOTLIBRC=rc), timeout=300)
    assert r.returncode == 1, r.stdout[-3000:]
    failed = [ln for ln in r.stdout.splitlines() if ln.startswith("FAILED")]
    assert len(failed) == 1 and "01_kinematics.ipynb::figures_match_committed" in failed[0], r.stdout[-3000:]
    assert "fig1_manipulator.png: differs from the committed" in r.stdout


# --- last: the checkout is whole, nothing stray, collection works ------------------------------------

def test_zz_checkout_whole_and_collectable():
    assert _tracked_digests() == _BEFORE["tracked"], "a tracked file changed"
    assert _untracked() == _BEFORE["untracked"], "a stray file appeared in the checkout"
    r = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", "--nbval", "tests", "notebooks"],
                       cwd=ROOT, capture_output=True, text=True, env=_env(), timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert "notebooks/01_kinematics.ipynb::Cell 0" in r.stdout and "tests/test_hostile.py::" in r.stdout


# --- checks before any work (issue 21) ------------------------------------------------------------

def test_atlas_cache_that_is_a_file_is_refused_before_any_work(tmp_path, monkeypatch):
    import prr3.atlas.sweep as sweep

    def never(*args, **kwargs):
        raise AssertionError("the atlas ran before its --cache was checked")

    monkeypatch.setattr(sweep, "run_atlas", never)
    cache = tmp_path / "cache"
    cache.write_text("not a folder")
    one_line_error(*cli("atlas", "--vary", "r", "50", "60", "2", "--step", "25", "--n-theta", "36",
                        "--out", tmp_path / "a.nc", "--cache", cache), "--cache must be a folder")
    one_line_error(*cli("atlas", "--vary", "r", "50", "60", "2", "--step", "25", "--n-theta", "36",
                        "--out", tmp_path / "a.nc", "--cache", cache / "sub"), "--cache", "is a file")


def test_pdf_without_chromium_is_refused_before_the_site_is_built(tmp_path, monkeypatch):
    monkeypatch.setenv("PRR3_CHROMIUM", str(tmp_path / "no-such-chromium"))
    site = tmp_path / "site"
    one_line_error(*cli("pdf", "--site", site, "--out", tmp_path / "a.pdf"), "chromium not found")
    assert not site.exists()


# --- app: a busy port, and the stop signals (issue 21) ---------------------------------------------

def test_app_on_a_busy_port_says_so_in_one_line():
    import socket
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        one_line_error(*cli("app", "--port", port), f"--port {port}", "is in use")


def _serving_app():
    """A real ``python -m prr3 app`` on a free port, once Voila listens."""
    import socket
    from _appserver import free_port
    port = free_port()
    p = Proc("app", "--port", port)

    def listening():
        with socket.socket() as s:
            return s.connect_ex(("127.0.0.1", port)) == 0

    p.wait_for(listening, timeout=120, what="Voila listening")
    return p


def test_app_sigterm_while_serving_exits_143():
    p = _serving_app()
    p.signal(signal.SIGTERM)
    assert p.finish(timeout=60) == 143, p.stderr
    assert "interrupted by SIGTERM" in p.stderr.strip().splitlines()[-1], p.stderr


def test_app_sigint_to_its_process_alone_stops_voila_too():
    """A terminal's Ctrl-C reaches Voila as well; a SIGINT to the command alone must stop it too."""
    p = _serving_app()
    kids = p.descendants()
    p.signal(signal.SIGINT)
    assert p.finish(timeout=60) == 130, p.stderr
    assert gone(kids), "Voila outlived the command"


# --- answers at the edges of the accepted range (issue 21) ---------------------------------------

def test_fk_with_a_joint_at_its_limit_gives_every_det_A():
    import json

    from prr3 import RPRDesign
    rc, out, err = cli("fk", "--arch", "3-RPR", "--q", "100", "200", "200", "--json")  # rho_1 = rho_min
    assert rc == 0, err
    sols = json.loads(out)["solutions"]
    assert len(sols) == 2
    d = RPRDesign()
    for s in sols:  # det A from the pose alone: rows [w_i, w_i . E (c_i - p)], w_i = c_i - a_i
        p = np.array([s["x"], s["y"]])
        ang = s["theta"] + np.radians([210.0, 330.0, 90.0])
        c = p + d.r * np.stack([np.cos(ang), np.sin(ang)], axis=-1)
        w = c - d.A
        rel = c - p
        A = np.column_stack([w, w[:, 0] * -rel[:, 1] + w[:, 1] * rel[:, 0]])
        assert s["det_A"] is not None
        assert s["det_A"] == pytest.approx(np.linalg.det(A), rel=1e-9)


def test_fk_where_the_legs_cannot_close_says_so_not_self_motion():
    import json
    rc, out, err = cli("fk", "--q", "1e15", "1e15", "1e15", "--json")
    assert (rc, json.loads(out)["solutions"]) == (0, []), err
    rc, out, err = cli("fk", "--q", "1e15", "1e15", "1e15")
    assert rc == 0 and "0 assembly modes: no pose of the platform closes the three legs" in out, (out, err)
    assert "self-motion" not in out + err


# --- a bad --scheduler is diagnosed in seconds (issue 21) ------------------------------------------

def _server(reply=None):
    """A loopback server that accepts and then sends ``reply`` (or nothing) and holds the connection."""
    import socket
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    s.listen()
    held = []

    def run():
        while True:
            try:
                c, _ = s.accept()
            except OSError:
                return
            held.append(c)
            if reply:
                c.sendall(reply)

    threading.Thread(target=run, daemon=True).start()
    return s, s.getsockname()[1]


@pytest.mark.parametrize("reply, words", [
    (None, "accepts connections but does not answer as a Dask scheduler within 1 s"),
    (b"SSH-2.0-OpenSSH_9.2\r\n", "answers, but not as a Dask scheduler"),
    (b"HTTP/1.0 200 OK\r\nContent-Length: 2\r\n\r\nhi", "answers, but not as a Dask scheduler"),
])
def test_a_scheduler_address_that_is_not_one_is_named_for_what_it_is(reply, words, monkeypatch):
    import prr3.atlas.cluster as cl
    monkeypatch.setattr(cl, "SCHEDULER_TIMEOUT", 1.0)
    s, port = _server(reply)
    try:
        # it hung past 100 s; the check's own deadline (1 s here) is what "within" in the message says
        line = one_line_error(*cli("atlas", "--vary", "r", "50", "60", "2", "--out", "/tmp/never.nc",
                                   "--scheduler", f"tcp://127.0.0.1:{port}"), "--scheduler", words)
        assert "memory" not in line
    finally:
        s.close()


def test_a_scheduler_address_where_nothing_listens_is_refused():
    import socket
    with socket.socket() as s:  # a port that was free a moment ago, with no listener
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    one_line_error(*cli("atlas", "--vary", "r", "50", "60", "2", "--out", "/tmp/never.nc",
                        "--scheduler", f"tcp://127.0.0.1:{port}"), "--scheduler", "connection refused")


# --- the path command's work is bounded (issue 21) -------------------------------------------------

def _path_csv(path, n):
    t = np.linspace(0.0, 2 * np.pi, n)
    rows = "\n".join(f"{50 * np.cos(a):.6f},{50 * np.sin(a):.6f},0.3" for a in t)
    path.write_text("x,y,theta\n" + rows + "\n")
    return path


def test_path_with_more_poses_than_the_limit_is_refused_with_the_estimate(tmp_path, monkeypatch):
    monkeypatch.setattr(checks, "PATH_ROWS_MAX", 10)
    f = _path_csv(tmp_path / "p.csv", 11)
    line = one_line_error(*cli("path", "--csv", f, "--json"), "--csv: a path of 11 poses in 8 mode(s)",
                          "at most 1e+01 poses")
    assert "memory" in line


def test_a_path_file_too_large_is_refused_before_it_is_read(tmp_path, monkeypatch):
    monkeypatch.setattr(checks, "PATH_FILE_MAX", 100)
    f = _path_csv(tmp_path / "p.csv", 20)
    one_line_error(*cli("path", "--csv", f), "--csv", "poses) are read")


def test_a_long_path_is_studied_in_pieces_with_its_estimate_on_stderr(tmp_path, monkeypatch):
    import json

    import prr3.motion.paths as paths
    monkeypatch.setattr(paths, "CHUNK", 64)  # pieces of 64 samples: the same answer as one study
    monkeypatch.setattr(checks, "PATH_RATE", 100.0)  # so that this path "takes" more than 20 s
    f = _path_csv(tmp_path / "p.csv", 500)
    rc, out, err = cli("path", "--csv", f, "--json")
    assert rc == 0 and err.startswith("path: 500 poses") and "rough estimate" in err, err
    whole = prr3.path_report(prr3.PAPER_DESIGN, paths.read_path_csv(f), chunk=10**6)
    got = json.loads(out)
    for m, v in got["modes"].items():
        assert v["feasible"] == whole["modes"][m]["feasible"]
        assert v["min"] == whole["modes"][m]["min"]


# --- an atlas is bounded before its designs are checked one by one (issue 21) ---------------------

def test_an_atlas_beyond_the_time_limit_is_refused_at_once_with_its_estimate(monkeypatch):
    import prr3.atlas.spec as sp
    calls = []
    real = sp.check_arguments
    monkeypatch.setattr(sp, "check_arguments", lambda *a, **k: calls.append(1) or real(*a, **k))
    line = one_line_error(*cli("atlas", "--vary", "r", "20", "180", "1000", "--vary", "l", "50", "250", "1000",
                               "--out", "/tmp/never.nc"), "vary: 1000000 designs", "would take up to about",
                          "days on 2 cores; the limit is 7 days")
    assert len(calls) <= 4, f"{len(calls)} designs checked before the refusal: {line}"  # the corners only


def test_a_long_atlas_says_its_upper_bound_first(tmp_path, monkeypatch):
    import prr3.atlas.sweep as sweep
    def stop(*args, **kwargs):  # the estimate comes first; nothing is computed here
        raise RuntimeError("stop here")

    monkeypatch.setattr(sweep, "run_atlas", stop)
    rc, out, err = cli("atlas", "--vary", "r", "40", "160", "41", "--vary", "l", "100", "300", "41",
                       "--out", tmp_path / "a.nc")
    assert rc == 1 and err.startswith("atlas: 1681 designs, at most about "), err
    assert "of computing on 2 cores (each costed as the sweep's largest design)" in err.splitlines()[0]


def test_checking_a_large_sweep_shows_progress(capsys, monkeypatch):
    import prr3.atlas.spec as sp
    monkeypatch.setattr(sp, "PROGRESS_DESIGNS", 20)  # a bar from 20 designs, not 10^4: the same code, faster
    sp.atlas_spec("3-PRR", vary=[("r", 50, 150, 5), ("l", 100, 300, 5)], step=50, n_theta=36, progress=True)
    assert "checking the designs" in capsys.readouterr().err
    sp.atlas_spec("3-PRR", vary=[("r", 50, 150, 5), ("l", 100, 300, 5)], step=50, n_theta=36)
    assert capsys.readouterr().err == ""


# --- Ctrl-C to an atlas's process group: what the dying workers print is dropped ----------------

_FILTER_SCRIPT = r"""
import subprocess, sys, time
from prr3.atlas.childstderr import worker_stderr_filtered
child = ("import signal, sys, time\n"
         "sys.stderr.write('child says hello\\n'); sys.stderr.flush()\n"
         "try:\n    time.sleep(60)\n"
         "except KeyboardInterrupt:\n"
         "    sys.stderr.write('Traceback (most recent call last):\\n  a dying worker\\n'); sys.stderr.flush()\n")
with worker_stderr_filtered():
    kids = [subprocess.Popen([sys.executable, "-c", child]) for _ in range(2)]
    print("own line, not delayed", file=sys.stderr, flush=True)
    try:
        time.sleep(60)
    finally:
        for k in kids:
            k.wait(10)
"""


def test_worker_stderr_is_forwarded_and_dropped_after_ctrl_c():
    """Children's stderr reaches the terminal while they run, and not once the group got SIGINT
    (without the filter the two children's tracebacks follow the parent's own line)."""
    p = subprocess.Popen([sys.executable, "-c", _FILTER_SCRIPT], cwd=ROOT, env=_env(), stderr=subprocess.PIPE,
                         start_new_session=True, text=True)
    err = []
    t = threading.Thread(target=lambda: err.append(p.stderr.read()), daemon=True)
    t.start()
    time.sleep(4.0)  # both children have spoken, and their lines have been forwarded
    os.killpg(p.pid, signal.SIGINT)
    p.wait(30)
    t.join(10)
    text = err[0]
    assert text.count("child says hello") == 2, text
    assert "own line, not delayed" in text
    assert "a dying worker" not in text, text


def test_atlas_ctrl_c_while_its_workers_start_is_one_line(tmp_path):
    """The worst moment: the workers are being spawned (their failed start logs tracebacks)."""
    p = Proc("atlas", "--vary", "r", "80", "120", "4", "--step", "20", "--out", tmp_path / "a.nc", "--no-cache",
             "--workers", "2")
    p.wait_for(lambda: len(p.descendants()) >= 2, what="the worker processes")
    time.sleep(0.3)
    p.signal(signal.SIGINT, group=True)
    assert p.finish(timeout=60) == 130
    one_line_error(130, "", p.stderr, "interrupted", status=130)
