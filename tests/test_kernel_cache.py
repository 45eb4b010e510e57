"""The compiled kernels' disk cache never serves machine code of sources that changed or moved.

numba keys a cached function by the file it is defined in and that file's time stamp; it does
not watch the files of the functions it inlines.  ``prr3.engine.template.specialise`` therefore
names every specialised kernel after a hash of the modules it reaches (templates, leg functions
and every compiled function they call), by module name and source.  These tests compile a small
template with the real ``specialise`` in fresh processes, with the cache on disk between them,
then move or edit the function it inlines without touching the template's file.
"""
from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import prr3
from prr3.arch import get, names
from prr3.engine.template import source_modules

ROOT = Path(prr3.__file__).resolve().parent.parent

RUN = """
import toypkg.legs as legs, toypkg.tmpl as tmpl
from prr3.engine.template import specialise
k = specialise("TOY", (tmpl,), {"LEG": legs.leg}, depends=(legs,))
print(k.f(1.0))
"""


def _write(path: Path, text: str):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(textwrap.dedent(text))


def _run(tmp_path) -> float:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tmp_path), str(ROOT)]))
    env.pop("NUMBA_CACHE_DIR", None)
    r = subprocess.run([sys.executable, "-c", RUN], cwd=tmp_path, env=env, capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    return float(r.stdout.strip().splitlines()[-1])


@pytest.fixture
def toy(tmp_path):
    """A package whose template ``f`` inlines ``helper``, which the package re-exports from ``old``."""
    pkg = tmp_path / "toypkg"
    _write(pkg / "__init__.py", "from .old import helper\n")
    _write(pkg / "old.py", """
        from numba import njit

        @njit(cache=True, inline="always")
        def helper(x):
            return x + 1.0
        """)
    _write(pkg / "legs.py", """
        from numba import njit

        @njit(cache=True, inline="always")
        def leg(x):
            return 0.5 * x
        """)
    _write(pkg / "tmpl.py", """
        from prr3.engine.template import kernel
        from toypkg import helper

        @kernel(cache=True)
        def f(x):
            return helper(x) + LEG(x)
        """)
    assert _run(tmp_path) == 2.5
    assert list((pkg / "__pycache__").glob("tmpl.f__TOY_*.nbi")), "the template was not cached on disk"
    return tmp_path


def test_a_moved_inlined_function_is_not_served_from_the_old_cache(toy):
    pkg = toy / "toypkg"
    _write(pkg / "new.py", """
        from numba import njit

        @njit(cache=True, inline="always")
        def helper(x):
            return x + 10.0
        """)
    (pkg / "old.py").unlink()
    _write(pkg / "__init__.py", "from .new import helper\n")
    # tmpl.py, the file numba stamps the cached kernel with, is untouched
    assert _run(toy) == 11.5


def test_an_edited_inlined_function_is_not_served_from_the_old_cache(toy):
    old = toy / "toypkg" / "old.py"
    old.write_text(old.read_text().replace("x + 1.0", "x + 5.0"))
    assert _run(toy) == 6.5


def test_the_same_sources_load_the_cache(toy):
    before = sorted(p.name for p in (toy / "toypkg" / "__pycache__").glob("tmpl.f__TOY_*"))
    assert _run(toy) == 2.5
    assert sorted(p.name for p in (toy / "toypkg" / "__pycache__").glob("tmpl.f__TOY_*")) == before


@pytest.mark.parametrize("name", names())
def test_every_architecture_kernel_is_keyed_by_every_module_it_reaches(name):
    import sys as _sys

    from prr3.engine import optimiser, posekernel
    arch = get(name)
    reached = {m.__name__ for m in source_modules([posekernel, optimiser, _sys.modules[arch.module]])}
    expected = {"prr3.engine.posekernel", "prr3.engine.optimiser", "prr3.engine.conditioning",
                "prr3.engine.arcs", arch.module}
    if name in ("3-RPR", "3-RRR"):
        expected.add("prr3.arch.annulus")  # their arc functions inline distance_arc
    assert expected <= reached, expected - reached
