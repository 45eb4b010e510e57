"""The closure function of a planar 3-RPR's direct kinematics, and its roots by two routes.

Used by :mod:`prr3.motion.assembly`, which turns the candidate orientations into poses,
polishes them (:mod:`prr3.motion.polish`) and keeps the ones that close every leg.

The elimination (Gosselin, Sefrioui & Richard 1992 form).  With leg 1 as the
reference, ``u = C_1 - B_1`` (|u| = d_1), ``q_i = p_i - p_1``,
``e_i = B_i - B_1`` and ``w_i(theta) = Rot(theta) q_i - e_i`` (i = 2, 3),
subtracting the first loop equation from the others leaves two equations
linear in u::

    2 w_i^T u = g_i,   g_i = d_i^2 - d_1^2 - |w_i|^2,                   (i = 2, 3)

so ``u = N / (2 D)`` with ``D = w_2 x w_3`` and
``N = (w_3y g_2 - w_2y g_3, w_2x g_3 - w_3x g_2)``, and the first leg closes iff
the *closure function*

    f(theta) = |N|^2 - 4 d_1^2 D^2

vanishes.  f is a trigonometric polynomial of degree 3 in theta (its degree-4
harmonics cancel: the circular points), hence at most six real solutions.

Two independent routes find the roots of f:

1. *polynomial*: the tan-half-angle substitution ``t = tan((theta - theta_0)/2)``
   turns ``(1 + t^2)^4 f`` into a degree-8 polynomial built by exact coefficient
   arithmetic; it is ``(1 + t^2)`` times a sextic, whose roots are the
   eigenvalues of its companion matrix.  The offset theta_0 puts t = infinity
   where |f| is largest, so that no root is lost there and the sextic's leading
   coefficient is as large as it can be.
2. *scan*: f evaluated directly (no coefficients) at ``n_scan`` orientations;
   every sign change is bracketed and bisected to full precision; local minima
   of |f| with no sign change (near-tangencies: double roots) are candidates too.

Arrays are batched over N problems (data centred and scaled to unit size by
:mod:`prr3.motion.assembly`); orientations are rad.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["MAX_SOLUTIONS", "relative", "terms", "closure", "polynomial_thetas", "scan_thetas"]

_IM_TOL = 1e-5       # rad: a sextic root this close to the real axis is a real candidate
_BISECT = 34         # bisections of a scan bracket: 2 pi / 360 / 2^34 ~ 1e-12 rad (Newton does the rest)
_GOLDEN = 40         # golden-section steps: 0.618^40 ~ 4e-9 of two scan cells
_INVPHI = 0.6180339887498949
#: Real solutions at most (f is a trigonometric polynomial of degree 3).
MAX_SOLUTIONS = 6


# --------------------------------------------------------------------------------------------
# the elimination

def relative(b, p):
    """q_i = p_i - p_1 and e_i = B_i - B_1 for i = 2, 3: arrays (N, 2, 2) (leg, xy)."""
    return p[:, 1:] - p[:, :1], b[:, 1:] - b[:, :1]


def terms(q, e, d, c, s):
    """w_i, g_i, N, D at orientations with cos/sin ``c``, ``s`` of shape (N, K).

    Returns wx, wy, g : (N, K, 2) (legs 2, 3);  Nx, Ny, D : (N, K).
    """
    qx, qy = q[:, None, :, 0], q[:, None, :, 1]
    ex, ey = e[:, None, :, 0], e[:, None, :, 1]
    c, s = c[..., None], s[..., None]
    wx = c * qx - s * qy - ex
    wy = s * qx + c * qy - ey
    g = d[:, None, 1:] ** 2 - d[:, None, :1] ** 2 - (wx * wx + wy * wy)
    Nx = wy[..., 1] * g[..., 0] - wy[..., 0] * g[..., 1]
    Ny = wx[..., 0] * g[..., 1] - wx[..., 1] * g[..., 0]
    D = wx[..., 0] * wy[..., 1] - wy[..., 0] * wx[..., 1]
    return wx, wy, g, Nx, Ny, D


def closure(q, e, d, theta):
    """The closure function f(theta) = |N|^2 - 4 d_1^2 D^2 and the size of its terms, (N, K)."""
    _, _, _, Nx, Ny, D = terms(q, e, d, np.cos(theta), np.sin(theta))
    a = Nx * Nx + Ny * Ny
    b4 = 4.0 * d[:, :1] ** 2 * D * D
    return a - b4, a + b4


# --------------------------------------------------------------------------------------------
# route 1: the tan-half-angle sextic

def _lin(a, b, e):
    """Numerator of a c + b s + e under c = (1 - t^2)/(1 + t^2), s = 2t/(1 + t^2): ascending in t."""
    return np.stack([e + a, 2.0 * b, e - a], axis=-1)


def _pmul(a, b):
    """Product of batched polynomials (ascending coefficients, last axis)."""
    out = np.zeros(a.shape[:-1] + (a.shape[-1] + b.shape[-1] - 1,))
    for i in range(a.shape[-1]):
        out[..., i:i + b.shape[-1]] += a[..., i:i + 1] * b
    return out


#: Least-squares division of a degree-8 polynomial by (1 + t^2): F = M Q with M (9, 7).
_DIV = np.linalg.pinv(np.eye(9, 7) + np.eye(9, 7, k=-2))


def _sextic(q, e, d, theta0):
    """Coefficients (N, 7), ascending in t = tan((theta - theta0)/2), of f's sextic."""
    c0, s0 = np.cos(theta0)[:, None], np.sin(theta0)[:, None]
    # rotate the platform by theta0: Rot(theta) q = Rot(psi) Rot(theta0) q
    qx = c0 * q[..., 0] - s0 * q[..., 1]
    qy = s0 * q[..., 0] + c0 * q[..., 1]
    ex, ey = e[..., 0], e[..., 1]
    wx = _lin(qx, -qy, -ex)            # (N, 2, 3)
    wy = _lin(qy, qx, -ey)
    g = _lin(2.0 * (ex * qx + ey * qy), 2.0 * (ey * qx - ex * qy),
             d[:, 1:] ** 2 - d[:, :1] ** 2 - (qx ** 2 + qy ** 2) - (ex ** 2 + ey ** 2))
    Nx = _pmul(wy[:, 1], g[:, 0]) - _pmul(wy[:, 0], g[:, 1])
    Ny = _pmul(wx[:, 0], g[:, 1]) - _pmul(wx[:, 1], g[:, 0])
    D = _pmul(wx[:, 0], wy[:, 1]) - _pmul(wy[:, 0], wx[:, 1])
    F8 = _pmul(Nx, Nx) + _pmul(Ny, Ny) - 4.0 * d[:, :1] ** 2 * _pmul(D, D)
    return F8 @ _DIV.T


def polynomial_thetas(q, e, d, theta0):
    """Real roots theta of the sextic: (N, 6) with NaN where a root is not real."""
    Q = _sextic(q, e, d, theta0)
    lead = Q[:, 6]
    ok = np.abs(lead) > 0.0
    comp = np.zeros((Q.shape[0], 6, 6))
    comp[:, np.arange(1, 6), np.arange(5)] = 1.0
    with np.errstate(divide="ignore", invalid="ignore"):
        comp[:, :, 5] = -Q[:, :6] / np.where(ok, lead, 1.0)[:, None]
    comp[~ok] = 0.0
    t = np.linalg.eigvals(comp)
    psi = 2.0 * np.arctan(t.real)
    im = 2.0 * np.abs(t.imag) / (1.0 + np.abs(t) ** 2)  # |Im psi| to first order
    theta = theta0[:, None] + psi
    return np.where(ok[:, None] & (im <= _IM_TOL), theta, np.nan)


# --------------------------------------------------------------------------------------------
# route 2: the theta scan

def _bisect(q, e, d, lo, hi, flo):
    """Bisect brackets [lo, hi] of f (f(lo) = flo, f(hi) of the other sign) to full precision."""
    for _ in range(_BISECT):
        mid = 0.5 * (lo + hi)
        fm = closure(q, e, d, mid)[0]
        left = np.sign(fm) * np.sign(flo) <= 0
        hi = np.where(left, mid, hi)
        lo = np.where(left, lo, mid)
        flo = np.where(left, flo, fm)
    return 0.5 * (lo + hi)


def _first(mask, k):
    """Column indices of the first ``k`` True entries of each row, and which are real."""
    order = np.argsort(~mask, axis=1, kind="stable")[:, :k]
    return order, np.take_along_axis(mask, order, axis=1)


def scan_thetas(q, e, d, f, grid):
    """Roots of the closure f found from its samples ``f`` (N, n) on ``grid`` (n,).

    * every sign change between neighbouring samples is bisected;
    * at every local minimum of |f| with no sign change next to it, the extremum
      of f over the two neighbouring cells is found (golden section): if f
      changes sign there, the cell holds two close roots, both bisected; if it
      only touches zero (|f| <= 1e-6 of its terms), the extremum is a candidate
      double root.

    Returns (N, K) orientations, NaN-padded.
    """
    n = grid.size
    h = 2.0 * math.pi / n
    f1 = np.roll(f, -1, axis=1)
    change = (np.sign(f) * np.sign(f1) < 0) | (f == 0.0)
    af = np.abs(f)
    # Two roots in one cell make |f| <= 18 h^2 max|f| at its ends (Rolle puts a zero of f' between
    # them, and Bernstein's inequality bounds |f''| by 3^2 max|f| for a trigonometric polynomial
    # of degree 3): 5.5e-3 max|f| for n = 360.  Minima above twice that are not refined.
    fmax = np.max(af, axis=1, keepdims=True)
    minimum = ((af <= np.roll(af, 1, axis=1)) & (af < np.roll(af, -1, axis=1))
               & ~change & ~np.roll(change, 1, axis=1) & (af <= 1e-2 * (360.0 / n) ** 2 * fmax))
    out = []
    k = min(int(change.sum(axis=1).max()), 2 * MAX_SOLUTIONS)
    if k:
        order, valid = _first(change, k)
        flo = np.take_along_axis(f, order, axis=1)
        th = np.where(flo == 0.0, grid[order], _bisect(q, e, d, grid[order], grid[order] + h, flo))
        out.append(np.where(valid, th, np.nan))
    k = min(int(minimum.sum(axis=1).max()), 2 * MAX_SOLUTIONS)
    if k:
        order, valid = _first(minimum, k)
        sgn = np.sign(np.take_along_axis(f, order, axis=1))
        a, b = grid[order] - h, grid[order] + h
        # golden section for the minimum of sgn * f on [a, b]
        c1, c2 = b - _INVPHI * (b - a), a + _INVPHI * (b - a)
        g1, g2 = sgn * closure(q, e, d, c1)[0], sgn * closure(q, e, d, c2)[0]
        for _ in range(_GOLDEN):
            left = g1 < g2
            a, b = np.where(left, a, c1), np.where(left, c2, b)
            c1n = np.where(left, b - _INVPHI * (b - a), c2)
            c2n = np.where(left, c1, a + _INVPHI * (b - a))
            # one new evaluation per bracket: at c1 when moving left, at c2 otherwise
            fn = sgn * closure(q, e, d, np.where(left, c1n, c2n))[0]
            g1, g2 = np.where(left, fn, g2), np.where(left, g1, fn)
            c1, c2 = c1n, c2n
        tstar = 0.5 * (a + b)
        fstar, size = closure(q, e, d, tstar)
        lo = grid[order] - h
        pair = valid & (sgn * fstar < 0)
        flo = np.take_along_axis(f, (order - 1) % n, axis=1)
        r1 = _bisect(q, e, d, lo, tstar, flo)
        r2 = _bisect(q, e, d, tstar, grid[order] + h, fstar)
        touch = valid & ~pair & (np.abs(fstar) <= 1e-6 * size)
        out += [np.where(pair, r1, np.nan), np.where(pair, r2, np.nan), np.where(touch, tstar, np.nan)]
    if not out:
        return np.full((f.shape[0], 0), np.nan)
    return np.concatenate(out, axis=1)
