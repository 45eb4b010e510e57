"""The explorer: pure functions (prr3.explore.explorer) and the widgets driven by setting their values."""
from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

import prr3
from prr3.explore.explorer import (EXPLORER_N_THETA, EXPLORER_STEP, draw_map, draw_pose, empty_workspace,
                                   explorer_loci, pose_report, position_report)
from prr3.explore.widgets import MapExplorer, PoseExplorer, design_ranges, explorer, mode_options


def _texts(ax):
    return [t.get_text() for t in ax.texts]


def test_pose_report_matches_package(design):
    rep = pose_report(design, 30.0, -20.0, 1.2, 2)
    c = prr3.inverse_conditions(design, 30.0, -20.0, 1.2, 2)
    assert rep.reachable
    for k in ("A_bar", "B", "K_bar"):
        assert rep.inverse_condition[k] == pytest.approx(float(getattr(c, k)), abs=1e-15)
    assert rep.det_A == pytest.approx(float(prr3.jacobians(design, 30.0, -20.0, 1.2, 2).det_A))
    text = rep.text()
    assert "reachable" in text and f"1/kappa(A_bar) = {rep.inverse_condition['A_bar']:.4f}" in text
    far = pose_report(design, design.R + design.r + design.l, 0.0, 0.0, 1)
    assert not far.reachable and far.inverse_condition is None and "not reachable" in far.text()


def test_draw_pose_reachable_and_not(design):
    import matplotlib.pyplot as plt
    from prr3.plotting import draw_base
    fig, (a, b, c) = plt.subplots(1, 3)
    try:
        rep = draw_pose(a, design, 0.0, 0.0, math.pi / 3, 1)
        assert rep.reachable and rep.inverse_condition["A_bar"] == pytest.approx(1.0, abs=1e-9)
        assert len(a.lines) > 6  # base, sliders, legs, platform, P
        assert "\u0100 1.000" in a.get_title()
        rep = draw_pose(b, design, 1000.0, 0.0, 0.0, 1)
        assert not rep.reachable and "not reachable" in b.get_title()
        assert any("not reachable" in t for t in _texts(b))
        draw_base(c, design)
        assert len(b.lines) == len(c.lines) < len(a.lines)  # only the base: nothing drawn wrongly
    finally:
        plt.close(fig)


def test_explorer_loci_cached_and_equal_to_compute_loci(design):
    a = explorer_loci(design, 2)
    assert explorer_loci(design, 2) is a
    ref = prr3.compute_loci(design, grid=prr3.position_grid(design, step=EXPLORER_STEP), modes=(2,),
                            n_theta=EXPLORER_N_THETA)
    for k in ("A_bar", "B", "K_bar"):
        np.testing.assert_array_equal(a.value(k, 2), ref.value(k, 2))
    rep = position_report(a, "K_bar", 2, 0.0, 0.0)
    assert rep.reachable and rep.value == pytest.approx(1.0, abs=1e-6)
    assert rep.mean == pytest.approx(ref.mean("K_bar", 2))
    with pytest.raises(ValueError, match="matrix"):
        position_report(a, "A", 2, 0.0, 0.0)


def test_draw_map_marks_position(design):
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots()
    try:
        rep = draw_map(ax, explorer_loci(design, 1), "A_bar", 1, 40.0, 20.0)
        stars = [ln for ln in ax.lines if ln.get_marker() == "*"]
        assert len(stars) == 1 and list(stars[0].get_xdata()) == [40.0] and list(stars[0].get_ydata()) == [20.0]
        assert "mode 1" in ax.get_title() and "10 mm grid" in ax.get_title()
        assert rep.reachable and 0 < rep.value < 1
    finally:
        plt.close(fig)


def test_pose_explorer_driven_by_widget_values():
    v = PoseExplorer()
    assert set(v.controls) == {"x", "y", "theta", "mode", "R", "r", "l"}
    assert v.report.reachable and "1/kappa(A_bar) = 1.0000" in v.text
    assert v.png.startswith(b"\x89PNG") and v.image.value == v.png
    v.controls["x"].value = 40.0
    v.controls["mode"].value = 2
    assert v.report.x == 40.0 and v.report.mode == 2 and "mode 2 (\u2212++)" in v.text
    ref = prr3.inverse_conditions(prr3.PAPER_DESIGN, 40.0, 0.0, math.pi / 3, 2)
    assert f"1/kappa(B)     = {float(ref.B):.4f}" in v.text
    assert f"{float(ref.B):.4f}" in v.html.value
    ax = v.figure.axes[0]
    assert any(t == "$P$" for t in _texts(ax))
    # unreachable: said in words, in the text and in the picture
    v.set(x=float(v.controls["x"].max))
    assert not v.report.reachable and "not reachable" in v.text
    assert any("not reachable" in t for t in _texts(v.figure.axes[0]))
    # the design sliders change the design
    v.set(x=0.0, mode=1, l=250.0)
    assert v.report.design.l == 250.0 and v.report.reachable


def test_theta_shown_in_degrees_computed_in_radians():
    v = PoseExplorer()
    th = v.controls["theta"]
    assert (th.min, th.max) == (-180.0, 180.0) and "\u00b0" in th.description
    assert th.value == pytest.approx(60.0) and v.report.theta == math.pi / 3  # pi/3 rad, not 60 rad
    v.set(theta=75.0, x=20.0)
    assert v.report.theta == pytest.approx(5 * math.pi / 12, abs=1e-15) and v.report.reachable
    ref = prr3.inverse_conditions(prr3.PAPER_DESIGN, 20.0, 0.0, 5 * math.pi / 12, 1)
    assert v.report.inverse_condition["A_bar"] == pytest.approx(float(ref.A_bar), abs=1e-15)
    assert "theta = 1.309 rad (75.0 deg)" in v.text


def test_map_explorer_recomputes_on_design_change_only():
    v = MapExplorer()
    assert set(v.controls) == {"matrix", "mode", "x", "y", "R", "r", "l"}
    first = explorer_loci(prr3.PAPER_DESIGN, 1)
    assert "best 1/kappa(A_bar)" in v.text
    v.set(matrix="B")
    assert "best 1/kappa(B)" in v.text and explorer_loci(prr3.PAPER_DESIGN, 1) is first
    v.set(x=30.0, y=-10.0)
    star = [ln for ln in v.figure.axes[0].lines if ln.get_marker() == "*"][0]
    assert (star.get_xdata()[0], star.get_ydata()[0]) == (30.0, -10.0)
    v.set(l=220.0)
    assert "l = 220 mm" in v.figure.axes[0].get_title()
    assert v.report.mean == pytest.approx(explorer_loci(prr3.Design(200, 100, 220), 1).mean("B", 1))


def test_time_updates_measures_full_updates_and_restores_the_design():
    """``time_updates`` times n real updates (new designs, loci recomputed) and puts R back.

    How fast an update is belongs to ``benchmarks/explorer.py`` (a budget of 0.3 s on an
    unloaded machine), not to this suite, which must pass on a busy machine.
    """
    v = MapExplorer()
    R0 = v._controls["R"].value
    secs = v.time_updates(3)
    assert len(secs) == 3 and all(np.isfinite(t) and t > 0 for t in secs)
    assert v._controls["R"].value == R0
    assert f"R = {R0:g}, r" in v.figure.axes[0].get_title()  # the map is the design's again


def test_linked_views():
    box, pose, mp = explorer()
    mp.controls["x"].value = 12.0
    assert pose.controls["x"].value == 12.0 and pose.report.x == 12.0
    pose.controls["R"].value = 210.0
    assert mp.report.mean == pytest.approx(explorer_loci(prr3.Design(210, 100, 200), 1).mean("A_bar", 1))
    assert [o[1] for o in mode_options()] == list(range(1, 9))


def test_jupyterlab_widgets_extension_enabled():
    r = subprocess.run([sys.executable, "-m", "jupyter", "labextension", "list"], capture_output=True, text=True,
                       timeout=120)
    out = r.stdout + r.stderr
    line = next((ln for ln in out.splitlines() if "@jupyter-widgets/jupyterlab-manager" in ln), None)
    assert line is not None, f"ipywidgets' JupyterLab extension is not installed:\n{out}"
    assert "enabled" in line and "OK" in line, line


def test_clean_notebook_drops_widget_views_and_state():
    import nbformat
    from prr3.reproduce import WIDGET_VIEW, clean_notebook
    nb = nbformat.v4.new_notebook()
    nb.metadata["widgets"] = {"application/vnd.jupyter.widget-state+json": {"state": {"abc": {}}}}
    cell = nbformat.v4.new_code_cell("v.widget")
    cell.outputs = [nbformat.v4.new_output("execute_result", data={
        WIDGET_VIEW: {"model_id": "0123abcd", "version_major": 2, "version_minor": 0},
        "text/plain": "HBox(children=(...))"}, execution_count=1)]
    nb.cells.append(cell)
    clean_notebook(nb)
    assert "widgets" not in nb.metadata
    data = nb.cells[0].outputs[0]["data"]
    assert WIDGET_VIEW not in data and "JupyterLab" in data["text/plain"]


def test_views_serve_every_architecture():
    """The explorer's views take any architecture's design: its own length sliders and modes."""
    rrr = prr3.RRRDesign()
    pose = PoseExplorer(rrr, x=10.0, y=5.0, mode=2)
    assert {"l1", "l2"} <= set(pose.controls) and "l" not in pose.controls
    assert "q   = (" in pose.text and "rad" in pose.text
    assert [o[1] for o in mode_options(prr3.RPRDesign())] == [1]
    mp = MapExplorer(prr3.RPRDesign(), mode=1)
    mp.set(rho_max=90.0)  # rho_min = 100 >= rho_max: the view says so instead of failing
    assert mp.text.startswith("invalid design: rho_min must be smaller than rho_max")
    box, p2, m2 = explorer(rrr)
    p2.set(l1=160.0)
    assert m2.controls["l1"].value == 160.0 and m2.report is not None


def test_design_sliders_follow_the_architecture_defaults():
    """Each architecture's sliders are its own parameters, over 0.1 .. 2.5 times its defaults."""
    for cls in (prr3.Design, prr3.RPRDesign, prr3.RRRDesign):
        d = cls()
        ranges = design_ranges(cls)
        assert tuple(ranges) == cls.parameter_names()
        for name, (lo, hi) in ranges.items():
            v = getattr(d, name)
            assert lo == pytest.approx(0.1 * v, abs=2.5) and hi == pytest.approx(2.5 * v, abs=2.5)
            assert prr3.checks.LENGTH_MIN <= lo < v < hi <= prr3.checks.LENGTH_MAX
    assert design_ranges(prr3.Design) == {"R": (20.0, 500.0), "r": (10.0, 250.0), "l": (20.0, 500.0)}
    v = PoseExplorer(prr3.RRRDesign())
    assert (v.controls["l1"].min, v.controls["l1"].max) == (15.0, 375.0)


def test_empty_workspace_is_one_sentence():
    """R 400, r 20, l 20: no leg reaches the platform anywhere near O; the map says so in words."""
    d = prr3.Design(400.0, 20.0, 20.0)
    loci = explorer_loci(d, 1)
    assert not loci.reachable.any()
    # independent check: a leg of length 20 reaches only within 20 mm of its slider line, which is
    # R/2 = 200 mm from O, so C_i (20 mm from P) is reachable only for |OP| >= 160 mm, and then
    # another C_j is farther than 20 mm from its own line: nothing reachable
    assert not pose_report(d, 0.0, 0.0, 0.0, 1).reachable
    sentence = empty_workspace(loci)
    assert sentence.startswith("no position is reachable with this design: ")
    assert sentence.count(".") == 1 and sentence.endswith(".")
    assert empty_workspace(explorer_loci(prr3.PAPER_DESIGN, 1)) is None
    v = MapExplorer()
    v.set(R=400.0, r=20.0, l=20.0)
    assert v.text == sentence and "zero-size" not in v.text and "invalid" not in v.text
    assert any("no position is reachable" in t for t in _texts(v.figure.axes[0]))
    assert v.png.startswith(b"\x89PNG")
    v.set(l=200.0)  # a design that reaches again: back to a map
    assert v.report.reachable and v.report.note is None


def test_narrow_screen_layout():
    """The view's picture shrinks to the screen (max-width 100 %) and wraps under the controls."""
    v = MapExplorer()
    assert v.widget.layout.flex_flow == "row wrap"
    assert v.image.layout.max_width == "100%" and v.image.layout.height == "auto"
    assert all(c.layout.max_width == "100%" for c in v.controls.values())
    assert "pre-wrap" in v.html.value


def test_map_redrawn_on_its_last_axes_is_the_picture_of_a_new_view():
    """A map reuses the last map's axes and colour bar (no new ticks, no new bar): the PNG is byte
    for byte the one a new view of the same values draws, whatever came before it -- other designs,
    modes, matrices, positions, an empty workspace, an invalid design, another architecture."""
    def fresh(v):
        c = v.values()
        d = type(v.design)(**{n: c[n] for n in v.design.parameter_names()})
        return MapExplorer(d, x=c["x"], y=c["y"], mode=c["mode"], matrix=c["matrix"]).png

    v = MapExplorer()
    steps = [dict(R=230.0), dict(mode=2), dict(matrix="B"), dict(x=20.0, y=-15.0),
             dict(R=400.0, r=20.0, l=20.0), dict(l=200.0), dict(R=180.0, r=90.0)]
    for values in steps:
        before = v.figure
        v.set(**values)
        assert v.png == fresh(v), values
    assert v.figure is before  # the last steps were maps after maps: the figure was reused
    assert len(v.figure.axes) == 2  # the map and one colour bar
    rpr = MapExplorer(prr3.RPRDesign(), mode=1)
    rpr.set(rho_max=90.0)  # invalid (rho_min = 100): a sentence, on a new figure
    assert rpr.text.startswith("invalid design")
    rpr.set(rho_max=300.0)
    rpr.set(R=210.0)
    assert rpr.png == fresh(rpr)
