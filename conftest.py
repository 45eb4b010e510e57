"""pytest setup for the whole checkout (``tests/`` and, under ``--nbval``, ``notebooks/``).

* The test suite never writes into tracked files.  Writes that would land in
  ``figures/`` or ``notebooks/`` (the notebooks run by nbval save their figures
  to ``../figures``) are redirected to a temporary folder
  (:data:`prr3.files.REDIRECT_ENV`), one per notebook.
* A changed figure fails a test.  nbval does not compare images, so after the
  last cell of each notebook an item ``figures_match_committed`` compares every
  file the notebook wrote with the committed one, byte for byte (they are
  deterministic), and checks that it wrote every file the README's figure
  table lists for it.
* The last item, ``tracked_files_unchanged``, checks that no tracked file of
  ``figures/`` or ``notebooks/`` changed during the run.
* Every figure saved is checked for overlapping labels (``PRR3_STRICT_LABELS``) and for labels
  over drawn lines (``PRR3_STRICT_LINES``), in a run of ``notebooks/`` alone too.
* Hidden files and the temporaries of :func:`prr3.files.atomic_path` are never
  collected: a run killed in the middle of a save cannot break collection.
* A notebook cell that fails with output on stderr shows that output in the report (nbval
  only says that a stream was unexpected).
"""
from __future__ import annotations

import hashlib
import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent
REDIRECT_ENV = "PRR3_REDIRECT_CHECKOUT_WRITES"  # = prr3.files.REDIRECT_ENV (not imported: no numba at startup)
# every figure saved in the session (tests, and the notebooks' kernels, which inherit this
# environment) is refused if two of its texts overlap: = prr3.plotting.STRICT_LABELS_ENV
STRICT_LABELS_ENV = "PRR3_STRICT_LABELS"
os.environ[STRICT_LABELS_ENV] = "1"
# ... and if a text lies over a drawn line (but a label exempted for its own line): = prr3.plotting.STRICT_LINES_ENV
STRICT_LINES_ENV = "PRR3_STRICT_LINES"
os.environ[STRICT_LINES_ENV] = "1"
_state: dict = {}


def pytest_ignore_collect(collection_path, config):
    name = collection_path.name
    if name.startswith(".") and collection_path != ROOT or ".prr3-tmp-" in name:
        return True
    return None


def _tracked_files() -> list:
    try:
        out = subprocess.run(["git", "ls-files", "-z", "figures", "notebooks"], cwd=ROOT, capture_output=True,
                             check=True, timeout=60).stdout
    except (OSError, subprocess.SubprocessError):
        return sorted(p.relative_to(ROOT).as_posix() for d in ("figures", "notebooks") if (ROOT / d).is_dir()
                      for p in (ROOT / d).iterdir() if p.is_file() and not p.name.startswith("."))
    return sorted(n for n in out.decode().split("\0") if n)


def _digest(path: Path):
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()
    except FileNotFoundError:
        return None


def pytest_configure(config):
    base = Path(tempfile.mkdtemp(prefix="prr3-test-writes-"))
    _state["base"] = base
    _state["old_env"] = os.environ.get(REDIRECT_ENV)
    os.environ[REDIRECT_ENV] = str(base / "_session")
    _state["tracked"] = {n: _digest(ROOT / n) for n in _tracked_files()}


def pytest_unconfigure(config):
    base = _state.pop("base", None)
    if base is not None:
        shutil.rmtree(base, ignore_errors=True)
    old = _state.pop("old_env", None)
    if old is None:
        os.environ.pop(REDIRECT_ENV, None)
    else:
        os.environ[REDIRECT_ENV] = old


def _readme_files_by_notebook() -> dict:
    """``{notebook file name: [figures/ file names]}`` from the README's figure table (PNG also means PDF)."""
    out: dict = {}
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    for line in text.splitlines():
        if not re.match(r"^\|.*\|\s*$", line.strip()):
            continue
        nbs = re.findall(r"`notebooks/([A-Za-z0-9_.\-]+\.ipynb)`", line)
        files = re.findall(r"`figures/([A-Za-z0-9_.\-]+)`", line)
        for nb in nbs[:1]:
            for f in files:
                stem, _, ext = f.rpartition(".")
                names = [f"{stem}.png", f"{stem}.pdf"] if ext in ("png", "pdf") else [f]
                out.setdefault(nb, [])
                out[nb] += [n for n in names if n not in out[nb]]
    return out


class FiguresMatchCommitted(pytest.Item):
    """The files a notebook wrote under nbval are the committed ones, byte for byte."""

    def __init__(self, *, notebook: Path, **kwargs):
        super().__init__(**kwargs)
        self.notebook = notebook

    def runtest(self):
        written_dir = _state["base"] / self.notebook.stem / "figures"
        written = sorted(p.name for p in written_dir.iterdir()) if written_dir.is_dir() else []
        problems = []
        for name in written:
            committed = ROOT / "figures" / name
            if not committed.is_file():
                problems.append(f"{name}: written by the notebook but not committed in figures/")
            elif (written_dir / name).read_bytes() != committed.read_bytes():
                problems.append(f"{name}: differs from the committed figures/{name} "
                                "(run `python -m prr3 reproduce --only "
                                f"{self.notebook.stem[:2]}` and commit, or find what changed)")
        for name in _readme_files_by_notebook().get(self.notebook.name, []):
            if name not in written:
                problems.append(f"{name}: listed for {self.notebook.name} in README.md but not written by it")
        if problems:
            raise AssertionError(f"{self.notebook.name}:\n  " + "\n  ".join(problems))

    def reportinfo(self):
        return self.notebook, None, f"{self.notebook.name}: figures match the committed ones"


class TrackedFilesUnchanged(pytest.Item):
    """No tracked file of figures/ or notebooks/ changed while the tests ran."""

    def runtest(self):
        before = _state["tracked"]
        changed = [n for n, h in before.items() if _digest(ROOT / n) != h]
        if changed:
            raise AssertionError("the test run changed tracked files: " + ", ".join(changed))

    def reportinfo(self):
        return ROOT, None, "tracked files unchanged"


def pytest_collection_modifyitems(session, config, items):
    # one redirection folder per notebook, and a figure check after its last cell
    last = {}
    for i, item in enumerate(items):
        path = Path(str(getattr(item, "path", item.fspath)))
        if path.suffix == ".ipynb" and item.parent is not None and path.parent.name == "notebooks":
            last[item.parent] = i
    for parent, i in sorted(last.items(), key=lambda kv: -kv[1]):
        nb = Path(str(parent.path))
        items.insert(i + 1, FiguresMatchCommitted.from_parent(parent, name="figures_match_committed", notebook=nb))
    if items:
        items.append(TrackedFilesUnchanged.from_parent(session, name="tracked_files_unchanged"))


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_setup(item):
    # before nbval starts a notebook's kernel (at its first cell), point the redirection at its folder
    path = Path(str(getattr(item, "path", item.fspath)))
    if path.suffix == ".ipynb" and "base" in _state:
        os.environ[REDIRECT_ENV] = str(_state["base"] / path.stem)
    elif "base" in _state:
        os.environ[REDIRECT_ENV] = str(_state["base"] / "_session")


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    # nbval says a cell printed to stderr unexpectedly but not what: show it, so that a failure
    # seen once (on a busy machine) names its cause
    outcome = yield
    rep = outcome.get_result()
    outs = getattr(item, "test_outputs", None) if rep.when == "call" and rep.failed else None
    if outs:
        err = "".join(o.get("text", "") for o in outs if o.get("output_type") == "stream" and o.get("name") == "stderr")
        if err:
            rep.sections.append(("the cell's standard error", err[-4000:]))
