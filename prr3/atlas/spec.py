"""The sweep of a design atlas: which designs, validated before any work is done.

The paper proposes its loci "as a global performance index when we study the
optimum design of this kind of manipulators".  An atlas is that study: one or two
design parameters of an architecture are swept over evenly spaced values, the
others held fixed, and every design point is the index of that design
(:func:`prr3.analysis.index.design_index`: for each working mode the mean exact best 1/kappa
over theta of A_bar, B and K_bar over the reachable cell centres, and the area of that
region), so that a point of the atlas equals ``python -m prr3 index`` with the same
options.

:func:`atlas_spec` validates the whole sweep before any work: unknown parameter
names, NUM < 1, START > STOP, and every design of the sweep is constructed and its
index arguments checked, so a range that makes some design invalid (e.g.
rho_min >= rho_max) is refused, naming it.  :mod:`prr3.atlas.sweep` runs the sweep and
:mod:`prr3.atlas.dataset` holds its result.
"""
from __future__ import annotations

import itertools
import math
import sys
from dataclasses import dataclass

import numpy as np

from .. import checks
from ..arch import get as get_arch
from .chunkcache import result_key
from ..analysis.index import check_arguments

__all__ = ["VALUES", "MAX_DESIGNS", "Axis", "AtlasSpec", "atlas_spec", "atlas_cost", "option_name"]

#: The quantities of a design point, per mode: three global indices and the area (mm^2).
VALUES = ("A_bar", "B", "K_bar", "area")
#: Largest number of designs in one atlas.
MAX_DESIGNS = 1_000_000
#: A sweep of this many designs or more shows a progress bar while they are checked (with ``progress``).
PROGRESS_DESIGNS = 10_000


def option_name(name: str) -> str:
    """A design parameter as the command line spells it (``rho_max`` -> ``rho-max``)."""
    return name.replace("_", "-")


@dataclass(frozen=True)
class Axis:
    """One swept design parameter: ``num`` evenly spaced values from ``start`` to ``stop`` (mm)."""

    name: str
    start: float
    stop: float
    num: int

    @property
    def values(self) -> np.ndarray:
        """The values, shape (num,), mm (``numpy.linspace``: ends exact)."""
        return np.linspace(self.start, self.stop, self.num)


@dataclass(frozen=True)
class AtlasSpec:
    """A validated sweep; build it with :func:`atlas_spec`.

    Attributes
    ----------
    arch : str                  architecture name.
    fixed : tuple of (str, float or None)
                                every parameter that is not swept, in the design's order
                                (``("L", None)``: each design's characteristic length in mode 1).
    axes : tuple of Axis        the swept parameters (1 or 2), in the order given.
    modes : tuple of int        working modes.
    step : float                grid step of the index, mm.
    n_theta : int               coarse theta samples of the exact optimiser.
    """

    arch: str
    fixed: tuple
    axes: tuple
    modes: tuple
    step: float
    n_theta: int

    @property
    def shape(self) -> tuple:
        """Number of values of each swept parameter."""
        return tuple(a.num for a in self.axes)

    @property
    def n_designs(self) -> int:
        """Number of design points."""
        return int(np.prod(self.shape))

    def parameters(self, i: int) -> dict:
        """Keyword arguments of design number ``i`` (C order over the axes)."""
        kw = dict(self.fixed)
        for a, j in zip(self.axes, np.unravel_index(int(i), self.shape)):
            kw[a.name] = float(a.values[j])
        return kw

    def design(self, i: int):
        """Design number ``i``."""
        return get_arch(self.arch).design(**self.parameters(i))

    def key(self) -> str:
        """The cache key: SHA-256 of everything that determines the result (see :mod:`prr3.atlas.chunkcache`)."""
        hexf = lambda v: None if v is None else float(v).hex()
        return result_key(kind="atlas", arch=self.arch, fixed=[[n, hexf(v)] for n, v in self.fixed],
                          axes=[[a.name, hexf(a.start), hexf(a.stop), a.num] for a in self.axes],
                          modes=list(self.modes), step=hexf(self.step), n_theta=self.n_theta, values=list(VALUES))


def _number(what, v) -> float:
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a finite number, got {v!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{what} must be a finite number, got {v!r}")
    return x


def atlas_cost(spec: AtlasSpec, modes=None, step=None, n_theta=None):
    """Estimated memory and computing time (2 cores) of running ``spec`` (a ``checks.GridCost``).

    Every design is costed as the largest workspace among the corners of the sweep (the
    workspace grows with the lengths), at the spec's modes, step and n_theta unless given.
    ValueError (one line) above ``checks.ATLAS_SECONDS_MAX``; None if no corner is a valid design.
    """
    A = get_arch(spec.arch)
    modes = (spec.modes or None) if modes is None else modes
    step = spec.step if step is None else step
    n_theta = spec.n_theta if n_theta is None else n_theta
    worst, nt = 0, None
    for corner in itertools.product(*[(0, a.num - 1) for a in spec.axes]):
        try:
            d = A.design(**spec.parameters(int(np.ravel_multi_index(corner, spec.shape))))
            _, st, nt = check_arguments(d, modes, step, n_theta)
        except ValueError:
            continue  # the design-by-design check names it
        n = int(2.0 * A.extent(d) / st) + 1
        worst = max(worst, n * n)
    if not worst:
        return None
    return checks.check_atlas_cost(spec.n_designs, worst, nt, len(A.modes if modes is None else modes))


def atlas_spec(arch: str = "3-PRR", vary=(), fixed=None, modes=None, step: float = 5.0,
               n_theta: int = 360, progress: bool = False) -> AtlasSpec:
    """Validate a sweep: every design of it is constructed and its index arguments checked.

    Parameters
    ----------
    arch : str
        Architecture (``prr3.arch.names()``).
    vary : sequence of (name, start, stop, num)
        One or two swept parameters: name as the design spells it or as the command line
        does (``"rho_max"`` or ``"rho-max"``), ``start <= stop`` (mm), ``num >= 1`` values
        (``num == 1`` needs ``start == stop``).
    fixed : dict, optional
        Values of other parameters (mm); the rest take the architecture's defaults
        (L: each design's characteristic length in mode 1,
        :func:`prr3.analysis.characteristic.design_length`).
    modes : sequence of int, optional
        Working modes (default: all of the architecture's).
    step : float
        Grid step of the index, mm.
    n_theta : int
        Coarse theta samples of the exact optimiser.
    progress : bool
        A progress bar on stderr while a sweep of 10^4 designs or more is checked (about
        1.5 ms a design).

    Returns
    -------
    AtlasSpec
        Its estimated computing time (:func:`atlas_cost`) is checked against
        ``checks.ATLAS_SECONDS_MAX`` before any design is checked one by one.

    Raises
    ------
    ValueError
        One line naming the bad input (the parameter, and for an invalid design its values).
    """
    A = get_arch(arch)
    params = A.parameters
    opts = " ".join(option_name(n) for n in params)
    vary = list(vary)
    if not 1 <= len(vary) <= 2:
        raise ValueError(f"vary: give one or two design parameters to sweep, got {len(vary)}")
    axes = []
    for v in vary:
        if len(v) != 4:
            raise ValueError(f"vary: expected NAME START STOP NUM, got {' '.join(map(str, v))!r}")
        name, start, stop, num = v
        n = str(name).replace("-", "_")
        if n not in params:
            raise ValueError(f"vary: {name!r} is not a design parameter of the {A.name} (its parameters: {opts})")
        if any(a.name == n for a in axes):
            raise ValueError(f"vary: {option_name(n)} is given twice")
        what = f"vary {option_name(n)}"
        start, stop = _number(f"{what}: START", start), _number(f"{what}: STOP", stop)
        try:
            num_i = int(num)
        except (TypeError, ValueError):
            raise ValueError(f"{what}: NUM must be an integer >= 1, got {num!r}") from None
        if str(num).strip() != str(num_i) and num != num_i:
            raise ValueError(f"{what}: NUM must be an integer >= 1, got {num!r}")
        if num_i < 1:
            raise ValueError(f"{what}: NUM must be an integer >= 1, got {num_i}")
        if start > stop:
            raise ValueError(f"{what}: START must be <= STOP, got START={start:g} > STOP={stop:g}")
        if num_i == 1 and start != stop:
            raise ValueError(f"{what}: NUM=1 needs START == STOP, got {start:g} and {stop:g}")
        axes.append(Axis(n, start, stop, num_i))
    if modes is not None:
        modes = tuple(int(m) for m in np.atleast_1d(A.check_mode(modes)))
    fixed = dict(fixed or {})
    for n in fixed:
        if n not in params:
            raise ValueError(f"{option_name(n)} is not a design parameter of the {A.name} (its parameters: {opts})")
        if any(a.name == n for a in axes):
            raise ValueError(f"{option_name(n)} is both fixed and swept (--vary {option_name(n)})")
    kw = A.defaults()
    kw.update({n: (None if v is None else float(v)) for n, v in fixed.items()})
    fixed_t = tuple((n, kw[n]) for n in params if all(a.name != n for a in axes))
    n_designs = int(np.prod([a.num for a in axes]))
    if n_designs > MAX_DESIGNS:
        raise ValueError(f"vary: {n_designs} designs; an atlas holds at most {MAX_DESIGNS}")
    spec = AtlasSpec(arch=A.name, fixed=fixed_t, axes=tuple(axes), modes=(), step=0.0, n_theta=0)
    atlas_cost(spec, modes, step, n_theta)  # bounded before the designs are checked one by one
    checked = None
    designs = range(n_designs)
    if progress and n_designs >= PROGRESS_DESIGNS:
        from tqdm import tqdm
        designs = tqdm(designs, unit="design", desc="checking the designs", file=sys.stderr, leave=False)
    for i in designs:
        p = spec.parameters(i)
        try:
            d = A.design(**p)
            got = check_arguments(d, modes, step, n_theta)
        except ValueError as e:
            at = ", ".join(f"{option_name(a.name)}={p[a.name]:g}" for a in axes)
            raise ValueError(f"the {A.name} design at {at} is invalid: {str(e).splitlines()[0]}") from None
        checked = checked or got
    modes, step, n_theta = checked
    return AtlasSpec(arch=A.name, fixed=fixed_t, axes=tuple(axes), modes=modes, step=step, n_theta=n_theta)
