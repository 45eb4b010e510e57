"""Rectangular against square zones: the paper's advice on where to put a trajectory, tested.

The paper's section 3.6 reads the loci of working mode 2 as elliptical and concludes that "the
prescribed trajectories should lie in a rectangular zone rather than in a square zone".  Here a
*zone* is an axis-aligned block of ``columns x rows`` nodes of the position grid, every node
reachable; its score is the mean over its nodes of the locus value (the best 1/kappa over theta,
:mod:`prr3.analysis.loci`, the quantity the paper's isoconditioning loci show and its global index
averages).  For a given area (``k x k`` nodes, i.e. ``(k S)^2`` mm^2 on a grid of step S) the best
square is the ``k x k`` block of highest mean anywhere in the workspace; the best rectangle is the
best block ``a x b`` with ``a b = k^2``, ``a != b`` and aspect ``max(a, b) / min(a, b)`` at most
``max_aspect`` (a one-node strip would be a path, not a zone).  Both have exactly the same area.

:func:`best_zone` and :func:`compare_zones` work on any field (arrays), with summed-area tables so
that every placement is scored exactly; :func:`zone_study` runs them on a design's loci in each
working mode and matrix asked for.  Ties (a constant field) go to the square: the rectangle
"wins" only if its mean is larger by more than ``tol``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import checks
from .loci import Loci, compute_loci, position_grid
from .orientation import MATRICES

__all__ = ["Zone", "ZoneComparison", "ZoneStudy", "best_zone", "compare_zones", "rectangle_shapes",
           "margin_change", "zone_study"]


@dataclass(frozen=True)
class Zone:
    """One axis-aligned zone of grid nodes.

    Attributes
    ----------
    columns, rows : int   nodes along x and along y.
    width, height : float mm (columns x step, rows x step: the cells of the nodes).
    x, y : float          mm, the centre of the zone.
    mean : float          mean of the field over the zone's nodes.
    """

    columns: int
    rows: int
    width: float
    height: float
    x: float
    y: float
    mean: float

    @property
    def aspect(self) -> float:
        """Long side over short side (1 for a square)."""
        return max(self.columns, self.rows) / min(self.columns, self.rows)

    @property
    def area(self) -> float:
        """mm^2."""
        return self.width * self.height


@dataclass(frozen=True)
class ZoneComparison:
    """The best square and the best rectangle of one area, for one field.

    Attributes
    ----------
    matrix : str     "A_bar", "B" or "K_bar" ("" for a plain field).
    mode : int       working mode (0 for a plain field).
    nodes : int      k^2, the nodes of either zone.
    area : float     mm^2, the same for both.
    square, rectangle : Zone or None   None if no such zone fits in the reachable region.
    tol : float      margin below which the two are called a tie.
    """

    matrix: str
    mode: int
    nodes: int
    area: float
    square: Zone | None
    rectangle: Zone | None
    tol: float

    @property
    def margin(self) -> float:
        """rectangle.mean - square.mean (NaN if either is missing)."""
        if self.square is None or self.rectangle is None:
            return math.nan
        return self.rectangle.mean - self.square.mean

    @property
    def rectangle_wins(self) -> bool:
        """The best rectangle's mean exceeds the best square's by more than ``tol``."""
        return bool(self.margin > self.tol)


@dataclass(frozen=True)
class ZoneStudy:
    """:func:`zone_study`'s result.

    Attributes
    ----------
    design : the design;  step : float (mm);  n_theta : int;  max_aspect : float.
    comparisons : tuple of ZoneComparison, by mode, then matrix, then area.
    loci : Loci   the loci the zones were scored on (pass it back to :func:`zone_study` to
                  score other areas or aspect limits without recomputing).
    """

    design: object
    step: float
    n_theta: int
    max_aspect: float
    comparisons: tuple
    loci: Loci

    def margins(self) -> dict:
        """``{(mode, matrix, area mm^2): rectangle mean - square mean}``."""
        return {(c.mode, c.matrix, c.area): c.margin for c in self.comparisons}

    def caption(self) -> str:
        """What :meth:`table` compares: the grid step and the rectangles' largest aspect."""
        return f"grid step {self.step:g} mm, rectangles of aspect <= {self.max_aspect:g}"

    def table(self) -> str:
        """A Markdown table (:func:`prr3.tables.markdown_table`), one row per comparison."""
        from ..tables import markdown_table
        rows = []
        for c in self.comparisons:
            head = [c.mode, c.matrix, f"{math.sqrt(c.area):.0f}", f"{c.area:.0f}"]
            if c.square is None or c.rectangle is None:
                rows.append(head + ["no zone of this area fits", "", "", ""])
                continue
            r = c.rectangle
            rows.append(head + [f"{c.square.mean:.4f}", f"{r.width:.0f} x {r.height:.0f}", f"{r.mean:.4f}",
                                f"{c.margin:+.4f}"])
        return markdown_table(rows, ["mode", "matrix", "side (mm)", "area (mm^2)", "square mean",
                                     "rectangle (W x H mm)", "rectangle mean", "margin"],
                              align=("right", "left") + ("right",) * 6)


def rectangle_shapes(nodes: int, max_aspect: float) -> list:
    """Every ``(columns, rows)`` with ``columns * rows == nodes``, not square, aspect <= max_aspect."""
    out = []
    for a in range(1, nodes + 1):
        if nodes % a == 0:
            b = nodes // a
            if a != b and max(a, b) <= max_aspect * min(a, b):
                out.append((a, b))
    return out


def _window_sums(table: np.ndarray, rows: int, columns: int) -> np.ndarray:
    """Sums over every rows x columns window from a summed-area table padded with a zero row/column."""
    return (table[rows:, columns:] - table[:-rows, columns:] - table[rows:, :-columns] + table[:-rows, :-columns])


def best_zone(field, columns: int, rows: int, x=None, y=None, step: float = 1.0) -> Zone | None:
    """The ``columns x rows`` block of nodes of highest mean, every node finite.

    Parameters
    ----------
    field : array (ny, nx)   values at the nodes; NaN marks nodes outside the region (not reachable).
    columns, rows : int      the zone's size in nodes (along x, along y).
    x, y : arrays (nx,), (ny,), optional   node coordinates, mm (default: step * index).
    step : float             node spacing, mm.

    Returns
    -------
    Zone or None   None if no block of that size lies in the region.  Ties: the first block in
    row-major order of its lower-left node.
    """
    F = np.asarray(field, dtype=float)
    if F.ndim != 2:
        raise ValueError(f"field must be 2-D (ny, nx), got shape {F.shape}")
    ny, nx = F.shape
    columns, rows = int(columns), int(rows)
    if columns < 1 or rows < 1:
        raise ValueError("columns and rows must be at least 1")
    if columns > nx or rows > ny:
        return None
    x = step * np.arange(nx) if x is None else np.asarray(x, dtype=float)
    y = step * np.arange(ny) if y is None else np.asarray(y, dtype=float)
    ok = np.isfinite(F)
    vals = np.where(ok, F, 0.0)
    pad = lambda a: np.pad(np.cumsum(np.cumsum(a, axis=0), axis=1), ((1, 0), (1, 0)))  # noqa: E731
    count = _window_sums(pad(ok.astype(np.int64)), rows, columns)
    total = _window_sums(pad(vals), rows, columns)
    full = count == rows * columns
    if not full.any():
        return None
    mean = np.where(full, total / (rows * columns), -np.inf)
    i, j = np.unravel_index(int(np.argmax(mean)), mean.shape)
    # the exact mean of the winner, summed directly (the summed-area table only ranks)
    block = F[i:i + rows, j:j + columns]
    return Zone(columns=columns, rows=rows, width=columns * step, height=rows * step,
                x=float(np.mean(x[j:j + columns])), y=float(np.mean(y[i:i + rows])), mean=float(np.mean(block)))


def compare_zones(field, side: int, max_aspect: float = 4.0, x=None, y=None, step: float = 1.0,
                  tol: float = 1e-12, matrix: str = "", mode: int = 0) -> ZoneComparison:
    """Best ``side x side`` square against the best rectangle of the same number of nodes.

    Parameters
    ----------
    field, x, y, step : as for :func:`best_zone`.
    side : int          the square's side in nodes (area side^2 nodes = (side * step)^2 mm^2).
    max_aspect : float  largest long-side / short-side ratio of a rectangle (> 1).
    tol : float         margins up to this are a tie.
    """
    side = int(side)
    if side < 2:
        raise ValueError("side must be at least 2 nodes")
    if not max_aspect > 1.0:
        raise ValueError(f"max_aspect must be > 1, got {max_aspect}")
    n = side * side
    square = best_zone(field, side, side, x, y, step)
    rect = None
    for a, b in rectangle_shapes(n, max_aspect):
        z = best_zone(field, a, b, x, y, step)
        if z is not None and (rect is None or z.mean > rect.mean):
            rect = z
    return ZoneComparison(matrix=matrix, mode=int(mode), nodes=n, area=n * step * step, square=square,
                          rectangle=rect, tol=float(tol))


def margin_change(coarse: ZoneStudy, fine: ZoneStudy, mode: int | None = None) -> float:
    """Largest |margin(fine) - margin(coarse)| over the comparisons both studies share (of ``mode``).

    The two are meant to differ only in the grid step: the change is the error estimate of the
    margins (it includes the change of the rectangle shapes each grid allows for the same area).
    """
    a, b = coarse.margins(), fine.margins()
    common = [k for k in a if k in b and math.isfinite(a[k]) and math.isfinite(b[k])
              and (mode is None or k[0] == int(mode))]
    if not common:
        raise ValueError("the two studies share no comparison (same modes, matrices and areas)")
    return max(abs(b[k] - a[k]) for k in common)


def zone_study(design, modes=(1, 2), matrices=("A_bar", "K_bar"), sides=(60.0, 120.0, 180.0),
               step: float = 10.0, n_theta: int = 360, max_aspect: float = 4.0,
               loci: Loci | None = None) -> ZoneStudy:
    """Best rectangle against best square of the same area, on the loci of ``design``.

    Parameters
    ----------
    design : a prr3 design
    modes : sequence of int          working modes.
    matrices : sequence of str       among "A_bar", "B", "K_bar".
    sides : sequence of float        square sides, mm; each a whole number of grid steps.
    step : float                     grid step, mm (nodes at the cell centres, as for the global index).
    n_theta : int                    coarse theta samples of the exact optimiser.
    max_aspect : float               largest aspect ratio of a rectangle.
    loci : Loci, optional            loci already computed on such a grid (with these modes).

    Returns
    -------
    ZoneStudy
    """
    for m in matrices:
        checks.choice("matrices", m, MATRICES)
    if loci is None:
        step = checks.length("step", step)
        grid = position_grid(design, step=step, centred=True)
        loci = compute_loci(design, grid=grid, modes=tuple(modes), n_theta=n_theta, method="exact")
    else:
        step = loci.grid.step
        missing = set(int(m) for m in modes) - set(loci.modes)
        if missing:
            raise ValueError(f"loci: no working mode {sorted(missing)} in the loci given")
    ks = []
    for s in sides:
        k = float(s) / step
        if abs(k - round(k)) > 1e-9 or round(k) < 2:
            raise ValueError(f"sides: {s} mm is not a whole number (>= 2) of grid steps of {step:g} mm")
        ks.append(int(round(k)))
    out = []
    for m in modes:
        for name in matrices:
            F = loci.value(name, int(m))
            for k in ks:
                out.append(compare_zones(F, k, max_aspect, loci.grid.x, loci.grid.y, step, matrix=name, mode=int(m)))
    return ZoneStudy(design=design, step=float(step), n_theta=int(loci.optimum.n_theta), max_aspect=float(max_aspect),
                     comparisons=tuple(out), loci=loci)
