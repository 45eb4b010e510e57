"""Pure functions behind the interactive explorer (:mod:`prr3.explore.widgets`).

Each function takes plain values (a design, a pose, a working mode) and
returns numbers or draws into a given matplotlib ``Axes``: no widgets, no
global state apart from a small cache of loci maps, so that they can be
tested and reused without a browser or a kernel.

* :func:`pose_report` -- the numbers shown for one pose: reachability,
  1/kappa of A_bar, B, K_bar, det A, the actuated joints q and m.
* :func:`draw_pose` -- the manipulator at that pose, drawn with
  :func:`prr3.plotting.sketch.draw` (the 3-PRR by :func:`prr3.plotting.draw_manipulator`),
  titled with its numbers.

Every function serves any architecture (its design decides).
* :func:`explorer_loci` -- the isoconditioning loci of one working mode at the
  explorer's (coarse, fast) resolution, cached by design and settings.
* :func:`position_report`, :func:`draw_map` -- the best 1/kappa over theta at
  the current position, and the map of one matrix with that position marked;
  :func:`empty_workspace` -- the one sentence shown instead of a map when no grid
  node is reachable.
"""
from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from ..motion.jacobians import inverse_conditions, jacobians
from ..analysis.loci import Loci, position_grid
from ..analysis.orientation import MATRICES, best_over_theta
from ..plotting import draw_base, plot_loci, sign_label
from ..plotting.lociplot import BOUNDARY_STEP, MATRIX_LABELS, boundary_for_view
from ..plotting.sketch import draw, label_pose

__all__ = ["EXPLORER_STEP", "EXPLORER_N_THETA", "LIVE_BOUNDARY_STEP", "MATRIX_LABELS", "PoseReport", "pose_report",
           "draw_pose", "explorer_loci", "PositionReport", "position_report", "draw_map", "empty_workspace",
           "prepare_map"]

#: Grid step (mm) of the explorer's maps: 101 x 101 positions for the paper's design.
EXPLORER_STEP = 10.0
#: Coarse theta samples of the explorer's maps (exact method: arc ends and refinement included).
EXPLORER_N_THETA = 36
#: mm between the nodes the live map traces the workspace boundary on (figures: 2 mm); half the
#: explorer's grid step, and a fifth of the boundary's cost on every redraw
LIVE_BOUNDARY_STEP = 5.0


def _g(v, digits=6):
    """A float rounded to ``digits`` significant digits, as text ('nan' kept)."""
    v = float(v)
    if not math.isfinite(v):
        return "nan"
    return f"{v:.{digits}g}"


@dataclass(frozen=True)
class PoseReport:
    """What the explorer shows for one pose.

    Attributes
    ----------
    design : any prr3 design
    x, y : float     position of P, mm.    theta : float   orientation, rad.
    mode : int       working mode.
    reachable : bool
    inverse_condition : dict or None   ``{"A_bar": .., "B": .., "K_bar": ..}``, 1/kappa in [0, 1].
    det_A : float or None              det A.
    rho, m : tuple of 3 floats or None  the actuated joints q_i (3-PRR: slider positions rho_i, mm)
                                        and m_i, the diagonal of B (3-PRR: eq. 8c, mm).
    """

    design: object
    x: float
    y: float
    theta: float
    mode: int
    reachable: bool
    inverse_condition: dict | None
    det_A: float | None
    rho: tuple | None
    m: tuple | None

    def lines(self) -> list:
        """The report as lines of text (floats to 4 decimals / 4 significant digits)."""
        head = (f"pose x = {self.x:.1f} mm, y = {self.y:.1f} mm, theta = {self.theta:.3f} rad "
                f"({math.degrees(self.theta):.1f} deg), mode {self.mode} ({sign_label(self.mode)})")
        arch = self.design.architecture
        if not self.reachable:
            return [head, f"not reachable: {arch.unreachable}"]
        ic = self.inverse_condition
        out = [head, "reachable",
               "1/kappa(A_bar) = " + f"{ic['A_bar']:.4f}",
               "1/kappa(B)     = " + f"{ic['B']:.4f}",
               "1/kappa(K_bar) = " + f"{ic['K_bar']:.4f}",
               f"det A = {self.det_A:.4g}" + (" mm^4" if arch.joint_unit == "mm" else ""),
               f"{arch.joint:<3s} = (" + ", ".join(f"{v:.{1 if arch.joint_unit == 'mm' else 3}f}" for v in self.rho)
               + f") {arch.joint_unit}",
               "m   = (" + ", ".join(f"{v:.1f}" for v in self.m) + ")" + (" mm" if arch.joint_unit == "mm" else "")]
        return out

    def text(self) -> str:
        return "\n".join(self.lines())


def pose_report(design, x: float, y: float, theta: float, mode: int) -> PoseReport:
    """Reachability and conditioning of one pose (see :class:`PoseReport`).

    Parameters
    ----------
    design : any prr3 design
    x, y : float   position of P, mm.
    theta : float  orientation of the platform, rad.
    mode : int     working mode 1..8.
    """
    x, y, theta, mode = float(x), float(y), float(theta), int(mode)
    J = jacobians(design, x, y, theta, mode)
    if not bool(J.ik.reachable):
        return PoseReport(design, x, y, theta, mode, False, None, None, None, None)
    c = inverse_conditions(design, x, y, theta, mode)
    ic = {k: float(getattr(c, k)) for k in MATRICES}
    return PoseReport(design, x, y, theta, mode, True, ic, float(J.det_A),
                      tuple(float(v) for v in J.ik.q), tuple(float(v) for v in J.ik.m))


def draw_pose(ax, design, x: float, y: float, theta: float, mode: int,
              labels: bool = True) -> PoseReport:
    """Draw the manipulator at a pose into ``ax``, titled with 1/kappa of A_bar, B, K_bar.

    An unreachable pose is not drawn: the base is drawn and the axes say so in
    words (:func:`prr3.plotting.draw_manipulator`); the title says
    "not reachable".  The axes limits are fixed to the whole workspace
    to at least 0.75 (R + r + l) each side of O, widened only when a slider B_i runs
    beyond, so that the picture does not jump while a slider moves.

    Returns
    -------
    PoseReport
    """
    rep = pose_report(design, x, y, theta, mode)
    drawn = draw(ax, design, rep.x, rep.y, rep.theta, rep.mode, labels=False)
    w = 0.75 * design.architecture.extent(design)
    if drawn:
        (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
        h = max(w, -x0, x1, -y0, y1)
    else:
        h = w
    ax.set_xlim(-h, h)
    ax.set_ylim(-h, h)
    if labels and drawn:  # the limits are final: each label measured clear of the drawn lines
        label_pose(ax, design, rep.x, rep.y, rep.theta, rep.mode)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    if rep.reachable:
        ic = rep.inverse_condition
        unit = " mm\u2074" if design.architecture.joint_unit == "mm" else ""
        ax.set_title(f"mode {rep.mode} ({sign_label(rep.mode)}), det A = {rep.det_A:.3g}{unit}\n"
                     f"1/\u03ba:  \u0100 {ic['A_bar']:.3f},  B {ic['B']:.3f},  K\u0304 {ic['K_bar']:.3f}",
                     fontsize=9)
    else:
        ax.set_title(f"mode {rep.mode} ({sign_label(rep.mode)}): not reachable", fontsize=9)
    return rep


_CACHE: OrderedDict = OrderedDict()
_CACHE_SIZE = 32  # a live view prepares the designs one step away and the other modes (3-PRR: 13 maps)


def explorer_loci(design, mode: int, step: float = EXPLORER_STEP,
                  n_theta: int = EXPLORER_N_THETA) -> Loci:
    """Isoconditioning loci of one working mode on a ``step`` mm grid, cached.

    The three matrices come together (one call of :func:`prr3.compute_loci`);
    the result equals ``compute_loci(design, position_grid(design, step), (mode,), n_theta)``;
    the last 32 (design, mode, step, n_theta) are kept, so that changing the
    matrix or the marked position does not recompute anything.

    Parameters
    ----------
    design : any prr3 design
    mode : int     working mode.
    step : float   grid step, mm (default 10: 101 x 101 nodes for the paper's design).
    n_theta : int  coarse theta samples of the exact optimum (default 36).
    """
    key = (design, int(mode), float(step), int(n_theta))  # designs are frozen values
    if key in _CACHE:
        _CACHE.move_to_end(key)
        return _CACHE[key]
    grid = position_grid(design, step=step)
    # one call over the whole grid (compute_loci's row chunks are for its progress bar)
    opt = best_over_theta(design, *grid.mesh(), modes=(int(mode),), n_theta=n_theta, method="exact")
    loci = Loci(design=design, grid=grid, optimum=opt)
    _CACHE[key] = loci
    while len(_CACHE) > _CACHE_SIZE:
        _CACHE.popitem(last=False)
    return loci


def prepare_map(design, mode: int, step: float = EXPLORER_STEP, n_theta: int = EXPLORER_N_THETA,
                boundary_step: float = LIVE_BOUNDARY_STEP) -> Loci:
    """Compute and cache what :func:`draw_map` of this design and mode will need, without drawing:
    the loci (:func:`explorer_loci`) and the workspace boundary over the map's view.

    A live view calls it in idle time for the designs a user may ask for next, so that their
    maps are drawn without computing.
    """
    loci = explorer_loci(design, mode, step=step, n_theta=n_theta)
    if empty_workspace(loci) is None:
        boundary_for_view(design, loci.grid, loci.reachable, boundary_step)
    return loci


@dataclass(frozen=True)
class PositionReport:
    """Best 1/kappa of one matrix over theta at one position (exact optimum).

    Attributes
    ----------
    x, y : float  mm;  matrix : str;  mode : int
    reachable : bool       some orientation is reachable at (x, y).
    value : float or None  best 1/kappa;  theta : float or None  the orientation giving it, rad.
    mean : float           mean of the map over the reachable grid nodes (the global index
                           at the explorer's resolution; nan when none is reachable).
    note : str or None     the sentence shown instead of the numbers when no grid node is
                           reachable (:func:`empty_workspace`).
    """

    x: float
    y: float
    matrix: str
    mode: int
    reachable: bool
    value: float | None
    theta: float | None
    mean: float
    note: str | None = None

    def text(self) -> str:
        if self.note is not None:
            return self.note
        head = f"position x = {self.x:.1f} mm, y = {self.y:.1f} mm, mode {self.mode} ({sign_label(self.mode)})"
        if not self.reachable:
            body = f"not reachable with any orientation; map mean 1/kappa({self.matrix}) = {self.mean:.3f}"
        else:
            body = (f"best 1/kappa({self.matrix}) over theta = {self.value:.4f} at theta = {self.theta:.3f} rad "
                    f"({math.degrees(self.theta):.1f} deg); "
                    f"map mean = {self.mean:.3f}")
        return head + "\n" + body


def empty_workspace(loci: Loci) -> str | None:
    """The sentence the explorer shows when no node of the map's grid is reachable, else None.

    Such a design (e.g. the 3-PRR with R = 400, r = 20, l = 20 mm: no leg reaches the
    platform near O) has no map to draw; the sentence says why, in the architecture's words.
    """
    if bool(np.any(loci.reachable)):
        return None
    arch = loci.design.architecture
    return (f"no position is reachable with this design: at every node of the {loci.grid.step:g} mm grid, "
            f"for every orientation, {arch.unreachable}.")


def position_report(loci: Loci, matrix: str, mode: int, x: float, y: float) -> PositionReport:
    """The exact best 1/kappa of ``matrix`` over theta at (x, y), with the map's mean.

    When no grid node is reachable the report carries :func:`empty_workspace`'s sentence
    as its ``note`` (and its text).
    """
    if matrix not in MATRICES:
        raise ValueError(f"matrix must be one of {', '.join(MATRICES)}, got {matrix!r}")
    x, y, mode = float(x), float(y), int(mode)
    note = empty_workspace(loci)
    if note is not None:
        return PositionReport(x, y, matrix, mode, False, None, None, math.nan, note)
    o = best_over_theta(loci.design, x, y, modes=(mode,), n_theta=loci.optimum.n_theta, method="exact")
    ok = bool(o.reachable)
    return PositionReport(x, y, matrix, mode, ok, float(o.value(matrix, mode)) if ok else None,
                          float(o.argbest(matrix, mode)) if ok else None, loci.mean(matrix, mode))


def draw_map(ax, loci: Loci, matrix: str, mode: int, x: float, y: float, colorbar: bool = True,
             tidy_labels: bool = False, boundary_step: float = BOUNDARY_STEP) -> PositionReport:
    """Isoconditioning map of ``matrix`` in ``mode`` with the position (x, y) marked.

    Draws :func:`prr3.plotting.plot_loci` and a white-edged star at (x, y);
    the title names the matrix, the mode and the design.  The axes are the
    square around the workspace (the reachable grid nodes), fixed for a design.
    When no grid node is reachable, the base and :func:`empty_workspace`'s sentence
    are drawn instead of a map.
    ``tidy_labels``: drop overlapping level labels (twice the labelling time; for
    static figures, not for the live view).  ``boundary_step``: mm between the nodes the
    workspace boundary is traced on (the live view: :data:`LIVE_BOUNDARY_STEP`).

    Returns
    -------
    PositionReport
    """
    rep = position_report(loci, matrix, mode, x, y)
    d = loci.design
    if rep.note is not None:
        draw_base(ax, d)
        h = 1.15 * d.R
        ax.set_xlim(-h, h)
        ax.set_ylim(-h, h)
        ax.set_aspect("equal")
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("y (mm)")
        ax.set_title(f"{MATRIX_LABELS[matrix]}, mode {mode} ({sign_label(mode)}): no map", fontsize=10)
        ax.text(0.5, 0.5, rep.note.replace(": ", ":\n", 1), transform=ax.transAxes, ha="center", va="center",
                color="C3", fontsize=9, wrap=True, bbox=dict(boxstyle="round", fc="white", ec="C3"))
        return rep
    # the live view redraws on every change: one labelling pass unless asked (static figures)
    plot_loci(ax, loci, matrix, mode, colorbar=colorbar, tidy_labels=tidy_labels, boundary_step=boundary_step,
              title=(f"{MATRIX_LABELS[matrix]}, mode {mode} ({sign_label(mode)}): best 1/\u03ba over \u03b8\n"
                     + ", ".join(f"{n} = {getattr(d, n):g}" for n in d.parameter_names())
                     + f" mm; {loci.grid.step:g} mm grid"))
    ax.plot([rep.x], [rep.y], marker="*", color="C3", mec="w", mew=0.8, ms=13, ls="none", zorder=6,
            label="current position")
    X, Y = loci.grid.mesh()
    reach = loci.reachable
    if reach.any():
        h = max(np.abs(X[reach]).max(), np.abs(Y[reach]).max()) + 2 * loci.grid.step
    else:
        h = d.architecture.extent(d)
    h = max(h, abs(rep.x) + loci.grid.step, abs(rep.y) + loci.grid.step, 1.15 * d.R)
    ax.set_xlim(-h, h)
    ax.set_ylim(-h, h)
    return rep

