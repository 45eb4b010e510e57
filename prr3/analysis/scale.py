"""What the condition number does not see: the scale of B near the workspace vertices.

1/kappa(B) = min|m_i| / max|m_i| is a ratio: it is 1 whenever the three legs
make the same angle with their sliders, however small m_i = (c_i - b_i)^T alpha_i
is.  Near a vertex of the workspace only a sliver of theta is reachable and all
three legs are nearly perpendicular to their sliders (|m_i| << l), so the joint
rates needed for a given platform velocity, rho_dot = B^-1 A t, are large, yet
1/kappa(B) can be close to 1.  :func:`scale_case` puts the two side by side.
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
    m : ndarray, shape (3,)      m_i there, mm (|m_i| = l: leg along its slider, at best).
    rate_gain : float            ||B^-1|| = 1 / min|m_i|, 1/mm: the largest joint rate per unit
                                 of the leg-end speed along the leg's normal.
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


def scale_case(design: Design, x: float, y: float, mode: int = 1) -> ScaleCase:
    """The best-B orientation at (x, y) mm (exact optimiser), its 1/kappa values and |m_i|."""
    check_mode(mode)
    opt = best_over_theta(design, x, y, modes=int(mode), n_theta=360, method="exact")
    if not bool(opt.reachable):
        raise ValueError(f"position (x={x}, y={y}) mm is outside the workspace")
    t = float(opt.argbest("B", int(mode)))
    arcs = reachable_theta_arcs(design, x, y)
    c = inverse_conditions(design, x, y, t, int(mode))
    m = np.array(jacobians(design, x, y, t, int(mode)).ik.m, dtype=float)
    return ScaleCase(x=float(x), y=float(y), arc_width=float(np.sum(arcs[:, 1] - arcs[:, 0])), theta=t,
                     inverse_condition_B=float(c.B), inverse_condition_A_bar=float(c.A_bar),
                     inverse_condition_K_bar=float(c.K_bar), m=m, rate_gain=float(1.0 / np.min(np.abs(m))))


def workspace_extent(design: Design, direction: float) -> float:
    """Distance from O to the workspace boundary along the ray of angle ``direction`` (rad), mm.

    Bisection (brentq on the total reachable arc width, which falls to 0 at the boundary).
    """
    u = np.array([math.cos(direction), math.sin(direction)])

    def width(s):
        arcs = reachable_theta_arcs(design, *(s * u))
        return float(np.sum(arcs[:, 1] - arcs[:, 0])) if len(arcs) else -1.0

    s_max = design.R + design.r + design.l
    ss = np.linspace(0.0, s_max, 401)
    w = np.array([width(s) for s in ss])
    k = int(np.flatnonzero(w <= 0)[0])
    return float(brentq(lambda s: width(s) if width(s) > 0 else -1.0, ss[k - 1], ss[k], xtol=1e-9))
