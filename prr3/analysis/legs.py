"""A pose's legs, for every architecture: the closure of each leg from its joint coordinate,
the unit of m_i, and a sample pose away from the serial singularities.

The closure check is independent of the inverse kinematics it checks: the architecture's
``joints_to_legs`` puts B_i from the actuated joint q_i alone (3-PRR: B_i = A_i + rho_i alpha_i;
3-RPR: B_i = A_i; 3-RRR: B_i = A_i + l1 (cos q_i, sin q_i)) and gives the length |C_i - B_i|
that q_i fixes (3-PRR: l; 3-RPR: rho_i; 3-RRR: l2).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..motion.kinematics import InverseKinematics
from .singularities import serial_clearance

__all__ = ["LegClosure", "leg_closure", "m_unit", "first_well_conditioned"]


def m_unit(design) -> str:
    """The unit of m_i (the diagonal of B): A t (mm^2/s) = B q_dot, so mm^2 per joint unit.

    ``"mm"`` for prismatic actuators (3-PRR, 3-RPR: q_i in mm), ``"mm^2"`` for revolute ones
    (3-RRR: q_i in rad).
    """
    unit = design.architecture.joint_unit
    return {"mm": "mm", "rad": "mm^2"}.get(unit, f"mm^2/{unit}")


@dataclass(frozen=True)
class LegClosure:
    """Each leg's points and lengths at a solved pose (every array shape S + (3,), mm).

    Attributes
    ----------
    AB, BC, AC : |B_i - A_i|, |C_i - B_i|, |C_i - A_i| from the inverse kinematics' points.
    B_error : |B_i(q_i) - B_i|, B_i(q_i) put by the architecture's ``joints_to_legs`` from q_i alone.
    length_error : |C_i - B_i| minus the leg length q_i fixes (3-PRR: l, 3-RPR: rho_i, 3-RRR: l2).
    """

    AB: np.ndarray
    BC: np.ndarray
    AC: np.ndarray
    B_error: np.ndarray
    length_error: np.ndarray

    def holds(self, atol: float) -> bool:
        """Both errors below ``atol`` (mm) for every leg of every pose (False if any is NaN)."""
        return bool(np.all(self.B_error <= atol) and np.all(np.abs(self.length_error) <= atol))


def leg_closure(ik: InverseKinematics) -> LegClosure:
    """Check an inverse-kinematic solution leg by leg against the architecture's joint map.

    Parameters
    ----------
    ik : InverseKinematics   from :func:`prr3.inverse_kinematics`, any architecture.

    Returns
    -------
    LegClosure
        NaN entries where a leg does not reach.
    """
    design = ik.design
    B_q, length = design.architecture.joints_to_legs(design, ik.q)
    return LegClosure(AB=np.linalg.norm(ik.B - design.A, axis=-1), BC=np.linalg.norm(ik.C - ik.B, axis=-1),
                      AC=np.linalg.norm(ik.C - design.A, axis=-1), B_error=np.linalg.norm(B_q - ik.B, axis=-1),
                      length_error=np.linalg.norm(ik.C - B_q, axis=-1) - length)


def first_well_conditioned(design, candidates, mode: int = 1, margin: float = 0.1):
    """The first pose (x mm, y mm, theta rad) of ``candidates`` that is reachable in ``mode`` with
    every |m_i| above ``margin`` times the architecture's scale of m_i (see
    :func:`prr3.analysis.singularities.serial_clearance`; 3-PRR: |m_i| > margin l; the 3-RPR has
    no serial singularity, any reachable pose qualifies).

    Raises
    ------
    ValueError
        If no candidate qualifies.
    """
    for p in candidates:
        if bool(serial_clearance(design, *p, mode) > margin):
            return p
    raise ValueError(f"no candidate pose is reachable in mode {mode} with every |m_i| above {margin:g} of its "
                     f"scale; give other candidates")
