"""Design parameters: what every symmetric planar three-DOF manipulator shares, and the 3-PRR.

Conventions common to every architecture (pinned by the project, stated in the README):

* lengths in mm, angles in rad, base frame centred at O;
* ``A_i = R (cos phi_i, sin phi_i)`` with ``phi = (210, 330, 90)`` degrees:
  A1 lower left, A2 lower right, A3 top;
* ``C_i = P + r (cos(theta + phi_i), sin(theta + phi_i))``;
* ``L`` defaults to the characteristic length ``sqrt(2) r`` (gamma = pi/2), overridable.

3-PRR (the paper's manipulator, :class:`Design`): ``alpha_i`` is the unit vector from
``A_i`` towards ``A_{i+1}`` (indices mod 3): the prismatic joints run along the sides
of the base triangle; ``B_i = A_i + rho_i alpha_i`` and ``|C_i - B_i| = l``.

Every design class is a frozen dataclass whose fields are its parameters (mm) in
order, ``L`` last; it names its architecture in ``ARCH`` (see :mod:`prr3.arch`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import ClassVar

import numpy as np

from ..checks import length as _check_length
from .registry import get

__all__ = ["PlanarDesign", "Design", "PHI", "PAPER_DESIGN"]

#: Angular positions of A_i (and of C_i at theta = 0), rad: 210, 330, 90 degrees.
PHI = np.radians([210.0, 330.0, 90.0])
PHI.setflags(write=False)


def _frozen(arr: np.ndarray) -> np.ndarray:
    arr.setflags(write=False)
    return arr


class PlanarDesign:
    """Behaviour shared by the design dataclasses of every architecture.

    A subclass is a ``@dataclass(frozen=True)`` whose fields are its length
    parameters (mm, with defaults) followed by ``L: float | None = None``, and
    whose ``__post_init__`` calls :meth:`_validate`.  It gets ``A`` (the base
    points), ``parameters`` and ``replace``.
    """

    ARCH: ClassVar[str]

    def _validate(self):
        set_ = object.__setattr__
        for name in self.parameter_names():
            set_(self, name, _check_length(name, getattr(self, name)))
        L = math.sqrt(2.0) * self.r if self.L is None else _check_length("L", self.L)
        set_(self, "L", L)
        set_(self, "A", _frozen(self.R * np.stack([np.cos(PHI), np.sin(PHI)], axis=-1)))  # (3, 2)

    @classmethod
    def parameter_names(cls) -> tuple:
        """The design's length parameters in order, without ``L`` (e.g. ``('R', 'r', 'l')``)."""
        return tuple(f.name for f in fields(cls) if f.init and f.name != "L")

    @property
    def parameters(self) -> dict:
        """``{name: value}`` of every parameter, ``L`` included (mm)."""
        out = {n: getattr(self, n) for n in self.parameter_names()}
        out["L"] = self.L
        return out

    def replace(self, **changes) -> "PlanarDesign":
        """A copy with some parameters changed (``L`` is re-derived from r unless given)."""
        kw = {n: getattr(self, n) for n in self.parameter_names()}
        kw["L"] = None
        unknown = set(changes) - set(kw)
        if unknown:
            raise ValueError(f"{', '.join(sorted(unknown))} is not a parameter of a {self.ARCH} design; "
                             f"its parameters are {', '.join(kw)}")
        kw.update(changes)
        return type(self)(**kw)

    @property
    def architecture(self):
        """The :class:`prr3.arch.Architecture` of this design."""
        return get(self.ARCH)


@dataclass(frozen=True)
class Design(PlanarDesign):
    """Geometry of a symmetric 3-PRR manipulator (the paper's).

    Parameters
    ----------
    R : float
        Circumradius of the base triangle A1 A2 A3, mm (``R = |O A_i|``).
    r : float
        Circumradius of the platform triangle C1 C2 C3, mm (``r = |P C_i|``).
    l : float
        Length of the legs ``B_i C_i``, mm.
    L : float, optional
        Normalising (characteristic) length used in ``A_bar`` (eq. 7), mm.
        Defaults to ``sqrt(2) * r``, the characteristic length for gamma = pi/2.

    Raises
    ------
    ValueError
        If any length is not a number within the limits of :mod:`prr3.checks`;
        the message names the parameter and the allowed range.
    """

    ARCH: ClassVar[str] = "3-PRR"

    R: float = 200.0
    r: float = 100.0
    l: float = 200.0
    L: float | None = None
    # derived, fixed geometry (not part of the value's identity)
    A: np.ndarray = field(init=False, repr=False, compare=False)
    alpha: np.ndarray = field(init=False, repr=False, compare=False)
    normal: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        self._validate()
        d = np.roll(self.A, -1, axis=0) - self.A
        alpha = d / np.linalg.norm(d, axis=-1, keepdims=True)  # (3, 2) unit, A_i -> A_{i+1}
        normal = np.stack([-alpha[:, 1], alpha[:, 0]], axis=-1)  # E alpha_i, points inwards
        object.__setattr__(self, "alpha", _frozen(alpha))
        object.__setattr__(self, "normal", _frozen(normal))

    @property
    def base_side(self) -> float:
        """Length of a side of the base triangle, ``sqrt(3) R``, mm."""
        return math.sqrt(3.0) * self.R


#: The design studied in the paper: R = 200, r = 100, l = 200 mm, L = sqrt(2) r.
PAPER_DESIGN = Design(200.0, 100.0, 200.0)
