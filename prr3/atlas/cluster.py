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

import asyncio
import logging
import os
import socket
from contextlib import contextmanager, nullcontext

__all__ = ["cores", "numba_threads_for", "check_scheduler", "dask_client", "SCHEDULER_TIMEOUT"]

#: seconds a scheduler address has to accept a connection and to answer as a Dask scheduler
SCHEDULER_TIMEOUT = 5.0


def cores() -> int:
    """CPU cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def numba_threads_for(workers: int) -> int:
    """numba threads per worker of a local cluster of ``workers`` processes."""
    return max(1, cores() // max(1, int(workers)))


async def _identity(address: str, timeout: float):
    from distributed.comm import connect
    comm = await asyncio.wait_for(connect(address, timeout=timeout), timeout)
    try:
        await asyncio.wait_for(comm.write({"op": "identity", "reply": True}), timeout)
        return await asyncio.wait_for(comm.read(), timeout)
    finally:
        comm.abort()


def check_scheduler(address: str, name: str = "scheduler", timeout: float | None = None) -> str:
    """Check, within seconds, that a Dask scheduler answers at ``address``; return the address.

    Dask's own connect timeout does not cover its handshake: a port that accepts and then
    says nothing would hang the client, and a server of another kind (HTTP, SSH) answers with
    bytes that Dask reads as an absurd frame length (a MemoryError, "out of memory").  So: a
    plain TCP connection first (refused, unknown host or nothing there), then Dask's identity
    request, both bounded by ``timeout`` seconds (default :data:`SCHEDULER_TIMEOUT`).

    Raises
    ------
    ValueError
        One line naming ``name``, the address and what was found there.
    """
    from distributed.comm import get_address_host_port
    timeout = SCHEDULER_TIMEOUT if timeout is None else float(timeout)
    where = f"{name} {address}"
    try:
        host, port = get_address_host_port(address)
    except (ValueError, TypeError) as e:
        raise ValueError(f"{where}: not a scheduler address such as tcp://127.0.0.1:8786 ({e})") from None
    try:
        with socket.create_connection((host, port), timeout=timeout):
            pass
    except ConnectionRefusedError:
        raise ValueError(f"{where}: connection refused (no scheduler listens there)") from None
    except socket.gaierror as e:
        raise ValueError(f"{where}: unknown host {host!r} ({e.strerror or e})") from None
    except (socket.timeout, TimeoutError):
        raise ValueError(f"{where}: nothing answers within {timeout:g} s") from None
    except OSError as e:
        raise ValueError(f"{where}: cannot connect ({e.strerror or e})") from None
    try:
        reply = asyncio.run(_identity(address, timeout))
    except (asyncio.TimeoutError, TimeoutError):
        raise ValueError(f"{where}: accepts connections but does not answer as a Dask scheduler "
                         f"within {timeout:g} s") from None
    except Exception:  # noqa: BLE001 - whatever another kind of server's bytes make Dask raise
        reply = None
    if not (isinstance(reply, dict) and reply.get("type") == "Scheduler"):
        raise ValueError(f"{where}: answers, but not as a Dask scheduler (another kind of server?)")
    return address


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
        check_scheduler(scheduler)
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
    from .childstderr import worker_stderr_filtered
    quiet = worker_stderr_filtered() if processes else nullcontext()  # Ctrl-C: no worker tracebacks
    with quiet, dask.config.set({"distributed.admin.tick.limit": "1h"}):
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
