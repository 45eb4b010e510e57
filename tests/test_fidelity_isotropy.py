"""Isotropic orientations at P = O and the distances to the singularities (notebook 03)."""
import math

import numpy as np
import pytest

import prr3
from prr3.analysis.clearance import position_clearance, singularity_clearance, theta_clearance
from prr3.analysis.isotropy import isotropic_orientations


@pytest.fixture(scope="module")
def iso1():
    return isotropic_orientations(prr3.Design(200.0, 100.0, 200.0), 1)


def test_mode1_has_two_isotropic_orientations_one_L(design, iso1):
    thetas = [o.theta for o in iso1]
    assert len(iso1) == 2
    assert any(abs(t - math.pi / 3) < 1e-7 for t in thetas)   # a cusp: 1/kappa = 1 to 1e-15 over ~1e-8 rad
    for o in iso1:
        J = prr3.jacobians(design, 0.0, 0.0, o.theta, 1)
        KK = J.K_bar @ J.K_bar.T
        np.testing.assert_allclose(KK, KK[0, 0] * np.eye(3), atol=1e-7 * KK[0, 0])
        # L = sqrt(2) r |sin gamma| with the default L = sqrt(2) r: |sin gamma| = 1
        np.testing.assert_allclose(np.abs(np.sin(o.gamma)), 1.0, atol=1e-7)
    # opposite aspects: det A of opposite signs, gamma = pi/2 against 3 pi/2
    assert iso1[0].det_A * iso1[1].det_A < 0
    assert {round(float(o.gamma[0]) / (math.pi / 2)) for o in iso1} == {1, 3}


def test_no_isotropic_orientation_is_missed(design, iso1):
    """Dense oracle: 1/kappa(A_bar) close to 1 only next to the orientations found."""
    th = np.linspace(-math.pi, math.pi, 200001)
    a = np.nan_to_num(prr3.inverse_conditions(design, 0.0, 0.0, th, 1).A_bar)
    peak = (a[1:-1] > 0.999) & (a[1:-1] >= a[:-2]) & (a[1:-1] >= a[2:])
    near = th[1:-1][peak]
    d = np.min(np.abs(np.remainder(near[:, None] - np.array([o.theta for o in iso1])[None, :] + math.pi,
                                   2 * math.pi) - math.pi), axis=1)
    assert d.max() < 1e-4


def test_mode5_is_the_reflection_of_mode1(design, iso1):
    """The reflection in x = 0 maps mode 1 onto mode 5 and theta onto 2 pi/3 - theta (prr3.analysis.symmetry)."""
    iso5 = isotropic_orientations(design, 5)
    img = sorted(math.remainder(2 * math.pi / 3 - o.theta, 2 * math.pi) for o in iso1)
    np.testing.assert_allclose(sorted(o.theta for o in iso5), img, atol=1e-7)


def test_signed_gamma_folds_onto_unsigned(design):
    th = np.linspace(-1.0, 2.0, 7)
    g = prr3.gamma_angles(design, 10.0, -5.0, th, 1, signed=True)
    u = prr3.gamma_angles(design, 10.0, -5.0, th, 1)
    np.testing.assert_allclose(np.minimum(g, 2 * math.pi - g), u, atol=1e-12)


def test_isotropic_orientations_rejects_coarse_sampling(design):
    with pytest.raises(ValueError, match="n_theta"):
        isotropic_orientations(design, 1, n_theta=100)


def test_theta_clearance_against_arc_ends_and_dense_det(design):
    x, y, t, mode = 50.0, -30.0, 0.4, 1
    par, ser = theta_clearance(design, x, y, t, mode)
    arcs = prr3.reachable_theta_arcs(design, x, y)
    a, b = next((a, b) for a, b in arcs if a <= t <= b)
    assert ser == pytest.approx(min(t - a, b - t), abs=1e-12)
    # det A keeps its sign within the clearance and vanishes at it
    s = np.linspace(t - 0.999 * par, t + 0.999 * par, 4001)
    d = prr3.jacobians(design, x, y, s, mode).det_A
    ok = np.isfinite(d)
    assert np.all(np.sign(d[ok]) == np.sign(d[ok][0]))
    d0 = abs(float(prr3.jacobians(design, x, y, t, mode).det_A))
    ends = [float(prr3.jacobians(design, x, y, t + e * par, mode).det_A) for e in (-1, 1)]
    assert min(abs(v) for v in ends if np.isfinite(v)) < 1e-8 * d0


def test_position_clearance_serial_is_the_margin_and_parallel_is_a_root(design):
    x, y, t, mode = 0.0, 0.0, math.pi / 3, 1
    par, ser = position_clearance(design, x, y, t, mode)
    assert ser == pytest.approx(float(prr3.orientation_margin(design, x, y, t)))
    # every point of the open disk of radius ser is reachable at this orientation
    phi = np.linspace(0, 2 * math.pi, 97)
    rr = 0.999 * ser
    assert np.all(prr3.inverse_kinematics(design, rr * np.cos(phi), rr * np.sin(phi), t, mode).reachable)
    # no sign change of det A inside the disk of radius par (dense polar sampling)
    rad = np.linspace(0, 0.999 * min(par, ser), 60)[:, None]
    d = prr3.jacobians(design, rad * np.cos(phi), rad * np.sin(phi), t, mode).det_A
    assert np.all(np.sign(d[np.isfinite(d)]) == np.sign(d[0, 0]))


def test_paper_claim_serial_clearance_largest_at_theta_60(design, iso1):
    c = {round(math.degrees(o.theta)): singularity_clearance(design, 0.0, 0.0, o.theta, 1) for o in iso1}
    assert c[60].min_abs_m == pytest.approx(design.l)
    assert c[60].position_serial > c[-67].position_serial
    assert c[60].theta_parallel > c[-67].theta_parallel


def test_clearance_rejects_unreachable_pose(design):
    with pytest.raises(ValueError, match="not reachable"):
        theta_clearance(design, 400.0, 0.0, 0.0, 1)
