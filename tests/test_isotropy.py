import math

import numpy as np
import pytest

import prr3


@pytest.mark.parametrize("mode", range(1, 9))
def test_isotropic_pose_in_every_mode(design, mode):
    x, y, t = prr3.isotropic_pose(design)
    c = prr3.inverse_conditions(design, x, y, t, mode)
    assert c.A_bar == pytest.approx(1.0, abs=1e-12)
    assert c.K_bar == pytest.approx(1.0, abs=1e-12)
    assert c.B == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(prr3.gamma_angles(design, x, y, t, mode), math.pi / 2, atol=1e-12)


def test_isotropic_pose_puts_C_i_at_side_midpoints(design):
    ik = prr3.inverse_kinematics(design, 0.0, 0.0, math.pi / 3, 1)
    mid = 0.5 * (design.A + np.roll(design.A, -1, axis=0))
    np.testing.assert_allclose(ik.C, mid, atol=1e-12)


def test_numerical_characteristic_length_recovers_sqrt2_r(design):
    fit = prr3.fit_characteristic_length(design)
    assert fit.L == pytest.approx(math.sqrt(2) * design.r, rel=1e-6)
    assert fit.kappa == pytest.approx(1.0, abs=1e-8)


@pytest.mark.parametrize("theta", [0.5, 0.8, 1.3, 1.6])
def test_closed_form_L_matches_search_at_other_gammas(design, theta):
    """At P = O every orientation is isotropic for L = sqrt(2) r |sin gamma| (section 3.4)."""
    fit = prr3.fit_characteristic_length(design, 0.0, 0.0, theta, 1)
    assert fit.kappa == pytest.approx(1.0, abs=1e-7)
    assert fit.L == pytest.approx(fit.L_closed_form, rel=1e-6)


def test_joint_search_finds_an_isotropic_posture(design):
    s = prr3.isotropy_search(design)
    assert s.kappa == pytest.approx(1.0, abs=1e-9)
    assert s.L == pytest.approx(s.L_closed_form, rel=1e-6)
    assert math.hypot(s.x, s.y) < 1e-6


def test_closed_form_values():
    assert prr3.characteristic_length(100) == pytest.approx(141.4213562373095)
    assert prr3.characteristic_length(100, -math.pi / 2) == pytest.approx(141.4213562373095)
