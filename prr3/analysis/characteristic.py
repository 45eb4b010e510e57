"""The characteristic length of a design in a working mode, any architecture (sections 3.3, 3.4).

Write ``K = B^-1 A = [U | k]`` at a pose: ``U`` (3 x 2, dimensionless) has the rows
``w_i^T / m_i`` and ``k`` (3,, mm) the entries ``-k_i / m_i`` (eqs. 4, 8).  The normalised
``K_bar = [U | k / L]`` is isotropic (eqs. 9a-f) iff ``K_bar^T K_bar = tau^2 I``, i.e.

    U^T U = tau^2 I_2,   U^T k = 0,   and   L = |k| / tau = sqrt(2) |k| / ||U||_F.

The first two conditions do not involve L: they are four equations on the pose (x, y,
theta), the *isotropy residual* ``e`` (:func:`isotropy_residual`, normalised to [-1, 1]),
and each pose that satisfies them fixes its own L, ``L*(pose)``.  Four equations in three
unknowns have no solution in general; a symmetric pose (P = O with all legs alike: the
3-PRR's modes 1 and 5) satisfies them for every orientation, with L* = sqrt(2) times the
distance from P to the leg axes.  So:

The length an isotropic pose can need is bounded, for every architecture whose rows of A are
``[w_i^T, w_i^T E (c_i - p)]``: ``|k_i| = |w_i| delta_i`` with ``delta_i <= |C_i - P| = r`` the
distance from P to leg i's axis, so ``|k|^2 <= r^2 ||U||_F^2`` and

    L*(pose) <= sqrt(2) r,   with equality iff every leg axis is perpendicular to P C_i

(gamma_i = pi/2, the paper's eq. 10).  :func:`find_characteristic_length` therefore looks first
at P = O, where a symmetric mode is isotropic at every orientation: if L* reaches sqrt(2) r
there, that is the characteristic length, exactly, without the grid search.

* **isotropic** definition (the paper's): where isotropic poses exist, the characteristic
  length is the largest L* over them (for the 3-PRR, sqrt(2) r, at gamma = pi/2: the
  paper's "several isotropic configurations, whereas L is unique");
* **min-kappa** definition (Angeles and co-workers' kinetostatic one): where no pose is
  isotropic, the L minimising the smallest kappa(K_bar) over the workspace.

:func:`find_characteristic_length` searches for isotropic poses at every orientation of a grid
(least squares in (x, y) from the best node of a position grid; a root is accepted when
the residual is below 1e-10), maximises L* over the orientations found, and otherwise
minimises kappa(K_bar) jointly over (x, y, theta, L) from the best nodes (Nelder-Mead).
It is a search on a grid: an isotropic set narrower than the grid's orientation step, or
a minimum of kappa far from every node's basin, can be missed; the result says how the
search was sampled.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ..arch import architecture_of
from ..engine.conditioning import inverse_condition
from ..motion.jacobians import jacobians

__all__ = ["isotropy_residual", "CharacteristicLength", "find_characteristic_length", "kappa_K_bar",
           "design_length", "with_design_length", "NoCharacteristicLength", "REFERENCE_MODE", "ROOT_TOL", "DEFINITIONS"]

#: a pose is isotropic when its residual |e| (dimensionless) is below this
ROOT_TOL = 1e-10
#: the two definitions of the characteristic length, in the order they are tried
DEFINITIONS = ("isotropic", "min-kappa")
#: a least-squares search for an isotropic pose starts from a grid node whose |e| is below this
START_RESIDUAL = 0.3
#: the working mode whose characteristic length normalises a design made without L (every m_i > 0)
REFERENCE_MODE = 1
#: the min-kappa search keeps L within these multiples of sqrt(2) r (see :func:`find_characteristic_length`)
L_BOUNDS = (0.1, 10.0)


class NoCharacteristicLength(ValueError):
    """A working mode reaches no pose away from its singularities (an empty workspace)."""


def _parts(design, x, y, theta, mode):
    J = jacobians(design, x, y, theta, mode)
    with np.errstate(invalid="ignore", divide="ignore"):
        K = J.A / J.ik.m[..., None]
    ok = J.ik.reachable & np.all(J.ik.m != 0.0, axis=-1) & np.all(np.isfinite(K), axis=(-2, -1))
    return K[..., :2], K[..., 2], ok


def isotropy_residual(design, x, y, theta, mode):
    """The L-free isotropy conditions at poses, and the L each pose would need.

    Parameters
    ----------
    design : a prr3 design
    x, y, theta : array_like   poses, mm, mm, rad (broadcast together, shape S).
    mode : int                 working mode of the design's architecture.

    Returns
    -------
    e : ndarray, shape S + (4,)
        ``((G00 - G11) / tr G, 2 G01 / tr G, (U^T k) / (||U||_F |k|))`` with ``G = U^T U``: all
        four vanish iff some L makes K_bar isotropic there.  NaN where the pose is not
        reachable, or serial-singular (some m_i = 0).
    L : ndarray, shape S
        ``L* = sqrt(2) |k| / ||U||_F``, mm: the length that makes it isotropic if ``e = 0``.
    """
    U, k, ok = _parts(design, x, y, theta, mode)
    G = np.einsum("...ia,...ib->...ab", U, U)
    tr = G[..., 0, 0] + G[..., 1, 1]
    nk = np.linalg.norm(k, axis=-1)
    c = np.einsum("...ia,...i->...a", U, k)
    with np.errstate(invalid="ignore", divide="ignore"):
        e = np.stack([(G[..., 0, 0] - G[..., 1, 1]) / tr, 2.0 * G[..., 0, 1] / tr,
                      c[..., 0] / np.sqrt(tr) / nk, c[..., 1] / np.sqrt(tr) / nk], axis=-1)
        L = math.sqrt(2.0) * nk / np.sqrt(tr)
    good = ok & (nk > 0) & (tr > 0)
    return np.where(good[..., None], e, np.nan), np.where(good, L, np.nan)


def kappa_K_bar(design, x, y, theta, mode, L):
    """kappa(K_bar) = sigma_max / sigma_min of ``K_bar = [U | k / L]`` at poses (>= 1; inf where
    unreachable or singular). ``L`` (mm) broadcasts with the poses."""
    U, k, ok = _parts(design, x, y, theta, mode)
    L = np.asarray(L, dtype=float)
    Kb = np.concatenate([U, (k / L[..., None] if L.ndim else k / L)[..., None]], axis=-1)
    ic = inverse_condition(np.where(ok[..., None, None], Kb, np.nan))
    with np.errstate(divide="ignore"):
        return np.where(np.isfinite(ic) & (ic > 0), 1.0 / np.where(ic > 0, ic, 1.0), np.inf)


@dataclass(frozen=True)
class CharacteristicLength:
    """The characteristic length of a design in a working mode, and the pose that defines it.

    Attributes
    ----------
    arch : str                 e.g. ``"3-RRR"``.
    mode : int                 working mode.
    L : float                  the characteristic length, mm.
    kappa_min : float          kappa(K_bar) at ``pose`` with this L (1 if isotropic; >= 1).
    isotropic : bool           some pose is isotropic (then ``definition == "isotropic"``).
    definition : str           ``"isotropic"`` (the largest L of an isotropic pose) or
                               ``"min-kappa"`` (the L minimising the smallest kappa(K_bar)).
    pose : tuple               (x mm, y mm, theta rad in (-pi, pi]) where it is attained.
    L_range : tuple or None    (smallest, largest) L of the isotropic poses found, mm.
    n_isotropic : int          orientations of the grid at which an isotropic pose was found.
    n_theta, n_xy : int        the search grid: orientations, and nodes per side of the positions.
    at_bound : bool            (min-kappa) L lies at a bound of the search (see :data:`L_BOUNDS`).
    """

    arch: str
    mode: int
    L: float
    kappa_min: float
    isotropic: bool
    definition: str
    pose: tuple
    L_range: tuple | None
    n_isotropic: int
    n_theta: int
    n_xy: int
    at_bound: bool = False

    def as_dict(self) -> dict:
        """The JSON object of ``python -m prr3 isotropy --json``."""
        x, y, t = self.pose
        return {"arch": self.arch, "mode": self.mode, "L": self.L, "kappa_min": self.kappa_min,
                "isotropic": self.isotropic, "definition": self.definition,
                "pose": {"x": x, "y": y, "theta": t}}


def _wrap(t):
    return float(math.remainder(float(t), 2.0 * math.pi)) if abs(t) > math.pi else float(t)


def _grid(design, n_xy):
    w = architecture_of(design).extent(design)
    return np.linspace(-w, w, n_xy)


def _root_at(design, mode, t, start):
    """Least squares in (x, y) for an isotropic pose at orientation ``t`` (rad) from ``start``
    (mm): ``(L*, x, y)`` if the residual falls below :data:`ROOT_TOL`, else None."""
    from scipy.optimize import least_squares

    def f(p):
        return np.nan_to_num(isotropy_residual(design, p[0], p[1], t, mode)[0], nan=10.0)
    sol = least_squares(f, start, xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=200)
    v, L = isotropy_residual(design, sol.x[0], sol.x[1], t, mode)
    if np.all(np.isfinite(v)) and float(np.linalg.norm(v)) < ROOT_TOL:
        return float(L), float(sol.x[0]), float(sol.x[1])
    return None


def _roots_at(design, mode, thetas, xs, chunk=8):
    """Per orientation, least squares in (x, y) from the grid node of smallest |e| (if below
    :data:`START_RESIDUAL`); the roots found, as (L*, x, y, theta)."""
    X, Y = np.meshgrid(xs, xs)
    found = []
    for s in range(0, thetas.size, chunk):
        th = thetas[s:s + chunk]
        e, _ = isotropy_residual(design, X[None], Y[None], th[:, None, None], mode)
        r = np.linalg.norm(e, axis=-1)
        r = np.where(np.isfinite(r), r, np.inf).reshape(th.size, -1)
        for j, t in enumerate(th):
            b = int(np.argmin(r[j]))
            if r[j, b] < START_RESIDUAL:
                root = _root_at(design, mode, float(t), [X.flat[b], Y.flat[b]])
                if root is not None:
                    found.append(root + (float(t),))
    return found


def _refine_max(design, mode, best, dth):
    """Maximise L* over theta near an isotropic orientation (x, y re-solved at each theta)."""
    from scipy.optimize import minimize_scalar
    state = {"p": np.array(best[1:3])}

    def neg_L(t):
        root = _root_at(design, mode, t, state["p"])
        if root is None:
            return 0.0
        state["p"] = np.array(root[1:])
        return -root[0]

    t0 = best[3]
    res = minimize_scalar(neg_L, bounds=(t0 - dth, t0 + dth), method="bounded", options={"xatol": 1e-12})
    L = -neg_L(res.x)
    if L > best[0]:
        return (L, float(state["p"][0]), float(state["p"][1]), float(res.x))
    return best


def _min_kappa(design, mode, xs, thetas, bounds, starts=4):
    """Minimise kappa(K_bar) jointly over (x, y, theta, L), L within ``bounds`` (mm), from the
    best grid nodes at a few lengths (Nelder-Mead over x, y, theta, log L)."""
    from scipy.optimize import minimize
    X, Y = np.meshgrid(xs, xs)
    cand = []
    for L in np.geomspace(bounds[0], bounds[1], 7):
        for th in np.array_split(thetas, max(1, thetas.size // 8)):
            kap = kappa_K_bar(design, X[None], Y[None], th[:, None, None], mode, L)
            for j in np.argsort(kap, axis=None)[:starts]:
                if np.isfinite(kap.flat[j]):
                    cand.append((float(kap.flat[j]), float(X.flat[j % X.size]), float(Y.flat[j % X.size]),
                                 float(th[j // X.size]), float(L)))
    cand.sort()
    if not cand:
        return None
    scale = float(xs[-1])
    lo, hi = math.log(bounds[0] / scale), math.log(bounds[1] / scale)
    best = None
    seen = []
    for kap0, x0, y0, t0, L0 in cand:
        if len(seen) == starts:
            break
        if any(abs(x0 - a) + abs(y0 - b) < 2 * (xs[1] - xs[0]) and abs(math.remainder(t0 - c, 2 * math.pi)) < 0.2
               for a, b, c in seen):
            continue  # a start in another's basin
        seen.append((x0, y0, t0))

        def f(z):  # L clipped to the bounds: a minimum beyond one lies exactly at it
            v = kappa_K_bar(design, z[0] * scale, z[1] * scale, z[2], mode, scale * math.exp(min(max(z[3], lo), hi)))
            return float(v) if np.isfinite(v) else 1e300
        res = minimize(f, np.array([x0 / scale, y0 / scale, t0, math.log(L0 / scale)]), method="Nelder-Mead",
                       options={"xatol": 1e-10, "fatol": 1e-14, "maxiter": 3000, "maxfev": 6000})
        if best is None or res.fun < best[0]:
            best = (float(res.fun), res.x[0] * scale, res.x[1] * scale, res.x[2],
                    scale * math.exp(min(max(res.x[3], lo), hi)))
    return best


def _at_centre(design, mode, thetas, rounds: int = 4, points: int = 33):
    """The bound attained at P = O: ``(n, L_lo, theta*)`` if some orientation there is isotropic
    with L* = sqrt(2) r (to 1e-12 relative), where n orientations of ``thetas`` are isotropic
    there with L* at least ``L_lo``; else None.

    The largest L* is located by ``rounds`` zooms of ``points`` samples, each 16 times narrower:
    L* is smooth at its maximum (delta = r sin gamma), so a theta within 5e-7 rad of it gives L*
    to 1e-13 relative.  Vectorised numpy, and no scipy import (the command line's start-up)."""
    def iso_L(t):
        e, L = isotropy_residual(design, 0.0, 0.0, t, mode)
        return np.where(np.all(np.abs(np.nan_to_num(e, nan=1.0)) < ROOT_TOL, axis=-1), L, -np.inf)
    L = iso_L(thetas)
    iso = np.isfinite(L)
    if not np.any(iso):
        return None
    j = int(np.argmax(L))
    t, best = float(thetas[j]), float(L[j])
    half = 2.0 * math.pi / thetas.size
    for _ in range(rounds):
        ts = t + np.linspace(-half, half, points)
        Ls = iso_L(ts)
        k = int(np.argmax(Ls))
        if Ls[k] > best:
            t, best = float(ts[k]), float(Ls[k])
        half /= 16.0
    if best < math.sqrt(2.0) * design.r * (1.0 - 1e-12):
        return None
    return int(iso.sum()), float(np.min(L[iso])), t


def find_characteristic_length(design, mode, n_theta: int = 180, n_xy: int = 41) -> CharacteristicLength:
    """The characteristic length of ``design`` in working ``mode`` (see the module docstring).

    Parameters
    ----------
    design : a prr3 design (its own ``L`` is not used).
    mode : int        a working mode of its architecture.
    n_theta : int     orientations searched on [-pi, pi) (>= 8).
    n_xy : int        nodes per side of the grid of start positions over the architecture's
                      extent (>= 5).

    Notes
    -----
    Without bounds the min-kappa problem is degenerate: towards a parallel singularity where
    every leg axis passes through P (every k_i -> 0), a vanishing L keeps k / L finite and
    kappa(K_bar) low (3-RRR, mode 2: kappa 1.14 at L = 0.39 mm).  So L is searched within
    :data:`L_BOUNDS` times sqrt(2) r (0.1 to 10 times the paper's value); a result at a bound
    says so in ``at_bound``.

    Returns
    -------
    CharacteristicLength

    Raises
    ------
    ValueError
        A mode the architecture does not have, a grid out of range, or a mode in which
        no pose is reachable away from the singularities.
    """
    arch = architecture_of(design)
    mode = int(arch.check_mode(mode))
    n_theta, n_xy = int(n_theta), int(n_xy)
    if not 8 <= n_theta <= 3600:
        raise ValueError(f"n_theta must be an integer in 8..3600, got {n_theta!r}")
    if not 5 <= n_xy <= 401:
        raise ValueError(f"n_xy must be an integer in 5..401, got {n_xy!r}")
    thetas = -math.pi + 2.0 * math.pi * np.arange(n_theta) / n_theta
    centre = _at_centre(design, mode, thetas)
    if centre is not None:  # the bound sqrt(2) r is attained: nothing is larger (module docstring)
        n, lo, t = centre
        L = math.sqrt(2.0) * design.r
        return CharacteristicLength(arch=arch.name, mode=mode, L=L, kappa_min=float(kappa_K_bar(design, 0.0, 0.0, t, mode, L)),
                                    isotropic=True, definition="isotropic", pose=(0.0, 0.0, _wrap(t)),
                                    L_range=(lo, L), n_isotropic=n, n_theta=n_theta, n_xy=n_xy)
    xs = _grid(design, n_xy)
    found = _roots_at(design, mode, thetas, xs)
    if found:
        best = _refine_max(design, mode, max(found), 2.0 * math.pi / n_theta)
        L, x, y, t = best
        kap = float(kappa_K_bar(design, x, y, t, mode, L))
        Ls = [f[0] for f in found] + [L]
        return CharacteristicLength(arch=arch.name, mode=mode, L=float(L), kappa_min=kap, isotropic=True,
                                    definition="isotropic", pose=(float(x), float(y), _wrap(t)),
                                    L_range=(float(min(Ls)), float(max(Ls))), n_isotropic=len(found),
                                    n_theta=n_theta, n_xy=n_xy)
    bounds = (L_BOUNDS[0] * math.sqrt(2.0) * design.r, L_BOUNDS[1] * math.sqrt(2.0) * design.r)
    mk = _min_kappa(design, mode, xs, thetas, bounds)
    if mk is None:
        raise NoCharacteristicLength(f"mode {mode} of this {arch.name} design reaches no pose away from its singularities "
                         "on the search grid: it has no characteristic length")
    kap, x, y, t, L = mk
    return CharacteristicLength(arch=arch.name, mode=mode, L=float(L), kappa_min=float(kap), isotropic=False,
                                definition="min-kappa", pose=(float(x), float(y), _wrap(t)), L_range=None,
                                n_isotropic=0, n_theta=n_theta, n_xy=n_xy,
                                at_bound=bool(min(L / bounds[0], bounds[1] / L) < 1.0 + 1e-6))


@functools.lru_cache(maxsize=512)
def _design_length(cls, params: tuple) -> CharacteristicLength:
    return find_characteristic_length(cls(**dict(params)), REFERENCE_MODE)


def design_length(design) -> CharacteristicLength:
    """The characteristic length of ``design`` in :data:`REFERENCE_MODE`: the L of a design made
    without one, wherever prr3 normalises A (the command line, the atlas, notebooks 08, 09).

    For every design where the bound sqrt(2) r is attained at P = O (the three default designs,
    and 145 of the 147 designs of a 7 x 7 sweep of each architecture) this is sqrt(2) r, found
    in milliseconds; otherwise the grid search of :func:`find_characteristic_length` (seconds),
    remembered for the design.  The design's own ``L`` is not used.
    """
    arch = architecture_of(design)
    params = tuple((n, float(getattr(design, n))) for n in arch.design.parameter_names())
    return _design_length(arch.design, params)


def with_design_length(design):
    """``design`` with ``L`` its characteristic length in :data:`REFERENCE_MODE` (:func:`design_length`).

    A design whose reference mode reaches no pose (an empty workspace: every index is then
    undefined), or whose length would lie outside the lengths a design accepts (a min-kappa L
    beyond ``checks.LENGTH_MAX`` for a platform of tens of metres), keeps the bound sqrt(2) r.
    """
    bound = design.replace()  # L derived from r: sqrt(2) r, unchecked like any derived length
    try:
        L = design_length(design).L
    except NoCharacteristicLength:
        return bound
    if L == bound.L:
        return bound
    try:
        return design.replace(L=L)
    except ValueError:
        return bound
