import numpy as np
import pytest

import prr3

# the label check (PRR3_STRICT_LABELS) is set for the whole session by the checkout's conftest.py


@pytest.fixture
def design():
    return prr3.Design(200.0, 100.0, 200.0)


@pytest.fixture
def rng():
    return np.random.default_rng(20261214)


def random_reachable_poses(design, rng, n, mode, spread=120.0):
    """n random reachable poses (x, y, theta) in a mode, drawn near O."""
    out = []
    while len(out) < n:
        x, y = rng.uniform(-spread, spread, 2)
        t = rng.uniform(-np.pi, np.pi)
        ik = prr3.inverse_kinematics(design, x, y, t, mode)
        if ik.reachable and np.all(np.abs(ik.m) > 0.05 * design.l):
            out.append((x, y, t))
    return np.array(out)


def pytest_collection_finish(session):
    # the 3-RRR chapters (tests/test_reproduce_arch.py) run in a process of their own from here on,
    # on the core the rest of the suite leaves idle; their test waits for them.  Under pytest-xdist
    # (make test: a worker per core) every worker collects every test: the test starts them itself
    import os
    if os.environ.get("PYTEST_XDIST_WORKER"):
        return
    if any(item.nodeid.startswith("tests/test_reproduce_arch.py::test_the_3rrr_chapters") for item in session.items):
        from test_reproduce_arch import start_background_run
        start_background_run()


def pytest_sessionfinish(session, exitstatus):
    import sys
    mod = sys.modules.get("test_reproduce_arch")
    if mod is not None:
        mod.stop_background_run()
