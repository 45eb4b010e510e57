"""Isoconditioning loci maps and the workspace boundary drawn over them.

:func:`plot_loci` draws one map (filled 1/kappa, labelled level lines, the base,
the exact workspace boundary of :mod:`prr3.analysis.boundary` with the map clipped to it,
the axes zoomed onto the workspace); :func:`loci_figure` puts one panel per
working mode; :func:`plot_region` shades a set of grid positions the same way.
The private helpers (zoom box, cached boundary curves, label filter, one-ring
extension of a map past the reachable nodes) are shared with
:mod:`prr3.plotting.fidelityplot`.

Imports :mod:`prr3.plotting.labels` and :mod:`prr3.plotting.poseplot` among the plotting modules.
"""
from __future__ import annotations

import functools

import numpy as np

from ..arch.design import Design
from .placement import upright_clabels
from .poseplot import draw_base, sign_label

__all__ = ["LEVELS", "MATRIX_LABELS", "true_boundary", "boundary_for_view", "plot_loci", "label_loci", "plot_region",
           "loci_figure", "design_title"]

#: How the matrices are written in titles and colour-bar labels (mathtext).
MATRIX_LABELS = {"A_bar": r"$\bar{\mathbf{A}}$", "B": r"$\mathbf{B}$", "K_bar": r"$\bar{\mathbf{K}}$"}

#: Default contour levels of 1/kappa for the isoconditioning maps.
LEVELS = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9)


def design_title(prefix: str, design) -> str:
    """A figure title naming the design after ``prefix``.

    3-PRR (the paper's chapters): ``"<prefix>, r = 100, R = 200, l = 200 mm"`` on one line.
    Another architecture: ``"<prefix>"`` and, on a second line, ``"3-RRR: R = 200, r = 100,
    l1 = 150, l2 = 150 mm"`` (its parameters in order, ``L`` left out), so that the title fits
    over a single panel.
    """
    if design.ARCH == "3-PRR":
        return f"{prefix}, r = {design.r:g}, R = {design.R:g}, l = {design.l:g} mm"
    pars = ", ".join(f"{n} = {getattr(design, n):g}" for n in design.parameter_names())
    return f"{prefix}\n{design.ARCH}: {pars} mm"


def _zoom_box(grid, reachable, pad: float = 0.06):
    """(xmin, xmax, ymin, ymax): the reachable grid positions' bounding box, padded by ``pad`` of its size."""
    X, Y = grid.mesh()
    xs, ys = X[reachable], Y[reachable]
    w = max(np.ptp(xs), np.ptp(ys), grid.step)
    m = pad * w + grid.step
    return (float(xs.min() - m), float(xs.max() + m), float(ys.min() - m), float(ys.max() + m))


def _zoom_to_workspace(ax, loci, pad: float = 0.06):
    """Axis limits: the reachable grid positions' bounding box, padded by ``pad`` of its size."""
    if not loci.reachable.any():
        return
    x0, x1, y0, y1 = _zoom_box(loci.grid, loci.reachable, pad)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)


#: mm between the nodes the workspace boundary is traced on (figures; a live view may pass more)
BOUNDARY_STEP = 2.0


@functools.lru_cache(maxsize=32)  # a live view prepares a dozen designs ahead
def _boundary(design: Design, extent: tuple, step: float = BOUNDARY_STEP):
    from ..analysis.boundary import boundary_curves
    return boundary_curves(design, extent=extent, step=step)


def boundary_for_view(design: Design, grid, reachable, step: float = BOUNDARY_STEP):
    """The exact boundary curves :func:`true_boundary` draws over the zoomed view of ``grid``
    (cached by design, view and step), or None where the architecture has no exact boundary.

    Returns
    -------
    list of (n, 2) arrays (mm) or None
    """
    if not _has_exact_boundary(design):
        return None
    box = _zoom_box(grid, reachable)
    # a little beyond the view so that the contour closes
    return _boundary(design, tuple(round(v, 6) for v in (box[0] - 20, box[1] + 20, box[2] - 20, box[3] + 20)),
                     float(step))


def true_boundary(ax, design: Design, grid, reachable, color="0.2", lw=1.2, clip=(), step: float = BOUNDARY_STEP):
    """Draw the exact workspace boundary (:func:`prr3.analysis.boundary.boundary_curves`, traced on a
    ``step`` mm grid) over the zoomed view of ``grid`` and clip the artists ``clip`` (e.g. a filled
    contour) to the region inside it.

    Returns the boundary's Line2D list.
    """
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path as MPath
    curves = boundary_for_view(design, grid, reachable, step)
    if curves is None:  # the edge of the reachable grid nodes, as a contour
        X, Y = grid.mesh()
        return ax.contour(X, Y, np.asarray(reachable, dtype=float), levels=[0.5], colors=color, linewidths=lw)
    lines = []
    polys = []
    for c in curves:
        lines += ax.plot(c[:, 0], c[:, 1], color=color, lw=lw, zorder=4)
        if len(c) > 3 and np.allclose(c[0], c[-1]):
            polys.append(c)
    if polys and clip:
        verts = np.concatenate(polys)
        codes = np.concatenate([[MPath.MOVETO] + [MPath.LINETO] * (len(p) - 2) + [MPath.CLOSEPOLY] for p in polys])
        patch = PathPatch(MPath(verts, codes), transform=ax.transData, fc="none", ec="none")
        # a clip path, not data: add_patch would also widen the data limits by the path's Bezier
        # extents (30 ms a live map), and every caller sets the limits itself
        ax.add_artist(patch)
        for art in clip:
            art.set_clip_path(patch)
    return lines


def _has_exact_boundary(design) -> bool:
    from ..analysis.boundary import EXACT_MARGINS
    return design.ARCH in EXACT_MARGINS


def _inside_workspace(design, clearance: float = 6.0):
    """keep(x, y): the point lies at least about ``clearance`` mm inside the workspace boundary
    (None, keep every label, where the architecture's boundary is not known in closed form).
    x, y may be arrays (mm); the result is a bool array of their shape (0-d for scalars)."""
    from ..analysis.boundary import EXACT_MARGINS
    from ..analysis.singularities import _reach_kind, workspace_margin
    margin = EXACT_MARGINS.get(design.ARCH)
    if margin is None:
        return None
    if _reach_kind(design) != "distance":  # the exact margin is in mm^2 there: the sampled one is in mm
        return lambda x, y: np.asarray(workspace_margin(design, x, y) >= clearance)
    return lambda x, y: np.asarray(margin(design, x, y) >= clearance)


def _extend_one_ring(Z, reach):
    """Z with the unreachable nodes next to the workspace given their reachable neighbours' mean,
    so that a filled map clipped to the true boundary has no gap at the edge."""
    from ..analysis.quadrature import _fill_from_neighbours
    return _fill_from_neighbours(np.nan_to_num(Z), reach)


def plot_loci(ax, loci, matrix: str, mode: int, levels=LEVELS, cmap="viridis", boundary: bool = True,
              base: bool = True, colorbar: bool = True, title: str | None = None, fmt="%.1f",
              mark_best: bool = False, tidy_labels: bool = True, labels: bool = True,
              boundary_step: float = BOUNDARY_STEP):
    """Isoconditioning map of ``matrix`` in ``mode``: filled 1/kappa, labelled level lines,
    the workspace boundary and the base triangle; the axes are
    zoomed onto the workspace.

    Parameters
    ----------
    loci : prr3.Loci
    matrix : {"A_bar", "B", "K_bar"}
    mode : int      working mode, one of ``loci.modes``.
    levels : sequence of float   labelled level lines of 1/kappa.
    mark_best : bool
        Mark the grid position with the largest value (the first one in row-major
        order if several tie) with a white star.
    tidy_labels : bool
        Drop level labels that would overlap each other or a drawn line (base, boundary, star) or
        fall outside the workspace (:func:`label_loci`); False for live views (one labelling pass).
    labels : bool
        Label the level lines now (after the colour bar).  False leaves them to
        :func:`label_loci`, for a caller that changes the figure's layout afterwards
        (more panels, a shared colour bar, a title).
    boundary_step : float
        mm between the nodes the workspace boundary is traced on (default 2; the live explorer's
        map, redrawn on every change, uses a coarser one).

    The filled map is clipped to the exact workspace boundary (:mod:`prr3.analysis.boundary`),
    which is drawn instead of the edge of the reachable grid nodes.

    Returns
    -------
    (QuadContourSet, QuadContourSet)   the filled map and the level lines.
    """
    X, Y = loci.grid.mesh()
    Z = loci.value(matrix, mode)
    exact = boundary and _has_exact_boundary(loci.design)
    Zm = np.ma.masked_invalid(_extend_one_ring(Z, loci.reachable) if exact else Z)
    cf = ax.contourf(X, Y, Zm, levels=np.linspace(0, 1, 21), cmap=cmap, vmin=0, vmax=1)
    cs = ax.contour(X, Y, Zm, levels=list(levels), colors="k", linewidths=0.6)
    if base:
        draw_base(ax, loci.design, labels=False, color="w")
    if boundary:
        true_boundary(ax, loci.design, loci.grid, loci.reachable, clip=(cf, cs), step=boundary_step)
    if mark_best and np.isfinite(Z).any():
        k = int(np.nanargmax(Z))
        ax.plot([X.flat[k]], [Y.flat[k]], "*", color="w", mec="k", mew=0.6, ms=10, zorder=5)
    _zoom_to_workspace(ax, loci)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    if title is not None:
        ax.set_title(title)
    if colorbar:
        ax.figure.colorbar(cf, ax=ax, shrink=0.85, label="best $1/\\kappa$ over $\\theta$",
                           ticks=np.linspace(0, 1, 6))
    if labels:
        label_loci(ax, loci, cs, fmt=fmt, boundary=boundary, tidy=tidy_labels)
    return cf, cs


def label_loci(ax, loci, cs, fmt="%.1f", boundary: bool = True, tidy: bool = True):
    """Label the level lines ``cs`` of a map drawn by :func:`plot_loci` (upright, inline).

    With ``tidy`` (:func:`prr3.plotting.placement.upright_clabels`), labels that would overlap
    another, fall outside the workspace (``boundary``) or lie over a drawn line (the base
    triangle, the workspace boundary, the best position's star) are dropped.  Call it once the
    figure's layout is final (colour bars, titles, the other panels): labels are placed and
    checked in display coordinates, and a later layout change rescales the map under them.

    Returns
    -------
    list of Text   the labels kept.
    """
    return upright_clabels(ax, cs, fmt, keep=_inside_workspace(loci.design) if boundary else None, tidy=tidy,
                           avoid_lines=tidy)


def plot_region(ax, loci, mask, color="C3", label: str | None = None, boundary: bool = True,
                base: bool = True):
    """Shade the grid positions where ``mask`` is True (e.g. where an optimum is at an arc end).

    Parameters
    ----------
    loci : prr3.Loci        gives the grid, the workspace and the design.
    mask : ndarray of bool, shape ``loci.grid.shape``
    color : matplotlib colour of the shaded cells.
    label : str, optional   legend entry for the shaded region.

    Returns
    -------
    matplotlib.collections.QuadMesh
    """
    mask = np.asarray(mask, dtype=bool)
    if mask.shape != loci.grid.shape:
        raise ValueError(f"mask must have the grid's shape {loci.grid.shape}, got {mask.shape}")
    import matplotlib.colors as mcolors
    X, Y = loci.grid.mesh()
    inside = np.where(loci.reachable, 0.0, np.nan)
    inside[mask & loci.reachable] = 1.0
    if boundary and _has_exact_boundary(loci.design):
        # cells beyond the reachable nodes take their neighbours' shade, then are clipped to the boundary
        ext = _extend_one_ring(inside, loci.reachable)
        inside = np.where(np.isfinite(ext), np.round(ext), np.nan)
    cmap = mcolors.ListedColormap(["0.92", color])
    qm = ax.pcolormesh(X, Y, np.ma.masked_invalid(inside), cmap=cmap, vmin=0, vmax=1, shading="nearest")
    if boundary:
        true_boundary(ax, loci.design, loci.grid, loci.reachable, clip=(qm,))
    if base:
        draw_base(ax, loci.design, labels=False, color="0.35")
    if label is not None:
        import matplotlib.patches as mpatches
        ax.legend(handles=[mpatches.Patch(color=color, label=label)], loc="upper right", fontsize=8)
    _zoom_to_workspace(ax, loci)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    return qm


def loci_figure(loci, matrix: str, modes=(1, 2), levels=LEVELS, title: str | None = None,
                mark_best: bool = True, panel_size: float = 4.2):
    """One panel per working mode of the isoconditioning map of ``matrix``, sharing a colour bar.

    Parameters
    ----------
    loci : prr3.Loci            must contain every mode of ``modes``.
    matrix : {"A_bar", "B", "K_bar"}
    modes : sequence of int     one panel each, left to right.
    levels : sequence of float  labelled level lines of 1/kappa.
    title : str, optional       figure title (suptitle).
    mark_best : bool            star the best grid position of each panel.
    panel_size : float          panel width in inches.

    Returns
    -------
    (Figure, ndarray of Axes)
    """
    import matplotlib.pyplot as plt
    modes = tuple(int(m) for m in modes)
    missing = [m for m in modes if m not in loci.modes]
    if missing:
        raise ValueError(f"modes {missing} are not in the loci (computed for {loci.modes})")
    fig, axes = plt.subplots(1, len(modes), figsize=(panel_size * len(modes) + 1.0, panel_size + 0.4),
                             sharex=True, sharey=True, squeeze=False, layout="constrained")
    axes = axes[0]
    drawn = []
    for ax, mode in zip(axes, modes):
        drawn.append(plot_loci(ax, loci, matrix, mode, levels=levels, colorbar=False, mark_best=mark_best,
                               title=f"working mode {mode} ({sign_label(mode)})", labels=False))
    cf = drawn[-1][0]
    for ax in axes[1:]:
        ax.set_ylabel("")
    label = MATRIX_LABELS.get(matrix, matrix)
    fig.colorbar(cf, ax=list(axes), shrink=0.9, label=f"best $1/\\kappa$({label}) over $\\theta$",
                 ticks=np.linspace(0, 1, 6))
    if title is not None:
        fig.suptitle(title)
    for ax, (_, cs) in zip(axes, drawn):   # the layout is final: label the level lines
        label_loci(ax, loci, cs)
    return fig, axes
