"""Running a design atlas (:mod:`prr3.atlas.spec`) on Dask, chunk by chunk, through a chunk cache.

:func:`run_atlas` runs the designs not yet in the chunk cache (:mod:`prr3.atlas.chunkcache`)
as Dask tasks (:func:`compute_chunk`), chunks of consecutive designs, on a local cluster
started for the run or an existing one (:mod:`prr3.atlas.cluster`), writing each finished
chunk to the cache as it arrives; results are placed by design number, so the output does
not depend on the number of workers, the chunking or the order in which chunks finish.
The result is the dataset of :mod:`prr3.atlas.dataset`.
"""
from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import checks
from ..arch import get as get_arch
from .chunkcache import ChunkCache
from ..analysis.characteristic import with_design_length
from ..analysis.index import design_index
from .dataset import atlas_dataset
from .spec import VALUES, AtlasSpec
# the atlas API's home before spec and dataset were split off (prr3.cli imports atlas_spec and write_atlas here)
from .dataset import read_atlas, write_atlas  # noqa: F401
from .spec import MAX_DESIGNS, Axis, atlas_spec, option_name  # noqa: F401

__all__ = ["VALUES", "Axis", "AtlasSpec", "AtlasRun", "atlas_spec", "run_atlas", "atlas_dataset",
           "write_atlas", "read_atlas", "compute_chunk", "option_name", "MAX_DESIGNS"]

#: Largest number of designs per chunk chosen automatically (a chunk is one Dask task and one cache file).
MAX_CHUNK = 16


# Dask pickles this by reference (module path and name): every worker imports it from prr3.atlas.sweep
def compute_chunk(arch: str, parameters: list, modes: tuple, step: float, n_theta: int,
                  threads: int | None = None) -> np.ndarray:
    """The index of each design of one chunk (what a Dask task runs on a worker).

    Parameters
    ----------
    arch : str
    parameters : list of dict
        Design keyword arguments, one per design.
    modes, step, n_theta : as :func:`prr3.analysis.index.design_index`.
    threads : int, optional
        numba threads to use on this worker (default: leave the worker's setting).

    Returns
    -------
    ndarray, shape (len(parameters), len(modes) * 4)
        Row k: for each mode in order, A_bar, B, K_bar, area (mm^2) of design k.
    """
    if threads is not None:
        import numba
        numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
    A = get_arch(arch)
    out = np.empty((len(parameters), len(modes) * len(VALUES)))
    for k, kw in enumerate(parameters):
        d = A.design(**kw)
        if kw.get("L") is None:  # each design on its own scale: its characteristic length in mode 1
            d = with_design_length(d)
        r = design_index(d, modes=modes, step=step, n_theta=n_theta)
        out[k] = [getattr(r.modes[m], v) for m in modes for v in VALUES]
    return out


@dataclass(frozen=True)
class AtlasRun:
    """What :func:`run_atlas` did.

    Attributes
    ----------
    dataset : xarray.Dataset    the atlas (:func:`atlas_dataset`).
    computed : int              designs computed in this run.
    reused : int                designs read from the cache.
    chunks : int                chunks (Dask tasks) computed in this run.
    rejected : tuple of str     corrupt cache files found, deleted and recomputed.
    cache : Path or None        the cache folder.
    seconds : float             wall-clock time of the computation, from the first task submitted
                                to the last result (cluster start and shutdown excluded), s.
    """

    dataset: object
    computed: int
    reused: int
    chunks: int
    rejected: tuple
    cache: Path | None
    seconds: float = 0.0


def default_cache(out) -> Path:
    """The default cache root of an atlas written to ``out``: ``.prr3-atlas-cache`` beside it."""
    return Path(out).resolve().parent / ".prr3-atlas-cache"


def _chunks(todo: np.ndarray, size: int) -> list:
    """Consecutive runs of at most ``size`` design numbers of ``todo`` (sorted)."""
    return [todo[i:i + size] for i in range(0, todo.size, size)]


def _warm(spec: AtlasSpec) -> None:
    """Compile or load this architecture's kernels in this process (one index on a 2 x 2 grid)."""
    d = spec.design(0)
    w = get_arch(spec.arch).extent(d)
    design_index(d, modes=spec.modes[:1], step=w, n_theta=8)


def run_atlas(spec: AtlasSpec, workers: int | None = None, scheduler: str | None = None,
              processes: bool = True, threads: int | None = None, cache=None, chunk: int | None = None,
              progress: bool = False) -> AtlasRun:
    """Compute an atlas on Dask, reusing and filling a chunk cache.

    Parameters
    ----------
    spec : AtlasSpec
    workers : int, optional
        Worker processes of the local cluster (default: the cores of this machine).
    scheduler : str, optional
        Address of an existing Dask scheduler (``tcp://HOST:PORT``) instead of a local cluster.
    processes : bool
        Local cluster of processes (default) or of threads in this process.
    threads : int, optional
        numba threads per worker (default: cores // workers on a local process cluster;
        the workers' own setting otherwise).
    cache : path or None
        Cache root; the chunk files go in ``cache / key[:16]``.  None: no cache.
    chunk : int, optional
        Designs per chunk (default: up to :data:`MAX_CHUNK`, at least 8 chunks per worker).
    progress : bool
        Progress bar on stderr (designs done, rate, time left).

    Returns
    -------
    AtlasRun
    """
    from .cluster import dask_client, numba_threads_for
    n_values = len(spec.modes) * len(VALUES)
    key = spec.key()
    store = ChunkCache(Path(cache) / key[:16], key, spec.n_designs, n_values) if cache is not None else None
    if store is not None:
        got = store.load()
        values, done, rejected = got.values, got.done, got.rejected
    else:
        values = np.full((spec.n_designs, n_values), np.nan)
        done = np.zeros(spec.n_designs, dtype=bool)
        rejected = ()
    if scheduler is None and processes and workers is not None:
        from .cluster import cores
        checks.local_workers("workers", workers, cores())  # before any process starts
    reused = int(done.sum())
    todo = np.flatnonzero(~done)
    n_chunks, seconds = 0, 0.0
    if todo.size:
        if scheduler is None and processes:
            _warm(spec)  # compile here once, if need be, so that the worker processes load numba's cache
            if threads is None:
                from .cluster import cores
                threads = numba_threads_for(cores() if workers is None else workers)
        with dask_client(workers=workers, scheduler=scheduler, processes=processes) as client:
            from dask.distributed import as_completed
            n_workers = max(1, len(client.scheduler_info().get("workers", {})) or (workers or 1))
            size = chunk or max(1, min(MAX_CHUNK, todo.size // (8 * n_workers)))
            client.run(_warm, spec)  # every worker imports prr3 and loads the kernels before the clock starts
            t0 = time.perf_counter()
            futures, index_of = [], {}
            for idx in _chunks(todo, size):
                f = client.submit(compute_chunk, spec.arch, [spec.parameters(i) for i in idx], spec.modes,
                                  spec.step, spec.n_theta, threads, pure=False,
                                  key=f"atlas-{key[:12]}-{int(idx[0])}-{int(idx[-1])}")
                futures.append(f)
                index_of[f.key] = idx
            bar = None
            if progress:  # started once the cluster is up, so that the rate is that of the computation
                from tqdm import tqdm
                bar = tqdm(total=spec.n_designs, initial=reused, unit="design", desc=f"atlas {spec.arch}",
                           file=sys.stderr, smoothing=0.1, dynamic_ncols=True)
            try:
                for f in as_completed(futures):
                    idx = index_of[f.key]
                    rows = f.result()
                    f.release()
                    values[idx] = rows
                    done[idx] = True
                    if store is not None:
                        store.save(idx, rows)
                    n_chunks += 1
                    if bar is not None:
                        bar.update(idx.size)
            finally:
                if bar is not None:
                    bar.close()
            seconds = time.perf_counter() - t0
    return AtlasRun(dataset=atlas_dataset(spec, values), computed=int(todo.size), reused=reused,
                    chunks=n_chunks, rejected=rejected,
                    cache=None if store is None else store.folder, seconds=seconds)
