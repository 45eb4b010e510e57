"""Chapters 01 (kinematics) and 02 (singularities) for every architecture: the package functions
they call (prr3.analysis.legs, the additions to prr3.analysis.singularities, the drawing of any
architecture with its parts named).

Each check is independent of the code it tests: legs from the designs' own lengths, slacks
against orientation_margin, singularities against det A and the leg axes.
"""
import dataclasses
import math

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest

import prr3
from prr3.analysis.legs import first_well_conditioned, leg_closure, m_unit
from prr3.analysis.singularities import (arc_start_pose, first_restricted_position, leg_slacks,
                                         parallel_singularity_example, parallel_singularity_on_line,
                                         serial_clearance)
from prr3.plotting import draw_leg_axes, text_overlaps
from prr3.plotting.sketch import annotate_clear_corner, draw_architecture, pose_segments

DESIGNS = {"3-PRR": prr3.Design(), "3-RPR": prr3.RPRDesign(), "3-RRR": prr3.RRRDesign(),
           "3-RRR l1=160": prr3.RRRDesign(l1=160.0)}
POSE = {"3-PRR": (30.0, 20.0, 0.4), "3-RPR": (10.0, 6.0, math.pi / 3 + 0.1), "3-RRR": (30.0, 20.0, 0.4),
        "3-RRR l1=160": (30.0, 20.0, 0.4)}


@pytest.fixture(params=list(DESIGNS), ids=list(DESIGNS))
def case(request):
    return request.param, DESIGNS[request.param], POSE[request.param]


def _leg_lengths(design, ik):
    """(|A_i B_i|, |B_i C_i|) each leg must have, from the design's parameters and q."""
    if design.ARCH == "3-PRR":
        return np.abs(ik.q), np.full(3, design.l)
    if design.ARCH == "3-RPR":
        return np.zeros(3), ik.q
    return np.full(3, design.l1), np.full(3, design.l2)


def test_leg_closure_holds_in_every_mode(case):
    _, design, pose = case
    for mode in design.architecture.modes:
        ik = prr3.inverse_kinematics(design, *pose, mode)
        assert bool(ik.reachable)
        lc = leg_closure(ik)
        assert lc.holds(1e-9 * design.R)
        ab, bc = _leg_lengths(design, ik)
        np.testing.assert_allclose(lc.AB, ab, atol=1e-9 * design.R)
        np.testing.assert_allclose(lc.BC, bc, atol=1e-9 * design.R)
        np.testing.assert_allclose(lc.AC, np.linalg.norm(ik.C - design.A, axis=-1), atol=1e-12 * design.R)


def test_leg_closure_detects_a_wrong_joint_coordinate(case):
    _, design, pose = case
    ik = prr3.inverse_kinematics(design, *pose, 1)
    bad = dataclasses.replace(ik, q=ik.q + np.array([0.0, 1e-3, 0.0]))
    lc = leg_closure(bad)
    assert not lc.holds(1e-9 * design.R)
    assert lc.B_error[0] < 1e-9 * design.R and (lc.B_error[1] > 1e-6 or abs(lc.length_error[1]) > 1e-6)
    unreachable = prr3.inverse_kinematics(design, 5 * design.R, 0.0, 0.0, 1)
    assert not leg_closure(unreachable).holds(1.0)   # NaN legs never "hold"


def test_m_unit():
    assert m_unit(DESIGNS["3-PRR"]) == "mm" and m_unit(DESIGNS["3-RPR"]) == "mm"
    assert m_unit(DESIGNS["3-RRR"]) == "mm^2"


def test_serial_clearance(case):
    name, design, pose = case
    ik = prr3.inverse_kinematics(design, *pose, 1)
    c = serial_clearance(design, *pose, 1)
    assert c.shape == ()
    if name == "3-RPR":
        assert c == np.inf
    else:
        scale = design.l if name == "3-PRR" else design.l1 * design.l2
        assert c == pytest.approx(np.min(np.abs(ik.m)) / scale, rel=1e-12)
        x, y, arcs = first_restricted_position(design, np.radians(-60.0))
        th = arc_start_pose(design, x, y, arcs[0, 0], 1)
        assert float(serial_clearance(design, x, y, th, 1)) < 1e-6
    assert np.isnan(serial_clearance(design, 5 * design.R, 0.0, 0.0, 1))
    batch = serial_clearance(design, np.array([pose[0], 5 * design.R]), pose[1], pose[2], 1)
    assert batch.shape == (2,) and np.isfinite(batch[0]) | np.isinf(batch[0]) and np.isnan(batch[1])


def test_first_well_conditioned():
    R = 200.0
    cands = [(0.15 * R, 0.10 * R, 0.4), (0.05 * R, 0.03 * R, math.pi / 3 + 0.1), (0.0, 0.0, math.pi / 3)]
    assert first_well_conditioned(DESIGNS["3-PRR"], cands) == cands[0]
    assert first_well_conditioned(DESIGNS["3-RRR"], cands) == cands[0]
    # the 3-RPR cannot reach the first candidate (a leg beyond rho_max... or below rho_min)
    assert not bool(prr3.inverse_kinematics(DESIGNS["3-RPR"], *cands[0], 1).reachable)
    assert first_well_conditioned(DESIGNS["3-RPR"], cands) == cands[1]
    with pytest.raises(ValueError, match="no candidate"):
        first_well_conditioned(DESIGNS["3-PRR"], [(900.0, 0.0, 0.0)])
    # a margin no pose meets: every |m_i| <= its scale
    with pytest.raises(ValueError):
        first_well_conditioned(DESIGNS["3-RRR"], cands, margin=1.0)


def test_leg_slacks_min_is_orientation_margin(case):
    _, design, _ = case
    rng = np.random.default_rng(3)
    span = design.architecture.extent(design)
    x, y = rng.uniform(-span, span, (2, 5, 7))
    th = rng.uniform(-np.pi, np.pi, (5, 7))
    s = leg_slacks(design, x, y, th)
    assert s.shape == (5, 7, 3)
    np.testing.assert_array_equal(np.min(s, axis=-1), prr3.orientation_margin(design, x, y, th))
    # a leg reaches iff its slack >= 0: all three iff the pose is reachable
    ik = prr3.inverse_kinematics(design, x, y, th, 1)
    np.testing.assert_array_equal(np.all(s >= 0, axis=-1), ik.reachable)
    scalar = prr3.orientation_margin(design, 0.0, 0.0, 0.3)
    assert isinstance(scalar, np.ndarray) and scalar.shape == ()


def test_leg_slacks_pick_the_leg_that_ends_an_arc(case):
    name, design, _ = case
    x, y, arcs = first_restricted_position(design, np.radians(-60.0))
    th = arc_start_pose(design, x, y, arcs[0, 0], 1)
    s = leg_slacks(design, x, y, th)
    leg = int(np.argmin(s))
    assert abs(s[leg]) < 1e-6 * design.R and np.min(np.delete(s, leg)) > 1.0
    ik = prr3.inverse_kinematics(design, x, y, th, 1)
    if name == "3-RPR":
        assert ik.q[leg] == pytest.approx(design.rho_max, abs=1e-6) or ik.q[leg] == pytest.approx(design.rho_min, abs=1e-6)
        assert not bool(prr3.is_serial_singular(design, x, y, th, 1, tol=1e-6))
    else:
        assert leg == int(np.argmin(np.abs(ik.m)))


def test_parallel_singularity_example(case):
    name, design, _ = case
    found = parallel_singularity_example(design)
    assert found is not None
    x, y, th, mode = found
    assert mode in design.architecture.modes
    assert bool(prr3.is_parallel_singular(design, x, y, th, mode))
    assert float(serial_clearance(design, x, y, th, mode)) >= 0.05
    Q = prr3.leg_axes_meeting_point(design, x, y, th, mode)
    ik = prr3.inverse_kinematics(design, x, y, th, mode)
    for i in range(3):
        w = ik.w[i] / np.linalg.norm(ik.w[i])
        d = Q - ik.C[i]
        assert abs(w[0] * d[1] - w[1] * d[0]) < 1e-6
    if name == "3-PRR":   # the chapter's pose: the first candidate, on x = 0
        assert (x, th, mode) == (0.0, 0.0, 2) and y == parallel_singularity_on_line(design, 0.0, 2, x=0.0)
    if name == "3-RPR":   # similar triangles: theta = 0 is singular everywhere and is skipped
        assert th != 0.0
    assert parallel_singularity_example(design, candidates=[(0.0, 9)]) is None   # no such mode: skipped


def test_draw_architecture_parts_and_placed_labels(case):
    name, design, pose = case
    fig, ax = plt.subplots(figsize=(6.2, 5.6))
    assert draw_architecture(ax, design, *pose, 1, parts=True)
    texts = [t.get_text() for t in ax.texts]
    assert "$C_1$" in texts and "$P$" in texts and "$O$" in texts
    if name.startswith("3-RRR"):
        assert "$B_2$" in texts and any(t.startswith("proximal link") for t in texts)
    if name == "3-RPR":
        assert "$B_1$" not in texts and any(t.startswith("leg 3") for t in texts)
    assert text_overlaps(fig, pad=1.0) == []
    fig2, ax2 = plt.subplots()
    assert draw_architecture(ax2, design, *pose, 1, placed=True)
    texts2 = [t.get_text() for t in ax2.texts]
    assert "$C_3$" in texts2 and not any(t.startswith(("leg", "proximal", "distal")) for t in texts2)
    fig3, ax3 = plt.subplots()
    assert not draw_architecture(ax3, design, 5 * design.R, 0.0, 0.0, 1, parts=True)
    plt.close("all")


def test_draw_architecture_default_is_unchanged():
    """Without parts or placed, the plain labels of a small panel (notebook 08's figure)."""
    fig, ax = plt.subplots()
    draw_architecture(ax, DESIGNS["3-RRR"], 10.0, -10.0, 0.4, 1)
    assert sorted(t.get_text() for t in ax.texts) == sorted(
        ["$A_1$", "$A_2$", "$A_3$", "$C_1$", "$C_2$", "$C_3$", "$P$"])
    plt.close("all")


def test_draw_leg_axes_any_architecture(case):
    _, design, pose = case
    fig, ax = plt.subplots()
    lines = draw_leg_axes(ax, design, *pose, 1)
    ik = prr3.inverse_kinematics(design, *pose, 1)
    assert len(lines) == 3
    for i, ln in enumerate(lines):
        p0, p1 = np.array(ln.get_xydata())
        assert np.linalg.norm(p1 - p0) == pytest.approx(6 * design.architecture.extent(design))
        d = (p1 - p0) / np.linalg.norm(p1 - p0)
        for q in (ik.B[i], ik.C[i]):   # 3-RPR: B_i = A_i, the line A_i C_i
            w = q - p0
            assert abs(w[0] * d[1] - w[1] * d[0]) < 1e-9 * design.R
    plt.close("all")


def test_annotate_clear_corner_avoids_the_drawing():
    fig, ax = plt.subplots()
    ax.set_xlim(0, 100)
    ax.set_ylim(0, 100)
    crowded = [((0, 0), (40, 40)), ((0, 40), (40, 0)), ((0, 100), (40, 60)), ((0, 60), (40, 100)),
               ((60, 60), (100, 100)), ((60, 100), (100, 60)), ((30, 0), (70, 40)), ((30, 100), (70, 60)),
               ((0, 30), (40, 70))]   # every corner and side crowded but the lower right
    t = annotate_clear_corner(ax, "a note\non two lines", (50, 50), crowded, arrowprops=dict(arrowstyle="->"))
    assert t.xyann[0] > 0.5 and t.xyann[1] < 0.5   # the lower right corner: the only clear one
    plt.close("all")


def test_pose_segments():
    design = DESIGNS["3-RRR"]
    ik = prr3.inverse_kinematics(design, 30.0, 20.0, 0.4, 1)
    segs = pose_segments(ik)
    assert len(segs) == 12
    np.testing.assert_array_equal(segs[0][0], design.A[0])
    np.testing.assert_array_equal(segs[3][1], ik.C[0])
