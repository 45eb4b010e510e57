import numpy as np
import pytest

import prr3
from conftest import random_reachable_poses


@pytest.mark.parametrize("mode", range(1, 9))
def test_joint_rates_match_finite_differences(design, rng, mode):
    """rho_dot = K t (eq. 3) against the central difference of the inverse kinematics."""
    P = random_reachable_poses(design, rng, 25, mode)
    t = rng.normal(size=(len(P), 3)) * np.array([1.0, 1.0, 0.01])
    h = 1e-4
    plus = prr3.inverse_kinematics(design, *(P + h * t).T, mode).rho
    minus = prr3.inverse_kinematics(design, *(P - h * t).T, mode).rho
    fd = (plus - minus) / (2 * h)
    K = prr3.jacobians(design, *P.T, mode).K
    rates = np.einsum("nij,nj->ni", K, t)
    np.testing.assert_allclose(rates, fd, rtol=1e-6, atol=1e-6 * np.abs(fd).max())


def test_matrix_structure(design):
    J = prr3.jacobians(design, 30.0, -10.0, 0.4, 3)
    np.testing.assert_allclose(J.A_bar[:, :2], J.A[:, :2])
    np.testing.assert_allclose(J.A_bar[:, 2], J.A[:, 2] / design.L)
    np.testing.assert_allclose(np.diag(J.B), J.ik.m)
    np.testing.assert_allclose(J.K_bar, np.linalg.solve(J.B, J.A_bar), rtol=1e-12)
    np.testing.assert_allclose(J.det_A, np.linalg.det(J.A))
    # rows of A are [l_i^T, -k_i], k_i = l_i^T E (p - c_i)
    E = np.array([[0, -1], [1, 0]])
    p = np.array([30.0, -10.0])
    for i in range(3):
        li = J.ik.C[i] - J.ik.B[i]
        assert J.A[i, 2] == pytest.approx(-(li @ E @ (p - J.ik.C[i])))
