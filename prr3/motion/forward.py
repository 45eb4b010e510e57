"""Direct (forward) kinematics by Newton's method: the pose from the actuated joints.

For given joint coordinates q there are up to six assembly modes; Newton's method
from a nearby guess converges to the one of the working mode asked for, using the
kinematic Jacobian q_dot = K t (eq. 3) for the steps.  Used to close the round trip
pose -> joints -> pose, for any architecture.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .jacobians import jacobians
from ..arch import architecture_of
from ..checks import finite as check_finite

__all__ = ["ForwardKinematics", "forward_kinematics"]


@dataclass(frozen=True)
class ForwardKinematics:
    """Poses found from joint displacements (shape ``S``).

    Attributes
    ----------
    x, y : ndarray, shape S        P, mm.
    theta : ndarray, shape S       orientation, rad.
    converged : ndarray of bool    the joint residual fell below ``tol``.
    residual : ndarray, shape S    max_i |q_i(pose) - q_i| (mm, or rad for revolute actuators).
    iterations : int               Newton steps taken.
    """

    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    converged: np.ndarray
    residual: np.ndarray
    iterations: int


def forward_kinematics(design, rho, mode, x0, y0, theta0, tol: float = 1e-9,
                       max_iter: int = 50) -> ForwardKinematics:
    """Pose(s) with actuated joint coordinates ``rho`` in working ``mode``, by Newton from a guess.

    Parameters
    ----------
    design : Design, RPRDesign or RRRDesign
    rho : array_like, shape S + (3,)
        Actuated joint coordinates q_i (the 3-PRR's and 3-RPR's rho_i, mm; the 3-RRR's angles, rad).
    mode : int or array_like of int
        Working mode(s) of the architecture.
    x0, y0, theta0 : array_like, shape S
        Starting guess (mm, mm, rad); Newton converges to the assembly nearest to it.
    tol : float
        Stop when every joint residual is below ``tol`` mm.
    max_iter : int
        At most this many Newton steps.

    Returns
    -------
    ForwardKinematics
        Poses that did not converge (guess too far, or a singular K on the way)
        are flagged in ``converged``, not raised.
    """
    rho = check_finite("rho", rho)
    if rho.shape[-1:] != (3,):
        raise ValueError(f"rho must have shape (..., 3), got {rho.shape}")
    arch = architecture_of(design)
    arch.check_mode(mode)

    def residual(J):
        res = J.ik.q - rho
        return np.angle(np.exp(1j * res)) if arch.angular_joints else res

    if not (np.isfinite(tol) and tol > 0):
        raise ValueError(f"tol must be a positive finite length in mm, got {tol!r}")
    if int(max_iter) != max_iter or max_iter < 1:
        raise ValueError(f"max_iter must be a positive integer, got {max_iter!r}")
    pose = np.stack(np.broadcast_arrays(check_finite("x0", x0), check_finite("y0", y0),
                                        check_finite("theta0", theta0)), axis=-1).astype(float)
    pose, rho = np.broadcast_arrays(pose, rho)
    pose = pose.copy()
    it = 0
    for it in range(1, int(max_iter) + 1):
        J = jacobians(design, pose[..., 0], pose[..., 1], pose[..., 2], mode)
        res = residual(J)
        err = np.max(np.abs(res), axis=-1)
        active = np.isfinite(err) & (err > tol)
        if not active.any():
            break
        K = np.where(active[..., None, None], J.K, np.eye(3))
        with np.errstate(invalid="ignore"):
            ok = np.isfinite(K).all(axis=(-1, -2)) & (np.abs(np.linalg.det(np.where(np.isfinite(K), K, 1.0))) > 0)
        step = np.zeros_like(pose)
        good = active & ok
        if good.any():
            step[good] = np.linalg.solve(K[good], res[good][..., None])[..., 0]
        pose = pose - step
        if not good.any():
            break
    J = jacobians(design, pose[..., 0], pose[..., 1], pose[..., 2], mode)
    resid = np.max(np.abs(residual(J)), axis=-1)
    conv = np.isfinite(resid) & (resid <= tol)
    return ForwardKinematics(x=pose[..., 0], y=pose[..., 1], theta=pose[..., 2], converged=conv,
                             residual=np.where(np.isfinite(resid), resid, np.inf), iterations=it)
