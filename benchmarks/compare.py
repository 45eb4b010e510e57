"""The 3-PRR loci engine of this checkout against another revision, side by side in one run.

    python benchmarks/compare.py [REV] [--rounds 5] [--n 201] [--n-theta 360] [--all]

REV (default ``HEAD~1``... any git revision, e.g. the commit before a refactor) is
checked out into a temporary git worktree; both engines then time the same
201 x 201 x 360 x 8-mode grid (``prr3.best_over_theta``, methods grid and exact) in
separate processes, alternating A, B, A, B ... so that a change of load on the machine
hits both alike; each process keeps the fastest of ``--repeats`` calls.  Reports the median poses/s of each and their ratio, with the machine
and the load average.  Each process imports its own tree's ``prr3`` (numba caches are
per tree and warmed before timing).  With ``--all``, the default designs of every
architecture (3-PRR, the paper's; 3-RPR; 3-RRR) are timed instead, each on its own workspace grid and
all its working modes, as ``make bench`` does.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

from loci import cpu_model  # noqa: E402

SNIPPET = r"""
import json, sys, time
sys.path.insert(0, {tree!r})
import prr3
cases = [("paper", prr3.PAPER_DESIGN, tuple(range(1, 9)))]
if {all_archs!r}:  # the 3-PRR's default design is the paper's
    cases = [(name, prr3.architecture(name).design(), prr3.architecture(name).modes)
             for name in prr3.architectures()]
out = {{}}
for label, d, modes in cases:
    G = prr3.position_grid(d, n={n})
    X, Y = G.mesh()
    for method in ("grid", "exact"):
        f = lambda: prr3.best_over_theta(d, X, Y, modes=modes, n_theta={n_theta}, method=method)
        f()
        ts = []
        for _ in range({repeats}):
            t = time.perf_counter(); f(); ts.append(time.perf_counter() - t)
        out[label + " " + method] = [min(ts), {n} * {n} * {n_theta} * len(modes)]
print(json.dumps(out))
"""


def run(tree: Path, n: int, n_theta: int, repeats: int = 1, all_archs: bool = False) -> dict:
    code = SNIPPET.format(tree=str(tree), n=n, n_theta=n_theta, repeats=repeats, all_archs=all_archs)
    r = subprocess.run([sys.executable, "-c", code], cwd=tree, capture_output=True, text=True, check=True)
    return json.loads(r.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("rev", nargs="?", default="HEAD~1", help="baseline git revision (default HEAD~1)")
    p.add_argument("--rounds", type=int, default=5, help="alternating rounds (default 5)")
    p.add_argument("--n", type=int, default=201)
    p.add_argument("--n-theta", type=int, default=360)
    p.add_argument("--repeats", type=int, default=3, help="timed calls per process, the fastest kept (default 3)")
    p.add_argument("--all", action="store_true", help="every architecture's default design (the 3-PRR's is the paper's)")
    p.add_argument("--json", default=None, help="also write the results here")
    a = p.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp) / "baseline"
        subprocess.run(["git", "worktree", "add", "-q", "--detach", str(base), a.rev], cwd=ROOT, check=True)
        try:
            times = {"this": {}, "baseline": {}}
            poses = {}
            for tree in (ROOT, base):  # compile / load the caches
                run(tree, 11, 16, all_archs=a.all)
            for k in range(a.rounds):
                for name, tree in (("this", ROOT), ("baseline", base)):
                    for case, (t, n_poses) in run(tree, a.n, a.n_theta, a.repeats, a.all).items():
                        times[name].setdefault(case, []).append(t)
                        poses[case] = n_poses
                print(f"round {k + 1}/{a.rounds}: " + "  ".join(
                    f"{case}: this {poses[case] / times['this'][case][-1]:.3e} baseline "
                    f"{poses[case] / times['baseline'][case][-1]:.3e}" for case in poses), flush=True)
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(base)], cwd=ROOT, check=False)
    rev = subprocess.run(["git", "rev-parse", "--short", a.rev], cwd=ROOT, capture_output=True, text=True).stdout.strip()
    print(f"machine: {cpu_model()}, {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}")
    res = {"baseline_rev": rev, "rounds": a.rounds, "n": a.n, "n_theta": a.n_theta}
    for case in poses:
        t_this = statistics.median(times["this"][case])
        t_base = statistics.median(times["baseline"][case])
        res[case] = {"poses": poses[case], "this_poses_per_s": poses[case] / t_this,
                     "baseline_poses_per_s": poses[case] / t_base, "ratio": t_base / t_this}
        print(f"{case:12s}: this {poses[case] / t_this:.3e} poses/s, baseline {rev} {poses[case] / t_base:.3e} "
              f"poses/s, ratio this/baseline {t_base / t_this:.3f}  (medians of {a.rounds})")
    if a.json:
        Path(a.json).write_text(json.dumps(res, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
