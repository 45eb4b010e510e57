"""The arc-end peak of 1/kappa(A_bar) that a coarse theta sampling misses (notebook 06).

:func:`edge_peak_example` picks, on the grid of an exact :class:`prr3.Loci`, the
position where the paper protocol (theta every 15 degrees) loses most against
the exact optimum among the positions whose exact A_bar optimum lies at an end
of a reachable theta arc and whose arcs total at least ``min_arc`` (so that the
example is not a sliver next to the boundary).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .loci import Loci, compute_loci
from .orientation import MATRICES, reachable_theta_arcs

__all__ = ["EdgePeakExample", "edge_peak_example"]


@dataclass(frozen=True)
class EdgePeakExample:
    """The example position and what it shows.

    Attributes
    ----------
    x, y : float                   position, mm.
    arcs : ndarray, shape (k, 2)   reachable theta arcs there, rad.
    exact, sampled : dict          best 1/kappa of A_bar and K_bar, exact and by the protocol's samples.
    gap_at_edge, gap_elsewhere : float
        Mean A_bar gap (exact - sampled) over the grid positions whose exact optimum is at an
        arc end, and over the others.
    """

    x: float
    y: float
    arcs: np.ndarray
    exact: dict
    sampled: dict
    gap_at_edge: float
    gap_elsewhere: float


def edge_peak_example(exact: Loci, mode: int = 1, n_protocol: int = 24, min_arc: float = np.pi / 2) -> EdgePeakExample:
    """Choose the example position (see the module docstring) on the grid of ``exact``."""
    if exact.optimum.method != "exact" or mode not in exact.modes:
        raise ValueError(f"exact must be exact loci containing mode {mode}")
    d = exact.design
    pr = compute_loci(d, grid=exact.grid, n_theta=n_protocol, method="grid", modes=(mode,))
    X, Y = exact.grid.mesh()
    gap = exact.value("A_bar", mode) - pr.value("A_bar", mode)
    at_edge = exact.optimum.at_edge[..., exact.modes.index(mode), MATRICES.index("A_bar")]
    arc_total = np.zeros(X.shape)
    for k in np.flatnonzero(exact.reachable):
        arcs = reachable_theta_arcs(d, X.flat[k], Y.flat[k])
        arc_total.flat[k] = float(np.sum(arcs[:, 1] - arcs[:, 0]))
    cand = np.where(at_edge & (arc_total >= min_arc) & np.isfinite(gap), gap, -np.inf)
    if not np.isfinite(cand).any():            # another design: any arc-end optimum
        cand = np.where(at_edge & np.isfinite(gap), gap, -np.inf)
    k = int(np.argmax(cand))
    x0, y0 = float(X.flat[k]), float(Y.flat[k])
    fin = np.isfinite(gap)
    return EdgePeakExample(
        x=x0, y=y0, arcs=reachable_theta_arcs(d, x0, y0),
        exact={n: float(exact.value(n, mode).flat[k]) for n in ("A_bar", "K_bar")},
        sampled={n: float(pr.value(n, mode).flat[k]) for n in ("A_bar", "K_bar")},
        gap_at_edge=float(np.mean(gap[fin & at_edge])), gap_elsewhere=float(np.mean(gap[fin & ~at_edge])))
