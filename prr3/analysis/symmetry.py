"""Symmetries of a design and of its working modes (section 3.5), hand-written and found.

The base triangle is invariant under the rotations by 120 degrees about O and
under the reflections in its three axes; with no joint limits, each maps the
manipulator in one working mode onto the manipulator in another, with the
same singular values of A_bar, B and K_bar.

**Found, for any architecture** (:func:`find_symmetries`, :class:`ModeSymmetry`,
:func:`mode_classes`).  Nothing about the architecture is assumed.  Each of the 18
candidates -- a plane isometry (rotation by 120 k degrees about O, k = 0, 1, 2,
optionally preceded by the reflection in x = 0) with an orientation map
``theta' = eps theta + c`` (eps = +1 for a rotation, -1 with a reflection; c one of 0,
2 pi/3, 4 pi/3) -- is tested on random poses drawn in the square of half width
``design.architecture.extent(design)`` (n reachable in some mode, n unreachable in
every mode).  It is kept if, for every working mode k, exactly one mode k' has: the
image pose reachable in k' iff the pose is reachable in k, and the three 1/kappa
(A_bar, B, K_bar) equal at every reachable sample to a relative tolerance of 1e-9
(values below 1e-3: an absolute 1e-12) -- the image is then the same configuration up
to a relabelling of the legs -- and the k' form a permutation.  All samples, modes and
candidates go through :func:`prr3.inverse_conditions` in one vectorised call.

For the three default designs (and e.g. a 3-RRR with l1 != l2) six candidates are
kept: the identity, two rotations (theta' = theta; modes mapped as their sign vectors
rolled) and three reflections, the largest relative difference seen being a few 1e-12.
The reflections have theta' = 2 pi/3 - theta for the 3-PRR (its slider 1 is mapped onto
itself) and theta' = -theta for the 3-RPR and 3-RRR (legs jointed at A_i, A1 <-> A2).
The wrong candidates change reachability and differ in 1/kappa by more than 0.5 on some
sample; for the 3-PRR and 3-RRR reachability does not depend on the mode, so the indices
alone pick k'.  The orbits of the modes (:func:`mode_classes`), the classes with equal
indices, are ((1, 5), (2, 3, 4, 6, 7, 8)) for the 3-PRR and the 3-RRR, ((1,),) for the
3-RPR.

**Hand-written for the 3-PRR** (:class:`Symmetry`, :data:`SYMMETRIES`,
:func:`apply_symmetry`, :func:`symmetry_between`), with the legs' correspondence:

* rotation by 120 k degrees: P -> Rot^k P, theta unchanged, leg i -> leg i+k,
  signs (s1, s2, s3) -> roll by k.  Modes 2 -> 3 -> 4 and 6 -> 7 -> 8.
* reflection in the axis x = 0 (through A3): (x, y, theta) -> (-x, y, 2 pi/3 - theta),
  leg 1 -> leg 1 (its slider reversed), legs 2 <-> 3, signs -> (-s1, -s3, -s2).
  Mode 1 -> mode 5 (all signs reversed), 2 -> 6.

Composing the two gives, for every k in 1..4, a symmetry that maps mode k onto
mode k + 4; this is why the paper studies only modes 1 and 2.  The symmetries found
for the 3-PRR are exactly these six, with the same mode maps (the tests check it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import checks
from ..motion.jacobians import inverse_conditions
from ..motion.kinematics import MODES, check_mode, mode_of_signs

__all__ = ["mode_of_signs", "Symmetry", "SYMMETRIES", "apply_symmetry", "symmetry_between",
           "ModeSymmetry", "find_symmetries", "induced_mode_map", "mode_classes"]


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


# ---------------------------------------------------------------------------------------
# symmetries found on sampled poses, for any architecture

#: Default relative tolerance on the 1/kappa values of a pose and of its image.
RTOL = 1e-9
#: 1/kappa values below this are compared with the absolute tolerance ``RTOL * _FLOOR``.
_FLOOR = 1e-3
_MAX_DRAWS, _MIN_DRAWS = 1000, 10**6  # poses drawn to find reachable ones: at most max(1000 n, 1e6)


@dataclass(frozen=True)
class ModeSymmetry:
    """A symmetry of a design, as found on sampled poses (see :func:`find_symmetries`).

    The pose (x, y, theta) in mode k is mapped onto (x', y', theta') in mode
    ``mode_map[k]``, with P' the image of P under the plane isometry and
    ``theta' = eps theta + c``.

    Attributes
    ----------
    k : int                 rotation by 120 k degrees about O (k = 0, 1, 2) ...
    reflect : bool          ... preceded by the reflection in x = 0 (then eps = -1).
    offset : int            c = 2 pi offset / 3 (offset = 0, 1, 2).
    mode_pairs : tuple      ``((mode, image mode), ...)`` for every mode of the architecture.
    max_difference : float  largest relative difference of the 1/kappa values of a reachable
                            sample and of its image seen (not part of the value's identity).
    n_samples : int         poses it was tested on (not part of the value's identity).
    """

    k: int
    reflect: bool
    offset: int
    mode_pairs: tuple
    max_difference: float = field(default=0.0, compare=False)
    n_samples: int = field(default=0, compare=False)

    @property
    def eps(self) -> int:
        """+1 for a rotation, -1 for a reflection: theta' = eps theta + c."""
        return -1 if self.reflect else 1

    @property
    def c(self) -> float:
        """The orientation offset c, rad (0, 2 pi/3 or 4 pi/3)."""
        return 2.0 * math.pi * self.offset / 3.0

    @property
    def mode_map(self) -> dict:
        """``{mode: image mode}`` for every working mode of the architecture."""
        return dict(self.mode_pairs)

    @property
    def isometry(self) -> Symmetry:
        """The plane isometry alone, as a :class:`Symmetry` of the base."""
        return Symmetry(self.k, self.reflect)

    @property
    def is_identity(self) -> bool:
        """The identity (k = 0, no reflection, c = 0)."""
        return self.k == 0 and not self.reflect and self.offset == 0

    def apply(self, x, y, theta):
        """Image poses: x', y' (mm) and theta' (rad, not reduced), arrays of the broadcast shape."""
        return _image(self.k, self.reflect, self.offset, np.asarray(x, dtype=float),
                      np.asarray(y, dtype=float), np.asarray(theta, dtype=float))

    def __str__(self):
        c = ("", "2pi/3", "4pi/3")[self.offset]
        th = ("-theta" if self.reflect else "theta") if not c else (
            f"{c} - theta" if self.reflect else f"theta + {c}")
        modes = ", ".join(f"{a}->{b}" for a, b in self.mode_pairs)
        iso = {(0, False): "identity", (0, True): "reflection in x = 0"}.get((self.k, self.reflect),
                                                                           str(self.isometry))
        return f"{iso}; theta' = {th}; modes {modes}"


def _image(k, reflect, offset, x, y, theta):
    """(x, y, theta) -> the reflection (if ``reflect``), then Rot(120 k deg); theta' = eps theta + c.

    k, reflect and offset may be arrays broadcasting with the poses.
    """
    eps = np.where(reflect, -1.0, 1.0)
    x, theta = eps * x, eps * theta
    a = 2.0 * np.pi * np.asarray(k) / 3.0
    co, sn = np.cos(a), np.sin(a)
    return co * x - sn * y, sn * x + co * y, theta + 2.0 * np.pi * np.asarray(offset) / 3.0


#: The 18 candidates (k, reflect, offset), the identity first.
_CANDIDATES = tuple((k, refl, j) for refl in (False, True) for k in range(3) for j in range(3))


def _relative(a, b):
    """|a - b| / max(|a|, |b|, 1e-3), elementwise (NaN where either is NaN)."""
    with np.errstate(invalid="ignore"):
        return np.abs(a - b) / np.maximum(np.maximum(np.abs(a), np.abs(b)), _FLOOR)


def _differences(design, x, y, theta, xi, yi, ti):
    """Compare every mode at poses (n,) with every mode at their images (..., n).

    Returns ``same_reach`` (..., M, M): reachable in k' at every image iff reachable in
    k at the pose, and ``worst`` (..., M, M): the largest relative difference of the three
    1/kappa over the samples reachable in both (0 if none; NaN if a value is NaN).
    """
    modes = np.asarray(design.architecture.modes)
    a = inverse_conditions(design, x[..., None], y[..., None], theta[..., None], modes)
    b = inverse_conditions(design, xi[..., None], yi[..., None], ti[..., None], modes)
    ra, rb = a.reachable[..., :, :, None], b.reachable[..., :, None, :]   # (n, M, 1), (..., n, 1, M)
    same_reach = np.all(ra == rb, axis=-3)
    both = ra & rb
    worst = np.max([np.where(both, _relative(getattr(a, name)[..., :, :, None],
                                              getattr(b, name)[..., :, None, :]), 0.0)
                    for name in ("A_bar", "B", "K_bar")], axis=0)  # NaN propagates: no match
    return same_reach, np.max(worst, axis=-3)


def _mode_map(modes, same_reach, worst, rtol):
    """The permutation k -> k' of (M, M) matches, as ((k, k'), ...), or None if there is none."""
    match = same_reach & (worst <= rtol)
    if not np.all(match.sum(axis=1) == 1):
        return None
    img = np.argmax(match, axis=1)
    if len(set(img.tolist())) != len(modes):
        return None
    return tuple((int(modes[i]), int(modes[j])) for i, j in enumerate(img))


def _check_rtol(rtol) -> float:
    rtol = float(checks.finite("rtol", rtol))
    if not 0.0 < rtol < 1e-3:
        raise ValueError(f"rtol must be a relative tolerance in (0, 1e-3), got {rtol!r}")
    return rtol


def induced_mode_map(design, x, y, theta, x_image, y_image, theta_image, rtol: float = RTOL):
    """The mode map under which poses and given image poses are the same configurations.

    Parameters
    ----------
    design : Design, RPRDesign or RRRDesign
    x, y, theta : array_like, shape (n,)
        Sample poses: P (mm) and orientation (rad).
    x_image, y_image, theta_image : array_like, shape (n,)
        Their images (mm, rad), e.g. under a candidate symmetry.
    rtol : float, optional
        Relative tolerance on the 1/kappa values (values below 1e-3: absolute tolerance
        ``rtol * 1e-3``).

    Returns
    -------
    dict or None
        ``{mode: image mode}`` if for every mode k exactly one mode k' has the images
        reachable in k' iff the poses are reachable in k and the 1/kappa of A_bar, B and
        K_bar equal at every reachable sample, and these k' are a permutation; else None.
    """
    rtol = _check_rtol(rtol)
    P = [np.atleast_1d(checks.finite(n, v)).astype(float) for n, v in
         (("x", x), ("y", y), ("theta", theta), ("x_image", x_image), ("y_image", y_image),
          ("theta_image", theta_image))]
    P = np.broadcast_arrays(*P)
    if P[0].ndim != 1:
        raise ValueError(f"poses must be one-dimensional arrays of samples, got shape {P[0].shape}")
    pairs = _mode_map(design.architecture.modes, *_differences(design, *P), rtol)
    return None if pairs is None else dict(pairs)


def _sample(design, n, rng):
    """n poses reachable in some mode and n unreachable in every mode, drawn in the extent square.

    Returns x, y (mm) and theta (rad), each of shape (2 n,), the reachable poses first.
    """
    E = float(design.architecture.extent(design))
    modes = np.asarray(design.architecture.modes)
    kept = {True: [], False: []}
    count = {True: 0, False: 0}
    batch, drawn = max(16 * n, 4096), 0
    while drawn < max(_MAX_DRAWS * n, _MIN_DRAWS):
        P = np.column_stack([rng.uniform(-E, E, (batch, 2)), rng.uniform(-math.pi, math.pi, batch)])
        drawn += batch
        ok = inverse_conditions(design, P[:, :1], P[:, 1:2], P[:, 2:], modes).reachable.any(axis=1)
        for flag in (True, False):
            sel = P[ok == flag][: n - count[flag]]
            kept[flag].append(sel)
            count[flag] += len(sel)
        if count[True] == n and count[False] == n:
            return np.concatenate(kept[True] + kept[False]).T
    raise ValueError(f"found only {count[True]} of {n} reachable poses among {drawn} drawn in the square "
                     f"of half width {E:g} mm: the workspace of {design!r} is too small to sample")


def find_symmetries(design, n_samples: int = 200, seed: int = 0, rtol: float = RTOL) -> tuple:
    """The symmetries of a design's working modes, found on random poses.

    Parameters
    ----------
    design : Design, RPRDesign or RRRDesign
    n_samples : int, optional
        Number of poses reachable in some mode drawn in the square of half width
        ``design.architecture.extent(design)`` (mm) with theta uniform in (-pi, pi]; as many
        poses unreachable in every mode are drawn too.  At least 1.
    seed : int, optional
        Seed of the random generator (:func:`numpy.random.default_rng`).
    rtol : float, optional
        Relative tolerance on the 1/kappa values (see :func:`induced_mode_map`).

    Returns
    -------
    tuple of ModeSymmetry
        The candidates kept (see the module docstring), the identity first.

    Raises
    ------
    ValueError
        If ``n_samples`` is not an integer >= 1, ``rtol`` not in (0, 1e-3), or no reachable
        pose is found.
    """
    n = checks.integer("n_samples", n_samples, 1, 10**6)
    rtol = _check_rtol(rtol)
    x, y, theta = _sample(design, n, np.random.default_rng(seed))
    cand = np.array(_CANDIDATES, dtype=np.int64)[:, :, None]            # (18, 3, 1)
    xi, yi, ti = _image(cand[:, 0], cand[:, 1].astype(bool), cand[:, 2], x, y, theta)  # (18, 2n)
    same_reach, worst = _differences(design, x, y, theta, xi, yi, ti)  # (18, M, M)
    modes = design.architecture.modes
    found = []
    for (k, refl, j), s, w in zip(_CANDIDATES, same_reach, worst):
        pairs = _mode_map(modes, s, w, rtol)
        if pairs is not None:
            seen = max(float(w[i, modes.index(b)]) for i, (_, b) in enumerate(pairs))
            found.append(ModeSymmetry(k, bool(refl), j, pairs, seen, x.size))
    return tuple(found)


def mode_classes(design, n_samples: int = 200, seed: int = 0, rtol: float = RTOL) -> tuple:
    """The working modes grouped into classes of equal indices.

    The orbits of the modes under the symmetries of :func:`find_symmetries` (same
    parameters): modes of one class have the same 1/kappa of A_bar, B and K_bar at
    corresponding poses, hence the same loci up to the isometry and the same global index.

    Returns
    -------
    tuple of tuple of int
        Each class sorted, the classes sorted (e.g. ``((1, 5), (2, 3, 4, 6, 7, 8))``).
    """
    root = {m: m for m in design.architecture.modes}

    def find(m):
        while root[m] != m:
            m = root[m]
        return m

    for sym in find_symmetries(design, n_samples, seed, rtol):
        for a, b in sym.mode_pairs:
            ra, rb = find(a), find(b)
            root[max(ra, rb)] = min(ra, rb)
    classes = {}
    for m in root:
        classes.setdefault(find(m), []).append(m)
    return tuple(sorted(tuple(sorted(c)) for c in classes.values()))
