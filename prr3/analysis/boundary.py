"""The Cartesian workspace boundary, exactly: the margin max_theta min_i slack_i in closed form.

At a position P leg i of every architecture reaches iff ``lo_i <= v_i(theta) <= hi_i`` with
``v_i = c_i + amp_i cos(theta + delta_i)`` (its arc coefficients, :mod:`prr3.engine.arcs`;
3-PRR: v_i = h_i within [-l, l], mm; 3-RPR, 3-RRR: v_i = |C_i - A_i|^2, mm^2).  The workspace
margin

    m(P) = max_theta min_i min(v_i(theta) - lo_i, hi_i - v_i(theta))

is >= 0 exactly on the workspace, and is a piecewise smooth, Lipschitz function of P, so
that its zero contour on a fine grid is the true boundary: arcs and segments, with no
staircase.  The minimum is over six sinusoids in theta; its maximum is reached where one
of them is stationary (theta = -delta_i or pi - delta_i) and is the smallest, or where
two of them cross (a cos theta + b sin theta = k, two roots), or at the kink of one leg's
two functions (v_i = (lo_i + hi_i) / 2; needed only when the legs' ranges differ in width),
so that finitely many candidate orientations decide it exactly (:func:`exact_margin`;
3-PRR: the 18 of |h_i| stationary and |h_i| = |h_j|).
"""
from __future__ import annotations

import numpy as np

from ..arch import names
from ..motion.kinematics import check_finite
from .singularities import Curves, _contour, _leg_arcs, _reach_kind

__all__ = ["exact_margin", "margin_scale", "boundary_curves", "EXACT_MARGINS"]

_BLOCK = 1 << 14  # positions per block of candidate evaluations (bounds the scratch memory)


def margin_scale(design) -> float:
    """The scale of :func:`exact_margin`'s unit: the largest |lo_i|, |hi_i| of the legs' bounds.

    3-PRR: l, mm; 3-RPR: rho_max^2, mm^2; 3-RRR: (l1 + l2)^2, mm^2.  Relative tolerances on
    the margin are taken relative to it.
    """
    co = _leg_arcs(design, np.zeros(3), np.zeros(3), design.r)
    return float(np.max(np.abs(co[:, 3:5])))


def _candidates(c, amp, delta, lo, hi) -> np.ndarray:
    """Every orientation (rad) where the maximum over theta of the smallest leg slack can lie,
    shape S + (K,), from the legs' arc coefficients (each S + (3,))."""
    cand = [-delta, np.pi - delta]                    # stationary points of each sinusoid
    cd, sd = np.cos(delta), np.sin(delta)
    for i, j in ((0, 1), (0, 2), (1, 2)):
        # sigma (b_i,sigma - v_i) = tau (b_j,tau - v_j), b_+ = hi, b_- = lo, with s = sigma tau:
        # A_i cos(t + d_i) - s A_j cos(t + d_j) = (s c_j - c_i) + (b_i,sigma - s b_j,tau)
        M = np.maximum(amp[..., i], amp[..., j])       # factored out: A_i = A_j gives ratios 1 exactly
        ai = np.divide(amp[..., i], M, out=np.zeros_like(M), where=M > 0)
        aj = np.divide(amp[..., j], M, out=np.zeros_like(M), where=M > 0)
        for s in (1.0, -1.0):
            a = M * (ai * cd[..., i] - s * aj * cd[..., j])
            b = -M * (ai * sd[..., i] - s * aj * sd[..., j])
            rho = np.hypot(a, b)
            base = np.arctan2(b, a)
            k0 = s * c[..., j] - c[..., i]
            offsets = []
            for bi, bj in (((hi, hi), (lo, lo)) if s > 0 else ((hi, lo), (lo, hi))):
                off = bi[..., i] - s * bj[..., j]
                if not any(np.array_equal(off, o) for o in offsets):   # (3-PRR: both 0, one equation)
                    offsets.append(off)
            for off in offsets:
                k = k0 + off
                with np.errstate(invalid="ignore", divide="ignore"):
                    w = np.where(rho > 0, np.arccos(np.clip(k / rho, -1.0, 1.0)), 0.0)
                cand += [(base + w)[..., None], (base - w)[..., None]]
    width = hi - lo
    if not np.array_equal(width, np.broadcast_to(width[..., :1], width.shape)):
        # legs of unequal range: the kink of min(v_i - lo_i, hi_i - v_i) at the middle of the range
        with np.errstate(invalid="ignore", divide="ignore"):
            q = np.where(amp > 0, np.arccos(np.clip((0.5 * (lo + hi) - c) / amp, -1.0, 1.0)), 0.0)
        cand += [q - delta, -q - delta]
    return np.concatenate([np.broadcast_to(t, c.shape[:-1] + t.shape[-1:]) for t in cand], axis=-1)


def exact_margin(design, x, y) -> np.ndarray:
    """max over theta of min_i min(v_i - lo_i, hi_i - v_i) at positions (x, y) (mm), shape S:
    >= 0 iff some orientation is reachable, in closed form (see the module docstring).

    Units are those of the architecture's arc: mm for the 3-PRR (min_i (l - |h_i|)), mm^2 for
    the 3-RPR and the 3-RRR (the slack of |C_i - A_i|^2; its sign is that of the distances'
    slack, see :func:`margin_scale` for its scale).  Any registered architecture.

    Raises
    ------
    ValueError
        If x or y is not finite.
    """
    x = check_finite("x", x)
    y = check_finite("y", y)
    x, y = np.broadcast_arrays(x, y)
    xf, yf = x.reshape(-1), y.reshape(-1)
    out = np.empty(xf.shape)
    for p in range(0, xf.size, _BLOCK):
        blk = slice(p, p + _BLOCK)
        co = _leg_arcs(design, xf[blk, None], yf[blk, None], design.r)      # (n, 3, 5)
        c, amp, delta, lo, hi = (co[..., q] for q in range(5))
        th = _candidates(c, amp, delta, lo, hi)                            # (n, K)
        v = c[..., None, :] + amp[..., None, :] * np.cos(th[..., :, None] + delta[..., None, :])
        g = np.minimum(v - lo[..., None, :], hi[..., None, :] - v)          # (n, K, 3)
        out[blk] = np.max(np.min(g, axis=-1), axis=-1)
    return out.reshape(x.shape)


def _lipschitz(design, extent):
    """A Lipschitz constant of :func:`exact_margin` in P over the box ``extent`` (None if unknown).

    3-PRR: 1 (|grad h_i| = |n_i| = 1); squared distances: |grad |C_i - A_i|^2| = 2 |C_i - A_i|
    <= 2 (|P - A_i| + r), largest at a corner of the box.  min and max over theta keep it.
    """
    kind = _reach_kind(design)
    if kind == "distance":
        return 1.0
    if kind == "squared":
        corners = np.array([[extent[a], extent[b]] for a in (0, 1) for b in (2, 3)], dtype=float)
        far = np.max(np.linalg.norm(corners[:, None, :] - design.A[None, :, :], axis=-1))
        return 2.0 * (far + design.r)
    return None


def boundary_curves(design, extent=None, step: float = 1.0) -> Curves:
    """The workspace boundary as polylines (mm): the zero contour of :func:`exact_margin` on a
    ``step`` mm grid over ``extent`` = (xmin, xmax, ymin, ymax) (default: the whole workspace,
    the square of half width ``design.architecture.extent(design)``)."""
    if extent is None:
        w = design.architecture.extent(design)
        extent = (-w, w, -w, w)
    xs = np.arange(extent[0], extent[1] + step / 2, step)
    ys = np.arange(extent[2], extent[3] + step / 2, step)
    X, Y = np.meshgrid(xs, ys)
    lip = _lipschitz(design, extent)
    if lip is None:
        return _contour(xs, ys, exact_margin(design, X, Y))
    # the margin is lip-Lipschitz in P: a node farther than its coarse neighbours' margins
    # allow cannot be next to the zero contour, so only nodes where a coarse estimate is
    # small are computed exactly; the others keep the estimate's sign
    k = 4
    coarse = exact_margin(design, X[::k, ::k], Y[::k, ::k])
    est = np.repeat(np.repeat(coarse, k, axis=0), k, axis=1)[:X.shape[0], :X.shape[1]]
    near = np.abs(est) <= 2.0 * k * step * lip
    M = est.copy()
    M[near] = exact_margin(design, X[near], Y[near])
    return _contour(xs, ys, M)


#: Architectures whose workspace margin is known in closed form (the figures then draw the exact
#: boundary; for the others they draw the edge of the reachable grid nodes): every registered one.
EXACT_MARGINS = {name: exact_margin for name in names()}
