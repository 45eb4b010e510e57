"""How fast the explorer's map follows a design change (the budget: 0.3 s on an unloaded machine).

    python benchmarks/explorer.py [--rounds 5] [--updates 5] [--json FILE]

One update is what a user of ``MapExplorer`` (notebook 07, ``python -m prr3 app``) waits for
after moving a design slider: the loci of the mode on the whole grid recomputed (nothing
cached), the map drawn and rendered to PNG.  Each round makes ``--updates`` of them in one
process (``MapExplorer.time_updates``); the figure quoted is the median over every update
of every round, beside the fastest and slowest, the machine and its load average.  These
timings were assertions of the test suite; they live here because the suite must pass on
a busy machine.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from loci import cpu_model  # noqa: E402

#: seconds of one map update on an unloaded 2-core machine (the explorer's budget)
BUDGET = 0.3


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--rounds", type=int, default=5, help="rounds (default 5)")
    p.add_argument("--updates", type=int, default=5, help="updates per round (default 5)")
    p.add_argument("--json", default=None, help="also write the results here")
    a = p.parse_args(argv)
    import matplotlib
    matplotlib.use("Agg")
    from prr3.explore.widgets import MapExplorer

    load0 = os.getloadavg()[0]
    v = MapExplorer()  # compiles / loads the kernels and draws the first map
    secs = []
    for k in range(a.rounds):
        # a step of its own every round, so that no design of one round is in the cache of another
        r = v.time_updates(a.updates, dR=5.0 + 0.01 * k)
        secs += r
        print(f"round {k + 1}/{a.rounds}: " + " ".join(f"{t:.3f}" for t in r) + " s", flush=True)
    med = statistics.median(secs)
    print(f"machine: {cpu_model()}, {os.cpu_count()} cores, load average {load0:.2f} -> {os.getloadavg()[0]:.2f}")
    print(f"map update: median {med:.3f} s of {len(secs)} (fastest {min(secs):.3f}, slowest {max(secs):.3f}); "
          f"budget {BUDGET} s on an unloaded machine: {'within' if med <= BUDGET else 'over'}")
    if a.json:
        Path(a.json).write_text(json.dumps({"seconds": secs, "median": med, "budget": BUDGET,
                                            "machine": cpu_model(), "cores": os.cpu_count()}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
