"""Symmetries of the symmetric 3-PRR manipulator and of its working modes (section 3.5).

The base triangle is invariant under the rotations by 120 degrees about O and
under the reflections in its three axes; with no joint limits, each maps the
manipulator in one working mode onto the manipulator in another, with the
same singular values of A_bar, B and K_bar:

* rotation by 120 k degrees: P -> Rot^k P, theta unchanged, leg i -> leg i+k,
  signs (s1, s2, s3) -> roll by k.  Modes 2 -> 3 -> 4 and 6 -> 7 -> 8.
* reflection in the axis x = 0 (through A3): (x, y, theta) -> (-x, y, 2 pi/3 - theta),
  leg 1 -> leg 1 (its slider reversed), legs 2 <-> 3, signs -> (-s1, -s3, -s2).
  Mode 1 -> mode 5 (all signs reversed), 2 -> 6.

Composing the two gives, for every k in 1..4, a symmetry that maps mode k onto
mode k + 4; this is why the paper studies only modes 1 and 2.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..motion.kinematics import MODES, check_mode, mode_of_signs

__all__ = ["mode_of_signs", "Symmetry", "SYMMETRIES", "apply_symmetry", "symmetry_between"]


@dataclass(frozen=True)
class Symmetry:
    """A symmetry of the base: rotation by 120*k degrees, preceded by the reflection in x = 0 if ``reflect``."""

    k: int
    reflect: bool

    def __str__(self):
        rot = f"rotation by {120 * self.k} deg"
        return (f"reflection in x = 0, then {rot}" if self.reflect else rot)


#: The six symmetries of the base triangle.
SYMMETRIES = tuple(Symmetry(k, refl) for refl in (False, True) for k in (0, 1, 2))


def apply_symmetry(sym: Symmetry, x, y, theta, mode):
    """Image (x', y', theta', mode', leg permutation) of poses under a symmetry.

    Returns
    -------
    x, y : ndarray (mm); theta : ndarray (rad); mode : ndarray of int;
    perm : ndarray (3,) with leg ``perm[i]`` of the image corresponding to leg i.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    theta = np.asarray(theta, dtype=float)
    s = MODES[check_mode(mode) - 1]
    perm = np.arange(3)
    if sym.reflect:
        x, theta = -x, 2.0 * math.pi / 3.0 - theta
        s = -s[..., [0, 2, 1]]
        perm = np.array([0, 2, 1])
    c, sn = math.cos(2 * math.pi * sym.k / 3), math.sin(2 * math.pi * sym.k / 3)
    x, y = c * x - sn * y, sn * x + c * y
    s = np.roll(s, sym.k, axis=-1)
    perm = (perm + sym.k) % 3
    m2 = mode_of_signs(s)
    shape = np.broadcast_shapes(x.shape, y.shape, theta.shape, np.shape(m2))
    return x, y, theta, np.broadcast_to(m2, shape).copy(), perm


def symmetry_between(mode_from: int, mode_to: int) -> Symmetry | None:
    """A symmetry mapping working mode ``mode_from`` onto ``mode_to``, or None."""
    for sym in SYMMETRIES:
        if int(apply_symmetry(sym, 0.0, 0.0, 0.0, mode_from)[3]) == mode_to:
            return sym
    return None
