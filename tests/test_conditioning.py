import numpy as np
import pytest

import prr3

EPS = np.finfo(float).eps


def _with_singular_values(rng, s):
    n = s.shape[0]
    U, _ = np.linalg.qr(rng.normal(size=(n, 3, 3)))
    V, _ = np.linalg.qr(rng.normal(size=(n, 3, 3)))
    return U @ (s[:, :, None] * V.transpose(0, 2, 1))


def _families(rng, n=20000):
    lg = lambda lo, hi: 10 ** rng.uniform(lo, hi, n)
    one = np.ones(n)
    scale = lg(-3, 5)[:, None]
    fam = {
        "random": rng.normal(size=(n, 3, 3)) * scale[:, :, None],
        "near-singular": _with_singular_values(rng, np.stack([one, lg(-6, 0), lg(-6, 0)], 1) * scale),
        "near-isotropic": _with_singular_values(rng, (1 + rng.uniform(-1e-7, 1e-7, (n, 3))) * scale),
        "repeated largest": _with_singular_values(rng, np.stack([one, one, lg(-6, 0)], 1) * scale),
        "repeated smallest": _with_singular_values(rng, np.stack([one, *(2 * [lg(-6, 0)])], 1) * scale),
        "exactly isotropic": _with_singular_values(rng, np.ones((n, 3)) * scale),
    }
    return fam


@pytest.mark.parametrize("family", ["random", "near-singular", "near-isotropic", "repeated largest",
                                    "repeated smallest", "exactly isotropic"])
def test_closed_form_matches_svd(rng, family):
    M = _families(rng)[family]
    ic = prr3.inverse_condition(M)
    ref = prr3.inverse_condition_svd(M)
    ok = ref >= 1e-6
    assert ok.sum() > 1000
    rel = np.abs(ic[ok] - ref[ok]) / ref[ok]
    # 1e-10 relative wherever 1/kappa >= 1e-5 ...
    big = ref[ok] >= 1e-5
    assert rel[big].max() <= 1e-10
    # ... and within a few eps * kappa below: the accuracy floor of the SVD itself
    assert np.all(rel <= np.maximum(1e-10, 4 * EPS / ref[ok]))


def test_svd_itself_is_only_eps_kappa_accurate(rng):
    """Why the tolerance above relaxes below 1/kappa = 1e-5: LAPACK's own error is ~eps*kappa."""
    n = 20000
    s = np.stack([np.ones(n), np.full(n, 1e-6), np.full(n, 1e-6)], 1)
    ref = prr3.inverse_condition_svd(_with_singular_values(rng, s))
    assert np.abs(ref - 1e-6).max() / 1e-6 > 1e-11


def test_singular_and_degenerate():
    assert prr3.inverse_condition(np.zeros((3, 3))) == 0.0
    assert prr3.inverse_condition(np.diag([1.0, 2.0, 0.0])) == 0.0
    assert prr3.inverse_condition(np.eye(3)) == pytest.approx(1.0, abs=1e-15)
    assert np.isnan(prr3.inverse_condition(np.full((3, 3), np.nan)))
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 3, 3\)"):
        prr3.inverse_condition(np.eye(2))


def test_B_is_the_plain_ratio_not_its_square_root(rng):
    m = rng.uniform(-3, 3, size=(1000, 3))
    B = np.zeros((1000, 3, 3))
    B[:, range(3), range(3)] = m
    np.testing.assert_allclose(prr3.inverse_condition_diag(m), prr3.inverse_condition_svd(B), rtol=1e-14)
    np.testing.assert_allclose(prr3.inverse_condition_diag(m), np.abs(m).min(1) / np.abs(m).max(1))


def test_top_root_polynomial():
    """The polynomial replacing 2 cos(arccos(x) / 3) in the closed form (no trig calls)."""
    from prr3.engine.conditioning import _top_root
    x = np.linspace(-1.0, 1.0, 20001)
    ref = 2 * np.cos((np.pi - 2 * np.arcsin(np.sqrt(1 + x) / np.sqrt(2))) / 3)
    got = np.array([_top_root(v) for v in x])
    assert np.abs(got - ref).max() < 5e-14
    assert np.abs(got ** 3 - 3 * got - 2 * x)[x > -0.999].max() < 1e-12
