import numpy as np
import pytest

import prr3
from conftest import random_reachable_poses


def test_mode_numbering_contract():
    expected = [(1, 1, 1), (-1, 1, 1), (1, -1, 1), (1, 1, -1),
                (-1, -1, -1), (1, -1, -1), (-1, 1, -1), (-1, -1, 1)]
    assert [tuple(s) for s in prr3.MODES] == expected
    for k in range(1, 5):
        np.testing.assert_array_equal(prr3.mode_signs(k + 4), -prr3.mode_signs(k))


def test_reference_values_mode1_home(design):
    ik = prr3.inverse_kinematics(design, 0, 0, 0, 1)
    np.testing.assert_allclose(ik.rho, -107.046627, atol=5e-7)
    c = prr3.inverse_conditions(design, 0, 0, 0, 1)
    assert c.A_bar == pytest.approx(0.267617, abs=5e-7)
    assert c.B == pytest.approx(1.0, abs=1e-12)


def test_reference_values_mode1_and_2(design):
    J = prr3.jacobians(design, 50, 20, 0.3, 1)
    np.testing.assert_allclose(J.ik.rho, [-39.239145, -100.647994, -127.880166], atol=5e-7)
    assert J.det_A == pytest.approx(1.233889e9, rel=5e-7)
    c = prr3.inverse_conditions(design, 50, 20, 0.3, 1)
    assert (c.A_bar, c.B, c.K_bar) == pytest.approx((0.529280, 0.962622, 0.531992), abs=5e-7)
    J2 = prr3.jacobians(design, 50, 20, 0.3, 2)
    assert J2.ik.rho[0] == pytest.approx(349.732193, abs=5e-7)
    assert J2.det_A == pytest.approx(-1.374937e9, rel=5e-7)


@pytest.mark.parametrize("mode", range(1, 9))
def test_round_trip_geometry(design, rng, mode):
    """pose -> joints -> the closed chain: B_i on its slider, |B_i C_i| = l, C_i on the platform."""
    P = random_reachable_poses(design, rng, 30, mode)
    ik = prr3.inverse_kinematics(design, P[:, 0], P[:, 1], P[:, 2], mode)
    assert ik.reachable.all()
    np.testing.assert_allclose(np.linalg.norm(ik.C - ik.B, axis=-1), design.l, rtol=1e-12)
    np.testing.assert_allclose(ik.B, design.A + ik.rho[..., None] * design.alpha, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(ik.C - ik.P[:, None, :], axis=-1), design.r, rtol=1e-12)
    # platform pose recovered from the C_i: centroid and orientation
    np.testing.assert_allclose(ik.C.mean(axis=1), ik.P, atol=1e-9)
    v = ik.C[:, 0] - ik.P
    th = np.arctan2(v[:, 1], v[:, 0]) - np.radians(210)
    np.testing.assert_allclose(np.angle(np.exp(1j * (th - P[:, 2]))), 0, atol=1e-12)
    # the working mode is the sign vector of m_i
    np.testing.assert_array_equal(np.sign(ik.m), np.broadcast_to(prr3.mode_signs(mode), ik.m.shape))


def test_unreachable_is_marked_not_raised(design):
    ik = prr3.inverse_kinematics(design, [0, 1000], [0, 0], 0.0, 1)
    assert ik.reachable.tolist() == [True, False]
    assert np.isnan(ik.rho[1]).any()
    c = prr3.inverse_conditions(design, 1000, 0, 0, 1)
    assert not c.reachable and np.isnan(c.A_bar)


def test_broadcasting(design):
    x = np.linspace(-50, 50, 5)[:, None]
    th = np.linspace(0, 1, 4)[None, :]
    J = prr3.jacobians(design, x, 0.0, th, 2)
    assert J.A.shape == (5, 4, 3, 3) and J.ik.rho.shape == (5, 4, 3) and J.det_A.shape == (5, 4)
    modes = prr3.jacobians(design, 10.0, 5.0, 0.2, np.arange(1, 9))
    assert modes.ik.rho.shape == (8, 3)


@pytest.mark.parametrize("mode", [0, 9, -1, 2.5, "x"])
def test_bad_mode(design, mode):
    with pytest.raises(ValueError, match=r"mode must be an integer working mode in 1\.\.8"):
        prr3.inverse_kinematics(design, 0, 0, 0, mode)


@pytest.mark.parametrize("name", ["x", "y", "theta"])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_bad_coordinates(design, name, bad):
    kw = dict(x=0.0, y=0.0, theta=0.0)
    kw[name] = bad
    with pytest.raises(ValueError, match=rf"^{name} must be finite"):
        prr3.inverse_kinematics(design, mode=1, **kw)


@pytest.mark.parametrize("mode", range(1, 9))
def test_round_trip_pose_joints_pose(design, rng, mode):
    """pose -> rho (inverse kinematics) -> pose (Newton on the direct kinematics) from a perturbed guess."""
    P = random_reachable_poses(design, rng, 60, mode, spread=100.0)
    # away from parallel singularities, where two assembly modes with the same rho merge
    P = P[prr3.inverse_conditions(design, *P.T, mode).A_bar > 0.1][:30]
    rho = prr3.inverse_kinematics(design, *P.T, mode).rho
    guess = P + rng.normal(scale=[2.0, 2.0, 0.02], size=P.shape)
    fk = prr3.forward_kinematics(design, rho, mode, *guess.T, tol=1e-10)
    ok = fk.converged
    assert ok.mean() > 0.9
    np.testing.assert_allclose(fk.x[ok], P[ok, 0], atol=1e-7)
    np.testing.assert_allclose(fk.y[ok], P[ok, 1], atol=1e-7)
    np.testing.assert_allclose(np.angle(np.exp(1j * (fk.theta[ok] - P[ok, 2]))), 0, atol=1e-9)


def test_forward_kinematics_bad_input(design):
    with pytest.raises(ValueError, match=r"rho must have shape \(\.\.\., 3\)"):
        prr3.forward_kinematics(design, [1.0, 2.0], 1, 0, 0, 0)
    with pytest.raises(ValueError, match="^rho must be finite"):
        prr3.forward_kinematics(design, [np.nan, 0, 0], 1, 0, 0, 0)
    with pytest.raises(ValueError, match="mode must be an integer working mode"):
        prr3.forward_kinematics(design, [0, 0, 0], 12, 0, 0, 0)
