"""The three architectures through the one pipeline, each checked against facts from outside it.

Independent checks, parametrised over 3-PRR, 3-RPR and 3-RRR: finite differences of the
inverse kinematics against q_dot = K t in every working mode; closed-form conditioning
against numpy's SVD; reachable theta arcs against dense sampling; the exact optimum
against a dense theta oracle built from a plain numpy inverse kinematics (circle-line,
circle-circle intersection) that shares no code with prr3.  Plus, per new architecture, a
configuration known from the literature to be singular.
"""
import numpy as np
import pytest

import prr3
from oracles import E, PHI, dense_reference, oracle_ic, oracle_legs


DESIGNS = {
    "3-PRR": prr3.Design(200.0, 100.0, 200.0),
    "3-RPR": prr3.RPRDesign(200.0, 100.0, 100.0, 300.0),
    "3-RRR": prr3.RRRDesign(200.0, 100.0, 150.0, 150.0),
}
ARCHS = list(DESIGNS)


def modes_of(name):
    return prr3.architecture(name).modes


def random_poses(design, mode, n, rng, min_m=0.05):
    """n random reachable poses in ``mode``, away from serial singularities."""
    ext = design.architecture.extent(design)
    scale = np.max(np.abs(prr3.inverse_kinematics(design, 0.0, 0.0, np.pi / 3, mode).m))
    scale = scale if np.isfinite(scale) else 1.0
    out = []
    while len(out) < n:
        x, y = rng.uniform(-0.6 * ext, 0.6 * ext, 2)
        t = rng.uniform(-np.pi, np.pi)
        ik = prr3.inverse_kinematics(design, x, y, t, mode)
        if ik.reachable and np.all(np.abs(ik.m) > min_m * scale):
            out.append((x, y, t))
    return np.array(out)


@pytest.mark.parametrize("name", ARCHS)
def test_finite_differences_of_the_inverse_kinematics(name, rng):
    """q_dot = B^-1 A t against central differences of q, every mode."""
    design = DESIGNS[name]
    h = 1e-6
    for mode in modes_of(name):
        P = random_poses(design, mode, 6, rng)
        for t in np.eye(3):
            qp = prr3.inverse_kinematics(design, *(P + h * t).T, mode).q
            qm = prr3.inverse_kinematics(design, *(P - h * t).T, mode).q
            dq = qp - qm
            if design.architecture.angular_joints:
                dq = np.angle(np.exp(1j * dq))
            num = dq / (2 * h)
            K = prr3.jacobians(design, *P.T, mode).K
            np.testing.assert_allclose(K @ t, num, rtol=1e-5, atol=1e-7 * np.max(np.abs(num)))


@pytest.mark.parametrize("name", ARCHS)
def test_jacobian_rows_are_the_one_form(name, rng):
    """A_i = [w_i^T, w_i^T E (c_i - p)], B = diag(m_i), with w_i and m_i from the plain oracle."""
    design = DESIGNS[name]
    for mode in modes_of(name):
        for x, y, t in random_poses(design, mode, 4, rng):
            J = prr3.jacobians(design, x, y, t, mode)
            ok, m, w, C = oracle_legs(design, x, y, t, mode)
            assert ok
            np.testing.assert_allclose(J.A[:, :2], w, rtol=1e-9, atol=1e-9 * design.R)
            third = np.einsum("ij,ij->i", w, (C - [x, y]) @ E.T)
            np.testing.assert_allclose(J.A[:, 2], third, rtol=1e-9, atol=1e-9 * design.R ** 2)
            np.testing.assert_allclose(np.diag(J.B), m, rtol=1e-9)
            np.testing.assert_allclose(J.A_bar[:, 2], J.A[:, 2] / design.L, rtol=1e-12)
            np.testing.assert_allclose(J.K_bar, J.A_bar / m[:, None], rtol=1e-12)


@pytest.mark.parametrize("name", ARCHS)
def test_conditioning_matches_svd(name, rng):
    design = DESIGNS[name]
    for mode in modes_of(name):
        P = random_poses(design, mode, 20, rng, min_m=0.0)
        c = prr3.inverse_conditions(design, *P.T, mode)
        ref = np.array([oracle_ic(design, x, y, t, mode) for x, y, t in P])
        np.testing.assert_allclose(np.stack([c.A_bar, c.B, c.K_bar], -1), ref, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("name", ARCHS)
def test_arcs_match_sampled_reachability(name, rng):
    design = DESIGNS[name]
    th = np.linspace(-np.pi, np.pi, 2001)
    ext = design.architecture.extent(design)
    found = 0
    for _ in range(40):
        x, y = rng.uniform(-0.8 * ext, 0.8 * ext, 2)
        arcs = prr3.reachable_theta_arcs(design, x, y)
        inside = np.zeros_like(th, dtype=bool)
        for s, e in arcs:
            tt = np.where(th < s, th + 2 * np.pi, th)
            inside |= (tt >= s) & (tt <= e)
        sampled = oracle_legs(design, x, y, th, 1)[0]
        # away from the arc ends (within 2 samples), the two agree exactly
        near = np.zeros_like(th, dtype=bool)
        for s, e in arcs:
            for v in (s, e):
                dv = np.abs(np.angle(np.exp(1j * (th - v))))
                near |= dv < 2 * (th[1] - th[0])
        assert np.array_equal(inside[~near], sampled[~near]), (x, y, arcs)
        found += bool(arcs.shape[0]) and not np.all(inside)
    assert found >= 5  # the sample met positions with partial arcs


@pytest.mark.parametrize("name", ["3-RPR", "3-RRR"])
def test_exact_optimum_matches_dense_reference(name):
    """(The 3-PRR has its own, larger version of this test in test_orientation.py.)"""
    design = DESIGNS[name]
    rng = np.random.default_rng(11)
    ext = design.architecture.extent(design)
    worst = 0.0
    for mode in modes_of(name):
        pts = []
        while len(pts) < (16 if len(modes_of(name)) == 1 else 4):
            x, y = rng.uniform(-0.7 * ext, 0.7 * ext, 2)
            if prr3.reachable_theta_arcs(design, x, y).shape[0]:
                pts.append((x, y))
        pts = np.array(pts)
        opt = prr3.best_over_theta(design, pts[:, 0], pts[:, 1], modes=(mode,))
        for (x, y), got in zip(pts, opt.best[:, 0, :]):
            ref = dense_reference(design, x, y, mode)
            ok = np.isfinite(ref)
            assert np.all(got[ok] >= ref[ok] - 1e-9), (x, y, mode, got, ref)
            worst = max(worst, float(np.max(np.abs(got[ok] - ref[ok]))))
    assert worst <= 1e-6, worst


@pytest.mark.parametrize("mode", [1, 3, 6])
def test_a_narrow_peak_far_above_its_samples_is_refined(mode):
    """3-RRR (default design) at P = (-170, 0): next to the end of the arc, 1/kappa(A_bar)
    has a peak about 0.005 rad wide, well above the coarse samples around it (0.44 against
    about 0.14 in mode 1).  The optimiser skips a local maximum of the samples that
    cannot beat the best so far (optimiser._GAIN); this one must still be refined."""
    d = prr3.RRRDesign()
    ref = dense_reference(d, -170.0, 0.0, mode, n=8000)
    got = prr3.best_over_theta(d, -170.0, 0.0, modes=(mode,)).value("A_bar", mode)
    assert ref[0] > 0.4
    assert abs(float(got) - ref[0]) <= 1e-6, (float(got), ref[0])


def test_rpr_radial_legs_are_a_parallel_singularity():
    """3-RPR with similar base and platform at P = O, theta = 0: the three legs are radial,
    their lines meet at O, and det A = 0 (Gosselin & Angeles 1990, type II singularity:
    concurrent leg axes).  A small rotation leaves it."""
    d = prr3.RPRDesign(200.0, 100.0, 50.0, 300.0)
    J0 = prr3.jacobians(d, 0.0, 0.0, 0.0, 1)
    J1 = prr3.jacobians(d, 0.0, 0.0, 0.3, 1)
    assert J0.ik.reachable and J1.ik.reachable
    assert abs(J0.det_A) < 1e-9 * abs(J1.det_A)
    assert prr3.inverse_conditions(d, 0.0, 0.0, 0.0, 1).A_bar < 1e-12
    # K is the matrix of unit leg directions u_i and moments u_i^T E (c_i - p) (the standard
    # 3-RPR Jacobian), evaluated here from the geometry alone
    C = J1.ik.C
    u = (C - d.A) / np.linalg.norm(C - d.A, axis=-1, keepdims=True)
    K_ref = np.column_stack([u, np.einsum("ij,ij->i", u, C @ E.T)])
    np.testing.assert_allclose(J1.K, K_ref, rtol=1e-12, atol=1e-12)


def test_rrr_concurrent_distal_links_are_a_parallel_singularity():
    """3-RRR: when the three distal links B_i C_i point at P their lines meet there, a
    parallel (type II) singularity, det A = 0 (Gosselin & Angeles 1990).  Built from the
    geometry: at P = O, theta = 0.4, B_i = C_i + l2 C_i / |C_i|, which fixes l1 = |B_i - A_i|."""
    R, r, l2, th = 200.0, 100.0, 120.0, 0.4
    C = r * np.stack([np.cos(th + PHI), np.sin(th + PHI)], -1)
    B = C + l2 * C / r
    A = R * np.stack([np.cos(PHI), np.sin(PHI)], -1)
    l1 = float(np.linalg.norm(B[0] - A[0]))
    d = prr3.RRRDesign(R, r, l1, l2)
    m = np.einsum("ij,ij->i", C - B, (B - A) @ E.T)
    mode = int(prr3.mode_of_signs(np.sign(m)))
    J = prr3.jacobians(d, 0.0, 0.0, th, mode)
    assert J.ik.reachable
    np.testing.assert_allclose(J.ik.B, B, atol=1e-9)
    typical = abs(prr3.jacobians(d, 0.0, 0.0, th + 0.5, mode).det_A)
    assert abs(J.det_A) < 1e-9 * typical


def test_rrr_aligned_links_are_a_serial_singularity():
    """3-RRR at the end of a leg's reach (|C_i - A_i| = l1 + l2) has m_i = 0: det B = 0."""
    d = prr3.RRRDesign(200.0, 100.0, 150.0, 150.0)
    x = 0.0
    # along the y axis, leg 3 (A_3 at the top) is fully stretched where |C_3 - A_3| = 300
    th = np.pi / 2 - PHI[2]  # theta = 0: C_3 = P + (0, r), straight below A_3 = (0, R)
    y = (d.A[2, 1] - 300.0) - d.r  # |C_3 - A_3| = l1 + l2
    ik = prr3.inverse_kinematics(d, x, y, th, 1)
    assert ik.reachable
    assert abs(ik.m[2]) < 1e-9 * np.max(np.abs(ik.m))
    assert prr3.inverse_conditions(d, x, y, th, 1).B < 1e-9


def test_rpr_has_one_mode():
    with pytest.raises(ValueError, match="mode must be 1: the 3-RPR has one working mode"):
        prr3.inverse_kinematics(DESIGNS["3-RPR"], 0.0, 0.0, 0.0, 2)
    with pytest.raises(ValueError, match="rho_min must be smaller than rho_max"):
        prr3.RPRDesign(200.0, 100.0, 300.0, 300.0)
    with pytest.raises(ValueError, match="^l1 must be a positive finite length in mm"):
        prr3.RRRDesign(l1=-1.0)


def test_rrr_joint_angles_are_absolute_and_wrapped(rng):
    d = DESIGNS["3-RRR"]
    for mode in modes_of("3-RRR"):
        for x, y, t in random_poses(d, mode, 3, rng):
            ik = prr3.inverse_kinematics(d, x, y, t, mode)
            assert np.all((ik.q > -np.pi) & (ik.q <= np.pi))
            np.testing.assert_allclose(ik.B, d.A + d.l1 * np.stack([np.cos(ik.q), np.sin(ik.q)], -1), atol=1e-9)
            np.testing.assert_allclose(np.linalg.norm(ik.C - ik.B, axis=-1), d.l2, rtol=1e-12)
