"""Isotropy and the characteristic length (sections 3.3, 3.4; eqs. 9-10).

With the project's conventions the isotropic pose is P = O, theta = pi/3: C_i
then lies on the i-th side, so every leg can be collinear with its slider
(gamma = angle B_i C_i P = pi/2) and, for r = R/2, C_i is the side midpoint.
At P = O, by the three-fold symmetry, A_bar A_bar^T is circulant for every
theta; the off-diagonal terms (eqs. 9d-f) vanish iff

    L^2 = -k_i k_j / (l_i^T l_j) = 2 r^2 sin^2(gamma),  i.e.  L = sqrt(2) r |sin gamma|.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import optimize

from .conditioning import inverse_condition
from .design import Design
from .jacobians import jacobians
from .kinematics import check_mode

__all__ = ["ISOTROPIC_THETA", "characteristic_length", "isotropic_pose", "gamma_angles",
           "CharacteristicLengthFit", "fit_characteristic_length", "IsotropySearch", "isotropy_search"]

#: Orientation of the isotropic pose at P = O, rad.
ISOTROPIC_THETA = math.pi / 3


def characteristic_length(r, gamma=math.pi / 2):
    """Closed form L = sqrt(2) r |sin gamma| (section 3.4), mm.

    The paper writes sin gamma; a length needs its absolute value.
    """
    return math.sqrt(2.0) * np.asarray(r, dtype=float) * np.abs(np.sin(gamma))


def isotropic_pose(design: Design) -> tuple:
    """The isotropic pose (x, y, theta) = (0, 0, pi/3) in mm, mm, rad (every working mode)."""
    return (0.0, 0.0, ISOTROPIC_THETA)


def gamma_angles(design: Design, x, y, theta, mode) -> np.ndarray:
    """gamma_i = angle B_i C_i P (eq. 8d) in [0, pi], rad; shape S + (3,)."""
    J = jacobians(design, x, y, theta, mode)
    u = -J.ik.l_vec  # C_i -> B_i
    v = J.ik.P[..., None, :] - J.ik.C  # C_i -> P
    cosg = np.sum(u * v, axis=-1) / (np.linalg.norm(u, axis=-1) * np.linalg.norm(v, axis=-1))
    return np.arccos(np.clip(cosg, -1.0, 1.0))


def _kappa_A_bar(design: Design, x, y, theta, mode, L):
    J = jacobians(design.replace(L=L), x, y, theta, mode)
    if not bool(np.all(J.ik.reachable)):
        return np.inf
    ic = float(inverse_condition(J.A_bar))
    return np.inf if ic <= 0 else 1.0 / ic


@dataclass(frozen=True)
class CharacteristicLengthFit:
    """L minimising kappa(A_bar) at a fixed pose, and the closed form to compare.

    Attributes: L (mm, numerical), L_closed_form (mm), kappa (at L), gamma (rad, per leg).
    """

    L: float
    L_closed_form: float
    kappa: float
    gamma: np.ndarray


def fit_characteristic_length(design: Design, x=0.0, y=0.0, theta=ISOTROPIC_THETA, mode=1,
                              bounds=None) -> CharacteristicLengthFit:
    """Minimise kappa(A_bar) over L at one pose (scipy bounded scalar search)."""
    check_mode(mode)
    if bounds is None:
        bounds = (1e-3 * design.r, 10.0 * design.r)
    res = optimize.minimize_scalar(lambda L: _kappa_A_bar(design, x, y, theta, mode, L),
                                   bounds=bounds, method="bounded",
                                   options={"xatol": 1e-10 * design.r})
    g = gamma_angles(design, x, y, theta, mode)
    return CharacteristicLengthFit(L=float(res.x), L_closed_form=float(characteristic_length(design.r, g[0])),
                                   kappa=float(res.fun), gamma=g)


@dataclass(frozen=True)
class IsotropySearch:
    """Result of minimising kappa(A_bar) over L and the posture (x, y, theta).

    Attributes: x, y (mm), theta (rad), L (mm), kappa, gamma (rad, per leg),
    L_closed_form (sqrt(2) r |sin gamma_1|, mm).
    """

    x: float
    y: float
    theta: float
    L: float
    kappa: float
    gamma: np.ndarray
    L_closed_form: float


def isotropy_search(design: Design, start=(5.0, -5.0, ISOTROPIC_THETA + 0.05, None), mode=1) -> IsotropySearch:
    """Minimise kappa(A_bar) jointly over (x, y, theta, L) from ``start`` (Nelder-Mead, then polish).

    ``start`` = (x mm, y mm, theta rad, L mm or None for 1.3 r).
    """
    check_mode(mode)
    x0, y0, t0, L0 = start
    L0 = 1.3 * design.r if L0 is None else L0
    s = design.r

    def f(z):
        x, y, t, logL = z
        return _kappa_A_bar(design, x * s, y * s, t, mode, s * math.exp(logL))

    z0 = np.array([x0 / s, y0 / s, t0, math.log(L0 / s)])
    res = optimize.minimize(f, z0, method="Nelder-Mead",
                            options={"xatol": 1e-12, "fatol": 1e-15, "maxiter": 20000, "maxfev": 40000})
    res = optimize.minimize(f, res.x, method="Nelder-Mead",
                            options={"xatol": 1e-13, "fatol": 1e-16, "maxiter": 20000, "maxfev": 40000})
    x, y, t, logL = res.x
    x, y, L = x * s, y * s, s * math.exp(logL)
    g = gamma_angles(design, x, y, t, mode)
    return IsotropySearch(x=float(x), y=float(y), theta=float(t), L=float(L), kappa=float(res.fun),
                          gamma=g, L_closed_form=float(characteristic_length(design.r, g[0])))
