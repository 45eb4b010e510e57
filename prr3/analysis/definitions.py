"""The global index under each definition a reader of the paper could mean, side by side.

The paper's index of a matrix is "the average of 1/kappa over the Cartesian workspace" of the best
orientation at each position, and it does not say what "best" ranges over.  At an end of a reachable
theta arc of the 3-PRR a leg is perpendicular to its slider: m_i = 0, a serial singularity, where
1/kappa(B) = 1/kappa(K_bar) = 0 but 1/kappa(A_bar) often peaks (a square-root cusp,
:mod:`prr3.analysis.edge_peak`).  The readings, each the mean over the nodes of a position grid
(:func:`prr3.position_grid`, nodes on multiples of the step) of a best 1/kappa per node:

``supremum`` (a)
    The exact best over the closed reachable arcs (:func:`prr3.best_over_theta`, ``method="exact"``):
    where the best lies at an arc end it is a supremum, approached only in the limit at a serial
    singularity, which belongs to no working mode's interior.
``interior`` (b)
    The best *interior* local maximum over theta (:func:`interior_optimum`): attained strictly inside
    a reachable arc, i.e. inside the working mode (m_i != 0).  Excludes the arc ends; a position where
    1/kappa has no interior local maximum (it rises monotonically to an arc end) has no value and
    leaves the mean.
``aspect`` (c)
    The best over the orientations with the sign of det A of the reference pose (the 3-PRR's
    isotropic pose; :func:`prr3.analysis.aspects.best_over_theta_in_aspect`, arc ends included, on
    a coarser grid: it is evaluated in NumPy).  Excludes the orientations across det A = 0, and the
    positions that aspect does not reach leave the mean.  For the paper's design this sign is the
    connected aspect of the isotropic pose on notebook 5's grid (:mod:`prr3.analysis.regions`).
``aspect_interior`` (b and c)
    The best interior local maximum whose orientation has that sign of det A (inside the working
    mode and inside the aspect).
``protocol`` (d)
    The paper protocol of :mod:`prr3.analysis.table1`: the best of the samples theta = -pi + k 15 deg,
    on its own 10 mm grid (positions with no reachable sample leave the mean).

:func:`interior_optimum` runs :mod:`prr3.engine.interior`, which reuses the exact optimiser's kernels:
the reachable arcs (``arcs_at``), the samples of each arc as the optimiser takes them (``fill``) and
its refinement of a sampled local maximum (``refine``: Brent's method, golden section for B); it
keeps the refined maxima that lie strictly inside their arc.  Where the exact optimum is interior the
two therefore agree to round-off; elsewhere (b) < (a).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import checks
from ..arch import MODES, architecture_of, geometry_tuple
from ..arch.design import PHI
from ..engine.interior import TOP, interior_kernels
from ..motion.jacobians import jacobians
from .aspects import aspect_sign, best_over_theta_in_aspect
from .loci import Loci, compute_loci, position_grid
from .orientation import MATRICES
from .table1 import PAPER_TABLE1, PROTOCOL_N_THETA, PROTOCOL_STEP, table1_modes

__all__ = ["InteriorOptimum", "interior_optimum", "DEFINITIONS", "DefinitionRow", "IndexDefinitions",
           "index_definitions"]


@dataclass(frozen=True)
class InteriorOptimum:
    """Best interior local maximum of 1/kappa over theta at a batch of positions (shape ``S``).

    Attributes
    ----------
    modes : tuple of int              working modes, in the order of axis -2.
    signs : tuple or None             sign of det A the maxima were restricted to, per mode (None: both).
    best : ndarray, shape S + (n_modes, 3)
        Largest interior local maximum of 1/kappa of (A_bar, B, K_bar); NaN where there is none
        (or the position is unreachable).
    theta : ndarray, shape S + (n_modes, 3)   its orientation, rad in [-pi, pi).
    count : ndarray of int, shape S + (n_modes, 3)
        Number of interior local maxima found (those of the theta samples, refined, inside their arc);
        with ``signs``, of the :data:`prr3.engine.interior.TOP` largest those of that sign.
    reachable : ndarray of bool, shape S      some orientation is reachable.
    """

    modes: tuple
    signs: tuple | None
    best: np.ndarray
    theta: np.ndarray
    count: np.ndarray
    reachable: np.ndarray

    def value(self, matrix: str, mode: int) -> np.ndarray:
        """Best interior 1/kappa of ``matrix`` in ``mode``, shape S (NaN: no interior maximum)."""
        return self.best[..., self.modes.index(mode), MATRICES.index(matrix)]


def interior_optimum(design, x, y, modes=None, n_theta: int = 360, signs=None) -> InteriorOptimum:
    """Best interior local maximum of 1/kappa over theta at positions (x, y).

    Parameters
    ----------
    design : Design, RPRDesign or RRRDesign
    x, y : array_like    positions of P, mm (broadcast together, shape S).
    modes : int or sequence of int, optional
        Working modes (default: the architecture's first two, as :func:`prr3.best_over_theta`).
    n_theta : int        theta samples per full turn (each arc sampled as by the exact optimiser).
    signs : sequence of int, optional
        Keep only the maxima whose orientation has this sign of det A (+1 or -1), per mode
        (e.g. :func:`prr3.analysis.aspects.aspect_sign`); default: every maximum.

    Returns
    -------
    InteriorOptimum

    Notes
    -----
    Every local maximum of the samples (an arc end included if not below its neighbour) is refined
    within its neighbouring cells by the engine's ``refine``; it counts if the refined orientation is
    more than ``prr3.engine.optimiser._EDGE_TOL`` (1e-8 rad) from both ends of its arc and is a local
    maximum (:mod:`prr3.engine.interior`).  A maximum narrower than the sampling can be missed, as
    by the exact optimiser.  Compiled and parallel: about 0.5 ms a position with 360 samples.
    """
    c = _interior_candidates(design, x, y, modes, n_theta)
    return _reduce(design, c, signs)


def _interior_candidates(design, x, y, modes, n_theta) -> dict:
    """The :data:`prr3.engine.interior.TOP` largest interior local maxima at positions (x, y)
    (:func:`prr3.engine.interior.interior_kernels`), and what :func:`_reduce` needs."""
    arch = architecture_of(design)
    n_theta = checks.integer("n_theta", n_theta, checks.N_THETA_MIN, checks.N_THETA_MAX)
    modes_a = np.atleast_1d(arch.check_mode(arch.modes[:2] if modes is None else modes)).ravel()
    x = checks.coordinate("x", x)
    y = checks.coordinate("y", y)
    x, y = np.broadcast_arrays(x, y)
    shape = x.shape
    xs = np.ascontiguousarray(np.asarray(x, dtype=float).reshape(-1))
    ys = np.ascontiguousarray(np.asarray(y, dtype=float).reshape(-1))
    n, nm = xs.size, modes_a.size
    sg = np.ascontiguousarray(MODES[modes_a - 1].astype(np.float64))
    topv = np.empty((n, nm, 3, TOP))
    topt = np.empty((n, nm, 3, TOP))
    cnt = np.empty((n, nm, 3), dtype=np.int64)
    reach = np.empty(n, dtype=np.bool_)
    interior_kernels(arch).interior_many(geometry_tuple(design), PHI, xs, ys, sg, n_theta, TOP, topv, topt, cnt,
                                         reach)
    topv[~reach] = -1.0
    cnt[~reach] = 0
    return {"modes": tuple(int(m) for m in modes_a), "shape": shape, "xs": xs, "ys": ys, "reach": reach,
            "value": topv, "theta": topt, "count": cnt}


def _reduce(design, c: dict, signs=None) -> InteriorOptimum:
    """The best of the candidates ``c`` (:func:`_interior_candidates`) per position, mode and matrix,
    keeping only those whose orientation has the sign ``signs[mode]`` of det A if given."""
    modes = c["modes"]
    val, th = c["value"].copy(), c["theta"]
    count = c["count"].copy()
    if signs is not None:
        signs = tuple(int(s) for s in signs)
        if len(signs) != len(modes) or any(s not in (-1, 1) for s in signs):
            raise ValueError(f"signs must hold +1 or -1 for each of the {len(modes)} modes, got {signs!r}")
        for q, (mode, s) in enumerate(zip(modes, signs)):
            p, w, k = np.nonzero(val[:, q] > 0.0)
            if p.size:
                d = jacobians(design, c["xs"][p], c["ys"][p], th[p, q, w, k], mode).det_A
                bad = np.sign(d) != s
                val[p[bad], q, w[bad], k[bad]] = -1.0
        count = np.count_nonzero(val > 0.0, axis=-1)
    j = np.argmax(val, axis=-1)[..., None]
    best = np.take_along_axis(val, j, axis=-1)[..., 0]
    theta = np.take_along_axis(th, j, axis=-1)[..., 0]
    none = ~(best > 0.0)
    best[none] = np.nan
    theta[none] = np.nan
    shape = c["shape"]
    nm = len(modes)
    return InteriorOptimum(modes=modes, signs=signs, best=best.reshape(shape + (nm, 3)),
                           theta=theta.reshape(shape + (nm, 3)), count=count.reshape(shape + (nm, 3)),
                           reachable=c["reach"].reshape(shape))


#: key -> (label, what the definition leaves out), in the order of the table
DEFINITIONS = {
    "supremum": ("(a) supremum over the reachable arcs",
                 "nothing: an arc end (m_i = 0, serial singular) counts as attained"),
    "interior": ("(b) best interior local maximum",
                 "the arc ends; positions with no interior maximum"),
    "aspect": ("(c) supremum within the aspect",
               "orientations across det A = 0 from the reference (3-PRR: isotropic) pose; nodes it misses"),
    "aspect_interior": ("(b+c) best interior maximum in the aspect",
                        "both of the above"),
    "protocol": ("(d) paper protocol (15 deg samples)",
                 "orientations between the samples (among them the arc-end peaks)"),
}


@dataclass(frozen=True)
class DefinitionRow:
    """One definition's index in one mode.

    Attributes
    ----------
    key : str              a key of :data:`DEFINITIONS`.
    mode : int
    step : float           grid step of the nodes averaged over, mm.
    values : dict          ``{matrix: mean}`` of the definition's best 1/kappa over the nodes that have one.
    coarse : dict or None  the same over the nodes of the grid of step ``2 step`` (None for the protocol,
                           which is defined on its own grid).
    n_positions : dict     ``{matrix: nodes averaged over}``.
    n_reachable : int      nodes of the grid reachable with some orientation.
    """

    key: str
    mode: int
    step: float
    values: dict
    coarse: dict | None
    n_positions: dict
    n_reachable: int

    def change(self, matrix: str) -> float:
        """|value(step) - value(2 step)|: about the grid error of a plain node mean, which is O(step)
        (NaN for the protocol)."""
        return math.nan if self.coarse is None else abs(self.values[matrix] - self.coarse[matrix])


@dataclass(frozen=True)
class IndexDefinitions:
    """The global index under every definition of :data:`DEFINITIONS` (see the module docstring).

    Attributes
    ----------
    design : the design;  n_theta : int (theta samples per turn of (a), (b));  modes : tuple of int.
    signs : tuple of int           sign of det A of the aspect (the reference pose's), per mode.
    rows : tuple of DefinitionRow  one per definition and mode, in the order of :data:`DEFINITIONS`.
    edge_fraction : dict           ``{mode: {matrix: fraction}}`` of the reachable nodes of (a)'s grid
                                   where the supremum (a) lies at an arc end.
    none_fraction : dict           ``{mode: {matrix: fraction}}`` of those nodes with no interior local
                                   maximum (left out by (b)).
    top_overflow : int             (node, mode, matrix) with more interior maxima than the TOP kept
                                   and none of those kept in the aspect: (b+c) may miss a maximum there
                                   (for the paper's design only O, where 1/kappa(B) = 1 at every
                                   orientation, a flat maximum at every sample).
    """

    design: object
    n_theta: int
    modes: tuple
    signs: tuple
    rows: tuple
    edge_fraction: dict
    none_fraction: dict
    top_overflow: int

    def row(self, key: str, mode: int) -> DefinitionRow:
        """The row of definition ``key`` in ``mode``."""
        for r in self.rows:
            if r.key == key and r.mode == mode:
                return r
        raise KeyError(f"no row for definition {key!r} in mode {mode}")

    def value(self, key: str, mode: int, matrix: str) -> float:
        """Index of ``matrix`` in ``mode`` under definition ``key``."""
        return self.row(key, mode).values[matrix]

    def gaps(self, key: str, paper=PAPER_TABLE1) -> dict:
        """``{(mode, matrix): value - paper}`` over the entries of ``paper`` (default: Table 1)."""
        return {(m, n): self.value(key, m, n) - v for m, row in paper.items() if m in self.modes
                for n, v in row.items()}

    def max_gap(self, key: str, paper=PAPER_TABLE1, matrices=MATRICES) -> float:
        """Largest |value - paper| over the paper's entries of ``matrices``."""
        return max(abs(g) for (m, n), g in self.gaps(key, paper).items() if n in matrices)

    def table(self, paper=PAPER_TABLE1) -> str:
        """The side-by-side table (Markdown, :func:`prr3.tables.markdown_table`): per definition and
        mode, the index of each matrix with (in brackets) its change from the grid of twice the step,
        the grid, the nodes averaged over (of those reachable) and, with ``paper`` (None: without),
        each entry's gap to the paper, then the paper's rows."""
        from ..tables import markdown_table
        with_paper = bool(paper) and any(m in paper for m in self.modes)
        headers = ["definition", "mode", "grid (mm)", *MATRICES, "nodes (A_bar)"]
        headers += [f"{n} - paper" for n in MATRICES] if with_paper else []
        rows = []
        for r in self.rows:
            row = [DEFINITIONS[r.key][0], r.mode, f"{r.step:g}",
                   *(f"{r.values[n]:.4f}" + (f" ({r.change(n):.4f})" if r.coarse is not None else "")
                     for n in MATRICES),
                   f"{r.n_positions['A_bar']}/{r.n_reachable}"]
            if with_paper:
                row += ([f"{r.values[n] - paper[r.mode][n]:+.3f}" for n in MATRICES] if r.mode in paper
                        else [""] * len(MATRICES))
            rows.append(row)
        if with_paper:
            blank = [""] * (1 + len(MATRICES))  # the nodes and the gaps: none for the paper's rows
            rows += [["paper, Table 1", m, "", *(f"{paper[m][n]:.3f}" for n in MATRICES), *blank]
                     for m in self.modes if m in paper]
        return markdown_table(rows, headers, align=("left",) + ("right",) * (len(headers) - 1))


def _on_double_grid(v, step) -> np.ndarray:
    """Which coordinates v (multiples of ``step``) are multiples of ``2 step``."""
    return np.isclose(np.remainder(np.asarray(v) / step + 0.5, 2.0), 0.5)


def _summary(f, coarse):
    """Mean of f (values at reachable nodes, NaN where undefined), the same over the ``coarse`` ones,
    and how many were averaged."""
    ok = np.isfinite(f)
    return float(np.mean(f[ok])), float(np.mean(f[ok & coarse])), int(ok.sum())


def _rows(key, modes, step, get, coarse, n_reach):
    out = []
    for m in modes:
        got = {n: _summary(get(n, m), coarse) for n in MATRICES}
        out.append(DefinitionRow(key, m, float(step), {n: g[0] for n, g in got.items()},
                                 {n: g[1] for n, g in got.items()}, {n: g[2] for n, g in got.items()}, n_reach))
    return out


def index_definitions(design, step: float = 5.0, modes=None, n_theta: int = 360, exact: Loci | None = None,
                      aspect_step: float | None = None, aspect_n_theta: int = 180) -> IndexDefinitions:
    """The global index of ``design`` under every definition of :data:`DEFINITIONS`.

    Parameters
    ----------
    design : Design, RPRDesign or RRRDesign
    step : float
        Grid of (a), (b) and (b+c): the nodes ``position_grid(design, step)`` (multiples of ``step``,
        mm); each is also averaged over the nodes on multiples of ``2 step``, for its grid error.
    modes : sequence of int, optional   default: the modes of Table 1 the architecture has.
    n_theta : int                       theta samples per turn of (a) and (b) (each maximum refined).
    exact : Loci, optional
        Exact loci of (a) already computed on a grid of step ``step`` through O (e.g.
        :func:`prr3.analysis.quadrature.subgrid` of a finer one): reused, and their grid is the grid.
    aspect_step : float, optional
        Grid of (c), mm (default ``2 step``): :func:`prr3.analysis.aspects.best_over_theta_in_aspect`
        evaluates every node on ``aspect_n_theta`` samples in NumPy, some 40 times the cost of (b) a node.
    aspect_n_theta : int                theta samples of (c) (its best sample refined, arc ends added).

    Returns
    -------
    IndexDefinitions
    """
    modes = table1_modes(design) if modes is None else tuple(int(m) for m in modes)
    if exact is not None:
        grid = exact.grid
        on = all(np.allclose(v / grid.step, np.round(v / grid.step), rtol=0, atol=1e-9) for v in (grid.x, grid.y))
        if exact.design != design or exact.optimum.method != "exact" or not set(modes) <= set(exact.modes) or \
                not math.isclose(grid.step, float(step)) or not on:
            raise ValueError(f"exact must be exact loci of modes {modes} of this design on a grid of step {step} mm "
                             "through O (nodes on multiples of the step)")
    else:
        grid = position_grid(design, step=step)
        exact = compute_loci(design, grid=grid, modes=modes, n_theta=n_theta, method="exact")
    signs = tuple(aspect_sign(design, m) for m in modes)
    X, Y = grid.mesh()
    reach = exact.reachable
    coarse = (_on_double_grid(Y, grid.step) & _on_double_grid(X, grid.step))[reach]
    n_reach = int(reach.sum())
    cand = _interior_candidates(design, X[reach], Y[reach], modes, n_theta)
    inter, inter_asp = _reduce(design, cand), _reduce(design, cand, signs)
    overflow = int(np.count_nonzero((cand["count"] > TOP) & ~(inter_asp.count > 0)))
    rows = []
    rows += _rows("supremum", modes, grid.step, lambda n, m: exact.value(n, m)[reach], coarse, n_reach)
    rows += _rows("interior", modes, grid.step, inter.value, coarse, n_reach)
    ga = position_grid(design, step=2.0 * grid.step if aspect_step is None else aspect_step)
    XA, YA = ga.mesh()
    asp = best_over_theta_in_aspect(design, XA, YA, modes=modes, signs=signs, n_theta=aspect_n_theta)
    ra = asp.reachable
    coarse_a = (_on_double_grid(YA, ga.step) & _on_double_grid(XA, ga.step))[ra]
    rows += _rows("aspect", modes, ga.step, lambda n, m: asp.value(n, m)[ra], coarse_a, int(ra.sum()))
    rows += _rows("aspect_interior", modes, grid.step, inter_asp.value, coarse, n_reach)
    proto = compute_loci(design, grid=position_grid(design, step=PROTOCOL_STEP), modes=modes,
                         n_theta=PROTOCOL_N_THETA, method="grid")
    for m in modes:
        rows.append(DefinitionRow("protocol", m, float(PROTOCOL_STEP), {n: proto.mean(n, m) for n in MATRICES}, None,
                                  {n: int(np.count_nonzero(np.isfinite(proto.value(n, m)))) for n in MATRICES},
                                  int(np.count_nonzero(proto.reachable))))
    edge, none = {}, {}
    for m in modes:
        k = exact.modes.index(m)
        edge[m] = {n: float(np.mean(exact.optimum.at_edge[..., k, q][reach])) for q, n in enumerate(MATRICES)}
        none[m] = {n: float(np.mean(~np.isfinite(inter.value(n, m)))) for n in MATRICES}
    return IndexDefinitions(design=design, n_theta=int(n_theta), modes=modes, signs=signs, rows=tuple(rows),
                            edge_fraction=edge, none_fraction=none, top_overflow=overflow)
