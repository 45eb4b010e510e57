"""Text on figures: labels placed clear of each other, and overlap checks.

:func:`text_overlaps` measures every text of a figure (after a layout pass,
without rasterising) and returns the pairs whose boxes overlap;
:func:`prr3.plotting.save_figure` uses it to refuse crowded figures.
:func:`upright_clabels` labels contour lines upright and drops labels that
would overlap or fall outside the workspace.  The private helpers place point
and part labels of :mod:`prr3.plotting.poseplot` at measured clear spots.

This module imports nothing else from prr3 (the lowest plotting layer).
"""
from __future__ import annotations

import numpy as np

__all__ = ["layout_renderer", "text_overlaps", "upright_clabels"]


def layout_renderer(fig):
    """A renderer of ``fig`` once its layout is done (a figure made with ``Figure()`` gets an Agg
    canvas first).  ``draw_without_rendering`` runs the layout (constrained layout, aspect,
    annotation positions) without rasterising, which is what text extents need."""
    fig = fig.get_figure(root=True)  # a SubFigure draws through its root figure
    if not hasattr(fig.canvas, "get_renderer"):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        FigureCanvasAgg(fig)          # attaches itself as fig.canvas
    fig.draw_without_rendering()
    return fig.canvas.get_renderer()


def text_overlaps(fig, pad: float = 0.0) -> list:
    """Pairs of visible, non-empty texts of ``fig`` whose window extents overlap.

    Every matplotlib Text (titles, axis and tick labels, annotations, legend
    entries, contour labels) is measured with ``Text.get_window_extent`` after a
    draw; two overlap when their boxes, each shrunk by ``pad`` pixels, share an
    area.

    Returns
    -------
    list of (str, str)   the two texts of each overlapping pair.
    """
    from matplotlib.text import Text
    renderer = layout_renderer(fig)
    hidden = set()
    for ax in fig.axes:
        # tick labels of ticks outside the view interval exist as Text objects but are not drawn
        for axis in (ax.xaxis, ax.yaxis):
            lo, hi = sorted(axis.get_view_interval())
            eps = 1e-9 * max(1.0, abs(hi - lo))
            for tick in axis.get_major_ticks() + axis.get_minor_ticks():
                if not lo - eps <= tick.get_loc() <= hi + eps:
                    hidden.update((id(tick.label1), id(tick.label2)))
    boxes = []
    for t in fig.findobj(Text):
        if id(t) in hidden or not t.get_visible() or not t.get_text().strip():
            continue
        ax = t.axes
        if t.get_clip_on() and ax is not None:
            # a text clipped away by its axes (e.g. a label outside the zoomed view) is not drawn
            bb = t.get_window_extent(renderer)
            if not ax.bbox.overlaps(bb):
                continue
        # the text itself (an Annotation's own extent would include its arrow)
        bb = Text.get_window_extent(t, renderer)
        if bb.width <= 0 or bb.height <= 0:
            continue
        boxes.append((t.get_text(), bb.x0 + pad, bb.y0 + pad, bb.x1 - pad, bb.y1 - pad))
    out = []
    for i in range(len(boxes)):
        for j in range(i + 1, len(boxes)):
            a, b = boxes[i], boxes[j]
            if min(a[3], b[3]) > max(a[1], b[1]) and min(a[4], b[4]) > max(a[2], b[2]):
                out.append((a[0], b[0]))
    return out


def _annotate_clear(ax, text, spots, **kw):
    """Annotate ``text`` at the first of ``spots`` (data coordinates) where its box overlaps no
    other text of the figure; at the spot of least overlap if there is none."""
    from matplotlib.text import Text
    r = layout_renderer(ax.figure)
    others = [Text.get_window_extent(t, r) for t in ax.figure.findobj(Text)
              if t.get_visible() and t.get_text().strip() and t.axes is ax]
    best, best_area = None, np.inf
    for p in spots:
        t = ax.annotate(text, p, ha="center", va="center", **kw)
        t.update_positions(r)            # an annotation's text is positioned only at draw time
        bb = Text.get_window_extent(t, r)
        area = 0.0
        for o in others:
            w = min(bb.x1, o.x1) - max(bb.x0, o.x0)
            h = min(bb.y1, o.y1) - max(bb.y0, o.y0)
            if w > 0 and h > 0:
                area += w * h
        t.remove()
        if area < best_area:
            best, best_area = p, area
        if area == 0.0:
            break
    return ax.annotate(text, best, ha="center", va="center", **kw)


def _place_labels(ax, items, segments, span: float, fontsize=9):
    """Label points clear of each other and of the drawn segments (greedy, deterministic).

    Each label (text, point, colour) goes at one of 16 directions around its point, at
    5 % of ``span`` (mm); the direction kept is the one farthest from every drawn
    segment (sampled), every point and every label already placed.
    """
    obst = [np.asarray(p, dtype=float) for _, p, _ in items]
    for a, b in segments:
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        obst += [a + t * (b - a) for t in np.linspace(0.0, 1.0, 15)]
    obst = np.array(obst)
    placed = []
    dirs = np.array([[np.cos(a), np.sin(a)] for a in np.linspace(0, 2 * np.pi, 16, endpoint=False)])
    r = 0.055 * span
    for text, p, col in items:
        p = np.asarray(p, dtype=float)
        best, score = None, -np.inf
        for d in dirs:
            q = p + r * d * np.array([1.0 + 0.4 * (len(text) > 8), 1.0])   # wide labels sit farther sideways
            pts = obst if not placed else np.vstack([obst, np.array(placed)])
            dist = np.min(np.hypot(*(pts - q).T))
            if len(placed):
                # labels repel each other more than lines do (their boxes are wide)
                dist = min(dist, 0.6 * np.min(np.hypot(*(np.array(placed) - q).T)))
            if dist > score + 1e-9:
                best, score = q, dist
        placed.append(best)
        ax.annotate(text, best, ha="center", va="center", fontsize=fontsize, color=col, zorder=7)


def _text_angle(v) -> float:
    """Angle (deg) of direction v for a text label, kept readable (in (-90, 90])."""
    a = float(np.degrees(np.arctan2(v[1], v[0])))
    if a > 90.0:
        a -= 180.0
    elif a <= -90.0:
        a += 180.0
    return a


def upright_clabels(ax, cs, fmt="%.1f", fontsize=7, keep=None, tidy: bool = True):
    """Label the level lines ``cs`` inline, every label upright (rotation in (-90, 90] deg).

    Call it after the axes' limits and aspect are final: a label's angle is that of
    its line on the screen, so labels placed before a change of limits or aspect can
    end up upside down ("0.1" read as "1.0").  Labels that would overlap an earlier one
    are dropped, and so are those at positions where ``keep(x, y)`` (mm) is False (e.g.
    outside the workspace, where the lines are clipped away).  ``tidy=False``: one
    inline pass only (upright, but neither checked for overlaps nor filtered): about
    twice as fast, for live views.
    """
    if not tidy:
        texts = ax.clabel(cs, fmt=fmt, fontsize=fontsize, inline=True, rightside_up=True)
        for t in texts:
            a = t.get_rotation() % 360.0
            if 90.0 < a <= 270.0:
                t.set_rotation(a - 180.0)
        return texts
    # first pass, not inline: where matplotlib would put the labels; drop those that would
    # overlap an earlier one (crowded corners), then label inline at the positions kept
    trial = ax.clabel(cs, fmt=fmt, fontsize=fontsize, inline=False, rightside_up=True)
    r = layout_renderer(ax.figure)
    kept, boxes = [], []
    for t in trial:
        bb = t.get_window_extent(r).expanded(1.15, 1.3)
        if keep is not None and not keep(*t.get_position()):
            continue
        if not any(bb.overlaps(b) for b in boxes):
            boxes.append(bb)
            kept.append(t.get_position())
    for t in list(cs.labelTexts):
        t.remove()
    cs.labelTexts.clear()
    cs.labelCValues.clear()
    texts = ax.clabel(cs, fmt=fmt, fontsize=fontsize, inline=True, rightside_up=True, manual=kept) if kept else []
    for t in texts:
        a = t.get_rotation() % 360.0
        if 90.0 < a <= 270.0:
            t.set_rotation(a - 180.0)
    return texts
