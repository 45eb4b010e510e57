"""The global index with the workspace boundary in view: cell weights and an error bar.

The plain index (:meth:`prr3.Loci.mean`) gives every reachable grid node the same
weight.  Its error is O(step): parts of the workspace boundary are straight
lines parallel to the base sides, one of them parallel to the grid rows, and a
row of nodes lying on such a line counts fully although only half of each
node's cell is inside.  Here each node carries the reachable fraction of its
cell (the square of side ``step`` centred on it), found by testing ``sub`` x
``sub`` points of the cell with an exact, vectorised reachability test
(:func:`reachable_positions`); only cells near the boundary are tested (the
others are wholly in or out).  A node outside the workspace whose cell is
partly inside takes the mean value of its reachable neighbours.  The index is
then sum(w f) / sum(w): a midpoint rule whose error is O(step^2) where f is
smooth, so that nested steps give a Richardson extrapolation and an error bar
(:func:`index_convergence`, which checks the O(step^2) rate before using it).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .boundary import exact_margin, margin_scale
from .loci import Loci, PositionGrid
from .orientation import MATRICES

__all__ = ["reachable_positions", "cell_weights", "weighted_index", "subgrid", "IndexConvergence", "index_convergence"]


def _dilate(mask):
    """mask or any of its 8 neighbours (same shape)."""
    p = np.pad(mask, 1)
    out = np.zeros_like(mask)
    for dy in (0, 1, 2):
        for dx in (0, 1, 2):
            out |= p[dy:dy + mask.shape[0], dx:dx + mask.shape[1]]
    return out


def reachable_positions(design, x, y, tol: float = 1e-9) -> np.ndarray:
    """Whether some orientation is reachable at positions (x, y), mm, exactly (vectorised):
    the closed-form workspace margin of :func:`prr3.analysis.boundary.exact_margin` is >= 0
    (``tol`` relative to the margin's scale, :func:`prr3.analysis.boundary.margin_scale`:
    l for the 3-PRR, the square of the longest leg reach for the 3-RPR and the 3-RRR), any
    architecture."""
    return exact_margin(design, x, y) >= -tol * margin_scale(design)


def cell_weights(design, grid: PositionGrid, reachable, sub: int = 8) -> np.ndarray:
    """Reachable fraction of each node's cell (side ``grid.step``, centred on the node), shape (ny, nx).

    ``reachable`` (ny, nx) marks the nodes in the workspace.  Cells whose node and 8
    neighbours agree are taken wholly in (1) or out (0); the others are sampled on
    ``sub`` x ``sub`` points (offsets (s + 1/2) / sub of the step, never on the node rows)
    with :func:`reachable_positions`.
    """
    sub = int(sub)
    if sub < 2:
        raise ValueError(f"sub must be an integer >= 2, got {sub!r}")
    reach = np.asarray(reachable, dtype=bool)
    w = reach.astype(float)
    mixed = _dilate(reach) & _dilate(~reach)
    X, Y = grid.mesh()
    iy, ix = np.nonzero(mixed)
    if iy.size:
        o = ((np.arange(sub) + 0.5) / sub - 0.5) * grid.step
        sx = X[iy, ix][:, None, None] + o[None, None, :]
        sy = Y[iy, ix][:, None, None] + o[None, :, None]
        sx, sy = np.broadcast_arrays(sx, sy)
        ok = reachable_positions(design, sx, sy)
        w[iy, ix] = ok.reshape(iy.size, -1).mean(axis=1)
    return w


def _fill_from_neighbours(f, reach):
    """f where reach, else the mean of the reachable 8-neighbours' values (NaN if none)."""
    fz = np.where(reach, f, 0.0)
    p = np.pad(fz, 1)
    c = np.pad(reach.astype(float), 1)
    s = np.zeros_like(fz)
    n = np.zeros_like(fz)
    for dy in (0, 1, 2):
        for dx in (0, 1, 2):
            s += p[dy:dy + f.shape[0], dx:dx + f.shape[1]]
            n += c[dy:dy + f.shape[0], dx:dx + f.shape[1]]
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(reach, f, s / n)


def weighted_index(loci: Loci, weights) -> dict:
    """``{mode: {matrix: sum(w f) / sum(w)}}`` over the grid of ``loci`` with cell ``weights``."""
    w = np.asarray(weights, dtype=float)
    reach = loci.reachable
    out = {}
    for m in loci.modes:
        out[m] = {}
        for name in MATRICES:
            f = _fill_from_neighbours(np.nan_to_num(loci.value(name, m)), reach)
            use = w > 0
            out[m][name] = float(np.sum(w[use] * f[use]) / np.sum(w[use]))
    return out


def subgrid(loci: Loci, factor: int) -> Loci:
    """The loci on every ``factor``-th node (a grid of step ``factor * step`` through O)."""
    factor = int(factor)
    if factor < 1:
        raise ValueError(f"factor must be a positive integer, got {factor!r}")
    g = loci.grid
    i0 = int(np.argmin(np.abs(g.x)))
    j0 = int(np.argmin(np.abs(g.y)))
    sx, sy = slice(i0 % factor, None, factor), slice(j0 % factor, None, factor)
    grid = PositionGrid(x=g.x[sx], y=g.y[sy], step=g.step * factor)
    o = loci.optimum
    opt = type(o)(modes=o.modes, best=o.best[sy, sx], theta=o.theta[sy, sx], at_edge=o.at_edge[sy, sx],
                  reachable=o.reachable[sy, sx], method=o.method, n_theta=o.n_theta)
    return Loci(design=loci.design, grid=grid, optimum=opt)


@dataclass(frozen=True)
class IndexConvergence:
    """The global index on nested grids, plain and cell-weighted, and its extrapolation.

    Attributes
    ----------
    steps : tuple of float              grid steps, mm, coarse to fine.
    plain : tuple of dict               node means (``{mode: {matrix: value}}``) per step.
    weighted : tuple of dict            cell-weighted means per step.
    areas : tuple of float              sum of the cell weights times step^2, mm^2, per step.
    extrapolated : dict
        Best estimate: the Richardson value (4 w(h/2) - w(h)) / 3 of the two finest
        steps where the last three steps confirm O(step^2) convergence (successive
        changes shrinking by a factor 2 to 8), else the finest weighted value.
    error : dict
        Its error bar: |w(h/2) - w(h)| / 3 where O(step^2) is confirmed, else the
        largest of the last two changes (needs at least three steps to confirm).
    confirmed : dict   whether O(step^2) was confirmed, per mode and matrix.
    """

    steps: tuple
    plain: tuple
    weighted: tuple
    areas: tuple
    extrapolated: dict
    error: dict
    confirmed: dict


def index_convergence(loci: Loci, factors=(4, 2, 1), sub: int = 8) -> IndexConvergence:
    """Plain and cell-weighted global index on the sub-grids ``factors`` of ``loci`` (coarse to fine).

    The two last factors must be in ratio 2 (the Richardson step).
    """
    factors = tuple(int(f) for f in factors)
    if len(factors) < 2 or factors[-2] != 2 * factors[-1]:
        raise ValueError(f"factors must end with two in ratio 2 (e.g. (4, 2, 1)), got {factors!r}")
    steps, plain, weighted, areas = [], [], [], []
    for f in factors:
        lo = subgrid(loci, f)
        w = cell_weights(loci.design, lo.grid, lo.reachable, sub=sub)
        steps.append(lo.grid.step)
        plain.append({m: {n: lo.mean(n, m) for n in MATRICES} for m in lo.modes})
        weighted.append(weighted_index(lo, w))
        areas.append(float(w.sum() * lo.grid.step ** 2))
    c, f = weighted[-2], weighted[-1]
    ext, err, conf = {}, {}, {}
    for m in f:
        ext[m], err[m], conf[m] = {}, {}, {}
        for n in MATRICES:
            d1 = f[m][n] - c[m][n]
            d0 = c[m][n] - weighted[-3][m][n] if len(weighted) >= 3 else np.nan
            ok = bool(d1 != 0 and np.isfinite(d0) and 2.0 <= d0 / d1 <= 8.0)
            conf[m][n] = ok
            ext[m][n] = (4 * f[m][n] - c[m][n]) / 3 if ok else f[m][n]
            err[m][n] = abs(d1) / 3 if ok else float(np.nanmax([abs(d1), abs(d0)]))
    return IndexConvergence(steps=tuple(steps), plain=tuple(plain), weighted=tuple(weighted), areas=tuple(areas),
                            extrapolated=ext, error=err, confirmed=conf)
