"""The exact best-over-theta optimum against an independent dense reference."""
import numpy as np
import pytest

import prr3
from oracles import dense_reference, oracle_ic  # noqa: F401  (oracle_ic: benchmarks/loci.py)


def test_exact_optimum_matches_dense_reference(design):
    rng = np.random.default_rng(7)
    n_per_mode = 12  # 8 modes x 12 = 96 positions (each a dense 20000-sample reference: ~0.3 s)
    worst = 0.0
    checked = 0
    for mode in range(1, 9):
        pts = []
        while len(pts) < n_per_mode:
            x, y = rng.uniform(-350, 350, 2)
            if prr3.reachable_theta_arcs(design, x, y).shape[0]:
                pts.append((x, y))
        pts = np.array(pts)
        opt = prr3.best_over_theta(design, pts[:, 0], pts[:, 1], modes=(mode,))
        for (x, y), got in zip(pts, opt.best[:, 0, :]):
            ref = dense_reference(design, x, y, mode)
            ok = np.isfinite(ref)
            # the exact optimum is never below the dense one, and agrees within 1e-6
            assert np.all(got[ok] >= ref[ok] - 1e-9)
            worst = max(worst, float(np.max(np.abs(got[ok] - ref[ok]))))
            checked += 1
    assert checked == 96
    assert worst <= 1e-6, worst


def test_arcs_match_sampled_reachability(design, rng):
    th = np.linspace(-np.pi, np.pi, 4001)
    for _ in range(60):
        x, y = rng.uniform(-400, 400, 2)
        arcs = prr3.reachable_theta_arcs(design, x, y)
        inside = np.zeros_like(th, dtype=bool)
        for s, e in arcs:
            inside |= ((th - s) % (2 * np.pi) <= (e - s) + 1e-12)
        margin = prr3.orientation_margin(design, x, y, th)
        sure = np.abs(margin) > 1e-6
        np.testing.assert_array_equal(inside[sure], (margin >= 0)[sure])


def test_grid_method_is_plain_sampling(design):
    x, y = 40.0, -25.0
    g = prr3.best_over_theta(design, x, y, modes=(1, 2), n_theta=24, method="grid")
    th = -np.pi + 2 * np.pi * np.arange(24) / 24
    for q, mode in enumerate((1, 2)):
        c = prr3.inverse_conditions(design, x, y, th, mode)
        for w, name in enumerate(prr3.MATRICES):
            v = np.where(c.reachable, getattr(c, name), -1)
            assert g.best[q, w] == pytest.approx(v.max(), abs=1e-12)


def test_edge_optimum_exists_for_A_bar(design):
    """Somewhere the A_bar optimum sits at an arc end (m_i = 0), where B and K_bar are 0."""
    G = prr3.position_grid(design, step=20.0)
    X, Y = G.mesh()
    o = prr3.best_over_theta(design, X, Y, modes=(1,))
    frac = o.at_edge[..., 0, 0][o.reachable].mean()
    assert 0.15 < frac < 0.6
    assert not o.at_edge[..., 0, 2][o.reachable].any()


def test_bad_arguments(design):
    with pytest.raises(ValueError, match="n_theta must be an integer in 8"):
        prr3.best_over_theta(design, 0, 0, n_theta=3)
    with pytest.raises(ValueError, match="method must be one of 'exact', 'grid'"):
        prr3.best_over_theta(design, 0, 0, method="fast")
    with pytest.raises(ValueError, match="mode must be an integer working mode"):
        prr3.best_over_theta(design, 0, 0, modes=(0,))
    with pytest.raises(ValueError, match="^x must be finite"):
        prr3.best_over_theta(design, np.nan, 0)
