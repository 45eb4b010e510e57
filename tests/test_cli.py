"""The command line: JSON shapes, reference values, exit statuses, one-line errors."""
import contextlib
import io
import json
import subprocess
import sys

import pytest


def run_process(*args):
    """``python -m prr3 args`` in a new process."""
    p = subprocess.run([sys.executable, "-m", "prr3", *args], capture_output=True, text=True, timeout=300)
    return p.returncode, p.stdout, p.stderr


def run(*args):
    """``python -m prr3 args`` in this process (the same entry point and error path, without the
    start-up of a new interpreter; the tests of the process itself use :func:`run_process`)."""
    from prr3.cli import main
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main([str(a) for a in args])
        except SystemExit as e:  # argparse's --help
            rc = e.code if isinstance(e.code, int) else 0
    return rc, out.getvalue(), err.getvalue()


def test_pose_with_theta_reference_values():
    rc, out, err = run("pose", "--x", "50", "--y", "20", "--theta", "0.3", "--mode", "1", "--json")
    assert rc == 0, err
    d = json.loads(out)
    assert set(d) == {"arch", "reachable", "q", "rho", "m", "det_A", "inverse_condition"}
    assert d["arch"] == "3-PRR" and d["reachable"] is True and d["q"] == d["rho"]
    assert d["rho"] == pytest.approx([-39.239145, -100.647994, -127.880166], abs=5e-7)
    assert d["det_A"] == pytest.approx(1.233889e9, rel=5e-7)
    ic = d["inverse_condition"]
    assert set(ic) == {"A_bar", "B", "K_bar"}
    assert (ic["A_bar"], ic["B"], ic["K_bar"]) == pytest.approx((0.529280, 0.962622, 0.531992), abs=5e-7)
    rc, out, _ = run("pose", "--x", "50", "--y", "20", "--theta", "0.3", "--mode", "2", "--json")
    d = json.loads(out)
    assert d["rho"][0] == pytest.approx(349.732193, abs=5e-7)
    assert d["det_A"] == pytest.approx(-1.374937e9, rel=5e-7)
    rc, out, _ = run("pose", "--x", "0", "--y", "0", "--theta", "0", "--mode", "1", "--json")
    d = json.loads(out)
    assert d["rho"] == pytest.approx([-107.046627] * 3, abs=5e-7)
    assert d["inverse_condition"]["A_bar"] == pytest.approx(0.267617, abs=5e-7)
    assert d["inverse_condition"]["B"] == pytest.approx(1.0)


def test_pose_best_over_theta():
    rc, out, err = run("pose", "--x", "0", "--y", "0", "--mode", "1", "--json")
    assert rc == 0, err
    d = json.loads(out)
    assert set(d) == {"arch", "reachable", "inverse_condition", "theta"}
    assert d["inverse_condition"]["A_bar"] == pytest.approx(1.0, abs=1e-9)
    assert d["inverse_condition"]["K_bar"] == pytest.approx(1.0, abs=1e-9)
    # the reported orientation is one where A_bar is isotropic (at P = O there are two: pi/3 and another)
    rc, out, _ = run("pose", "--x", "0", "--y", "0", "--theta", repr(d["theta"]["A_bar"]), "--mode", "1", "--json")
    assert json.loads(out)["inverse_condition"]["A_bar"] == pytest.approx(1.0, abs=1e-9)


def test_pose_text_output():
    rc, out, _ = run("pose", "--x", "50", "--y", "20", "--theta", "0.3", "--mode", "1", "--R", "200")
    assert rc == 0 and "1/kappa(A_bar) 0.529280" in out


@pytest.mark.parametrize("theta", [["--theta", "0"], []])
def test_unreachable_is_not_an_error(theta):
    rc, out, _ = run("pose", "--x", "2000", "--y", "0", *theta, "--mode", "1", "--json")
    assert rc == 0
    assert json.loads(out)["reachable"] is False


@pytest.mark.parametrize("args, word", [
    (["--x", "0", "--y", "0", "--mode", "9"], "mode"),
    (["--x", "0", "--y", "0", "--mode", "0"], "mode"),
    (["--x", "0", "--y", "0", "--mode", "two"], "mode"),
    (["--x", "nan", "--y", "0", "--mode", "1"], "x"),
    (["--x", "0", "--y", "inf", "--mode", "1"], "y"),
    (["--x", "0", "--y", "0", "--theta", "nan", "--mode", "1"], "theta"),
    (["--x", "0", "--y", "0", "--mode", "1", "--R", "0"], "R"),
    (["--x", "0", "--y", "0", "--mode", "1", "--r", "-5"], "r"),
    (["--x", "0", "--y", "0", "--mode", "1", "--l", "inf"], "l"),
    (["--x", "0", "--y", "0", "--mode", "1", "--L", "0"], "L"),
    (["--y", "0", "--mode", "1"], "--x"),
    (["--x", "0", "--y", "0"], "--mode"),
    (["--x", "0", "--y", "0", "--mode", "1", "--bogus", "1"], "--bogus"),
])
def test_bad_input_exits_2_with_one_line(args, word):
    rc, out, err = run("pose", *args)
    assert rc == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert word in lines[0]
    assert "Traceback" not in err


def test_unknown_command_exits_2():
    rc, _, err = run("frobnicate")
    assert rc == 2 and len(err.strip().splitlines()) == 1


def test_loci_writes_npz(tmp_path):
    import numpy as np
    out = tmp_path / "loci.npz"
    rc, _, err = run("loci", "--n", "41", "--n-theta", "72", "--modes", "1", "2", "--out", str(out), "--quiet")
    assert rc == 0, err
    z = np.load(out)
    assert z["x"].shape == (41,) and z["best_A_bar_mode1"].shape == (41, 41)
    assert {"theta_K_bar_mode2", "best_B_mode2", "reachable"} <= set(z.files)
    rc, _, err = run("loci", "--n", "2", "--out", str(out))
    assert rc == 2 and "n must be an integer in 3..20001" in err


def test_pose_other_architectures():
    rc, out, err = run("pose", "--arch", "3-RRR", "--x", "10", "--y", "20", "--theta", "0.3", "--mode", "2",
                       "--l1", "150", "--json")
    assert rc == 0, err
    d = json.loads(out)
    assert d["arch"] == "3-RRR" and "rho" not in d and len(d["q"]) == 3
    assert all(-3.1416 < q <= 3.1416 for q in d["q"])
    rc, out, err = run("pose", "--arch", "3-RPR", "--x", "10", "--y", "20", "--theta", "0.3", "--mode", "1", "--json")
    d = json.loads(out)
    assert rc == 0 and d["rho"] == d["q"] and d["m"] == pytest.approx(d["q"])  # m_i = rho_i
    rc, out, err = run("pose", "--arch", "3-RPR", "--x", "0", "--y", "0", "--mode", "1", "--json")
    assert rc == 0 and 0 < json.loads(out)["inverse_condition"]["K_bar"] <= 1


@pytest.mark.parametrize("args, word", [
    (["--arch", "3-RPR", "--mode", "2"], "mode must be 1: the 3-RPR has one working mode"),
    (["--arch", "3-RPR", "--mode", "1", "--l", "200"], "--l is not an option of the 3-RPR"),
    (["--arch", "3-PRR", "--mode", "1", "--l1", "200"], "--l1 is not an option of the 3-PRR"),
    (["--arch", "3-RPR", "--mode", "1", "--rho-min", "300"], "rho_min must be smaller than rho_max"),
    (["--arch", "3-RRR", "--mode", "1", "--l2", "-3"], "l2 must be a positive finite length"),
    (["--arch", "3-XYZ", "--mode", "1"], "--arch"),
])
def test_architecture_input_errors(args, word):
    rc, out, err = run("pose", "--x", "0", "--y", "0", *args)
    assert rc == 2 and word in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_index_json_shape_and_agreement_with_the_loci():
    rc, out, err = run("index", "--arch", "3-RRR", "--modes", "1", "2", "--step", "25", "--n-theta", "36", "--json")
    assert rc == 0, err
    d = json.loads(out)
    assert d["arch"] == "3-RRR" and set(d["modes"]) == {"1", "2"}
    for v in d["modes"].values():
        assert set(v) == {"A_bar", "B", "K_bar", "area"} and 0 < v["K_bar"] <= v["B"] <= 1
    import numpy as np
    import prr3
    design = prr3.RRRDesign()
    grid = prr3.position_grid(design, step=25.0, centred=True)
    assert np.all(np.abs(np.mod(grid.x, 25.0) - 12.5) < 1e-9)  # cell centres (i + 1/2) S
    loci = prr3.compute_loci(design, grid=grid, modes=(1, 2), n_theta=36)
    assert d["modes"]["2"]["K_bar"] == pytest.approx(float(np.nanmean(loci.value("K_bar", 2))), rel=1e-12)
    assert d["modes"]["1"]["area"] == pytest.approx(np.count_nonzero(loci.reachable) * 625.0)


def test_index_empty_workspace_is_null_not_nan():
    rc, out, err = run("index", "--r", "20", "--l", "5", "--modes", "1", "--step", "20", "--json")
    assert rc == 0, err
    d = json.loads(out, parse_constant=lambda c: (_ for _ in ()).throw(ValueError(c)))
    assert d["modes"]["1"] == {"A_bar": None, "B": None, "K_bar": None, "area": 0.0}


def _strict(text):
    return json.loads(text, parse_constant=lambda c: (_ for _ in ()).throw(ValueError(c)))


@pytest.mark.parametrize("arch, q", [("3-PRR", ["300", "75", "175"]), ("3-RPR", ["150", "180", "200"]),
                                     ("3-RRR", ["1", "2", "-2"])])
def test_fk_json_shape_and_round_trip(arch, q):
    import numpy as np
    import prr3
    rc, out, err = run("fk", "--arch", arch, "--q", *q, "--json")
    assert rc == 0, err
    d = _strict(out)
    assert d["arch"] == arch and 1 <= len(d["solutions"]) <= 6
    design = prr3.architecture(arch).design()
    thetas = [s["theta"] for s in d["solutions"]]
    assert thetas == sorted(thetas) and all(-np.pi <= t < np.pi for t in thetas)
    for s in d["solutions"]:
        assert set(s) == {"x", "y", "theta", "mode", "det_A"}
        ik = prr3.inverse_kinematics(design, s["x"], s["y"], s["theta"], s["mode"])
        dq = ik.q - np.array(q, dtype=float)
        if arch == "3-RRR":
            dq = np.angle(np.exp(1j * dq))
        assert np.max(np.abs(dq)) < 1e-7
        assert s["det_A"] == pytest.approx(float(prr3.jacobians(design, s["x"], s["y"], s["theta"], s["mode"]).det_A))


def test_fk_no_solution_is_an_empty_list():
    rc, out, err = run("fk", "--q", "2000", "-2000", "2000", "--json")
    assert rc == 0 and _strict(out) == {"arch": "3-PRR", "solutions": []}


def test_path_json_and_errors(tmp_path):
    f = tmp_path / "p.csv"
    f.write_text("x,y,theta\n0,0,0.5\n20,10,0.6\n40,20,0.7\n")
    rc, out, err = run("path", "--arch", "3-RRR", "--csv", str(f), "--modes", "1", "2", "--json")
    assert rc == 0, err
    d = _strict(out)
    assert d["arch"] == "3-RRR" and set(d["modes"]) == {"1", "2"} and d["best"] in (1, 2, None)
    for v in d["modes"].values():
        assert set(v) == {"feasible", "serial", "parallel", "min", "mean"}
        assert set(v["min"]) == set(v["mean"]) == {"A_bar", "K_bar"}
    bad = tmp_path / "bad.csv"
    for text, line in (("x,y\n0,0\n1,1\n", "line 1"), ("x,y,theta\n0,0,0\n1,abc,0\n", "line 3"),
                       ("x,y,theta\n0,0,0\n", "2")):
        bad.write_text(text)
        rc, out, err = run("path", "--csv", str(bad))
        assert rc == 2 and line in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_a_new_process_answers_as_the_in_process_command():
    """``python -m prr3`` itself (what the other tests call in this process): same output, same status."""
    for args in (("pose", "--x", "50", "--y", "20", "--theta", "0.3", "--mode", "1", "--json"),
                 ("pose", "--x", "1e9", "--y", "0", "--mode", "1")):
        assert run_process(*args) == run(*args)
