"""prr3.analysis.zones: the best rectangle against the best square of the same area.

Independent facts: on a constant field every zone scores the constant (a tie, which the square
keeps); on a field elongated along x the best rectangle is wide, along y tall, and on a field
symmetric under x <-> y with a round peak the square wins; the winner's mean is the plain mean of
its nodes and no other placement of that shape does better (brute force); zones never cover an
unreachable node; and on the paper's design the study runs on the loci with both zones of one area.
"""
import math

import numpy as np
import pytest

import prr3
from prr3.analysis.zones import (best_zone, compare_zones, margin_change, rectangle_shapes,
                                 zone_study)


def gaussian(sx, sy, n=41, step=1.0):
    c = step * (np.arange(n) - n // 2)
    X, Y = np.meshgrid(c, c)
    return np.exp(-(X / sx) ** 2 - (Y / sy) ** 2), c


def test_shapes_have_the_area_and_the_aspect_limit():
    assert rectangle_shapes(36, 4.0) == [(3, 12), (4, 9), (9, 4), (12, 3)]
    assert rectangle_shapes(36, 2.0) == []
    for a, b in rectangle_shapes(144, 9.0):
        assert a * b == 144 and a != b and max(a, b) <= 9 * min(a, b)


def test_constant_field_is_a_tie():
    F = np.full((30, 40), 0.37)
    c = compare_zones(F, 6)
    assert c.square.mean == pytest.approx(0.37) and c.rectangle.mean == pytest.approx(0.37)
    assert abs(c.margin) < 1e-12 and not c.rectangle_wins
    assert c.square.area == c.rectangle.area == 36.0


@pytest.mark.parametrize("sx, sy, wide", [(12.0, 3.0, True), (3.0, 12.0, False)])
def test_elongated_field_makes_the_best_rectangle_long_that_way(sx, sy, wide):
    F, c = gaussian(sx, sy)
    cmp = compare_zones(F, 6, max_aspect=4.0, x=c, y=c)
    assert cmp.rectangle_wins and cmp.margin > 0.05
    r = cmp.rectangle
    assert (r.columns > r.rows) == wide
    for z in (r, cmp.square):                    # centred on the peak, to half a step (even sizes)
        assert abs(z.x) <= 0.5 and abs(z.y) <= 0.5


def test_round_peak_makes_the_square_win():
    F, c = gaussian(5.0, 5.0)
    cmp = compare_zones(F, 6, max_aspect=4.0, x=c, y=c)
    assert cmp.margin < 0 and not cmp.rectangle_wins


def test_best_zone_against_brute_force():
    rng = np.random.default_rng(2)
    F = rng.random((12, 15))
    F[3, 4] = np.nan                             # an unreachable node: no zone may cover it
    for cols, rows in ((3, 4), (5, 2), (1, 1), (15, 1)):
        z = best_zone(F, cols, rows)
        best = -np.inf
        for i in range(F.shape[0] - rows + 1):
            for j in range(F.shape[1] - cols + 1):
                block = F[i:i + rows, j:j + cols]
                if np.isfinite(block).all():
                    best = max(best, block.mean())
        assert z.mean == pytest.approx(best, abs=1e-12)
        assert (z.columns, z.rows, z.width, z.height) == (cols, rows, float(cols), float(rows))


def test_no_room_gives_none():
    F = np.full((5, 5), 1.0)
    F[2, :] = np.nan
    assert best_zone(F, 3, 3) is None
    c = compare_zones(F, 3)
    assert c.square is None and math.isnan(c.margin) and not c.rectangle_wins


@pytest.mark.parametrize("kw, match", [({"side": 1}, "side"), ({"side": 4, "max_aspect": 1.0}, "max_aspect")])
def test_bad_arguments(kw, match):
    with pytest.raises(ValueError, match=match):
        compare_zones(np.ones((10, 10)), **kw)


def test_study_on_the_paper_design():
    design = prr3.Design(200.0, 100.0, 200.0)
    st = zone_study(design, modes=(1, 2), matrices=("K_bar",), sides=(80.0, 120.0), step=20.0, n_theta=72)
    assert len(st.comparisons) == 4 and st.step == 20.0
    for c in st.comparisons:
        assert c.square.area == c.rectangle.area == c.area
        # every node of either zone is reachable and its mean is the mean of the loci there
        for z in (c.square, c.rectangle):
            xs = st.loci.grid.x[np.abs(st.loci.grid.x - z.x) < z.width / 2]
            ys = st.loci.grid.y[np.abs(st.loci.grid.y - z.y) < z.height / 2]
            assert xs.size == z.columns and ys.size == z.rows
            ix = np.searchsorted(st.loci.grid.x, xs)
            iy = np.searchsorted(st.loci.grid.y, ys)
            block = st.loci.value("K_bar", c.mode)[np.ix_(iy, ix)]
            assert np.isfinite(block).all() and block.mean() == pytest.approx(z.mean, abs=1e-12)
    rows = st.table().splitlines()
    assert st.caption() == "grid step 20 mm, rectangles of aspect <= 4"
    assert len(rows) == 2 + len(st.comparisons) and rows[0].startswith("|   mode | matrix")
    c = st.comparisons[0]
    assert f"{c.square.mean:.4f}" in rows[2] and f"{c.margin:+.4f}" in rows[2]
    again = zone_study(design, modes=(1, 2), matrices=("K_bar",), sides=(80.0, 120.0), loci=st.loci)
    assert margin_change(st, again) == 0.0
    with pytest.raises(ValueError, match="whole number"):
        zone_study(design, sides=(50.0,), loci=st.loci)
    with pytest.raises(ValueError, match="no working mode"):
        zone_study(design, modes=(3,), loci=st.loci)
