"""Command line: ``python -m prr3 {pose,loci,index,fk,path,table1,reproduce,html} ...``.

Every subcommand is registered with :func:`command` and runs through the one
error path of :mod:`prr3.errors`: bad input or an unwritable output gives one
line on stderr naming the parameter and what is allowed, exit status 2; Ctrl-C
or SIGTERM one line, exit status 130 or 143, with no half-written file; only a
bug in prr3 gives a traceback (exit status 1).  Every value is checked by
:mod:`prr3.checks`, the one home of the limits.

Adding a subcommand::

    def _frob_arguments(p):               # p: an argparse parser
        p.add_argument("--n", type=arg(checks.integer, "n", 3, 99), default=9)
        add_design(p)                     # --arch and every architecture's design options

    @command("frob", "one line of help", _frob_arguments)
    def _cmd_frob(a):                     # a: the parsed arguments
        d = design(a)
        ...                               # raise ValueError / UsageError for bad input
        return 0
"""
from __future__ import annotations

import argparse
import math
import re
import sys
from dataclasses import dataclass
from typing import Callable

from .. import checks
from ..errors import PROG, UsageError, interruptible, run_command, to_json

__all__ = ["main", "command", "COMMANDS", "Command", "arg", "add_design", "design", "UsageError"]

#: A number as people type it, negative ones included (argparse alone takes "-1e-3" for an option).
_NUMBER = re.compile(r"^-(?:(?:\d[\d_]*(?:\.[\d_]*)?|\.\d[\d_]*)(?:[eE][-+]?\d+)?|inf|infinity|nan)$",
                     re.IGNORECASE)


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NUMBER

    def error(self, message):  # one line, exit status 2
        raise UsageError(f"{self.prog}: {message}")


@dataclass(frozen=True)
class Command:
    """A subcommand: its name, one line of help, ``arguments(parser)`` and ``run(args) -> exit status``."""

    name: str
    help: str
    arguments: Callable
    run: Callable


#: The registered subcommands, in the order of the help text.
COMMANDS: dict = {}


def command(name: str, help: str, arguments: Callable):
    """Decorator: register ``run(args) -> int`` as ``python -m prr3 name``; ``arguments(parser)`` adds its options."""
    def deco(run):
        COMMANDS[name] = Command(name, help, arguments, run)
        return run
    return deco


def arg(check, name, *limits):
    """An argparse ``type=``: ``check(name, text, *limits)`` from :mod:`prr3.checks`, its message kept."""
    def conv(text):
        try:
            v = check(name, text, *limits)
        except ValueError as e:
            raise argparse.ArgumentTypeError(str(e)) from None
        return float(v) if getattr(v, "ndim", None) == 0 else v
    conv.__name__ = name
    return conv


def add_design(p, arch=True):
    """``--arch`` (unless ``arch`` is False) and the design options of every architecture (mm).

    An option of another architecture than the chosen one is refused by :func:`design`.
    """
    from ..arch import get, names
    if arch:
        p.add_argument("--arch", choices=names(), default="3-PRR", metavar="{" + ",".join(names()) + "}",
                       help="architecture (default 3-PRR)")
    g = p.add_argument_group(f"design (mm, {checks.LENGTH_MIN:g} .. {checks.LENGTH_MAX:g}; defaults per architecture)")
    seen = {}
    for a in names():
        for n, v in get(a).defaults().items():
            seen.setdefault(n, []).append((a, v))
    for n, uses in seen.items():
        opt = "--" + n.replace("_", "-")
        if n == "L":
            h = "normalising length of A_bar (default sqrt(2) r)"
        else:
            h = ", ".join(f"{a} {v:g}" for a, v in uses) if len(uses) < len(names()) else f"default {uses[0][1]:g}"
            h = f"{n} ({h})"
        g.add_argument(opt, dest="design_" + n, type=arg(checks.length, opt[2:]), default=None, help=h)


def design(a):
    """The design of the chosen architecture from the parsed options (an option of another one is an error)."""
    from ..arch import get
    arch = get(getattr(a, "arch", "3-PRR"))
    given = {k[len("design_"):]: v for k, v in vars(a).items() if k.startswith("design_") and v is not None}
    wrong = [n for n in given if n not in arch.parameters]
    if wrong:
        opts = " ".join("--" + n.replace("_", "-") for n in arch.parameters)
        raise UsageError(f"{PROG}: --{wrong[0].replace('_', '-')} is not an option of the {arch.name} "
                         f"(its design options: {opts})")
    kw = arch.defaults()
    kw.update(given)
    return arch.design(**kw)


def _n_theta(p, default=360, help="coarse theta samples (default 360)"):
    p.add_argument("--n-theta", type=arg(checks.integer, "n-theta", checks.N_THETA_MIN, checks.N_THETA_MAX),
                   default=default, help=help)


def _num(v):
    v = float(v)
    return v if math.isfinite(v) else None


def _fmt(v, spec):
    """A number for the text output; 'n/a' for a value that could not be computed."""
    return "n/a" if v is None else format(v, spec)


# --- pose -----------------------------------------------------------------------------------

def _pose_arguments(q):
    q.add_argument("--x", type=arg(checks.coordinate, "x"), required=True,
                   help=f"x of P, mm (|x| <= {checks.COORDINATE_MAX:g})")
    q.add_argument("--y", type=arg(checks.coordinate, "y"), required=True,
                   help=f"y of P, mm (|y| <= {checks.COORDINATE_MAX:g})")
    q.add_argument("--theta", type=arg(checks.angle, "theta"), default=None,
                   help="orientation, rad (any finite number, reduced exactly to (-pi, pi]); "
                        "omit it for the best 1/kappa over every reachable theta")
    q.add_argument("--mode", type=arg(checks.integer, "mode", 1, 8), required=True,
                   help="working mode 1..8 (3-RPR: 1)")
    _n_theta(q, help="coarse theta samples of the exact optimum (default 360)")
    q.add_argument("--method", choices=("exact", "grid"), default="exact",
                   help="exact optimum (default) or plain theta sampling")
    add_design(q)
    q.add_argument("--json", action="store_true", help="print one JSON object")


@command("pose", "kinematics and conditioning at one pose, or the best over theta", _pose_arguments)
def _cmd_pose(a):
    from ..motion.jacobians import inverse_conditions, jacobians
    from ..analysis.orientation import MATRICES, best_over_theta
    d = design(a)
    arch = d.architecture
    arch.check_mode(a.mode)
    joint = arch.joint != "q"  # "rho" is reported for the prismatic-actuated architectures
    if a.theta is not None:
        J = jacobians(d, a.x, a.y, a.theta, a.mode)
        ok = bool(J.ik.reachable)
        out = {"arch": arch.name, "reachable": ok}
        if ok:
            c = inverse_conditions(d, a.x, a.y, a.theta, a.mode)
            q = [_num(v) for v in J.ik.q]
            out.update({"q": q, "m": [_num(v) for v in J.ik.m], "det_A": _num(J.det_A),
                        "inverse_condition": {k: _num(getattr(c, k)) for k in MATRICES}})
        else:
            out.update({"q": None, "m": None, "det_A": None, "inverse_condition": None})
        if joint:
            out["rho"] = out["q"]
        if a.json:
            print(to_json(out))
        elif not ok:
            print(f"pose (x={a.x:g} mm, y={a.y:g} mm, theta={a.theta:g} rad) is not reachable by the "
                  f"{arch.name}: {arch.unreachable}")
        else:
            print(f"{arch.name} pose x={a.x:g} mm, y={a.y:g} mm, theta={a.theta:g} rad, mode {a.mode}: reachable")
            print(f"{arch.joint + ' (' + arch.joint_unit + ')':<12}" + "  ".join(_fmt(v, "12.6f") for v in out["q"]))
            print("m           " + "  ".join(_fmt(v, "12.6g") for v in out["m"]))
            print(f"det A       {_fmt(out['det_A'], '.6e')}")
            for k in MATRICES:
                print(f"1/kappa({k}) {_fmt(out['inverse_condition'][k], '.6f')}")
        return 0
    o = best_over_theta(d, a.x, a.y, modes=(a.mode,), n_theta=a.n_theta, method=a.method)
    ok = bool(o.reachable)
    if ok:
        out = {"arch": arch.name, "reachable": True,
               "inverse_condition": {k: _num(o.value(k, a.mode)) for k in MATRICES},
               "theta": {k: _num(o.argbest(k, a.mode)) for k in MATRICES}}
    else:
        out = {"arch": arch.name, "reachable": False, "inverse_condition": None, "theta": None}
    if a.json:
        print(to_json(out))
    elif not ok:
        print(f"position (x={a.x:g} mm, y={a.y:g} mm) is not reachable by the {arch.name} with any orientation")
    else:
        print(f"{arch.name} position x={a.x:g} mm, y={a.y:g} mm, mode {a.mode}: best over theta ({a.method})")
        for k in MATRICES:
            print(f"1/kappa({k}) {_fmt(out['inverse_condition'][k], '.6f')} at theta = "
                  f"{_fmt(out['theta'][k], '+.6f')} rad")
    return 0


# --- loci -----------------------------------------------------------------------------------

#: seconds of compiled work between two checks for Ctrl-C / SIGTERM in ``loci``
LOCI_BLOCK_SECONDS = 0.25


def _loci_arguments(q):
    q.add_argument("--n", type=arg(checks.integer, "n", 3, checks.GRID_NODES_MAX), default=201,
                   help=f"grid nodes per side, 3..{checks.GRID_NODES_MAX} (default 201)")
    _n_theta(q)
    q.add_argument("--modes", type=arg(checks.integer, "modes", 1, 8), nargs="+", default=[1, 2],
                   help="working modes")
    q.add_argument("--method", choices=("exact", "grid"), default="exact")
    q.add_argument("--out", required=True, help="output file, must end in .npz (written atomically)")
    q.add_argument("--quiet", action="store_true", help="no progress bar")
    add_design(q)


def compute_loci_interruptibly(d, grid, modes, n_theta, method, progress=False, block_seconds=LOCI_BLOCK_SECONDS):
    """:func:`prr3.compute_loci` in blocks of rows of about ``block_seconds`` of work each.

    A signal (Ctrl-C, SIGTERM) is acted on between two blocks, so a large grid
    stops within about a second, not at the end of a long compiled call.
    """
    import time

    from ..analysis.loci import PositionGrid, compute_loci, join_rows, progress_line
    modes = tuple(modes)
    per_row = checks.grid_cost(grid.x.size, n_theta, len(modes), method).seconds
    rows = max(1, int(block_seconds / max(per_row, 1e-12)))
    parts, t0, ny = [], time.perf_counter(), grid.y.size
    for start in range(0, ny, rows):
        sub = PositionGrid(x=grid.x, y=grid.y[start:start + rows], step=grid.step)
        try:
            parts.append(compute_loci(d, grid=sub, modes=modes, n_theta=n_theta, method=method).optimum)
        except KeyboardInterrupt:
            if progress:  # end the progress bar's line before the one-line message
                print(file=sys.stderr, flush=True)
            raise
        if progress:
            done = min(ny, start + rows) / ny
            el = time.perf_counter() - t0
            progress_line(done, el)
    if progress:
        print(file=sys.stderr)
    return join_rows(d, grid, parts)


@command("loci", "isoconditioning loci on a grid, written to an .npz file", _loci_arguments)
def _cmd_loci(a):
    import time

    from ..files import atomic_path
    from ..analysis.loci import position_grid
    out = checks.output_file("--out", a.out, suffix=".npz")  # before minutes of computation
    d = design(a)
    modes = tuple(dict.fromkeys(a.modes))
    d.architecture.check_mode(modes)
    cost = checks.check_grid_cost(f"loci --n {a.n} --n-theta {a.n_theta} with {len(modes)} mode(s)",
                                  checks.grid_cost(a.n * a.n, a.n_theta, len(modes), a.method),
                                  hint="use a smaller --n or --n-theta")
    if not a.quiet and cost.seconds > 20:
        print(f"loci: {cost.describe()} (a rough estimate)", file=sys.stderr)
    t0 = time.perf_counter()
    loci = compute_loci_interruptibly(d, position_grid(d, n=a.n), modes, a.n_theta, a.method,
                                      progress=not a.quiet)
    with atomic_path(out) as tmp:
        with open(tmp, "wb") as f:  # a file object: numpy appends nothing to the name
            loci.save_npz(f)
    if not a.quiet:
        print(f"wrote {a.out} ({a.n}x{a.n} positions, {a.n_theta} theta samples, modes "
              f"{' '.join(map(str, modes))}) in {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    return 0


# --- index, fk, path -----------------------------------------------------------------------

def _index_arguments(q):
    q.description = ("Global conditioning index of one design: for each working mode, the mean over the "
                     "positions reachable with some theta of the exact best 1/kappa over theta, for A_bar, B "
                     "and K_bar, and the area of that region (mm^2).  Positions are the centres "
                     "((i + 1/2) S, (j + 1/2) S) of a square grid of step S, so that no row of centres lies "
                     "on a straight edge of the workspace; the area is the number of reachable centres times S^2.")
    q.add_argument("--modes", type=arg(checks.integer, "modes", 1, 8), nargs="+", default=None,
                   help="working modes (default: all of the architecture's)")
    q.add_argument("--step", type=arg(checks.length, "step"), default=5.0, help="grid step S, mm (default 5)")
    _n_theta(q, help="coarse theta samples of the exact optimum (default 360)")
    q.add_argument("--json", action="store_true", help="print one JSON object")
    q.add_argument("--quiet", action="store_true", help="no progress bar")
    add_design(q)


@command("index", "global conditioning index and workspace area of one design", _index_arguments)
def _cmd_index(a):
    from ..analysis.index import design_index
    from ..analysis.loci import position_grid
    d = design(a)
    modes = None if a.modes is None else tuple(dict.fromkeys(a.modes))
    arch = d.architecture
    arch.check_mode(arch.modes if modes is None else modes)
    g = position_grid(d, step=a.step, centred=True)  # refuses more than GRID_NODES_MAX nodes per side
    n_modes = len(arch.modes if modes is None else modes)
    cost = checks.check_grid_cost(f"index --step {a.step:g} --n-theta {a.n_theta} with {n_modes} mode(s)",
                                  checks.grid_cost(g.x.size * g.y.size, a.n_theta, n_modes, "exact"),
                                  hint="use a larger --step or a smaller --n-theta")
    if not (a.quiet or a.json) and cost.seconds > 20:
        print(f"index: {cost.describe()} (a rough estimate)", file=sys.stderr)
    r = interruptible(design_index, d, modes=modes, step=a.step, n_theta=a.n_theta,
                      progress=not (a.quiet or a.json))  # Ctrl-C stops it at once
    if a.json:
        print(to_json(r.as_json()))
        return 0
    print(f"{r.arch} global conditioning index (mean best 1/kappa over theta), {r.step:g} mm cell-centred "
          f"grid, {r.n_theta} theta samples")
    print("| mode | A_bar | B | K_bar | area (mm^2) |")
    print("|---|---|---|---|---|")
    f = lambda x: "n/a" if not math.isfinite(x) else f"{x:.4f}"  # noqa: E731
    for m, v in r.modes.items():
        print(f"| {m} | {f(v.A_bar)} | {f(v.B)} | {f(v.K_bar)} | {v.area:.0f} |")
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
          f"{fk.count} assembly mode{'s' if fk.count != 1 else ''}")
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
    poses = read_path_csv(a.csv)
    modes = None if a.modes is None else tuple(a.modes)
    rep = path_report(d, poses, modes)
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


# --- table1 ---------------------------------------------------------------------------------

def _table1_arguments(q):
    q.add_argument("--step", type=arg(checks.length, "step"), default=10.0,
                   help="grid step of the paper protocol, mm (default 10)")
    q.add_argument("--exact-step", type=arg(checks.length, "exact-step"), default=2.5,
                   help="grid step of the exact computation, mm (default 2.5)")
    q.add_argument("--json", action="store_true", help="print one JSON object")
    add_design(q, arch=False)


def table1_cost(d, step: float, exact_step: float, exact_n_theta: int = 360) -> "checks.GridCost":
    """Estimated memory and time of :func:`prr3.table1` (its two grids, modes 1 and 2)."""
    from ..analysis.loci import position_grid
    from ..analysis.table1 import PROTOCOL_N_THETA
    cost = None
    for opt, s, n_theta, method in (("--step", step, PROTOCOL_N_THETA, "grid"),
                                    ("--exact-step", exact_step, exact_n_theta, "exact")):
        try:
            g = position_grid(d, step=s)  # refuses more than GRID_NODES_MAX nodes per side
        except ValueError as e:
            raise ValueError(f"{opt}: {e}") from None
        c = checks.grid_cost(g.x.size * g.y.size, n_theta, 2, method)
        cost = c if cost is None else cost + c
    return cost


def _table1_quiet(d, step, exact_step):
    import warnings

    from ..analysis.table1 import table1
    with warnings.catch_warnings():  # an empty workspace: the means are NaN, reported as null / n/a
        warnings.filterwarnings("ignore", message="Mean of empty slice", category=RuntimeWarning)
        return table1(d, step=step, exact_step=exact_step)


@command("table1", "Table 1: global index, paper vs paper protocol vs exact", _table1_arguments)
def _cmd_table1(a):
    d = design(a)
    cost = checks.check_grid_cost(f"table1 --step {a.step:g} --exact-step {a.exact_step:g}",
                                  table1_cost(d, a.step, a.exact_step), hint="use a larger --step or --exact-step")
    if cost.seconds > 20:
        print(f"table1: {cost.describe()} (a rough estimate)", file=sys.stderr)
    t = interruptible(_table1_quiet, d, a.step, a.exact_step)  # Ctrl-C stops it at once
    if a.json:
        print(to_json(t.as_json()))
    else:
        print(t.markdown(), end="")
        if any(v != v for row in t.rows for v in row[3:]):
            print("(nan: no position of that grid is reachable in this design)")
    return 0


# --- reproduce, html ------------------------------------------------------------------------

def _reproduce_arguments(q):
    q.add_argument("--out", default=None,
                   help="write notebooks, figures and tables under this folder (required with -p)")
    q.add_argument("-p", "--parameter", nargs=2, action="append", default=[], metavar=("NAME", "VALUE"),
                   help="override a notebook parameter (repeatable; needs --out)")
    q.add_argument("--only", nargs="+", default=None, help="run only these notebooks (name prefixes)")


@command("reproduce", "run the notebooks with papermill; regenerate figures and tables", _reproduce_arguments)
def _cmd_reproduce(a):
    from ..reproduce import reproduce
    return reproduce(out=a.out, parameters=a.parameter, only=a.only)


def _html_arguments(q):
    q.add_argument("--out", default=None, help="output folder (default build/html)")


@command("html", "render the executed notebooks, figures and Table 1 as a static web site", _html_arguments)
def _cmd_html(a):
    from ..article.site import main as site_main
    return site_main(out=a.out)


def _atlas_arguments(q):
    q.description = ("Design atlas: the global conditioning index (as the index command) of every design of a "
                     "sweep of one or two design parameters, evenly spaced, the others fixed; written as a "
                     "netCDF dataset (dims mode x the swept parameters; A_bar, B, K_bar, area).  Runs on a "
                     "Dask LocalCluster started for the run, or on an existing cluster (--scheduler).  "
                     "Finished chunks are kept in a cache folder, so a killed run started again recomputes "
                     "nothing already done.")
    q.add_argument("--vary", nargs=4, action="append", required=True, metavar=("NAME", "START", "STOP", "NUM"),
                   help="sweep design parameter NAME (e.g. r, l, L, l1, rho-max) over NUM evenly spaced "
                        "values from START to STOP, mm; once or twice")
    q.add_argument("--modes", type=arg(checks.integer, "modes", 1, 8), nargs="+", default=None,
                   help="working modes (default: all of the architecture's)")
    q.add_argument("--step", type=arg(checks.length, "step"), default=5.0,
                   help="grid step S of the index, mm (default 5)")
    _n_theta(q, help="coarse theta samples of the exact optimum (default 360)")
    q.add_argument("--out", required=True, help="output netCDF file (.nc)")
    w = q.add_mutually_exclusive_group()
    w.add_argument("--workers", type=arg(checks.integer, "workers", 1, 1024), default=None,
                   help="worker processes of the local Dask cluster (default: the machine's cores)")
    w.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run on an existing Dask cluster, e.g. tcp://127.0.0.1:8786 (dask scheduler / dask worker)")
    q.add_argument("--threads", type=arg(checks.integer, "threads", 1, 1024), default=None,
                   help="numba threads per worker (default: cores // workers locally; the workers' own on a cluster)")
    q.add_argument("--chunk", type=arg(checks.integer, "chunk", 1, 100_000), default=None,
                   help="designs per Dask task and cache file (default: automatic, at most 16)")
    c = q.add_mutually_exclusive_group()
    c.add_argument("--cache", default=None, metavar="DIR",
                   help="cache folder (default: .prr3-atlas-cache beside --out)")
    c.add_argument("--no-cache", action="store_true", help="keep no cache")
    q.add_argument("--quiet", action="store_true", help="no progress bar or summary on stderr")
    add_design(q)


@command("atlas", "design atlas: the global index over a sweep of one or two design parameters, on Dask",
         _atlas_arguments)
def _cmd_atlas(a):
    from ..atlas.sweep import atlas_spec, default_cache, run_atlas, write_atlas
    # not design(a): the defaults of a swept parameter must not be combined with the fixed ones
    # (e.g. --rho-min 350 with the default rho_max 300 when rho-max is swept); atlas_spec refuses
    # an option of another architecture and checks every design of the sweep
    fixed = {k[len("design_"):]: v for k, v in vars(a).items() if k.startswith("design_") and v is not None}
    spec = atlas_spec(a.arch, vary=a.vary, fixed=fixed, modes=a.modes, step=a.step, n_theta=a.n_theta)
    if a.scheduler is not None and not a.scheduler.strip():
        raise UsageError(f"{PROG} atlas: --scheduler must be an address such as tcp://127.0.0.1:8786")
    out = checks.output_file("--out", a.out)
    cache = None if a.no_cache else (a.cache if a.cache is not None else default_cache(str(out)))
    run = run_atlas(spec, workers=a.workers, scheduler=a.scheduler, threads=a.threads, cache=cache,
                    chunk=a.chunk, progress=not a.quiet)
    write_atlas(run.dataset, str(out))
    if not a.quiet:
        if run.rejected:
            print(f"atlas: {len(run.rejected)} corrupt cache file(s) deleted and recomputed", file=sys.stderr)
        print(f"wrote {a.out}: {spec.arch}, {spec.n_designs} designs x modes {' '.join(map(str, spec.modes))} "
              f"({run.computed} computed in {run.chunks} chunks, {run.reused} from the cache"
              f"{'' if run.cache is None else ' ' + str(run.cache)})", file=sys.stderr)
    return 0


def _pdf_arguments(q):
    q.add_argument("--out", default=None, help="output PDF file (default build/prr3-article.pdf)")
    q.add_argument("--site", default=None, help="folder the article is built in first (default build/html)")


@command("pdf", "the web article printed to PDF by headless Chromium", _pdf_arguments)
def _cmd_pdf(a):
    from ..article.pdf import pdf_main
    if a.out is not None:
        checks.output_file("--out", a.out, ".pdf")
    try:
        return pdf_main(out=a.out, site=a.site)
    except RuntimeError as e:  # no Chromium, or it failed to print
        raise UsageError(f"{PROG} pdf: {e}") from None


def _app_arguments(q):
    q.add_argument("--port", type=arg(checks.integer, "port", 1, 65535), default=8866,
                   help="TCP port on 127.0.0.1 (default 8866)")
    q.add_argument("--open", action="store_true", help="open the page in the default browser")
    add_design(q)


@command("app", "serve the live explorer (Voila) on http://127.0.0.1:PORT/", _app_arguments)
def _cmd_app(a):
    from ..explore.app import serve
    return serve(design(a), port=a.port, open_browser=a.open)


def _parser():
    p = _Parser(prog=PROG, description="Kinematics and conditioning of planar three-DOF parallel manipulators "
                                       "(3-PRR, 3-RPR, 3-RRR).")
    names = ",".join(COMMANDS)
    sub = p.add_subparsers(dest="command", parser_class=_Parser, metavar=f"{{{names}}}")
    sub.required = True
    for c in COMMANDS.values():
        c.arguments(sub.add_parser(c.name, help=c.help))
    return p


def _main(argv):
    a = _parser().parse_args(argv)
    return COMMANDS[a.command].run(a)


def main(argv=None) -> int:
    """Run ``python -m prr3 ...``; return the exit status (see :mod:`prr3.errors`)."""
    return run_command(_main, argv)
