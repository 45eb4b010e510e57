"""Aspects as connected regions (prr3.analysis.regions), checked against an independent flood fill."""
from __future__ import annotations

import math
from collections import deque

import numpy as np
import pytest
from scipy import ndimage

import prr3
from prr3.analysis.regions import CELLS_MAX, AspectRegions, aspect_regions, label_periodic

STEP, N_THETA = 20.0, 36
CASES = [("3-PRR", 1), ("3-PRR", 2), ("3-RRR", 1), ("3-RPR", 1)]
DESIGNS = {"3-PRR": prr3.Design, "3-RRR": prr3.RRRDesign, "3-RPR": prr3.RPRDesign}


@pytest.fixture(scope="module")
def results():
    return {c: aspect_regions(DESIGNS[c[0]](), c[1], step=STEP, n_theta=N_THETA) for c in CASES}


def _independent_signs(design, mode, res: AspectRegions) -> np.ndarray:
    """sign(det A) on the regular cells of the result's grid, 0 elsewhere, in one call."""
    J = prr3.jacobians(design, res.x[None, None, :], res.y[None, :, None], res.theta[:, None, None], mode)
    with np.errstate(invalid="ignore"):
        ok = J.ik.reachable & np.isfinite(J.det_A) & (J.det_A != 0) & np.all(J.ik.m != 0, axis=-1)
    return np.where(ok, np.sign(np.nan_to_num(J.det_A)), 0).astype(int)


def _flood_fill(sign: np.ndarray) -> list:
    """Connected components (lists of cells) of equal nonzero sign: 6 neighbours, axis 0 wraps."""
    nt, ny, nx = sign.shape
    seen = np.zeros(sign.shape, dtype=bool)
    comps = []
    for start in zip(*np.nonzero(sign)):
        if seen[start]:
            continue
        s = sign[start]
        seen[start] = True
        queue, comp = deque([start]), []
        while queue:
            k, j, i = queue.popleft()
            comp.append((k, j, i))
            for dk, dj, di in ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)):
                kk, jj, ii = (k + dk) % nt, j + dj, i + di
                if 0 <= jj < ny and 0 <= ii < nx and not seen[kk, jj, ii] and sign[kk, jj, ii] == s:
                    seen[kk, jj, ii] = True
                    queue.append((kk, jj, ii))
        comps.append(comp)
    return comps


@pytest.mark.parametrize("case", CASES, ids=[f"{a}-mode{m}" for a, m in CASES])
def test_regions_agree_with_an_independent_flood_fill(results, case):
    res = results[case]
    sign = _independent_signs(DESIGNS[case[0]](), case[1], res)
    assert res.labels.shape == (N_THETA, res.y.size, res.x.size)
    assert np.array_equal(res.labels >= 0, sign != 0)
    comps = _flood_fill(sign)
    assert res.count == len(comps) > 0
    sizes = sorted((len(c) for c in comps), reverse=True)
    assert np.allclose(res.volumes, np.array(sizes) * res.cell_volume, rtol=1e-12, atol=0)
    # the same partition: one label on each component, a different one on each
    seen = set()
    for comp in comps:
        k, j, i = np.array(comp).T
        labs = np.unique(res.labels[k, j, i])
        assert labs.size == 1 and labs[0] >= 0 and labs[0] not in seen
        seen.add(int(labs[0]))
        assert res.signs[labs[0]] == sign[comp[0]]


@pytest.mark.parametrize("case", CASES, ids=[f"{a}-mode{m}" for a, m in CASES])
def test_no_region_joins_cells_of_opposite_sign_of_det_A(results, case):
    res = results[case]
    sign = _independent_signs(DESIGNS[case[0]](), case[1], res)
    reg = res.labels >= 0
    assert np.array_equal(res.signs[res.labels[reg]], sign[reg])
    assert set(np.unique(res.signs)) <= {-1, 1}


@pytest.mark.parametrize("case", CASES, ids=[f"{a}-mode{m}" for a, m in CASES])
def test_volumes_are_sorted_and_sum_to_the_regular_volume(results, case):
    res = results[case]
    assert np.all(np.diff(res.volumes) <= 0)
    n_regular = np.count_nonzero(res.labels >= 0)
    assert math.isclose(res.volumes.sum(), n_regular * STEP ** 2 * 2 * math.pi / N_THETA, rel_tol=1e-12)
    assert math.isclose(res.regular_volume, res.sign_volume(1) + res.sign_volume(-1), rel_tol=1e-12)
    big = res.major(0.01)
    assert np.array_equal(big, np.arange(big.size)) and big.size >= 1
    assert res.major(0.0).size == res.count


def test_regions_cross_the_theta_seam(results):
    merged_somewhere = False
    for res in results.values():
        sign = np.where(res.labels >= 0, res.signs[res.labels], 0)
        face = ndimage.generate_binary_structure(3, 1)
        unmerged = sum(ndimage.label(sign == s, structure=face)[1] for s in (1, -1))
        assert unmerged >= res.count
        # a region on both the first and last theta layers at one (y, x) is one region there
        both = (res.labels[0] >= 0) & (res.labels[-1] >= 0) & (sign[0] == sign[-1])
        assert np.array_equal(res.labels[0][both], res.labels[-1][both])
        merged_somewhere |= unmerged > res.count
    assert merged_somewhere


def test_a_tube_across_the_seam_is_one_region_and_the_seam_place_does_not_matter(results):
    sign = np.zeros((12, 5, 5), dtype=int)
    sign[:3, 2, 2] = 1          # a tube from theta = -pi up ...
    sign[-3:, 2, 2] = 1         # ... and down from pi: one region
    sign[5, 1, 1] = -1          # and an island of the other sign
    lab = label_periodic(sign)
    assert lab.max() == 1 and np.unique(lab[sign == 1]).tolist() == [0]
    assert ndimage.label(sign == 1)[1] == 2  # scipy alone (no periodic option) would split it
    # rolling theta (moving the seam) gives the same partition
    res = results[("3-PRR", 1)]
    real = np.where(res.labels >= 0, res.signs[res.labels], 0)
    for shift in (1, 7, N_THETA // 2):
        rolled = label_periodic(np.roll(real, shift, axis=0))
        back = np.roll(rolled, -shift, axis=0)
        reg = res.labels >= 0
        pairs = set(zip(res.labels[reg].tolist(), back[reg].tolist()))
        assert len(pairs) == res.count == rolled.max() + 1


@pytest.mark.parametrize("case", CASES, ids=[f"{a}-mode{m}" for a, m in CASES])
def test_the_reference_region_holds_the_reference_cell(results, case):
    res = results[case]
    assert res.reference == (0.0, 0.0, math.pi / 3)
    i, j = np.argmin(np.abs(res.x)), np.argmin(np.abs(res.y))
    k = np.argmin(np.abs(np.angle(np.exp(1j * (res.theta - math.pi / 3)))))
    assert res.reference_region is not None and res.labels[k, j, i] == res.reference_region
    assert res.contains(res.reference_region, *res.reference)
    assert res.region_at(0.0, 0.0, math.pi / 3 + 2 * math.pi) == res.reference_region
    c = res.comparison()
    assert math.isclose(c["aspect_volume"], res.volumes[res.reference_region])
    assert math.isclose(c["same_sign_volume"], res.sign_volume(res.reference_sign))
    assert 0.0 <= c["difference"] == pytest.approx(c["same_sign_volume"] - c["aspect_volume"])
    assert 0.0 <= c["relative_difference"] < 1.0
    assert res.reference_sign == res.signs[res.reference_region]


def test_a_reference_off_the_regular_cells_has_no_region():
    d = prr3.Design()
    res = aspect_regions(d, 1, step=40, n_theta=12, reference=(450.0, 450.0, 0.0))
    assert res.reference_region is None and res.reference_sign is None and res.comparison() is None
    assert res.region_at(1e5, 0.0, 0.0) == -1
    assert np.asarray(res.region_at([0.0, 1e5], 0.0, math.pi / 3)).shape == (2,)
    small = aspect_regions(d, 1, step=40, n_theta=12, extent=100.0)
    assert small.x[0] == -80.0 and small.x[-1] == 80.0 and small.x.size == 5


@pytest.mark.parametrize("kwargs, match", [
    (dict(step=0.0), r"step must be"),
    (dict(step=-5.0), r"step must be"),
    (dict(step=float("nan")), r"step must be"),
    (dict(n_theta=4), r"n_theta must be an integer in 8\.\."),
    (dict(n_theta=12.5), r"n_theta must be an integer"),
    (dict(step=0.04), r"step must give at most 20001 cells a side"),
    (dict(step=1.0, n_theta=360), r"at most 6e\+07 cells"),
    (dict(mode=9), r"mode must be an integer working mode in 1\.\.8"),
    (dict(mode=(1, 2)), r"mode must be one working mode"),
    (dict(extent=-1.0), r"extent must be"),
    (dict(reference=(0.0, 0.0)), r"reference must be a pose"),
    (dict(reference=(0.0, float("inf"), 0.0)), r"reference must be a pose"),
])
def test_bad_input_is_refused_with_a_message(kwargs, match):
    kw = {"mode": 1, "step": 40.0, "n_theta": 12, **kwargs}
    with pytest.raises(ValueError, match=match):
        aspect_regions(prr3.Design(), **kw)


def test_bad_input_of_the_other_entry_points(results):
    with pytest.raises(ValueError, match="mode must be 1: the 3-RPR has one working mode"):
        aspect_regions(prr3.RPRDesign(), 2, step=40, n_theta=12)
    with pytest.raises(ValueError, match="sign must be a 3-dimensional array"):
        label_periodic(np.zeros((4, 4)))
    res = results[("3-PRR", 1)]
    with pytest.raises(ValueError, match=rf"region must be an integer in 0\.\.{res.count - 1}"):
        res.contains(res.count, 0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="sign must be"):
        res.sign_volume(0)
    with pytest.raises(ValueError, match=r"fraction must be in \[0, 1\]"):
        res.major(2.0)
    assert CELLS_MAX == 60_000_000


def test_the_aspect_as_a_connected_region_restricts_the_best_orientation_further():
    # 3-RPR: the reference pose's region holds only part of its sign's volume; restricted to the
    # region, the best 1/kappa is never above the sign-restricted one, lower somewhere, and at
    # least the best of a dense theta sampling filtered by the exact sign and the region's cells
    from prr3.analysis.aspects import best_over_theta_in_aspect, reference_pose
    d = prr3.RPRDesign()
    reg = prr3.aspect_regions(d, 1, step=20.0, n_theta=72, reference=reference_pose(d))
    c = reg.comparison()
    assert c["relative_difference"] > 0.1
    g = prr3.position_grid(d, step=20.0)
    X, Y = g.mesh()
    by_region = best_over_theta_in_aspect(d, X, Y, modes=(1,), n_theta=360, maxima="all", regions=[reg])
    by_sign = best_over_theta_in_aspect(d, X, Y, modes=(1,), n_theta=360, maxima="all")
    a, b = by_region.value("A_bar", 1), by_sign.value("A_bar", 1)
    both = np.isfinite(a) & np.isfinite(b)
    assert np.all(a[both] <= b[both] + 1e-12)
    assert np.sum(a[both] < b[both] - 1e-3) > 5
    th = np.linspace(-np.pi, np.pi, 2881)[:-1]
    for j, i in list(zip(*np.nonzero(both & (a < b - 1e-3))))[:5]:
        x, y = X[j, i], Y[j, i]
        J = prr3.jacobians(d, x, y, th, 1)
        keep = J.ik.reachable & (np.sign(J.det_A) == by_region.signs[0])
        lab = np.asarray(reg.region_at(x, y, th))
        keep &= ~((lab >= 0) & (lab != reg.reference_region) & (reg.signs[np.maximum(lab, 0)] == reg.reference_sign))
        s = np.linalg.svd(J.A_bar[keep], compute_uv=False)
        dense = float(np.max(s[:, -1] / s[:, 0]))
        # the region is resolved to its cells (5 deg here): a peak between the last sample whose
        # nearest cell is in the region and an arc end can be missed (4 of 275 positions, by up to 1.3e-3)
        assert a[j, i] >= dense - 2e-3 and a[j, i] <= b[j, i]
