"""Where the checkout keeps its notebooks and committed figures (imports nothing of prr3)."""
from __future__ import annotations

from pathlib import Path

__all__ = ["ROOT", "NOTEBOOK_DIR", "FIGURE_DIR"]

#: The checkout: the folder that holds the ``prr3`` package, ``notebooks/`` and ``figures/``.
ROOT = Path(__file__).resolve().parent.parent
NOTEBOOK_DIR = ROOT / "notebooks"
FIGURE_DIR = ROOT / "figures"
