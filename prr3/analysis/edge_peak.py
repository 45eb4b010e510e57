"""The arc-end peak of 1/kappa(A_bar) that a coarse theta sampling misses (notebook 06).

:func:`edge_peak_example` picks, on the grid of an exact :class:`prr3.Loci`, the
position where the paper protocol (theta every 15 degrees) loses most against
the exact optimum among the positions whose exact A_bar optimum lies at an end
of a reachable theta arc and whose arcs total at least ``min_arc`` (so that the
example is not a sliver next to the boundary).

What happens at an arc end depends on the architecture: :func:`arc_end_behaviour` finds
the leg that stops the arc there and how each 1/kappa approaches its end value.  3-PRR and
3-RRR: the arc ends at a serial singularity (m_i -> 0, like the square root of the distance
in theta), so B is singular and 1/kappa(A_bar) reaches the end with an infinite slope;
3-RPR: at a joint limit (rho_i = rho_min or rho_max) where B is regular and every 1/kappa
has a finite slope.  :func:`arc_end_fractions` gives how often the exact optimum lies at an
arc end.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import math

from ..motion.jacobians import inverse_conditions
from ..motion.kinematics import inverse_kinematics
from .loci import Loci, compute_loci
from .orientation import MATRICES, reachable_theta_arcs
from .singularities import serial_scale

__all__ = ["EdgePeakExample", "edge_peak_example", "ArcEnd", "arc_end_behaviour", "arc_end_fractions"]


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


@dataclass(frozen=True)
class ArcEnd:
    """One end of a reachable theta arc at a fixed position, and how 1/kappa behaves there.

    Attributes
    ----------
    theta : float     the arc end, rad in [-pi, pi).
    inward : int      +1 if the arc lies at larger theta (a lower end), -1 if at smaller (an upper end).
    leg : int         the leg (1..3) that cannot reach just beyond the end.
    q : float         that leg's actuated joint coordinate at the end (mm, or rad for revolute actuators).
    m : float         that leg's m_i (the diagonal entry of B) at the end (3-PRR, 3-RPR: mm; 3-RRR: mm^2).
    serial : bool     B is singular there: |m| <= 1e-3 of the architecture's largest |m_i|
                      (:func:`prr3.analysis.singularities.serial_scale`); never for the 3-RPR.
    values : dict     1/kappa of A_bar, B, K_bar at the end (``inset`` inside it).
    exponent : dict   local exponent p of |f(end) - f(end - delta)| ~ delta^p, per matrix: 0.5 for a
                      square-root end (infinite slope), 1 for a finite non-zero slope.
    """

    theta: float
    inward: int
    leg: int
    q: float
    m: float
    serial: bool
    values: dict
    exponent: dict


def arc_end_behaviour(design, x: float, y: float, theta: float, mode: int,
                      deltas=(1e-6, 1e-4), inset: float = 1e-12) -> ArcEnd:
    """What happens at the reachable-arc end nearest ``theta`` (rad) at the position (x, y) (mm).

    The end's leg is the one whose joint is undetermined (NaN) 1e-9 rad beyond the end; the
    values are taken ``inset`` rad inside the end (the end itself may be unreachable by
    round-off) and at ``deltas`` rad (two, increasing) inside, which give the exponent
    p = log(g2 / g1) / log(delta2 / delta1) with g = |f(end) - f(end - delta)|.  Any architecture.

    Returns
    -------
    ArcEnd

    Raises
    ------
    ValueError
        If no orientation is reachable at (x, y) or every one is (no arc end).
    """
    arcs = reachable_theta_arcs(design, x, y)
    if arcs.shape[0] == 0 or arcs[0, 1] - arcs[0, 0] >= 2 * np.pi - 1e-12:
        raise ValueError(f"position ({x}, {y}) has no reachable arc end")
    t = float(theta)
    ends = [(a, +1) for a in arcs[:, 0]] + [(b, -1) for b in arcs[:, 1]]
    end, inward = min(ends, key=lambda e: abs(math.remainder(e[0] - t, 2 * np.pi)))
    end = float(end)
    outside = inverse_kinematics(design, x, y, end - inward * 1e-9, mode)
    leg = int(np.flatnonzero(~np.isfinite(outside.q))[0]) if not bool(outside.reachable) else \
        int(np.argmin(np.abs(inverse_kinematics(design, x, y, end + inward * inset, mode).m)))
    d1, d2 = (float(v) for v in deltas)
    th = end + inward * np.array([inset, d1, d2])
    c = inverse_conditions(design, x, y, th, mode)
    ik = inverse_kinematics(design, x, y, th[0], mode)
    vals, expo = {}, {}
    for name in MATRICES:
        f = np.asarray(getattr(c, name), dtype=float)
        g1, g2 = abs(f[1] - f[0]), abs(f[2] - f[0])
        vals[name] = float(f[0])
        expo[name] = float(np.log(g2 / g1) / np.log(d2 / d1)) if g1 > 0 and g2 > 0 else float("nan")
    scale = serial_scale(design)
    m = float(ik.m[leg])
    return ArcEnd(theta=float((end + np.pi) % (2 * np.pi) - np.pi), inward=int(inward), leg=leg + 1,
                  q=float(ik.q[leg]), m=m, serial=bool(scale is not None and abs(m) <= 1e-3 * scale),
                  values=vals, exponent=expo)


def arc_end_fractions(exact: Loci, mode: int = 1) -> dict:
    """``{matrix: fraction}``: of the reachable grid nodes of the exact loci ``exact``, the fraction
    whose best orientation for ``matrix`` in ``mode`` lies at an end of a reachable arc."""
    if exact.optimum.method != "exact" or mode not in exact.modes:
        raise ValueError(f"exact must be exact loci containing mode {mode}")
    k = exact.modes.index(mode)
    reach = exact.reachable
    return {n: float(np.mean(exact.optimum.at_edge[..., k, q][reach])) for q, n in enumerate(MATRICES)}
