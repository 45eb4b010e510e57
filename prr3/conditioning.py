"""Inverse condition numbers 1/kappa = sigma_min / sigma_max of 3x3 matrices.

The paper defines kappa = sigma_l / sigma_s (eq. 5) but its Table 1 and its loci
report the *inverse* condition number, a figure in [0, 1] that is 1 at isotropy
and 0 at a singularity; so does this package.

For the diagonal matrix B = diag(m_i) the figure is ``min|m_i| / max|m_i|``.
The paper writes kappa(B) = sqrt(beta_max / beta_min) in section 3.6; that is a
slip (the singular values of a diagonal matrix are the |m_i| themselves, and
Table 1's 0.709 matches the plain ratio, not its square root).

Closed form for a general 3x3 matrix M, batched
------------------------------------------------
With N = cof(M) (the cofactor matrix, whose singular values are
sigma_2 sigma_3, sigma_1 sigma_3, sigma_1 sigma_2),

    1/kappa(M) = sigma_3 / sigma_1 = |det M| / (sigma_max(M) * sigma_max(N)),

so only *largest* eigenvalues of the symmetric matrices M M^T and N N^T are
needed, never a small eigenvalue that would suffer from cancellation.  The
largest eigenvalue of a symmetric 3x3 matrix is found from the trigonometric
parametrisation of its characteristic cubic, with the trigonometric functions
replaced by a few Newton steps on the cubic, and, when the two largest
eigenvalues nearly coincide (where the cubic loses half the digits), by
deflating the well-separated smallest eigenvector and solving the remaining
2x2 problem exactly.  The result agrees with ``numpy.linalg.svd`` to about
``eps * kappa``, which is also the accuracy of the SVD itself.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["inverse_condition", "inverse_condition_diag", "inverse_condition_svd"]


@njit(cache=True, inline="always")
def _top_root(x):
    """Largest root t in [1.53, 2] of t^3 - 3 t - 2 x = 0 for x in [-1/2, 1].

    Equals 2 cos(arccos(x) / 3); computed by Newton steps from a chord
    (t(x) is concave, f convex: after the first step the iterates decrease
    monotonically to the root and f' >= 4 keeps it well conditioned).
    """
    t = 1.5320888862379560 + (x + 0.5) * 0.31194074250802933
    for _ in range(5):
        t -= (t * t * t - 3.0 * t - 2.0 * x) / (3.0 * t * t - 3.0)
    return t


@njit(cache=True)
def lam_max_sym3(a, b, c, d, e, f):
    """Largest eigenvalue of the symmetric matrix [[a, b, c], [b, d, e], [c, e, f]]."""
    q = (a + d + f) / 3.0
    a0 = a - q
    d0 = d - q
    f0 = f - q
    p2 = (a0 * a0 + d0 * d0 + f0 * f0 + 2.0 * (b * b + c * c + e * e)) / 6.0
    if p2 <= 0.0:
        return q
    p = math.sqrt(p2)
    det_d = a0 * (d0 * f0 - e * e) - b * (b * f0 - e * c) + c * (b * e - d0 * c)
    x = det_d / (2.0 * p2 * p)
    if x > 1.0:
        x = 1.0
    elif x < -1.0:
        x = -1.0
    if x >= -0.5:
        # the largest eigenvalue is well separated from the middle one
        return q + p * _top_root(x)
    # the two largest nearly coincide; the smallest is well separated
    lam3 = q - p * _top_root(-x)
    r0x, r0y, r0z = a - lam3, b, c
    r1x, r1y, r1z = b, d - lam3, e
    r2x, r2y, r2z = c, e, f - lam3
    # eigenvector of lam3: the longest cross product of two rows of S - lam3 I
    v0x = r0y * r1z - r0z * r1y
    v0y = r0z * r1x - r0x * r1z
    v0z = r0x * r1y - r0y * r1x
    v1x = r0y * r2z - r0z * r2y
    v1y = r0z * r2x - r0x * r2z
    v1z = r0x * r2y - r0y * r2x
    v2x = r1y * r2z - r1z * r2y
    v2y = r1z * r2x - r1x * r2z
    v2z = r1x * r2y - r1y * r2x
    n0 = v0x * v0x + v0y * v0y + v0z * v0z
    n1 = v1x * v1x + v1y * v1y + v1z * v1z
    n2 = v2x * v2x + v2y * v2y + v2z * v2z
    if n0 >= n1 and n0 >= n2:
        vx, vy, vz, nn = v0x, v0y, v0z, n0
    elif n1 >= n2:
        vx, vy, vz, nn = v1x, v1y, v1z, n1
    else:
        vx, vy, vz, nn = v2x, v2y, v2z, n2
    if nn <= 0.0:
        return q + p * _top_root(x)
    s = 1.0 / math.sqrt(nn)
    vx *= s
    vy *= s
    vz *= s
    # orthonormal basis (u, w) of the plane orthogonal to v
    ax, ay, az = abs(vx), abs(vy), abs(vz)
    if ax <= ay and ax <= az:
        ux, uy, uz = 0.0, -vz, vy  # v x e_x
    elif ay <= az:
        ux, uy, uz = vz, 0.0, -vx  # v x e_y
    else:
        ux, uy, uz = -vy, vx, 0.0  # v x e_z
    s = 1.0 / math.sqrt(ux * ux + uy * uy + uz * uz)
    ux *= s
    uy *= s
    uz *= s
    wx = vy * uz - vz * uy
    wy = vz * ux - vx * uz
    wz = vx * uy - vy * ux
    # 2x2 projection T = [u w]^T S [u w]
    sux = a * ux + b * uy + c * uz
    suy = b * ux + d * uy + e * uz
    suz = c * ux + e * uy + f * uz
    swx = a * wx + b * wy + c * wz
    swy = b * wx + d * wy + e * wz
    swz = c * wx + e * wy + f * wz
    t00 = ux * sux + uy * suy + uz * suz
    t11 = wx * swx + wy * swy + wz * swz
    t01 = ux * swx + uy * swy + uz * swz
    h = 0.5 * (t00 - t11)
    return 0.5 * (t00 + t11) + math.sqrt(h * h + t01 * t01)


@njit(cache=True, inline="always")
def _det3_lu(m00, m01, m02, m10, m11, m12, m20, m21, m22):
    """det M by Gaussian elimination with partial pivoting (backward stable).

    The cofactor expansion is not accurate when two singular values are small
    (its error is eps * sigma_1^3); elimination keeps it to eps * kappa.
    """
    # first pivot: largest |entry| in column 0
    a0, a1, a2 = abs(m00), abs(m10), abs(m20)
    if a1 > a0 and a1 >= a2:
        m00, m01, m02, m10, m11, m12 = m10, m11, m12, m00, m01, m02
        sgn = -1.0
    elif a2 > a0 and a2 > a1:
        m00, m01, m02, m20, m21, m22 = m20, m21, m22, m00, m01, m02
        sgn = -1.0
    else:
        sgn = 1.0
    if m00 == 0.0:
        return 0.0
    f1 = m10 / m00
    f2 = m20 / m00
    b11 = m11 - f1 * m01
    b12 = m12 - f1 * m02
    b21 = m21 - f2 * m01
    b22 = m22 - f2 * m02
    if abs(b21) > abs(b11):
        b11, b12, b21, b22 = b21, b22, b11, b12
        sgn = -sgn
    if b11 == 0.0:
        return 0.0
    c22 = b22 - (b21 / b11) * b12
    return sgn * m00 * b11 * c22


@njit(cache=True)
def inv_cond3(m00, m01, m02, m10, m11, m12, m20, m21, m22):
    """sigma_min / sigma_max of one 3x3 matrix given by its entries (row major)."""
    # cofactor matrix N
    n00 = m11 * m22 - m12 * m21
    n01 = m12 * m20 - m10 * m22
    n02 = m10 * m21 - m11 * m20
    n10 = m02 * m21 - m01 * m22
    n11 = m00 * m22 - m02 * m20
    n12 = m01 * m20 - m00 * m21
    n20 = m01 * m12 - m02 * m11
    n21 = m02 * m10 - m00 * m12
    n22 = m00 * m11 - m01 * m10
    det = _det3_lu(m00, m01, m02, m10, m11, m12, m20, m21, m22)
    if det == 0.0:
        return 0.0
    lam = lam_max_sym3(
        m00 * m00 + m01 * m01 + m02 * m02,
        m00 * m10 + m01 * m11 + m02 * m12,
        m00 * m20 + m01 * m21 + m02 * m22,
        m10 * m10 + m11 * m11 + m12 * m12,
        m10 * m20 + m11 * m21 + m12 * m22,
        m20 * m20 + m21 * m21 + m22 * m22,
    )
    mu = lam_max_sym3(
        n00 * n00 + n01 * n01 + n02 * n02,
        n00 * n10 + n01 * n11 + n02 * n12,
        n00 * n20 + n01 * n21 + n02 * n22,
        n10 * n10 + n11 * n11 + n12 * n12,
        n10 * n20 + n11 * n21 + n12 * n22,
        n20 * n20 + n21 * n21 + n22 * n22,
    )
    v = abs(det) / math.sqrt(lam * mu)
    return 1.0 if v > 1.0 else v


@njit(cache=True)
def _inv_cond_stack(M, out):
    for i in range(M.shape[0]):
        out[i] = inv_cond3(M[i, 0], M[i, 1], M[i, 2], M[i, 3], M[i, 4],
                           M[i, 5], M[i, 6], M[i, 7], M[i, 8])


def inverse_condition(M) -> np.ndarray:
    """Inverse condition number sigma_min / sigma_max of a stack of 3x3 matrices.

    Parameters
    ----------
    M : array_like, shape (..., 3, 3)
        Matrices (any units: the ratio is dimensionless).

    Returns
    -------
    ndarray, shape (...)
        Values in [0, 1]; 0 for a singular matrix, NaN where ``M`` has a
        non-finite entry (e.g. an unreachable pose).
    """
    M = np.asarray(M, dtype=np.float64)
    if M.shape[-2:] != (3, 3):
        raise ValueError(f"M must have shape (..., 3, 3), got {M.shape}")
    shape = M.shape[:-2]
    flat = np.ascontiguousarray(M.reshape(-1, 9))
    out = np.empty(flat.shape[0])
    _inv_cond_stack(flat, out)
    bad = ~np.isfinite(flat).all(axis=1)
    out[bad] = np.nan
    return out.reshape(shape)


def inverse_condition_diag(m) -> np.ndarray:
    """Inverse condition number of diag(m_i): ``min|m_i| / max|m_i|``.

    Parameters
    ----------
    m : array_like, shape (..., 3)
        Diagonal entries m_i of B (eq. 4b, 8c), mm.

    Returns
    -------
    ndarray, shape (...)
        Values in [0, 1]; 0 if every m_i is 0 (fully degenerate), NaN where an
        entry is not finite.
    """
    a = np.abs(np.asarray(m, dtype=np.float64))
    hi = a.max(axis=-1)
    lo = a.min(axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.where(hi > 0, lo / np.where(hi > 0, hi, 1.0), 0.0)
    return np.where(np.isfinite(a).all(axis=-1), out, np.nan)


def inverse_condition_svd(M) -> np.ndarray:
    """Reference 1/kappa via ``numpy.linalg.svd`` (slow; for checks)."""
    s = np.linalg.svd(np.asarray(M, dtype=np.float64), compute_uv=False)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(s[..., 0] > 0, s[..., -1] / s[..., 0], 0.0)
