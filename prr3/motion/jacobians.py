"""The Jacobian matrices A, B (eq. 4), A_bar (eq. 7) and K_bar = B^-1 A_bar, any architecture.

Rows of A are ``[w_i^T, w_i^T E (c_i - p)] = [w_i^T, -k_i]`` (3-PRR: ``w_i = l_i = c_i - b_i``
and ``k_i = l_i^T E (p - c_i)``, eqs. 4a, 8a, 8b); ``B = diag(m_i)`` (eq. 4b).  The
twist ``t = (x_dot, y_dot, theta_dot)`` and the joint rates satisfy
``A t = B q_dot`` (eq. 3), so ``q_dot = K t`` with ``K = B^-1 A``.  The rows come from
the architecture's compiled leg function through :func:`prr3.inverse_kinematics`
(the same code as the loci engine's).
``A_bar`` divides the third column of A by the characteristic length L (eq. 7,
keeping eq. 4a's sign; singular values do not depend on it).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..engine.conditioning import inverse_condition, inverse_condition_diag
from .kinematics import InverseKinematics, inverse_kinematics

__all__ = ["Jacobians", "jacobians", "InverseConditions", "inverse_conditions", "conditions_of"]


@dataclass(frozen=True)
class Jacobians:
    """Jacobian matrices at a batch of poses (shape ``S`` as in the IK).

    Attributes
    ----------
    ik : InverseKinematics
    A : ndarray, shape S + (3, 3)       direct-kinematics matrix (eq. 4a); mm, mm, mm^2 columns.
    B : ndarray, shape S + (3, 3)       inverse-kinematics matrix diag(m_i) (eq. 4b), mm.
    A_bar : ndarray, shape S + (3, 3)   A with its third column divided by L (eq. 7), mm.
    K_bar : ndarray, shape S + (3, 3)   B^-1 A_bar, dimensionless (inf rows where m_i = 0).
    K : ndarray, shape S + (3, 3)       B^-1 A (q_dot = K t, eq. 3).
    det_A : ndarray, shape S            det A, mm^4.
    """

    ik: InverseKinematics
    A: np.ndarray
    B: np.ndarray
    A_bar: np.ndarray
    K_bar: np.ndarray
    K: np.ndarray
    det_A: np.ndarray


def jacobians(design, x, y, theta, mode, tolerance: float = 0.0) -> Jacobians:
    """Compute A, B, A_bar, K_bar and det A at poses (x, y, theta) in working modes.

    Parameters are those of :func:`prr3.inverse_kinematics` (``tolerance`` included: a leg
    that far beyond the end of its range is taken at the end); unreachable poses give NaN
    matrices (see ``result.ik.reachable``).
    """
    ik = inverse_kinematics(design, x, y, theta, mode, tolerance=tolerance)
    A = np.concatenate([ik.w, -ik.k[..., None]], axis=-1)
    A_bar = A.copy()
    A_bar[..., 2] /= design.L
    m = ik.m
    B = np.zeros(m.shape + (3,))
    idx = np.arange(3)
    B[..., idx, idx] = m
    with np.errstate(divide="ignore", invalid="ignore"):
        K = A / m[..., None]
        K_bar = A_bar / m[..., None]
    with np.errstate(invalid="ignore"):
        det_A = np.linalg.det(A) if A.size else np.zeros(A.shape[:-2])
    return Jacobians(ik=ik, A=A, B=B, A_bar=A_bar, K_bar=K_bar, K=K, det_A=det_A)


@dataclass(frozen=True)
class InverseConditions:
    """Inverse condition numbers 1/kappa in [0, 1] at a batch of poses (NaN if unreachable).

    Attributes
    ----------
    A_bar, B, K_bar : ndarray, shape S
    det_A : ndarray, shape S   (mm^4)
    reachable : ndarray of bool, shape S
    """

    A_bar: np.ndarray
    B: np.ndarray
    K_bar: np.ndarray
    det_A: np.ndarray
    reachable: np.ndarray

    def as_dict(self) -> dict:
        return {"A_bar": self.A_bar, "B": self.B, "K_bar": self.K_bar}


def inverse_conditions(design, x, y, theta, mode) -> InverseConditions:
    """1/kappa of A_bar, B and K_bar at poses (x, y, theta) in working modes.

    K_bar is given 1/kappa = 0 where some m_i = 0 (serial singularity: K_bar
    is unbounded there).
    """
    return conditions_of(jacobians(design, x, y, theta, mode))


def conditions_of(J: Jacobians) -> InverseConditions:
    """The :class:`InverseConditions` of Jacobians already computed (what :func:`inverse_conditions`
    returns at the same poses, without solving the inverse kinematics again)."""
    serial = np.any(J.ik.m == 0.0, axis=-1)
    K_bar = np.where(serial[..., None, None], 0.0, J.K_bar)
    icK = inverse_condition(K_bar)
    icK = np.where(serial & J.ik.reachable, 0.0, icK)
    return InverseConditions(
        A_bar=inverse_condition(J.A_bar), B=inverse_condition_diag(J.ik.m), K_bar=icK,
        det_A=J.det_A, reachable=J.ik.reachable,
    )
