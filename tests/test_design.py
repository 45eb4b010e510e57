import math

import numpy as np
import pytest

import prr3


def test_defaults_and_characteristic_length():
    d = prr3.Design(200, 100, 200)
    assert d.L == pytest.approx(math.sqrt(2) * 100)
    assert prr3.Design(200, 100, 200, L=50).L == 50


def test_base_points_and_slider_conventions(design):
    A = design.A
    # A1 lower left, A2 lower right, A3 top, |OA_i| = R
    assert A[0, 0] < 0 and A[0, 1] < 0 and A[1, 0] > 0 and A[1, 1] < 0
    assert A[2, 0] == pytest.approx(0, abs=1e-12) and A[2, 1] == pytest.approx(200)
    np.testing.assert_allclose(np.linalg.norm(A, axis=1), 200)
    # alpha_i unit, from A_i to A_{i+1}
    for i in range(3):
        d = A[(i + 1) % 3] - A[i]
        np.testing.assert_allclose(design.alpha[i], d / np.linalg.norm(d), atol=1e-15)
    np.testing.assert_allclose(design.alpha[0], [1, 0], atol=1e-15)


@pytest.mark.parametrize("name", ["R", "r", "l", "L"])
@pytest.mark.parametrize("bad", [0, -1.0, float("nan"), float("inf"), "abc"])
def test_bad_lengths_are_named(name, bad):
    kw = dict(R=200, r=100, l=200)
    kw[name] = bad
    with pytest.raises(ValueError, match=rf"^{name} must be a positive finite length in mm"):
        prr3.Design(**kw)


def test_design_is_frozen(design):
    with pytest.raises(Exception):
        design.R = 3
    assert design.replace(l=250).l == 250
