"""The legs' arc coefficients at many points: the compiled table behind the workspace margins.

Template source (see :mod:`prr3.engine.template`), compiled per architecture with ``ARC``
bound to its arc-coefficient function (see :mod:`prr3.arch.base` and
:mod:`prr3.engine.arcs`): leg i reaches iff ``lo <= c0 + amp cos(theta + delta) <= hi``.
It is the one copy of each architecture's formula that the margins of
:mod:`prr3.analysis.singularities` and :mod:`prr3.analysis.boundary` read, vectorised
over positions.

With the platform radius ``r = 0`` and the point given as C_i itself, the sinusoid is a
constant: ``c0`` is then the value of leg i's reach function at that platform point
(3-PRR: h_i, mm; 3-RPR, 3-RRR: |C_i - A_i|^2, mm^2), i.e. the sinusoid evaluated at
one pose.
"""
from __future__ import annotations

from .template import kernel

_FLAGS = dict(cache=True, error_model="numpy")


@kernel(**_FLAGS)
def leg_arcs(geo, phi, xs, ys, r, out):
    """Fill ``out[p, i] = ARC(G, i, xs[p, i], ys[p, i], r, phi[i])``: (c0, amp, delta, lo, hi).

    Parameters
    ----------
    geo : tuple     :func:`prr3.arch.geometry_tuple` of the design (only G is read).
    phi : ndarray, shape (3,)       angles phi_i, rad.
    xs, ys : ndarray, shape (n, 3)  the point at which leg i is taken, mm (P for every leg,
                                    or C_i with ``r = 0``).
    r : float                       platform radius, mm (0: the value at the point itself).
    out : ndarray, shape (n, 3, 5)  the coefficients (units of the architecture's arc).
    """
    G = geo[0]
    for p in range(xs.shape[0]):
        for i in range(3):
            c0, amp, dl, lo, hi = ARC(G, i, xs[p, i], ys[p, i], r, phi[i])  # noqa: F821
            out[p, i, 0] = c0
            out[p, i, 1] = amp
            out[p, i, 2] = dl
            out[p, i, 3] = lo
            out[p, i, 4] = hi
