"""The Dask cluster an atlas runs on: a local one started for the run, or an existing one.

:func:`dask_client` is a context manager yielding a ``dask.distributed.Client``:

* ``scheduler=None``: a ``LocalCluster`` of ``workers`` worker processes, one task
  thread each, started here and shut down on exit (also on an exception or Ctrl-C);
* ``scheduler="tcp://HOST:PORT"``: an existing cluster (``dask scheduler`` and
  ``dask worker``, dask-jobqueue on an HPC site, Kubernetes, ...), left running.

Each task sets the number of numba threads of the worker it runs on
(:func:`numba_threads_for`): a local cluster of K workers on C cores gives each
max(1, C // K) threads so that the cores are used without oversubscription.
"""
from __future__ import annotations

import logging
import os
from contextlib import contextmanager

__all__ = ["cores", "numba_threads_for", "dask_client"]


def cores() -> int:
    """CPU cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def numba_threads_for(workers: int) -> int:
    """numba threads per worker of a local cluster of ``workers`` processes."""
    return max(1, cores() // max(1, int(workers)))


@contextmanager
def dask_client(workers: int | None = None, scheduler: str | None = None, processes: bool = True):
    """A ``dask.distributed.Client`` for the duration of the ``with`` block.

    Parameters
    ----------
    workers : int, optional
        Worker processes of the local cluster (default: :func:`cores`).  Ignored with ``scheduler``.
    scheduler : str, optional
        Address of an existing scheduler, e.g. ``"tcp://127.0.0.1:8786"``.
    processes : bool
        Local cluster only: worker processes (default), or one worker thread in this
        process (``False``: starts in a fraction of a second and reuses the kernels
        already loaded here; the notebooks use it; ``workers`` is then ignored).
    """
    from dask.distributed import Client, LocalCluster
    if scheduler is not None:
        client = Client(scheduler, timeout="30s")
        try:
            yield client
        finally:
            client.close()
        return
    # threads of this process: one worker thread, so that two compiled parallel kernels never run at once
    n = 1 if not processes else cores() if workers is None else int(workers)
    # no dashboard; the scheduler's HTTP server (health checks) on a free loopback port, not 8787,
    # which another cluster on the machine may hold
    where = {"host": "127.0.0.1"} if processes else {}  # worker processes talk over loopback TCP only
    import dask
    # the compiled kernels hold the GIL for a whole chunk: on a busy machine that can exceed the
    # 3 s after which the event loop logs "unresponsive" on stderr, which is expected here
    with dask.config.set({"distributed.admin.tick.limit": "1h"}):
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=processes, dashboard_address=None,
                               silence_logs=logging.ERROR, **where,
                               scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"})
        try:
            client = Client(cluster)
            try:
                yield client
            finally:
                client.close()
        finally:
            cluster.close()
