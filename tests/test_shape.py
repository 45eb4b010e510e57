import numpy as np
import pytest

from prr3.analysis.shape import elongation


def test_ellipse_elongation_is_its_axis_ratio():
    g = np.linspace(-3, 3, 601)
    X, Y = np.meshgrid(g, g)
    assert elongation(X, Y, (X / 2.5) ** 2 + (Y / 1.0) ** 2 <= 1) == pytest.approx(2.5, rel=5e-3)
    assert elongation(X, Y, X ** 2 + Y ** 2 <= 4) == pytest.approx(1.0, abs=2e-3)


def test_rotation_does_not_change_elongation():
    g = np.linspace(-3, 3, 401)
    X, Y = np.meshgrid(g, g)
    c, s = np.cos(0.7), np.sin(0.7)
    U, V = c * X + s * Y, -s * X + c * Y
    assert elongation(X, Y, (U / 2) ** 2 + V ** 2 <= 1) == pytest.approx(2.0, rel=1e-2)


def test_too_few_points_is_nan():
    assert np.isnan(elongation([0.0, 1.0], [0.0, 1.0], [True, True]))
