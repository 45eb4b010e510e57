"""Throughput, strong scaling and memory of the design atlas (python -m prr3 atlas).

    python benchmarks/atlas.py [--quick] [--no-full] [--json atlas-bench.json]

1. ``local_default``: the atlas of the issue, run as a user runs it
   (``python -m prr3 atlas`` in a subprocess, default local cluster, no cache):
   3-PRR, r from 20 to 180 mm and l from 50 to 250 mm, 41 values each (r/R 0.1..0.9,
   l/R 0.25..1.25; the paper's design r = 100, l = 200 is a grid point), modes 1 and 2,
   5 mm cell-centred grid, 360 theta.  Wall-clock time (process start to exit),
   designs/s, and peak memory: the largest sum of the resident set sizes of the
   command and all its child processes (the cluster's workers), sampled every 0.2 s;
   also their CPU seconds, and CPU / cores as the wall time to expect on an idle
   machine (a shared machine's load stretches the wall time, not the CPU time).
2. ``workers_1``, ``workers_2``: strong scaling, the same question on a coarser
   sweep (same ranges, 5 x 5 values) on local clusters of 1 and 2 worker processes,
   one numba thread each, run from this process (:func:`prr3.atlas.run_atlas`);
   designs/s over the computation (cluster start excluded; ``wall_s`` includes it).
3. ``dask_processes``: that sweep on a real ``dask scheduler`` and ``dask worker
   --nworkers 2 --nthreads 1`` started here as separate processes on 127.0.0.1
   (the distributed path: task and result transfer over TCP).

The three runs of the coarse sweep must give identical datasets (``identical_outputs``).
``--quick`` shrinks every sweep (3 x 3 designs on a 25 mm grid, 60 theta) for CI;
``--no-full`` skips run 1.  The load average is printed: the machine may be shared.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

import psutil  # noqa: E402

from prr3 import atlas as at  # noqa: E402
from prr3.atlas.cluster import cores  # noqa: E402

from _daskcluster import dask_processes  # noqa: E402

FULL = dict(r=(20.0, 180.0, 41), l=(50.0, 250.0, 41), step=5.0, n_theta=360)
COARSE = dict(r=(20.0, 180.0, 5), l=(50.0, 250.0, 5), step=5.0, n_theta=360)
QUICK_FULL = dict(r=(60.0, 140.0, 3), l=(150.0, 250.0, 3), step=25.0, n_theta=60)
QUICK_COARSE = dict(r=(60.0, 140.0, 3), l=(150.0, 250.0, 2), step=25.0, n_theta=60)
MODES = (1, 2)


def _spec(s):
    return at.atlas_spec("3-PRR", vary=[("r", *s["r"]), ("l", *s["l"])], modes=MODES, step=s["step"],
                         n_theta=s["n_theta"])


def _cli_args(s):
    return ["--vary", "r", *map(repr, s["r"][:2]), str(s["r"][2]), "--vary", "l", *map(repr, s["l"][:2]),
            str(s["l"][2]), "--modes", *map(str, MODES), "--step", repr(s["step"]), "--n-theta", str(s["n_theta"])]


def _tree_sample(p: psutil.Process, cpu: dict) -> int:
    """Sum of the resident set sizes of ``p`` and its descendants; their CPU seconds recorded in ``cpu``."""
    total = 0
    try:
        procs = [p] + p.children(recursive=True)
    except psutil.NoSuchProcess:
        return 0
    for q in procs:
        try:
            with q.oneshot():
                total += q.memory_info().rss
                t = q.cpu_times()
                cpu[q.pid] = max(cpu.get(q.pid, 0.0), t.user + t.system)
        except psutil.NoSuchProcess:
            pass
    return total


def run_command(s, out: Path) -> dict:
    """``python -m prr3 atlas`` on the default local cluster; wall time and peak tree memory."""
    # a fresh cache (nothing reused): its chunk files show the progress of a long run
    cmd = [sys.executable, "-m", "prr3", "atlas", *_cli_args(s), "--out", str(out), "--cache", str(out.parent / "cache")]
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    peak = [0]
    cpu = {}
    stop = threading.Event()

    def sample():
        ps = psutil.Process(p.pid)
        while not stop.is_set():
            peak[0] = max(peak[0], _tree_sample(ps, cpu))
            stop.wait(0.2)

    th = threading.Thread(target=sample, daemon=True)
    th.start()
    try:
        _, err = p.communicate()
    except BaseException:
        p.send_signal(signal.SIGINT)  # the command stops its cluster on Ctrl-C
        p.wait()
        raise
    wall = time.perf_counter() - t0
    stop.set()
    th.join()
    if p.returncode != 0:
        raise SystemExit(f"atlas command failed:\n{err[-3000:]}")
    n = _spec(s).n_designs
    cpu_s = sum(cpu.values())  # up to the last 0.2 s sample of each process
    return {"designs": n, "wall_s": wall, "designs_per_s": n / wall, "peak_rss_bytes": peak[0],
            "cpu_s": cpu_s, "cpu_s_per_design": cpu_s / n, "idle_machine_wall_s_estimate": cpu_s / cores(),
            "workers": cores(), "command": "python -m prr3 atlas " + " ".join(cmd[4:-4])}


def run_api(spec, **kw) -> tuple:
    t0 = time.perf_counter()
    r = at.run_atlas(spec, cache=None, **kw)
    wall = time.perf_counter() - t0
    return {"designs": spec.n_designs, "compute_s": r.seconds, "wall_s": wall,
            "designs_per_s": spec.n_designs / r.seconds}, r.dataset


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="tiny sweeps (CI)")
    ap.add_argument("--no-full", action="store_true", help="skip the full 41 x 41 atlas")
    ap.add_argument("--json", default=None, help="write the results to this file")
    a = ap.parse_args(argv)
    full, coarse = (QUICK_FULL, QUICK_COARSE) if a.quick else (FULL, COARSE)
    res = {"quick": a.quick, "machine": {"cores": cores(), "cpu": platform.processor() or platform.machine(),
                                         "load_average_start": os.getloadavg()}}
    with tempfile.TemporaryDirectory() as tmp:
        if not a.no_full:
            spec = _spec(full)
            print(f"local default cluster, {spec.n_designs} designs ({full['r'][2]} r x {full['l'][2]} l), "
                  f"modes 1 2, step {full['step']:g} mm, {full['n_theta']} theta ...", flush=True)
            res["local_default"] = run_command(full, Path(tmp) / "full.nc")
            x = res["local_default"]
            print(f"  {x['designs']} designs in {x['wall_s']:.1f} s -> {x['designs_per_s']:.2f} designs/s; "
                  f"peak memory {x['peak_rss_bytes'] / 2**20:.0f} MiB (command + workers)", flush=True)
            print(f"  CPU {x['cpu_s']:.0f} s ({x['cpu_s_per_design']:.3f} s per design): on {cores()} idle cores "
                  f"about {x['idle_machine_wall_s_estimate'] / 60:.1f} min", flush=True)
        spec = _spec(coarse)
        print(f"strong scaling on {spec.n_designs} designs (1 numba thread per worker):", flush=True)
        dsets = []
        for w in (1, 2):
            res[f"workers_{w}"], ds = run_api(spec, workers=w, threads=1)
            dsets.append(ds)
            x = res[f"workers_{w}"]
            print(f"  {w} worker(s): {x['designs_per_s']:.3f} designs/s ({x['compute_s']:.1f} s computing, "
                  f"{x['wall_s']:.1f} s with cluster start)", flush=True)
        res["strong_scaling_speedup"] = res["workers_2"]["designs_per_s"] / res["workers_1"]["designs_per_s"]
        print(f"  speed-up 2 / 1 workers: {res['strong_scaling_speedup']:.2f}", flush=True)
        t0 = time.perf_counter()
        with dask_processes(n_workers=2, nthreads=1) as address:
            started = time.perf_counter() - t0
            res["dask_processes"], ds = run_api(spec, scheduler=address, threads=1)
            res["dask_processes"]["cluster_start_s"] = started
        dsets.append(ds)
        x = res["dask_processes"]
        print(f"  dask scheduler + 2 dask worker processes: {x['designs_per_s']:.3f} designs/s "
              f"({x['compute_s']:.1f} s computing; cluster started in {started:.1f} s)", flush=True)
        res["identical_outputs"] = all(d.identical(dsets[0]) for d in dsets[1:])
        print(f"  identical outputs: {res['identical_outputs']}")
    res["machine"]["load_average_end"] = os.getloadavg()
    print(f"load average (1, 5, 15 min) at start {res['machine']['load_average_start']}, "
          f"at end {res['machine']['load_average_end']} on {cores()} cores")
    if a.json:
        Path(a.json).write_text(json.dumps(res, indent=2) + "\n")
    return 0 if res["identical_outputs"] else 1


if __name__ == "__main__":
    sys.exit(main())
