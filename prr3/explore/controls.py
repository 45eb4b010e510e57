"""The explorer's controls: sliders and menus of a design, a pose and a working mode, and the
boxes that lay them out on a wide or a narrow screen (ipywidgets).

The views of :mod:`prr3.explore.widgets` and the app (:mod:`prr3.explore.app`) build their
controls here, so that a control looks and ranges the same wherever it is shown.
"""
from __future__ import annotations

import math

import ipywidgets as w

from .. import checks
from ..arch.design import PAPER_DESIGN
from ..plotting import sign_label

__all__ = ["CONTROL_WIDTH", "DESIGN_STEP", "RANGE_LOW", "RANGE_HIGH", "control_layout", "mode_options",
           "design_ranges", "design_sliders", "position_sliders", "theta_slider", "mode_dropdown",
           "matrix_dropdown", "picture_box", "wrapping_box"]

_STYLE = {"description_width": "70px"}
#: Width of one control, px (at most the width of the screen).
CONTROL_WIDTH = 340
#: Design sliders run from this fraction of the architecture's default value ...
RANGE_LOW = 0.1
#: ... to this multiple of it (mm, within prr3.checks' length limits, widened to hold the value).
RANGE_HIGH = 2.5
#: Step of the design sliders, mm.
DESIGN_STEP = 5.0


def control_layout():
    """The layout of one control: CONTROL_WIDTH px wide, never wider than its container."""
    return w.Layout(width=f"{CONTROL_WIDTH}px", max_width="100%")


def mode_options(design=PAPER_DESIGN):
    """Dropdown options ``[("1 (+++)", 1), ...]`` of the design's working modes (3-PRR: eight)."""
    return [(f"{k} ({sign_label(k)})", k) for k in design.architecture.modes]


def _float(value, lo, hi, step, desc, fmt=".1f"):
    return w.FloatSlider(value=value, min=lo, max=hi, step=step, description=desc, readout_format=fmt,
                         continuous_update=False, style=_STYLE, layout=control_layout())


def design_ranges(design_class) -> dict:
    """Slider range ``{name: (lo, hi)}`` (mm) of each length parameter of a design class.

    From ``RANGE_LOW`` to ``RANGE_HIGH`` times the architecture's default value, rounded
    to the slider step and kept within :data:`prr3.checks.LENGTH_MIN` .. ``LENGTH_MAX``
    (3-PRR: R 20..500, r 10..250, l 20..500 mm).
    """
    defaults = design_class().parameters
    out = {}
    for name in design_class.parameter_names():
        v = float(defaults[name])
        lo = max(checks.LENGTH_MIN, DESIGN_STEP * round(RANGE_LOW * v / DESIGN_STEP))
        hi = min(checks.LENGTH_MAX, DESIGN_STEP * round(RANGE_HIGH * v / DESIGN_STEP))
        out[name] = (lo, hi)
    return out


def design_sliders(design):
    out = {}
    for name, (lo, hi) in design_ranges(type(design)).items():
        v = float(getattr(design, name))
        out[name] = _float(v, min(lo, v), max(hi, v), DESIGN_STEP, f"{name} (mm)")
    return out


def position_sliders(design, x, y):
    wd = design.architecture.extent(design)
    x, y = float(x), float(y)
    return {"x": _float(x, min(-wd, x), max(wd, x), 1.0, "x (mm)"),
            "y": _float(y, min(-wd, y), max(wd, y), 1.0, "y (mm)")}


def theta_slider(theta):
    """The orientation slider, in degrees (-180..180); the views convert to radians."""
    return _float(math.degrees(float(checks.angle("theta", theta))), -180.0, 180.0, 0.5, "\u03b8 (\u00b0)")


def mode_dropdown(design, mode):
    return w.Dropdown(options=mode_options(design), value=int(mode), description="mode", style=_STYLE,
                      layout=control_layout())


def matrix_dropdown(matrix):
    """The menu of the matrix a map shows: A_bar, B or K_bar."""
    return w.Dropdown(options=[("\u0100 (A_bar)", "A_bar"), ("B", "B"), ("K\u0304 (K_bar)", "K_bar")],
                      value=matrix, description="matrix", style=_STYLE, layout=control_layout())


def picture_box(image, text) -> w.VBox:
    """A picture with its text below: as wide as the picture, at most the width of the screen."""
    return w.VBox([image, text], layout=w.Layout(flex="0 1 auto", min_width="0", max_width="100%"))


def wrapping_box(children, **layout) -> w.Box:
    """A row of ``children`` that wraps onto the next line when the screen is too narrow."""
    return w.Box(children, layout=w.Layout(display="flex", flex_flow="row wrap", align_items="flex-start",
                                           max_width="100%", **layout))
