"""The interactive explorer: ipywidgets controls over :mod:`prr3.explore.explorer`.

Two views, each a block of controls beside a picture (an ``ipywidgets.Image``
holding the PNG of a matplotlib figure) and a text block (``ipywidgets.HTML``);
on a narrow screen the picture wraps under the controls and shrinks to the
screen's width.  Every control's change calls the view's plain ``refresh``
method, so tests drive a view by setting widget values, without a kernel or a
browser.  (The picture is an Image widget rather than an ``interactive``'s
Output widget: papermill/nbclient can stall on Output-widget capture while
executing a notebook, and the Image keeps no pyplot state.)

* :class:`PoseExplorer` -- sliders x, y, theta (shown in degrees; the computation
  takes radians), the working mode and the design's lengths (3-PRR: R, r, l; any
  architecture: its parameters); draws the manipulator and prints 1/kappa of
  A_bar, B, K_bar, det A and whether the pose is reachable.
* :class:`MapExplorer` -- the isoconditioning map of a chosen matrix and mode
  at the current design (recomputed when the design changes, cached
  otherwise), with the current position (x, y) marked.  In a kernel, the maps
  a next change is likely to ask for are computed while the view is idle
  (:meth:`MapExplorer.next_maps`, :mod:`prr3.explore.idle`).

:func:`explorer` shows both, their common controls linked.  After each update
the figure drawn, its PNG and the text shown are kept in ``.figure``, ``.png``
and ``.text``; ``.seconds`` is how long the update took.  A design the sliders
make invalid (e.g. rho_min >= rho_max) or whose workspace is empty is said so in
one sentence, in the picture and in the text.
"""
from __future__ import annotations

import functools
import html
import io
import math
import time

import ipywidgets as w
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..arch.design import PAPER_DESIGN
from .controls import (CONTROL_WIDTH, control_layout, design_ranges, design_sliders, matrix_dropdown,
                       mode_dropdown, mode_options, picture_box, position_sliders, theta_slider, wrapping_box)
from .explorer import (EXPLORER_N_THETA, EXPLORER_STEP, LIVE_BOUNDARY_STEP, draw_map, draw_pose, empty_workspace,
                       explorer_loci, prepare_map)
from .idle import IdleWork
from ..analysis.isotropy import ISOTROPIC_THETA
from ..analysis.orientation import MATRICES

__all__ = ["mode_options", "design_ranges", "PoseExplorer", "MapExplorer", "explorer", "control_layout",
           "CONTROL_WIDTH"]

#: The kernel's one queue of idle work: the map a user shows last prepares its neighbours
IDLE = IdleWork()


class _InvalidDesign(ValueError):
    """The control values make no design of the architecture (its own check refused them)."""


class _View:
    """Controls, an image of the figure and a text block; the controls' changes redraw both."""

    figure = None
    text = ""
    png = b""
    seconds = math.nan
    figsize = (5.4, 5.2)
    margins = dict(left=0.14, right=0.97, bottom=0.1, top=0.9)

    def _build(self, controls: dict):
        self._controls = controls
        px = int(self.figsize[0] * 96)
        # as wide as the figure on a wide screen, the screen's width on a narrow one
        self.image = w.Image(format="png", layout=w.Layout(width=f"{px}px", max_width="100%", height="auto"))
        self.html = w.HTML(layout=w.Layout(max_width=f"{px}px"))
        self.widget = wrapping_box([w.VBox(list(controls.values()), layout=w.Layout(max_width="100%")),
                                    picture_box(self.image, self.html)])
        for c in controls.values():
            c.observe(self._changed, names="value")
        self.refresh()

    def _changed(self, change):
        self.refresh()

    def _canvas(self):
        """A new figure and its axes to draw the next picture into."""
        fig = Figure(figsize=self.figsize, dpi=100)  # no layout engine: it costs ~50 ms a frame
        # an Agg canvas of its own: savefig would make a new one, and a new renderer, on every call, and a
        # renderer keeps the parsed mathtext and the text metrics of the titles and ticks drawn before
        FigureCanvasAgg(fig)
        fig.subplots_adjust(**self.margins)
        return fig, fig.add_subplot()

    @property
    def controls(self) -> dict:
        """The control widgets by parameter name."""
        return self._controls

    def values(self) -> dict:
        """The current control values by parameter name."""
        return {k: c.value for k, c in self._controls.items()}

    def set(self, **values):
        """Set control values (as a user would move the sliders); each change updates the view."""
        for k, v in values.items():
            self._controls[k].value = v
        return self

    def refresh(self):
        """Redraw from the current control values."""
        t0 = time.perf_counter()
        fig, ax = self._canvas()
        try:
            self.text = self.draw(ax, **self.values())
        except _InvalidDesign as e:  # sliders can make an invalid design (e.g. rho_min >= rho_max): say so
            ax.text(0.5, 0.5, f"invalid design:\n{e}", transform=ax.transAxes, ha="center", va="center",
                    wrap=True, color="C3")
            ax.set_axis_off()
            self.text = f"invalid design: {e}"
        buf = io.BytesIO()
        # the fastest zlib level: a live picture is encoded on every change and sent once
        fig.savefig(buf, format="png", dpi=fig.dpi, pil_kwargs={"compress_level": 1})
        self.figure, self.png = fig, buf.getvalue()
        self.image.value = self.png
        # pre-wrap: long lines wrap on a narrow screen instead of widening the page
        self.html.value = ("<pre style='font-size: 12px; line-height: 1.25; white-space: pre-wrap; "
                           f"overflow-wrap: break-word; margin: 4px 0'>{html.escape(self.text)}</pre>")
        self.seconds = time.perf_counter() - t0


class _DesignView(_View):
    """A view whose controls include the design's lengths (L follows sqrt(2) r unless set)."""

    def _init_design(self, design):
        self.design = design
        self._fixed_L = None if math.isclose(design.L, math.sqrt(2.0) * design.r) else design.L

    def _design_of(self, values: dict):
        """The design of the current control values (the other values are returned with it)."""
        names = self.design.parameter_names()
        kw = {n: values.pop(n) for n in names}
        try:
            design = type(self.design)(**kw, L=self._fixed_L)
        except ValueError as e:
            raise _InvalidDesign(str(e)) from None
        return design, values


class PoseExplorer(_DesignView):
    """View 1: the manipulator at a pose, with its conditioning numbers.

    Parameters
    ----------
    design : Design, RPRDesign or RRRDesign
        Initial lengths (L follows sqrt(2) r unless ``design.L`` differs).
    x, y : float      initial position of P, mm.   theta : float   rad (default pi/3).
    mode : int        initial working mode (of the design's architecture).

    The theta slider shows degrees (``controls["theta"].value`` and ``set(theta=..)`` are in
    degrees); the pose is computed in radians (``report.theta``).

    Attributes
    ----------
    widget : ipywidgets.HBox          display it in a notebook.
    figure : matplotlib Figure        the last drawing.   text : str   the last report shown.
    report : prr3.explore.explorer.PoseReport
    """

    def __init__(self, design=PAPER_DESIGN, x: float = 0.0, y: float = 0.0,
                 theta: float = ISOTROPIC_THETA, mode: int = 1):
        self._init_design(design)
        c = position_sliders(design, x, y)
        c["theta"] = theta_slider(theta)
        c["mode"] = mode_dropdown(design, mode)
        c.update(design_sliders(design))
        self._build(c)

    def draw(self, ax, **values) -> str:
        """Draw the pose for these values (x, y, theta, mode and the design's lengths) into ``ax``;
        return the text shown below it."""
        design, v = self._design_of(dict(values))
        self.report = draw_pose(ax, design, v["x"], v["y"], math.radians(v["theta"]), v["mode"])
        return self.report.text()


class MapExplorer(_DesignView):
    """View 2: the isoconditioning map of one matrix and mode, the current position marked.

    Parameters
    ----------
    design : any prr3 design;  x, y : float (mm);  mode : int;  matrix : {"A_bar", "B", "K_bar"}
    step : float     grid step, mm (default 10).   n_theta : int   coarse theta samples (default 36).
    prepare : bool   in an event loop (a kernel), compute the maps :meth:`next_maps` names while
                     the view is idle (:mod:`prr3.explore.idle`), so that they are drawn without computing.

    Attributes
    ----------
    widget, figure, text as :class:`PoseExplorer`; ``report`` a :class:`prr3.explore.explorer.PositionReport`;
    ``seconds`` the duration of the last update (loci, drawing and rendering included).
    """

    figsize = (5.8, 5.0)
    margins = dict(left=0.13, right=0.99, bottom=0.1, top=0.88)

    def __init__(self, design=PAPER_DESIGN, x: float = 0.0, y: float = 0.0, mode: int = 1,
                 matrix: str = "A_bar", step: float = EXPLORER_STEP, n_theta: int = EXPLORER_N_THETA,
                 prepare: bool = True):
        if matrix not in MATRICES:
            raise ValueError(f"matrix must be one of {', '.join(MATRICES)}, got {matrix!r}")
        self._init_design(design)
        self.step, self.n_theta, self.prepare = float(step), int(n_theta), bool(prepare)
        c = {"matrix": matrix_dropdown(matrix),
             "mode": mode_dropdown(design, mode)}
        c.update(position_sliders(design, x, y))
        c.update(design_sliders(design))
        self._build(c)

    def time_updates(self, n: int = 5, dR: float = 5.0) -> list:
        """Seconds of ``n`` updates after design changes (R += dR each time; the loci are recomputed).

        Each is one full update as a user gets it: the loci of the mode on the
        whole grid, the map drawn and rendered to PNG.  R is put back afterwards
        (from the cache).  Make one update first if numba has not compiled yet
        (constructing the view does).
        """
        R0 = self._controls["R"].value
        out = []
        try:
            for k in range(1, int(n) + 1):
                self._controls["R"].value = R0 + k * dR
                out.append(self.seconds)
        finally:
            self._controls["R"].value = R0
        return out

    _frame = None  # (figure, axes) of the last map, whose axes and colour bar the next one reuses

    def _loci(self, values: dict):
        """The loci of these control values (cached by design and mode), and the values left."""
        design, v = self._design_of(dict(values))
        return explorer_loci(design, v["mode"], step=self.step, n_theta=self.n_theta), v

    def _canvas(self):
        # a new figure costs its axes' ticks and the colour bar again (about a quarter of an update):
        # the last map's are reused when the next picture is a map too (not a sentence)
        frame, self._frame = self._frame, None
        try:
            is_map = frame is not None and empty_workspace(self._loci(self.values())[0]) is None
        except _InvalidDesign:
            is_map = False
        if not is_map:
            return super()._canvas()
        fig, ax = frame
        for kind in ("collections", "lines", "texts", "patches"):  # a contour set takes its labels along
            for art in list(getattr(ax, kind)):
                art.remove()
        # back to the position before the last drawing fitted the axes to its aspect ratio: the level
        # labels are placed in screen space, as on a new figure
        ax.set_position(ax.get_position(original=True), which="active")
        return fig, ax

    _last_step = None  # (design parameter, +1 or -1) of the last change of a design slider

    def _changed(self, change):
        name = next((n for n, c in self._controls.items() if c is change["owner"]), None)
        if name in self.design.parameter_names() and change["new"] != change["old"]:
            self._last_step = (name, 1 if change["new"] > change["old"] else -1)
        super()._changed(change)

    def refresh(self):
        super().refresh()
        if not self.prepare:
            return
        # in a kernel, while the user looks at this map: the ones a next change may ask for, each in
        # two short tasks (the loci, then the boundary): a change that comes in waits for one of them
        IDLE.replace(task for d, m in self.next_maps()
                     for task in (functools.partial(explorer_loci, d, m, self.step, self.n_theta),
                                  functools.partial(prepare_map, d, m, self.step, self.n_theta)))

    def next_maps(self):
        """(design, mode) of the maps a user is likely to ask for next, likeliest first.

        One more step of the design slider moved last, in the same direction; the two nearest
        other modes; one step of each design slider either way; the design's other modes.
        Designs the sliders cannot reach or that are invalid are left out.  A generator: idle
        work takes one at a time.
        """
        values = self.values()
        try:
            design, v = self._design_of(dict(values))
        except _InvalidDesign:
            return
        mode = v["mode"]
        steps = [(n, s) for n in design.parameter_names() for s in (1, -1)]
        if self._last_step in steps:
            steps.remove(self._last_step)
            yield from self._stepped(values, *self._last_step)
        modes = sorted((m for m in design.architecture.modes if m != mode), key=lambda m: (abs(m - mode), m))
        for m in modes[:2]:
            yield design, m
        for n, s in steps:
            yield from self._stepped(values, n, s)
        for m in modes[2:]:
            yield design, m

    def _stepped(self, values, name, sign):
        c = self._controls[name]
        value = c.value + sign * c.step
        if c.min <= value <= c.max:
            try:
                design, v = self._design_of({**values, name: value})
            except _InvalidDesign:
                return
            yield design, v["mode"]

    def draw(self, ax, **values) -> str:
        """Draw the map for these values (matrix, mode, x, y and the design's lengths) into ``ax``
        (loci cached by design); return the text."""
        loci, v = self._loci(values)
        has_bar = len(ax.figure.axes) > 1  # a reused map's colour bar (the same colours and 0..1 scale)
        self.report = draw_map(ax, loci, v["matrix"], v["mode"], v["x"], v["y"], colorbar=not has_bar,
                               boundary_step=LIVE_BOUNDARY_STEP)
        if self.report.note is None:
            self._frame = (ax.figure, ax)
        return self.report.text()


def explorer(design=PAPER_DESIGN, x: float = 0.0, y: float = 0.0, theta: float = ISOTROPIC_THETA,
             mode: int = 1, matrix: str = "A_bar"):
    """Both views, one above the other, x, y, mode and the design's lengths linked between them.

    Returns
    -------
    (ipywidgets.VBox, PoseExplorer, MapExplorer)
    """
    pose = PoseExplorer(design, x, y, theta, mode)
    mp = MapExplorer(design, x, y, mode, matrix)
    for k in ("x", "y", "mode") + design.parameter_names():
        w.link((pose.controls[k], "value"), (mp.controls[k], "value"))
    return w.VBox([pose.widget, mp.widget], layout=w.Layout(max_width="100%")), pose, mp
