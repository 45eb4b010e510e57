"""Aspects: the best orientation restricted to one sign of det A.

Within a working mode, the parallel singularity det A = 0 cuts the reachable
poses (x, y, theta) into regions of constant sign of det A; the connected ones
are the manipulator's *aspects*.  A trajectory cannot leave its aspect without
crossing a parallel singularity, where control is lost (section 2.2).  The
loci of :func:`prr3.best_over_theta` take the best orientation over every
reachable theta, whichever side of det A = 0 it lies on; here theta is
restricted to the side of a reference pose (by default :func:`reference_pose`: the
3-PRR's isotropic pose, another architecture's characteristic-length pose of mode 1),
i.e. to sign(det A) = s.  (This is the union of the aspects of that sign, not
one connected aspect: for the paper's design the distinction does not arise
at the grid's resolution, since each position's theta range of one sign is what
a planner at fixed P can use.)

Built on the public API (no new compiled kernel): at every position the
reachable theta are sampled on ``n_theta`` orientations (:func:`prr3.inverse_conditions`),
the arc ends of :func:`prr3.reachable_theta_arcs` are added (where the optimum of
A_bar often is), and the best sample of each matrix is refined by a golden-section
search over its neighbouring samples, all positions at once.  With ``maxima="all"`` every
local maximum of the samples is refined, not only the best one: where 1/kappa has several
peaks over theta (the 3-RRR) the best sample can sit on a lower peak than the optimum.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..arch.design import Design
from .isotropy import ISOTROPIC_THETA
from ..motion.jacobians import inverse_conditions, jacobians
from ..motion.kinematics import check_mode
from .orientation import MATRICES, best_over_theta, reachable_theta_arcs

__all__ = ["reference_pose", "aspect_sign", "AspectOptimum", "best_over_theta_in_aspect"]

_END_INSET = 1e-12   # rad: arc ends are evaluated this far inside the arc (m_i ~ 1e-4 mm there)
_GOLDEN = 0.6180339887498949


def reference_pose(design) -> tuple:
    """The pose whose sign of det A names the aspect kept by :func:`best_over_theta_in_aspect`.

    Parameters
    ----------
    design : a prr3 design (any architecture).

    Returns
    -------
    (x, y, theta) : tuple of float
        mm, mm, rad.  3-PRR: the paper's isotropic pose (0, 0, pi/3), the same in every working
        mode.  Another architecture: the pose of its characteristic length in working mode 1
        (:func:`prr3.analysis.characteristic.design_length`, remembered per design), an isotropic
        pose where one exists (3-RPR, 3-RRR mode 1: P = O), used for every mode.
    """
    if design.architecture.name == "3-PRR":
        return (0.0, 0.0, ISOTROPIC_THETA)
    from .characteristic import design_length
    x, y, t = design_length(design).pose
    return (float(x), float(y), float(t))


def aspect_sign(design: Design, mode: int, x: float | None = None, y: float | None = None,
                theta: float | None = None) -> int:
    """Sign (+1 or -1) of det A at a reference pose in working ``mode``.

    ``x``, ``y`` (mm) and ``theta`` (rad) not given are those of :func:`reference_pose`
    (3-PRR: the isotropic pose (0, 0, pi/3)).

    Raises ValueError if the pose is unreachable or singular (det A = 0).
    """
    check_mode(mode, design)
    if x is None or y is None or theta is None:
        x0, y0, t0 = reference_pose(design)
        x, y, theta = (x0 if x is None else x), (y0 if y is None else y), (t0 if theta is None else theta)
    d = float(jacobians(design, x, y, theta, int(mode)).det_A)
    if not np.isfinite(d) or d == 0.0:
        raise ValueError(f"reference pose (x={x}, y={y}, theta={theta}) of mode {mode} is unreachable or "
                         "singular: it defines no aspect")
    return 1 if d > 0 else -1


@dataclass(frozen=True)
class AspectOptimum:
    """Best 1/kappa over theta at a batch of positions (shape ``S``), per working mode.

    Attributes
    ----------
    modes : tuple of int
    signs : tuple of int        sign of det A the restricted optimum is taken in, per mode.
    best : ndarray, shape S + (n_modes, 3)
        Best 1/kappa of (A_bar, B, K_bar) over reachable theta with sign(det A) = signs[mode];
        NaN where no such theta is reachable.
    theta : ndarray, shape S + (n_modes, 3)   the orientation giving it, rad.
    best_any : ndarray, shape S + (n_modes, 3)
        The same without the restriction (both signs of det A), by the same sampling.
    in_aspect : ndarray of bool, shape S + (n_modes,)   some theta of that sign is reachable.
    reachable : ndarray of bool, shape S               some theta is reachable.
    """

    modes: tuple
    signs: tuple
    best: np.ndarray
    theta: np.ndarray
    best_any: np.ndarray
    in_aspect: np.ndarray
    reachable: np.ndarray

    def value(self, matrix: str, mode: int, restricted: bool = True) -> np.ndarray:
        """Best 1/kappa of ``matrix`` in ``mode`` (restricted to the aspect or not), shape S."""
        arr = self.best if restricted else self.best_any
        return arr[..., self.modes.index(mode), MATRICES.index(matrix)]

    def other_side(self, matrix: str, mode: int, tol: float = 1e-9) -> np.ndarray:
        """Where the unrestricted optimum lies across det A = 0 (beats the restricted one by > tol)."""
        a = self.value(matrix, mode, restricted=False)
        b = np.nan_to_num(self.value(matrix, mode), nan=-1.0)
        return np.isfinite(a) & (a > b + tol)


def _arc_candidates(design: Design, xs, ys):
    """Per position: arc ends (just inside each arc) and arc midpoints, as (N, K) arrays of
    orientations (NaN padded) and of refinement half-widths (0 for an end: kept as is;
    half the arc for a midpoint, so that an arc narrower than the sampling is still searched)."""
    rows = []
    for x, y in zip(xs, ys):
        row = []
        for a, b in reachable_theta_arcs(design, x, y):
            if b - a < 2 * math.pi - 1e-9:
                row += [(a + _END_INSET, 0.0), (b - _END_INSET, 0.0), (0.5 * (a + b), 0.5 * (b - a))]
        rows.append(row)
    k = max([len(r) for r in rows] + [1])
    th = np.full((len(rows), k), np.nan)
    hw = np.zeros((len(rows), k))
    for i, r in enumerate(rows):
        if r:
            th[i, :len(r)], hw[i, :len(r)] = np.array(r).T
    return th, hw


def _outside(region, xs, ys, th):
    """Poses (xs[:, None], ys[:, None], th) whose nearest cell of ``region`` (an AspectRegions)
    lies in another region of the reference's sign: what the connected aspect leaves out of
    "same sign of det A" (bool)."""
    if region is None:
        return np.zeros(np.broadcast_shapes(xs[:, None].shape, np.shape(th)), dtype=bool)
    lab = np.asarray(region.region_at(xs[:, None], ys[:, None], np.where(np.isfinite(th), th, 0.0)))
    other = (lab >= 0) & (lab != region.reference_region)
    return other & (region.signs[np.where(lab >= 0, lab, 0)] == region.reference_sign)


def _values(design, xs, ys, th, mode, sign, region=None):
    """1/kappa (N, M, 3) at (xs[:, None], ys[:, None], th); -1 where unreachable or where
    det A has not the sign ``sign`` (scalar or shape (N,); 0 allows both signs), or, with
    ``region`` (an AspectRegions), where a restricted pose (sign != 0) lies in another region."""
    ok_th = np.isfinite(th)
    c = inverse_conditions(design, xs[:, None], ys[:, None], np.where(ok_th, th, 0.0), mode)
    v = np.stack([c.A_bar, c.B, c.K_bar], axis=-1)
    sign = np.broadcast_to(np.asarray(sign), xs.shape)[:, None]
    good = c.reachable & ok_th & ((sign == 0) | (np.sign(c.det_A) == sign))
    if region is not None:
        good &= (sign == 0) | ~_outside(region, xs, ys, th)
    return np.where(good[..., None], np.nan_to_num(v, nan=-1.0), -1.0)


def _golden_max(design, xs, ys, mode, sign, q, lo, hi, iters=32, region=None):
    """Vectorised golden-section maximisation over [lo, hi] of the 1/kappa of matrix q[n]
    at position n (all arrays of shape (N,)).

    Both interior points are re-evaluated at every step (one call of
    :func:`prr3.inverse_conditions` on 2N poses): simpler than reusing one, and
    the cost is small next to the sampling.  32 steps shrink the bracket by 0.618^32 = 2e-7
    (about 1e-9 rad for a one-sample bracket; a smooth maximum is then exact to ~1e-16).
    """
    a, b = lo.copy(), hi.copy()
    rows = np.arange(xs.size)
    x2, y2, s2 = np.concatenate([xs, xs]), np.concatenate([ys, ys]), np.concatenate([sign, sign])
    q2 = np.concatenate([q, q])
    r2 = np.arange(2 * xs.size)
    for _ in range(iters):
        c = b - _GOLDEN * (b - a)
        d = a + _GOLDEN * (b - a)
        f = _values(design, x2, y2, np.concatenate([c, d])[:, None], mode, s2, region)[r2, 0, q2]
        left = f[:xs.size] >= f[xs.size:]      # a maximum lies in [a, d]
        b = np.where(left, d, b)
        a = np.where(left, a, c)
    t = 0.5 * (a + b)
    return t, _values(design, xs, ys, t[:, None], mode, sign, region)[rows, 0, q]


def _refine_all(design, xr, yr, mode, sgn, vv, cand_th, cand_hw, n_theta, vb, tb, region=None):
    """Golden-section refinement of every local maximum of the theta samples (the first
    ``n_theta`` candidates, cyclic) and of every arc midpoint, in both blocks (restricted,
    unrestricted) and for every matrix; returns ``(vb, tb)`` (shape (2, Nr, 3)) raised to the
    refined maxima where they are higher."""
    smp = vv[:, :, :n_theta, :]
    left, right = np.roll(smp, 1, axis=2), np.roll(smp, -1, axis=2)
    peak = (smp > 0) & (smp >= left) & (smp > right)
    mid = (vv[:, :, n_theta:, :] > 0) & (cand_hw[None, :, n_theta:, None] > 0)
    sel = np.concatenate([peak, mid], axis=2)
    blk, pos, j, q = np.nonzero(sel)
    if blk.size == 0:
        return vb, tb
    t0, h0 = cand_th[pos, j], cand_hw[pos, j]
    tr, fr = _golden_max(design, xr[pos], yr[pos], mode, np.where(blk == 0, sgn, 0), q, t0 - h0, t0 + h0,
                         region=region)
    # the largest refined value of each (block, position, matrix)
    flat = (blk * vb.shape[1] + pos) * 3 + q
    order = np.lexsort((fr, flat))
    last = np.r_[flat[order][1:] != flat[order][:-1], True]
    keep = order[last]
    vb, tb = vb.copy(), tb.copy()
    better = fr[keep] > vb[blk[keep], pos[keep], q[keep]]
    k = keep[better]
    vb[blk[k], pos[k], q[k]] = fr[k]
    tb[blk[k], pos[k], q[k]] = tr[k]
    return vb, tb


def best_over_theta_in_aspect(design: Design, x, y, modes=(1, 2), signs=None, n_theta: int = 360,
                              refine: bool = True, maxima: str = "best", regions=None) -> AspectOptimum:
    """Best 1/kappa over the orientations of one sign of det A, at positions (x, y).

    Parameters
    ----------
    design : Design
    x, y : array_like       positions of P, mm (broadcast together, shape S).
    modes : sequence of int working modes of the design's architecture (3-RPR: 1 only).
    signs : sequence of int, optional
        Sign of det A to keep, per mode (+1 or -1); default: the sign at the
        reference pose in each mode (:func:`aspect_sign`, :func:`reference_pose`).
    n_theta : int           samples of theta on [-pi, pi) (>= 36).
    refine : bool           golden-section refinement of the best sample (else the
                            samples and arc ends only).
    maxima : {"best", "all"}
        What is refined: the best candidate of each matrix ("best", the 3-PRR chapter's
        committed numbers), or every local maximum of the theta samples and every arc
        midpoint ("all": several times the work, for architectures whose 1/kappa has several
        peaks over theta); with "all" the unrestricted optimum is also raised to the restricted
        one where a refinement found the latter higher.
    regions : sequence of AspectRegions, optional
        Per mode, the aspects as connected regions (:func:`prr3.aspect_regions` of that mode,
        whose reference names the aspect): the restriction is then to the reference's
        connected region, not to every orientation of its sign.  A pose of the right sign
        (tested exactly) counts as outside it when its nearest cell lies in another region of
        that sign; a pose whose nearest cell is not regular, or of the other sign, is kept, so
        the restriction is resolved to the regions' grid (a peak between the last sample in the
        region and an arc end can be missed: 4 of 275 positions of the 3-RPR, by up to 1.3e-3,
        with 20 mm x 5 deg cells and 360 samples, against 2880 samples).  ``signs`` then default to the
        regions' reference signs.

    Returns
    -------
    AspectOptimum
    """
    modes = tuple(int(m) for m in np.atleast_1d(check_mode(modes, design)).ravel())
    if regions is not None:
        regions = tuple(regions)
        if len(regions) != len(modes) or any(getattr(g, "mode", None) != m or g.arch != design.architecture.name
                                             for g, m in zip(regions, modes)):
            raise ValueError(f"regions must hold one AspectRegions of this {design.architecture.name} for each "
                             f"mode {modes}, in order")
        if any(g.reference_region is None for g in regions):
            raise ValueError("regions: a reference pose is not in a regular cell, it names no aspect")
        if signs is None:
            signs = tuple(int(g.reference_sign) for g in regions)
    if signs is None:
        signs = tuple(aspect_sign(design, m) for m in modes)
    signs = tuple(int(s) for s in signs)
    if len(signs) != len(modes) or any(s not in (-1, 1) for s in signs):
        raise ValueError(f"signs must hold +1 or -1 for each of the {len(modes)} modes, got {signs!r}")
    if maxima not in ("best", "all"):
        raise ValueError(f"maxima must be 'best' or 'all', got {maxima!r}")
    n_theta = int(n_theta)
    if n_theta < 36:
        raise ValueError(f"n_theta must be an integer >= 36, got {n_theta!r}")
    x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
    shape = x.shape
    xs, ys = x.reshape(-1), y.reshape(-1)
    n = xs.size
    # reachability from the compiled closed form (cheap); the arcs only where reachable
    reach = best_over_theta(design, xs, ys, modes=1, n_theta=8, method="exact").reachable.copy()
    th = -math.pi + 2 * math.pi * np.arange(n_theta) / n_theta
    dth = 2 * math.pi / n_theta
    best = np.full((n, len(modes), 3), np.nan)
    theta = np.full((n, len(modes), 3), np.nan)
    best_any = np.full((n, len(modes), 3), np.nan)
    inside = np.zeros((n, len(modes)), dtype=bool)
    r = np.flatnonzero(reach)
    xr, yr = xs[r], ys[r]
    arc_th, arc_hw = _arc_candidates(design, xr, yr)
    cand_th = np.concatenate([np.broadcast_to(th, (r.size, n_theta)), arc_th], axis=1)
    cand_hw = np.concatenate([np.full((r.size, n_theta), dth), arc_hw], axis=1)
    nr = r.size
    for k, (mode, sgn) in enumerate(zip(modes, signs)):
        ok_th = np.isfinite(cand_th)
        c = inverse_conditions(design, xr[:, None], yr[:, None], np.where(ok_th, cand_th, 0.0), mode)
        v = np.where((c.reachable & ok_th)[..., None],
                     np.nan_to_num(np.stack([c.A_bar, c.B, c.K_bar], axis=-1), nan=-1.0), -1.0)
        region = None if regions is None else regions[k]
        same = ((np.sign(c.det_A) == sgn) & ~_outside(region, xr, yr, cand_th))[..., None]
        # restricted (row block 0) and unrestricted (row block 1) best candidates, (2, Nr, 3)
        vv = np.stack([np.where(same, v, -1.0), v])
        j = np.argmax(vv, axis=2)
        vb = np.take_along_axis(vv, j[:, :, None, :], axis=2)[:, :, 0, :]
        tb = np.take_along_axis(np.broadcast_to(cand_th, (2,) + cand_th.shape), j, axis=2)
        if refine and maxima == "all":
            vb, tb = _refine_all(design, xr, yr, mode, sgn, vv, cand_th, cand_hw, n_theta, vb, tb, region)
        elif refine:
            # every (block, position, matrix) whose best is a sample or an arc midpoint is
            # refined over its neighbourhood; an arc end is kept as it is
            hw = np.take_along_axis(np.broadcast_to(cand_hw, (2,) + cand_hw.shape), j, axis=2)
            sel = (vb > 0) & (hw > 0)
            blk, pos, q = np.nonzero(sel)
            if blk.size:
                t0, h0 = tb[blk, pos, q], hw[blk, pos, q]
                sgn_rows = np.where(blk == 0, sgn, 0)
                tr, fr = _golden_max(design, xr[pos], yr[pos], mode, sgn_rows, q, t0 - h0, t0 + h0, region=region)
                better = fr > vb[blk, pos, q]
                vb[blk[better], pos[better], q[better]] = fr[better]
                tb[blk[better], pos[better], q[better]] = tr[better]
        if maxima == "all":   # the unrestricted optimum is at least the restricted one
            up = vb[0] > vb[1]
            vb[1] = np.where(up, vb[0], vb[1])
        vb = np.where(vb >= 0, vb, np.nan)
        best[r, k] = vb[0]
        theta[r, k] = np.where(np.isfinite(vb[0]), np.mod(tb[0] + math.pi, 2 * math.pi) - math.pi, np.nan)
        inside[r, k] = np.isfinite(vb[0, :, 1])
        best_any[r, k] = vb[1]
    return AspectOptimum(modes=modes, signs=signs, best=best.reshape(shape + (len(modes), 3)),
                         theta=theta.reshape(shape + (len(modes), 3)),
                         best_any=best_any.reshape(shape + (len(modes), 3)),
                         in_aspect=inside.reshape(shape + (len(modes),)), reachable=reach.reshape(shape))
