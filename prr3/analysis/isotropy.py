"""Isotropy and the characteristic length (sections 3.3, 3.4; eqs. 9-10).

With the project's conventions the isotropic pose is P = O, theta = pi/3: C_i
then lies on the perpendicular from O to the i-th side, at its midpoint when
r = R/2.  Two conditions must not be confused there:

* gamma = angle B_i C_i P = pi/2 (leg perpendicular to PC_i) is what makes L = sqrt(2) r;
* a leg collinear with its slider (m_i = +-l, as far as possible from the serial
  singularity m_i = 0) needs C_i on the slider's line.

At theta = pi/3 both hold only because r = R/2 puts C_i on the side.

At P = O, in working modes 1 and 5 (all legs on the same side), A_bar A_bar^T is
circulant for every theta by the three-fold symmetry; its off-diagonal terms
(eqs. 9d-f) vanish iff

    L^2 = -k_i k_j / (l_i^T l_j) = 2 r^2 sin^2(gamma),  i.e.  L = sqrt(2) r |sin gamma|.

So for a given L there are several isotropic orientations (the paper's "several
isotropic configurations whereas L is unique"): :func:`isotropic_orientations`
finds them all.  With L = sqrt(2) r they are the orientations where
gamma = pi/2 or 3 pi/2 (signed angle, :func:`gamma_angles` with ``signed=True``):
the paper's gamma in [0, 2 pi] and its "two values of gamma" with one L.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import optimize

from ..engine.conditioning import inverse_condition
from ..arch.design import Design
from ..motion.jacobians import inverse_conditions, jacobians
from ..motion.kinematics import check_mode

__all__ = ["ISOTROPIC_THETA", "characteristic_length", "isotropic_pose", "gamma_angles",
           "CharacteristicLengthFit", "fit_characteristic_length", "IsotropySearch", "isotropy_search",
           "IsotropicOrientation", "isotropic_orientations"]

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


def gamma_angles(design: Design, x, y, theta, mode, signed: bool = False) -> np.ndarray:
    """gamma_i = angle B_i C_i P (eq. 8d), rad; shape S + (3,).

    ``signed=False``: the unsigned angle in [0, pi].  ``signed=True``: the angle
    from C_i->B_i to C_i->P, counter-clockwise, in [0, 2 pi) (the paper's
    gamma in [0, 2 pi]); sin of it is then negative when the leg lies on the
    other side of PC_i, and a pose with gamma = 3 pi/2 has the same L as one
    with gamma = pi/2.
    """
    J = jacobians(design, x, y, theta, mode)
    u = -J.ik.l_vec  # C_i -> B_i
    v = J.ik.P[..., None, :] - J.ik.C  # C_i -> P
    if signed:
        ang = np.arctan2(u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0], np.sum(u * v, axis=-1))
        return np.mod(ang, 2.0 * math.pi)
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


@dataclass(frozen=True)
class IsotropicOrientation:
    """One isotropic orientation at a position, for the design's L.

    Attributes
    ----------
    mode : int                   working mode.
    theta : float                orientation, rad in [-pi, pi).
    inverse_condition_A_bar, inverse_condition_K_bar : float   1/kappa there (1 = isotropic).
    gamma : ndarray, shape (3,)  signed gamma_i in [0, 2 pi), rad (:func:`gamma_angles`).
    det_A : float                det A, mm^4 (its sign says which aspect the pose is in).
    m : ndarray, shape (3,)      m_i, mm (3-PRR: |m_i| = l is a leg along its slider; 3-RRR: mm^2).
    """

    mode: int
    theta: float
    inverse_condition_A_bar: float
    inverse_condition_K_bar: float
    gamma: np.ndarray
    det_A: float
    m: np.ndarray


def isotropic_orientations(design: Design, mode=1, x: float = 0.0, y: float = 0.0,
                           n_theta: int = 7200, tol: float = 1e-9, matrix: str = "A_bar",
                           L: float | None = None) -> tuple:
    """Every orientation at P = (x, y) where A_bar (or K_bar) is isotropic for the design's L.

    Samples 1/kappa(``matrix``) on ``n_theta`` orientations of [-pi, pi), keeps the
    local maxima above 0.99 and refines each by a bounded scalar search
    (scipy); a maximum is kept if 1/kappa >= 1 - ``tol`` there.  The
    peak at an isotropic orientation is a cusp (1/kappa falls off linearly), so
    a sampling with ``n_theta`` >= 3600 cannot step over it.

    Parameters
    ----------
    design : Design, RPRDesign or RRRDesign
    mode : int     working mode of the design's architecture (3-PRR: 1..8).
    x, y : float   position of P, mm.
    n_theta : int  coarse samples on [-pi, pi), >= 360.
    tol : float    accepted distance of 1/kappa from 1.
    matrix : str   ``"A_bar"`` (the default; for the 3-PRR at P = O, where all |m_i| are
                   equal, the same as K_bar) or ``"K_bar"`` (the isotropy of
                   K_bar = B^-1 A_bar, the definition for any architecture).
    L : float, optional   normalising length, mm (default: the design's own).

    Returns
    -------
    tuple of IsotropicOrientation, sorted by theta (empty if there is none).
    """
    check_mode(mode, design)
    mode = int(mode)
    n_theta = int(n_theta)
    if n_theta < 360:
        raise ValueError(f"n_theta must be an integer >= 360, got {n_theta!r}")
    if matrix not in ("A_bar", "K_bar"):
        raise ValueError(f"matrix must be 'A_bar' or 'K_bar', got {matrix!r}")
    if L is not None:
        design = design.replace(L=float(L))
    th = -math.pi + 2.0 * math.pi * np.arange(n_theta) / n_theta
    a = np.nan_to_num(getattr(inverse_conditions(design, x, y, th, mode), matrix), nan=-1.0)
    prev, nxt = np.roll(a, 1), np.roll(a, -1)          # the samples are cyclic
    cand = np.flatnonzero((a >= prev) & (a >= nxt) & (a > 0.99))
    dth = 2.0 * math.pi / n_theta
    found = []
    for j in cand:
        def f(t):
            v = getattr(inverse_conditions(design, x, y, t, mode), matrix)
            return 2.0 if not np.isfinite(v) else -float(v)
        res = optimize.minimize_scalar(f, bounds=(th[j] - dth, th[j] + dth), method="bounded",
                                       options={"xatol": 1e-13})
        t = float(np.mod(res.x + math.pi, 2.0 * math.pi) - math.pi)
        if -res.fun < 1.0 - tol or any(abs(math.remainder(t - o, 2.0 * math.pi)) < 2 * dth for o in found):
            continue
        found.append(t)
    out = []
    for t in sorted(found):
        c = inverse_conditions(design, x, y, t, mode)
        J = jacobians(design, x, y, t, mode)
        out.append(IsotropicOrientation(
            mode=mode, theta=t, inverse_condition_A_bar=float(c.A_bar),
            inverse_condition_K_bar=float(c.K_bar),
            gamma=gamma_angles(design, x, y, t, mode, signed=True), det_A=float(J.det_A),
            m=np.array(J.ik.m, dtype=float)))
    return tuple(out)
