import numpy as np
import pytest

import prr3
from conftest import random_reachable_poses


@pytest.mark.parametrize("k", [1, 2, 3, 4])
def test_mode_k_and_k_plus_4(design, rng, k):
    sym = prr3.symmetry_between(k, k + 4)
    assert sym is not None and sym.reflect
    P = random_reachable_poses(design, rng, 40, k)
    x2, y2, t2, m2, _ = prr3.apply_symmetry(sym, *P.T, k)
    assert np.all(m2 == k + 4)
    a = prr3.inverse_conditions(design, *P.T, k)
    b = prr3.inverse_conditions(design, x2, y2, t2, k + 4)
    assert b.reachable.all()
    for name in prr3.MATRICES:
        np.testing.assert_allclose(getattr(b, name), getattr(a, name), atol=1e-12)
    np.testing.assert_allclose(np.abs(b.det_A), np.abs(a.det_A), rtol=1e-10)


def test_rotation_maps_modes_2_3_4(design, rng):
    rot = prr3.Symmetry(1, False)
    P = random_reachable_poses(design, rng, 40, 2)
    x, y, t, mode = P[:, 0], P[:, 1], P[:, 2], 2
    base = prr3.inverse_conditions(design, x, y, t, 2)
    ik0 = prr3.inverse_kinematics(design, x, y, t, 2)
    for expected in (3, 4, 2):
        x, y, t, m, perm = prr3.apply_symmetry(rot, x, y, t, mode)
        mode = int(m[0])
        assert np.all(m == expected)
        c = prr3.inverse_conditions(design, x, y, t, mode)
        for name in prr3.MATRICES:
            np.testing.assert_allclose(getattr(c, name), getattr(base, name), atol=1e-12)
    # joint values are carried from leg i to leg i + 1
    ik1 = prr3.inverse_kinematics(design, *prr3.apply_symmetry(rot, *P.T, 2)[:3], 3)
    np.testing.assert_allclose(ik1.rho[:, [1, 2, 0]], ik0.rho, atol=1e-9)


def test_loci_of_mode_5_mirror_mode_1(design):
    xs = np.array([-40.0, 0.0, 35.0, 80.0])
    ys = np.array([10.0, -30.0, 60.0, -5.0])
    a = prr3.best_over_theta(design, xs, ys, modes=(1,))
    b = prr3.best_over_theta(design, -xs, ys, modes=(5,))
    np.testing.assert_allclose(b.best, a.best, atol=1e-9)
