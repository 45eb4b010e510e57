"""The fast engine reproduces the values of the original implementation (commit 8a55819).

tests/data/loci_10mm_before.npz holds best_over_theta of the paper design on the 10 mm
grid, modes 1..8, computed before the engine was rewritten: the exact method (n_theta
360) and the paper protocol (grid, 24 samples), at the reachable positions.

The exact method then refined every maximum by golden section; it now refines the smooth
maxima of A_bar and K_bar by Brent's method.  Both converge to 1e-10 rad, and all but a
handful of the 38832 values agree to 1e-9.  The exceptions sit next to a leg's tangency
inside an arc (its slack touches 0 there, and 1/kappa is as sensitive as sqrt(slack)):
golden section, which evaluates within 1e-12 of the end of a leg's range as at the end,
lands a few 1e-8 higher there (at most 6.6e-8, at (+-110, -200) near theta = pi / 3).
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
    diff = np.abs(got - ref[key])
    assert diff.max() <= 1e-7
    assert (diff > 1e-9).sum() <= 10
