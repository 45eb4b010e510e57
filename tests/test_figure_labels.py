"""Text overlap detection, upright contour labels and the exact workspace boundary."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import prr3  # noqa: E402
from prr3.analysis.boundary import boundary_curves, exact_margin  # noqa: E402
from prr3.plotting import (STRICT_LABELS_ENV, draw_manipulator, save_figure, text_overlaps,  # noqa: E402
                           upright_clabels)


def test_text_overlaps_finds_a_collision_and_only_it():
    fig, ax = plt.subplots()
    ax.text(0.5, 0.5, "first label")
    ax.text(0.52, 0.5, "second label")
    ax.text(0.1, 0.9, "far away")
    pairs = text_overlaps(fig)
    assert pairs == [("first label", "second label")]
    plt.close(fig)


def test_tick_labels_outside_the_view_are_ignored():
    fig, axes = plt.subplots(1, 2, sharey=True, figsize=(4, 2))
    for ax in axes:
        ax.plot([0, 1], [0, 1])
    assert text_overlaps(fig, pad=1.0) == []
    plt.close(fig)


def test_save_figure_refuses_overlapping_labels_in_strict_mode(tmp_path, monkeypatch):
    fig, ax = plt.subplots()
    ax.text(0.5, 0.5, "a label")
    ax.text(0.5, 0.5, "a label too")
    monkeypatch.setenv(STRICT_LABELS_ENV, "1")
    with pytest.raises(ValueError, match="overlapping text labels"):
        save_figure(fig, "clash", tmp_path)
    monkeypatch.delenv(STRICT_LABELS_ENV)
    assert [p.name for p in save_figure(fig, "clash", tmp_path)] == ["clash.png", "clash.pdf"]
    plt.close(fig)


def test_a_figure_saved_with_or_without_the_label_check_has_the_same_bytes(tmp_path, monkeypatch):
    """The check's layout pass moves a constrained-layout figure; it is run either way, so that
    the committed figures (made under the check) are what a plain run of a notebook writes."""
    def figure():
        fig, axes = plt.subplots(1, 2, figsize=(6, 3), layout="constrained")
        for k, ax in enumerate(axes):
            im = ax.imshow(np.arange(12.0).reshape(3, 4) * (k + 1))
            ax.set_title(f"a rather long title for panel {k + 1}")
            fig.colorbar(im, ax=ax, label="1/kappa")
        fig.suptitle("two panels")
        return fig
    out = {}
    for strict in (True, False):
        if strict:
            monkeypatch.setenv(STRICT_LABELS_ENV, "1")
        else:
            monkeypatch.delenv(STRICT_LABELS_ENV, raising=False)
        fig = figure()
        out[strict] = save_figure(fig, f"f{int(strict)}", tmp_path)[0].read_bytes()
        plt.close(fig)
    assert out[True] == out[False]


@pytest.mark.parametrize("pose", [(0.0, 0.0, np.pi / 3, 1), (30.0, 20.0, 0.4, 1), (0.0, -124.5, 0.0, 2)])
def test_manipulator_labels_do_not_overlap(design, pose):
    fig, ax = plt.subplots(figsize=(5, 5))
    draw_manipulator(ax, design, *pose, parts=True)
    assert text_overlaps(fig, pad=1.0) == []
    plt.close(fig)


def test_contour_labels_are_upright():
    x = np.linspace(-1, 1, 81)
    X, Y = np.meshgrid(x, x)
    fig, ax = plt.subplots()
    ax.set_aspect("equal")
    cs = ax.contour(X, Y, np.hypot(X, Y), levels=[0.2, 0.4, 0.6, 0.8])
    texts = upright_clabels(ax, cs)
    assert texts
    for t in texts:
        a = t.get_rotation() % 360
        assert a <= 90 or a > 270
    plt.close(fig)


def test_exact_margin_bounds_the_sampled_one(design, rng):
    x, y = rng.uniform(-300, 300, (2, 3000))
    m = exact_margin(design, x, y)
    ws = prr3.workspace_margin(design, x, y, n_theta=1440)
    # sampling theta can only miss the maximum; a kinked maximum is missed by at most r dtheta / 2
    assert np.all(m >= ws - 1e-9)
    assert np.all(m - ws <= design.r * np.pi / 1440 + 1e-9)
    ref = prr3.best_over_theta(design, x, y, modes=1, n_theta=8).reachable
    np.testing.assert_array_equal(m >= 0, ref)


def test_boundary_is_one_closed_curve_through_the_lower_vertex(design):
    from prr3.analysis.scale import workspace_extent
    curves = boundary_curves(design, step=2.0)
    assert len(curves) == 1
    c = curves.lines[0]
    assert np.allclose(c[0], c[-1])
    y_v = -workspace_extent(design, -np.pi / 2)
    assert np.min(np.hypot(c[:, 0], c[:, 1] - y_v)) < 2.0
