"""A design atlas: the global conditioning index over a sweep of design parameters, on Dask.

The paper proposes its loci "as a global performance index when we study the
optimum design of this kind of manipulators".  An atlas is that study: one or two
design parameters of an architecture are swept over evenly spaced values, the
others held fixed, and every design point is the index of that design
(:func:`prr3.analysis.index.design_index`: for each working mode the mean exact best 1/kappa
over theta of A_bar, B and K_bar over the reachable cell centres, and the area of that
region), so that a point of the atlas equals ``python -m prr3 index`` with the same
options.

* :func:`atlas_spec` validates the whole sweep before any work: unknown parameter
  names, NUM < 1, START > STOP, and every design of the sweep is constructed and its
  index arguments checked, so a range that makes some design invalid (e.g.
  rho_min >= rho_max) is refused, naming it.
* :func:`run_atlas` runs the designs not yet in the chunk cache (:mod:`prr3.atlas.chunkcache`)
  as Dask tasks, chunks of consecutive designs, on a local cluster started for the
  run or an existing one (:mod:`prr3.atlas.cluster`), writing each finished chunk to the
  cache as it arrives; results are placed by design number, so the output does not
  depend on the number of workers, the chunking or the order in which chunks finish.
* :func:`atlas_dataset` gives the ``xarray.Dataset`` (dims mode x the varied
  parameters; A_bar, B, K_bar, area) and :func:`write_atlas` writes it as netCDF 3
  (scipy's writer: no compiled library) atomically; same numbers give the same bytes.
"""
from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..arch import get as get_arch
from .chunkcache import ChunkCache, result_key, source_hash
from ..analysis.index import check_arguments, design_index

__all__ = ["VALUES", "Axis", "AtlasSpec", "AtlasRun", "atlas_spec", "run_atlas", "atlas_dataset",
           "write_atlas", "read_atlas", "compute_chunk", "option_name", "MAX_DESIGNS"]

#: The quantities of a design point, per mode: three global indices and the area (mm^2).
VALUES = ("A_bar", "B", "K_bar", "area")
#: Largest number of designs in one atlas.
MAX_DESIGNS = 1_000_000
#: Largest number of designs per chunk chosen automatically (a chunk is one Dask task and one cache file).
MAX_CHUNK = 16


def option_name(name: str) -> str:
    """A design parameter as the command line spells it (``rho_max`` -> ``rho-max``)."""
    return name.replace("_", "-")


@dataclass(frozen=True)
class Axis:
    """One swept design parameter: ``num`` evenly spaced values from ``start`` to ``stop`` (mm)."""

    name: str
    start: float
    stop: float
    num: int

    @property
    def values(self) -> np.ndarray:
        """The values, shape (num,), mm (``numpy.linspace``: ends exact)."""
        return np.linspace(self.start, self.stop, self.num)


@dataclass(frozen=True)
class AtlasSpec:
    """A validated sweep; build it with :func:`atlas_spec`.

    Attributes
    ----------
    arch : str                  architecture name.
    fixed : tuple of (str, float or None)
                                every parameter that is not swept, in the design's order
                                (``("L", None)``: L = sqrt(2) r of each design).
    axes : tuple of Axis        the swept parameters (1 or 2), in the order given.
    modes : tuple of int        working modes.
    step : float                grid step of the index, mm.
    n_theta : int               coarse theta samples of the exact optimiser.
    """

    arch: str
    fixed: tuple
    axes: tuple
    modes: tuple
    step: float
    n_theta: int

    @property
    def shape(self) -> tuple:
        """Number of values of each swept parameter."""
        return tuple(a.num for a in self.axes)

    @property
    def n_designs(self) -> int:
        """Number of design points."""
        return int(np.prod(self.shape))

    def parameters(self, i: int) -> dict:
        """Keyword arguments of design number ``i`` (C order over the axes)."""
        kw = dict(self.fixed)
        for a, j in zip(self.axes, np.unravel_index(int(i), self.shape)):
            kw[a.name] = float(a.values[j])
        return kw

    def design(self, i: int):
        """Design number ``i``."""
        return get_arch(self.arch).design(**self.parameters(i))

    def key(self) -> str:
        """The cache key: SHA-256 of everything that determines the result (see :mod:`prr3.atlas.chunkcache`)."""
        hexf = lambda v: None if v is None else float(v).hex()
        return result_key(kind="atlas", arch=self.arch, fixed=[[n, hexf(v)] for n, v in self.fixed],
                          axes=[[a.name, hexf(a.start), hexf(a.stop), a.num] for a in self.axes],
                          modes=list(self.modes), step=hexf(self.step), n_theta=self.n_theta, values=list(VALUES))


def _number(what, v) -> float:
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a finite number, got {v!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{what} must be a finite number, got {v!r}")
    return x


def atlas_spec(arch: str = "3-PRR", vary=(), fixed=None, modes=None, step: float = 5.0,
               n_theta: int = 360) -> AtlasSpec:
    """Validate a sweep: every design of it is constructed and its index arguments checked.

    Parameters
    ----------
    arch : str
        Architecture (``prr3.arch.names()``).
    vary : sequence of (name, start, stop, num)
        One or two swept parameters: name as the design spells it or as the command line
        does (``"rho_max"`` or ``"rho-max"``), ``start <= stop`` (mm), ``num >= 1`` values
        (``num == 1`` needs ``start == stop``).
    fixed : dict, optional
        Values of other parameters (mm); the rest take the architecture's defaults
        (L: sqrt(2) r of each design).
    modes : sequence of int, optional
        Working modes (default: all of the architecture's).
    step : float
        Grid step of the index, mm.
    n_theta : int
        Coarse theta samples of the exact optimiser.

    Returns
    -------
    AtlasSpec

    Raises
    ------
    ValueError
        One line naming the bad input (the parameter, and for an invalid design its values).
    """
    A = get_arch(arch)
    params = A.parameters
    opts = " ".join(option_name(n) for n in params)
    vary = list(vary)
    if not 1 <= len(vary) <= 2:
        raise ValueError(f"vary: give one or two design parameters to sweep, got {len(vary)}")
    axes = []
    for v in vary:
        if len(v) != 4:
            raise ValueError(f"vary: expected NAME START STOP NUM, got {' '.join(map(str, v))!r}")
        name, start, stop, num = v
        n = str(name).replace("-", "_")
        if n not in params:
            raise ValueError(f"vary: {name!r} is not a design parameter of the {A.name} (its parameters: {opts})")
        if any(a.name == n for a in axes):
            raise ValueError(f"vary: {option_name(n)} is given twice")
        what = f"vary {option_name(n)}"
        start, stop = _number(f"{what}: START", start), _number(f"{what}: STOP", stop)
        try:
            num_i = int(num)
        except (TypeError, ValueError):
            raise ValueError(f"{what}: NUM must be an integer >= 1, got {num!r}") from None
        if str(num).strip() != str(num_i) and num != num_i:
            raise ValueError(f"{what}: NUM must be an integer >= 1, got {num!r}")
        if num_i < 1:
            raise ValueError(f"{what}: NUM must be an integer >= 1, got {num_i}")
        if start > stop:
            raise ValueError(f"{what}: START must be <= STOP, got START={start:g} > STOP={stop:g}")
        if num_i == 1 and start != stop:
            raise ValueError(f"{what}: NUM=1 needs START == STOP, got {start:g} and {stop:g}")
        axes.append(Axis(n, start, stop, num_i))
    if modes is not None:
        modes = tuple(int(m) for m in np.atleast_1d(A.check_mode(modes)))
    fixed = dict(fixed or {})
    for n in fixed:
        if n not in params:
            raise ValueError(f"{option_name(n)} is not a design parameter of the {A.name} (its parameters: {opts})")
        if any(a.name == n for a in axes):
            raise ValueError(f"{option_name(n)} is both fixed and swept (--vary {option_name(n)})")
    kw = A.defaults()
    kw.update({n: (None if v is None else float(v)) for n, v in fixed.items()})
    fixed_t = tuple((n, kw[n]) for n in params if all(a.name != n for a in axes))
    n_designs = int(np.prod([a.num for a in axes]))
    if n_designs > MAX_DESIGNS:
        raise ValueError(f"vary: {n_designs} designs; an atlas holds at most {MAX_DESIGNS}")
    spec = AtlasSpec(arch=A.name, fixed=fixed_t, axes=tuple(axes), modes=(), step=0.0, n_theta=0)
    checked = None
    for i in range(n_designs):
        p = spec.parameters(i)
        try:
            d = A.design(**p)
            got = check_arguments(d, modes, step, n_theta)
        except ValueError as e:
            at = ", ".join(f"{option_name(a.name)}={p[a.name]:g}" for a in axes)
            raise ValueError(f"the {A.name} design at {at} is invalid: {str(e).splitlines()[0]}") from None
        checked = checked or got
    modes, step, n_theta = checked
    return AtlasSpec(arch=A.name, fixed=fixed_t, axes=tuple(axes), modes=modes, step=step, n_theta=n_theta)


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
        r = design_index(A.design(**kw), modes=modes, step=step, n_theta=n_theta)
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
        the string ``"sqrt(2) r"`` when it follows r), step (mm), n_theta, the varied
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
        attrs[n] = "sqrt(2) r" if val is None else float(val)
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
