"""benchmarks/loci.py --quick runs and writes valid JSON (no assertion on speed)."""
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_benchmark_quick(tmp_path):
    out = tmp_path / "bench.json"
    r = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "loci.py"), "--quick", "--json", str(out)],
                       cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    data = json.loads(out.read_text())
    assert data["quick"] is True
    for key in ("grid", "exact"):
        assert data["engine"][key]["poses_per_s"] > 0
    assert data["stacked_svd"]["poses_per_s"] > 0
    assert data["ratio_grid_over_svd"] > 0
    assert data["machine"]["cores"] >= 1 and data["machine"]["cpu_model"]
    assert data["grid"]["poses"] == data["grid"]["n"] ** 2 * data["grid"]["n_theta"] * 8
    # the engine's formulas agree with the independent SVD oracle on the subsample
    assert data["max_abs_diff_engine_vs_svd"] < 1e-8
    assert "ratio engine(grid) / stacked SVD" in r.stdout
