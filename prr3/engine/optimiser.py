"""The exact best 1/kappa over theta at many positions: the compiled optimiser.

Template source (see :mod:`prr3.engine.template`), compiled per architecture with
``ARC`` bound to its arc-coefficient function (see :mod:`prr3.engine.arcs`) and the
per-pose kernel of :mod:`prr3.engine.posekernel`.

``exact``: the best value is the larger of (a) the values at every end of a
reachable arc, and (b) the maxima of a coarse theta grid, each refined within its
neighbouring grid cells (clipped to its reachable arc): by Brent's method for the
smooth maxima of A_bar and K_bar, by golden section for B's kinks and at arc ends.
The local maxima are taken in decreasing order, and one that cannot beat the best
so far is not refined (``_GAIN``).  At an arc end where a leg is at a serial singularity
(3-PRR, 3-RRR: m_i = 0) 1/kappa(B) and 1/kappa(K_bar) vanish, but 1/kappa(A_bar)
does not, and it often peaks there in a square-root shaped cusp that a plain
theta grid misses.  ``grid``: the plain maximum over the theta samples.
"""
from __future__ import annotations

import math

import numpy as np
from ..jit import prange

from .arcs import solve_arcs
from .posekernel import eval_all, eval_at, fill, trig_table  # noqa: F401  (template namespace)
from .template import kernel

_GOLDEN_ITERS = 40  # bracket 0.618^40 = 4e-9 of a cell: 1/kappa within ~1e-10 of the 48-iteration value
_CLAMP = 1e-9  # relative tolerance on a leg's slack when evaluating exactly at an arc end
_INVPHI = 0.6180339887498949
_EDGE_TOL = 1e-8  # rad: an optimum this close to an arc end is reported as at the end
_BLOCK = 16  # positions per scheduling unit of the parallel loop
#: an interior local maximum v of the samples (neighbours vp, vn) that is not the best is
#: refined only if v + _GAIN max(v - vp, v - vn) reaches the best value found so far.
#: Within its cells a smooth maximum rises at most max(v - vp, v - vn) / 4 above v, a
#: kink at most max(v - vp, v - vn); 20 leaves room for the narrow peaks of 1/kappa(A_bar)
#: next to a 3-RRR's arc ends (5 misses some of them)
_GAIN = 20.0
#: rad: Brent stops when the maximum's argument is known to 1/3 of this (1e-10 rad, golden
#: section's final bracket), so that a kink of 1/kappa(A_bar) (next to a leg's tangency,
#: see tests/test_regression.py) is still met to ~1e-9
_BRENT_TOL = 3e-10
_BRENT_MAXFUN = 60  # evaluations at most (golden section's rate when no parabola is accepted)

_FLAGS = dict(cache=True, error_model="numpy")


@kernel(**_FLAGS)
def arcs_at(geo, phi, x, y):
    """Reachable theta arcs at P = (x, y) (see :func:`prr3.engine.arcs.solve_arcs`)."""
    G, r, nil, cphi, sphi = geo
    C0 = np.empty(3)
    AMP = np.empty(3)
    DEL = np.empty(3)
    LO = np.empty(3)
    HI = np.empty(3)
    for i in range(3):
        C0[i], AMP[i], DEL[i], LO[i], HI[i] = ARC(G, i, x, y, r, phi[i])  # noqa: F821
    return solve_arcs(C0, AMP, DEL, LO, HI)


@kernel(**_FLAGS)
def golden(geo, x, y, sg, w, lo, hi):
    """Golden-section search for the maximum of 1/kappa(matrix w) on [lo, hi]: (theta, value)."""
    a_ = lo
    b_ = hi
    c_ = b_ - _INVPHI * (b_ - a_)
    d_ = a_ + _INVPHI * (b_ - a_)
    fc = eval_at(geo, x, y, c_, sg, 1e-12, w)
    fd = eval_at(geo, x, y, d_, sg, 1e-12, w)
    for _ in range(_GOLDEN_ITERS):
        if fc >= fd:
            b_ = d_
            d_ = c_
            fd = fc
            c_ = b_ - _INVPHI * (b_ - a_)
            fc = eval_at(geo, x, y, c_, sg, 1e-12, w)
        else:
            a_ = c_
            c_ = d_
            fc = fd
            d_ = a_ + _INVPHI * (b_ - a_)
            fd = eval_at(geo, x, y, d_, sg, 1e-12, w)
    if fc >= fd:
        return c_, fc
    return d_, fd


@kernel(**_FLAGS)
def brent(geo, x, y, sg, w, lo, hi, t0, f0, t1, f1, t2, f2):
    """Brent's method (parabolic steps, golden-section fallback) for the maximum of
    1/kappa(matrix w) on [lo, hi], seeded with three known points (t0, f0) best,
    (t1, f1) second, (t2, f2) third: (theta, value).

    For the smooth maxima of 1/kappa(A_bar) and 1/kappa(K_bar) the parabola through the
    samples is already close, so it converges in a few evaluations instead of
    golden section's 42; it stops when the maximum's argument is known to _BRENT_TOL.
    The steps are those of scipy.optimize.fminbound (Brent 1973, ch. 5), started from
    the samples instead of from a golden-section point.
    """
    a_ = lo
    b_ = hi
    xf, fx = t0, -f0  # minimise -f
    nfc, fnfc = t1, -f1
    fulc, ffulc = t2, -f2
    e = b_ - a_
    rat = 0.0
    cg = 1.0 - _INVPHI
    tol1 = _BRENT_TOL / 3.0  # absolute only: theta is O(1) rad, so no relative term is needed
    tol2 = 2.0 * tol1
    for _ in range(_BRENT_MAXFUN):
        xm = 0.5 * (a_ + b_)
        if abs(xf - xm) <= tol2 - 0.5 * (b_ - a_):
            break
        golden_step = True
        if abs(e) > tol1:
            golden_step = False
            r = (xf - nfc) * (fx - ffulc)
            q = (xf - fulc) * (fx - fnfc)
            p = (xf - fulc) * q - (xf - nfc) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                p = -p
            q = abs(q)
            r = e
            e = rat
            if abs(p) < abs(0.5 * q * r) and p > q * (a_ - xf) and p < q * (b_ - xf):
                rat = p / q
                u = xf + rat
                if u - a_ < tol2 or b_ - u < tol2:
                    rat = tol1 if xm >= xf else -tol1
            else:
                golden_step = True
        if golden_step:
            e = (a_ - xf) if xf >= xm else (b_ - xf)
            rat = cg * e
        u = xf + (rat if abs(rat) >= tol1 else (tol1 if rat >= 0.0 else -tol1))
        fu = -eval_at(geo, x, y, u, sg, 1e-12, w)
        if fu <= fx:
            if u >= xf:
                a_ = xf
            else:
                b_ = xf
            fulc, ffulc = nfc, fnfc
            nfc, fnfc = xf, fx
            xf, fx = u, fu
        else:
            if u < xf:
                a_ = u
            else:
                b_ = u
            if fu <= fnfc or nfc == xf:
                fulc, ffulc = nfc, fnfc
                nfc, fnfc = u, fu
            elif fu <= ffulc or fulc == xf or fulc == nfc:
                fulc, ffulc = u, fu
    return xf, -fx


@kernel(**_FLAGS)
def scan(geo, x, y, signs, ths, n, EX, EY, cyclic, edges, out, work):
    """Evaluate samples ``ths[:n]`` of one reachable arc (or of the full circle if ``cyclic``),
    update out = (best, arg, edge), and refine the local maxima (:func:`refine`)."""
    best, arg, edge = out
    SL, W, vals, flag, cand = work
    nm = signs.shape[0]
    twopi = 2.0 * math.pi
    fill(geo, x, y, EX, EY, n, signs, SL, W, vals, flag)
    if edges:
        # within a tolerance of an arc end the leg is taken exactly at the end of its
        # range, the limit of the cusp
        for j in (0, n - 1):
            for q in range(nm):
                a, b, c = eval_all(geo, x, y, ths[j], signs[q], _CLAMP)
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
            # the local maxima in decreasing order of their sampled value: a later one
            # is skipped when it cannot beat the best found so far (see _GAIN)
            nc = local_maxima(vals[q, w], n, cyclic, cand)
            for _ in range(nc):
                k = 0
                for c in range(1, nc):
                    if vals[q, w, cand[c]] > vals[q, w, cand[k]]:
                        k = c
                j = cand[k]
                cand[k] = cand[nc - 1]  # taken: the list shrinks by one
                nc -= 1
                tb, fb = refine(geo, x, y, signs[q], w, ths, vals[q, w], n, j, cyclic, best[q, w])
                if fb > best[q, w]:
                    best[q, w] = fb
                    arg[q, w] = (tb + math.pi) % twopi - math.pi
                    # converged onto the arc end itself: still an edge optimum
                    edge[q, w] = edges and (abs(tb - ths[0]) < _EDGE_TOL or abs(tb - ths[n - 1]) < _EDGE_TOL)


@kernel(**_FLAGS)
def local_maxima(v, n, cyclic, cand):
    """Write into cand the samples j < n that are local maxima of the reachable samples
    v (an arc end counts if it is not below its one neighbour); return how many."""
    nc = 0
    for j in range(n):
        vj = v[j]
        if vj < 0.0:
            continue
        if not cyclic and (j == 0 or j == n - 1):
            if vj < v[1 if j == 0 else n - 2]:
                continue
        elif vj < v[(j - 1) % n] or vj < v[(j + 1) % n]:
            continue
        cand[nc] = j
        nc += 1
    return nc


@kernel(**_FLAGS)
def refine(geo, x, y, sg, w, ths, v, n, j, cyclic, best):
    """Refine the local maximum of the samples v at sample j (matrix w, branch signs sg)
    within its neighbouring cells: (theta, value); (nan, -1) if it is skipped because
    it cannot reach ``best`` (see _GAIN).

    An arc end that beats its neighbour may hide a square-root cusp just inside the
    end, and B's maxima are kinks (two |m_i| crossing): golden section.  The smooth
    maxima of A_bar and K_bar: Brent, seeded with the three samples.
    """
    if not cyclic and (j == 0 or j == n - 1):
        jn = 1 if j == 0 else n - 2
        return golden(geo, x, y, sg, w, min(ths[j], ths[jn]), max(ths[j], ths[jn]))
    vj = v[j]
    vp = v[(j - 1) % n]
    vn = v[(j + 1) % n]
    if vj + _GAIN * max(vj - vp, vj - vn) < best:
        return np.nan, -1.0
    if cyclic:
        dth = 2.0 * math.pi / n
        lo = ths[j] - dth
        hi = ths[j] + dth
    else:
        lo = ths[j - 1]
        hi = ths[j + 1]
    if w == 1:
        return golden(geo, x, y, sg, w, lo, hi)
    if vp >= vn:
        return brent(geo, x, y, sg, w, lo, hi, ths[j], vj, lo, vp, hi, vn)
    return brent(geo, x, y, sg, w, lo, hi, ths[j], vj, hi, vn, lo, vp)


@kernel(inline="always", **_FLAGS)
def arc_samples(s, e, dth, ths):
    """Sample the reachable arc [s, e] (rad) into ``ths``: at least 9 points, spacing at most ``dth``,
    both ends exact.  Returns how many (the exact optimiser's and the interior scan's samples)."""
    nk = max(9, int(math.ceil((e - s) / dth)) + 1)
    for j in range(nk):
        ths[j] = s + (e - s) * j / (nk - 1)
    ths[nk - 1] = e
    return nk


@kernel(**_FLAGS)
def optimum_one(geo, phi, x, y, signs, n_theta, exact, out, table, work, ths, EX, EY):
    """Fill out = (best, arg, edge), each (n_modes, 3), at one position; False if no theta
    is reachable.

    exact: the full circle is sampled on the cyclic grid of n_theta points; otherwise
    each reachable arc is sampled on its own (ends included, >= 9 samples, spacing
    <= 2 pi / n_theta), so that short arcs near the workspace boundary are not missed.
    grid: the plain samples -pi + 2 pi j / n_theta, j = 0..n_theta-1.
    table = (TH, TEX, TEY): those samples and their trig table; the rest is scratch.
    """
    best, arg, edge = out
    TH, TEX, TEY = table
    SL, W, vals, flag, cand = work
    nm = signs.shape[0]
    twopi = 2.0 * math.pi
    for q in range(nm):
        for w in range(3):
            best[q, w] = -1.0
            arg[q, w] = np.nan
            edge[q, w] = False
    arcs, full = arcs_at(geo, phi, x, y)
    if arcs.shape[0] == 0:
        return False
    dth = twopi / n_theta
    if not exact:
        # plain sampling: no refinement
        fill(geo, x, y, TEX, TEY, n_theta, signs, SL, W, vals, flag)
        for q in range(nm):
            for w in range(3):
                for j in range(n_theta):
                    v = vals[q, w, j]
                    if v > best[q, w]:
                        best[q, w] = v
                        arg[q, w] = TH[j]
        return best[0, 1] >= 0.0
    if full:
        scan(geo, x, y, signs, TH, n_theta, TEX, TEY, True, False, out, work)
        return True
    for k in range(arcs.shape[0]):
        nk = arc_samples(arcs[k, 0], arcs[k, 1], dth, ths)
        trig_table(phi, ths, nk, EX, EY)
        scan(geo, x, y, signs, ths, nk, EX, EY, False, True, out, work)
    return True


@kernel(parallel=True, **_FLAGS)
def optimum_many(geo, phi, xs, ys, signs, n_theta, exact, best, arg, edge, reach):
    """:func:`optimum_one` at every position (xs[p], ys[p]), in parallel."""
    nm = signs.shape[0]
    nmax = max(n_theta, 9) + 2
    TH = np.empty(n_theta)
    for j in range(n_theta):
        TH[j] = -math.pi + j * (2.0 * math.pi / n_theta)
    TEX = np.empty((3, n_theta))
    TEY = np.empty((3, n_theta))
    trig_table(phi, TH, n_theta, TEX, TEY)
    n = xs.shape[0]
    nblk = (n + _BLOCK - 1) // _BLOCK
    for blk in prange(nblk):
        ths = np.empty(nmax)
        EX = np.empty((3, nmax))
        EY = np.empty((3, nmax))
        SL = np.empty((3, nmax))
        W = np.empty((5, 3, 2, nmax))
        vals = np.empty((nm, 3, nmax))
        flag = np.empty(nmax, dtype=np.bool_)
        cand = np.empty(nmax, dtype=np.int64)
        # strided: every block samples the whole grid, so that the threads' shares of the
        # (costly) reachable positions are balanced
        for p in range(blk, n, nblk):
            reach[p] = optimum_one(geo, phi, xs[p], ys[p], signs, n_theta, exact,
                                   (best[p], arg[p], edge[p]), (TH, TEX, TEY), (SL, W, vals, flag, cand),
                                   ths, EX, EY)
