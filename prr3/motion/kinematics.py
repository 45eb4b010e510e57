"""Inverse kinematics of every architecture, in all its working modes (array API).

A working mode is the sign vector of (m_1, m_2, m_3) (``m_i`` the diagonal of B),
numbered 1..8 as (+,+,+), (-,+,+), (+,-,+), (+,+,-), (-,-,-), (+,-,-), (-,+,-),
(-,-,+): mode k + 4 is the sign reverse of mode k.  Each architecture says which of
them it has (3-PRR and 3-RRR: all eight; 3-RPR: mode 1).  The legs are solved by the
architecture's compiled leg function (:mod:`prr3.arch`), the one copy of its formula,
shared with the loci engine.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import checks
from ..arch import MODES, architecture_of, geometry_tuple
from ..arch.design import PHI
from ..engine.kernels import kernels

__all__ = ["MODES", "mode_signs", "mode_of_signs", "check_mode", "InverseKinematics", "inverse_kinematics"]


def check_mode(mode, design=None) -> np.ndarray:
    """Validate working-mode numbers (for ``design``'s architecture; default 3-PRR, 1..8).

    Raises
    ------
    ValueError
        If a mode is not an integer working mode of the architecture.
    """
    from ..arch import get
    arch = get("3-PRR") if design is None else architecture_of(design)
    return arch.check_mode(mode)


def mode_signs(mode) -> np.ndarray:
    """Sign vectors of working modes, shape ``np.shape(mode) + (3,)``."""
    return MODES[check_mode(mode) - 1]


def check_finite(name: str, value) -> np.ndarray:
    """Return ``value`` as a float array; ValueError naming it if not finite (see :mod:`prr3.checks`)."""
    return checks.finite(name, value)


@dataclass(frozen=True)
class InverseKinematics:
    """Inverse-kinematic solution at a batch of poses in given working modes.

    Attributes (``S`` is the broadcast shape of x, y, theta and mode)
    ----------
    design : a prr3 design (its architecture: ``design.architecture``)
    x, y, theta : ndarray, shape S        pose: P (mm) and orientation (rad).
    mode : ndarray of int, shape S        working mode.
    reachable : ndarray of bool, shape S  every leg can reach its C_i.
    q : ndarray, shape S + (3,)           actuated joint coordinates q_i (mm, or rad in
                                          (-pi, pi] for revolute actuators); NaN if that leg
                                          cannot reach.
    m : ndarray, shape S + (3,)           m_i, the diagonal of B, mm (3-PRR: (c_i - b_i)^T alpha_i,
                                          eq. 8c; 3-RRR: mm^2).
    w : ndarray, shape S + (3, 2)         w_i, the rows' first two entries (3-PRR, 3-RRR:
                                          c_i - b_i, eq. 8a; 3-RPR: c_i - a_i), mm.
    k : ndarray, shape S + (3,)           k_i = -w_i^T E (c_i - p), mm^2 (eq. 8b).
    B, C : ndarray, shape S + (3, 2)      points B_i (= C_i - w_i; 3-RPR: A_i) and C_i, mm.
    """

    design: object
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    mode: np.ndarray
    reachable: np.ndarray
    q: np.ndarray
    m: np.ndarray
    w: np.ndarray
    k: np.ndarray
    B: np.ndarray
    C: np.ndarray

    @property
    def P(self) -> np.ndarray:
        """Operation point P, shape S + (2,), mm."""
        return np.stack([self.x, self.y], axis=-1)

    @property
    def rho(self) -> np.ndarray:
        """The prismatic joint displacements (3-PRR, 3-RPR): ``q``, mm."""
        return self.q

    @property
    def l_vec(self) -> np.ndarray:
        """l_i = c_i - b_i (eq. 8a; 3-PRR and 3-RRR), shape S + (3, 2): ``w``."""
        return self.w


def inverse_kinematics(design, x, y, theta, mode, tolerance: float = 0.0) -> InverseKinematics:
    """Solve the inverse kinematics at poses (x, y, theta) in working modes.

    Parameters
    ----------
    design : Design, RPRDesign or RRRDesign
    x, y : array_like
        Position of P, mm.
    theta : array_like
        Platform orientation, rad (theta = 0: platform parallel to the base).
    mode : int or array_like of int
        Working mode(s) of the architecture (see :data:`MODES`).  All four broadcast together.
    tolerance : float, optional
        A leg beyond the end of its range by at most this relative tolerance (e.g. a pose
        computed to a given accuracy that should lie on the workspace boundary) is taken
        exactly at the end (3-PRR, 3-RRR: m_i = 0; 3-RPR: the joint limit).  Default 0.

    Returns
    -------
    InverseKinematics
        Unreachable poses are marked in ``reachable`` (their unreachable legs
        carry NaN), not raised as errors.
    """
    arch = architecture_of(design)
    x = checks.coordinate("x", x)
    y = checks.coordinate("y", y)
    theta = checks.angle("theta", theta)
    mode = arch.check_mode(mode)
    tolerance = float(checks.finite("tolerance", tolerance))
    if not 0.0 <= tolerance <= 1e-3:
        raise ValueError(f"tolerance must be a relative tolerance in [0, 1e-3], got {tolerance!r}")
    x, y, theta, mode = np.broadcast_arrays(x, y, theta, mode)
    shape = x.shape
    n = x.size
    signs = np.ascontiguousarray(MODES[mode.reshape(-1) - 1].astype(np.float64))
    q = np.empty((n, 3))
    m = np.empty((n, 3))
    k = np.empty((n, 3))
    w = np.empty((n, 3, 2))
    c = np.empty((n, 3, 2))
    reach = np.empty(n, dtype=np.bool_)
    kernels(arch).ik_loop(geometry_tuple(design), PHI, np.ascontiguousarray(x.reshape(-1), dtype=float),
                         np.ascontiguousarray(y.reshape(-1), dtype=float),
                         np.ascontiguousarray(theta.reshape(-1), dtype=float), signs, tolerance,
                         q, m, w, k, c, reach)
    return InverseKinematics(
        design=design, x=x.copy(), y=y.copy(), theta=theta.copy(), mode=mode.copy(),
        reachable=reach.reshape(shape), q=q.reshape(shape + (3,)), m=m.reshape(shape + (3,)),
        w=w.reshape(shape + (3, 2)), k=k.reshape(shape + (3,)), B=(c - w).reshape(shape + (3, 2)),
        C=c.reshape(shape + (3, 2)),
    )


def mode_of_signs(signs) -> np.ndarray:
    """Working mode number(s) 1..8 of sign vector(s) of shape (..., 3)."""
    s = np.asarray(signs)
    eq = np.all(s[..., None, :] == MODES, axis=-1)
    if not np.all(eq.any(axis=-1)):
        raise ValueError("signs must be vectors of +1/-1 entries, shape (..., 3)")
    return np.argmax(eq, axis=-1) + 1
