"""The atlas cache key follows the numerical source, wherever a module lives, and ignores presentation."""
from __future__ import annotations

import shutil
from pathlib import Path

import pytest

import prr3
from prr3.atlas.chunkcache import is_presentation, source_hash

PKG = Path(prr3.__file__).resolve().parent


@pytest.fixture
def package(tmp_path):
    dst = tmp_path / "prr3"
    shutil.copytree(PKG, dst, ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"))
    return dst


def test_the_installed_package_is_hashed_from_its_root():
    assert source_hash() == source_hash(PKG)


def test_moving_a_numerical_module_changes_the_key(package):
    before = source_hash(package)
    (package / "engine" / "arcs.py").rename(package / "motion" / "arcs.py")
    assert source_hash(package) != before


@pytest.mark.parametrize("rel", ["engine/conditioning.py", "analysis/index.py", "arch/prr.py", "atlas/sweep.py",
                                 "checks.py"])
def test_editing_a_numerical_module_changes_the_key(package, rel):
    before = source_hash(package)
    f = package / rel
    f.write_text(f.read_text() + "\n# edited\n")
    assert not is_presentation(rel)
    assert source_hash(package) != before


@pytest.mark.parametrize("rel", ["cli/__init__.py", "plotting/style.py", "article/site.py", "explore/app.py",
                                 "reproduce.py", "atlas/pareto.py"])
def test_editing_presentation_keeps_the_key(package, rel):
    before = source_hash(package)
    f = package / rel
    f.write_text(f.read_text() + "\n# edited\n")
    assert is_presentation(rel)
    assert source_hash(package) == before
