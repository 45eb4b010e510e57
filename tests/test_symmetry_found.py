"""Working-mode symmetries found on sampled poses (prr3.analysis.symmetry.find_symmetries).

The oracles are independent of the search: singular values by numpy's SVD of the
Jacobians, the 3-PRR's hand-written maps (apply_symmetry), the group structure, and a
perturbed image that must be rejected.
"""
import math

import numpy as np
import pytest

import prr3
from prr3.analysis.symmetry import ModeSymmetry, find_symmetries, induced_mode_map, mode_classes

DESIGNS = {
    "3-PRR": prr3.Design(),
    "3-RPR": prr3.RPRDesign(),
    "3-RRR": prr3.RRRDesign(),
    "3-RRR l1=160": prr3.RRRDesign(l1=160.0),
}


@pytest.fixture(scope="module")
def found():
    return {name: find_symmetries(d) for name, d in DESIGNS.items()}


def reachable_poses(design, mode, n, seed=7):
    """n random poses reachable in a mode, drawn in the extent square."""
    rng = np.random.default_rng(seed)
    E = design.architecture.extent(design)
    out = np.empty((0, 3))
    while len(out) < n:
        P = np.column_stack([rng.uniform(-E, E, (4000, 2)), rng.uniform(-np.pi, np.pi, 4000)])
        ok = prr3.inverse_kinematics(design, *P.T, mode).reachable
        out = np.concatenate([out, P[ok]])
    return out[:n]


def singular_values(design, x, y, theta, mode):
    J = prr3.jacobians(design, x, y, theta, mode)
    assert J.ik.reachable.all()
    return {name: np.linalg.svd(getattr(J, name), compute_uv=False) for name in ("A_bar", "B", "K_bar")}


@pytest.mark.parametrize("name", list(DESIGNS))
def test_found_symmetries_preserve_singular_values(found, name):
    design = DESIGNS[name]
    for sym in found[name]:
        for mode, image in sym.mode_map.items():
            P = reachable_poses(design, mode, 30)
            a = singular_values(design, *P.T, mode)
            b = singular_values(design, *sym.apply(*P.T), image)
            for m in a:
                rel = np.abs(b[m] - a[m]) / a[m][:, :1]   # relative to the largest singular value
                assert rel.max() < 1e-9, (str(sym), m, mode, rel.max())


@pytest.mark.parametrize("name", list(DESIGNS))
def test_group_has_six_elements(found, name):
    syms = found[name]
    assert len(syms) == 6
    assert syms[0].is_identity
    assert syms[0].mode_map == {m: m for m in DESIGNS[name].architecture.modes}
    rotations = [s for s in syms if not s.reflect]
    assert sorted(s.k for s in rotations) == [0, 1, 2]
    assert sorted(s.k for s in syms if s.reflect) == [0, 1, 2]   # three reflections
    # the mode maps are permutations closed under composition
    maps = {tuple(sorted(s.mode_map.items())) for s in syms}
    for f in syms:
        assert sorted(f.mode_map.values()) == sorted(f.mode_map)
        for g in syms:
            assert tuple(sorted((k, g.mode_map[f.mode_map[k]]) for k in f.mode_map)) in maps
    for s in syms:
        assert s.max_difference <= 1e-9 and s.n_samples == 400
        assert str(s).startswith(("identity", "rotation", "reflection"))


def test_3prr_agrees_with_the_hand_written_maps(found):
    syms = found["3-PRR"]
    assert {(s.k, s.reflect) for s in syms} == {(s.k, s.reflect) for s in prr3.SYMMETRIES}
    x, y, t = 37.0, -21.0, 0.4
    for s in syms:
        hx, hy, ht, _, _ = prr3.apply_symmetry(s.isometry, x, y, t, 1)
        fx, fy, ft = s.apply(x, y, t)
        assert (float(fx), float(fy)) == pytest.approx((float(hx), float(hy)), abs=1e-12)
        assert math.remainder(float(ft - ht), 2 * math.pi) == pytest.approx(0.0, abs=1e-12)
        for mode, image in s.mode_map.items():
            assert int(prr3.apply_symmetry(s.isometry, x, y, t, mode)[3]) == image
    pairs = {(k, s.mode_map[k]) for s in syms for k in range(1, 9)}
    assert all((k, k + 4) in pairs for k in range(1, 5))
    rot = next(s for s in syms if (s.k, s.reflect) == (1, False))
    assert [rot.mode_map[k] for k in (2, 3, 4)] == [3, 4, 2]
    assert {s.offset for s in syms if s.reflect} == {1}   # theta' = 2 pi/3 - theta


def test_legs_at_a_i_reflect_with_theta_negated(found):
    """3-RPR, 3-RRR: the reflection in x = 0 swaps A1 and A2 (C1 <-> C2), so theta' = -theta."""
    for name in ("3-RPR", "3-RRR", "3-RRR l1=160"):
        assert {s.offset for s in found[name]} == {0}


@pytest.mark.parametrize("name, classes", [
    ("3-PRR", ((1, 5), (2, 3, 4, 6, 7, 8))),
    ("3-RPR", ((1,),)),
    ("3-RRR", ((1, 5), (2, 3, 4, 6, 7, 8))),
    ("3-RRR l1=160", ((1, 5), (2, 3, 4, 6, 7, 8))),
])
def test_mode_classes(name, classes):
    assert mode_classes(DESIGNS[name]) == classes


@pytest.mark.parametrize("name", ["3-PRR", "3-RRR", "3-RPR"])
def test_perturbed_image_is_rejected(found, name):
    design = DESIGNS[name]
    rng = np.random.default_rng(3)
    P = np.concatenate([reachable_poses(design, m, 20, seed=m) for m in design.architecture.modes])
    x, y, t = P.T
    reflection = next(s for s in found[name] if s.reflect)
    xi, yi, ti = reflection.apply(x, y, t)
    assert induced_mode_map(design, x, y, t, xi, yi, ti) == reflection.mode_map
    # a candidate that is the symmetry only up to 1e-5 mm / 1e-6 rad is not one
    assert induced_mode_map(design, x, y, t, xi + 1e-5 * rng.standard_normal(x.size), yi, ti) is None
    assert induced_mode_map(design, x, y, t, xi, yi, ti + 1e-6) is None
    # neither is a wrong orientation offset
    assert induced_mode_map(design, x, y, t, xi, yi, ti + 2 * np.pi / 3) is None


def test_mode_symmetry_is_a_frozen_value(found):
    s = found["3-PRR"][1]
    same = ModeSymmetry(s.k, s.reflect, s.offset, s.mode_pairs)   # max_difference not compared
    assert isinstance(s, ModeSymmetry) and s == same and hash(s) == hash(same)
    with pytest.raises(AttributeError):
        s.k = 2
    assert s.eps == 1 and s.c == 0.0


@pytest.mark.parametrize("n", [0, -3, 2.5, "many"])
def test_bad_n_samples(n):
    with pytest.raises(ValueError, match=r"^n_samples must be an integer in 1\.\.\d+, got"):
        find_symmetries(DESIGNS["3-PRR"], n_samples=n)


def test_bad_rtol():
    with pytest.raises(ValueError, match=r"^rtol must be a relative tolerance in \(0, 1e-3\)"):
        find_symmetries(DESIGNS["3-PRR"], rtol=0.0)
