"""Isotropy checked for any architecture, and the mode symmetries shown one example per mode.

The 3-PRR's closed forms of :mod:`prr3.analysis.isotropy` (the pose P = O, theta = pi/3,
L = sqrt(2) r |sin gamma|) are derived for its sliders.  What holds for every architecture
is written here, over the interface (:func:`prr3.jacobians`,
:func:`prr3.analysis.characteristic.isotropy_residual`):

* :func:`isotropy_check`: whether a pose is isotropic for a length L, by the singular
  values of K_bar = B^-1 A_bar themselves (and those of A_bar, for comparison);
* :func:`isotropy_family`: at a fixed position, per orientation, the L-free isotropy
  residual and the length L* that would make the pose isotropic.  At a symmetric pose
  (P = O with the three legs alike) every orientation is isotropic for its own L*, and
  L* = sqrt(2) d with d the distance from P to the leg axes (the lines through C_i along
  w_i), so L* = sqrt(2) r |sin gamma| with gamma = angle B_i C_i P (B_i = A_i for the
  3-RPR) whatever the architecture;
* :func:`symmetry_examples`: from the symmetries found by :func:`prr3.find_symmetries`,
  one that moves each working mode (or, for a mode every symmetry fixes, each of them).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..motion.jacobians import jacobians
from .characteristic import ROOT_TOL, isotropy_residual, kappa_K_bar
from .isotropy import gamma_angles

__all__ = ["IsotropyCheck", "isotropy_check", "IsotropyFamily", "isotropy_family", "symmetry_examples"]


@dataclass(frozen=True)
class IsotropyCheck:
    """The singular values of K_bar and A_bar at one pose for one L.

    Attributes
    ----------
    L : float                         normalising length used, mm.
    sigma_K_bar : ndarray, shape (3,) singular values of K_bar = B^-1 A_bar, descending
                                      (3-PRR, 3-RPR: dimensionless; 3-RRR: 1/mm, as m_i is in mm^2).
    sigma_A_bar : ndarray, shape (3,) singular values of A_bar, descending, mm.
    inverse_condition_K_bar, inverse_condition_A_bar : float
                                      sigma_min / sigma_max (1 = isotropic).
    gram_error : float                max |K_bar^T K_bar / tau^2 - I| with tau^2 = tr(K_bar^T K_bar) / 3.
    residual : float                  |e| of :func:`prr3.isotropy_residual` (L-free; 0 iff some L makes
                                      the pose isotropic).
    L_star : float                    the L that would make it isotropic if ``residual`` is 0, mm.
    isotropic : bool                  1 - sigma_min / sigma_max of K_bar below ``tol``.
    """

    L: float
    sigma_K_bar: np.ndarray
    sigma_A_bar: np.ndarray
    inverse_condition_K_bar: float
    inverse_condition_A_bar: float
    gram_error: float
    residual: float
    L_star: float
    isotropic: bool


def isotropy_check(design, x: float, y: float, theta: float, mode: int, L: float | None = None,
                   tol: float = 1e-9) -> IsotropyCheck:
    """Check isotropy at the pose (x mm, y mm, theta rad) in ``mode`` by the singular values.

    Parameters
    ----------
    design : Design, RPRDesign or RRRDesign
    x, y, theta : float   the pose, mm, mm, rad.
    mode : int            a working mode of the design's architecture.
    L : float, optional   normalising length, mm (default: the design's own ``L``).
    tol : float           accepted 1 - sigma_min / sigma_max of K_bar.

    Returns
    -------
    IsotropyCheck

    Raises
    ------
    ValueError
        If the pose is not reachable in this mode, or serial-singular (K_bar undefined).
    """
    design.architecture.check_mode(mode)
    if L is not None:
        design = design.replace(L=float(L))
    J = jacobians(design, float(x), float(y), float(theta), int(mode))
    if not bool(J.ik.reachable) or not np.all(np.isfinite(J.K_bar)):
        raise ValueError(f"pose (x={x}, y={y}, theta={theta}) is not reachable in mode {mode}, or is "
                         "serial-singular: K_bar is not defined there")
    sK = np.linalg.svd(J.K_bar, compute_uv=False)
    sA = np.linalg.svd(J.A_bar, compute_uv=False)
    G = J.K_bar.T @ J.K_bar
    tau2 = float(np.trace(G)) / 3.0
    e, Ls = isotropy_residual(design, float(x), float(y), float(theta), int(mode))
    icK = float(sK[-1] / sK[0])
    return IsotropyCheck(L=float(design.L), sigma_K_bar=sK, sigma_A_bar=sA, inverse_condition_K_bar=icK,
                         inverse_condition_A_bar=float(sA[-1] / sA[0]),
                         gram_error=float(np.max(np.abs(G / tau2 - np.eye(3)))),
                         residual=float(np.linalg.norm(e)), L_star=float(Ls), isotropic=bool(1.0 - icK < tol))


@dataclass(frozen=True)
class IsotropyFamily:
    """Per orientation at one position: how far from isotropic, and the L that would make it so.

    Attributes (``n`` orientations)
    ----------
    mode : int; x, y : float (mm)    the working mode and the position of P.
    theta : ndarray, shape (n,)      orientations, rad.
    reachable : ndarray of bool (n,) reachable and not serial-singular.
    residual : ndarray, shape (n,)   |e| of :func:`prr3.isotropy_residual` (NaN where not reachable).
    isotropic : ndarray of bool (n,) ``residual < tol``.
    L_star : ndarray, shape (n,)     the L making the pose isotropic where ``isotropic``, mm.
    gamma : ndarray, shape (n, 3)    unsigned gamma_i = angle B_i C_i P in [0, pi], rad.
    axis_distance : ndarray (n, 3)   distance from P to leg axis i (the line through C_i along
                                     w_i), mm: |k_i| / |w_i|.
    inverse_condition_K_bar : ndarray (n,)   1/kappa(K_bar) with L = L_star (NaN where not reachable).
    """

    mode: int
    x: float
    y: float
    theta: np.ndarray
    reachable: np.ndarray
    residual: np.ndarray
    isotropic: np.ndarray
    L_star: np.ndarray
    gamma: np.ndarray
    axis_distance: np.ndarray
    inverse_condition_K_bar: np.ndarray


def isotropy_family(design, mode: int, thetas, x: float = 0.0, y: float = 0.0,
                    tol: float = ROOT_TOL) -> IsotropyFamily:
    """The isotropy of every orientation ``thetas`` (rad, shape (n,)) at P = (x, y) (mm) in ``mode``.

    ``tol`` bounds the residual |e| (dimensionless) of an isotropic pose (default
    :data:`prr3.analysis.characteristic.ROOT_TOL`).  See the module docstring for what it shows.
    """
    design.architecture.check_mode(mode)
    th = np.atleast_1d(np.asarray(thetas, dtype=float))
    if th.ndim != 1:
        raise ValueError(f"thetas must be a one-dimensional array of orientations, got shape {th.shape}")
    e, Ls = isotropy_residual(design, float(x), float(y), th, int(mode))
    res = np.linalg.norm(e, axis=-1)
    ok = np.isfinite(res)
    iso = ok & (np.where(ok, res, np.inf) < tol)
    J = jacobians(design, float(x), float(y), th, int(mode))
    with np.errstate(invalid="ignore", divide="ignore"):
        dist = np.abs(J.ik.k) / np.linalg.norm(J.ik.w, axis=-1)
        kap = kappa_K_bar(design, float(x), float(y), th, int(mode), np.where(ok, Ls, 1.0))
        ic = np.where(ok, 1.0 / kap, np.nan)
    gam = np.where(ok[:, None], gamma_angles(design, float(x), float(y), th, int(mode)), np.nan)
    return IsotropyFamily(mode=int(mode), x=float(x), y=float(y), theta=th, reachable=ok, residual=res,
                          isotropic=iso, L_star=np.where(ok, Ls, np.nan), gamma=gam,
                          axis_distance=np.where(ok[:, None], dist, np.nan), inverse_condition_K_bar=ic)


def symmetry_examples(design, symmetries) -> tuple:
    """One symmetry per working mode to check, from those found (:func:`prr3.find_symmetries`).

    Parameters
    ----------
    design : Design, RPRDesign or RRRDesign
    symmetries : sequence of prr3.ModeSymmetry

    Returns
    -------
    tuple of (mode, image mode, ModeSymmetry)
        For each mode of the architecture, in order, the first non-identity symmetry that maps it
        onto another mode; for a mode that every non-identity symmetry maps onto itself (the
        3-RPR's single mode), one row per non-identity symmetry.
    """
    others = [s for s in symmetries if not s.is_identity]
    rows = []
    for a in design.architecture.modes:
        moving = [s for s in others if s.mode_map[a] != a]
        if moving:
            rows.append((a, moving[0].mode_map[a], moving[0]))
        else:
            rows += [(a, a, s) for s in others]
    return tuple(rows)
