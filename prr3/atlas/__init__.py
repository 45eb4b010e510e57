"""The design atlas: the global index over a sweep of designs, on Dask.

``sweep`` defines and runs a sweep of one or two design parameters (every point
:func:`prr3.analysis.index.design_index`) and writes it as xarray/netCDF; ``chunkcache``
keeps its finished chunks; ``cluster`` starts or joins the Dask cluster; ``pareto`` finds
the designs no other one beats.  The atlas may import the layers below it (arch, engine,
motion, analysis) and the package root's ``checks`` and ``files``.
"""
from .sweep import (MAX_DESIGNS, VALUES, AtlasRun, AtlasSpec, Axis, atlas_dataset, atlas_spec,
                    compute_chunk, option_name, read_atlas, run_atlas, write_atlas)

__all__ = ["VALUES", "Axis", "AtlasSpec", "AtlasRun", "atlas_spec", "run_atlas", "atlas_dataset",
           "write_atlas", "read_atlas", "compute_chunk", "option_name", "MAX_DESIGNS"]
