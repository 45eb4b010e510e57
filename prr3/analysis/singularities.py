"""Serial and parallel singularities (sections 2.2, 2.3).

* Serial: some m_i = 0 (eq. 4b): leg i is perpendicular to its slider; these
  bound the Cartesian workspace and separate the working modes.
* Parallel: det A = 0 (eq. 4a): the three leg axes B_i C_i meet in one point,
  possibly at infinity (all three parallel).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import contourpy
import numpy as np

from ..arch.design import PHI, Design
from ..motion.jacobians import jacobians
from ..motion.kinematics import check_finite, check_mode, inverse_kinematics

__all__ = [
    "is_serial_singular", "is_parallel_singular", "leg_axes_meeting_point",
    "orientation_margin", "workspace_margin", "Curves", "workspace_boundary",
    "constant_orientation_boundary", "parallel_singularity_curves",
    "parallel_singularity_on_line", "first_restricted_position", "arc_start_pose",
]


def is_serial_singular(design: Design, x, y, theta, mode, tol: float = 1e-9) -> np.ndarray:
    """True where some |m_i| <= tol * l (a leg perpendicular to its slider). Shape S."""
    J = jacobians(design, x, y, theta, mode)
    return J.ik.reachable & np.any(np.abs(J.ik.m) <= tol * design.l, axis=-1)


def is_parallel_singular(design: Design, x, y, theta, mode, tol: float = 1e-9) -> np.ndarray:
    """True where |det A_bar| <= tol * (product of its row norms) (Hadamard ratio). Shape S."""
    J = jacobians(design, x, y, theta, mode)
    norms = np.prod(np.linalg.norm(J.A_bar, axis=-1), axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.abs(np.linalg.det(J.A_bar)) / norms
    return J.ik.reachable & (ratio <= tol)


def leg_axes_meeting_point(design: Design, x, y, theta, mode) -> np.ndarray:
    """Least-squares meeting point of the three leg axes B_i C_i, shape S + (2,), mm.

    At a parallel singularity the axes are concurrent and this is their common
    point; it is ``inf`` when the axes are parallel (meeting at infinity).
    """
    J = jacobians(design, x, y, theta, mode)
    lv = J.ik.l_vec
    nrm = np.stack([-lv[..., 1], lv[..., 0]], axis=-1)
    nrm = nrm / np.linalg.norm(nrm, axis=-1, keepdims=True)
    rhs = np.sum(nrm * J.ik.C, axis=-1)
    M = np.einsum("...ik,...il->...kl", nrm, nrm)
    v = np.einsum("...ik,...i->...k", nrm, rhs)
    with np.errstate(invalid="ignore", divide="ignore"):
        cond = np.linalg.cond(M) if M.size else np.zeros(M.shape[:-2])
    sol = np.full(M.shape[:-1], np.inf)
    good = np.isfinite(cond) & (cond < 1e12)
    if np.any(good):
        sol[good] = np.linalg.solve(M[good], v[good][..., None])[..., 0]
    return sol


def orientation_margin(design: Design, x, y, theta) -> np.ndarray:
    """min_i (l - |h_i|) at poses, mm: >= 0 iff reachable (mode independent). Shape S."""
    x = check_finite("x", x)
    y = check_finite("y", y)
    theta = check_finite("theta", theta)
    x, y, theta = np.broadcast_arrays(x, y, theta)
    P = np.stack([x, y], axis=-1)[..., None, :]
    ang = theta[..., None] + PHI
    C = P + design.r * np.stack([np.cos(ang), np.sin(ang)], axis=-1)
    h = np.sum((C - design.A) * design.normal, axis=-1)
    return np.min(design.l - np.abs(h), axis=-1)


def workspace_margin(design: Design, x, y, n_theta: int = 1440) -> np.ndarray:
    """max over theta of :func:`orientation_margin`, mm: >= 0 iff P is in the Cartesian workspace.

    Sampled on ``n_theta`` orientations (error <= r (pi / n_theta)^2 / 2).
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


def _grid(design: Design, n: int, extent):
    if extent is None:
        w = design.R + design.r + design.l
        extent = (-w, w, -w, w)
    x = np.linspace(extent[0], extent[1], int(n))
    y = np.linspace(extent[2], extent[3], int(n))
    return x, y


def _contour(x, y, z, level=0.0) -> Curves:
    gen = contourpy.contour_generator(x, y, z, line_type="Separate")
    return Curves([np.asarray(c) for c in gen.lines(level)])


def workspace_boundary(design: Design, n: int = 401, extent=None, n_theta: int = 1440) -> Curves:
    """Boundary of the Cartesian workspace (positions reachable with some theta).

    It is made of serial singularities (section 2.3): at the boundary the only
    reachable orientation puts a leg perpendicular to its slider.
    """
    x, y = _grid(design, n, extent)
    X, Y = np.meshgrid(x, y)
    return _contour(x, y, workspace_margin(design, X, Y, n_theta))


def constant_orientation_boundary(design: Design, theta: float, n: int = 401, extent=None) -> Curves:
    """Boundary of the workspace at fixed theta: the serial-singularity lines |h_i| = l."""
    x, y = _grid(design, n, extent)
    X, Y = np.meshgrid(x, y)
    return _contour(x, y, orientation_margin(design, X, Y, theta))


def parallel_singularity_curves(design: Design, theta: float, mode: int, n: int = 401,
                                extent=None) -> Curves:
    """Curves det A = 0 in the (x, y) plane at orientation theta (rad) in working mode ``mode``.

    Only the reachable part of the plane is searched (det A is undefined elsewhere).
    """
    check_mode(mode)
    x, y = _grid(design, n, extent)
    X, Y = np.meshgrid(x, y)
    J = jacobians(design, X, Y, float(theta), int(mode))
    z = np.ma.masked_invalid(J.det_A)
    return _contour(x, y, z)


def parallel_singularity_on_line(design: Design, theta: float, mode: int, x: float = 0.0, n: int = 1201):
    """The lowest y (mm) on the vertical line x = ``x`` where det A changes sign at orientation
    ``theta`` in ``mode`` and the three leg axes meet at a finite point; None if there is none.

    The line is sampled on ``n`` points over |y| <= R + r + l; each sign change
    brackets a root, refined by brentq.
    """
    from scipy.optimize import brentq
    check_mode(mode)
    span = design.R + design.r + design.l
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


def first_restricted_position(design: Design, direction: float, fractions=None):
    """Walking out from O along the ray of angle ``direction`` (rad), the first position where
    the reachable orientations are not the whole circle.

    ``fractions`` are the steps, in units of R + r + l (default 0.2 to 1.5 in 27 steps, then,
    if none of those is reachable with a partial arc, as with short legs whose workspace lies
    inside 0.2 (R + r + l), 0 to 1.5 in 301 steps).
    Returns ``(x, y, arcs)`` (mm, mm, the arcs of :func:`prr3.reachable_theta_arcs`).
    """
    from .orientation import reachable_theta_arcs
    span = design.R + design.r + design.l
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


def arc_start_pose(design: Design, x: float, y: float, theta0: float, mode: int) -> float:
    """``theta0`` (an arc end, rad) nudged inside its arc by the least of 0, 1e-13 ... 1e-10 rad
    that makes the pose reachable (round-off can put the computed end just outside)."""
    for nudge in (0.0, 1e-13, 1e-12, 1e-11, 1e-10):
        if bool(inverse_kinematics(design, x, y, theta0 + nudge, mode).reachable):
            return float(theta0 + nudge)
    raise ValueError(f"no reachable orientation within 1e-10 rad above theta0 = {theta0}")
