"""Trajectories across working modes (prr3.motion.paths): singularities met, conditioning along the
path, the best mode, and the CSV reader's errors."""
import json
import math

import numpy as np
import pytest

import prr3
from prr3.engine.conditioning import inverse_condition_svd


def segment(p0, p1, n=81):
    s = np.linspace(0.0, 1.0, n)[:, None]
    return (1 - s) * np.asarray(p0, float) + s * np.asarray(p1, float)


def crossing_path(design, mode=2, theta=5 * math.pi / 6, y=40.0):
    """A straight path at constant theta along which det A changes sign, all reachable in ``mode``.

    Found (not hard-coded) by scanning x; returns the path and the crossing's x.
    """
    xs = np.linspace(-150.0, 150.0, 601)
    J = prr3.jacobians(design, xs, y, theta, mode)
    ok = J.ik.reachable
    s = np.sign(J.det_A)
    k = np.flatnonzero(ok[:-1] & ok[1:] & (s[:-1] * s[1:] < 0))
    assert k.size, "no crossing found: the test's search line must be changed"
    x0 = xs[k[0]]
    lo = x0 - 30.0
    hi = x0 + 30.0
    path = segment((lo, y, theta), (hi, y, theta))
    assert prr3.inverse_kinematics(design, path[:, 0], path[:, 1], path[:, 2], mode).reachable.all()
    return path, x0


def test_path_crossing_a_parallel_singularity_is_flagged(design):
    path, x0 = crossing_path(design)
    st = prr3.path_study(design, path, modes=[2])
    assert st.feasible[0] and st.parallel[0] and not st.serial[0]
    assert st.best is None
    # the same line, stopped short of the crossing on one side, is free of it
    left = path[path[:, 0] < x0 - 2.0]
    st2 = prr3.path_study(design, left, modes=[2])
    assert st2.feasible[0] and not st2.parallel[0]
    # independent check: at the crossing the direct kinematics has a double root there
    xs = np.linspace(x0 - 1.0, x0 + 1.5, 2)
    for _ in range(60):  # bisect det A along the line
        xm = xs.mean()
        dm, d0 = (float(prr3.jacobians(design, v, path[0, 1], path[0, 2], 2).det_A) for v in (xm, xs[0]))
        xs = np.array([xs[0], xm]) if dm * d0 <= 0 else np.array([xm, xs[1]])
    xc = xs.mean()
    q = prr3.inverse_kinematics(design, xc, path[0, 1], path[0, 2], 2).rho
    q_near = prr3.inverse_kinematics(design, xc - 1.0, path[0, 1], path[0, 2], 2).rho
    # one pose at the singular point; a step away along the path two distinct ones nearby
    fk = prr3.direct_kinematics(design, q)
    near = np.max(np.abs(fk.poses - [xc, path[0, 1], path[0, 2]]), axis=1)
    assert np.sum(near < 1e-3) == 1
    fk2 = prr3.direct_kinematics(design, q_near)
    near2 = np.max(np.abs(fk2.poses - [xc, path[0, 1], path[0, 2]]), axis=1)
    assert np.sum(near2 < 5.0) == 2
    assert np.prod(np.sign(fk2.det_A[near2 < 5.0])) < 0          # on both sides of det A = 0


def test_path_touching_a_serial_singularity_is_flagged(design):
    """A path ending where leg 1 is perpendicular to its slider (m_1 = 0)."""
    th = 0.4
    e = np.array([math.cos(th + prr3.PHI[0]), math.sin(th + prr3.PHI[0])])
    C1 = design.A[0] + 0.4 * design.base_side * design.alpha[0] + design.l * design.normal[0]
    end = np.r_[C1 - design.r * e, th]
    # 30 mm nearer rail 1 (h_1 = l - 30): the start is inside, the end on the boundary h_1 = l
    start = end - np.r_[30.0 * design.normal[0], 0.0]
    path = segment(start, end, 41)
    st = prr3.path_study(design, path, modes=[1, 2])
    assert st.feasible.all() and st.serial.all()
    rep = prr3.path_report(design, path, modes=[1, 2])
    assert rep["modes"]["1"]["serial"] is True and rep["best"] is None
    # without its last sample the path stays clear of it
    assert not prr3.path_study(design, path[:-1], modes=[1, 2]).serial.any()


def test_statistics_and_best_mode(design):
    """min / mean of 1/kappa along the path against an SVD of the Jacobians; best mode rule."""
    circle = np.linspace(0, 2 * math.pi, 73)
    path = np.column_stack([40 * np.cos(circle), 40 * np.sin(circle), np.full(73, math.pi / 3)])
    st = prr3.path_study(design, path)
    assert st.modes == tuple(range(1, 9))
    ok = []
    for j, mode in enumerate(st.modes):
        J = prr3.jacobians(design, path[:, 0], path[:, 1], path[:, 2], mode)
        if not J.ik.reachable.all():
            assert not st.feasible[j] and np.isnan(st.min_K_bar[j])
            continue
        icK = inverse_condition_svd(J.K_bar)
        icA = inverse_condition_svd(J.A_bar)
        assert st.min_K_bar[j] == pytest.approx(icK.min(), abs=1e-9)
        assert st.mean_K_bar[j] == pytest.approx(icK.mean(), abs=1e-9)
        assert st.min_A_bar[j] == pytest.approx(icA.min(), abs=1e-9)
        assert st.mean_A_bar[j] == pytest.approx(icA.mean(), abs=1e-9)
        crosses = np.any(np.sign(J.det_A[:-1]) != np.sign(J.det_A[1:]))
        assert st.parallel[j] == crosses
        if not crosses and not st.serial[j]:
            ok.append((icK.min(), -mode))
    assert ok, "the test path should be singularity-free in some mode"
    assert st.best == -max(ok)[1]


def test_infeasible_mode_and_json(design):
    far = segment((0.0, 0.0, 0.0), (600.0, 0.0, 0.0), 31)   # leaves the workspace
    rep = prr3.path_report(design, far, modes=[1, 5])
    json.dumps(rep, allow_nan=False)  # strict JSON
    assert rep["arch"] == "3-PRR" and rep["n_poses"] == 31 and set(rep["modes"]) == {"1", "5"}
    for m in ("1", "5"):
        r = rep["modes"][m]
        assert r["feasible"] is False and r["reachable"] < 31
        assert r["min"] == {"A_bar": None, "K_bar": None} and r["mean"] == {"A_bar": None, "K_bar": None}
    assert rep["best"] is None


@pytest.mark.parametrize("poses, match", [
    (np.zeros((1, 3)), "at least 2 poses"),
    (np.zeros((4, 2)), r"shape \(n, 3\)"),
    (np.zeros(3), r"shape \(n, 3\)"),
    ([[0, 0, 0], [0, np.nan, 0]], "finite"),
])
def test_bad_poses(design, poses, match):
    with pytest.raises(ValueError, match=match):
        prr3.path_study(design, poses)


@pytest.mark.parametrize("modes, match", [([0], "mode must be"), ([1, 1], "distinct"), ([9], "mode must be")])
def test_bad_modes(design, modes, match):
    with pytest.raises(ValueError, match=match):
        prr3.path_study(design, np.zeros((2, 3)), modes=modes)


# ---------------------------------------------------------------------------------------------
# CSV

def write(tmp_path, text, name="path.csv"):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def test_read_path_csv(tmp_path):
    p = write(tmp_path, "x,y,theta\n0,0,1.0\n\n10.5, -2 ,1.1\n")
    np.testing.assert_array_equal(prr3.read_path_csv(p), [[0, 0, 1.0], [10.5, -2, 1.1]])
    # any column order, extra columns ignored
    p = write(tmp_path, "theta,t,x,y\n1.0,0,3,4\n1.5,1,5,6\n", "b.csv")
    np.testing.assert_array_equal(prr3.read_path_csv(p), [[3, 4, 1.0], [5, 6, 1.5]])


@pytest.mark.parametrize("text, match", [
    ("x,y\n0,0\n1,1\n", r"line 1: .*missing theta"),
    ("a,b,c\n0,0,0\n1,1,1\n", r"line 1: .*missing x, y, theta"),
    ("x,y,theta\n0,0,0\n1,abc,1\n", r"line 3: y must be a number, got 'abc'"),
    ("x,y,theta\n0,0,0\n\n1,1\n", r"line 4: expected 3 values"),
    ("x,y,theta\n0,0,nan\n1,1,1\n", r"line 2: theta must be finite"),
    ("x,y,theta\n0,0,0\n", r"line 2: a path needs at least 2 rows"),
    ("x,y,theta\n", r"line 1: a path needs at least 2 rows"),
    ("", "empty file"),
])
def test_read_path_csv_errors_name_the_line(tmp_path, text, match):
    p = write(tmp_path, text)
    with pytest.raises(ValueError, match=match) as e:
        prr3.read_path_csv(p)
    assert str(p) in str(e.value) and "\n" not in str(e.value)


def test_read_path_csv_missing_file(tmp_path):
    with pytest.raises(ValueError, match="cannot read"):
        prr3.read_path_csv(tmp_path / "nope.csv")


@pytest.mark.parametrize("chunk", [1, 2, 7, 50])
def test_path_report_in_pieces_is_the_whole_study(chunk):
    """Pieces overlapping by one sample see every sign change between two of them (the path's
    own test: a circle through singularities, every architecture)."""
    from prr3.motion.paths import path_report
    rng = np.random.default_rng(7)
    t = np.linspace(0.0, 2 * np.pi, 151)
    for name in prr3.architectures():
        d = prr3.architecture(name).design()
        P = np.stack([70 * np.cos(t) + rng.normal(0, 2, t.size), 50 * np.sin(t), 0.3 + 0.8 * np.sin(2 * t)], axis=1)
        whole, pieces = prr3.path_study(d, P).as_dict(), path_report(d, P, chunk=chunk)
        assert pieces["best"] == whole["best"] and pieces["n_poses"] == whole["n_poses"]
        for m, w in whole["modes"].items():
            p = pieces["modes"][m]
            assert {k: p[k] for k in ("feasible", "serial", "parallel", "reachable")} == \
                   {k: w[k] for k in ("feasible", "serial", "parallel", "reachable")}, (name, m)
            for stat in ("min", "mean"):
                for q in ("A_bar", "K_bar"):
                    assert p[stat][q] == (None if w[stat][q] is None else pytest.approx(w[stat][q], rel=1e-12))
    assert any(v["serial"] or v["parallel"] for v in whole["modes"].values())  # the path meets some
