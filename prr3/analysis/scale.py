"""What the condition number does not see: the scale of B near the workspace vertices.

1/kappa(B) = min|m_i| / max|m_i| is a ratio: it is 1 whenever the three legs
make the same angle with their sliders, however small m_i = (c_i - b_i)^T alpha_i
is.  Near a vertex of the workspace only a sliver of theta is reachable and all
three legs are nearly perpendicular to their sliders (|m_i| << l), so the joint
rates needed for a given platform velocity, rho_dot = B^-1 A t, are large, yet
1/kappa(B) can be close to 1.  :func:`scale_case` puts the two side by side.

Both functions take a design of any architecture (the m_i are then those of its
B = diag(m_i): mm^2 for the 3-RRR, the leg lengths rho_i for the 3-RPR).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from ..arch.design import Design
from ..motion.jacobians import inverse_conditions, jacobians
from ..motion.kinematics import check_mode
from .orientation import best_over_theta, reachable_theta_arcs

__all__ = ["ScaleCase", "scale_case", "workspace_extent"]


@dataclass(frozen=True)
class ScaleCase:
    """The best orientation for B at one position, with the scale that kappa drops.

    Attributes
    ----------
    x, y : float                 position, mm.
    arc_width : float            total width of the reachable theta arcs, rad.
    theta : float                orientation of the best 1/kappa(B), rad.
    inverse_condition_B, inverse_condition_A_bar, inverse_condition_K_bar : float   there.
    m : ndarray, shape (3,)      m_i there, mm (3-PRR: |m_i| = l: leg along its slider, at best;
                                 3-RRR: mm^2; 3-RPR: rho_i, mm).
    rate_gain : float            ||B^-1|| = 1 / min|m_i|, 1/mm (3-RRR: 1/mm^2): the largest joint
                                 rate per unit of the leg-end speed along the leg's normal.
    """

    x: float
    y: float
    arc_width: float
    theta: float
    inverse_condition_B: float
    inverse_condition_A_bar: float
    inverse_condition_K_bar: float
    m: np.ndarray
    rate_gain: float


def _inside_arcs(t: float, arcs: np.ndarray, inset: float = 1e-12) -> float:
    """``t`` (rad) moved into the nearest reachable arc of ``arcs`` (shape (n, 2)), at least ``inset``
    rad inside its ends, and wrapped to [-pi, pi): an optimum at an arc end (a 3-RPR leg at a joint
    limit) is then evaluated as reachable."""
    best_d, best_v = math.inf, t
    for a, b in arcs:
        for v in (t - 2 * math.pi, t, t + 2 * math.pi):
            w = min(max(v, a + inset), b - inset) if b - a > 2 * inset else 0.5 * (a + b)
            if abs(w - v) < best_d:
                best_d, best_v = abs(w - v), w
    return float(np.mod(best_v + math.pi, 2 * math.pi) - math.pi)


def scale_case(design: Design, x: float, y: float, mode: int = 1) -> ScaleCase:
    """The best-B orientation at (x, y) mm (exact optimiser), its 1/kappa values and |m_i|.

    Parameters
    ----------
    design : a prr3 design (any architecture).
    x, y : float    position of P, mm.
    mode : int      a working mode of the design's architecture.

    Returns
    -------
    ScaleCase

    Raises
    ------
    ValueError
        If the position is outside the workspace.
    """
    check_mode(mode, design)
    opt = best_over_theta(design, x, y, modes=int(mode), n_theta=360, method="exact")
    if not bool(opt.reachable):
        raise ValueError(f"position (x={x}, y={y}) mm is outside the workspace")
    t = float(opt.argbest("B", int(mode)))
    arcs = reachable_theta_arcs(design, x, y)
    if bool(opt.at_edge[..., 0, 1]):   # the optimum of B at an arc end (B regular there: 3-RPR)
        t = _inside_arcs(t, arcs)
    c = inverse_conditions(design, x, y, t, int(mode))
    m = np.array(jacobians(design, x, y, t, int(mode)).ik.m, dtype=float)
    return ScaleCase(x=float(x), y=float(y), arc_width=float(np.sum(arcs[:, 1] - arcs[:, 0])), theta=t,
                     inverse_condition_B=float(c.B), inverse_condition_A_bar=float(c.A_bar),
                     inverse_condition_K_bar=float(c.K_bar), m=m, rate_gain=float(1.0 / np.min(np.abs(m))))


def workspace_extent(design: Design, direction: float) -> float:
    """Distance from O to the workspace boundary along the ray of angle ``direction`` (rad), mm.

    The first point of the ray where no orientation is reachable, searched over the
    architecture's extent (:attr:`prr3.arch.Architecture.extent`; 3-PRR: R + r + l) on 401
    points, then by bisection (brentq on the total reachable arc width, which falls to 0 at the
    boundary), to 1e-9 mm.

    Raises
    ------
    ValueError
        If O itself is outside the workspace (the ray starts outside it).
    """
    u = np.array([math.cos(direction), math.sin(direction)])

    def width(s):
        arcs = reachable_theta_arcs(design, *(s * u))
        return float(np.sum(arcs[:, 1] - arcs[:, 0])) if len(arcs) else -1.0

    s_max = design.architecture.extent(design)
    ss = np.linspace(0.0, s_max, 401)
    w = np.array([width(s) for s in ss])
    out = np.flatnonzero(w <= 0)
    if out.size == 0 or out[0] == 0:
        raise ValueError(f"no workspace boundary within {s_max:g} mm of O along the ray" if out.size == 0
                         else f"O is outside the workspace of {design}: the ray from O starts outside it")
    k = int(out[0])
    return float(brentq(lambda s: width(s) if width(s) > 0 else -1.0, ss[k - 1], ss[k], xtol=1e-9))
