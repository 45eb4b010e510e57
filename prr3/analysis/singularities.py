"""Serial and parallel singularities (sections 2.2, 2.3), for every architecture.

* Serial: some m_i = 0 (eq. 4b).  3-PRR: leg i is perpendicular to its slider; 3-RRR:
  its two links are aligned.  These are the ends of the reachable theta arcs: they bound
  the Cartesian workspace and separate the working modes.  The 3-RPR has none inside its
  joint limits (m_i = rho_i >= rho_min > 0): its arcs end at joint limits.
* Parallel: det A = 0 (eq. 4a): the three leg axes (the lines through C_i along w_i,
  3-PRR and 3-RRR: B_i C_i, 3-RPR: A_i C_i) meet in one point, possibly at infinity.

The reachability margins read each architecture's arc coefficients (its ``arc``
function, compiled in :mod:`prr3.engine.legarcs`): leg i reaches iff
``lo_i <= v_i <= hi_i``, v_i = h_i (3-PRR, mm) or |C_i - A_i|^2 (3-RPR, 3-RRR, mm^2).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import contourpy
import numpy as np

from ..arch import architecture_of, geometry_tuple
from ..arch.design import PHI
from ..engine.kernels import kernels
from ..motion.jacobians import jacobians
from ..motion.kinematics import check_finite, check_mode, inverse_kinematics

__all__ = [
    "is_serial_singular", "is_parallel_singular", "leg_axes_meeting_point", "serial_scale",
    "orientation_margin", "workspace_margin", "Curves", "workspace_boundary",
    "constant_orientation_boundary", "parallel_singularity_curves",
    "parallel_singularity_on_line", "first_restricted_position", "arc_start_pose", "leg_slacks",
    "serial_clearance", "parallel_singularity_example",
]

_BLOCK = 1 << 15  # points per call of the compiled arc table (bounds the scratch memory)


def _reach_kind(design) -> str:
    return architecture_of(design).arc_kind


def _leg_arcs(design, x, y, r) -> np.ndarray:
    """Arc coefficients (c0, amp, delta, lo, hi) of each leg taken at the points (x, y), mm:
    x, y broadcast to S + (3,) (the point of leg i in [..., i]; S + (1,): one point for all
    three legs); returns S + (3, 5)."""
    arch = architecture_of(design)
    x, y, _ = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float), np.empty(3))
    shape = x.shape[:-1]
    xs = np.ascontiguousarray(x.reshape(-1, 3))
    ys = np.ascontiguousarray(y.reshape(-1, 3))
    out = np.empty(xs.shape + (5,))
    run = kernels(arch).leg_arcs
    geo = geometry_tuple(design)
    for a in range(0, xs.shape[0], _BLOCK):
        run(geo, PHI, xs[a:a + _BLOCK], ys[a:a + _BLOCK], float(r), out[a:a + _BLOCK])
    return out.reshape(shape + (3, 5))


def _slack(kind: str, v, lo, hi):
    """Per-leg slack min(v - lo, hi - v), >= 0 iff lo <= v <= hi; for a squared distance
    (kind "squared") the slack of the distance u = sqrt(v) itself, mm, with v's exact sign:
    (v - lo) / (u + sqrt lo) = u - sqrt lo and (hi - v) / (sqrt hi + u) = sqrt hi - u."""
    if kind != "squared":
        return np.minimum(v - lo, hi - v)
    u = np.sqrt(v)
    a = u + np.sqrt(lo)
    with np.errstate(invalid="ignore", divide="ignore"):
        inner = np.where(a > 0, (v - lo) / a, v - lo)
        outer = (hi - v) / (np.sqrt(hi) + u)
    return np.minimum(inner, outer)


def serial_scale(design):
    """The length scale of |m_i| that :func:`is_serial_singular` compares with.

    3-PRR: l, mm (m_i = (c_i - b_i)^T alpha_i, |m_i| <= l); 3-RRR: l1 l2, mm^2
    (m_i = l1 D_i sin beta_i, |m_i| <= l1 l2, reached with the links perpendicular);
    3-RPR: None (m_i = rho_i >= rho_min > 0: no serial singularity within the joint limits).

    Raises
    ------
    ValueError
        For an architecture whose scale of m_i is not known here.
    """
    f = architecture_of(design).m_scale
    if isinstance(f, str):
        raise ValueError(f"no serial-singularity scale of m_i is known for the {design.ARCH}")
    return None if f is None else float(f(design))


def is_serial_singular(design, x, y, theta, mode, tol: float = 1e-9) -> np.ndarray:
    """True where the pose is reachable and some |m_i| <= tol * :func:`serial_scale`, shape S.

    3-PRR: a leg perpendicular to its slider; 3-RRR: a leg's links aligned; 3-RPR: never
    (its arc ends are joint limits, where m_i = rho_i is rho_min or rho_max, not 0).
    Arguments are those of :func:`prr3.inverse_kinematics`; ``tol`` is relative, >= 0.
    """
    tol = float(check_finite("tol", tol))
    if tol < 0:
        raise ValueError(f"tol must be a relative tolerance >= 0, got {tol!r}")
    ik = inverse_kinematics(design, x, y, theta, mode)
    scale = serial_scale(design)
    if scale is None:
        return ik.reachable & False
    return ik.reachable & np.any(np.abs(ik.m) <= tol * scale, axis=-1)


def serial_clearance(design, x, y, theta, mode) -> np.ndarray:
    """min_i |m_i| / :func:`serial_scale`, dimensionless, shape S: 0 at a serial singularity, up to 1.

    ``inf`` for an architecture with no serial singularity inside its joint limits (3-RPR),
    NaN where the pose is not reachable.  Arguments are those of :func:`prr3.inverse_kinematics`.
    """
    ik = inverse_kinematics(design, x, y, theta, mode)
    scale = serial_scale(design)
    if scale is None:
        return np.where(ik.reachable, np.inf, np.nan)
    return np.where(ik.reachable, np.min(np.abs(ik.m), axis=-1) / scale, np.nan)


def is_parallel_singular(design, x, y, theta, mode, tol: float = 1e-9) -> np.ndarray:
    """True where the pose is reachable and |det A_bar| <= tol * (product of its row norms)
    (Hadamard ratio, dimensionless), any architecture. Shape S."""
    J = jacobians(design, x, y, theta, mode)
    norms = np.prod(np.linalg.norm(J.A_bar, axis=-1), axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.abs(np.linalg.det(J.A_bar)) / norms
    return J.ik.reachable & (ratio <= tol)


def leg_axes_meeting_point(design, x, y, theta, mode) -> np.ndarray:
    """Least-squares meeting point of the three leg axes, shape S + (2,), mm.

    Leg i's axis is the line through C_i along w_i, the first two entries of row i of A
    (3-PRR, 3-RRR: w_i = c_i - b_i, the line B_i C_i; 3-RPR: w_i = c_i - a_i, the line
    A_i C_i).  At a parallel singularity the axes are concurrent and this is their
    common point; it is ``inf`` when the axes are parallel (meeting at infinity), NaN
    where the pose is not reachable.
    """
    J = jacobians(design, x, y, theta, mode)
    lv = J.ik.w
    nrm = np.stack([-lv[..., 1], lv[..., 0]], axis=-1)
    nrm = nrm / np.linalg.norm(nrm, axis=-1, keepdims=True)
    rhs = np.sum(nrm * J.ik.C, axis=-1)
    M = np.einsum("...ik,...il->...kl", nrm, nrm)
    v = np.einsum("...ik,...i->...k", nrm, rhs)
    finite = np.all(np.isfinite(M), axis=(-2, -1))   # False where the pose is not reachable
    cond = np.full(M.shape[:-2], np.inf)
    if np.any(finite):
        with np.errstate(invalid="ignore", divide="ignore"):
            cond[finite] = np.linalg.cond(M[finite])
    sol = np.full(M.shape[:-1], np.inf)
    sol[~finite] = np.nan
    good = np.isfinite(cond) & (cond < 1e12)
    if np.any(good):
        sol[good] = np.linalg.solve(M[good], v[good][..., None])[..., 0]
    return sol


def orientation_margin(design, x, y, theta) -> np.ndarray:
    """The smallest leg slack at poses: >= 0 iff the pose is reachable (mode independent). Shape S.

    Per leg, min(v_i - lo_i, hi_i - v_i) for its reach function v_i at C_i (the arc's
    sinusoid at this theta, from the architecture's ``arc`` taken at C_i with r = 0):

    * 3-PRR: l - |h_i|, mm (h_i the signed distance of C_i to the slider's line);
    * 3-RPR, 3-RRR: the slack of the distance u_i = |C_i - A_i| within [sqrt lo_i, sqrt hi_i]
      (3-RPR: [rho_min, rho_max], 3-RRR: [|l1 - l2|, l1 + l2]), mm, computed as
      (v_i - lo_i) / (u_i + sqrt lo_i) and (hi_i - v_i) / (sqrt hi_i + u_i) so that its sign is
      exactly that of the squared-distance slack.

    At a reachable pose this is the distance (mm) from P to the boundary of the workspace
    at this orientation (each leg's slack is P's distance to a line or a circle).  An
    architecture not described in this module gets min(v - lo, hi - v) in its arc's units.
    """
    return np.asarray(np.min(leg_slacks(design, x, y, theta), axis=-1))


def leg_slacks(design, x, y, theta) -> np.ndarray:
    """Each leg's slack at poses, shape S + (3,) (leg i in [..., i]): >= 0 iff leg i reaches its C_i.

    The per-leg values whose minimum is :func:`orientation_margin` (same units: 3-PRR l - |h_i|,
    mm; 3-RPR, 3-RRR the slack of |C_i - A_i| within its range, mm).  The leg with the smallest
    slack is the one nearest the end of its range: at an arc end, the leg that ends it.
    """
    x = check_finite("x", x)
    y = check_finite("y", y)
    theta = check_finite("theta", theta)
    x, y, theta = np.broadcast_arrays(x, y, theta)
    kind = _reach_kind(design)
    xf, yf, tf = x.reshape(-1), y.reshape(-1), theta.reshape(-1)
    out = np.empty(xf.shape + (3,))
    for a in range(0, xf.size, _BLOCK):
        b = slice(a, a + _BLOCK)
        P = np.stack([xf[b], yf[b]], axis=-1)[..., None, :]
        ang = tf[b][..., None] + PHI
        C = P + design.r * np.stack([np.cos(ang), np.sin(ang)], axis=-1)   # (n, 3, 2)
        co = _leg_arcs(design, C[..., 0], C[..., 1], 0.0)
        out[b] = _slack(kind, co[..., 0], co[..., 3], co[..., 4])
    return out.reshape(x.shape + (3,))


def workspace_margin(design, x, y, n_theta: int = 1440) -> np.ndarray:
    """max over theta of :func:`orientation_margin` (mm), sampled: >= 0 (up to the sampling)
    iff P is in the Cartesian workspace. Shape S.

    Sampled on ``n_theta`` orientations: a lower bound of the true maximum (3-PRR: within
    r (pi / n_theta)^2 / 2).  The exact sign, in closed form, is that of
    :func:`prr3.analysis.boundary.exact_margin`.
    """
    x = check_finite("x", x)
    y = check_finite("y", y)
    x, y = np.broadcast_arrays(x, y)
    th = np.linspace(-np.pi, np.pi, int(n_theta), endpoint=False)
    out = np.full(x.shape, -np.inf)
    for t in np.array_split(th, max(1, len(th) // 64)):
        out = np.maximum(out, orientation_margin(design, x[..., None], y[..., None], t).max(axis=-1))
    return out


@dataclass(frozen=True)
class Curves:
    """Polylines in the (x, y) plane, mm: a list of (k, 2) arrays."""

    lines: list

    def __len__(self):
        return len(self.lines)

    def __iter__(self):
        return iter(self.lines)


def _grid(design, n: int, extent):
    if extent is None:
        w = design.architecture.extent(design)
        extent = (-w, w, -w, w)
    x = np.linspace(extent[0], extent[1], int(n))
    y = np.linspace(extent[2], extent[3], int(n))
    return x, y


def _contour(x, y, z, level=0.0) -> Curves:
    gen = contourpy.contour_generator(x, y, z, line_type="Separate")
    return Curves([np.asarray(c) for c in gen.lines(level)])


def workspace_boundary(design, n: int = 401, extent=None, n_theta: int = 1440) -> Curves:
    """Boundary of the Cartesian workspace (positions reachable with some theta): the zero
    contour of :func:`workspace_margin` on an ``n`` x ``n`` grid over ``extent`` = (xmin, xmax,
    ymin, ymax), mm (default: the square of half width ``design.architecture.extent(design)``).

    At the boundary the only reachable orientation puts a leg at the end of its range:
    a serial singularity for the 3-PRR (a leg perpendicular to its slider, section 2.3)
    and the 3-RRR (a leg's links aligned), a joint limit for the 3-RPR.
    """
    x, y = _grid(design, n, extent)
    X, Y = np.meshgrid(x, y)
    return _contour(x, y, workspace_margin(design, X, Y, n_theta))


def constant_orientation_boundary(design, theta: float, n: int = 401, extent=None) -> Curves:
    """Boundary of the workspace at fixed theta (rad): the zero contour of
    :func:`orientation_margin` (3-PRR: the serial-singularity lines |h_i| = l; 3-RPR, 3-RRR:
    circles |C_i - A_i| = a bound of the leg's range).  Grid as in :func:`workspace_boundary`."""
    x, y = _grid(design, n, extent)
    X, Y = np.meshgrid(x, y)
    return _contour(x, y, orientation_margin(design, X, Y, theta))


def parallel_singularity_curves(design, theta: float, mode: int, n: int = 401,
                                extent=None) -> Curves:
    """Curves det A = 0 in the (x, y) plane (mm) at orientation theta (rad) in working mode
    ``mode`` of the design's architecture.  Grid as in :func:`workspace_boundary`.

    Only the reachable part of the plane is searched (det A is undefined elsewhere).

    Raises
    ------
    ValueError
        If ``mode`` is not a working mode of the architecture.
    """
    check_mode(mode, design)
    x, y = _grid(design, n, extent)
    X, Y = np.meshgrid(x, y)
    J = jacobians(design, X, Y, float(theta), int(mode))
    z = np.ma.masked_invalid(J.det_A)
    return _contour(x, y, z)


def parallel_singularity_on_line(design, theta: float, mode: int, x: float = 0.0, n: int = 1201):
    """The lowest y (mm) on the vertical line x = ``x`` where det A changes sign at orientation
    ``theta`` in ``mode`` and the three leg axes meet at a finite point; None if there is none.

    The line is sampled on ``n`` points over |y| <= ``design.architecture.extent(design)``
    (3-PRR: R + r + l); each sign change brackets a root, refined by brentq.
    """
    from scipy.optimize import brentq
    check_mode(mode, design)
    span = design.architecture.extent(design)
    ys = np.linspace(-span, span, int(n))
    vals = jacobians(design, float(x), ys, float(theta), int(mode)).det_A
    ok = np.isfinite(vals[:-1]) & np.isfinite(vals[1:]) & (np.sign(vals[:-1]) * np.sign(vals[1:]) < 0)

    def f(y):
        return float(jacobians(design, float(x), y, float(theta), int(mode)).det_A)

    for i in np.nonzero(ok)[0]:
        y = brentq(f, ys[i], ys[i + 1], xtol=1e-12, rtol=1e-15)
        if np.all(np.isfinite(leg_axes_meeting_point(design, float(x), y, float(theta), int(mode)))):
            return float(y)
    return None


#: (theta rad, mode) tried in turn by :func:`parallel_singularity_example` (the modes the
#: architecture has); the first five are the 3-PRR chapter's
EXAMPLE_ORIENTATIONS = ((0.0, 2), (math.pi / 3, 2), (0.0, 1), (math.pi / 6, 2), (math.pi / 6, 1),
                        (math.pi / 4, 1), (math.pi / 2, 1), (-math.pi / 6, 1), (-math.pi / 3, 1))


def parallel_singularity_example(design, candidates=EXAMPLE_ORIENTATIONS, xs=(0.0, -0.15, 0.15, -0.3, 0.3),
                                 min_serial: float = 0.05, n: int = 1201):
    """A parallel singularity away from the serial ones, found on a vertical line.

    For each (theta, mode) of ``candidates`` (those of a mode the architecture lacks skipped) and
    each line x = f R (f in ``xs``), :func:`parallel_singularity_on_line`'s root y is kept if
    the orientation is not singular along the whole line (every sampled reachable pose with
    Hadamard ratio |det A_bar| / prod of its row norms below 1e-6, as the 3-RPR with similar
    triangles at theta = 0) and the pose's :func:`serial_clearance` is at least ``min_serial``.

    Returns
    -------
    (x, y, theta, mode) : (float mm, float mm, float rad, int), or None if no candidate gives one.
    """
    modes = design.architecture.modes
    for theta, mode in ((float(t), int(m)) for t, m in candidates if m in modes):
        for f in xs:
            x = float(f * design.R)
            y = parallel_singularity_on_line(design, theta, mode, x=x, n=n)
            if y is None or not serial_clearance(design, x, y, theta, mode) >= min_serial:
                continue
            span = design.architecture.extent(design)
            A_bar = jacobians(design, x, np.linspace(-span, span, int(n)), theta, mode).A_bar
            with np.errstate(invalid="ignore", divide="ignore"):
                ratio = np.abs(np.linalg.det(A_bar)) / np.prod(np.linalg.norm(A_bar, axis=-1), axis=-1)
            if np.nanmax(ratio) > 1e-6:
                return x, y, theta, mode
    return None


def first_restricted_position(design, direction: float, fractions=None):
    """Walking out from O along the ray of angle ``direction`` (rad), the first position where
    the reachable orientations are not the whole circle.

    ``fractions`` are the steps, in units of the architecture's extent (3-PRR: R + r + l;
    default 0.2 to 1.5 in 27 steps, then, if none of those is reachable with a partial arc,
    as with short legs whose workspace lies inside 0.2 extents, 0 to 1.5 in 301 steps).
    Returns ``(x, y, arcs)`` (mm, mm, the arcs of :func:`prr3.reachable_theta_arcs`).
    """
    from .orientation import reachable_theta_arcs
    span = design.architecture.extent(design)
    tries = ([np.linspace(0.2, 1.5, 27), np.linspace(0.0, 1.5, 301)] if fractions is None
             else [np.asarray(fractions, dtype=float)])
    u = np.array([math.cos(direction), math.sin(direction)])
    for fr in tries:
        for f in fr:
            x, y = f * span * u
            arcs = reachable_theta_arcs(design, x, y)
            if len(arcs) and not (len(arcs) == 1 and arcs[0, 1] - arcs[0, 0] >= 2 * math.pi):
                return float(x), float(y), arcs
    raise ValueError("no position along this ray restricts the orientation; give other fractions")


def arc_start_pose(design, x: float, y: float, theta0: float, mode: int) -> float:
    """``theta0`` (an arc end, rad) nudged inside its arc by the least of 0, 1e-13 ... 1e-10 rad
    that makes the pose reachable (round-off can put the computed end just outside)."""
    for nudge in (0.0, 1e-13, 1e-12, 1e-11, 1e-10):
        if bool(inverse_kinematics(design, x, y, theta0 + nudge, mode).reachable):
            return float(theta0 + nudge)
    raise ValueError(f"no reachable orientation within 1e-10 rad above theta0 = {theta0}")
