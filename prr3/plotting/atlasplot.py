"""Figures of a design atlas (:mod:`prr3.atlas`): index and area maps, the index-area trade-off.

Both functions take a matplotlib ``Axes`` and an atlas ``xarray.Dataset`` with two
swept parameters, and draw over the parameters divided by the base radius R (the
atlas's fixed ``R`` attribute): the maps are dimensionless in the design, as the
paper's r/R and l/R.
"""
from __future__ import annotations

import numpy as np

from ..atlas.pareto import pareto_mask

__all__ = ["plot_atlas_map", "plot_tradeoff", "LABELS"]

#: Axis and colour-bar labels (mathtext) of atlas variables and design parameters.
LABELS = {"A_bar": r"$\overline{1/\kappa}(\bar{\mathbf{A}})$", "B": r"$\overline{1/\kappa}(\mathbf{B})$",
          "K_bar": r"$\overline{1/\kappa}(\bar{\mathbf{K}})$", "area": r"area / $R^2$",
          "r": "$r/R$", "l": "$l/R$", "l1": "$l_1/R$", "l2": "$l_2/R$", "rho_min": r"$\rho_{min}/R$",
          "rho_max": r"$\rho_{max}/R$", "L": "$L/R$", "R": "$R$ (mm)"}


def _scaled(ds, var, mode):
    R = float(ds.attrs["R"])
    x, y = ds[var].dims[1:]
    z = ds[var].sel(mode=mode).transpose(y, x).values
    if var == "area":
        z = z / R**2
    return ds[x].values / R, ds[y].values / R, z, x, y, R


def plot_atlas_map(ax, ds, var: str, mode: int, mark=None, levels=12, cmap="viridis", colorbar: bool = True):
    """Filled contours of ``var`` of ``mode`` over the two swept parameters (divided by R).

    Parameters
    ----------
    ds : xarray.Dataset   an atlas with two swept parameters and an ``R`` attribute (mm).
    var : str             ``"A_bar"``, ``"B"``, ``"K_bar"`` or ``"area"`` (drawn as area / R^2).
    mode : int
    mark : dict, optional  ``{parameter: value in mm}`` of a design to mark with a star.
    levels : int or sequence
    Designs with an empty workspace (NaN index) are left blank and hatched.

    Returns
    -------
    the contour set
    """
    x, y, z, xn, yn, R = _scaled(ds, var, mode)
    cs = ax.contourf(x, y, z, levels=levels, cmap=cmap)
    ax.contour(x, y, z, levels=cs.levels, colors="k", linewidths=0.3, alpha=0.5)
    empty = ~np.isfinite(_scaled(ds, "K_bar", mode)[2])
    if empty.any():
        ax.contourf(x, y, empty.astype(float), levels=[0.5, 1.5], colors="none", hatches=["///"])
    if mark is not None:
        ax.plot(mark[xn] / R, mark[yn] / R, marker="*", ms=12, mfc="w", mec="k", ls="none")
    ax.set_xlabel(LABELS.get(xn, xn))
    ax.set_ylabel(LABELS.get(yn, yn))
    if colorbar:
        ax.figure.colorbar(cs, ax=ax, label=LABELS.get(var, var))
    return cs


def plot_tradeoff(ax, ds, index: str, mode: int, mark_value=None, pick=None):
    """Index against workspace area of every design, the Pareto set joined by a line.

    Parameters
    ----------
    ds : xarray.Dataset   an atlas with an ``R`` attribute (mm).
    index : str           ``"A_bar"``, ``"B"`` or ``"K_bar"``.
    mode : int
    mark_value : (area mm^2, index), optional   a design to mark with a star (e.g. the paper's).
    pick : (area mm^2, index), optional         a recommended design, marked with a circle.

    Returns
    -------
    ndarray of bool   the Pareto mask over the atlas's designs (shape of ``ds[index].sel(mode=mode)``).
    """
    R = float(ds.attrs["R"])
    k = ds[index].sel(mode=mode).values
    a = ds["area"].sel(mode=mode).values
    front = pareto_mask(k, a)
    ax.plot(a.ravel() / R**2, k.ravel(), ".", color="0.6", ms=4, label="designs")
    order = np.argsort(a[front])
    ax.plot(a[front][order] / R**2, k[front][order], "-o", color="C3", ms=4, lw=1.2, label="Pareto set")
    if mark_value is not None:
        ax.plot(mark_value[0] / R**2, mark_value[1], marker="*", ms=13, mfc="w", mec="k", ls="none",
                label="design marked")
    if pick is not None:
        ax.plot(pick[0] / R**2, pick[1], marker="o", ms=11, mfc="none", mec="C0", mew=2, ls="none",
                label="recommended")
    ax.set_xlabel(LABELS["area"])
    ax.set_ylabel(LABELS.get(index, index))
    ax.grid(alpha=0.3)
    return front
