import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import prr3
from prr3.plotting import draw_leg_axes, draw_manipulator, draw_right_angle, save_figure


def test_draw_manipulator_parts_labels(design):
    fig, ax = plt.subplots()
    n0 = len(ax.texts)
    assert draw_manipulator(ax, design, 30.0, 20.0, 0.4, 1, parts=True)
    names = [t.get_text() for t in ax.texts[n0:]]
    assert any(s.startswith("rail 1") for s in names) and any(s.startswith("leg 3") for s in names)
    fig2, ax2 = plt.subplots()
    assert not draw_manipulator(ax2, design, 900.0, 0.0, 0.0, 1, parts=True)
    plt.close("all")


def test_draw_leg_axes_pass_through_B_and_C(design):
    fig, ax = plt.subplots()
    lines = draw_leg_axes(ax, design, 30.0, 20.0, 0.4, 2)
    ik = prr3.inverse_kinematics(design, 30.0, 20.0, 0.4, 2)
    assert len(lines) == 3
    for i, ln in enumerate(lines):
        p0, p1 = np.array(ln.get_xydata())
        d = (p1 - p0) / np.linalg.norm(p1 - p0)
        for q in (ik.B[i], ik.C[i]):
            w = q - p0
            assert abs(w[0] * d[1] - w[1] * d[0]) < 1e-9
    assert draw_leg_axes(ax, design, 900.0, 0.0, 0.0, 1) == []
    plt.close("all")


def test_draw_right_angle_square():
    fig, ax = plt.subplots()
    ln = draw_right_angle(ax, (1.0, 2.0), (2.0, 0.0), (0.0, 3.0), size=0.5)
    np.testing.assert_allclose(ln.get_xydata(), [[1.5, 2.0], [1.5, 2.5], [1.0, 2.5]])
    plt.close("all")


def test_save_figure_is_deterministic(tmp_path):
    prr3.plotting.use_deterministic_style()
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    a = [p.read_bytes() for p in save_figure(fig, "f", tmp_path / "a")]
    b = [p.read_bytes() for p in save_figure(fig, "f", tmp_path / "b")]
    assert a == b
    plt.close("all")
