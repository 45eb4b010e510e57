"""Direct kinematics of any architecture: every assembly mode at given joints, with its working mode and det A.

With the actuated joints q known, every architecture is a 3-RPR with locked legs:
the points B_i and the lengths |C_i - B_i| follow from q (3-PRR: ``B_i = A_i + rho_i
alpha_i``, length l; 3-RPR: ``B_i = A_i``, length rho_i; 3-RRR: ``B_i = A_i + l1 (cos q_i,
sin q_i)``, length l2: the architecture's ``joints_to_legs``), with platform points
``r (cos phi_i, sin phi_i)`` in the platform frame (so that
``C_i = P + r (cos(theta + phi_i), sin(theta + phi_i))``).  :func:`prr3.assembly_modes`
gives every pose; this module adds, at each one, the working mode (the sign vector of
m_i in the branch that gives back these joints) and det A.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .assembly import AssemblyBatch, assembly_modes_batch, solve_assembly
from ..arch import MODES, architecture_of
from ..checks import finite as check_finite
from ..arch.design import PHI
from .jacobians import jacobians
from .kinematics import inverse_kinematics, mode_of_signs

__all__ = ["DirectKinematics", "direct_kinematics", "direct_kinematics_batch", "fk_report", "SERIAL_TOL"]

#: |m_i| <= SERIAL_TOL * max_j |m_j| counts as m_i = 0 (a serial singularity: 3-PRR, the leg
#: perpendicular to its slider; 3-RRR, the links aligned): the poses are polished to 1e-9
#: relative, so m_i is known to about 1e-9 of the design's size.
SERIAL_TOL = 1e-7
_END_TOL = 1e-7


def _legs(design, q: np.ndarray):
    """``design`` at joints q, shape S + (3,), as a 3-RPR: base points S + (3, 2) (mm),
    platform points (3, 2) in the platform frame (mm), leg lengths S + (3,) (mm)."""
    base, lengths = architecture_of(design).joints_to_legs(design, q)
    platform = design.r * np.stack([np.cos(PHI), np.sin(PHI)], axis=-1)
    return base, platform, lengths


def _check_q(design, q) -> np.ndarray:
    arch = architecture_of(design)
    a = check_finite("q", q)
    if a.shape != (3,):
        raise ValueError(f"q must be the 3 actuated joint coordinates of the {arch.name} ({arch.joint}_1, "
                         f"{arch.joint}_2, {arch.joint}_3 in {arch.joint_unit}), got shape {a.shape}")
    lo, hi = arch.joint_range(design)
    if np.any((a < lo) | (a > hi)):
        raise ValueError(f"q must be within the {arch.name}'s joint limits, {lo:g} <= q_i <= {hi:g} "
                         f"{arch.joint_unit}, got {a.tolist()}")
    return a


def _branch_signs(design, poses, q):
    """Per pose and leg, the sign of m_i in the branch whose inverse kinematics gives back q_i
    (both branches give it where m_i = 0), and m_i in that branch: (signs (k, 3), m (k, 3))."""
    arch = architecture_of(design)
    k = poses.shape[0]
    x, y, th = poses[:, 0], poses[:, 1], poses[:, 2]
    ms = []
    qs = []
    for mode in (1, 5) if 5 in arch.modes else (1,):  # +++ and ---: both branches of every leg
        # the poses meet the leg lengths to 1e-9: a leg at the end of its range may be found
        # beyond it by rounding, and is then taken at the end
        ik = inverse_kinematics(design, x, y, th, mode, tolerance=_END_TOL)
        if not np.all(ik.reachable):
            raise ValueError(f"q = {np.asarray(q).tolist()} {arch.joint_unit} is outside the {arch.name}'s "
                             f"joint range: {arch.unreachable}")
        ms.append(ik.m)
        qs.append(ik.q)
    dq = [np.abs(qq - q) for qq in qs]
    if arch.angular_joints:
        dq = [np.abs(np.angle(np.exp(1j * d))) for d in dq]
    if len(ms) == 1:
        m = ms[0]
    else:
        m = np.where(dq[0] <= dq[1], ms[0], ms[1])
    scale = np.max(np.abs(m), axis=-1, keepdims=True) if k else np.zeros((0, 1))
    signs = np.where(np.abs(m) <= SERIAL_TOL * scale, 0, np.sign(m)).astype(np.int64)
    return signs, m


@dataclass(frozen=True)
class DirectKinematics:
    """Every assembly mode of the 3-PRR at joint displacements ``q`` (k solutions, k <= 6).

    Attributes
    ----------
    design : a prr3 design
    q : ndarray, shape (3,)          joint displacements rho_i, mm.
    poses : ndarray, shape (k, 3)    (x, y, theta): P in mm, theta in rad in [-pi, pi), sorted by theta.
    m : ndarray, shape (k, 3)        m_i (the diagonal of B) at each pose, in the branch of these joints.
    signs : ndarray of int, shape (k, 3)
        sign(m_i): +1, -1, or 0 where |m_i| <= SERIAL_TOL l (a serial singularity).
    mode : ndarray of int, shape (k,)
        Working mode 1..8 of ``signs``; 0 where some sign is 0: on a serial singularity the pose
        lies on the boundary between two working modes and belongs to neither.
    det_A : ndarray, shape (k,)      det A at each pose, mm^4 (0: a parallel singularity).
    residual : ndarray, shape (k,)   max relative leg-length error (<= 1e-9).
    """

    design: object
    q: np.ndarray
    poses: np.ndarray
    m: np.ndarray
    signs: np.ndarray
    mode: np.ndarray
    det_A: np.ndarray
    residual: np.ndarray

    @property
    def count(self) -> int:
        return int(self.poses.shape[0])


def direct_kinematics(design, q) -> DirectKinematics:
    """Every pose of ``design`` with actuated joints ``q``, with its working mode and det A.

    Parameters
    ----------
    design : Design, RPRDesign or RRRDesign
    q : array_like, shape (3,)
        Actuated joint coordinates: rho_i in mm (3-PRR, 3-RPR), angles in rad (3-RRR).

    Returns
    -------
    DirectKinematics
        No solution gives k = 0 (arrays of length 0), not an error.  A pose with
        some m_i = 0 (|m_i| <= SERIAL_TOL max_j |m_j|) gets mode 0 (none); its det A is
        computed with that sign taken as +1 (A does not depend on it there).

    Raises
    ------
    ValueError
        ``q`` not three finite numbers; or a continuum of assemblies (a
        self-motion; for r = R/2 and B_i at the side midpoints, rho_i = sqrt(3) R / 2,
        the platform, congruent to the triangle B_1 B_2 B_3, translates on a circle
        of radius l); both messages name ``q``.
    """
    q = _check_q(design, q)
    base, platform, lengths = _legs(design, q)
    try:
        sol = solve_assembly(base, platform, lengths)
    except ValueError as e:
        if "continuum" not in str(e):
            raise
        raise ValueError(f"q: at these joint displacements the platform has a continuum of assemblies "
                         f"(self-motion), got q = {q.tolist()}; only isolated solutions can be listed") from None
    x, y, th = sol.poses[:, 0], sol.poses[:, 1], sol.poses[:, 2]
    k = sol.count
    signs, m = _branch_signs(design, sol.poses, q)
    serial = np.any(signs == 0, axis=-1)
    mode = np.zeros(k, dtype=np.int64)
    if k:
        mode_J = mode_of_signs(np.where(signs == 0, 1, signs))
        mode = np.where(serial, 0, mode_J).astype(np.int64)
        # the tolerance of the branch signs above: a joint found a rounding beyond its limit is at it
        det_A = np.asarray(jacobians(design, x, y, th, mode_J, tolerance=_END_TOL).det_A, dtype=float)
    else:
        det_A = np.zeros(0)
    return DirectKinematics(design=design, q=q.copy(), poses=sol.poses, m=m, signs=signs, mode=mode,
                            det_A=det_A, residual=sol.residual)


def direct_kinematics_batch(design, q) -> AssemblyBatch:
    """Every pose of ``design`` at a batch of joint vectors (no working modes: for counts and maps).

    Parameters
    ----------
    design : Design, RPRDesign or RRRDesign
    q : array_like, shape S + (3,)
        Actuated joint coordinates (mm, or rad for the 3-RRR).

    Returns
    -------
    AssemblyBatch
        ``poses`` S + (6, 3) (x, y, theta; NaN-padded), ``count`` S, ``continuum`` S (a
        self-motion, count 0); see :func:`prr3.assembly_modes_batch`.
    """
    architecture_of(design)
    q = check_finite("q", q)
    if q.ndim < 1 or q.shape[-1] != 3:
        raise ValueError(f"q must have shape (..., 3) (the actuated joint coordinates), got shape {q.shape}")
    base, platform, lengths = _legs(design, q)
    return assembly_modes_batch(base, platform, lengths)


def fk_report(design, q) -> dict:
    """JSON-ready direct kinematics at ``q``: every solution with its working mode and det A.

    Returns
    -------
    dict
        ``{"arch": "3-PRR", "solutions": [{"x": mm, "y": mm, "theta": rad, "mode": 1..8 or None,
        "signs": [+-1 or 0, x3], "det_A": mm^4}, ...]}`` sorted by theta; ``"solutions": []`` if
        there is none.  Every value is a plain int, float or None (strict JSON).
    """
    fk = direct_kinematics(design, q)
    sols = []
    for j in range(fk.count):
        sols.append({
            "x": float(fk.poses[j, 0]), "y": float(fk.poses[j, 1]), "theta": float(fk.poses[j, 2]),
            "mode": int(fk.mode[j]) if fk.mode[j] else None,
            "signs": [int(s) for s in fk.signs[j]],
            "det_A": float(fk.det_A[j]),
        })
    return {"arch": design.ARCH, "solutions": sols}
