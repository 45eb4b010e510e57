"""Singularities, reachability margins and the exact workspace boundary for every architecture.

Each check is independent of the code it tests: reachability by dense theta sampling of the
inverse kinematics, the legs' slack from the designs' own lengths, det A sampled on both
sides of the curves, leg axes from the joints (``joints_to_legs``), arcs from
:func:`prr3.reachable_theta_arcs`.
"""
import math

import numpy as np
import pytest

import prr3
from prr3.arch import names
from prr3.analysis.boundary import EXACT_MARGINS, boundary_curves, exact_margin, margin_scale
from prr3.analysis.quadrature import reachable_positions
from prr3.analysis.singularities import (arc_start_pose, first_restricted_position, parallel_singularity_on_line,
                                         serial_scale)

DESIGNS = {
    "3-PRR": prr3.Design(),
    "3-RPR": prr3.RPRDesign(),
    "3-RRR": prr3.RRRDesign(),
    "3-RRR l1=160": prr3.RRRDesign(l1=160.0),
}
#: (theta, mode, x) with parallel singularities in the reachable plane, one on the line x = x, per
#: design (the 3-RPR's triangles are similar: at theta = 0 every pose is singular, det A = 0)
PARALLEL = {"3-PRR": (0.0, 2, 0.0), "3-RPR": (0.5, 1, -50.0), "3-RRR": (0.0, 1, 0.0),
            "3-RRR l1=160": (0.0, 1, 0.0)}


@pytest.fixture(params=list(DESIGNS), ids=list(DESIGNS))
def any_design(request):
    return request.param, DESIGNS[request.param]


def _bounds(design):
    """(lo, hi, squared) of each leg's reach, from the design's lengths."""
    if design.ARCH == "3-PRR":
        return -design.l, design.l, False
    if design.ARCH == "3-RPR":
        return design.rho_min, design.rho_max, True
    return abs(design.l1 - design.l2), design.l1 + design.l2, True


def _legs(design, x, y, th):
    """Per-leg reach value at poses (broadcast shape S + (3,)): h_i (3-PRR) or |C_i - A_i|."""
    x, y, th = (np.asarray(a, dtype=float)[..., None] for a in (x, y, th))
    ang = th + prr3.PHI
    cx = x + design.r * np.cos(ang) - design.A[:, 0]
    cy = y + design.r * np.sin(ang) - design.A[:, 1]
    if design.ARCH == "3-PRR":
        return cx * design.normal[:, 0] + cy * design.normal[:, 1]
    return np.hypot(cx, cy)


def _sampled_margin(design, x, y, th):
    """min over legs of the arc slack (mm for the 3-PRR, mm^2 of the squared distance otherwise)."""
    lo, hi, sq = _bounds(design)
    v = _legs(design, x, y, th)
    if sq:
        v, lo, hi = v * v, lo * lo, hi * hi
    return np.min(np.minimum(v - lo, hi - v), axis=-1)


def _theta_lipschitz(design):
    """A bound on |d(slack)/d theta| over the extent square: r (3-PRR) or 2 r max|P - A_i|."""
    if design.ARCH == "3-PRR":
        return design.r
    w = design.architecture.extent(design)
    return 2.0 * design.r * (math.sqrt(2.0) * w + design.R)


def _positions(design, rng, n_uniform=250, n_near=250):
    """Random positions: uniform over the extent square, and close to the exact boundary."""
    w = design.architecture.extent(design)
    pts = [rng.uniform(-w, w, (n_uniform, 2))]
    verts = np.concatenate(list(boundary_curves(design, step=2.0)))
    pick = verts[rng.integers(0, len(verts), n_near)]
    ang = rng.uniform(0, 2 * np.pi, n_near)
    rad = rng.uniform(0.5, 15.0, n_near)
    pts.append(pick + rad[:, None] * np.stack([np.cos(ang), np.sin(ang)], axis=-1))
    return np.concatenate(pts)


# ---------------------------------------------------------------- serial singularities

@pytest.mark.parametrize("name", ["3-PRR", "3-RRR", "3-RRR l1=160"])
def test_serial_singularity_at_an_arc_end(name):
    design = DESIGNS[name]
    scale = design.l if design.ARCH == "3-PRR" else design.l1 * design.l2
    assert serial_scale(design) == pytest.approx(scale)
    x, y, arcs = first_restricted_position(design, math.radians(-60))
    assert len(arcs) >= 1
    for mode in (1, 2):
        t = arc_start_pose(design, x, y, arcs[0, 0], mode)
        ik = prr3.inverse_kinematics(design, x, y, t, mode)
        assert ik.reachable
        assert np.min(np.abs(ik.m)) < 1e-4 * scale          # some m_i -> 0 at the arc end
        assert prr3.is_serial_singular(design, x, y, t, mode, tol=1e-4)
        mid = 0.5 * (arcs[0, 0] + arcs[0, 1])
        ik = prr3.inverse_kinematics(design, x, y, mid, mode)
        assert ik.reachable and np.min(np.abs(ik.m)) > 1e-6 * scale
        assert not prr3.is_serial_singular(design, x, y, mid, mode)


def test_rpr_has_no_serial_singularity_its_arcs_end_at_joint_limits():
    design = DESIGNS["3-RPR"]
    assert serial_scale(design) is None
    x, y, arcs = first_restricted_position(design, math.radians(-60))
    t = arc_start_pose(design, x, y, arcs[0, 0], 1)
    ik = prr3.inverse_kinematics(design, x, y, t, 1)
    assert ik.reachable
    at_limit = np.minimum(np.abs(ik.q - design.rho_min), np.abs(ik.q - design.rho_max))
    assert np.min(at_limit) < 1e-6                          # a leg at a joint limit
    assert np.min(np.abs(ik.m)) >= design.rho_min - 1e-6    # m_i = rho_i, never 0
    assert not prr3.is_serial_singular(design, x, y, t, 1, tol=0.5)
    ths = np.linspace(-np.pi, np.pi, 721)
    assert not np.any(prr3.is_serial_singular(design, x, y, ths, 1, tol=0.1))


def test_serial_singularity_rejects_bad_input():
    with pytest.raises(ValueError, match="tol"):
        prr3.is_serial_singular(DESIGNS["3-RRR"], 0.0, 0.0, 0.0, 1, tol=-1.0)
    with pytest.raises(ValueError, match="mode"):
        prr3.is_serial_singular(DESIGNS["3-RPR"], 0.0, 0.0, 0.0, 2)
    with pytest.raises(ValueError, match="mode"):
        prr3.parallel_singularity_curves(DESIGNS["3-RPR"], 0.0, 2, n=21)


# ---------------------------------------------------------------- parallel singularities

def test_parallel_singularity_curves_are_where_det_a_changes_sign(any_design):
    name, design = any_design
    theta, mode, _ = PARALLEL[name]
    curves = [c for c in prr3.parallel_singularity_curves(design, theta, mode, n=201) if len(c) >= 3]
    assert curves
    h = 2 * design.architecture.extent(design) / 200      # the grid spacing, mm
    pts, nrm = [], []
    for c in curves:
        tng = c[2:] - c[:-2]
        ok = np.linalg.norm(tng, axis=-1) > 0
        tng = tng[ok] / np.linalg.norm(tng[ok], axis=-1, keepdims=True)
        pts.append(c[1:-1][ok])
        nrm.append(np.stack([-tng[:, 1], tng[:, 0]], axis=-1))
    pts, nrm = np.concatenate(pts), np.concatenate(nrm)
    eps = 0.05 * h
    dp = prr3.jacobians(design, *(pts + eps * nrm).T, theta, mode).det_A
    dm = prr3.jacobians(design, *(pts - eps * nrm).T, theta, mode).det_A
    both = np.isfinite(dp) & np.isfinite(dm)
    assert both.mean() > 0.8
    assert np.mean(np.sign(dp[both]) != np.sign(dm[both])) > 0.9
    # and conversely: every sign change of det A between neighbours of a finer grid lies on a curve
    w = design.architecture.extent(design)
    g = np.linspace(-w, w, 401)
    X, Y = np.meshgrid(g, g)
    D = prr3.jacobians(design, X, Y, theta, mode).det_A
    ch = np.isfinite(D[:, :-1]) & np.isfinite(D[:, 1:]) & (np.sign(D[:, :-1]) * np.sign(D[:, 1:]) < 0)
    iy, ix = np.nonzero(ch)
    mids = np.stack([0.5 * (X[iy, ix] + X[iy, ix + 1]), Y[iy, ix]], axis=-1)
    allpts = np.concatenate(list(prr3.parallel_singularity_curves(design, theta, mode, n=201)))
    dist = np.min(np.linalg.norm(mids[:, None, :] - allpts[None, :, :], axis=-1), axis=1)
    assert np.mean(dist <= 2 * h) > 0.95


def test_leg_axes_meet_at_a_root_of_det_a(any_design):
    name, design = any_design
    theta, mode, x = PARALLEL[name]
    y = parallel_singularity_on_line(design, theta, mode, x=x)
    assert y is not None
    J = prr3.jacobians(design, x, y, theta, mode)
    typical = np.nanmedian(np.abs(prr3.jacobians(design, 0.0, np.linspace(-50, 50, 11), theta, mode).det_A))
    assert abs(float(J.det_A)) < 1e-8 * typical
    assert prr3.is_parallel_singular(design, x, y, theta, mode, tol=1e-6)
    Q = prr3.leg_axes_meeting_point(design, x, y, theta, mode)
    assert np.all(np.isfinite(Q))
    B, _ = design.architecture.joints_to_legs(design, J.ik.q)   # B_i from the joints (3-RPR: A_i)
    for i in range(3):
        u = J.ik.C[i] - B[i]
        u = u / np.linalg.norm(u)
        d = Q - J.ik.C[i]
        assert abs(u[0] * d[1] - u[1] * d[0]) < 1e-6 * (1.0 + np.linalg.norm(d))


def test_meeting_point_is_nan_where_unreachable(any_design):
    _, design = any_design
    w = design.architecture.extent(design)
    Q = prr3.leg_axes_meeting_point(design, [0.0, 2 * w], [0.0, 0.0], 0.0, 1)
    assert Q.shape == (2, 2) and np.all(np.isnan(Q[1]))


# ---------------------------------------------------------------- margins

def test_orientation_margin_is_the_distance_slack(any_design, rng):
    _, design = any_design
    w = design.architecture.extent(design)
    x, y = rng.uniform(-0.4 * w, 0.4 * w, (2, 4000))
    th = rng.uniform(-np.pi, np.pi, 4000)
    lo, hi, _ = _bounds(design)
    v = _legs(design, x, y, th)
    want = np.min(np.minimum(v - lo, hi - v), axis=-1) if design.ARCH != "3-PRR" else \
        np.min(design.l - np.abs(v), axis=-1)
    got = prr3.orientation_margin(design, x, y, th)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-9 * hi)
    reach = prr3.inverse_kinematics(design, x, y, th, 1).reachable
    far = np.abs(got) > 1e-6
    assert far.mean() > 0.99 and 0.03 < reach.mean() < 0.97
    np.testing.assert_array_equal(got[far] >= 0, reach[far])
    with pytest.raises(ValueError, match="theta"):
        prr3.orientation_margin(design, 0.0, 0.0, np.inf)


def test_exact_margin_sign_is_reachability_and_it_is_the_true_max(any_design, rng):
    _, design = any_design
    P = _positions(design, rng)
    th = np.linspace(-np.pi, np.pi, 4000, endpoint=False)
    em = exact_margin(design, P[:, 0], P[:, 1])
    sampled = _sampled_margin(design, P[:, 0, None], P[:, 1, None], th).max(axis=-1)
    scale = margin_scale(design)
    # it is the true maximum: never below the samples, and above them by at most the sampling error
    slack = _theta_lipschitz(design) * (2 * np.pi / 4000)
    assert np.all(em >= sampled - 1e-9 * scale)
    assert np.all(em <= sampled + slack)
    # its sign is reachability, by dense sampling of the inverse kinematics
    reach = prr3.inverse_kinematics(design, P[:, 0, None], P[:, 1, None], th, 1).reachable.any(axis=-1)
    clear = np.abs(em) > slack
    assert clear.sum() > 300 and 0.1 < reach[clear].mean() < 0.9
    np.testing.assert_array_equal(em[clear] >= 0, reach[clear])
    # and that of the sampled workspace margin (mm) wherever the samples decide it
    wm = prr3.workspace_margin(design, P[:, 0], P[:, 1], n_theta=720)
    np.testing.assert_array_equal((wm >= 0)[clear & (wm >= 0)], (em >= 0)[clear & (wm >= 0)])
    np.testing.assert_array_equal(reachable_positions(design, P[:, 0], P[:, 1]), em >= -1e-9 * scale)


def test_margin_scales_and_registry():
    assert margin_scale(DESIGNS["3-PRR"]) == DESIGNS["3-PRR"].l
    assert margin_scale(DESIGNS["3-RPR"]) == pytest.approx(300.0 ** 2)
    assert margin_scale(DESIGNS["3-RRR l1=160"]) == pytest.approx(310.0 ** 2)
    assert set(EXACT_MARGINS) == set(names()) >= {"3-PRR", "3-RPR", "3-RRR"}
    with pytest.raises(ValueError, match="x must be finite"):
        exact_margin(DESIGNS["3-RRR"], np.nan, 0.0)


# ---------------------------------------------------------------- the exact boundary

def test_boundary_curves_are_closed_and_on_the_zero_set(any_design, rng):
    _, design = any_design
    step = 2.0
    curves = list(boundary_curves(design, step=step))
    assert len(curves) >= 1
    for c in curves:
        np.testing.assert_allclose(c[0], c[-1], atol=1e-6)
    verts = np.concatenate(curves)
    m = exact_margin(design, verts[:, 0], verts[:, 1])
    if design.ARCH == "3-PRR":
        lip = np.ones(len(verts))
    else:   # |grad_P |C_i - A_i|^2| = 2 |C_i - A_i| <= 2 (|P - A_i| + r)
        lip = 2 * (np.max(np.linalg.norm(verts[:, None, :] - design.A, axis=-1), axis=-1) + design.r)
    assert np.all(np.abs(m) <= lip * step)
    # a few steps either side of a vertex (along the curve's normal) one point is reachable, the other not
    flips = []
    for c in curves:
        idx = rng.integers(1, len(c) - 1, min(40, len(c) - 2))
        tng = c[idx + 1] - c[idx - 1]
        nrm = np.stack([-tng[:, 1], tng[:, 0]], axis=-1) / np.linalg.norm(tng, axis=-1, keepdims=True)
        for p, n in zip(c[idx], nrm):
            a = len(prr3.reachable_theta_arcs(design, *(p + 3 * step * n))) > 0
            b = len(prr3.reachable_theta_arcs(design, *(p - 3 * step * n))) > 0
            flips.append(a != b)
    assert np.mean(flips) > 0.95


def test_candidate_orientations_hold_the_max_for_legs_of_unequal_ranges(rng):
    """The closed form itself (boundary._candidates, private) on random sinusoids whose bounds
    differ from leg to leg (no registered architecture has such legs): the kink of a leg's
    two slacks at the middle of its range is a candidate too."""
    from prr3.analysis.boundary import _candidates
    n = 400
    c = rng.uniform(-1.0, 1.0, (n, 3))
    amp = rng.uniform(0.0, 1.5, (n, 3))
    delta = rng.uniform(-np.pi, np.pi, (n, 3))
    lo = rng.uniform(-1.5, -0.2, (n, 3))
    hi = lo + rng.uniform(0.3, 2.5, (n, 3))
    th = _candidates(c, amp, delta, lo, hi)
    v = c[:, None, :] + amp[:, None, :] * np.cos(th[:, :, None] + delta[:, None, :])
    best = np.max(np.min(np.minimum(v - lo[:, None], hi[:, None] - v), axis=-1), axis=-1)
    ts = np.linspace(-np.pi, np.pi, 20000, endpoint=False)
    v = c[:, None, :] + amp[:, None, :] * np.cos(ts[None, :, None] + delta[:, None, :])
    sampled = np.max(np.min(np.minimum(v - lo[:, None], hi[:, None] - v), axis=-1), axis=-1)
    assert np.all(best >= sampled - 1e-12)
    assert np.all(best <= sampled + 1.5 * 2 * np.pi / 20000)
