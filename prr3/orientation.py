"""The best conditioning over the platform orientation at a position.

At a position P, leg i reaches its C_i iff |h_i(theta)| <= l, where the
distance of C_i to the i-th prismatic line is a sinusoid in theta:

    h_i(theta) = n_i^T (P - A_i) + r cos(theta + delta_i),   delta_i = phi_i - angle(n_i).

So the reachable set of theta is an intersection of (at most two) arcs per
leg, computed here in closed form.  At an end of a reachable arc one leg is
perpendicular to its slider (m_i = 0, a serial singularity): 1/kappa(B) and
1/kappa(K_bar) vanish there, but 1/kappa(A_bar) does not, and it often peaks
there in a square-root shaped cusp that a plain theta grid misses.

``method="exact"``: the best value is the larger of (a) the values at every
arc end, and (b) the maxima of a coarse theta grid, each refined by a bounded
golden-section search within its neighbouring grid cells (clipped to its
reachable arc).  ``method="grid"``: the plain maximum over the theta samples
(the "paper protocol" of Table 1 uses 24 samples, one every 15 degrees).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from .conditioning import inv_cond3
from .design import PHI, Design
from .kinematics import MODES, check_finite, check_mode, leg, leg_rows

__all__ = ["MATRICES", "OrientationOptimum", "best_over_theta", "reachable_theta_arcs"]

#: Names of the matrices whose conditioning is studied, in the order of the last result axis.
MATRICES = ("A_bar", "B", "K_bar")

_GOLDEN_ITERS = 48
_CLAMP = 1e-9  # relative tolerance on l^2 - h^2 when evaluating exactly at an arc end
_INVPHI = 0.6180339887498949
_EDGE_TOL = 1e-8  # rad: an optimum this close to an arc end is reported as at the end


@njit(cache=True, inline="always")
def _eval_mode(A, alpha, r, l, L, x, y, ex, ey, sg, clamp):
    """1/kappa of (A_bar, B, K_bar) at one pose; (-1, -1, -1) if unreachable."""
    e = np.empty(9)  # A_bar rows
    mabs0 = 0.0
    mmin = 1e300
    mmax = 0.0
    serial = False
    inv_m = np.empty(3)
    for i in range(3):
        disc, s, h, cx, cy = leg(A[i, 0], A[i, 1], alpha[i, 0], alpha[i, 1], r, l, x, y, ex[i], ey[i], sg[i])
        if disc < clamp * l * l:
            # within the tolerance of an arc end the leg is taken exactly
            # perpendicular to its slider (m_i = 0), the limit of the cusp
            if disc < -clamp * l * l or (clamp == 0.0 and disc < 0.0):
                return -1.0, -1.0, -1.0
            disc = 0.0
        m, lx, ly, k = leg_rows(disc, h, alpha[i, 0], alpha[i, 1], r, ex[i], ey[i], sg[i])
        e[3 * i] = lx
        e[3 * i + 1] = ly
        e[3 * i + 2] = -k / L
        am = abs(m)
        if am < mmin:
            mmin = am
        if am > mmax:
            mmax = am
        if m == 0.0:
            serial = True
            inv_m[i] = 0.0
        else:
            inv_m[i] = 1.0 / m
    icA = inv_cond3(e[0], e[1], e[2], e[3], e[4], e[5], e[6], e[7], e[8])
    icB = mmin / mmax if mmax > 0.0 else 0.0
    if serial:
        icK = 0.0
    else:
        icK = inv_cond3(e[0] * inv_m[0], e[1] * inv_m[0], e[2] * inv_m[0],
                        e[3] * inv_m[1], e[4] * inv_m[1], e[5] * inv_m[1],
                        e[6] * inv_m[2], e[7] * inv_m[2], e[8] * inv_m[2])
    return icA, icB, icK


@njit(cache=True, inline="always")
def _eval_at(A, alpha, phi, r, l, L, x, y, th, sg, clamp, which):
    ex = np.empty(3)
    ey = np.empty(3)
    for i in range(3):
        ex[i] = math.cos(th + phi[i])
        ey[i] = math.sin(th + phi[i])
    a, b, c = _eval_mode(A, alpha, r, l, L, x, y, ex, ey, sg, clamp)
    if which == 0:
        return a
    if which == 1:
        return b
    return c


@njit(cache=True)
def _arcs(normal, A, delta, r, l, x, y):
    """Maximal reachable theta arcs at P = (x, y): array (n, 2) of [start, end], start in [-pi, pi).

    A full circle is returned as [[-pi, pi]] with ``full`` True; no arc as an empty array.
    """
    pts = np.empty(12)
    npt = 0
    los = np.empty(3)
    his = np.empty(3)
    twopi = 2.0 * math.pi
    for i in range(3):
        c = normal[i, 0] * (x - A[i, 0]) + normal[i, 1] * (y - A[i, 1])
        lo = (-l - c) / r
        hi = (l - c) / r
        los[i] = lo
        his[i] = hi
        if hi < -1.0 or lo > 1.0:
            return np.empty((0, 2)), False
        a = math.acos(hi) if hi < 1.0 else 0.0
        b = math.acos(lo) if lo > -1.0 else math.pi
        if hi < 1.0:
            for v in (a - delta[i], -a - delta[i]):
                pts[npt] = (v + math.pi) % twopi - math.pi
                npt += 1
        if lo > -1.0:
            for v in (b - delta[i], -b - delta[i]):
                pts[npt] = (v + math.pi) % twopi - math.pi
                npt += 1
    if npt == 0:
        out = np.empty((1, 2))
        out[0, 0] = -math.pi
        out[0, 1] = math.pi
        return out, True
    p = np.sort(pts[:npt])
    ok = np.empty(npt, dtype=np.bool_)
    for k in range(npt):
        s = p[k]
        e = p[k + 1] if k + 1 < npt else p[0] + twopi
        mid = 0.5 * (s + e)
        good = e > s
        for i in range(3):
            cv = math.cos(mid + delta[i])
            if cv < los[i] or cv > his[i]:
                good = False
        ok[k] = good
    if not ok.any():
        return np.empty((0, 2)), False
    if ok.all():
        out = np.empty((1, 2))
        out[0, 0] = -math.pi
        out[0, 1] = math.pi
        return out, True
    # merge cyclically, starting after a non-reachable sub-arc
    k0 = 0
    while ok[k0]:
        k0 += 1
    out = np.empty((npt, 2))
    n = 0
    inside = False
    for j in range(1, npt + 1):
        k = (k0 + j) % npt
        s = p[k]
        e = p[k + 1] if k + 1 < npt else p[0] + twopi
        if ok[k]:
            if not inside:
                out[n, 0] = s
                inside = True
            out[n, 1] = e if k + 1 < npt else e  # may exceed pi when wrapping
            if k + 1 >= npt:
                pass
        else:
            if inside:
                n += 1
                inside = False
    if inside:
        n += 1
    res = out[:n].copy()
    # keep ends consistent: start in [-pi, pi), end > start (may exceed pi)
    for j in range(n):
        s = res[j, 0]
        e = res[j, 1]
        while e < s:
            e += twopi
        res[j, 1] = e
    return res, False


@njit(cache=True)
def _golden(A, alpha, phi, r, l, L, x, y, sg, w, lo, hi):
    """Golden-section search for the maximum of 1/kappa(matrix w) on [lo, hi]: (theta, value)."""
    a_ = lo
    b_ = hi
    c_ = b_ - _INVPHI * (b_ - a_)
    d_ = a_ + _INVPHI * (b_ - a_)
    fc = _eval_at(A, alpha, phi, r, l, L, x, y, c_, sg, 1e-12, w)
    fd = _eval_at(A, alpha, phi, r, l, L, x, y, d_, sg, 1e-12, w)
    for _ in range(_GOLDEN_ITERS):
        if fc >= fd:
            b_ = d_
            d_ = c_
            fd = fc
            c_ = b_ - _INVPHI * (b_ - a_)
            fc = _eval_at(A, alpha, phi, r, l, L, x, y, c_, sg, 1e-12, w)
        else:
            a_ = c_
            c_ = d_
            fc = fd
            d_ = a_ + _INVPHI * (b_ - a_)
            fd = _eval_at(A, alpha, phi, r, l, L, x, y, d_, sg, 1e-12, w)
    if fc >= fd:
        return c_, fc
    return d_, fd


@njit(cache=True)
def _scan(A, alpha, phi, r, l, L, x, y, signs, ths, cyclic, edges, best, arg, edge):
    """Evaluate samples ``ths`` of one reachable arc (or of the full circle if ``cyclic``),
    update best/arg/edge, and refine every local maximum by golden section."""
    nm = signs.shape[0]
    n = ths.shape[0]
    twopi = 2.0 * math.pi
    vals = np.empty((n, nm, 3))
    ex = np.empty(3)
    ey = np.empty(3)
    for j in range(n):
        th = ths[j]
        for i in range(3):
            ex[i] = math.cos(th + phi[i])
            ey[i] = math.sin(th + phi[i])
        is_end = edges and (j == 0 or j == n - 1)
        clamp = _CLAMP if is_end else 0.0
        for q in range(nm):
            a, b, c = _eval_mode(A, alpha, r, l, L, x, y, ex, ey, signs[q], clamp)
            vals[j, q, 0] = a
            vals[j, q, 1] = b
            vals[j, q, 2] = c
            for w in range(3):
                v = vals[j, q, w]
                if v > best[q, w]:
                    best[q, w] = v
                    arg[q, w] = (th + math.pi) % twopi - math.pi
                    edge[q, w] = is_end
    for q in range(nm):
        for w in range(3):
            for j in range(n):
                v = vals[j, q, w]
                if v < 0.0:
                    continue
                if not cyclic and (j == 0 or j == n - 1):
                    # an arc end that beats its neighbour: the maximum may sit
                    # just inside the end (square-root cusp), refine that cell
                    jn = 1 if j == 0 else n - 2
                    if v < vals[jn, q, w]:
                        continue
                    lo = min(ths[j], ths[jn])
                    hi = max(ths[j], ths[jn])
                else:
                    jp = (j - 1) % n
                    jn = (j + 1) % n
                    if v < vals[jp, q, w] or v < vals[jn, q, w]:
                        continue
                    if cyclic:
                        dth = twopi / n
                        lo = ths[j] - dth
                        hi = ths[j] + dth
                    else:
                        lo = ths[jp]
                        hi = ths[jn]
                tb, fb = _golden(A, alpha, phi, r, l, L, x, y, signs[q], w, lo, hi)
                if fb > best[q, w]:
                    best[q, w] = fb
                    arg[q, w] = (tb + math.pi) % twopi - math.pi
                    # converged onto the arc end itself: still an edge optimum
                    edge[q, w] = edges and (abs(tb - ths[0]) < _EDGE_TOL or abs(tb - ths[n - 1]) < _EDGE_TOL)


@njit(cache=True)
def _optimum_one(A, alpha, normal, phi, delta, r, l, L, x, y, signs, n_theta, exact,
                 best, arg, edge):
    """Fill best/arg/edge (n_modes, 3) at one position; return False if no theta is reachable.

    exact: the full circle is sampled on the cyclic grid of n_theta points; otherwise
    each reachable arc is sampled on its own (ends included, >= 9 samples, spacing
    <= 2 pi / n_theta), so that short arcs near the workspace boundary are not missed.
    grid: the plain samples -pi + 2 pi j / n_theta, j = 0..n_theta-1.
    """
    nm = signs.shape[0]
    twopi = 2.0 * math.pi
    for q in range(nm):
        for w in range(3):
            best[q, w] = -1.0
            arg[q, w] = np.nan
            edge[q, w] = False
    arcs, full = _arcs(normal, A, delta, r, l, x, y)
    if arcs.shape[0] == 0:
        return False
    dth = twopi / n_theta
    if not exact or full:
        ths = np.empty(n_theta)
        for j in range(n_theta):
            ths[j] = -math.pi + j * dth
        if not exact:
            # plain sampling: no refinement (cyclic=False and every sample an "end" is avoided)
            ex = np.empty(3)
            ey = np.empty(3)
            for j in range(n_theta):
                th = ths[j]
                for i in range(3):
                    ex[i] = math.cos(th + phi[i])
                    ey[i] = math.sin(th + phi[i])
                for q in range(nm):
                    a, b, c = _eval_mode(A, alpha, r, l, L, x, y, ex, ey, signs[q], 0.0)
                    if a > best[q, 0]:
                        best[q, 0] = a
                        arg[q, 0] = th
                    if b > best[q, 1]:
                        best[q, 1] = b
                        arg[q, 1] = th
                    if c > best[q, 2]:
                        best[q, 2] = c
                        arg[q, 2] = th
            return best[0, 1] >= 0.0
        _scan(A, alpha, phi, r, l, L, x, y, signs, ths, True, False, best, arg, edge)
        return True
    for k in range(arcs.shape[0]):
        s = arcs[k, 0]
        e = arcs[k, 1]
        nk = max(9, int(math.ceil((e - s) / dth)) + 1)
        ths = np.empty(nk)
        for j in range(nk):
            ths[j] = s + (e - s) * j / (nk - 1)
        ths[nk - 1] = e
        _scan(A, alpha, phi, r, l, L, x, y, signs, ths, False, True, best, arg, edge)
    return True


@njit(cache=True, parallel=True)
def _optimum_many(A, alpha, normal, phi, delta, r, l, L, xs, ys, signs, n_theta, exact,
                  best, arg, edge, reach):
    for p in prange(xs.shape[0]):
        reach[p] = _optimum_one(A, alpha, normal, phi, delta, r, l, L, xs[p], ys[p], signs,
                                n_theta, exact, best[p], arg[p], edge[p])


def _geometry(design: Design):
    normal = np.ascontiguousarray(design.normal)
    nu = np.arctan2(normal[:, 1], normal[:, 0])
    delta = PHI - nu
    return (np.ascontiguousarray(design.A), np.ascontiguousarray(design.alpha), normal,
            np.ascontiguousarray(PHI), np.ascontiguousarray(delta))


def reachable_theta_arcs(design: Design, x: float, y: float) -> np.ndarray:
    """Reachable orientations at one position, as maximal arcs.

    Returns
    -------
    ndarray, shape (n, 2)
        ``[start, end]`` in rad with start in [-pi, pi) and end > start (an
        arc crossing theta = pi ends beyond pi).  ``[[-pi, pi]]`` if every
        orientation is reachable, shape (0, 2) if none is.
    """
    x = float(check_finite("x", x))
    y = float(check_finite("y", y))
    A, alpha, normal, phi, delta = _geometry(design)
    arcs, _ = _arcs(normal, A, delta, design.r, design.l, x, y)
    return arcs


@dataclass(frozen=True)
class OrientationOptimum:
    """Best 1/kappa over theta at a batch of positions (shape ``S``).

    Attributes
    ----------
    modes : tuple of int            the working modes, in the order of axis -2.
    best : ndarray, shape S + (n_modes, 3)
        Best 1/kappa of (A_bar, B, K_bar) over reachable theta; NaN where no theta is reachable.
    theta : ndarray, shape S + (n_modes, 3)
        The orientation giving it, rad in [-pi, pi).
    at_edge : ndarray of bool, shape S + (n_modes, 3)
        The optimum lies at an end of a reachable arc (a leg perpendicular to its slider).
    reachable : ndarray of bool, shape S   some orientation is reachable.
    method : str ("exact" or "grid");  n_theta : int (coarse grid size).
    """

    modes: tuple
    best: np.ndarray
    theta: np.ndarray
    at_edge: np.ndarray
    reachable: np.ndarray
    method: str
    n_theta: int

    def value(self, matrix: str, mode: int) -> np.ndarray:
        """Best 1/kappa of ``matrix`` ('A_bar', 'B' or 'K_bar') in working ``mode``, shape S."""
        return self.best[..., self.modes.index(mode), MATRICES.index(matrix)]

    def argbest(self, matrix: str, mode: int) -> np.ndarray:
        """Orientation (rad) giving the best 1/kappa of ``matrix`` in ``mode``, shape S."""
        return self.theta[..., self.modes.index(mode), MATRICES.index(matrix)]


def best_over_theta(design: Design, x, y, modes=(1, 2), n_theta: int = 360,
                    method: str = "exact") -> OrientationOptimum:
    """Best inverse condition number over the orientation at positions (x, y).

    Parameters
    ----------
    design : Design
    x, y : array_like
        Positions of P, mm (broadcast together, shape S).
    modes : int or sequence of int
        Working modes 1..8.
    n_theta : int
        Number of theta samples on [-pi, pi) (the coarse grid of the exact
        method, or the whole sampling of the grid method); >= 8 for "exact", >= 1 for "grid".
    method : {"exact", "grid"}

    Returns
    -------
    OrientationOptimum
    """
    if not isinstance(design, Design):
        raise TypeError(f"design must be a prr3.Design, got {type(design).__name__}")
    if method not in ("exact", "grid"):
        raise ValueError(f"method must be 'exact' or 'grid', got {method!r}")
    try:
        n_theta_i = int(n_theta)
    except (TypeError, ValueError):
        raise ValueError(f"n_theta must be an integer >= 8, got {n_theta!r}") from None
    lo = 8 if method == "exact" else 1
    if n_theta_i != n_theta or n_theta_i < lo or n_theta_i > 10_000_000:
        raise ValueError(f"n_theta must be an integer in {lo}..10000000 for method {method!r}, got {n_theta!r}")
    modes_a = np.atleast_1d(check_mode(modes)).ravel()
    x = check_finite("x", x)
    y = check_finite("y", y)
    x, y = np.broadcast_arrays(x, y)
    shape = x.shape
    xs = np.ascontiguousarray(x.reshape(-1), dtype=np.float64)
    ys = np.ascontiguousarray(y.reshape(-1), dtype=np.float64)
    n = xs.size
    nm = modes_a.size
    signs = np.ascontiguousarray(MODES[modes_a - 1].astype(np.float64))
    best = np.empty((n, nm, 3))
    arg = np.empty((n, nm, 3))
    edge = np.empty((n, nm, 3), dtype=np.bool_)
    reach = np.empty(n, dtype=np.bool_)
    A, alpha, normal, phi, delta = _geometry(design)
    _optimum_many(A, alpha, normal, phi, delta, design.r, design.l, design.L, xs, ys, signs,
                  n_theta_i, method == "exact", best, arg, edge, reach)
    # positions with a reachable arc but no reachable sample (grid method): report unreachable
    none = best[:, 0, 1] < 0.0
    reach &= ~none
    best[~reach] = np.nan
    arg[~reach] = np.nan
    edge[~reach] = False
    return OrientationOptimum(
        modes=tuple(int(m) for m in modes_a), best=best.reshape(shape + (nm, 3)),
        theta=arg.reshape(shape + (nm, 3)), at_edge=edge.reshape(shape + (nm, 3)),
        reachable=reach.reshape(shape), method=method, n_theta=n_theta_i,
    )
