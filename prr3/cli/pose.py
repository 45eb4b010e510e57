"""The commands of one pose or one path: ``pose``, ``fk`` and ``path``."""
from __future__ import annotations

import sys

from .. import checks
from ..errors import PROG, UsageError, to_json
from .registry import _fmt, _n_theta, add_design, arg, command, design

__all__ = []  # nothing but the commands, reached through prr3.cli.COMMANDS


def _pose_arguments(q):
    q.description = ("Kinematics and conditioning at one pose (with --theta), or the best 1/kappa over every "
                     "reachable theta (without it).  With --csv FILE (or --csv - for standard input), every row "
                     "of a CSV file with a header naming x, y and, optionally, theta and mode: one JSON line per "
                     "row, in order, each the object that --json prints for that row alone (an empty theta cell: "
                     "the best over theta; no mode column or an empty cell: --mode).")
    q.add_argument("--x", type=arg(checks.coordinate, "x"), default=None,
                   help=f"x of P, mm (|x| <= {checks.COORDINATE_MAX:g}); required without --csv")
    q.add_argument("--y", type=arg(checks.coordinate, "y"), default=None,
                   help=f"y of P, mm (|y| <= {checks.COORDINATE_MAX:g}); required without --csv")
    q.add_argument("--theta", type=arg(checks.angle, "theta"), default=None,
                   help="orientation, rad (any finite number, reduced exactly to (-pi, pi]); "
                        "omit it for the best 1/kappa over every reachable theta")
    q.add_argument("--mode", type=arg(checks.integer, "mode", 1, 8), default=None,
                   help="working mode 1..8 (3-RPR: 1); required unless every row of --csv names its mode")
    q.add_argument("--csv", default=None, metavar="FILE",
                   help=f"a batch of poses: CSV with header x,y[,theta][,mode] (- reads standard input; at most "
                        f"{checks.POSE_ROWS_MAX:.0e} rows); prints one JSON line per row")
    _n_theta(q, help="coarse theta samples of the exact optimum (default 360)")
    q.add_argument("--method", choices=("exact", "grid"), default="exact",
                   help="exact optimum (default) or plain theta sampling")
    add_design(q)
    q.add_argument("--json", action="store_true", help="print one JSON object (implied by --csv)")


@command("pose", "kinematics and conditioning at one pose, or the best over theta", _pose_arguments)
def _cmd_pose(a):
    from ..analysis.poses import pose_records
    from ..analysis.orientation import MATRICES
    d = design(a)
    arch = d.architecture
    if a.csv is not None:
        return _pose_batch(a, d)
    missing = [o for o, v in (("--x", a.x), ("--y", a.y), ("--mode", a.mode)) if v is None]
    if missing:
        raise UsageError(f"{PROG} pose: the following arguments are required: {', '.join(missing)} "
                         "(or --csv FILE for a batch of poses)")
    arch.check_mode(a.mode)
    theta = float("nan") if a.theta is None else a.theta
    out = next(pose_records(d, a.x, a.y, theta, a.mode, n_theta=a.n_theta, method=a.method))
    ok = out["reachable"]
    if a.json:
        print(to_json(out))
    elif a.theta is not None:
        if not ok:
            print(f"pose (x={a.x:g} mm, y={a.y:g} mm, theta={a.theta:g} rad) is not reachable by the "
                  f"{arch.name}: {arch.unreachable}")
        else:
            print(f"{arch.name} pose x={a.x:g} mm, y={a.y:g} mm, theta={a.theta:g} rad, mode {a.mode}: reachable")
            print(f"{arch.joint + ' (' + arch.joint_unit + ')':<12}" + "  ".join(_fmt(v, "12.6f") for v in out["q"]))
            print("m           " + "  ".join(_fmt(v, "12.6g") for v in out["m"]))
            print(f"det A       {_fmt(out['det_A'], '.6e')}")
            for k in MATRICES:
                print(f"1/kappa({k}) {_fmt(out['inverse_condition'][k], '.6f')}")
    elif not ok:
        print(f"position (x={a.x:g} mm, y={a.y:g} mm) is not reachable by the {arch.name} with any orientation")
    else:
        print(f"{arch.name} position x={a.x:g} mm, y={a.y:g} mm, mode {a.mode}: best over theta ({a.method})")
        for k in MATRICES:
            print(f"1/kappa({k}) {_fmt(out['inverse_condition'][k], '.6f')} at theta = "
                  f"{_fmt(out['theta'][k], '+.6f')} rad")
    return 0


def _pose_batch(a, d):
    """``pose --csv``: every row checked before the first is computed, then one JSON line a row."""
    import numpy as np

    from ..analysis.poses import pose_records
    from ..motion.posefile import read_pose_csv
    given = [o for o, v in (("--x", a.x), ("--y", a.y), ("--theta", a.theta)) if v is not None]
    if given:
        raise UsageError(f"{PROG} pose: --csv takes the poses from the file; {', '.join(given)} cannot be given "
                         "with it")
    if a.csv != "-":
        checks.path_file("--csv", a.csv)  # its size, before a byte is read
    rows = read_pose_csv(a.csv, d.architecture, mode=a.mode)
    n_best = int(np.count_nonzero(np.isnan(rows.theta)))
    cost = checks.check_pose_batch_cost("--csv", rows.size - n_best, n_best, a.n_theta, a.method)
    if cost.seconds > 20:  # on stderr: standard output carries only the JSON lines
        print(f"pose: {cost.describe('poses')} (a rough estimate)", file=sys.stderr)
    for rec in pose_records(d, rows.x, rows.y, rows.theta, rows.mode, n_theta=a.n_theta, method=a.method):
        print(to_json(rec))
    return 0


def _fk_arguments(q):
    q.description = ("Every solution of the direct kinematics at the actuated joints q (at most six), with "
                     "its working mode (sign vector of m) and det A.")
    q.add_argument("--q", type=arg(checks.finite, "q"), nargs=3, required=True, metavar=("Q1", "Q2", "Q3"),
                   help="actuated joint coordinates: rho_i in mm (3-PRR, 3-RPR), angles in rad (3-RRR)")
    q.add_argument("--json", action="store_true", help="print one JSON object")
    add_design(q)


@command("fk", "direct kinematics: every assembly mode at given actuated joints", _fk_arguments)
def _cmd_fk(a):
    from ..motion.direct import direct_kinematics, fk_report
    d = design(a)
    rep = fk_report(d, a.q)
    if a.json:
        print(to_json({"arch": rep["arch"], "solutions": [
            {k: s[k] for k in ("x", "y", "theta", "mode", "det_A")} for s in rep["solutions"]]}))
        return 0
    arch = d.architecture
    fk = direct_kinematics(d, a.q)
    print(f"{arch.name} at {arch.joint} = ({', '.join(f'{v:g}' for v in a.q)}) {arch.joint_unit}: "
          f"{fk.count} assembly mode{'s' if fk.count != 1 else ''}"
          + ("" if fk.count else ": no pose of the platform closes the three legs"))
    for s in rep["solutions"]:
        sv = "".join({1: "+", -1: "\u2212", 0: "0"}[v] for v in s["signs"])
        mode = f"({sv}) on a serial singularity" if s["mode"] is None else f"mode {s['mode']} ({sv})"
        print(f"  x = {s['x']:11.6f} mm  y = {s['y']:11.6f} mm  theta = {s['theta']:+.6f} rad  "
              f"{mode}  det A = {_fmt(s['det_A'], '.6e')}")
    return 0


def _path_arguments(q):
    q.description = ("Evaluate a path (a CSV file with a header x,y,theta: mm, mm, rad; at least two rows) in "
                     "working modes: feasible, serial / parallel singularities met, min and mean 1/kappa of "
                     "A_bar and K_bar, and the best mode (feasible, no singularity, largest minimum "
                     "1/kappa(K_bar)).")
    q.add_argument("--csv", required=True, help="the path: CSV with header x,y,theta")
    q.add_argument("--modes", type=arg(checks.integer, "modes", 1, 8), nargs="+", default=None,
                   help="working modes (default: all of the architecture's)")
    q.add_argument("--json", action="store_true", help="print one JSON object")
    add_design(q)


@command("path", "a path of poses in every working mode: singularities, 1/kappa, the best mode", _path_arguments)
def _cmd_path(a):
    from ..motion.paths import path_report, read_path_csv
    d = design(a)
    checks.path_file("--csv", a.csv)  # its size, before a byte is read
    poses = read_path_csv(a.csv)
    modes = None if a.modes is None else tuple(a.modes)
    n_modes = len(d.architecture.modes if modes is None else set(modes))
    cost = checks.check_path_cost("--csv", poses.shape[0], n_modes)
    if cost.seconds > 20:  # on stderr, with --json too
        print(f"path: {cost.describe('poses')} (a rough estimate)", file=sys.stderr)
    rep = path_report(d, poses, modes)  # in pieces: the memory of 10^4 samples, whatever the path's length
    if a.json:
        print(to_json({"arch": rep["arch"], "modes": {m: {k: v[k] for k in ("feasible", "serial", "parallel",
                                                                               "min", "mean")}
                                                       for m, v in rep["modes"].items()},
                       "best": rep["best"]}))
        return 0
    f = lambda v: "n/a" if v is None else f"{v:.4f}"  # noqa: E731
    yn = lambda b: "yes" if b else "no"  # noqa: E731
    print(f"{rep['arch']} path of {rep['n_poses']} poses ({a.csv})")
    print("| mode | feasible | serial | parallel | min 1/kappa(A_bar) | min 1/kappa(K_bar) | mean 1/kappa(K_bar) |")
    print("|---|---|---|---|---|---|---|")
    for m, v in rep["modes"].items():
        print(f"| {m} | {yn(v['feasible'])} | {yn(v['serial'])} | {yn(v['parallel'])} | {f(v['min']['A_bar'])} | "
              f"{f(v['min']['K_bar'])} | {f(v['mean']['K_bar'])} |")
    print("best working mode: " + ("none (no mode is feasible without a singularity)" if rep["best"] is None
                                   else str(rep["best"])))
    return 0
