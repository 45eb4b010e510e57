"""How fast the explorer answers: a map update in the kernel, and the app in a browser.

    python benchmarks/explorer.py [--rounds 5] [--updates 5] [--json FILE]      # in the kernel
    python benchmarks/explorer.py --browser [--updates 8] [--json FILE]         # the app, in Chromium

**Kernel** (default): one update is what a user of ``MapExplorer`` (notebook 07,
``python -m prr3 app``) waits for after moving a design slider: the loci of the mode on
the whole grid recomputed (nothing cached or prepared: a jump to a new design), the map
drawn and rendered to PNG.  Each
round makes ``--updates`` of them in one process (``MapExplorer.time_updates``); the
figure quoted is the median over every update of every round, beside the fastest and
slowest.  Budget: 0.3 s, the kernel's share of the 0.5 s on screen.

**Browser** (``--browser``): starts ``python -m prr3 app`` on a free port, opens it in
headless Chromium (the system's, through Playwright, network cut off) and measures
(1) the first page: from the request to both pictures decoded (goal 5 s), ``--settle``
seconds (default 15) after the app began to serve: a user's time between starting the app and
opening it, in which the app prepares the page's kernel (``prr3.explore.voilaserver``), and
(2) ``--updates`` map updates alternating a working-mode choice and a key press on the R
slider (each a design or mode not shown before), from the input event to the new map
decoded on screen (goal 0.5 s; the median is quoted); each waits for the last one's pose
picture (drawn after the map) and 0.3 s more.  Both goals are for a quiet
machine; the machine and its load average are printed beside the figures.

Those changes are one step away, so the app has prepared their maps while the page was idle
(``prr3.explore.idle``).  The baseline, measured next in the same run (``--no-baseline``
skips it), is the app started with ``--no-prepare``, which computes every map on the change.

These timings are not assertions of the test suite, which must pass on a busy machine.
"""
from __future__ import annotations

import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from loci import cpu_model  # noqa: E402

#: seconds of one map update in the kernel on an unloaded 2-core machine (its share of UPDATE_GOAL)
BUDGET = 0.3
#: seconds from a change in the browser to the new map on screen, on a quiet machine
UPDATE_GOAL = 0.5
#: seconds from opening the app's page to both pictures on screen, on a quiet machine
FIRST_PAGE_GOAL = 5.0


def kernel(rounds: int, updates: int) -> dict:
    """Median seconds of a map update in the kernel (see the module docstring)."""
    import matplotlib
    matplotlib.use("Agg")
    from prr3.explore.widgets import MapExplorer

    v = MapExplorer()  # compiles / loads the kernels and draws the first map
    secs = []
    for k in range(rounds):
        # a step of its own every round, so that no design of one round is in the cache of another
        r = v.time_updates(updates, dR=5.0 + 0.01 * k)
        secs += r
        print(f"round {k + 1}/{rounds}: " + " ".join(f"{t:.3f}" for t in r) + " s", flush=True)
    med = statistics.median(secs)
    print(f"map update in the kernel: median {med:.3f} s of {len(secs)} (fastest {min(secs):.3f}, "
          f"slowest {max(secs):.3f}); budget {BUDGET} s on an unloaded machine: {'within' if med <= BUDGET else 'over'}")
    return {"seconds": secs, "median": med, "budget": BUDGET}


def browser(updates: int, warm: bool = False, settle: float = 15.0, prepare: bool = True) -> dict:
    """First page and map-update seconds of the app in headless Chromium (see the module docstring)."""
    sys.path.insert(0, str(ROOT / "tests"))
    from _appserver import free_port, wait_until_serving
    from _chromium import browser_missing, page  # the tests' Chromium, network cut off
    from prr3.explore.pagescripts import MAP_RECORDER_JS

    why = browser_missing()
    if why:
        raise RuntimeError(f"--browser: {why}")
    port = free_port()
    print(f"the app {'preparing the next maps' if prepare else 'with --no-prepare (baseline)'}:", flush=True)
    proc = subprocess.Popen([sys.executable, "-m", "prr3", "app", "--port", str(port)]
                            + ([] if prepare else ["--no-prepare"]), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    url = f"http://127.0.0.1:{port}/"
    both = ("(() => { const m = document.querySelector('img.prr3-map-image'),"
            " p = document.querySelector('img.prr3-pose-image');"
            " return m && p && m.naturalWidth > 0 && p.naturalWidth > 0; })()")
    out = {}
    try:
        wait_until_serving(url, proc)
        if warm:  # a visit before the timed one (which then gets a kernel of its own, not the prepared one)
            with page(1500, 1000) as (pg, _):
                pg.goto(url, wait_until="load", timeout=300_000)
                pg.wait_for_function(both, timeout=300_000)
        time.sleep(settle)  # the time a user takes between starting the app and opening the page
        with page(1500, 1000) as (pg, net):
            t0 = time.perf_counter()
            pg.goto(url, wait_until="load", timeout=300_000)
            pg.wait_for_function(both, timeout=300_000, polling=50)
            first = time.perf_counter() - t0
            print(f"first page: both pictures on screen {first:.2f} s after the request "
                  f"(goal {FIRST_PAGE_GOAL:g} s)", flush=True)

            def press_R():
                pg.locator(".prr3-control-R .noUi-handle").focus()
                pg.keyboard.press("ArrowRight")

            secs = []
            n_modes = pg.locator(".prr3-control-mode select option").count()
            for k in range(updates):
                pg.evaluate(MAP_RECORDER_JS)
                if k % 2 == 0:
                    pg.select_option(".prr3-control-mode select", index=(k // 2 + 1) % n_modes)
                else:
                    press_R()
                pg.wait_for_function("window.__prr3.changes.length > 0", timeout=60_000, polling=10)
                rec = pg.evaluate("window.__prr3")
                secs.append((rec["changes"][0]["t"] - rec["input"]) / 1000.0)
                print(f"update {k + 1}/{updates} ({'mode' if k % 2 == 0 else 'R'}): {secs[-1]:.3f} s", flush=True)
                # the kernel draws the pose after the map: the next change waits for it, as a user
                # looking at the new pictures would, so that no update queues behind the last one
                pg.wait_for_function("window.__prr3.poses.length > 0", timeout=60_000, polling=10)
                pg.wait_for_timeout(300)
            if net.blocked or net.failed or net.errors:
                raise RuntimeError(f"the page asked the network: {net}")
        med = statistics.median(secs)
        print(f"map update on screen: median {med:.3f} s of {len(secs)} (fastest {min(secs):.3f}, slowest "
              f"{max(secs):.3f}); goal {UPDATE_GOAL} s on a quiet machine: {'within' if med <= UPDATE_GOAL else 'over'}")
        out = {"first_page": first, "first_page_goal": FIRST_PAGE_GOAL, "update_seconds": secs,
               "update_median": med, "update_goal": UPDATE_GOAL}
    finally:
        os.killpg(proc.pid, signal.SIGTERM)  # the process group started here: app, Voila, kernels
        try:
            proc.wait(20)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--browser", action="store_true", help="measure the app in headless Chromium instead")
    p.add_argument("--rounds", type=int, default=5, help="kernel: rounds (default 5)")
    p.add_argument("--updates", type=int, default=None, help="updates per round (default 5; --browser: 8)")
    p.add_argument("--warm", action="store_true", help="--browser: one visit before the timed one")
    p.add_argument("--settle", type=float, default=15.0, help="--browser: seconds between the app serving "
                   "(and the --warm visit) and the timed visit (default 15)")
    p.add_argument("--no-baseline", dest="baseline", action="store_false",
                   help="--browser: skip the baseline run of the app with --no-prepare")
    p.add_argument("--json", default=None, help="also write the results here")
    a = p.parse_args(argv)
    load0 = os.getloadavg()[0]
    if a.browser:
        n = 8 if a.updates is None else a.updates
        res = browser(n, warm=a.warm, settle=a.settle)
        if a.baseline:
            res["baseline"] = base = browser(n, warm=a.warm, settle=a.settle, prepare=False)
            print(f"map update median: {res['update_median']:.3f} s prepared, {base['update_median']:.3f} s "
                  f"with --no-prepare; first page {res['first_page']:.2f} s and {base['first_page']:.2f} s")
    else:
        res = kernel(a.rounds, 5 if a.updates is None else a.updates)
    res.update(machine=cpu_model(), cores=os.cpu_count(), load_average=[load0, os.getloadavg()[0]])
    print(f"machine: {cpu_model()}, {os.cpu_count()} cores, load average {load0:.2f} -> {os.getloadavg()[0]:.2f}")
    if a.json:
        Path(a.json).write_text(json.dumps(res, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
