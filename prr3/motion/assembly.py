"""Every assembly mode: the direct kinematics of a planar three-legged manipulator, 3-RPR form.

Once the actuated joints are known, each of the planar 3-PRR, 3-RPR and 3-RRR
manipulators is a 3-RPR with locked legs: three known base points ``B_i``, three
platform points ``p_i`` given in the platform frame, and three leg lengths
``d_i = |C_i - B_i|`` with ``C_i = (x, y) + Rot(theta) p_i``.  This module
finds every real pose (x, y, theta) closing the three legs.

The closure function f(theta) of the elimination and its candidate roots, by two independent
routes (a tan-half-angle sextic and a theta scan), are in :mod:`prr3.motion.closure`.

Every candidate of either route is turned into a pose (u = C_1 - B_1 from the
linear system of the elimination; where that system is near singular, |D| small, or gives |u| far from
d_1, also the two line-circle intersections of one linear equation with
|u| = d_1: two solutions may share an orientation), then polished by Newton's
method on the three original loop equations, and kept only if every leg
length is met to ``1e-9`` relative.  Kept poses closer than ``1e-6`` (rad in
theta, and design-scale-relative in position) are one solution: a double root
(or a near-double root below that resolution) is reported once.  Those steps are in
:mod:`prr3.motion.polish`.

What is guaranteed:

* every returned pose meets every leg length to 1e-9 relative (checked on the
  original equations, not trusted from a polynomial);
* returned poses are pairwise more than 1e-6 apart;
* a real solution can be missed only if *both* routes miss it: the polynomial
  route only if rounding moves its root off the real axis by more than 1e-5
  rad (ill-conditioned coefficients: clusters of roots, badly scaled data),
  and the scan only if it shares a scan cell (2 pi / n_scan) with another root
  and is not a local minimum of |f|.  Which route found each solution is
  recorded (:class:`AssemblyModes`), and the tests check that the two agree on
  random general designs.  Close to a self-motion (below) the solutions near
  the continuum are so ill-conditioned (several poses at nearly one
  orientation) that some may be missed: e.g. within 1e-3 mm of the 3-PRR's
  self-motion of notebook 10.

Degenerate input: three coincident platform points (orientation undetermined)
raise ValueError.  Where the platform has a continuum of assemblies -- f
vanishes for every theta (e.g. three coincident base points with a reachable
common point), or the linear system vanishes at a solution's orientation
(w_2 = w_3 = 0 and g = 0: a platform congruent to the base triangle with equal
legs translates on a circle) -- :func:`assembly_modes` raises ValueError and
the batch solver flags the case in ``continuum``.  Coincident base points (two of them), collinear base or
platform points, and solutions on a parallel singularity are handled like any
others.

Data are centred and scaled to unit size before solving, so the tolerances
above are independent of the units.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .closure import MAX_SOLUTIONS, closure, polynomial_thetas, relative, scan_thetas
from .polish import MERGE_TOL  # noqa: F401  (its callers import it from here, with RTOL)
from .polish import _leg_errors, _merge, _newton, _position_from_u, _poses_at, _self_motion, _wrap

__all__ = ["AssemblyModes", "AssemblyBatch", "assembly_modes", "solve_assembly", "assembly_modes_batch"]

#: Orientation samples of the scan route (one every degree).
N_SCAN = 360
#: A leg length is met when | |C_i - B_i| - d_i | <= RTOL d_i.
RTOL = 1e-9
_ZERO_F = 1e-11      # f is identically zero if all its samples are below this times its terms' size


# --------------------------------------------------------------------------------------------
# validation and scaling

def _as_points(name: str, value, trailing: tuple) -> np.ndarray:
    shape_txt = "(..., " + ", ".join(map(str, trailing)) + ")"
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of shape {shape_txt} of finite numbers (mm), "
                         f"got {value!r}") from None
    if a.ndim < len(trailing) or a.shape[a.ndim - len(trailing):] != trailing:
        raise ValueError(f"{name} must have shape {shape_txt}, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite (no NaN or inf), got {value!r}")
    return a


def _validate(base_points, platform_points, lengths):
    b = _as_points("base_points", base_points, (3, 2))
    p = _as_points("platform_points", platform_points, (3, 2))
    d = _as_points("lengths", lengths, (3,))
    if np.any(d <= 0.0):
        raise ValueError(f"lengths must be positive (0 < d_i < inf, mm), got {lengths!r}")
    size = max(float(np.max(np.abs(b))) if b.size else 0.0, float(np.max(np.abs(p))) if p.size else 0.0,
               float(np.max(d)) if d.size else 0.0)
    shape = np.broadcast_shapes(b.shape[:-2], p.shape[:-2], d.shape[:-1])
    b = np.broadcast_to(b, shape + (3, 2)).reshape(-1, 3, 2)
    p = np.broadcast_to(p, shape + (3, 2)).reshape(-1, 3, 2)
    d = np.broadcast_to(d, shape + (3,)).reshape(-1, 3)
    apart = _cannot_close(b, p, d)
    spread = np.max(np.linalg.norm(p - p.mean(axis=-2, keepdims=True), axis=-1), axis=-1)
    # a platform tiny beside its legs is one that cannot close them, not one of undetermined orientation
    if np.any((spread <= 1e-12 * size) & ~apart):
        raise ValueError("platform_points: the three platform points coincide, so the platform's "
                         "orientation is undetermined (a continuum of solutions)")
    return b, p, d, shape, apart


def _cannot_close(b, p, d) -> np.ndarray:
    """Problems (n,) that have no assembly because two legs cannot reach each other's platform point.

    C_i = B_i + d_i u_i with |u_i| = 1, so |C_i - C_j| = |p_i - p_j| can only lie within
    |B_i - B_j| -+ (d_i + d_j): a necessary condition, decided before any root is sought
    (far outside the range of the solvers' scaling, e.g. legs of 1e15 mm on a 100 mm platform).
    """
    out = np.zeros(b.shape[0], dtype=bool)
    for i, j in ((0, 1), (1, 2), (2, 0)):
        gap = np.abs(np.linalg.norm(b[:, i] - b[:, j], axis=-1) - np.linalg.norm(p[:, i] - p[:, j], axis=-1))
        out |= gap > (d[:, i] + d[:, j]) * (1.0 + 1e-9)
    return out


def _normalise(b, p, d):
    """Centre base and platform points on their centroids and scale everything to unit size."""
    cb = b.mean(axis=1)
    cp = p.mean(axis=1)
    bn = b - cb[:, None]
    pn = p - cp[:, None]
    s = np.maximum.reduce([np.max(np.abs(bn), axis=(1, 2)), np.max(np.abs(pn), axis=(1, 2)),
                           np.max(d, axis=1)])
    return bn / s[:, None, None], pn / s[:, None, None], d / s[:, None], cb, cp, s


# --------------------------------------------------------------------------------------------
# results

@dataclass(frozen=True)
class AssemblyModes:
    """Every assembly mode at one set of base points, platform points and leg lengths.

    Attributes
    ----------
    poses : ndarray, shape (k, 3)
        (x, y, theta): the platform frame's origin (mm) and orientation (rad, in
        [-pi, pi)), sorted by theta; k <= 6.
    residual : ndarray, shape (k,)
        max_i | |C_i - B_i| - d_i | / d_i at each pose (<= 1e-9).
    by_polynomial, by_scan : ndarray of bool, shape (k,)
        Which root-finding route found each pose (both, normally).
    """

    poses: np.ndarray
    residual: np.ndarray
    by_polynomial: np.ndarray
    by_scan: np.ndarray

    @property
    def count(self) -> int:
        return int(self.poses.shape[0])


@dataclass(frozen=True)
class AssemblyBatch:
    """Assembly modes of a batch of problems (batch shape ``S``).

    Attributes
    ----------
    poses : ndarray, shape S + (6, 3)
        (x, y, theta) of each solution, sorted by theta, NaN-padded after ``count``.
    count : ndarray of int, shape S       number of real solutions, 0..6.
    residual : ndarray, shape S + (6,)    relative leg-length error (NaN-padded).
    by_polynomial, by_scan : ndarray of bool, shape S + (6,)
    continuum : ndarray of bool, shape S
        A continuum of assemblies (self-motion); ``count`` is 0 there.
    """

    poses: np.ndarray
    count: np.ndarray
    residual: np.ndarray
    by_polynomial: np.ndarray
    by_scan: np.ndarray
    continuum: np.ndarray


def assembly_modes_batch(base_points, platform_points, lengths, n_scan: int = N_SCAN) -> AssemblyBatch:
    """Every real direct-kinematics solution of a batch of planar 3-RPR problems.

    Parameters
    ----------
    base_points : array_like, shape S + (3, 2)
        B_i in the base frame, mm.
    platform_points : array_like, shape S + (3, 2)
        p_i in the platform frame, mm (C_i = (x, y) + Rot(theta) p_i).
    lengths : array_like, shape S + (3,)
        Leg lengths d_i = |C_i - B_i| > 0, mm.  The three broadcast together.
    n_scan : int
        Orientation samples of the scan route (default 360).

    Returns
    -------
    AssemblyBatch
        See the module docstring for what is guaranteed.
    """
    if int(n_scan) != n_scan or n_scan < 16:
        raise ValueError(f"n_scan must be an integer >= 16, got {n_scan!r}")
    b0, p0, d0, shape, apart = _validate(base_points, platform_points, lengths)
    b, p, d, cb, cp, scl = _normalise(b0, p0, d0)
    nb = b.shape[0]
    q, e = relative(b, p)
    grid = -math.pi + (2.0 * math.pi / n_scan) * np.arange(int(n_scan))
    f, size = closure(q, e, d, np.broadcast_to(grid, (nb, grid.size)))
    flat = np.max(np.abs(f), axis=1) <= _ZERO_F * np.maximum(np.max(size, axis=1), 1e-300)
    # route 1: t = infinity where |f| is largest
    theta0 = grid[np.argmax(np.abs(f), axis=1)] - math.pi
    th_poly = polynomial_thetas(q, e, d, theta0)
    th_scan = scan_thetas(q, e, d, f, grid)
    routes = np.concatenate([np.zeros(th_poly.shape, dtype=np.int8), np.ones(th_scan.shape, dtype=np.int8)],
                            axis=1)
    th_all = np.concatenate([th_poly, th_scan], axis=1)
    th_all[flat] = np.nan
    item = np.broadcast_to(np.arange(nb)[:, None], th_all.shape)
    ok = np.isfinite(th_all)
    it, th, rt = item[ok], th_all[ok], routes[ok]
    # orientation -> u = C_1 - B_1 -> X, remembering the route of each candidate
    it2, u, th2, rt2 = _poses_at(q, e, d, it, th, rt)
    X = _position_from_u(b, p, it2, u, th2)
    X, th2 = _newton(b, p, d, it2, X, th2)
    err = np.max(_leg_errors(b, p, d, it2, X, th2), axis=1)
    good = np.isfinite(err) & (err <= RTOL)
    continuum = flat.copy()
    continuum[np.unique(it2[good][_self_motion(q, e, d, it2[good], th2[good])])] = True
    continuum &= ~apart  # no assembly at all, whatever the scaled closure function looks like
    good &= ~continuum[it2] & ~apart[it2]
    it2, X, th2, rt2, err = it2[good], X[good], _wrap(th2[good]), rt2[good], err[good]
    poses, count, resid, byp, bys = _merge(nb, it2, X, th2, rt2, err)
    # back to the caller's frame and units: X = s X' + c_B - Rot(theta) c_P
    th_out = poses[..., 2]
    c, s = np.cos(th_out), np.sin(th_out)
    x = scl[:, None] * poses[..., 0] + cb[:, 0:1] - (c * cp[:, 0:1] - s * cp[:, 1:2])
    y = scl[:, None] * poses[..., 1] + cb[:, 1:2] - (s * cp[:, 0:1] + c * cp[:, 1:2])
    out = np.stack([x, y, th_out], axis=-1)
    # the residual, recomputed in the caller's units
    n6 = MAX_SOLUTIONS
    itf = np.repeat(np.arange(nb), n6)
    valid = np.isfinite(out[..., 2]).reshape(-1)
    r = np.full(nb * n6, np.nan)
    if valid.any():
        o = out.reshape(-1, 3)[valid]
        r[valid] = np.max(_leg_errors(b0, p0, d0, itf[valid], o[:, :2], o[:, 2]), axis=1)
    return AssemblyBatch(
        poses=out.reshape(shape + (n6, 3)), count=count.reshape(shape), residual=r.reshape(shape + (n6,)),
        by_polynomial=byp.reshape(shape + (n6,)), by_scan=bys.reshape(shape + (n6,)),
        continuum=continuum.reshape(shape))


def solve_assembly(base_points, platform_points, lengths, n_scan: int = N_SCAN) -> AssemblyModes:
    """Every assembly mode of one problem, with which route found each (see :func:`assembly_modes`).

    Raises
    ------
    ValueError
        For bad input (the message names the argument), or where the platform
        has a continuum of assemblies (self-motion).
    """
    for name, v, shp in (("base_points", base_points, (3, 2)), ("platform_points", platform_points, (3, 2)),
                         ("lengths", lengths, (3,))):
        a = _as_points(name, v, shp)
        if a.shape != shp:
            raise ValueError(f"{name} must have shape {shp}, got shape {a.shape}")
    r = assembly_modes_batch(base_points, platform_points, lengths, n_scan=n_scan)
    if bool(r.continuum):
        raise ValueError("lengths: at these leg lengths the platform has a continuum of assemblies "
                         "(self-motion); only isolated solutions can be listed")
    k = int(r.count)
    return AssemblyModes(poses=r.poses[:k].copy(), residual=r.residual[:k].copy(),
                         by_polynomial=r.by_polynomial[:k].copy(), by_scan=r.by_scan[:k].copy())


def assembly_modes(base_points, platform_points, lengths) -> np.ndarray:
    """Every real solution of the planar 3-RPR direct kinematics.

    Parameters
    ----------
    base_points : array_like, shape (3, 2)
        The base points B_i, mm.
    platform_points : array_like, shape (3, 2)
        The platform points p_i in the platform frame, mm.
    lengths : array_like, shape (3,)
        The leg lengths d_i = |C_i - B_i| > 0, mm.

    Returns
    -------
    ndarray, shape (k, 3), k <= 6
        Every pose (x, y, theta) -- x, y in mm, theta in rad in [-pi, pi), sorted
        by theta -- with ``C_i = (x, y) + Rot(theta) p_i`` at distance d_i from
        B_i for i = 1, 2, 3, to 1e-9 relative.  A double (or near-double, closer
        than 1e-6) root is reported once.  Shape (0, 3) if there is no solution.
        Two root-finding routes (a tan-half-angle sextic and a theta scan of the
        closure equation) are combined; see the module docstring for what is
        guaranteed.

    Raises
    ------
    ValueError
        Bad shapes, non-finite values, a non-positive length, three coincident
        platform points (the message names the argument); or a continuum of
        solutions (self-motion).
    """
    return solve_assembly(base_points, platform_points, lengths).poses
