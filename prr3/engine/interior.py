"""The interior local maxima of 1/kappa over theta at many positions: a compiled scan.

Template source (see :mod:`prr3.engine.template`), compiled per architecture with the names
``arcs_at``, ``trig_table``, ``fill``, ``eval_all``, ``eval_at`` and ``refine`` bound to that
architecture's compiled kernels (:func:`prr3.engine.kernels.kernels`): the same reachable arcs,
the same samples of each arc and the same refinement of a sampled local maximum as the exact
optimiser (:mod:`prr3.engine.optimiser`), but every local maximum is refined (none is skipped
because it cannot beat the best) and only the maxima attained strictly inside a reachable arc
are kept: a refined point within ``_EDGE_TOL`` of an arc end is the end's supremum, not an
interior maximum, and a refined point whose value is exceeded (by more than round-off) ``_CHECK``
rad to either side is not a local maximum at all (a refinement that ran onto its bracket's side).

For each position, mode and matrix the ``TOP`` largest interior maxima are kept (value and
theta, decreasing) with how many there were, so that a caller can restrict them afterwards
(e.g. to one sign of det A, :mod:`prr3.analysis.definitions`).
"""
from __future__ import annotations

import math
import sys

import numpy as np
from ..jit import prange

from . import optimiser, posekernel
from .optimiser import _CLAMP, _EDGE_TOL
from .template import kernel, specialise

__all__ = ["TOP", "interior_kernels"]

#: interior maxima kept per position, mode and matrix (the largest)
TOP = 8
#: rad: a kept maximum must not be exceeded by more than _NOISE this far to either side.  A
#: refinement that ran onto its bracket's side rises there by its slope times _CHECK (1e-5 or more
#: for the slopes met); a true maximum falls, but the closed-form 1/kappa carries round-off of a few
#: 1e-8 where two singular values of A_bar nearly cross (a kink), hence the tolerance
_CHECK = 1e-4
_NOISE = 1e-7
_BLOCK = 16
_FLAGS = dict(cache=True, error_model="numpy")

_BOUND = ("arcs_at", "arc_samples", "trig_table", "fill", "eval_all", "eval_at", "refine")
_COMPILED: dict = {}


@kernel(**_FLAGS)
def keep(topv, topt, cnt, q, w, t, f):
    """Insert (t, f) among the TOP largest values of (q, w), in decreasing order; count it."""
    cnt[q, w] += 1
    ntop = topv.shape[2]
    if f <= topv[q, w, ntop - 1]:
        return
    k = ntop - 1
    while k > 0 and topv[q, w, k - 1] < f:
        topv[q, w, k] = topv[q, w, k - 1]
        topt[q, w, k] = topt[q, w, k - 1]
        k -= 1
    topv[q, w, k] = f
    topt[q, w, k] = t


@kernel(**_FLAGS)
def interior_one(geo, phi, x, y, signs, n_theta, topv, topt, cnt, ths, EX, EY, SL, W, vals, flag, cand):
    """Fill topv, topt (n_modes, 3, TOP) and cnt (n_modes, 3) at one position; False if no theta
    is reachable.  The samples are those of :func:`prr3.engine.optimiser.optimum_one` (exact)."""
    nm = signs.shape[0]
    twopi = 2.0 * math.pi
    for q in range(nm):
        for w in range(3):
            cnt[q, w] = 0
            for k in range(topv.shape[2]):
                topv[q, w, k] = -1.0
                topt[q, w, k] = np.nan
    arcs, full = arcs_at(geo, phi, x, y)  # noqa: F821
    if arcs.shape[0] == 0:
        return False
    dth = twopi / n_theta
    narcs = 1 if full else arcs.shape[0]
    for a in range(narcs):
        if full:
            nk = n_theta
            for j in range(nk):
                ths[j] = -math.pi + j * dth
        else:
            nk = arc_samples(arcs[a, 0], arcs[a, 1], dth, ths)  # noqa: F821
        trig_table(phi, ths, nk, EX, EY)  # noqa: F821
        fill(geo, x, y, EX, EY, nk, signs, SL, W, vals, flag)  # noqa: F821
        if not full:
            # the ends as the exact optimiser takes them: the limit inside the arc
            for j in (0, nk - 1):
                for q in range(nm):
                    va, vb, vc = eval_all(geo, x, y, ths[j], signs[q], _CLAMP)  # noqa: F821
                    vals[q, 0, j] = va
                    vals[q, 1, j] = vb
                    vals[q, 2, j] = vc
        for q in range(nm):
            for w in range(3):
                v = vals[q, w]
                nc = 0
                for j in range(nk):
                    vj = v[j]
                    if vj < 0.0:
                        continue
                    if not full and (j == 0 or j == nk - 1):
                        if vj < v[1 if j == 0 else nk - 2]:
                            continue
                    elif vj < v[(j - 1) % nk] or vj < v[(j + 1) % nk]:
                        continue
                    cand[nc] = j
                    nc += 1
                for c in range(nc):
                    tb, fb = refine(geo, x, y, signs[q], w, ths, v, nk, cand[c], full, -1.0)  # noqa: F821
                    if not fb > 0.0:
                        continue
                    if not full and (tb - ths[0] <= _EDGE_TOL or ths[nk - 1] - tb <= _EDGE_TOL):
                        continue   # the supremum at an arc end, not an interior maximum
                    if eval_at(geo, x, y, tb - _CHECK, signs[q], 1e-12, w) > fb + _NOISE or \
                            eval_at(geo, x, y, tb + _CHECK, signs[q], 1e-12, w) > fb + _NOISE:  # noqa: F821
                        continue   # not a local maximum
                    # the same maximum reached from two samples (a plateau of the samples): once
                    tn = (tb + math.pi) % twopi - math.pi
                    dup = False
                    for k in range(topv.shape[2]):
                        if topv[q, w, k] >= 0.0 and abs((topt[q, w, k] - tn + math.pi) % twopi - math.pi) < 1e-7:
                            dup = True
                    if dup:
                        continue
                    keep(topv, topt, cnt, q, w, tn, fb)
    return True


@kernel(parallel=True, **_FLAGS)
def interior_many(geo, phi, xs, ys, signs, n_theta, ntop, topv, topt, cnt, reach):
    """:func:`interior_one` at every position (xs[p], ys[p]), in parallel; topv, topt
    (n, n_modes, 3, ntop), cnt (n, n_modes, 3), reach (n,)."""
    nm = signs.shape[0]
    nmax = max(n_theta, 9) + 2
    n = xs.shape[0]
    nblk = (n + _BLOCK - 1) // _BLOCK
    for blk in prange(nblk):
        ths = np.empty(nmax)
        EX = np.empty((3, nmax))
        EY = np.empty((3, nmax))
        SL = np.empty((3, nmax))
        W = np.empty((5, 3, 2, nmax))
        vals = np.empty((nm, 3, nmax))
        flag = np.empty(nmax, dtype=np.bool_)
        cand = np.empty(nmax, dtype=np.int64)
        for p in range(blk, n, nblk):
            reach[p] = interior_one(geo, phi, xs[p], ys[p], signs, n_theta, topv[p], topt[p], cnt[p],
                                    ths, EX, EY, SL, W, vals, flag, cand)


def interior_kernels(arch):
    """The compiled scan of ``arch`` (a :class:`prr3.arch.Architecture`): ``interior_many``, bound to
    its exact-optimiser kernels; compiled once per process and architecture, cached on disk."""
    k = _COMPILED.get(arch.name)
    if k is None:
        from .kernels import kernels
        base = kernels(arch)
        tag = "".join(ch for ch in arch.name if ch.isalnum()) + "int"
        deps = [optimiser, posekernel] + ([sys.modules[arch.module]] if arch.module else [])
        k = specialise(tag, (sys.modules[__name__],), {name: getattr(base, name) for name in _BOUND},
                       depends=deps)
        _COMPILED[arch.name] = k
    return k
