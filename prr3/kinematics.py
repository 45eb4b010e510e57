"""Inverse kinematics of the 3-PRR manipulator in its eight working modes.

Leg i (eqs. 1-4, 8):  C_i = P + r (cos(theta + phi_i), sin(theta + phi_i)),
B_i = A_i + rho_i alpha_i with |C_i - B_i| = l.  Writing ``s_i`` and ``h_i`` for
the components of ``C_i - A_i`` along ``alpha_i`` and along the inward normal
``n_i = E alpha_i``, the two solutions are

    m_i = (c_i - b_i)^T alpha_i = sigma_i sqrt(l^2 - h_i^2),   rho_i = s_i - m_i,

with sigma_i = +1 or -1: the sign of m_i is the branch, and the sign vector
(sigma_1, sigma_2, sigma_3) is the working mode.  A pose is reachable iff
|h_i| <= l for every leg (C_i within l of its prismatic line).

Working modes are numbered 1..8 as (+,+,+), (-,+,+), (+,-,+), (+,+,-),
(-,-,-), (+,-,-), (-,+,-), (-,-,+): mode k + 4 is the sign reverse of mode k.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from .design import PHI, Design

__all__ = ["MODES", "mode_signs", "check_mode", "InverseKinematics", "inverse_kinematics"]

#: Sign vectors (sign m_1, sign m_2, sign m_3) of working modes 1..8 (row k-1 is mode k).
MODES = np.array(
    [[1, 1, 1], [-1, 1, 1], [1, -1, 1], [1, 1, -1],
     [-1, -1, -1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]],
    dtype=np.int64,
)
MODES.setflags(write=False)


def check_mode(mode) -> np.ndarray:
    """Validate working-mode numbers; return them as an int array.

    Raises
    ------
    ValueError
        If a mode is not an integer in 1..8.
    """
    a = np.asarray(mode)
    if a.dtype.kind == "f":
        if not np.all(np.isfinite(a)) or not np.all(a == np.round(a)):
            raise ValueError(f"mode must be an integer working mode in 1..8, got {mode!r}")
        a = a.astype(np.int64)
    if a.dtype.kind not in "iu" or a.size == 0 or np.any((a < 1) | (a > 8)):
        raise ValueError(f"mode must be an integer working mode in 1..8, got {mode!r}")
    return a.astype(np.int64)


def mode_signs(mode) -> np.ndarray:
    """Sign vectors of working modes, shape ``np.shape(mode) + (3,)``."""
    return MODES[check_mode(mode) - 1]


def check_finite(name: str, value) -> np.ndarray:
    """Return ``value`` as a float array; ValueError naming it if not finite."""
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a finite number, got {value!r}") from None
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite (-inf < {name} < inf), got {value!r}")
    return a


@njit(cache=True, inline="always")
def leg(ax, ay, ux, uy, r, l, x, y, ex, ey, sign):
    """Inverse kinematics of one leg at one pose (the single copy of the formula).

    Parameters
    ----------
    ax, ay : A_i, mm.      ux, uy : alpha_i (unit).      r, l : mm.
    x, y : P, mm.          ex, ey : (cos, sin)(theta + phi_i).      sign : +-1.

    Returns
    -------
    disc : l^2 - h_i^2 (mm^2); the leg is reachable iff disc >= 0.
    s, h : components of C_i - A_i along alpha_i and along n_i = E alpha_i, mm.
    cx, cy : C_i, mm.
    The caller forms m_i = sign sqrt(disc), rho_i = s - m_i,
    l_i = m_i alpha_i + h n_i and k_i = r (l_x ey - l_y ex)  (eq. 8b).
    """
    cx = x + r * ex
    cy = y + r * ey
    dx = cx - ax
    dy = cy - ay
    s = dx * ux + dy * uy
    h = dy * ux - dx * uy
    return l * l - h * h, s, h, cx, cy


@njit(cache=True, inline="always")
def leg_m(disc, sign):
    """m_i = sign sqrt(l^2 - h_i^2) (eq. 8c); 0 where disc <= 0 (the leg perpendicular to its slider)."""
    return sign * math.sqrt(disc) if disc > 0.0 else 0.0


@njit(cache=True, inline="always")
def leg_rows_m(m, h, ux, uy, r, ex, ey):
    """l_i = c_i - b_i and k_i (eqs. 8a, 8b) from m_i and h_i."""
    lx = m * ux - h * uy
    ly = m * uy + h * ux
    # k_i = l_i^T E (p - c_i) with p - c_i = -r e:  E(p - c) = r (ey, -ex)
    k = r * (lx * ey - ly * ex)
    return lx, ly, k


@njit(cache=True, inline="always")
def leg_rows(disc, h, ux, uy, r, ex, ey, sign):
    """m_i, l_i = c_i - b_i and k_i (eqs. 8a-8c) from a leg's solution (disc >= 0)."""
    m = leg_m(disc, sign)
    lx, ly, k = leg_rows_m(m, h, ux, uy, r, ex, ey)
    return m, lx, ly, k


@njit(cache=True)
def _ik_loop(A, alpha, phi, r, l, x, y, th, signs, rho, m, b, c, lvec, k, reach):
    n = x.shape[0]
    for j in range(n):
        ok = True
        for i in range(3):
            ex = math.cos(th[j] + phi[i])
            ey = math.sin(th[j] + phi[i])
            disc, s, h, cx, cy = leg(A[i, 0], A[i, 1], alpha[i, 0], alpha[i, 1],
                                     r, l, x[j], y[j], ex, ey, signs[j, i])
            c[j, i, 0] = cx
            c[j, i, 1] = cy
            if disc < 0.0:
                ok = False
                rho[j, i] = np.nan
                m[j, i] = np.nan
                b[j, i, 0] = np.nan
                b[j, i, 1] = np.nan
                lvec[j, i, 0] = np.nan
                lvec[j, i, 1] = np.nan
                k[j, i] = np.nan
                continue
            mi, lx, ly, ki = leg_rows(disc, h, alpha[i, 0], alpha[i, 1], r, ex, ey, signs[j, i])
            rho[j, i] = s - mi
            m[j, i] = mi
            b[j, i, 0] = A[i, 0] + (s - mi) * alpha[i, 0]
            b[j, i, 1] = A[i, 1] + (s - mi) * alpha[i, 1]
            lvec[j, i, 0] = lx
            lvec[j, i, 1] = ly
            k[j, i] = ki
        reach[j] = ok


@dataclass(frozen=True)
class InverseKinematics:
    """Inverse-kinematic solution at a batch of poses in given working modes.

    Attributes (``S`` is the broadcast shape of x, y, theta and mode)
    ----------
    design : Design
    x, y, theta : ndarray, shape S        pose: P (mm) and orientation (rad).
    mode : ndarray of int, shape S        working mode 1..8.
    reachable : ndarray of bool, shape S  every leg can reach its C_i.
    rho : ndarray, shape S + (3,)         joint displacements rho_i, mm (NaN if that leg cannot reach).
    m : ndarray, shape S + (3,)           m_i = (c_i - b_i)^T alpha_i, mm (eq. 8c).
    k : ndarray, shape S + (3,)           k_i = (c_i - b_i)^T E (p - c_i), mm^2 (eq. 8b).
    B, C : ndarray, shape S + (3, 2)      points B_i and C_i, mm.
    l_vec : ndarray, shape S + (3, 2)     l_i = c_i - b_i, mm (eq. 8a).
    """

    design: Design
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    mode: np.ndarray
    reachable: np.ndarray
    rho: np.ndarray
    m: np.ndarray
    k: np.ndarray
    B: np.ndarray
    C: np.ndarray
    l_vec: np.ndarray

    @property
    def P(self) -> np.ndarray:
        """Operation point P, shape S + (2,), mm."""
        return np.stack([self.x, self.y], axis=-1)


def inverse_kinematics(design: Design, x, y, theta, mode) -> InverseKinematics:
    """Solve the inverse kinematics at poses (x, y, theta) in working modes.

    Parameters
    ----------
    design : Design
    x, y : array_like
        Position of P, mm.
    theta : array_like
        Platform orientation, rad (theta = 0: platform parallel to the base).
    mode : int or array_like of int
        Working mode(s) 1..8 (see :data:`MODES`).  All four broadcast together.

    Returns
    -------
    InverseKinematics
        Unreachable poses are marked in ``reachable`` (their unreachable legs
        carry NaN), not raised as errors.
    """
    if not isinstance(design, Design):
        raise TypeError(f"design must be a prr3.Design, got {type(design).__name__}")
    x = check_finite("x", x)
    y = check_finite("y", y)
    theta = check_finite("theta", theta)
    mode = check_mode(mode)
    x, y, theta, mode = np.broadcast_arrays(x, y, theta, mode)
    shape = x.shape
    n = x.size
    signs = np.ascontiguousarray(MODES[mode.reshape(-1) - 1].astype(np.float64))
    rho = np.empty((n, 3))
    m = np.empty((n, 3))
    k = np.empty((n, 3))
    b = np.empty((n, 3, 2))
    c = np.empty((n, 3, 2))
    lv = np.empty((n, 3, 2))
    reach = np.empty(n, dtype=np.bool_)
    _ik_loop(np.ascontiguousarray(design.A), np.ascontiguousarray(design.alpha), PHI,
             design.r, design.l,
             np.ascontiguousarray(x.reshape(-1)), np.ascontiguousarray(y.reshape(-1)),
             np.ascontiguousarray(theta.reshape(-1)), signs, rho, m, b, c, lv, k, reach)
    return InverseKinematics(
        design=design, x=x.copy(), y=y.copy(), theta=theta.copy(), mode=mode.copy(),
        reachable=reach.reshape(shape), rho=rho.reshape(shape + (3,)), m=m.reshape(shape + (3,)),
        k=k.reshape(shape + (3,)), B=b.reshape(shape + (3, 2)), C=c.reshape(shape + (3, 2)),
        l_vec=lv.reshape(shape + (3, 2)),
    )
