"""The ``atlas`` command: the global index over a sweep of designs, on Dask (:mod:`prr3.atlas`)."""
from __future__ import annotations

import sys

from .. import checks
from ..errors import PROG, UsageError
from .registry import _n_theta, add_design, arg, command

__all__ = []  # nothing but the command, reached through prr3.cli.COMMANDS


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
    spec = atlas_spec(a.arch, vary=a.vary, fixed=fixed, modes=a.modes, step=a.step, n_theta=a.n_theta,
                      progress=not a.quiet)
    if a.scheduler is not None and not a.scheduler.strip():
        raise UsageError(f"{PROG} atlas: --scheduler must be an address such as tcp://127.0.0.1:8786")
    if a.scheduler is not None:  # in seconds, before any work: a silent port would hang the client
        from ..atlas.cluster import check_scheduler
        check_scheduler(a.scheduler, name="--scheduler")
    out = checks.output_file("--out", a.out)
    if a.workers is not None:
        from ..atlas.cluster import cores
        checks.local_workers("--workers", a.workers, cores())
    cache = None if a.no_cache else (a.cache if a.cache is not None else default_cache(str(out)))
    if cache is not None:  # before any cluster starts or any chunk is computed
        cache = checks.output_dir("--cache", cache)
    from ..atlas.spec import atlas_cost
    cost = atlas_cost(spec)
    if not a.quiet and cost is not None and cost.seconds > 20:
        print(f"atlas: {spec.n_designs} designs, at most about {checks.duration(cost.seconds)} of computing on 2 cores "
              "(each costed as the sweep's largest design)", file=sys.stderr)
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
