"""Isoconditioning loci (section 3.6) of any architecture, on a grid of positions.

The locus value at a position is the best 1/kappa over every reachable
orientation (:func:`prr3.best_over_theta`); the global index of a matrix in a
working mode is its mean over the positions of a grid that are reachable with
at least one orientation.
"""
from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass

import numpy as np

from .. import checks
from ..arch import architecture_of
from .orientation import MATRICES, OrientationOptimum, best_over_theta

__all__ = ["PositionGrid", "position_grid", "Loci", "compute_loci", "global_index"]


@dataclass(frozen=True)
class PositionGrid:
    """A square grid of positions of P: x (nx,), y (ny,), mm, step in mm."""

    x: np.ndarray
    y: np.ndarray
    step: float

    @property
    def shape(self):
        return (self.y.size, self.x.size)

    def mesh(self):
        """(X, Y), each of shape (ny, nx)."""
        return np.meshgrid(self.x, self.y)


def position_grid(design, step: float | None = None, n: int | None = None,
                  centred: bool = False) -> PositionGrid:
    """Grid covering the whole Cartesian workspace.

    Give either ``step`` (mm) or ``n`` (nodes per side); the half width is the
    architecture's bound of the workspace (3-PRR: R + r + l).  With ``step``, the
    nodes lie on integer multiples of ``step``, or with ``centred`` at the cell
    centres ``(i + 1/2) step`` (so that no row of nodes lies on a straight edge of
    the workspace, such as the 3-PRR's slider lines at the symmetric designs).
    """
    w = architecture_of(design).extent(design)
    if (step is None) == (n is None):
        raise ValueError("give exactly one of step (mm) or n (nodes per side)")
    if step is not None:
        # no more than GRID_NODES_MAX nodes per side
        step = checks.length("step", step, lo=2.0 * w / (checks.GRID_NODES_MAX - 1), hi=checks.LENGTH_MAX)
        k = int(math.ceil(w / step))
        x = step * (np.arange(-k, k, dtype=float) + 0.5) if centred else step * np.arange(-k, k + 1, dtype=float)
        return PositionGrid(x=x, y=x.copy(), step=step)
    n = checks.integer("n", n, 3, checks.GRID_NODES_MAX)
    x = np.linspace(-w, w, int(n))
    return PositionGrid(x=x, y=x.copy(), step=float(x[1] - x[0]))


@dataclass(frozen=True)
class Loci:
    """Best-over-theta 1/kappa on a position grid.

    Attributes
    ----------
    design : a prr3 design
    grid : PositionGrid
    optimum : OrientationOptimum   arrays of shape (ny, nx, n_modes, 3).
    """

    design: object
    grid: PositionGrid
    optimum: OrientationOptimum

    @property
    def modes(self):
        return self.optimum.modes

    @property
    def reachable(self) -> np.ndarray:
        return self.optimum.reachable

    def value(self, matrix: str, mode: int) -> np.ndarray:
        """Best 1/kappa map of ``matrix`` in ``mode``, shape (ny, nx); NaN outside the workspace."""
        return self.optimum.value(matrix, mode)

    def argbest(self, matrix: str, mode: int) -> np.ndarray:
        return self.optimum.argbest(matrix, mode)

    def mean(self, matrix: str, mode: int) -> float:
        """Global index: mean of the locus value over reachable grid positions."""
        return float(np.nanmean(self.value(matrix, mode)))

    def save_npz(self, path) -> None:
        """Write x, y, reachable, and for every mode and matrix the best value and arg-best theta."""
        data = {"x": self.grid.x, "y": self.grid.y, "reachable": self.reachable,
                "modes": np.array(self.modes), "arch": self.design.ARCH, **self.design.parameters,
                "method": self.optimum.method, "n_theta": self.optimum.n_theta}
        for mode in self.modes:
            for name in MATRICES:
                data[f"best_{name}_mode{mode}"] = self.value(name, mode)
                data[f"theta_{name}_mode{mode}"] = self.argbest(name, mode)
        np.savez_compressed(path, **data)


def compute_loci(design, grid: PositionGrid | None = None, modes=None, n_theta: int = 360,
                 method: str = "exact", progress: bool = False, step: float = 5.0) -> Loci:
    """Isoconditioning loci of A_bar, B and K_bar on a grid (default: 5 mm over the workspace).

    Parameters
    ----------
    modes : sequence of int, optional
        Working modes (default: the architecture's first two, see :func:`prr3.best_over_theta`).
    progress : bool
        Print a progress bar on stderr (rows done, elapsed and remaining time).
    """
    if grid is None:
        grid = position_grid(design, step=step)
    X, Y = grid.mesh()
    ny = X.shape[0]
    # row blocks only to report progress: each call of the parallel kernel costs a few ms of
    # start-up, which dominates coarse grids (the values do not depend on the blocks)
    chunks = np.array_split(np.arange(ny), max(1, min(ny, 50))) if progress else [np.arange(ny)]
    parts = []
    t0 = time.perf_counter()
    for c, rows in enumerate(chunks):
        parts.append(best_over_theta(design, X[rows], Y[rows], modes=modes, n_theta=n_theta, method=method))
        if progress:
            done = (c + 1) / len(chunks)
            el = time.perf_counter() - t0
            progress_line(done, el)
    if progress:
        print(file=sys.stderr)
    return join_rows(design, grid, parts)


def progress_line(done: float, elapsed: float) -> None:
    """The loci progress bar on stderr (``done`` in (0, 1], ``elapsed`` in s), redrawn in place."""
    print(f"\rloci [{'#' * int(30 * done):<30}] {100 * done:5.1f}%  {elapsed:6.1f}s elapsed, "
          f"~{elapsed / done - elapsed:5.1f}s left", end="", file=sys.stderr, flush=True)


def join_rows(design, grid: PositionGrid, parts) -> Loci:
    """The loci of ``grid`` from the optima of consecutive blocks of its rows, in order."""
    p0 = parts[0]
    opt = OrientationOptimum(
        modes=p0.modes, best=np.concatenate([p.best for p in parts]),
        theta=np.concatenate([p.theta for p in parts]), at_edge=np.concatenate([p.at_edge for p in parts]),
        reachable=np.concatenate([p.reachable for p in parts]), method=p0.method, n_theta=p0.n_theta)
    return Loci(design=design, grid=grid, optimum=opt)


def global_index(loci: Loci) -> dict:
    """Table-1 style global index: ``{mode: {matrix: mean 1/kappa}}`` over reachable positions."""
    return {m: {name: loci.mean(name, m) for name in MATRICES} for m in loci.modes}
