"""Aspects as connected regions of the pose space (Chablat and Wenger's definition).

An *aspect* of a working mode is a connected region of the poses (x, y, theta), theta
periodic, where neither det A (parallel singularity) nor any m_i (serial singularity)
vanishes.  :mod:`prr3.analysis.aspects` keeps, at each position, the orientations of one
*sign* of det A: the union of all the aspects of that sign.  Here the regions themselves
are found, on a regular grid of cells:

* x, y: cell centres ``k step``, k = -K..K (O is a cell centre), the cells tiling a square
  of half width ``(K + 1/2) step >= extent`` (default ``design.architecture.extent(design)``);
* theta: ``n_theta`` samples ``-pi + 2 pi k / n_theta`` on [-pi, pi), each standing for a
  cell of width ``2 pi / n_theta``; the first and last layers are neighbours (periodic).

A cell is *regular* if its centre is reachable with det A != 0 and every m_i != 0.  The
regular cells of each sign of det A are labelled separately (``scipy.ndimage.label``,
6-connectivity: cells sharing a face), so that cells of opposite signs are never joined
(det A vanishes between them), and the labels meeting across the theta seam are merged
with a union-find (:func:`label_periodic`).

Resolution limits (a grid, not a proof of connectivity): a region thinner than a cell can
be missed, or split into pieces (a thin neck); two regions of one sign that touch at a
singular point or curve, or are separated by a sheet det A = 0 thinner than a cell (det A
touching zero without changing sign, or changing sign twice between two samples), may be
merged; the volume of a region is its count of cells times the cell volume
``step^2 2 pi / n_theta`` (mm^2 rad), exact to the order of ``step`` and ``2 pi / n_theta``
times its boundary.  Refine ``step`` and ``n_theta`` until the count and volumes settle.
Example: for ``RRRDesign()`` (l1 = l2) in mode 1 the two aspects of det A > 0 touch only at
the three poses where some C_i = A_i (there m_i = 0 and det A = 0); grids of step 20 and
2.5 mm join them through cells on either side of those points, grids of step 5 mm do not.
Many regions of a few cells are such fragments, along the singular and boundary surfaces;
:meth:`AspectRegions.major` tells the large regions from them (nothing is dropped).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy import ndimage

from .. import checks
from ..arch.registry import architecture_of
from ..motion.jacobians import jacobians
from .isotropy import isotropic_pose

__all__ = ["CELLS_MAX", "AspectRegions", "aspect_regions", "label_periodic"]

#: Largest number of grid cells (positions x theta samples): the labelling holds a few int32
#: and int8 arrays of this size (about 25 bytes a cell at its peak, 1.5 GB at the limit).
CELLS_MAX = 60_000_000
#: Poses evaluated by one call of :func:`prr3.jacobians` (about 1 kB each at its peak).
_CHUNK = 1 << 17


def label_periodic(sign: np.ndarray) -> np.ndarray:
    """Connected regions of equal nonzero sign on a grid periodic along its first axis.

    Parameters
    ----------
    sign : ndarray of int, shape (n_theta, ny, nx)
        +1 or -1 on the regular cells (the sign of det A), 0 elsewhere.  Axis 0 is periodic.

    Returns
    -------
    labels : ndarray of int32, shape (n_theta, ny, nx)
        Region index 0, 1, ... on the cells of ``sign != 0``, -1 elsewhere.  Cells sharing a
        face (6-connectivity), or in the first and last layers of axis 0 at the same (y, x),
        with the same sign, are in one region.  Regions are numbered by decreasing number of
        cells (ties: sign +1 first, then by first cell in C order).
    """
    sign = np.asarray(sign)
    if sign.ndim != 3:
        raise ValueError(f"sign must be a 3-dimensional array (n_theta, ny, nx), got shape {sign.shape}")
    face = ndimage.generate_binary_structure(3, 1)
    lab = np.zeros(sign.shape, dtype=np.int32)
    n = 0
    for s in (1, -1):
        part, k = ndimage.label(sign == s, structure=face)
        lab += np.where(part > 0, part + np.int32(n), np.int32(0)).astype(np.int32)
        n += k
    parent = np.arange(n + 1)

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    # the seam: layer 0 and layer -1 at the same (y, x) are neighbours if of the same sign
    first, last = lab[0], lab[-1]
    seam = (first > 0) & (last > 0) & (sign[0] == sign[-1])
    for a, b in np.unique(np.stack([first[seam], last[seam]], axis=1), axis=0):
        ra, rb = find(a), find(b)
        if ra != rb:
            parent[max(ra, rb)] = min(ra, rb)
    root = np.array([find(a) for a in range(n + 1)], dtype=np.int32)
    merged = root[lab]                                   # 0 off the regular cells
    size = np.bincount(merged.ravel(), minlength=n + 1)
    size[0] = 0
    roots = np.flatnonzero(size)
    # decreasing size; ties by root, the smallest scipy label of the region: det A > 0 first,
    # then by the region's first cell in C order (scipy numbers its components in that order)
    order = roots[np.lexsort((roots, -size[roots]))]
    new = np.full(n + 1, -1, dtype=np.int32)
    new[order] = np.arange(order.size, dtype=np.int32)
    return new[merged]


@dataclass(frozen=True)
class AspectRegions:
    """The aspects of one working mode on a grid of (x, y, theta) cells.

    Attributes
    ----------
    arch : str                 architecture name (e.g. ``"3-PRR"``).
    mode : int                 working mode.
    step : float               cell width in x and y, mm.
    n_theta : int              theta samples on [-pi, pi) (cell width 2 pi / n_theta rad).
    x, y : ndarray, shape (nx,), (ny,)   cell centres, mm (x = y, O a centre).
    theta : ndarray, shape (n_theta,)    theta samples, rad.
    labels : ndarray of int32, shape (n_theta, ny, nx)
        ``labels[k, j, i]`` is the region of the cell (x[i], y[j], theta[k]): 0..count-1,
        or -1 if the cell is not regular (unreachable, det A = 0 or some m_i = 0).
    count : int                number of regions.
    volumes : ndarray, shape (count,)    volume of each region, mm^2 rad, decreasing.
    signs : ndarray of int, shape (count,)   sign of det A in each region (+1 or -1).
    reference : tuple          the reference pose (x mm, y mm, theta rad).
    reference_region : int or None   the region of the reference pose's cell (None: not regular).
    reference_sign : int or None     sign of det A at the reference cell.
    """

    arch: str
    mode: int
    step: float
    n_theta: int
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    labels: np.ndarray
    count: int
    volumes: np.ndarray
    signs: np.ndarray
    reference: tuple
    reference_region: int | None
    reference_sign: int | None

    @property
    def cell_volume(self) -> float:
        """Volume of one cell, mm^2 rad."""
        return self.step ** 2 * 2.0 * math.pi / self.n_theta

    @property
    def regular_volume(self) -> float:
        """Volume of all the regular cells (the sum of ``volumes``), mm^2 rad."""
        return float(np.count_nonzero(self.labels >= 0) * self.cell_volume)

    def sign_volume(self, sign: int) -> float:
        """Volume of the regular cells with sign(det A) = ``sign`` (+1 or -1), mm^2 rad."""
        if sign not in (1, -1):
            raise ValueError(f"sign must be +1 or -1, got {sign!r}")
        return float(self.volumes[self.signs == sign].sum())

    def major(self, fraction: float = 1e-3) -> np.ndarray:
        """Indices of the regions holding at least ``fraction`` of the regular volume (int, sorted).

        Nothing is dropped from the result; this only tells the large regions from the
        fragments of a few cells that a grid leaves along the singular and boundary surfaces.
        """
        fraction = float(checks.finite("fraction", fraction))
        if not 0.0 <= fraction <= 1.0:
            raise ValueError(f"fraction must be in [0, 1], got {fraction!r}")
        return np.flatnonzero(self.volumes >= fraction * self.regular_volume)

    def comparison(self) -> dict | None:
        """The reference's connected aspect against "same sign of det A as the reference".

        Returns
        -------
        dict or None (if the reference cell is not regular), with keys
        ``same_sign_volume`` (all regular cells of the reference's sign, mm^2 rad),
        ``aspect_volume`` (the reference's region, mm^2 rad), ``difference`` (their
        difference, mm^2 rad: the other regions of that sign), ``relative_difference``
        (difference / same_sign_volume) and ``other_regions`` (how many regions of that sign
        the reference's region leaves out).
        """
        if self.reference_region is None:
            return None
        same = self.sign_volume(self.reference_sign)
        own = float(self.volumes[self.reference_region])
        others = int(np.count_nonzero(self.signs == self.reference_sign)) - 1
        return {"same_sign_volume": same, "aspect_volume": own, "difference": same - own,
                "relative_difference": (same - own) / same, "other_regions": others}

    def _cell(self, x, y, theta):
        """Indices (k, j, i) of the cells nearest to the poses, and whether they lie on the grid."""
        x = checks.coordinate("x", x)
        y = checks.coordinate("y", y)
        theta = checks.finite("theta", theta)
        x, y, theta = np.broadcast_arrays(x, y, theta)
        i = np.rint((x - self.x[0]) / self.step)
        j = np.rint((y - self.y[0]) / self.step)
        on = (i >= 0) & (i < self.x.size) & (j >= 0) & (j < self.y.size)
        t = np.arctan2(np.sin(theta), np.cos(theta))
        k = np.rint((t + math.pi) * self.n_theta / (2.0 * math.pi)).astype(np.int64) % self.n_theta
        return k, np.where(on, j, 0).astype(np.int64), np.where(on, i, 0).astype(np.int64), on

    def region_at(self, x, y, theta) -> np.ndarray:
        """Region of the cell nearest to each pose (x mm, y mm, theta rad; broadcast to shape S).

        Returns an int array of shape S: the region index, or -1 where the nearest cell is
        not regular or the position lies off the grid.
        """
        k, j, i, on = self._cell(x, y, theta)
        out = np.where(on, self.labels[k, j, i], -1)
        return out if out.ndim else int(out)

    def contains(self, region: int, x, y, theta) -> np.ndarray:
        """Whether the cell nearest to each pose lies in ``region`` (bool, shape S)."""
        if self.count == 0:
            raise ValueError("region must be a region index, but this grid has no regular cell")
        region = checks.integer("region", region, 0, self.count - 1)
        return np.asarray(self.region_at(x, y, theta)) == region

    def summary(self, top: int = 5) -> str:
        """A few lines: the count, the largest ``top`` volumes and signs, the comparison."""
        lines = [f"{self.arch} mode {self.mode}: {self.count} region(s) ({self.major().size} of >= 0.1 % "
                 f"of the volume) on {self.x.size}x{self.y.size}"
                 f"x{self.n_theta} cells (step {self.step:g} mm), regular volume "
                 f"{self.regular_volume:.6g} mm^2 rad"]
        for n in range(min(top, self.count)):
            mark = "  <- reference" if n == self.reference_region else ""
            lines.append(f"  region {n}: {self.volumes[n]:.6g} mm^2 rad, det A {'+' if self.signs[n] > 0 else '-'}"
                         f"{mark}")
        if self.count > top:
            lines.append(f"  ... {self.count - top} smaller region(s), {self.volumes[top:].sum():.6g} mm^2 rad")
        c = self.comparison()
        if c is None:
            lines.append(f"  reference {self.reference}: not a regular cell")
        else:
            lines.append(f"  reference {tuple(round(v, 6) for v in self.reference)} in region "
                         f"{self.reference_region}; same sign of det A: {c['same_sign_volume']:.6g}, "
                         f"its aspect {c['aspect_volume']:.6g}, difference {c['difference']:.6g} mm^2 rad "
                         f"({100 * c['relative_difference']:.3g} %, {c['other_regions']} other region(s))")
        return "\n".join(lines)


def _grid(design, step, n_theta, extent):
    step = checks.length("step", step)
    n_theta = checks.integer("n_theta", n_theta, 8, checks.N_THETA_MAX)
    if extent is None:
        extent = float(design.architecture.extent(design))
    extent = checks.length("extent", extent)
    half = math.ceil(extent / step - 0.5 - 1e-9)
    if 2 * half + 1 > checks.GRID_NODES_MAX:
        raise ValueError(f"step must give at most {checks.GRID_NODES_MAX} cells a side over the extent "
                         f"{extent:g} mm, i.e. step >= {2 * extent / (checks.GRID_NODES_MAX - 1):.3g} mm, got {step!r}")
    cells = (2 * half + 1) ** 2 * n_theta
    if cells > CELLS_MAX:
        raise ValueError(f"step and n_theta must give at most {CELLS_MAX:.0e} cells, got {cells:.3g} "
                         f"(step {step:g} mm, n_theta {n_theta}): take a larger step or fewer theta samples")
    xs = step * np.arange(-half, half + 1, dtype=float)
    th = -math.pi + 2.0 * math.pi * np.arange(n_theta) / n_theta
    return step, n_theta, xs, th


def _signs(design, mode, xs, th):
    """sign(det A) on the regular cells, 0 elsewhere; int8, shape (n_theta, ny, nx)."""
    n = xs.size
    out = np.zeros((th.size, n, n), dtype=np.int8)
    flat = out.reshape(-1)
    for start in range(0, flat.size, _CHUNK):
        idx = np.arange(start, min(start + _CHUNK, flat.size))
        k, rem = np.divmod(idx, n * n)
        j, i = np.divmod(rem, n)
        J = jacobians(design, xs[i], xs[j], th[k], mode)
        d = J.det_A
        with np.errstate(invalid="ignore"):
            ok = J.ik.reachable & np.isfinite(d) & (d != 0.0) & np.all(J.ik.m != 0.0, axis=-1)
        flat[idx] = np.where(ok, np.sign(np.nan_to_num(d)), 0).astype(np.int8)
    return out


def aspect_regions(design, mode: int, step: float = 10.0, n_theta: int = 72, extent=None,
                   reference=None) -> AspectRegions:
    """Count and measure the aspects (connected regular regions) of one working mode.

    Parameters
    ----------
    design : Design, RPRDesign or RRRDesign
    mode : int
        One working mode of the architecture (``design.architecture.modes``).
    step : float
        Cell width in x and y, mm (> 0; at most ``GRID_NODES_MAX`` cells a side and
        :data:`CELLS_MAX` cells in all).
    n_theta : int
        Theta samples on [-pi, pi), 8..``N_THETA_MAX``.
    extent : float, optional
        Half width of the square of positions, mm; default ``design.architecture.extent(design)``
        (a square that holds the whole workspace).
    reference : tuple (x, y, theta), optional
        A pose (mm, mm, rad) whose region is reported; default ``isotropic_pose(design)``,
        (0, 0, pi/3): the isotropic pose of the 3-PRR, the centred pose of the others.

    Returns
    -------
    AspectRegions

    Notes
    -----
    Memory is bounded: :func:`prr3.jacobians` is called on at most 2^17 poses at a time,
    and the grids kept are of int8 and int32 (5 bytes a cell; about 25 at the peak of the
    labelling).  Time is about 1 us a cell (2 cores).  See the module docstring for what
    a grid can and cannot resolve.
    """
    arch = architecture_of(design)
    modes = arch.check_mode(mode)
    if modes.size != 1:
        raise ValueError(f"mode must be one working mode of the {arch.name}, got {mode!r}")
    mode = int(modes.reshape(-1)[0])
    step, n_theta, xs, th = _grid(design, step, n_theta, extent)
    if reference is None:
        reference = isotropic_pose(design)
    try:
        ref = tuple(float(v) for v in reference)
    except (TypeError, ValueError):
        raise ValueError(f"reference must be a pose (x, y, theta) of three finite numbers, got {reference!r}") from None
    if len(ref) != 3 or not all(math.isfinite(v) for v in ref):
        raise ValueError(f"reference must be a pose (x, y, theta) of three finite numbers, got {reference!r}")
    sign = _signs(design, mode, xs, th)
    labels = label_periodic(sign)
    count = int(labels.max()) + 1 if labels.size else 0
    cell = step ** 2 * 2.0 * math.pi / n_theta
    sizes = np.bincount(labels[labels >= 0].ravel(), minlength=count)
    region_signs = np.zeros(count, dtype=np.int64)
    region_signs[labels[labels >= 0]] = sign[labels >= 0]
    res = AspectRegions(arch=arch.name, mode=mode, step=step, n_theta=n_theta, x=xs, y=xs.copy(), theta=th,
                        labels=labels, count=count, volumes=sizes * cell, signs=region_signs, reference=ref,
                        reference_region=None, reference_sign=None)
    r = res.region_at(*ref)
    if r < 0:
        return res
    return replace(res, reference_region=int(r), reference_sign=int(region_signs[r]))
