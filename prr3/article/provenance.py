"""The versions behind a notebook's numbers, for a provenance cell.

Only versions are reported: the packages are pinned in requirements.txt, so
these strings are deterministic and nbval can compare them; the date and the
machine belong in the web page's build note, not in the notebooks' outputs.
"""
from __future__ import annotations

from importlib import metadata

__all__ = ["PACKAGES", "versions", "provenance"]

#: The packages whose versions decide the numbers and figures.
PACKAGES = ("numpy", "scipy", "matplotlib", "numba")


def versions() -> dict:
    """``{"prr3": .., "numpy": .., ...}``: version strings of prr3 and of :data:`PACKAGES`."""
    from .._version import __version__
    out = {"prr3": __version__}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def provenance() -> str:
    """One line: ``computed with prr3 0.1.0, numpy 2.4.6, ...``."""
    return "computed with " + ", ".join(f"{k} {v}" for k, v in versions().items())
