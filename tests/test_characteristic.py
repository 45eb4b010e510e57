"""The characteristic length of any architecture (prr3.analysis.characteristic, ``isotropy``):
isotropy checked by numpy's singular values, the 3-PRR's sqrt(2) r, a dense search of poses x L."""
import contextlib
import io
import json
import math

import numpy as np
import pytest

import prr3
from prr3.analysis.characteristic import find_characteristic_length, isotropy_residual
from prr3.cli import main

DESIGNS = {"3-PRR": prr3.Design(), "3-PRR r=80": prr3.Design(R=200.0, r=80.0, l=250.0),
           "3-RPR": prr3.RPRDesign(), "3-RRR": prr3.RRRDesign()}


def svd_kappa(design, x, y, theta, mode, L):
    """kappa(K_bar) from numpy's SVD of prr3.jacobians(...).K_bar (independent of the kernels)."""
    K = prr3.jacobians(design.replace(L=L), x, y, theta, mode).K_bar
    s = np.linalg.svd(K, compute_uv=False)
    return s[..., 0] / s[..., -1]


def dense_min_kappa(design, mode, L, n=31, n_theta=48):
    """The smallest kappa(K_bar) over a grid of poses (numpy SVD), at one L."""
    w = design.architecture.extent(design)
    X, Y = np.meshgrid(np.linspace(-w, w, n), np.linspace(-w, w, n))
    best = np.inf
    for t in np.linspace(-math.pi, math.pi, n_theta, endpoint=False):
        J = prr3.jacobians(design.replace(L=L), X, Y, t, mode)
        ok = J.ik.reachable & np.all(J.ik.m != 0, axis=-1)
        if ok.any():
            s = np.linalg.svd(J.K_bar[ok], compute_uv=False)
            best = min(best, float(np.min(s[:, 0] / s[:, -1])))
    return best


@pytest.mark.parametrize("name", ["3-PRR", "3-RPR", "3-RRR"])
def test_isotropic_pose_has_equal_singular_values_and_no_larger_L_has_one(name):
    d = DESIGNS[name]
    c = find_characteristic_length(d, 1, n_theta=72)
    assert c.isotropic and c.definition == "isotropic" and c.kappa_min == pytest.approx(1.0, abs=1e-9)
    x, y, t = c.pose
    assert svd_kappa(d, x, y, t, 1, c.L) == pytest.approx(1.0, abs=1e-9)
    # the dense search: isotropic (to the grid) at L, and nowhere at 5 % more
    assert dense_min_kappa(d, 1, c.L) < 1.005  # the grid misses the isotropic theta by < 3.75 deg
    assert dense_min_kappa(d, 1, 1.05 * c.L) > 1.04
    lo, hi = c.L_range
    assert lo < hi == pytest.approx(c.L)


@pytest.mark.parametrize("name", ["3-PRR", "3-PRR r=80"])
def test_the_3prr_characteristic_length_is_the_papers(name):
    d = DESIGNS[name]
    c = find_characteristic_length(d, 1, n_theta=36, n_xy=21)
    assert c.L == pytest.approx(math.sqrt(2.0) * d.r, rel=1e-12)
    assert abs(c.pose[0]) < 1e-9 and abs(c.pose[1]) < 1e-9  # at P = O


def test_the_3prr_paper_pose_in_mode_2_is_isotropic_too():
    """At P = O, theta = pi/3 (r = R/2: each leg along its slider) flipping a leg flips both w_i and
    m_i: the rows of K are unchanged, so mode 2 has the isotropic pose of mode 1."""
    c = find_characteristic_length(prr3.Design(), 2, n_theta=72)
    assert c.isotropic and c.L == pytest.approx(math.sqrt(2.0) * 100.0, rel=1e-12)
    assert c.pose[2] == pytest.approx(math.pi / 3, abs=1e-6)


def test_residual_vanishes_exactly_at_the_symmetric_poses():
    d = prr3.Design()
    th = np.linspace(-1.0, 2.0, 7)
    e, L = isotropy_residual(d, 0.0, 0.0, th, 1)
    ok = np.isfinite(L)
    assert ok.sum() >= 5 and np.max(np.abs(e[ok])) < 1e-12
    # L* = sqrt(2) * (distance from P to the leg axes): the paper's sqrt(2) r |sin gamma|
    g = prr3.gamma_angles(d, 0.0, 0.0, th[ok], 1)
    np.testing.assert_allclose(L[ok], math.sqrt(2.0) * 100.0 * np.abs(np.sin(g[:, 0])), rtol=1e-12)
    e, _ = isotropy_residual(d, 30.0, -10.0, 0.4, 1)
    assert np.linalg.norm(e) > 1e-3  # off the symmetric poses it does not vanish


def test_3rrr_mode_2_has_no_isotropic_pose_and_min_kappa_is_at_most_the_dense_one():
    d = prr3.RRRDesign()
    c = find_characteristic_length(d, 2, n_theta=36, n_xy=25)
    assert not c.isotropic and c.definition == "min-kappa" and c.L_range is None
    x, y, t = c.pose
    assert svd_kappa(d, x, y, t, 2, c.L) == pytest.approx(c.kappa_min, rel=1e-9)
    # a dense search of poses x L within the bounds finds nothing better
    dense = min(dense_min_kappa(d, 2, L, n=31, n_theta=36) for L in np.geomspace(14.2, 1414.0, 6))
    assert c.kappa_min <= dense + 1e-9
    # the measured degeneracy: kappa keeps falling as L shrinks (at a parallel singularity), so the
    # minimum lies at the lower bound of the search, 0.1 sqrt(2) r
    assert c.at_bound and c.L == pytest.approx(0.1 * math.sqrt(2.0) * d.r, rel=1e-6)


def run(*args):
    """``python -m prr3 args`` in this process (the command line's one error path included)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(list(args))
    return rc, out.getvalue(), err.getvalue()


def test_isotropy_command_json_contract():
    rc, out, err = run("isotropy", "--arch", "3-RRR", "--mode", "1", "--n-theta", "36", "--json")
    assert rc == 0, err
    d = json.loads(out)
    assert list(d) == ["arch", "mode", "L", "kappa_min", "isotropic", "definition", "pose"]
    assert list(d["pose"]) == ["x", "y", "theta"]
    assert d["arch"] == "3-RRR" and d["mode"] == 1 and d["isotropic"] is True and d["definition"] == "isotropic"
    assert d["kappa_min"] >= 1.0 and d["kappa_min"] == pytest.approx(1.0, abs=1e-9)
    assert -math.pi < d["pose"]["theta"] <= math.pi
    assert svd_kappa(prr3.RRRDesign(), d["pose"]["x"], d["pose"]["y"], d["pose"]["theta"], 1,
                     d["L"]) == pytest.approx(1.0, abs=1e-9)


@pytest.mark.parametrize("args, words", [
    (["--arch", "3-RPR", "--mode", "2"], "the 3-RPR has one working mode"),
    (["--mode", "9"], "mode must be an integer in 1..8"),
    (["--mode", "1", "--L", "100"], "--L cannot be given"),
    (["--mode", "1", "--n-theta", "4"], "n-theta must be an integer in 8..3600"),
    (["--mode", "1", "--r", "0"], "r must be a positive finite length"),
    (["--arch", "3-RRR", "--mode", "1", "--l", "100"], "--l is not an option of the 3-RRR"),
    ([], "the following arguments are required: --mode"),
])
def test_isotropy_bad_input_is_one_line_exit_2(args, words):
    rc, out, err = run("isotropy", *args)
    assert rc == 2 and out == "" and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1 and words in err, err


@pytest.mark.parametrize("arch", ["3-PRR", "3-RPR", "3-RRR"])
def test_no_pose_needs_a_length_above_sqrt2_r(arch):
    # the bound of the module docstring: |k_i| = |w_i| delta_i with delta_i <= r; checked from the
    # Jacobians directly, not through isotropy_residual
    d = prr3.architecture(arch).design()
    rng = np.random.default_rng(7)
    n = 4000
    x, y = rng.uniform(-250, 250, (2, n))
    th = rng.uniform(-np.pi, np.pi, n)
    for mode in d.architecture.modes[:3]:
        J = prr3.jacobians(d, x, y, th, mode)
        ok = J.ik.reachable & np.all(np.abs(J.ik.m) > 1e-6, axis=-1)
        U = J.A[ok][:, :, :2] / J.ik.m[ok][:, :, None]
        k = J.A[ok][:, :, 2] / J.ik.m[ok]
        L_star = np.sqrt(2.0) * np.linalg.norm(k, axis=-1) / np.linalg.norm(U, axis=(-2, -1))
        assert ok.sum() > 100
        assert np.all(L_star <= np.sqrt(2.0) * d.r * (1 + 1e-12))


def test_the_centre_shortcut_agrees_with_the_grid_search():
    # 3-RRR mode 1: the search over the whole grid (without the shortcut at P = O) finds isotropic
    # poses whose largest L is the bound the shortcut returns
    from prr3.analysis.characteristic import _grid, _refine_max, _roots_at
    d = prr3.RRRDesign()
    c = prr3.find_characteristic_length(d, 1, n_theta=36)
    thetas = -np.pi + 2 * np.pi * np.arange(36) / 36
    found = _roots_at(d, 1, thetas, _grid(d, 21))
    assert found
    L, x, y, t = _refine_max(d, 1, max(found), 2 * np.pi / 36)
    assert c.L == np.sqrt(2.0) * d.r
    assert L <= c.L * (1 + 1e-12) and L == pytest.approx(c.L, rel=1e-7)


def test_a_design_without_L_takes_its_own_characteristic_length():
    # short links: the bound sqrt(2) r is not attained (the leg cannot be perpendicular to PC_i
    # at P = O), the grid search finds L = 122.47 mm; index, without --L, normalises with it
    from prr3.analysis.characteristic import design_length, with_design_length
    d = prr3.RRRDesign(l1=60.0, l2=60.0)
    c = design_length(d)
    assert c.definition == "isotropic" and c.L < 0.99 * math.sqrt(2.0) * d.r
    assert svd_kappa(d, *c.pose, 1, c.L) == pytest.approx(1.0, abs=1e-9)
    assert with_design_length(d).L == c.L
    assert with_design_length(prr3.RRRDesign()).L == math.sqrt(2.0) * 100.0
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["index", "--arch", "3-RRR", "--l1", "60", "--l2", "60", "--modes", "1", "--step", "20",
                     "--n-theta", "36", "--json"]) == 0
    got = json.loads(out.getvalue())["modes"]["1"]["K_bar"]
    own = prr3.design_index(d.replace(L=c.L), modes=(1,), step=20.0, n_theta=36).modes[1].K_bar
    borrowed = prr3.design_index(d, modes=(1,), step=20.0, n_theta=36).modes[1].K_bar
    assert got == pytest.approx(own, rel=1e-12) and abs(own - borrowed) > 1e-3
