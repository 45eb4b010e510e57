"""The architecture interface and its registry.

An architecture is a symmetric planar three-DOF parallel manipulator with three
identical legs from base points A_i to platform points C_i.  It supplies, in one
module (see ``prr.py``, ``rpr.py``, ``rrr.py``):

* a design class (a frozen dataclass of lengths, :class:`prr3.arch.design.PlanarDesign`);
* ``geometry(design)``: the per-leg constants its compiled functions read,
  an array of shape (3, k);
* ``leg(G, i, cx, cy, clamp)``, compiled (numba, ``inline="always"``): leg i's
  inverse kinematics for the platform point C_i = (cx, cy), returning
  ``(slack, w0x, w0y, w1x, w1y, m0, m1, q0, q1)`` (see :mod:`prr3.engine.posekernel`):
  reachable iff ``slack >= 0``; in the branch of sign sigma the Jacobian vector
  ``w_i = w0 + sigma w1``, the diagonal entry of B ``m_i = m0 + sigma m1`` and the
  actuated joint coordinate ``q_i = q0 + sigma q1``.  With ``clamp > 0`` a leg within
  that relative tolerance beyond the end of its range is put exactly at the end;
* ``arc(G, i, x, y, r, phi_i)``, compiled: the coefficients ``(c0, amp, delta, lo,
  hi)`` of leg i's reachability ``lo <= c0 + amp cos(theta + delta) <= hi`` at the
  position (x, y) (see :mod:`prr3.engine.arcs`);
* its working modes (sign vectors of (m_1, m_2, m_3) it can take).

Everything downstream (Jacobians, conditioning, the exact optimum over theta, loci,
index, command line) is written once over this interface.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .design import PHI
from .registry import architecture_of

__all__ = ["Architecture", "MODES", "geometry_tuple"]

#: Sign vectors (sign m_1, sign m_2, sign m_3) of working modes 1..8 (row k-1 is mode k).
MODES = np.array(
    [[1, 1, 1], [-1, 1, 1], [1, -1, 1], [1, 1, -1],
     [-1, -1, -1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]],
    dtype=np.int64,
)
MODES.setflags(write=False)


@dataclass(frozen=True)
class Architecture:
    """One architecture: its design class, compiled leg functions and conventions.

    Attributes
    ----------
    name : str                  e.g. ``"3-PRR"``.
    design : type               its design dataclass (parameters in mm).
    geometry : callable         ``design -> ndarray (3, k)``, the per-leg constants.
    leg, arc : numba functions  see the module docstring.
    modes : tuple of int        its working modes (numbers 1..8, see :data:`MODES`).
    joint : str                 name of the actuated joint coordinates (``"rho"``, ``"q"``).
    joint_unit : str            their unit, ``"mm"`` or ``"rad"``.
    angular_joints : bool       the joint coordinates are angles, reported in (-pi, pi].
    joints_to_legs : callable   ``(design, q) -> (B (..., 3, 2), |C_i - B_i| (..., 3))``: the
                                points B_i and leg lengths fixed by the actuated joints
                                (what the direct kinematics solves from).
    extent : callable           ``design -> float``: half width (mm) of a square centred at O
                                that holds the whole workspace.
    summary : str               one line for ``--help`` and the README.
    unreachable : str           why a pose is not reachable, for messages.
    joint_range : callable      ``design -> (lo, hi)``: the actuated joints' limits (default none).
    m_scale : callable or None  ``design -> float``: the largest |m_i| (mm or mm^2), the scale of a
                                serial-singularity test; None: no m_i vanishes inside the joint limits;
                                ``"unknown"`` (the default): not declared, the test refuses it.
    arc_kind : str              what the arc's sinusoid v_i is: ``"distance"`` (a signed distance of C_i
                                to a line, mm, unit gradient in P), ``"squared"`` (|C_i - A_i|^2, mm^2), or
                                ``"raw"`` (nothing known: margins are in the arc's own units).
    """

    name: str
    design: type
    geometry: Callable
    leg: object
    arc: object
    modes: tuple
    joint: str
    joint_unit: str
    angular_joints: bool
    joints_to_legs: Callable
    extent: Callable
    summary: str
    unreachable: str
    joint_range: Callable = field(default=lambda design: (-np.inf, np.inf), compare=False)
    m_scale: Callable | str | None = field(default="unknown", compare=False)
    arc_kind: str = field(default="raw", compare=False)
    module: str = field(default="", compare=False)

    @property
    def parameters(self) -> tuple:
        """Design parameter names in order, ``L`` last (e.g. ``('R', 'r', 'l', 'L')``)."""
        return self.design.parameter_names() + ("L",)

    def defaults(self) -> dict:
        """Default design parameters (mm; ``L`` None means sqrt(2) r)."""
        d = self.design()
        out = {n: getattr(d, n) for n in self.design.parameter_names()}
        out["L"] = None
        return out

    def check_mode(self, mode) -> np.ndarray:
        """Validate working-mode numbers for this architecture; return them as an int array."""
        allowed = ", ".join(map(str, self.modes)) if len(self.modes) < 8 else "1..8"
        why = (f"mode must be an integer working mode in {allowed}" if len(self.modes) > 1 else
               f"mode must be {allowed}: the {self.name} has one working mode")
        a = np.asarray(mode)
        if a.dtype.kind == "f":
            if not np.all(np.isfinite(a)) or not np.all(a == np.round(a)):
                raise ValueError(f"{why}, got {mode!r}")
            a = a.astype(np.int64)
        if a.dtype.kind not in "iu" or a.size == 0 or not np.all(np.isin(a, self.modes)):
            raise ValueError(f"{why}, got {mode!r}")
        return a.astype(np.int64)


def geometry_tuple(design):
    """``(G, r, -1/L, cos phi, sin phi)``: what the compiled kernels read of a design."""
    arch = architecture_of(design)
    G = np.ascontiguousarray(arch.geometry(design), dtype=np.float64)
    return (G, float(design.r), -1.0 / design.L, np.cos(PHI), np.sin(PHI))


