"""The design studies: ``loci`` (isoconditioning loci to an .npz file), ``index``, ``table1`` and ``isotropy``."""
from __future__ import annotations

import math
import sys

from .. import checks
from ..errors import interruptible, to_json
from ..errors import PROG, UsageError
from .registry import _n_theta, add_design, arg, command, design

__all__ = ["LOCI_BLOCK_SECONDS", "compute_loci_interruptibly", "table1_cost"]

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
    if not a.quiet and cost.seconds > 20:  # on stderr: with --json too, stdout is the JSON alone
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


def _isotropy_arguments(q):
    q.description = ("The characteristic length L of a design in a working mode: the largest L for which some pose "
                     "makes K_bar isotropic (kappa(K_bar) = 1, the paper's definition), or, where no L gives an "
                     "isotropic pose, the L minimising the smallest kappa(K_bar) over the workspace (searched "
                     "within 0.1 to 10 times sqrt(2) r); with the pose where it is attained.  "
                     "JSON: {\"arch\", \"mode\", \"L\", \"kappa_min\", \"isotropic\", \"definition\": "
                     "\"isotropic\" | \"min-kappa\", \"pose\": {\"x\", \"y\", \"theta\"}} (mm, rad).")
    q.add_argument("--mode", type=arg(checks.integer, "mode", 1, 8), required=True,
                   help="working mode 1..8 (3-RPR: 1)")
    q.add_argument("--n-theta", type=arg(checks.integer, "n-theta", 8, 3600), default=180,
                   help="orientations searched on [-pi, pi), 8..3600 (default 180)")
    q.add_argument("--json", action="store_true", help="print one JSON object")
    add_design(q)


@command("isotropy", "the characteristic length of a design in a working mode, and its isotropic pose",
         _isotropy_arguments)
def _cmd_isotropy(a):
    from ..analysis.characteristic import find_characteristic_length
    if getattr(a, "design_L", None) is not None:
        raise UsageError(f"{PROG} isotropy: --L cannot be given: the command computes the characteristic length")
    d = design(a, own_length=False)
    d.architecture.check_mode(a.mode)
    c = interruptible(find_characteristic_length, d, a.mode, n_theta=a.n_theta)
    if c.at_bound:
        print(f"isotropy: no isotropic pose, and the smallest kappa(K_bar) keeps falling to the search's "
              f"bound L = {c.L:g} mm (the min-kappa definition has no minimum inside it)", file=sys.stderr)
    if a.json:
        print(to_json(c.as_dict()))
        return 0
    x, y, t = c.pose
    print(f"{c.arch}, mode {c.mode}: characteristic length L = {c.L:.6f} mm ({c.definition} definition)")
    if c.isotropic:
        lo, hi = c.L_range
        print(f"isotropic pose (kappa(K_bar) = {c.kappa_min:.12f}) at x = {x:.6f} mm, y = {y:.6f} mm, "
              f"theta = {t:+.6f} rad; isotropic poses found at {c.n_isotropic} of {c.n_theta} orientations, "
              f"with L from {lo:.6f} to {hi:.6f} mm")
    else:
        print(f"no isotropic pose at any L (searched at {c.n_theta} orientations); the smallest kappa(K_bar) "
              f"over the workspace is {c.kappa_min:.6f}, at x = {x:.6f} mm, y = {y:.6f} mm, theta = {t:+.6f} rad")
    return 0
