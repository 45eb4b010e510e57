"""Trajectories: which working mode suits a prescribed path best.

A path is a sequence of poses (x, y, theta), shape (n, 3), n >= 2, followed in
one working mode at a time (the inverse kinematics of that mode gives the
joints at every sample).  For each working mode the study reports

* ``feasible``: every sample is reachable;
* ``serial``: the path meets a serial singularity: some m_i = 0 at a sample,
  judged as (1/kappa(B))^2 = (min|m_i| / max|m_i|)^2 <= SINGULAR_TOL (m_i is a
  square root, sqrt(l^2 - h_i^2) for the 3-PRR, so a sample within 1e-9 of
  the singularity has 1/kappa(B) ~ 3e-5, and the square is what is
  proportional to the distance), or some m_i changes sign between two
  consecutive samples;
* ``parallel``: the path meets or crosses a parallel singularity: det A
  vanishes at a sample (1/kappa(A_bar) <= SINGULAR_TOL) or changes sign between
  two consecutive samples;
* the minimum and the mean over the samples of 1/kappa(A_bar) and 1/kappa(K_bar)
  (None when the path is not feasible in that mode);

and the best mode: feasible, no singularity, the largest minimum of
1/kappa(K_bar) (ties: the lowest mode number); None if no mode qualifies.

The path is what its samples say: a singularity met and left between two
samples without a sign change (a touch) is not seen, so sample densely.  For
the 3-PRR, m_i keeps its sign within a working mode wherever the leg is
reachable (m_i = sigma_i sqrt(l^2 - h_i^2)), so ``serial`` is in practice the
touch m_i = 0 at a sample; the sign test is kept for architectures whose
inverse kinematics lets m_i change sign.  Only the public API
(:func:`prr3.jacobians`, :func:`prr3.inverse_conditions`) is used, with the
design as first argument.
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .jacobians import inverse_conditions, jacobians
from ..arch import architecture_of
from .csvrows import read_columns

__all__ = ["PathStudy", "path_study", "path_report", "read_path_csv", "SINGULAR_TOL", "CHUNK"]

#: Singular: (1/kappa(B))^2 <= SINGULAR_TOL (some m_i = 0), 1/kappa(A_bar) <= SINGULAR_TOL (det A = 0).
SINGULAR_TOL = 1e-9
#: Samples of a path studied at once by :func:`path_report` (about 12 kB each, all modes).
CHUNK = 10_000


def _check_poses(poses) -> np.ndarray:
    try:
        a = np.asarray(poses, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"poses must be an array of shape (n, 3) of (x mm, y mm, theta rad), got {poses!r}") from None
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"poses must have shape (n, 3) (x mm, y mm, theta rad), got shape {a.shape}")
    if a.shape[0] < 2:
        raise ValueError(f"poses must hold at least 2 poses (a path), got {a.shape[0]}")
    if not np.all(np.isfinite(a)):
        raise ValueError("poses must be finite (no NaN or inf)")
    return a


@dataclass(frozen=True)
class PathStudy:
    """A path evaluated in working modes (``M`` modes, ``n`` samples).

    Attributes
    ----------
    arch : str
    poses : ndarray, shape (n, 3)              (x mm, y mm, theta rad).
    modes : tuple of int, length M
    reachable : ndarray of bool, shape (M, n)
    A_bar, K_bar : ndarray, shape (M, n)       1/kappa along the path (NaN where unreachable).
    det_A : ndarray, shape (M, n)              mm^4 (NaN where unreachable).
    feasible, serial, parallel : ndarray of bool, shape (M,)
        ``serial`` / ``parallel`` are judged on the reachable samples (and on pairs of
        consecutive reachable samples), also for infeasible modes.
    min_A_bar, mean_A_bar, min_K_bar, mean_K_bar : ndarray, shape (M,)
        Over the samples; NaN where the mode is not feasible.
    best : int or None
        Feasible, no singularity, largest ``min_K_bar`` (lowest mode number on ties).
    """

    arch: str
    poses: np.ndarray
    modes: tuple
    reachable: np.ndarray
    A_bar: np.ndarray
    K_bar: np.ndarray
    det_A: np.ndarray
    feasible: np.ndarray
    serial: np.ndarray
    parallel: np.ndarray
    min_A_bar: np.ndarray
    mean_A_bar: np.ndarray
    min_K_bar: np.ndarray
    mean_K_bar: np.ndarray
    best: int | None

    def as_dict(self) -> dict:
        """The JSON shape of ``python -m prr3 path --json`` (None for undefined values)."""
        def num(v):
            v = float(v)
            return v if math.isfinite(v) else None
        modes = {}
        for j, m in enumerate(self.modes):
            modes[str(m)] = {
                "feasible": bool(self.feasible[j]),
                "serial": bool(self.serial[j]),
                "parallel": bool(self.parallel[j]),
                "reachable": int(self.reachable[j].sum()),
                "min": {"A_bar": num(self.min_A_bar[j]), "K_bar": num(self.min_K_bar[j])},
                "mean": {"A_bar": num(self.mean_A_bar[j]), "K_bar": num(self.mean_K_bar[j])},
            }
        return {"arch": self.arch, "n_poses": int(self.poses.shape[0]), "modes": modes,
                "best": None if self.best is None else int(self.best)}


def _best(md, ok, min_K):
    """Feasible without a singularity (``ok``), the largest min 1/kappa(K_bar), ties: the lowest mode."""
    if not ok.any():
        return None
    score = np.where(ok, min_K, -np.inf)
    return int(md[ok & (score == score.max())].min())


def path_study(design, poses, modes=None) -> PathStudy:
    """Evaluate a path of poses in working modes.

    Parameters
    ----------
    design : Design, RPRDesign or RRRDesign
    poses : array_like, shape (n, 3), n >= 2
        The path's samples (x mm, y mm, theta rad), in order.
    modes : sequence of int, optional
        Working modes to study (default: all of the architecture's), without repeats.

    Returns
    -------
    PathStudy

    Raises
    ------
    ValueError
        Bad poses (shape, fewer than two, not finite) or modes (not the architecture's, repeated).
    """
    arch = architecture_of(design)
    P = _check_poses(poses)
    if modes is None:
        modes = arch.modes
    md = arch.check_mode(np.atleast_1d(np.asarray(modes)))
    if md.ndim != 1 or len(set(md.tolist())) != md.size:
        raise ValueError(f"modes must be distinct working modes of the {arch.name}, got {modes!r}")
    x, y, th = (P[None, :, k] for k in range(3))
    mm = md[:, None]
    J = jacobians(design, x, y, th, mm)
    c = inverse_conditions(design, x, y, th, mm)
    reach = np.asarray(c.reachable, dtype=bool)
    feasible = reach.all(axis=1)
    pair = reach[:, :-1] & reach[:, 1:]
    m = J.ik.m
    sign_m = np.sign(m)
    with np.errstate(invalid="ignore"):
        touch_s = reach & (np.asarray(c.B) ** 2 <= SINGULAR_TOL)
        flip_s = pair & np.any(sign_m[:, :-1] * sign_m[:, 1:] < 0, axis=-1)
        det = np.asarray(c.det_A)
        touch_p = reach & (np.asarray(c.A_bar) <= SINGULAR_TOL)
        flip_p = pair & (np.sign(det[:, :-1]) * np.sign(det[:, 1:]) < 0)
    serial = touch_s.any(axis=1) | flip_s.any(axis=1)
    parallel = touch_p.any(axis=1) | flip_p.any(axis=1)
    A = np.where(reach, c.A_bar, np.nan)
    K = np.where(reach, c.K_bar, np.nan)
    nan = np.full(md.size, np.nan)
    # statistics only where the whole path is reachable (then Z has no NaN)
    stat = lambda f, Z: np.where(feasible, f(np.where(reach, Z, 0.0), axis=1), nan)  # noqa: E731
    min_A, mean_A = stat(np.min, A), stat(np.mean, A)
    min_K, mean_K = stat(np.min, K), stat(np.mean, K)
    best = _best(md, feasible & ~serial & ~parallel, min_K)
    return PathStudy(arch=arch.name, poses=P, modes=tuple(int(v) for v in md), reachable=reach,
                     A_bar=A, K_bar=K, det_A=np.where(reach, det, np.nan), feasible=feasible,
                     serial=serial, parallel=parallel, min_A_bar=min_A, mean_A_bar=mean_A,
                     min_K_bar=min_K, mean_K_bar=mean_K, best=best)


def path_report(design, poses, modes=None, chunk: int | None = None) -> dict:
    """JSON-ready path study (see :func:`path_study`, :meth:`PathStudy.as_dict`), in bounded memory.

    ``{"arch": ..., "n_poses": n, "modes": {"1": {"feasible": ..., "serial": ..., "parallel": ...,
    "reachable": samples, "min": {"A_bar": ..., "K_bar": ...}, "mean": {...}}, ...}, "best": M or None}``

    A path longer than ``chunk`` samples (default :data:`CHUNK`) is studied in pieces of that
    many samples that overlap by one, so that a sign change between two pieces is seen, and
    the pieces' results are combined: the same answer as one study (means to round-off), with
    the memory of one piece (about 12 kB a sample) instead of the whole path's.
    """
    chunk = CHUNK if chunk is None else int(chunk)
    if chunk < 1:
        raise ValueError(f"chunk must be a positive number of samples, got {chunk!r}")
    P = _check_poses(poses)
    n = P.shape[0]
    if n <= chunk + 1:
        return path_study(design, P, modes).as_dict()
    feasible = serial = parallel = None
    reachable = sum_A = sum_K = min_A = min_K = None
    for start in range(0, n - 1, chunk):
        st = path_study(design, P[start:start + chunk + 1], modes)
        own = slice(0 if start == 0 else 1, None)  # the overlapping sample belongs to the piece before
        r = st.reachable[:, own]
        piece = (st.feasible, st.serial, st.parallel, r.sum(axis=1),
                 np.where(r, st.A_bar[:, own], 0.0).sum(axis=1), np.where(r, st.K_bar[:, own], 0.0).sum(axis=1),
                 np.nanmin(np.where(st.reachable, st.A_bar, np.nan), axis=1, initial=np.inf),
                 np.nanmin(np.where(st.reachable, st.K_bar, np.nan), axis=1, initial=np.inf))
        if feasible is None:
            feasible, serial, parallel, reachable, sum_A, sum_K, min_A, min_K = piece
        else:
            feasible, serial, parallel = feasible & piece[0], serial | piece[1], parallel | piece[2]
            reachable, sum_A, sum_K = reachable + piece[3], sum_A + piece[4], sum_K + piece[5]
            min_A, min_K = np.minimum(min_A, piece[6]), np.minimum(min_K, piece[7])
    md = np.asarray(st.modes)
    nan = np.full(md.size, np.nan)
    min_A, min_K = np.where(feasible, min_A, nan), np.where(feasible, min_K, nan)
    mean_A, mean_K = np.where(feasible, sum_A / n, nan), np.where(feasible, sum_K / n, nan)
    best = _best(md, feasible & ~serial & ~parallel, min_K)

    def num(v):
        v = float(v)
        return v if math.isfinite(v) else None
    out = {}
    for j, m in enumerate(st.modes):
        out[str(m)] = {"feasible": bool(feasible[j]), "serial": bool(serial[j]), "parallel": bool(parallel[j]),
                       "reachable": int(reachable[j]),
                       "min": {"A_bar": num(min_A[j]), "K_bar": num(min_K[j])},
                       "mean": {"A_bar": num(mean_A[j]), "K_bar": num(mean_K[j])}}
    return {"arch": st.arch, "n_poses": int(n), "modes": out, "best": best}


def read_path_csv(path) -> np.ndarray:
    """Read a path from a CSV file with a header naming the columns ``x``, ``y``, ``theta``.

    Columns may come in any order; other columns are ignored; blank lines are
    skipped.  x, y in mm, theta in rad.

    Returns
    -------
    ndarray, shape (n, 3), n >= 2

    Raises
    ------
    ValueError
        Naming the file and the line: a missing header or column, a row with too
        few values, text or a non-finite value where a number is expected, or
        fewer than two rows.
    """
    path = Path(path)
    name = str(path)
    try:
        with open(path, encoding="utf-8-sig", newline="") as f:
            return read_columns(name, csv.reader(f), ("x", "y", "theta"), min_rows=2, expected="x,y,theta",
                                what="poses",
                                too_few="a path needs at least 2 rows of x,y,theta")
    except OSError as e:
        raise ValueError(f"{name}: cannot read the path file ({e.strerror or e})") from None
    except UnicodeDecodeError:
        raise ValueError(f"{name}: not a UTF-8 text file") from None
