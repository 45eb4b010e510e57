"""The Cartesian workspace boundary, exactly: the margin max_theta min_i (l - |h_i|) in closed form.

Leg i reaches its slider's line iff |h_i(theta)| <= l, with
h_i = n_i^T (P - A_i) + r cos(theta + delta_i) (see :mod:`prr3.analysis.orientation`).  The
workspace margin m(P) = max_theta min_i (l - |h_i(theta)|) is >= 0 exactly on the
workspace, and is a piecewise smooth function of P (it behaves like a distance
to the boundary), so that its zero contour on a fine grid is the true boundary:
arcs and segments, with no staircase.  Its maximum over theta is reached either
where one |h_i| is stationary (theta = -delta_i or pi - delta_i) and is the
smallest term, or where two terms cross (|h_i| = |h_j|: a cos theta + b sin theta = c),
so that 18 candidate orientations decide it exactly (:func:`exact_margin`).
"""
from __future__ import annotations

import numpy as np

from ..arch.design import PHI, Design
from .singularities import Curves, _contour

__all__ = ["exact_margin", "boundary_curves", "EXACT_MARGINS"]


def exact_margin(design: Design, x, y) -> np.ndarray:
    """max over theta of min_i (l - |h_i(theta)|) at positions (x, y), mm (>= 0 iff in the workspace)."""
    x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
    P = np.stack([x, y], axis=-1)[..., None, :]
    n = design.normal
    delta = PHI - np.arctan2(n[:, 1], n[:, 0])
    c = np.sum((P - design.A) * n, axis=-1)                        # (..., 3)
    r, l = design.r, design.l
    cand = [np.broadcast_to(-delta, c.shape), np.broadcast_to(np.pi - delta, c.shape)]
    for i, j in ((0, 1), (0, 2), (1, 2)):
        for s in (1.0, -1.0):
            # c_i + r cos(t + d_i) = s (c_j + r cos(t + d_j))  <=>  a cos t + b sin t = k
            a = r * (np.cos(delta[i]) - s * np.cos(delta[j]))
            b = -r * (np.sin(delta[i]) - s * np.sin(delta[j]))
            k = s * c[..., j] - c[..., i]
            rho = np.hypot(a, b)
            base = np.arctan2(b, a)
            with np.errstate(invalid="ignore", divide="ignore"):
                w = np.arccos(np.clip(k / rho, -1.0, 1.0)) if rho > 0 else np.zeros_like(k)
            cand += [(base + w)[..., None], (base - w)[..., None]]
    th = np.concatenate([np.asarray(t) for t in cand], axis=-1)     # (..., 18)
    h = c[..., None, :] + r * np.cos(th[..., :, None] + delta)       # (..., K, 3)
    return np.max(np.min(l - np.abs(h), axis=-1), axis=-1)


def boundary_curves(design: Design, extent=None, step: float = 1.0) -> Curves:
    """The workspace boundary as polylines (mm): the zero contour of :func:`exact_margin` on a
    ``step`` mm grid over ``extent`` = (xmin, xmax, ymin, ymax) (default: the whole workspace)."""
    if extent is None:
        w = design.R + design.r + design.l
        extent = (-w, w, -w, w)
    xs = np.arange(extent[0], extent[1] + step / 2, step)
    ys = np.arange(extent[2], extent[3] + step / 2, step)
    X, Y = np.meshgrid(xs, ys)
    # the margin is 1-Lipschitz in P (|grad h_i| = 1, and min, max keep that): a node farther than its coarse
    # neighbours' margins allow cannot be next to the zero contour, so only nodes where a
    # coarse estimate is small are computed exactly; the others keep the estimate's sign
    k = 4
    coarse = exact_margin(design, X[::k, ::k], Y[::k, ::k])
    est = np.repeat(np.repeat(coarse, k, axis=0), k, axis=1)[:X.shape[0], :X.shape[1]]
    near = np.abs(est) <= 2.0 * k * step
    M = est.copy()
    M[near] = exact_margin(design, X[near], Y[near])
    return _contour(xs, ys, M)


#: Architectures whose workspace margin is known in closed form (the figures then draw the exact
#: boundary; for the others they draw the edge of the reachable grid nodes).
EXACT_MARGINS = {"3-PRR": exact_margin}
