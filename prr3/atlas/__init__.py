"""The design atlas: the global index over a sweep of designs, on Dask.

``spec`` defines and validates a sweep of one or two design parameters (every point
:func:`prr3.analysis.index.design_index`), ``sweep`` runs it and ``dataset`` makes its
result an xarray dataset and writes it as netCDF; ``chunkcache`` keeps its finished
chunks; ``cluster`` starts or joins the Dask cluster; ``pareto`` finds the designs no
other one beats.  The atlas may import the layers below it (arch, engine,
motion, analysis) and the package root's ``checks`` and ``files``.
"""
from .dataset import atlas_dataset, read_atlas, write_atlas
from .spec import MAX_DESIGNS, VALUES, AtlasSpec, Axis, atlas_spec, option_name
from .sweep import AtlasRun, compute_chunk, run_atlas

__all__ = ["VALUES", "Axis", "AtlasSpec", "AtlasRun", "atlas_spec", "run_atlas", "atlas_dataset",
           "write_atlas", "read_atlas", "compute_chunk", "option_name", "MAX_DESIGNS"]
