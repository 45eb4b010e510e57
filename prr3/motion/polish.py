"""From candidate orientations to distinct poses: the second half of :mod:`prr3.motion.assembly`.

A candidate orientation of the closure function (:mod:`prr3.motion.closure`) becomes one or
more poses (u = C_1 - B_1 from the elimination's linear system, or the line-circle
intersections where that system is unreliable), each polished by Newton's method on the
three loop equations; :func:`_merge` groups the accepted ones per problem, merges those
within :data:`MERGE_TOL` and sorts them by theta.  Arrays are flat over candidates, with
the index of their problem (``item``) in the batch; data are centred and scaled to unit
size by :mod:`prr3.motion.assembly`.
"""
from __future__ import annotations

import math

import numpy as np

from .closure import MAX_SOLUTIONS, terms

#: Two solutions closer than this (rad; position relative to the data's size) are one.
MERGE_TOL = 1e-6
_NEWTON = 40         # Newton steps at most (linear convergence at a double root: 2^-40)
_LC_TOL = 1e-2       # |D| below this times |w_2||w_3|, or |u| off d_1 by more: also line-circle poses
_SELF_TOL = 1e-7     # |w_i| and |g_i| below this (unit-size data) at a solution: a self-motion


def _poses_at(q, e, d, item, theta, route):
    """Candidate poses at orientations ``theta`` (flat arrays, with item indices and routes).

    Returns (item, u (M, 2), theta, route), where u = C_1 - B_1: u = N / (2D), and
    also, where that is unreliable -- the linear system near singular (|D| small:
    two solutions may share this orientation) or |u| far from d_1 -- the two
    intersections of the better-conditioned equation 2 w_k.u = g_k with the
    circle |u| = d_1.  Newton's method and the residual test sort them out.
    """
    qi, ei, di = q[item], e[item], d[item]
    wx, wy, g, Nx, Ny, D = terms(qi, ei, di, np.cos(theta)[:, None], np.sin(theta)[:, None])
    wx, wy, g, Nx, Ny, D = wx[:, 0], wy[:, 0], g[:, 0], Nx[:, 0], Ny[:, 0], D[:, 0]
    wn = np.hypot(wx, wy)                               # (M, 2): |w_2|, |w_3|
    with np.errstate(divide="ignore", invalid="ignore"):
        u0 = np.stack([Nx, Ny], axis=-1) / (2.0 * D[:, None])
        off = ~(np.abs(np.hypot(u0[:, 0], u0[:, 1]) - di[:, 0]) <= _LC_TOL * di[:, 0])
    singular = np.abs(D) <= _LC_TOL * wn[:, 0] * wn[:, 1]
    rows = np.arange(theta.size)
    k = np.argmax(wn, axis=1)
    nk = np.maximum(wn[rows, k], 1e-300)
    n = np.stack([wx[rows, k], wy[rows, k]], axis=-1) / nk[:, None]
    # w_2 = w_3 = 0 (a self-motion's orientation): any direction will do
    n = np.where((wn[rows, k] > 1e-150)[:, None], n, np.array([1.0, 0.0]))
    foot = (g[rows, k] / (2.0 * nk))[:, None] * n
    tau = np.sqrt(np.maximum(di[:, 0] ** 2 - np.sum(foot ** 2, axis=1), 0.0))[:, None]
    perp = np.stack([-n[:, 1], n[:, 0]], axis=-1)
    lc = (singular | off)[:, None]
    u = np.concatenate([np.where(singular[:, None], np.nan, u0), np.where(lc, foot + tau * perp, np.nan),
                        np.where(lc, foot - tau * perp, np.nan)])
    keep = np.all(np.isfinite(u), axis=1)
    tile = lambda a: np.tile(a, 3)[keep]  # noqa: E731
    return tile(item), u[keep], tile(theta), tile(route)


def _self_motion(q, e, d, item, theta):
    """At polished orientations: does the linear system vanish (w_2 = w_3 = 0, g = 0)?

    Then every u on the circle |u| = d_1 closes the legs: a continuum of assemblies
    at this orientation (e.g. a platform congruent to the base triangle, equal legs).
    """
    wx, wy, g, _, _, _ = terms(q[item], e[item], d[item], np.cos(theta)[:, None], np.sin(theta)[:, None])
    return (np.max(np.hypot(wx[:, 0], wy[:, 0]), axis=1) <= _SELF_TOL) & (np.max(np.abs(g[:, 0]), axis=1) <= _SELF_TOL)


def _position_from_u(b, p, item, u, theta):
    """X (the platform frame's origin) from u = C_1 - B_1 and theta."""
    c, s = np.cos(theta), np.sin(theta)
    p1 = p[item, 0]
    rp1 = np.stack([c * p1[:, 0] - s * p1[:, 1], s * p1[:, 0] + c * p1[:, 1]], axis=-1)
    return b[item, 0] + u - rp1


def _leg_errors(b, p, d, item, X, theta):
    """Relative leg-length errors | |C_i - B_i| - d_i | / d_i, (M, 3)."""
    c, s = np.cos(theta)[:, None], np.sin(theta)[:, None]
    P = p[item]
    C = X[:, None, :] + np.stack([c * P[..., 0] - s * P[..., 1], s * P[..., 0] + c * P[..., 1]], axis=-1)
    L = np.linalg.norm(C - b[item], axis=-1)
    return np.abs(L - d[item]) / d[item]


def _newton(b, p, d, item, X, theta):
    """Polish poses on the three loop equations (|C_i - B_i|^2 - d_i^2) / (2 d_i) = 0."""
    X = X.copy()
    theta = theta.copy()
    active = np.ones(theta.size, dtype=bool)
    P, Bi, Di = p[item], b[item], d[item]
    for _ in range(_NEWTON):
        if not active.any():
            break
        a = np.flatnonzero(active)
        c, s = np.cos(theta[a])[:, None], np.sin(theta[a])[:, None]
        rp = np.stack([c * P[a, :, 0] - s * P[a, :, 1], s * P[a, :, 0] + c * P[a, :, 1]], axis=-1)
        v = X[a, None, :] + rp - Bi[a]                                   # C_i - B_i
        F = (np.sum(v * v, axis=-1) - Di[a] ** 2) / (2.0 * Di[a])
        J = np.concatenate([v, np.sum(v * np.stack([-rp[..., 1], rp[..., 0]], axis=-1), axis=-1,
                                      keepdims=True)], axis=-1) / Di[a][..., None]
        det = np.linalg.det(J)
        good = np.abs(det) > 1e-14
        step = np.zeros((a.size, 3))
        if good.any():
            step[good] = np.linalg.solve(J[good], F[good][..., None])[..., 0]
        if (~good).any():
            # singular Jacobian (a double root, or a parallel singularity): least-squares step
            step[~good] = (np.linalg.pinv(J[~good], rcond=1e-13) @ F[~good][..., None])[..., 0]
        step[:, 2] = np.clip(step[:, 2], -0.5, 0.5)
        X[a] -= step[:, :2]
        theta[a] -= step[:, 2]
        done = (np.max(np.abs(step), axis=1) <= 1e-15) | ~np.all(np.isfinite(step), axis=1)
        active[a[done]] = False
    return X, theta


def _wrap(theta):
    """Angles into [-pi, pi)."""
    t = np.mod(theta + math.pi, 2.0 * math.pi) - math.pi
    return np.where(t >= math.pi, -math.pi, t)


def _merge(nb, item, X, theta, route, err):
    """Group accepted poses by item, merge those within MERGE_TOL, sort by theta; pad to 6."""
    n6 = MAX_SOLUTIONS
    poses = np.full((nb, n6, 3), np.nan)
    resid = np.full((nb, n6), np.nan)
    byp = np.zeros((nb, n6), dtype=bool)
    bys = np.zeros((nb, n6), dtype=bool)
    count = np.zeros(nb, dtype=np.int64)
    if item.size == 0:
        return poses, count, resid, byp, bys
    order = np.lexsort((err, item))           # by item, best residual first
    item, X, theta, route, err = item[order], X[order], theta[order], route[order], err[order]
    starts = np.searchsorted(item, np.arange(nb + 1))
    kmax = int(np.max(np.diff(starts)))
    pos = np.arange(item.size) - starts[item]
    PX = np.full((nb, kmax, 2), np.nan)
    PT = np.full((nb, kmax), np.nan)
    PR = np.full((nb, kmax), -1, dtype=np.int8)
    PE = np.full((nb, kmax), np.nan)
    PX[item, pos] = X
    PT[item, pos] = theta
    PR[item, pos] = route
    PE[item, pos] = err
    have = np.isfinite(PT)
    dth = np.abs(_wrap(PT[:, :, None] - PT[:, None, :]))
    dx = np.max(np.abs(PX[:, :, None, :] - PX[:, None, :, :]), axis=-1)
    close = (np.maximum(dth, dx) <= MERGE_TOL) & have[:, :, None] & have[:, None, :]
    keep = np.zeros_like(have)
    for j in range(kmax):
        keep[:, j] = have[:, j] & ~np.any(keep[:, :j] & close[:, :j, j], axis=1)
    # which routes reach each kept pose
    reach_p = np.any(close & (PR == 0)[:, None, :], axis=2)
    reach_s = np.any(close & (PR == 1)[:, None, :], axis=2)
    # at most six, best residuals first (the candidates are in residual order)
    rank = np.cumsum(keep, axis=1)
    keep &= rank <= n6
    count = keep.sum(axis=1)
    # sort the kept ones by theta, the others last; at least six columns
    if kmax < n6:
        padn = n6 - kmax
        keep = np.pad(keep, ((0, 0), (0, padn)))
        PX = np.pad(PX, ((0, 0), (0, padn), (0, 0)), constant_values=np.nan)
        PT, PE = (np.pad(A, ((0, 0), (0, padn)), constant_values=np.nan) for A in (PT, PE))
        reach_p, reach_s = (np.pad(A, ((0, 0), (0, padn))) for A in (reach_p, reach_s))
    srt = np.argsort(np.where(keep, PT, np.inf), axis=1, kind="stable")[:, :n6]
    sel = np.take_along_axis(keep, srt, axis=1)
    poses[..., :2] = np.where(sel[..., None], np.take_along_axis(PX, srt[..., None], axis=1), np.nan)
    poses[..., 2] = np.where(sel, np.take_along_axis(PT, srt, axis=1), np.nan)
    resid[:] = np.where(sel, np.take_along_axis(PE, srt, axis=1), np.nan)
    byp[:] = sel & np.take_along_axis(reach_p, srt, axis=1)
    bys[:] = sel & np.take_along_axis(reach_s, srt, axis=1)
    return poses, count, resid, byp, bys
