"""The fast engine reproduces the values of the original implementation (commit 8a55819).

tests/data/loci_10mm_before.npz holds best_over_theta of the paper design on the 10 mm
grid, modes 1..8, computed before the engine was rewritten: the exact method (n_theta
360) and the paper protocol (grid, 24 samples), at the reachable positions.
"""
from pathlib import Path

import numpy as np
import pytest

import prr3

DATA = Path(__file__).parent / "data" / "loci_10mm_before.npz"


@pytest.mark.parametrize("method,n_theta,key", [("exact", 360, "exact"), ("grid", 24, "grid24")])
def test_loci_unchanged_on_10mm_grid(method, n_theta, key):
    ref = np.load(DATA)
    d = prr3.Design(200.0, 100.0, 200.0)
    loci = prr3.compute_loci(d, grid=prr3.position_grid(d, step=10.0), modes=tuple(range(1, 9)),
                             n_theta=n_theta, method=method)
    reach = ref["reachable" if key == "exact" else "reachable_grid24"]
    np.testing.assert_array_equal(loci.reachable, reach)
    got = loci.optimum.best[loci.reachable]
    assert np.abs(got - ref[key]).max() <= 1e-9
