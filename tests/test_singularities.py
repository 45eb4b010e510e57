import numpy as np

import prr3


def test_serial_singularity_at_arc_end(design):
    arcs = prr3.reachable_theta_arcs(design, 150.0, 40.0)
    assert arcs.shape[0] >= 1
    t = arcs[0, 0]
    # at an arc end one leg is perpendicular to its slider: m_i -> 0
    ik = prr3.inverse_kinematics(design, 150.0, 40.0, t + 1e-12, 1)
    assert np.min(np.abs(ik.m)) < 1e-3
    assert prr3.is_serial_singular(design, 150.0, 40.0, t + 1e-15, 1, tol=1e-4)
    assert not prr3.is_serial_singular(design, 0.0, 0.0, 0.0, 1)


def test_parallel_singularity_curves_have_concurrent_legs(design):
    theta, mode = 0.0, 2
    curves = prr3.parallel_singularity_curves(design, theta, mode, n=201)
    assert len(curves) > 0
    pts = np.concatenate(list(curves))
    J = prr3.jacobians(design, pts[:, 0], pts[:, 1], theta, mode)
    ok = J.ik.reachable
    # det A is (nearly) zero along the curves, compared with its typical size
    typical = np.abs(prr3.jacobians(design, 0.0, 0.0, theta, mode).det_A)
    assert np.median(np.abs(J.det_A[ok])) < 1e-2 * typical
    assert prr3.is_parallel_singular(design, pts[ok][:, 0], pts[ok][:, 1], theta, mode, tol=1e-2).mean() > 0.9


def test_parallel_singular_pose_legs_meet(design):
    """A pose on a det A = 0 curve: the three leg axes pass through one point."""
    from scipy.optimize import brentq
    f = lambda y: float(prr3.jacobians(design, 0.0, y, 0.0, 2).det_A)
    ys = np.linspace(-150, 150, 301)
    vals = np.array([f(y) for y in ys])
    good = np.isfinite(vals)
    i = np.nonzero(good[:-1] & good[1:] & (np.sign(vals[:-1]) != np.sign(vals[1:])))[0][0]
    y0 = brentq(f, ys[i], ys[i + 1], xtol=1e-13)
    assert prr3.is_parallel_singular(design, 0.0, y0, 0.0, 2)
    X = prr3.leg_axes_meeting_point(design, 0.0, y0, 0.0, 2)
    J = prr3.jacobians(design, 0.0, y0, 0.0, 2)
    if np.all(np.isfinite(X)):
        for i in range(3):
            u = J.ik.l_vec[i] / np.linalg.norm(J.ik.l_vec[i])
            w = X - J.ik.C[i]
            assert abs(u[0] * w[1] - u[1] * w[0]) < 1e-6 * (1 + np.linalg.norm(w))


def test_workspace_boundary_is_closed_and_serial(design):
    curves = prr3.workspace_boundary(design, n=151, n_theta=720)
    assert len(curves) >= 1
    longest = max(curves, key=len)
    np.testing.assert_allclose(longest[0], longest[-1], atol=1e-6)
    margin = prr3.workspace_margin(design, longest[:, 0], longest[:, 1], n_theta=720)
    assert np.abs(margin).max() < 2.0  # mm, on a 151-node grid
