"""A design atlas as data: the ``xarray.Dataset`` of a sweep's results, and its netCDF file.

:func:`atlas_dataset` gives the ``xarray.Dataset`` (dims mode x the varied
parameters; A_bar, B, K_bar, area) and :func:`write_atlas` writes it as netCDF 3
(scipy's writer: no compiled library) atomically; same numbers give the same bytes.
:func:`read_atlas` loads such a file.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .chunkcache import source_hash
from .spec import VALUES, AtlasSpec

__all__ = ["atlas_dataset", "write_atlas", "read_atlas", "OWN_LENGTH"]

#: the ``L`` attribute of an atlas whose designs are each normalised by their own characteristic length
OWN_LENGTH = "characteristic length in mode 1"

_LONG_NAMES = {"A_bar": "mean best 1/kappa(A_bar) over theta", "B": "mean best 1/kappa(B) over theta",
               "K_bar": "mean best 1/kappa(K_bar) over theta", "area": "area of the positions reachable with some theta"}


def atlas_dataset(spec: AtlasSpec, values) -> "xarray.Dataset":
    """The atlas as an ``xarray.Dataset``.

    Parameters
    ----------
    spec : AtlasSpec
    values : ndarray, shape (n_designs, len(modes) * 4)
        Row i: design number i, for each mode A_bar, B, K_bar, area (see :func:`compute_chunk`).

    Returns
    -------
    xarray.Dataset
        Dimensions ``mode`` and the swept parameters (design names, e.g. ``r``, ``rho_max``),
        with coordinates (int32 mode numbers; mm); variables A_bar, B, K_bar (NaN where the
        workspace is empty) and area (mm^2); attributes: arch, each fixed parameter (mm; L is
        the string :data:`OWN_LENGTH` when each design takes its characteristic length in
        mode 1, :func:`prr3.analysis.characteristic.design_length`), step (mm), n_theta, the varied
        parameters, the prr3 version and the hash of its numerical source.
    """
    import xarray as xr

    from .._version import __version__
    v = np.asarray(values, dtype=np.float64).reshape(spec.shape + (len(spec.modes), len(VALUES)))
    v = np.moveaxis(v, -2, 0)  # (mode, *axes, value)
    dims = ("mode",) + tuple(a.name for a in spec.axes)
    data = {name: (dims, np.ascontiguousarray(v[..., k]),
                   {"long_name": _LONG_NAMES[name], "units": "mm2" if name == "area" else "1"})
            for k, name in enumerate(VALUES)}
    coords = {"mode": ("mode", np.array(spec.modes, dtype=np.int32), {"long_name": "working mode"})}
    for a in spec.axes:
        coords[a.name] = (a.name, a.values, {"units": "mm", "long_name": f"design parameter {a.name}"})
    attrs = {"title": f"prr3 design atlas of the {spec.arch}", "arch": spec.arch,
             "varied": " ".join(a.name for a in spec.axes)}
    for n, val in spec.fixed:
        attrs[n] = OWN_LENGTH if val is None else float(val)
    attrs.update({"step": float(spec.step), "n_theta": int(spec.n_theta), "method": "exact",
                  "grid": "cell centres ((i + 1/2) step, (j + 1/2) step)",
                  "prr3_version": __version__, "prr3_source_sha256": source_hash()})
    return xr.Dataset(data, coords=coords, attrs=attrs)


def write_atlas(dataset, path) -> Path:
    """Write an atlas as netCDF 3 (scipy's writer) atomically; the same dataset gives the same bytes."""
    from ..files import atomic_path
    with atomic_path(path) as tmp:
        dataset.to_netcdf(tmp, engine="scipy", format="NETCDF3_64BIT")
    return Path(path)


def read_atlas(path) -> "xarray.Dataset":
    """An atlas written by :func:`write_atlas`, loaded into memory."""
    import xarray as xr
    return xr.load_dataset(path, engine="scipy")
