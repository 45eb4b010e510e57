"""How far a pose is from the serial and the parallel singularities.

Section 3.4 of the paper says which isotropic configuration lies "furthest away"
from each kind of singularity without saying how distance is measured.  Two
measures are computed here, both within one working mode:

* in orientation, at fixed P: the smallest |delta theta| (rad) to a pose with
  det A = 0 (parallel) or with some m_i = 0 (serial, an end of the reachable
  theta arc, see :func:`prr3.reachable_theta_arcs`);
* in position, at fixed theta: the smallest distance (mm) from P to a pose with
  det A = 0 or with some m_i = 0.

At fixed theta the serial singularities are the lines |h_i| = l, where h_i is the
distance of C_i to the i-th slider's line; h_i is affine in P with a unit
gradient, so the position distance to them is exactly min_i (l - |h_i|)
(:func:`prr3.orientation_margin`).  Any architecture: the serial singularities are the
ends of the legs' ranges where B is singular, and :func:`prr3.orientation_margin` is P's
distance to them at fixed theta (3-RRR: the circles |C_i - A_i| = l1 + l2, |l1 - l2|, a
leg's links aligned).  The 3-RPR has none (its arc ends are joint limits, m_i = rho_i > 0):
its serial distances are inf.  The parallel ones are found along rays from P
(``n_dir`` directions), each stopped where the pose leaves the workspace at that
orientation, with the first sign change of det A refined by ``brentq``.  A
tangency of det A to zero without a sign change is not detected.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from ..arch.design import Design
from ..motion.jacobians import jacobians
from ..motion.kinematics import check_mode
from .orientation import reachable_theta_arcs
from .singularities import orientation_margin, serial_scale

__all__ = ["SingularityClearance", "singularity_clearance", "theta_clearance", "position_clearance"]


@dataclass(frozen=True)
class SingularityClearance:
    """Distances of one pose to the singularities of its working mode.

    Attributes
    ----------
    theta_parallel, theta_serial : float
        Smallest |delta theta| at fixed P to det A = 0 / to some m_i = 0, rad
        (inf if there is none on the pose's reachable arc).
    position_parallel, position_serial : float
        Smallest distance from P at fixed theta to det A = 0 / to some m_i = 0, mm.
    min_abs_m : float   min_i |m_i|, mm (0 at a serial singularity, l at most; 3-RRR: mm^2, l1 l2 at most).
    """

    theta_parallel: float
    theta_serial: float
    position_parallel: float
    position_serial: float
    min_abs_m: float


def _det(design, x, y, t, mode):
    return float(jacobians(design, x, y, t, mode).det_A)


def theta_clearance(design: Design, x: float, y: float, theta: float, mode: int,
                    n_samples: int = 4096) -> tuple:
    """(parallel, serial) distance in orientation at fixed P, rad.

    The reachable arc holding ``theta`` is sampled on ``n_samples`` points; the
    sign changes of det A nearest ``theta`` on either side are refined by brentq.  The serial
    distance is that to the nearer arc end (inf for the 3-RPR, whose arc ends are joint limits).
    """
    check_mode(mode, design)
    arcs = reachable_theta_arcs(design, x, y)
    t = float(theta)
    arc = None
    for a, b in arcs:
        s = a + math.remainder(t - a, 2 * math.pi) % (2 * math.pi)   # t, unwrapped to start at a
        if a - 1e-12 <= s <= b + 1e-12:
            arc, t = (a, b), s
            break
    if arc is None:
        raise ValueError(f"pose (x={x}, y={y}, theta={theta}) is not reachable")
    a, b = arc
    full = b - a >= 2 * math.pi - 1e-9
    serial = math.inf if full or serial_scale(design) is None else min(t - a, b - t)
    if full:   # the arc is the whole circle: search half a turn each way
        a, b = t - math.pi, t + math.pi
    eps = 1e-9 * max(1.0, b - a)
    ths = np.linspace(a + eps, b - eps, int(n_samples))
    d = jacobians(design, x, y, ths, mode).det_A
    best = math.inf
    ch = np.flatnonzero(np.isfinite(d[:-1]) & np.isfinite(d[1:]) & (np.sign(d[:-1]) * np.sign(d[1:]) < 0))
    for i in ch:
        root = brentq(lambda s: _det(design, x, y, s, mode), ths[i], ths[i + 1], xtol=1e-14)
        best = min(best, abs(root - t))
    return best, serial


def position_clearance(design: Design, x: float, y: float, theta: float, mode: int,
                       n_dir: int = 180, n_samples: int = 400) -> tuple:
    """(parallel, serial) distance in position at fixed theta, mm.

    The serial one is the closed form min_i (l - |h_i|) (any architecture:
    :func:`prr3.orientation_margin`; inf for the 3-RPR); the parallel one the
    nearest root of det A along ``n_dir`` rays from P, each sampled on
    ``n_samples`` points up to the workspace edge at this orientation.
    """
    check_mode(mode, design)
    serial = float(orientation_margin(design, x, y, theta))
    if serial < 0:
        raise ValueError(f"pose (x={x}, y={y}, theta={theta}) is not reachable")
    if serial_scale(design) is None:   # no m_i vanishes: the range ends are joint limits
        serial = math.inf
    # the workspace lies within the architecture's extent of O (3-PRR: R + r + l)
    span = design.architecture.extent(design) + math.hypot(x, y)
    phi = 2 * math.pi * np.arange(int(n_dir)) / int(n_dir)
    s = np.linspace(0.0, span, int(n_samples))
    X = x + s[None, :] * np.cos(phi)[:, None]
    Y = y + s[None, :] * np.sin(phi)[:, None]
    d = jacobians(design, X, Y, float(theta), mode).det_A
    ok = np.isfinite(d)
    # a ray ends where it first leaves the workspace (no det A beyond: another mode's legs)
    inside = np.cumprod(ok, axis=1).astype(bool)
    change = inside[:, 1:] & (np.sign(d[:, :-1]) * np.sign(d[:, 1:]) < 0)
    has = change.any(axis=1)
    first = np.argmax(change, axis=1)
    best = math.inf
    # refine the rays in the order of their bracket: stop once no bracket can beat the best root
    for k in np.flatnonzero(has)[np.argsort(first[has], kind="stable")]:
        i = first[k]
        if s[i] >= best:
            break
        c, sn = math.cos(phi[k]), math.sin(phi[k])
        root = brentq(lambda u: _det(design, x + u * c, y + u * sn, theta, mode), s[i], s[i + 1], xtol=1e-10)
        best = min(best, root)
    return best, serial


def singularity_clearance(design: Design, x: float, y: float, theta: float, mode: int) -> SingularityClearance:
    """Both measures of :mod:`prr3.analysis.clearance` at one pose (see the module docstring)."""
    tp, ts = theta_clearance(design, x, y, theta, mode)
    pp, ps = position_clearance(design, x, y, theta, mode)
    m = jacobians(design, x, y, theta, mode).ik.m
    return SingularityClearance(theta_parallel=float(tp), theta_serial=float(ts), position_parallel=float(pp),
                                position_serial=float(ps), min_abs_m=float(np.min(np.abs(m))))
