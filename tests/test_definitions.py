"""The global index under each definition (prr3.analysis.definitions, prr3.engine.interior).

Checked against facts that do not come from the code under test: a dense plain theta scan
(prr3.inverse_conditions at 40 000 orientations, reachability as that function decides it, no
arcs), the isotropic pair of the paper's design at P = O (notebook 3: theta = 60 deg with det A > 0
and theta = -66.87 deg with det A < 0, both with 1/kappa = 1), the vanishing of 1/kappa(B) and
1/kappa(K_bar) at every arc end of the 3-PRR (m_i = 0 there), and the paper protocol computed by
the independent NumPy path of prr3.analysis.protocols.
"""
import math

import numpy as np
import pytest

import prr3
from prr3.analysis.definitions import DEFINITIONS, index_definitions, interior_optimum
from prr3.analysis.protocols import scan_protocols

D = prr3.PAPER_DESIGN
MATRICES = prr3.MATRICES


@pytest.fixture(scope="module")
def grid20():
    lo = prr3.compute_loci(D, step=20.0, modes=(1, 2))
    X, Y = lo.grid.mesh()
    r = lo.reachable
    return lo, X[r], Y[r], interior_optimum(D, X[r], Y[r], modes=(1, 2))


def _edge(lo, matrix, mode):
    return lo.optimum.at_edge[..., lo.modes.index(mode), MATRICES.index(matrix)][lo.reachable]


def test_interior_never_exceeds_the_supremum(grid20):
    lo, x, y, io = grid20
    for m in (1, 2):
        for n in MATRICES:
            a, b = lo.value(n, m)[lo.reachable], io.value(n, m)
            ok = np.isfinite(b)
            assert ok.mean() > 0.9
            assert np.all(b[ok] <= a[ok] + 1e-12), (m, n)


def test_interior_equals_the_supremum_where_that_is_interior(grid20):
    lo, x, y, io = grid20
    for m in (1, 2):
        for n in MATRICES:
            inner = ~_edge(lo, n, m)
            a, b = lo.value(n, m)[lo.reachable][inner], io.value(n, m)[inner]
            assert np.all(np.isfinite(b)), (m, n)
            np.testing.assert_allclose(b, a, rtol=0, atol=1e-12)


def test_interior_is_below_the_supremum_at_an_arc_end_optimum(grid20):
    lo, x, y, io = grid20
    for m in (1, 2):
        edge = _edge(lo, "A_bar", m)
        assert 0.1 < edge.mean() < 0.5             # a sixth to a third of the positions (notebook 5)
        a, b = lo.value("A_bar", m)[lo.reachable][edge], io.value("A_bar", m)[edge]
        ok = np.isfinite(b)
        assert np.all(b[ok] < a[ok]), m
    # B and K_bar vanish at every arc end of the 3-PRR (m_i = 0): their best is always interior
    for n in ("B", "K_bar"):
        assert not _edge(lo, n, 1).any() and not _edge(lo, n, 2).any()


def _dense_interior_best(x, y, mode, n=40000):
    """Largest interior local maximum of the plain samples theta_j = -pi + 2 pi j / n, per matrix:
    a sample counts if it and both neighbours are reachable and it is not below them."""
    th = -math.pi + 2 * math.pi * np.arange(n) / n
    c = prr3.inverse_conditions(D, np.full(n, x), np.full(n, y), th, mode)
    out = {}
    for name in MATRICES:
        v = np.where(c.reachable, np.asarray(getattr(c, name), dtype=float), -1.0)
        vp, vn = np.roll(v, 1), np.roll(v, -1)
        peak = (v > 0) & (vp >= 0) & (vn >= 0) & (v >= vp) & (v >= vn)
        out[name] = float(v[peak].max()) if peak.any() else math.nan
    return out


def test_interior_matches_a_dense_theta_scan(grid20):
    lo, x, y, io = grid20
    rng = np.random.default_rng(19)
    edge = np.flatnonzero(_edge(lo, "A_bar", 1))
    other = np.flatnonzero(~_edge(lo, "A_bar", 1))
    picks = np.concatenate([rng.choice(edge, 8, replace=False), rng.choice(other, 4, replace=False)])
    checked = 0
    for p in picks:
        for m in (1, 2):
            dense = _dense_interior_best(x[p], y[p], m)
            for name in MATRICES:
                b = float(io.value(name, m)[p])
                if math.isnan(dense[name]):
                    assert math.isnan(b), (x[p], y[p], m, name)
                    continue
                # the refined maximum is never below a sample near it, and the samples come within
                # a cell (1.6e-4 rad) of it: a kink of slope <= 1 moves them by <= 1.6e-4
                assert b >= dense[name] - 1e-9, (x[p], y[p], m, name)
                assert b - dense[name] < 2e-4, (x[p], y[p], m, name, b, dense[name])
                checked += 1
    assert checked >= 60


def test_the_isotropic_pair_at_the_centre():
    # mode 1 at P = O: two isotropic orientations, theta = 60 deg (det A > 0) and -66.87 deg (det A < 0)
    io = interior_optimum(D, 0.0, 0.0, modes=(1,))
    assert io.value("A_bar", 1) == pytest.approx(1.0, abs=1e-9)
    assert io.value("K_bar", 1) == pytest.approx(1.0, abs=1e-9)
    plus = interior_optimum(D, 0.0, 0.0, modes=(1,), signs=(1,))
    minus = interior_optimum(D, 0.0, 0.0, modes=(1,), signs=(-1,))
    for res, sign in ((plus, 1), (minus, -1)):
        t = float(res.theta[..., 0, 0])
        assert res.value("A_bar", 1) == pytest.approx(1.0, abs=1e-9)
        assert np.sign(prr3.jacobians(D, 0.0, 0.0, t, 1).det_A) == sign
    assert float(plus.theta[..., 0, 0]) == pytest.approx(math.pi / 3, abs=1e-6)
    assert math.degrees(float(minus.theta[..., 0, 0])) == pytest.approx(-66.87, abs=0.01)


def test_the_sign_restriction_only_removes_maxima(grid20):
    lo, x, y, io = grid20
    sub = slice(0, None, 7)
    res = interior_optimum(D, x[sub], y[sub], modes=(1, 2), signs=(1, -1))
    for m in (1, 2):
        for n in MATRICES:
            a, b = io.value(n, m)[sub], res.value(n, m)
            ok = np.isfinite(b)
            assert np.all(np.isfinite(a[ok])) and np.all(b[ok] <= a[ok] + 1e-15)
            th = res.theta[..., res.modes.index(m), MATRICES.index(n)][ok]
            s = np.sign(prr3.jacobians(D, x[sub][ok], y[sub][ok], th, m).det_A)
            assert np.all(s == (1 if m == 1 else -1))


def test_unreachable_positions_have_no_value():
    io = interior_optimum(D, [1e4, 0.0], [0.0, 0.0], modes=(1,))
    assert io.reachable.tolist() == [False, True]
    assert np.isnan(io.best[0]).all() and (io.count[0] == 0).all()
    with pytest.raises(ValueError):
        interior_optimum(D, 0.0, 0.0, modes=(1,), signs=(2,))


@pytest.fixture(scope="module")
def defs20():
    return index_definitions(D, step=20.0, aspect_step=40.0, aspect_n_theta=90)


def test_index_definitions_orders_and_agrees(defs20):
    R = defs20
    assert [r.key for r in R.rows] == [k for k in DEFINITIONS for _ in (1, 2)]
    for m in (1, 2):
        assert R.value("interior", m, "A_bar") < R.value("supremum", m, "A_bar")
        for n in ("B", "K_bar"):    # interior everywhere on the 3-PRR: the same nodes, the same mean
            assert R.value("interior", m, n) == pytest.approx(R.value("supremum", m, n), abs=1e-12)
            assert R.none_fraction[m][n] == 0.0 and R.edge_fraction[m][n] == 0.0
        assert 0.0 < R.none_fraction[m]["A_bar"] < R.edge_fraction[m]["A_bar"]
        assert R.row("interior", m).n_positions["A_bar"] < R.row("supremum", m).n_positions["A_bar"]
    # more interior maxima than kept, none of the kept in the aspect: only at O, where every leg is
    # alike, 1/kappa(B) = 1 at every orientation and every sample is a (flat) maximum
    assert R.top_overflow <= 1
    text = R.table()
    assert all(label in text for label, _ in DEFINITIONS.values())
    lines = text.splitlines()  # a Markdown table: a row per definition and mode, then the paper's
    assert len(lines) == 2 + len(R.rows) + 2 and lines[-1].startswith("| paper, Table 1")
    assert "A_bar - paper" in lines[0] and "A_bar - paper" not in R.table(paper=None)


def test_the_protocol_row_is_the_paper_protocol(defs20):
    ref = scan_protocols(D, theta_steps=(15,), phases=(0,), grid_steps=(10.0,), grid_offsets=(0.0,),
                         resolution=15.0).results[0]
    for m in (1, 2):
        row = defs20.row("protocol", m)
        assert row.step == 10.0 and row.coarse is None
        for n in ("B", "K_bar"):
            assert row.values[n] == pytest.approx(ref.index[m][n], abs=1e-9)
        # A_bar: a sample exactly on an arc end (a leg perpendicular to its slider) is evaluated by two
        # round-offs, and A_bar's cusp there is steep (notebook 6): the paths differ by 2e-4
        assert row.values["A_bar"] == pytest.approx(ref.index[m]["A_bar"], abs=5e-4)
        assert row.n_positions["B"] == ref.n_positions[m]
    assert defs20.max_gap("protocol") < 0.004          # notebook 6: within 0.004 of every entry


def test_index_definitions_refuses_loci_of_another_grid():
    lo = prr3.compute_loci(D, step=40.0, modes=(1, 2))
    with pytest.raises(ValueError):
        index_definitions(D, step=20.0, exact=lo)
