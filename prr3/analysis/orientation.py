"""The best conditioning over the platform orientation at a position (public API).

At a position P each leg's reachability is a sinusoid in theta kept within bounds,
so the reachable orientations are arcs computed in closed form (:mod:`prr3.engine.arcs`);
the best 1/kappa over them is found by the compiled optimiser (:mod:`prr3.engine.optimiser`),
generated per architecture from its leg functions (:mod:`prr3.arch`).

``method="exact"``: the larger of the values at every arc end and of the maxima of
a coarse theta grid, each refined (Brent's method or golden section, see
:mod:`prr3.engine.optimiser`).  ``method="grid"``: the plain
maximum over the theta samples (the "paper protocol" of Table 1 uses 24 samples,
one every 15 degrees).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import checks
from ..arch import MODES, architecture_of, geometry_tuple
from ..arch.design import PHI
from ..engine.kernels import kernels

__all__ = ["MATRICES", "OrientationOptimum", "best_over_theta", "reachable_theta_arcs"]

#: Names of the matrices whose conditioning is studied, in the order of the last result axis.
MATRICES = ("A_bar", "B", "K_bar")


def reachable_theta_arcs(design, x: float, y: float) -> np.ndarray:
    """Reachable orientations at one position, as maximal arcs.

    Returns
    -------
    ndarray, shape (n, 2)
        ``[start, end]`` in rad with start in [-pi, pi) and end > start (an
        arc crossing theta = pi ends beyond pi).  ``[[-pi, pi]]`` if every
        orientation is reachable, shape (0, 2) if none is.
    """
    arch = architecture_of(design)
    x = float(checks.coordinate("x", x))
    y = float(checks.coordinate("y", y))
    arcs, _ = kernels(arch).arcs_at(geometry_tuple(design), PHI, x, y)
    return arcs


@dataclass(frozen=True)
class OrientationOptimum:
    """Best 1/kappa over theta at a batch of positions (shape ``S``).

    Attributes
    ----------
    modes : tuple of int            the working modes, in the order of axis -2.
    best : ndarray, shape S + (n_modes, 3)
        Best 1/kappa of (A_bar, B, K_bar) over reachable theta; NaN where no theta is reachable.
    theta : ndarray, shape S + (n_modes, 3)
        The orientation giving it, rad in [-pi, pi).
    at_edge : ndarray of bool, shape S + (n_modes, 3)
        The optimum lies at an end of a reachable arc (3-PRR: a leg perpendicular to its
        slider; 3-RRR: a leg's links aligned; 3-RPR: a leg at a joint limit).
    reachable : ndarray of bool, shape S   some orientation is reachable.
    method : str ("exact" or "grid");  n_theta : int (coarse grid size).
    """

    modes: tuple
    best: np.ndarray
    theta: np.ndarray
    at_edge: np.ndarray
    reachable: np.ndarray
    method: str
    n_theta: int

    def value(self, matrix: str, mode: int) -> np.ndarray:
        """Best 1/kappa of ``matrix`` ('A_bar', 'B' or 'K_bar') in working ``mode``, shape S."""
        return self.best[..., self.modes.index(mode), MATRICES.index(matrix)]

    def argbest(self, matrix: str, mode: int) -> np.ndarray:
        """Orientation (rad) giving the best 1/kappa of ``matrix`` in ``mode``, shape S."""
        return self.theta[..., self.modes.index(mode), MATRICES.index(matrix)]


def best_over_theta(design, x, y, modes=None, n_theta: int = 360,
                    method: str = "exact") -> OrientationOptimum:
    """Best inverse condition number over the orientation at positions (x, y).

    Parameters
    ----------
    design : Design, RPRDesign or RRRDesign
    x, y : array_like
        Positions of P, mm (broadcast together, shape S).
    modes : int or sequence of int, optional
        Working modes of the architecture; default: its first two (1 and 2; 3-RPR: 1).
    n_theta : int
        Number of theta samples on [-pi, pi) (the coarse grid of the exact
        method, or the whole sampling of the grid method); >= 8 for "exact", >= 1 for "grid".
    method : {"exact", "grid"}

    Returns
    -------
    OrientationOptimum
    """
    arch = architecture_of(design)
    checks.choice("method", method, ("exact", "grid"))
    n_theta_i = checks.integer("n_theta", n_theta, checks.N_THETA_MIN if method == "exact" else 1,
                               checks.N_THETA_MAX)
    modes_a = np.atleast_1d(arch.check_mode(arch.modes[:2] if modes is None else modes)).ravel()
    x = checks.coordinate("x", x)
    y = checks.coordinate("y", y)
    x, y = np.broadcast_arrays(x, y)
    shape = x.shape
    xs = np.ascontiguousarray(x.reshape(-1), dtype=np.float64)
    ys = np.ascontiguousarray(y.reshape(-1), dtype=np.float64)
    n = xs.size
    nm = modes_a.size
    signs = np.ascontiguousarray(MODES[modes_a - 1].astype(np.float64))
    best = np.empty((n, nm, 3))
    arg = np.empty((n, nm, 3))
    edge = np.empty((n, nm, 3), dtype=np.bool_)
    reach = np.empty(n, dtype=np.bool_)
    kernels(arch).optimum_many(geometry_tuple(design), PHI, xs, ys, signs, n_theta_i, method == "exact",
                              best, arg, edge, reach)
    # positions with a reachable arc but no reachable sample (grid method): report unreachable
    none = best[:, 0, 1] < 0.0
    reach &= ~none
    best[~reach] = np.nan
    arg[~reach] = np.nan
    edge[~reach] = False
    return OrientationOptimum(
        modes=tuple(int(m) for m in modes_a), best=best.reshape(shape + (nm, 3)),
        theta=arg.reshape(shape + (nm, 3)), at_edge=edge.reshape(shape + (nm, 3)),
        reachable=reach.reshape(shape), method=method, n_theta=n_theta_i,
    )
