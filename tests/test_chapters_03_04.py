"""Chapters 03 (isotropy) and 04 (working modes) for every architecture: the package functions they
call (prr3.analysis.isotropy_any, the K_bar option of isotropic_orientations, the figures of
prr3.plotting.archfigures).

The checks are independent of the code under test: isotropy against the singular values computed
here and against closed forms of the symmetric pose P = O (3-RPR: C_i A_i perpendicular to P C_i
at theta = +-pi/3 when r = R/2), the symmetry rows against the conditioning at the image poses.
"""
import math

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest

import prr3
from prr3.analysis.isotropy import isotropic_orientations
from prr3.analysis.isotropy_any import isotropy_check, isotropy_family, symmetry_examples
from prr3.plotting import text_overlaps
from prr3.plotting.archfigures import configurations_figure, modes_sketch_figure

DESIGNS = {"3-PRR": prr3.Design(), "3-RPR": prr3.RPRDesign(), "3-RRR": prr3.RRRDesign()}
POSE = (20.0, -10.0, math.pi / 3 + 0.2)


@pytest.fixture(params=list(DESIGNS), ids=list(DESIGNS))
def design(request):
    return DESIGNS[request.param]


def test_isotropy_check_at_the_3prr_isotropic_pose():
    d = DESIGNS["3-PRR"]
    c = isotropy_check(d, 0.0, 0.0, math.pi / 3, 1)
    assert c.isotropic and c.inverse_condition_K_bar == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(c.sigma_K_bar, math.sqrt(1.5), rtol=1e-12)   # K_bar K_bar^T = 1.5 I (chapter 03)
    assert c.gram_error < 1e-12 and c.residual < 1e-12
    assert c.L_star == pytest.approx(math.sqrt(2) * d.r, rel=1e-12)
    off = isotropy_check(d, 0.0, 0.0, math.pi / 3, 1, L=2.0 * d.L)
    assert not off.isotropic and off.L == 2.0 * d.L
    assert off.inverse_condition_K_bar == pytest.approx(0.5, abs=1e-9)
    assert off.residual < 1e-12          # the L-free residual does not depend on L


def test_isotropy_check_matches_its_own_svd(design):
    c = isotropy_check(design, *POSE, 1)
    J = prr3.jacobians(design, *POSE, 1)
    np.testing.assert_allclose(c.sigma_K_bar, np.linalg.svd(J.K_bar, compute_uv=False), rtol=1e-12)
    assert np.all(np.diff(c.sigma_K_bar) <= 0) and np.all(np.diff(c.sigma_A_bar) <= 0)
    ic = prr3.inverse_conditions(design, *POSE, 1)
    assert c.inverse_condition_K_bar == pytest.approx(float(ic.K_bar), rel=1e-9)
    assert c.inverse_condition_A_bar == pytest.approx(float(ic.A_bar), rel=1e-9)
    assert not c.isotropic and c.residual > 1e-3


def test_isotropy_check_refuses_an_unreachable_pose(design):
    with pytest.raises(ValueError, match="not reachable"):
        isotropy_check(design, 10 * design.R, 0.0, 0.0, 1)
    with pytest.raises(ValueError):
        isotropy_check(design, *POSE, 9)


def test_rpr_isotropic_orientations_at_O_are_plus_minus_60_degrees():
    # P = O, r = R/2: angle A_i C_i P = 90 deg iff the angle C_i O A_i is acos(r / R) = 60 deg
    d = DESIGNS["3-RPR"]
    found = isotropic_orientations(d, 1, matrix="K_bar")
    np.testing.assert_allclose(sorted(o.theta for o in found), [-math.pi / 3, math.pi / 3], atol=1e-6)
    for o in found:
        assert o.inverse_condition_K_bar == pytest.approx(1.0, abs=1e-9)
        np.testing.assert_allclose(np.sort(np.degrees(o.gamma) % 180.0), 90.0, atol=1e-4)


def test_isotropic_orientations_K_bar_agrees_with_A_bar_for_the_3prr_mode_1():
    d = DESIGNS["3-PRR"]
    a = isotropic_orientations(d, 1)
    k = isotropic_orientations(d, 1, matrix="K_bar")
    np.testing.assert_allclose([o.theta for o in k], [o.theta for o in a], atol=1e-7)
    same = isotropic_orientations(d, 1, L=d.L)
    assert [o.theta for o in same] == [o.theta for o in a]


def test_isotropic_orientations_rejects_bad_arguments():
    with pytest.raises(ValueError, match="matrix"):
        isotropic_orientations(DESIGNS["3-RRR"], 1, matrix="B")
    with pytest.raises(ValueError, match="one working mode"):
        isotropic_orientations(DESIGNS["3-RPR"], 2)


@pytest.mark.parametrize("arch", ["3-PRR", "3-RPR", "3-RRR"])
def test_isotropy_family_at_the_symmetric_pose(arch):
    d = DESIGNS[arch]
    th = np.radians(np.arange(-175.0, 180.0, 10.0))
    fam = isotropy_family(d, 1, th)
    assert fam.isotropic.sum() >= 25
    iso = fam.isotropic
    ik = prr3.inverse_kinematics(d, 0.0, 0.0, th, 1)
    # distance from P = O to the line through C_i along w_i, by the cross product
    cross = np.abs(ik.C[..., 0] * ik.w[..., 1] - ik.C[..., 1] * ik.w[..., 0]) / np.linalg.norm(ik.w, axis=-1)
    np.testing.assert_allclose(fam.axis_distance[iso], cross[iso], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(fam.L_star[iso], math.sqrt(2) * cross[iso, 0], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(fam.L_star[iso], math.sqrt(2) * d.r * np.abs(np.sin(fam.gamma[iso, 0])),
                               rtol=1e-7, atol=1e-7)
    np.testing.assert_allclose(fam.inverse_condition_K_bar[iso], 1.0, atol=1e-9)


def test_isotropy_family_rrr_mode_2_has_no_isotropic_orientation_at_O():
    fam = isotropy_family(DESIGNS["3-RRR"], 2, np.linspace(-math.pi, math.pi, 73)[:-1])
    assert fam.reachable.sum() > 60 and not fam.isotropic.any()
    assert np.nanmin(fam.residual) > 0.1
    with pytest.raises(ValueError):
        isotropy_family(DESIGNS["3-RRR"], 1, np.zeros((2, 2)))


def test_symmetry_examples_rpr_one_mode_every_symmetry():
    d = DESIGNS["3-RPR"]
    syms = prr3.find_symmetries(d, n_samples=50)
    rows = symmetry_examples(d, syms)
    assert len(rows) == len(syms) - 1 and all(a == b == 1 for a, b, _ in rows)
    assert not any(s.is_identity for _, _, s in rows)


def test_symmetry_examples_rrr_move_every_mode_and_keep_the_conditioning():
    d = DESIGNS["3-RRR"]
    rows = symmetry_examples(d, prr3.find_symmetries(d, n_samples=50))
    assert [a for a, _, _ in rows] == list(d.architecture.modes)
    for a, b, s in rows:
        assert b != a and s.mode_map[a] == b
        xi, yi, ti = (float(v) for v in s.apply(*POSE))
        c0, c1 = prr3.inverse_conditions(d, *POSE, a), prr3.inverse_conditions(d, xi, yi, ti, b)
        for name in ("A_bar", "B", "K_bar"):
            assert float(getattr(c1, name)) == pytest.approx(float(getattr(c0, name)), rel=1e-9)


def test_modes_sketch_figure_has_one_panel_per_mode(design):
    fig, axes = modes_sketch_figure(design, *POSE)
    try:
        assert len(axes) == len(design.architecture.modes)
        assert all(ax.get_visible() and ax.lines for ax in axes)
        assert text_overlaps(fig, pad=1.0) == []
        lims = {(ax.get_xlim(), ax.get_ylim()) for ax in axes}
        assert len(lims) == 1                      # one scale
        (x0, x1), (y0, y1) = lims.pop()
        assert x0 < design.A[:, 0].min() and x1 > design.A[:, 0].max() and y1 > design.A[:, 1].max()
    finally:
        plt.close(fig)


def test_configurations_figure(design):
    poses = [(0.0, 0.0, math.pi / 3, 1), (*POSE, 1)]
    fig, axes = configurations_figure(design, poses, titles=["a", "b"])
    try:
        assert len(axes) == 2 and [ax.get_title() for ax in axes] == ["a", "b"]
        assert text_overlaps(fig, pad=1.0) == []
    finally:
        plt.close(fig)
    with pytest.raises(ValueError):
        configurations_figure(design, [])
