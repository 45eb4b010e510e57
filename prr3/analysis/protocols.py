"""What Table 1 pins down: the global index under many sampling protocols.

The paper does not say how it sampled the orientation theta nor the
positions.  A *protocol* here is a theta sampling (a step and a phase:
theta_k = phase + k step, in degrees) and a square position grid (a step in mm
and an offset of the nodes, in fractions of the step).  Its global index is,
as in :mod:`prr3.analysis.table1`, the mean over the grid nodes where at least one
sample is reachable of the best sampled 1/kappa; optionally only the samples
with one sign of det A count (the aspect of the isotropic pose, see
:mod:`prr3.analysis.aspects`).

:func:`scan_protocols` evaluates every node once on a fine base sampling of
theta (``resolution`` degrees) and forms each protocol's samples as a subset
of it, so that scanning every step and phase costs one evaluation per node
and base sample (:func:`prr3.inverse_conditions`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .aspects import aspect_sign
from .boundary import margin_scale
from ..arch.design import Design
from ..motion.jacobians import inverse_conditions
from .orientation import MATRICES, best_over_theta
from .singularities import orientation_margin
from .table1 import PAPER_TABLE1, table1_modes

__all__ = ["Protocol", "ProtocolResult", "ProtocolScan", "offset_grid", "scan_protocols", "sampled_conditions",
           "PAPER_ROUNDING"]

#: Half a unit of the paper's last printed digit: an entry "fits" if within this.
PAPER_ROUNDING = 0.0005


@dataclass(frozen=True)
class Protocol:
    """theta_step, theta_phase (deg); grid_step (mm); grid_offset (fraction of grid_step, same in x and y);
    aspect (True: only samples with det A of the isotropic pose's sign)."""

    theta_step: float
    theta_phase: float
    grid_step: float
    grid_offset: float
    aspect: bool = False


@dataclass(frozen=True)
class ProtocolResult:
    """A protocol's index: ``index[mode][matrix]`` (mean best 1/kappa), ``n_positions``
    (nodes averaged over, per mode) and ``sqrt_B`` (the mean of sqrt(1/kappa(B)) per mode:
    the paper's printed formula kappa(B) = sqrt(beta_max / beta_min))."""

    protocol: Protocol
    index: dict
    n_positions: dict
    sqrt_B: dict

    def max_gap(self, paper=PAPER_TABLE1) -> float:
        """Largest |index - paper| over the paper's entries."""
        return max(abs(self.index[m][n] - v) for m, row in paper.items() for n, v in row.items())

    def fits(self, paper=PAPER_TABLE1, tol: float = PAPER_ROUNDING) -> bool:
        """Every entry within ``tol`` of the paper (default: the paper's rounding)."""
        return self.max_gap(paper) <= tol


@dataclass(frozen=True)
class ProtocolScan:
    """Results of :func:`scan_protocols`, one per protocol, in scan order."""

    results: tuple

    def fitting(self, tol: float = PAPER_ROUNDING, reference=PAPER_TABLE1) -> tuple:
        """The results that fit every entry of ``reference`` (default: the paper's) within ``tol``."""
        return tuple(r for r in self.results if r.fits(reference, tol=tol))

    def best(self, k: int = 5, reference=PAPER_TABLE1) -> tuple:
        """The ``k`` results with the smallest largest gap to ``reference`` (default: the paper's
        Table 1; e.g. the exact index ``{mode: {matrix: value}}`` for another design)."""
        return tuple(sorted(self.results, key=lambda r: r.max_gap(reference))[:k])


def offset_grid(design: Design, step: float, offset: float = 0.0):
    """Nodes (x, y) = ((i + offset) step, (j + offset) step) covering the workspace, mm; two (n, n) arrays.

    The nodes cover the square of half width ``design.architecture.extent(design)`` (3-PRR:
    R + r + l) and one step beyond, any architecture."""
    step = float(step)
    if not math.isfinite(step) or step <= 0:
        raise ValueError(f"grid step must be a positive number of mm, got {step!r}")
    if not 0.0 <= float(offset) < 1.0:
        raise ValueError(f"grid offset must be a fraction of the step in [0, 1), got {offset!r}")
    w = design.architecture.extent(design)
    k = int(math.ceil(w / step)) + 1
    g = step * (np.arange(-k, k + 1) + float(offset))
    return np.meshgrid(g, g)


#: a sample less than _SNAP * l outside its arc (in min_i(l - |h_i|)) is taken at the arc end: the
#: same tolerance as the compiled optimiser's clamp (1e-9 on (l^2 - h^2) / l^2); other architectures:
#: _SNAP times their longest leg reach (:func:`_snap_length`)
_SNAP = 5e-10


def _snap_length(design) -> float:
    """The length (mm) the snap tolerance is relative to: l for the 3-PRR (its margin is a
    distance), else the square root of the squared-distance margin's scale (3-RPR: rho_max,
    3-RRR: l1 + l2)."""
    s = margin_scale(design)
    return s if design.architecture.arc_kind == "distance" else float(np.sqrt(s))


def sampled_conditions(design: Design, xs, ys, theta, mode, snap: bool = False):
    """1/kappa of (A_bar, B, K_bar) and the sign of det A at nodes x (N,) times samples theta (M,).

    On a symmetric grid with theta on round multiples, some samples fall exactly on
    an arc end (3-PRR: a leg exactly perpendicular to its slider, min_i(l - |h_i|) = 0), where
    reachability is decided by round-off.  With ``snap=True`` such a sample (within
    5e-10 l outside; other architectures: 5e-10 of the longest leg reach) is evaluated just
    inside its arc (the limit from inside, B = 0 there for the 3-PRR); by default it counts
    as :func:`prr3.inverse_conditions` decides.

    Returns
    -------
    (values, sign) : ndarray (N, M, 3) with NaN where unreachable, ndarray (N, M)
    """
    xs = np.asarray(xs, dtype=float)[:, None]
    ys = np.asarray(ys, dtype=float)[:, None]
    th = np.broadcast_to(np.asarray(theta, dtype=float)[None, :], (xs.shape[0], np.size(theta)))
    c = inverse_conditions(design, xs, ys, th, mode)
    vals = np.stack([c.A_bar, c.B, c.K_bar], axis=-1)
    sign = np.sign(c.det_A)
    near = ~c.reachable & (orientation_margin(design, xs, ys, th) >= -_SNAP * _snap_length(design)) if snap else None
    if snap and near.any():
        i, j = np.nonzero(near)
        for eps in (1e-9, -1e-9):
            cc = inverse_conditions(design, xs[i, 0], ys[i, 0], th[i, j] + eps, mode)
            ok = cc.reachable & ~np.isfinite(vals[i, j, 1])
            vals[i[ok], j[ok]] = np.stack([cc.A_bar, cc.B, cc.K_bar], axis=-1)[ok]
            sign[i[ok], j[ok]] = np.sign(cc.det_A)[ok]
    return vals, sign


def _check_steps(theta_steps, resolution):
    out = []
    for s in theta_steps:
        n = 360.0 / s
        q = s / resolution
        if abs(n - round(n)) > 1e-9 or abs(q - round(q)) > 1e-9:
            raise ValueError(f"theta step {s} deg must divide 360 and be a multiple of the resolution "
                             f"{resolution} deg")
        out.append(float(s))
    return out


def scan_protocols(design: Design, theta_steps=(10, 12, 15, 18, 20, 24, 30), grid_steps=(10.0, 20.0),
                   grid_offsets=(0.0, 0.5), resolution: float = 1.0, phases=None, modes=None,
                   aspect: bool = False, snap: bool = False) -> ProtocolScan:
    """The global index under every combination of theta step, theta phase, grid step and offset.

    Parameters
    ----------
    design : Design
    theta_steps : sequence of float   theta steps, deg (each divides 360 and is a multiple of ``resolution``).
    grid_steps : sequence of float    position grid steps, mm.
    grid_offsets : sequence of float  node offsets in fractions of the grid step, in [0, 1).
    resolution : float                base theta sampling, deg (every phase is a multiple of it).
    phases : sequence of float, optional
        Phases to scan, deg (default: every multiple of ``resolution`` below each step).
    modes : sequence of int, optional   default: the modes of Table 1 the architecture has
                                        (:func:`prr3.analysis.table1.table1_modes`: 1 and 2; 3-RPR: 1).
    aspect : bool   also (not instead) compute each protocol restricted to the aspect of the isotropic pose.
    snap : bool     count samples exactly at an arc end as reachable (:func:`sampled_conditions`).

    Returns
    -------
    ProtocolScan
    """
    resolution = float(resolution)
    if not 0 < resolution <= 30 or abs(360.0 / resolution - round(360.0 / resolution)) > 1e-9:
        raise ValueError(f"resolution must divide 360 deg, got {resolution!r}")
    steps = _check_steps(theta_steps, resolution)
    modes = table1_modes(design) if modes is None else tuple(int(m) for m in modes)
    nb = int(round(360.0 / resolution))
    base = np.radians(resolution * np.arange(nb))
    signs = {m: aspect_sign(design, m) for m in modes} if aspect else {}
    results = []
    for h in grid_steps:
        for off in grid_offsets:
            X, Y = offset_grid(design, h, off)
            reach = best_over_theta(design, X, Y, modes=1, n_theta=8, method="exact").reachable
            xs, ys = X[reach], Y[reach]
            vals, sgn = {}, {}
            for m in modes:
                vals[m], sgn[m] = sampled_conditions(design, xs, ys, base, m, snap=snap)   # (N, nb, 3), (N, nb)
            for s in steps:
                q = int(round(s / resolution))
                ph_list = [p for p in (phases if phases is not None else resolution * np.arange(q))
                           if 0 <= p < s]
                for ph in ph_list:
                    idx = (int(round(ph / resolution)) + q * np.arange(nb // q)) % nb
                    for restricted in ((False, True) if aspect else (False,)):
                        index, npos, sqb = {}, {}, {}
                        for m in modes:
                            v = vals[m][:, idx, :]
                            if restricted:
                                v = np.where((sgn[m][:, idx] == signs[m])[..., None], v, np.nan)
                            ok = np.isfinite(v[..., 1]).any(axis=1)
                            with np.errstate(invalid="ignore"):
                                best = np.nanmax(np.where(ok[:, None, None], v, 0.0), axis=1)[ok]
                            index[m] = {n: float(best[:, k].mean()) for k, n in enumerate(MATRICES)}
                            npos[m] = int(ok.sum())
                            sqb[m] = float(np.sqrt(best[:, 1]).mean())
                        results.append(ProtocolResult(Protocol(s, float(ph), float(h), float(off), restricted),
                                                      index, npos, sqb))
    return ProtocolScan(tuple(results))
