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

from .conditioning import inv_cond3, inv_cond3_fast
from .design import PHI, Design
from .kinematics import MODES, check_finite, check_mode, leg, leg_m, leg_rows_m

__all__ = ["MATRICES", "OrientationOptimum", "best_over_theta", "reachable_theta_arcs"]

#: Names of the matrices whose conditioning is studied, in the order of the last result axis.
MATRICES = ("A_bar", "B", "K_bar")

_GOLDEN_ITERS = 40  # bracket 0.618^40 = 4e-9 of a cell: 1/kappa within ~1e-10 of the 48-iteration value
_CLAMP = 1e-9  # relative tolerance on l^2 - h^2 when evaluating exactly at an arc end
_INVPHI = 0.6180339887498949
_EDGE_TOL = 1e-8  # rad: an optimum this close to an arc end is reported as at the end


_FLAGS = dict(cache=True, error_model="numpy")
#: the mode stage of the fused kernel also lets LLVM contract a * b + c into FMAs.  Not
#: used for the inverse kinematics: a 1-ulp change of l^2 - h_i^2 next to an arc end
#: (where m_i = sqrt(l^2 - h_i^2) is infinitely sensitive) moves 1/kappa by ~1e-8.
_FAST = dict(cache=True, error_model="numpy", fastmath={"contract"})


@njit(inline="always", **_FLAGS)
def _abar_rows(ux0, uy0, ux1, uy1, ux2, uy2, r, nil, m0, m1, m2, h0, h1, h2,
               ex0, ey0, ex1, ey1, ex2, ey2):
    """The rows [l_i^T, -k_i / L] of A_bar (eq. 7) as 9 scalars, row major; nil = -1/L."""
    lx0, ly0, k0 = leg_rows_m(m0, h0, ux0, uy0, r, ex0, ey0)
    lx1, ly1, k1 = leg_rows_m(m1, h1, ux1, uy1, r, ex1, ey1)
    lx2, ly2, k2 = leg_rows_m(m2, h2, ux2, uy2, r, ex2, ey2)
    return lx0, ly0, k0 * nil, lx1, ly1, k1 * nil, lx2, ly2, k2 * nil


@njit(inline="always", **_FLAGS)
def _pose_vals(ux0, uy0, ux1, uy1, ux2, uy2, r, nil, m0, m1, m2, h0, h1, h2,
               ex0, ey0, ex1, ey1, ex2, ey2, im0, im1, im2, which):
    """Branch-free 1/kappa of (A_bar, B, K_bar) at one reachable pose from the legs'
    m_i, h_i, (ex_i, ey_i) = (cos, sin)(theta + phi_i) and im_i = 1/m_i (0 if m_i = 0).

    nil = -1/L.  ``which`` (0, 1, 2, or 3 for all) selects what is computed.
    Returns (icA, icB, icK, ok): ``ok`` False where :func:`inv_cond3` must redo A_bar
    or K_bar (see :func:`prr3.conditioning.inv_cond3_fast`).
    """
    lx0, ly0, kz0, lx1, ly1, kz1, lx2, ly2, kz2 = _abar_rows(
        ux0, uy0, ux1, uy1, ux2, uy2, r, nil, m0, m1, m2, h0, h1, h2, ex0, ey0, ex1, ey1, ex2, ey2)
    icA = 0.0
    okA = True
    if which == 0 or which == 3:
        icA, okA = inv_cond3_fast(lx0, ly0, kz0, lx1, ly1, kz1, lx2, ly2, kz2)
    a0, a1, a2 = abs(m0), abs(m1), abs(m2)
    mn = min(a0, min(a1, a2))
    mx = max(a0, max(a1, a2))
    icB = mn / (mx if mx > 0.0 else 1.0)
    serial = mn == 0.0
    icK = 0.0
    okK = True
    if which == 2 or which == 3:
        icK, okK = inv_cond3_fast(lx0 * im0, ly0 * im0, kz0 * im0, lx1 * im1, ly1 * im1, kz1 * im1,
                                  lx2 * im2, ly2 * im2, kz2 * im2)
        icK = 0.0 if serial else icK
        okK = okK or serial
    return icA, icB, icK, okA and okK


@njit(inline="always", **_FLAGS)
def _pose_redo(ux0, uy0, ux1, uy1, ux2, uy2, r, nil, m0, m1, m2, h0, h1, h2,
               ex0, ey0, ex1, ey1, ex2, ey2, im0, im1, im2):
    """Accurate (icA, icK) by :func:`inv_cond3`, for the poses flagged by :func:`_pose_vals`."""
    lx0, ly0, kz0, lx1, ly1, kz1, lx2, ly2, kz2 = _abar_rows(
        ux0, uy0, ux1, uy1, ux2, uy2, r, nil, m0, m1, m2, h0, h1, h2, ex0, ey0, ex1, ey1, ex2, ey2)
    icA = inv_cond3(lx0, ly0, kz0, lx1, ly1, kz1, lx2, ly2, kz2)
    if m0 == 0.0 or m1 == 0.0 or m2 == 0.0:
        return icA, 0.0
    icK = inv_cond3(lx0 * im0, ly0 * im0, kz0 * im0, lx1 * im1, ly1 * im1, kz1 * im1,
                    lx2 * im2, ly2 * im2, kz2 * im2)
    return icA, icK


@njit(inline="always", **_FLAGS)
def _inv(sq):
    return 1.0 / sq if sq > 0.0 else 0.0


@njit(inline="always", **_FLAGS)
def _legs_clamped(A, alpha, cphi, sphi, r, l, x, y, th, sg, clamp, ms, hs, exs, eys):
    """Fill m_i, h_i and (exs, eys) = (cos, sin)(theta + phi_i) of the three legs at one pose;
    False (at the first leg that cannot reach) if the pose is unreachable.

    (cos, sin)(theta + phi_i) by angle addition: two trigonometric calls, not six.  Legs
    with l^2 - h^2 within ``clamp * l^2`` of 0 are taken exactly perpendicular to their
    slider (m_i = 0: the limit at an arc end); ``clamp = 0``: plain reachability.
    """
    ct = math.cos(th)
    st = math.sin(th)
    for i in range(3):
        ex = ct * cphi[i] - st * sphi[i]
        ey = st * cphi[i] + ct * sphi[i]
        disc, s, h, cx, cy = leg(A[i, 0], A[i, 1], alpha[i, 0], alpha[i, 1], r, l, x, y, ex, ey, sg[i])
        if disc < clamp * l * l:
            if disc < -clamp * l * l or (clamp == 0.0 and disc < 0.0):
                return False
            disc = 0.0
        ms[i] = leg_m(disc, sg[i])
        hs[i] = h
        exs[i] = ex
        eys[i] = ey
    return True


@njit(**_FLAGS)
def _eval_at(A, alpha, cphi, sphi, r, l, L, x, y, th, sg, clamp, which):
    """1/kappa of matrix ``which`` (0 A_bar, 1 B, 2 K_bar) at one pose; -1 if unreachable
    (``clamp``: see :func:`_legs_clamped`)."""
    ms = np.empty(3)
    hs = np.empty(3)
    exs = np.empty(3)
    eys = np.empty(3)
    if not _legs_clamped(A, alpha, cphi, sphi, r, l, x, y, th, sg, clamp, ms, hs, exs, eys):
        return -1.0
    ic = _pose_full(alpha, r, -1.0 / L, ms, hs, exs, eys, which)
    return ic[0] if which == 0 else (ic[1] if which == 1 else ic[2])


@njit(**_FLAGS)
def _pose_full(alpha, r, nil, ms, hs, exs, eys, which):
    """Accurate 1/kappa of (A_bar, B, K_bar) at one reachable pose (scalar)."""
    m0, m1, m2 = ms[0], ms[1], ms[2]
    im0, im1, im2 = _inv(abs(m0)), _inv(abs(m1)), _inv(abs(m2))
    im0 = im0 if m0 >= 0.0 else -im0
    im1 = im1 if m1 >= 0.0 else -im1
    im2 = im2 if m2 >= 0.0 else -im2
    a, b, c, ok = _pose_vals_call(alpha[0, 0], alpha[0, 1], alpha[1, 0], alpha[1, 1], alpha[2, 0], alpha[2, 1],
                             r, nil, m0, m1, m2, hs[0], hs[1], hs[2],
                             exs[0], eys[0], exs[1], eys[1], exs[2], eys[2], im0, im1, im2, which)
    if not ok:
        a2, c2 = _pose_redo_call(alpha[0, 0], alpha[0, 1], alpha[1, 0], alpha[1, 1], alpha[2, 0], alpha[2, 1],
                            r, nil, m0, m1, m2, hs[0], hs[1], hs[2],
                            exs[0], eys[0], exs[1], eys[1], exs[2], eys[2], im0, im1, im2)
        if which == 0 or which == 3:
            a = a2
        if which == 2 or which == 3:
            c = c2
    return a, b, c


#: the same function compiled once as a call (not inlined), for the scalar paths
_pose_vals_call = njit(**_FLAGS)(_pose_vals.py_func)
_pose_redo_call = njit(**_FLAGS)(_pose_redo.py_func)


@njit(**_FLAGS)
def _eval_mode3(A, alpha, phi, r, l, L, x, y, th, sg, clamp):
    """1/kappa of (A_bar, B, K_bar) at one pose, (-1, -1, -1) if unreachable (see _eval_at)."""
    ms = np.empty(3)
    hs = np.empty(3)
    exs = np.empty(3)
    eys = np.empty(3)
    cphi = np.cos(phi)
    sphi = np.sin(phi)
    if not _legs_clamped(A, alpha, cphi, sphi, r, l, x, y, th, sg, clamp, ms, hs, exs, eys):
        return -1.0, -1.0, -1.0
    return _pose_full(alpha, r, -1.0 / L, ms, hs, exs, eys, 3)


@njit(**_FLAGS)
def _trig_table(phi, ths, n, EX, EY):
    """EX[i, j], EY[i, j] = (cos, sin)(ths[j] + phi_i)."""
    for i in range(3):
        for j in range(n):
            EX[i, j] = math.cos(ths[j] + phi[i])
            EY[i, j] = math.sin(ths[j] + phi[i])


@njit(**_FLAGS)
def _fill(A, alpha, r, l, L, x, y, EX, EY, n, signs, D, H, SQ, RS, vals, flag):
    """The fused kernel: vals[q, w, j] = 1/kappa of matrix w (A_bar, B, K_bar) in mode q at
    samples j < n of one position (-1 where unreachable), from the trig table EX, EY.

    The legs' inverse kinematics is solved once per sample for both roots and shared by
    the modes (which differ only by the signs of m_i); the loops over samples are
    branch-free and vectorise; the rare samples flagged by the fast conditioning
    formula are redone by the accurate scalar one.
    """
    for i in range(3):
        ax, ay, ux, uy = A[i, 0], A[i, 1], alpha[i, 0], alpha[i, 1]
        for j in range(n):
            disc, s, h, cx, cy = leg(ax, ay, ux, uy, r, l, x, y, EX[i, j], EY[i, j], 1.0)
            sq = leg_m(disc, 1.0)
            D[i, j] = disc
            H[i, j] = h
            SQ[i, j] = sq
            RS[i, j] = _inv(sq)
    _fill_modes(alpha, r, -1.0 / L, EX, EY, n, signs, D, H, SQ, RS, vals, flag)


@njit(**_FAST)
def _fill_modes(alpha, r, nil, EX, EY, n, signs, D, H, SQ, RS, vals, flag):
    """The mode stage of :func:`_fill` (vectorised over the samples j)."""
    ux0, uy0 = alpha[0, 0], alpha[0, 1]
    ux1, uy1 = alpha[1, 0], alpha[1, 1]
    ux2, uy2 = alpha[2, 0], alpha[2, 1]
    for q in range(signs.shape[0]):
        s0, s1, s2 = signs[q, 0], signs[q, 1], signs[q, 2]
        nbad = 0
        for j in range(n):
            a, b, c, ok = _pose_vals(ux0, uy0, ux1, uy1, ux2, uy2, r, nil,
                                     s0 * SQ[0, j], s1 * SQ[1, j], s2 * SQ[2, j], H[0, j], H[1, j], H[2, j],
                                     EX[0, j], EY[0, j], EX[1, j], EY[1, j], EX[2, j], EY[2, j],
                                     s0 * RS[0, j], s1 * RS[1, j], s2 * RS[2, j], 3)
            reach = D[0, j] >= 0.0 and D[1, j] >= 0.0 and D[2, j] >= 0.0
            vals[q, 0, j] = a if reach else -1.0
            vals[q, 1, j] = b if reach else -1.0
            vals[q, 2, j] = c if reach else -1.0
            bad = reach and not ok
            flag[j] = bad
            nbad += 1 if bad else 0
        if nbad > 0:
            for j in range(n):
                if flag[j]:
                    a, c = _pose_redo(ux0, uy0, ux1, uy1, ux2, uy2, r, nil,
                                      s0 * SQ[0, j], s1 * SQ[1, j], s2 * SQ[2, j], H[0, j], H[1, j], H[2, j],
                                      EX[0, j], EY[0, j], EX[1, j], EY[1, j], EX[2, j], EY[2, j],
                                      s0 * RS[0, j], s1 * RS[1, j], s2 * RS[2, j])
                    vals[q, 0, j] = a
                    vals[q, 2, j] = c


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


@njit(**_FLAGS)
def _golden(A, alpha, phi, r, l, L, x, y, sg, w, lo, hi):
    """Golden-section search for the maximum of 1/kappa(matrix w) on [lo, hi]: (theta, value)."""
    cphi = np.cos(phi)
    sphi = np.sin(phi)
    a_ = lo
    b_ = hi
    c_ = b_ - _INVPHI * (b_ - a_)
    d_ = a_ + _INVPHI * (b_ - a_)
    fc = _eval_at(A, alpha, cphi, sphi, r, l, L, x, y, c_, sg, 1e-12, w)
    fd = _eval_at(A, alpha, cphi, sphi, r, l, L, x, y, d_, sg, 1e-12, w)
    for _ in range(_GOLDEN_ITERS):
        if fc >= fd:
            b_ = d_
            d_ = c_
            fd = fc
            c_ = b_ - _INVPHI * (b_ - a_)
            fc = _eval_at(A, alpha, cphi, sphi, r, l, L, x, y, c_, sg, 1e-12, w)
        else:
            a_ = c_
            c_ = d_
            fc = fd
            d_ = a_ + _INVPHI * (b_ - a_)
            fd = _eval_at(A, alpha, cphi, sphi, r, l, L, x, y, d_, sg, 1e-12, w)
    if fc >= fd:
        return c_, fc
    return d_, fd


@njit(**_FLAGS)
def _scan(A, alpha, phi, r, l, L, x, y, signs, ths, n, EX, EY, cyclic, edges, best, arg, edge,
          D, H, SQ, RS, vals, flag):
    """Evaluate samples ``ths[:n]`` of one reachable arc (or of the full circle if ``cyclic``),
    update best/arg/edge, and refine every local maximum by golden section."""
    nm = signs.shape[0]
    twopi = 2.0 * math.pi
    _fill(A, alpha, r, l, L, x, y, EX, EY, n, signs, D, H, SQ, RS, vals, flag)
    if edges:
        # within a tolerance of an arc end the leg is taken exactly perpendicular
        # to its slider (m_i = 0), the limit of the cusp
        for j in (0, n - 1):
            for q in range(nm):
                a, b, c = _eval_mode3(A, alpha, phi, r, l, L, x, y, ths[j], signs[q], _CLAMP)
                vals[q, 0, j] = a
                vals[q, 1, j] = b
                vals[q, 2, j] = c
    for q in range(nm):
        for w in range(3):
            for j in range(n):
                v = vals[q, w, j]
                if v > best[q, w]:
                    best[q, w] = v
                    arg[q, w] = (ths[j] + math.pi) % twopi - math.pi
                    edge[q, w] = edges and (j == 0 or j == n - 1)
    for q in range(nm):
        for w in range(3):
            for j in range(n):
                v = vals[q, w, j]
                if v < 0.0:
                    continue
                if not cyclic and (j == 0 or j == n - 1):
                    # an arc end that beats its neighbour: the maximum may sit
                    # just inside the end (square-root cusp), refine that cell
                    jn = 1 if j == 0 else n - 2
                    if v < vals[q, w, jn]:
                        continue
                    lo = min(ths[j], ths[jn])
                    hi = max(ths[j], ths[jn])
                else:
                    jp = (j - 1) % n
                    jn = (j + 1) % n
                    if v < vals[q, w, jp] or v < vals[q, w, jn]:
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


@njit(**_FLAGS)
def _optimum_one(A, alpha, normal, phi, delta, r, l, L, x, y, signs, n_theta, exact,
                 best, arg, edge, TH, TEX, TEY, ths, EX, EY, D, H, SQ, RS, vals, flag):
    """Fill best/arg/edge (n_modes, 3) at one position; return False if no theta is reachable.

    exact: the full circle is sampled on the cyclic grid of n_theta points; otherwise
    each reachable arc is sampled on its own (ends included, >= 9 samples, spacing
    <= 2 pi / n_theta), so that short arcs near the workspace boundary are not missed.
    grid: the plain samples -pi + 2 pi j / n_theta, j = 0..n_theta-1.
    TH, TEX, TEY: those samples and their trig table; the rest is scratch.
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
    if not exact:
        # plain sampling: no refinement
        _fill(A, alpha, r, l, L, x, y, TEX, TEY, n_theta, signs, D, H, SQ, RS, vals, flag)
        for q in range(nm):
            for w in range(3):
                for j in range(n_theta):
                    v = vals[q, w, j]
                    if v > best[q, w]:
                        best[q, w] = v
                        arg[q, w] = TH[j]
        return best[0, 1] >= 0.0
    if full:
        _scan(A, alpha, phi, r, l, L, x, y, signs, TH, n_theta, TEX, TEY, True, False, best, arg, edge,
              D, H, SQ, RS, vals, flag)
        return True
    for k in range(arcs.shape[0]):
        s = arcs[k, 0]
        e = arcs[k, 1]
        nk = max(9, int(math.ceil((e - s) / dth)) + 1)
        for j in range(nk):
            ths[j] = s + (e - s) * j / (nk - 1)
        ths[nk - 1] = e
        _trig_table(phi, ths, nk, EX, EY)
        _scan(A, alpha, phi, r, l, L, x, y, signs, ths, nk, EX, EY, False, True, best, arg, edge,
              D, H, SQ, RS, vals, flag)
    return True


_BLOCK = 16  # positions per scheduling unit of the parallel loop


@njit(parallel=True, **_FLAGS)
def _optimum_many(A, alpha, normal, phi, delta, r, l, L, xs, ys, signs, n_theta, exact,
                  best, arg, edge, reach):
    nm = signs.shape[0]
    nmax = max(n_theta, 9) + 2
    TH = np.empty(n_theta)
    for j in range(n_theta):
        TH[j] = -math.pi + j * (2.0 * math.pi / n_theta)
    TEX = np.empty((3, n_theta))
    TEY = np.empty((3, n_theta))
    _trig_table(phi, TH, n_theta, TEX, TEY)
    n = xs.shape[0]
    nblk = (n + _BLOCK - 1) // _BLOCK
    for blk in prange(nblk):
        ths = np.empty(nmax)
        EX = np.empty((3, nmax))
        EY = np.empty((3, nmax))
        D = np.empty((3, nmax))
        H = np.empty((3, nmax))
        SQ = np.empty((3, nmax))
        RS = np.empty((3, nmax))
        vals = np.empty((nm, 3, nmax))
        flag = np.empty(nmax, dtype=np.bool_)
        # strided: every block samples the whole grid, so that the threads' shares of the
        # (costly) reachable positions are balanced
        for p in range(blk, n, nblk):
            reach[p] = _optimum_one(A, alpha, normal, phi, delta, r, l, L, xs[p], ys[p], signs,
                                    n_theta, exact, best[p], arg[p], edge[p], TH, TEX, TEY,
                                    ths, EX, EY, D, H, SQ, RS, vals, flag)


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
