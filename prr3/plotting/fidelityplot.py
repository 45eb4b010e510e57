"""Figures of the fidelity pass: where and why our numbers differ from the paper's.

:func:`aspects_figure` (best 1/kappa restricted to one aspect, notebook 05),
:func:`edge_peak_figure` (a peak at a reachable arc's end that sampled theta
misses, notebook 06) and :func:`protocol_scan_figure` (which sampling protocols
reproduce Table 1, notebook 06).

Imports :mod:`prr3.plotting.labels`, :mod:`prr3.plotting.poseplot` and :mod:`prr3.plotting.lociplot` among
the plotting modules.
"""
from __future__ import annotations

import numpy as np

from ..arch.design import Design
from .placement import place_labels_clear, upright_clabels
from .lociplot import LEVELS, MATRIX_LABELS, _extend_one_ring, _inside_workspace, _zoom_box, true_boundary
from .poseplot import draw_base, sign_label

__all__ = ["aspects_figure", "edge_peak_figure", "protocol_scan_figure"]


def aspects_figure(design: Design, grid, aspect_opt, matrix: str = "A_bar", levels=LEVELS,
                   title: str | None = None, clip_regions: bool = True, across=None):
    """The aspect-restricted best 1/kappa of ``matrix``, one panel per mode, with the region where
    the unrestricted best lies across det A = 0 hatched.

    Positions the aspect cannot reach at all are grey; a legend under the panels says so.

    With ``across`` (the best over the other sign of det A at the same positions) the hatched region
    is {g > 0} for g = (best across det A = 0) - (best in the aspect), a continuous field; its edge is
    the zero level of g interpolated linearly between the grid nodes, a smooth curve.  At the nodes
    g > 0 is :meth:`AspectOptimum.other_side` whenever the unrestricted best that beats the aspect's
    lies on the other sign (not in another region of the aspect's sign).  Without ``across`` the
    edge runs midway between the nodes where ``other_side`` holds and the others (a staircase).

    Parameters
    ----------
    design : Design
    grid : prr3.PositionGrid           the positions of ``aspect_opt`` (shape grid.shape).
    aspect_opt : prr3.analysis.aspects.AspectOptimum
    matrix : {"A_bar", "B", "K_bar"}
    levels : labelled level lines.    title : figure title.
    clip_regions : bool
        Clip the hatched and grey regions to the workspace boundary too, not only the map
        (the default; False draws them on the reachable grid nodes and one ring beyond, which
        spills past the boundary).
    across : prr3.analysis.aspects.AspectOptimum, optional
        :func:`prr3.analysis.aspects.best_over_theta_in_aspect` at the same positions and modes
        with the opposite ``signs`` (the best over the other sign of det A).

    Returns
    -------
    (Figure, ndarray of Axes)
    """
    import matplotlib.pyplot as plt
    X, Y = grid.mesh()
    modes = aspect_opt.modes
    fig, axes = plt.subplots(1, len(modes), figsize=(4.4 * len(modes) + 1.0, 4.9), sharex=True, sharey=True,
                             squeeze=False, layout="constrained")
    axes = axes[0]
    cf = None
    reach = aspect_opt.reachable
    if across is not None and (tuple(across.modes) != tuple(modes)
                               or any(a != -s for a, s in zip(across.signs, aspect_opt.signs))
                               or np.shape(across.reachable) != np.shape(reach)):
        raise ValueError("across must hold the same modes at the same positions as aspect_opt, with the "
                         f"opposite signs of det A (got modes {across.modes}, signs {across.signs} against "
                         f"{aspect_opt.modes}, {aspect_opt.signs})")
    for k, (ax, mode) in enumerate(zip(axes, modes)):
        inside = aspect_opt.in_aspect[..., k]
        Z = np.ma.masked_invalid(_extend_one_ring(aspect_opt.value(matrix, mode), inside))
        cf = ax.contourf(X, Y, Z, levels=np.linspace(0, 1, 21), cmap="viridis", vmin=0, vmax=1)
        cs = ax.contour(X, Y, Z, levels=list(levels), colors="k", linewidths=0.6)
        edge = _across_margin(aspect_opt, across, matrix, mode)
        # one ring beyond the reachable nodes, so that the region clipped to the true boundary reaches it
        edge = np.ma.masked_invalid(_extend_one_ring(edge, reach))
        top = max(float(edge.max()) if edge.count() else 0.0, 0.0) + 1.0
        regions = [ax.contourf(X, Y, edge, levels=[0.0, top], colors="none", hatches=["////"]),
                   ax.contour(X, Y, edge, levels=[0.0], colors="w", linewidths=0.8)]
        out = reach & ~inside
        if out.any():
            regions.append(ax.contourf(X, Y, _extend_one_ring(out.astype(float), reach), levels=[0.5, 1.5],
                                       colors=["0.75"]))
        draw_base(ax, design, labels=False, color="w")
        true_boundary(ax, design, grid, reach, clip=(cf, cs) + (tuple(regions) if clip_regions else ()))
        ax.set_aspect("equal")
        ax.set_xlabel("x (mm)")
        sgn = ">" if aspect_opt.signs[k] > 0 else "<"
        ax.set_title(f"working mode {mode} ({sign_label(mode)}): aspect det A {sgn} 0")
        x0, x1, y0, y1 = _zoom_box(grid, reach)
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        upright_clabels(ax, cs, keep=_inside_workspace(design), avoid_lines=True)
    axes[0].set_ylabel("y (mm)")
    fig.colorbar(cf, ax=list(axes), shrink=0.85, label=f"best $1/\\kappa$({MATRIX_LABELS[matrix]}) in the aspect",
                 ticks=np.linspace(0, 1, 6))
    from matplotlib.patches import Patch
    fig.legend(handles=[Patch(facecolor="none", edgecolor="k", hatch="////", lw=0.0),
                        Patch(facecolor="0.75", edgecolor="none")],
               labels=["the unrestricted best lies across det A = 0", "positions the aspect does not reach"],
               loc="outside lower center", ncol=2, fontsize=8, frameon=False)
    if title is not None:
        fig.suptitle(title, fontsize=9)
    return fig, axes


def _across_margin(aspect_opt, across, matrix: str, mode: int, tol: float = 1e-9) -> np.ndarray:
    """The field whose positive part is hatched by :func:`aspects_figure`, on the grid nodes.

    With ``across``: g = (best across det A = 0) - (best in the aspect) - tol where both exist, +1 where
    only the other sign is reachable, -1 where only the aspect's sign is (continuous where both optima
    are, so its zero level is a smooth curve).  Without: +-1/2 on the nodes where ``other_side`` holds
    or not (its zero level runs midway between nodes).
    """
    if across is None:
        return aspect_opt.other_side(matrix, mode, tol).astype(float) - 0.5
    a, b = across.value(matrix, mode), aspect_opt.value(matrix, mode)
    fa, fb = np.isfinite(a), np.isfinite(b)
    return np.where(fa & fb, np.where(fa, a, 0.0) - np.where(fb, b, 0.0) - tol, np.where(fa, 1.0, -1.0))


def edge_peak_figure(design: Design, x0: float, y0: float, mode: int = 1, n_protocol: int = 24,
                     n_theta: int = 360):
    """1/kappa of A_bar and K_bar against theta at one position: the reachable arcs, the
    protocol's samples, the exact optima; the axes fitted to the reachable arcs.

    Returns
    -------
    (Figure, Axes)
    """
    import matplotlib.pyplot as plt
    from ..motion.jacobians import inverse_conditions
    from ..analysis.orientation import MATRICES, best_over_theta, reachable_theta_arcs
    arcs = reachable_theta_arcs(design, x0, y0)
    opt = best_over_theta(design, x0, y0, modes=mode, n_theta=n_theta, method="exact")
    fig, ax = plt.subplots(figsize=(7.5, 4.4), layout="constrained")
    colors = {"A_bar": "C0", "K_bar": "C1"}
    labels = {"A_bar": r"$1/\kappa(\bar{\mathbf{A}})$", "K_bar": r"$1/\kappa(\bar{\mathbf{K}})$"}
    wrap = lambda t: (t + np.pi) % (2 * np.pi) - np.pi   # noqa: E731
    lo, hi, top = np.inf, -np.inf, 0.0
    for j, (a, b) in enumerate(arcs):
        th = np.linspace(a + 1e-9, b - 1e-9, 1500)
        c = inverse_conditions(design, x0, y0, th, mode)
        for piece in (th <= np.pi, th > np.pi):      # an arc crossing theta = pi is drawn in two pieces
            if not piece.any():
                continue
            tp = np.degrees(wrap(th[piece]))
            for name in ("A_bar", "K_bar"):
                v = getattr(c, name)[piece]
                top = max(top, float(np.nanmax(v)))
                ax.plot(tp, v, color=colors[name], lw=1.5, label=labels[name] if j == 0 and piece[0] else None)
            ax.axvspan(tp.min(), tp.max(), color="0.9", zorder=0, label="reachable $\\theta$" if j == 0 and piece[0] else None)
            lo, hi = min(lo, tp.min()), max(hi, tp.max())
    samples = -np.pi + np.arange(n_protocol) * 2 * np.pi / n_protocol
    cs = inverse_conditions(design, x0, y0, samples, mode)
    ok = cs.reachable
    step = 360.0 / n_protocol
    optima = []   # (value, star, colour): labelled once the limits are final
    for name in ("A_bar", "K_bar"):
        ax.plot(np.degrees(samples[ok]), getattr(cs, name)[ok], "o", mfc="white", mec=colors[name], ms=5,
                label=f"{step:g}° samples (paper protocol)" if name == "A_bar" else None)
        q = MATRICES.index(name)
        tb, vb = float(opt.theta[0, q]), float(opt.best[0, q])
        ax.plot([np.degrees(tb)], [vb], "*", color=colors[name], mec="k", ms=12,
                label="exact optimum" if name == "A_bar" else None)
        optima.append((f"{vb:.3f}", (np.degrees(tb), vb), "k"))
        ax.axhline(np.nanmax(np.where(ok, getattr(cs, name), np.nan)), color=colors[name], ls=":", lw=1)
    pad = 0.04 * (hi - lo) + 2.0
    ax.set_xlim(lo - pad, hi + pad)
    ax.set_ylim(0, 1.25 * max(top, 1e-3))
    ax.set_xlabel(r"platform orientation $\theta$ (deg)")
    ax.set_ylabel(r"$1/\kappa$")
    ax.set_title(f"Working mode {mode} at P = ({x0:.0f}, {y0:.0f}) mm: the peak at an arc end that "
                 f"{step:g}° samples miss (dotted: best sample)", fontsize=9)
    ax.legend(loc="upper center", fontsize=8, ncol=3)
    # each optimum's value beside its star, clear of the curves, the dotted lines and the other label
    place_labels_clear(ax, optima, fontsize=8)
    return fig, ax


def protocol_scan_figure(scan, tol: float = 0.0005, near: float = 0.002):
    """Largest gap to the paper over the six Table-1 entries, for every protocol of a
    :class:`prr3.analysis.protocols.ProtocolScan` (unrestricted ones): one panel per grid (step, offset),
    theta step on x, phase on y.  Protocols within ``near`` are outlined.

    Returns
    -------
    (Figure, ndarray of Axes)
    """
    import matplotlib.pyplot as plt
    res = [r for r in scan.results if not r.protocol.aspect]
    grids = sorted({(r.protocol.grid_step, r.protocol.grid_offset) for r in res})
    fig, axes = plt.subplots(1, len(grids), figsize=(3.0 * len(grids) + 1.2, 3.8), sharey=True, squeeze=False,
                             layout="constrained")
    axes = axes[0]
    sc = None
    for ax, (h, off) in zip(axes, grids):
        rr = [r for r in res if (r.protocol.grid_step, r.protocol.grid_offset) == (h, off)]
        x = np.array([r.protocol.theta_step for r in rr])
        y = np.array([r.protocol.theta_phase for r in rr])
        g = np.array([r.max_gap() for r in rr])
        sc = ax.scatter(x, y, c=g, cmap="magma_r", vmin=0, vmax=0.02, s=14, marker="s")
        good = g <= near
        ax.scatter(x[good], y[good], facecolors="none", edgecolors="C2", s=60, lw=1.2)
        fit = g <= tol
        if fit.any():
            ax.scatter(x[fit], y[fit], marker="*", color="C0", s=80)
        ax.set_title(f"grid {h:g} mm, offset {off:g} step", fontsize=9)
        ax.set_xlabel(r"$\theta$ step (deg)")
        ax.set_xticks(sorted(set(x)))
        ax.tick_params(axis="x", labelsize=7)
    axes[0].set_ylabel(r"$\theta$ phase (deg)")
    fig.colorbar(sc, ax=list(axes), shrink=0.9, label="largest |index - paper| over the 6 entries")
    fig.suptitle(f"Which sampling protocols reproduce Table 1? (green circles: within {near:g}; "
                 f"within the paper's rounding {tol:g}: none)" if not any(r.max_gap() <= tol for r in res) else
                 f"Which sampling protocols reproduce Table 1? (stars: within {tol:g}; circles: within {near:g})",
                 fontsize=9)
    return fig, axes
