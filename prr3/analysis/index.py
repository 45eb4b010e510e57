"""The global conditioning index of one design: the paper's "global performance index".

For each working mode, the index of a matrix (A_bar, B, K_bar) is the mean, over
the positions reachable with some orientation, of the exact best 1/kappa over
theta (the isoconditioning loci, :mod:`prr3.analysis.loci`); the area is that of the region
of those positions (mm^2).  Positions are the centres ``((i + 1/2) S, (j + 1/2) S)``
of a square grid of step S over the workspace, so that no row of centres lies on
a straight edge of the workspace; the area is the number of reachable centres
times S^2.  A design whose workspace is empty has NaN indices and area 0.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import checks
from ..arch import architecture_of
from .loci import compute_loci, position_grid
from .orientation import MATRICES

__all__ = ["ModeIndex", "DesignIndex", "design_index", "check_arguments"]


@dataclass(frozen=True)
class ModeIndex:
    """Global index of one working mode: mean best 1/kappa (NaN if the workspace is empty), area mm^2."""

    A_bar: float
    B: float
    K_bar: float
    area: float

    def as_dict(self) -> dict:
        """Strict-JSON values (None for NaN)."""
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                for k, v in (("A_bar", self.A_bar), ("B", self.B), ("K_bar", self.K_bar), ("area", self.area))}


@dataclass(frozen=True)
class DesignIndex:
    """Global index of a design in each of the modes asked for.

    Attributes
    ----------
    design : the design;  arch : str;  step : float (mm);  n_theta : int.
    modes : dict ``{mode: ModeIndex}``.
    """

    design: object
    arch: str
    step: float
    n_theta: int
    modes: dict

    def as_json(self) -> dict:
        """``{"arch": ..., "modes": {"1": {"A_bar": ..., "B": ..., "K_bar": ..., "area": ...}, ...}}``."""
        return {"arch": self.arch, "modes": {str(m): v.as_dict() for m, v in self.modes.items()}}


def design_index(design, modes=None, step: float = 5.0, n_theta: int = 360,
                 progress: bool = False) -> DesignIndex:
    """Global conditioning index and workspace area of ``design``.

    Parameters
    ----------
    design : Design, RPRDesign or RRRDesign
    modes : sequence of int, optional
        Working modes (default: every mode of the architecture).
    step : float
        Grid step S, mm (cell centres at ((i + 1/2) S, (j + 1/2) S)).
    n_theta : int
        Coarse theta samples of the exact optimiser.
    progress : bool
        Progress bar on stderr.

    Returns
    -------
    DesignIndex
    """
    arch = architecture_of(design)
    modes, step, n_theta = check_arguments(design, modes, step, n_theta)
    grid = position_grid(design, step=step, centred=True)
    loci = compute_loci(design, grid=grid, modes=modes, n_theta=n_theta, method="exact", progress=progress)
    n_reach = int(np.count_nonzero(loci.reachable))
    out = {}
    for m in modes:
        vals = [float(np.mean(loci.value(k, m)[loci.reachable])) if n_reach else math.nan for k in MATRICES]
        out[m] = ModeIndex(*vals, area=n_reach * step * step)
    return DesignIndex(design=design, arch=arch.name, step=step, n_theta=n_theta, modes=out)


def check_arguments(design, modes=None, step: float = 5.0, n_theta: int = 360) -> tuple:
    """Validate the arguments of :func:`design_index` without computing anything.

    Returns
    -------
    (modes, step, n_theta) : (tuple of int, float, int)
        The working modes (default: all of the architecture's), the step (mm) and n_theta
        as :func:`design_index` uses them.  ValueError naming the argument if one is refused
        (the grid may have at most ``checks.GRID_NODES_MAX`` cells per side).
    """
    arch = architecture_of(design)
    modes = tuple(int(m) for m in np.atleast_1d(arch.check_mode(arch.modes if modes is None else modes)))
    w = arch.extent(design)
    step = checks.length("step", step, lo=2.0 * w / (checks.GRID_NODES_MAX - 1), hi=checks.LENGTH_MAX)
    n_theta = checks.integer("n_theta", n_theta, checks.N_THETA_MIN, checks.N_THETA_MAX)
    return modes, step, n_theta
