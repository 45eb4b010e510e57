"""The standard error of a local cluster's worker processes: forwarded, and dropped after Ctrl-C.

A terminal's Ctrl-C sends SIGINT to the whole process group: the atlas command, which
stops with one line (exit status 130), and every Dask worker process, each of which
prints a traceback as it dies.  Masking or ignoring SIGINT in the workers does not
help (Dask's processes reset their signal handling, and an ignored SIGINT would leave
them running), so their output is filtered instead: while a local cluster runs, file
descriptor 2, which the worker processes inherit, is a pipe that a thread of this
process copies to the real standard error half a second late; on SIGINT, SIGTERM or
SIGHUP to this process whatever the workers write is dropped.  This process's own
Python ``sys.stderr`` writes straight to the real standard error (its messages and
progress bars are not delayed).  After an interruption the loggers of asyncio and Dask are
silenced too, for the rest of the process: a half-started cluster's tasks, collected as the
command exits, would log "Task exception was never retrieved" with the tracebacks of its
workers' failed start.
"""
from __future__ import annotations

import collections
import logging
import os
import select
import signal
import sys
import threading
import time
from contextlib import contextmanager

__all__ = ["worker_stderr_filtered", "DELAY"]

#: seconds the workers' output is held before it is forwarded (a Ctrl-C within it drops it)
DELAY = 0.5

_SIGNALS = ("SIGINT", "SIGTERM", "SIGHUP")
_LOGGERS = ("asyncio", "distributed", "tornado")


def _interrupted(state):
    state["drop"] = True  # the workers got the signal too: what they print now is their dying
    for name in _LOGGERS:
        logging.getLogger(name).setLevel(logging.CRITICAL + 1)


@contextmanager
def worker_stderr_filtered():
    """Within the block, child processes started here write their stderr through the filter.

    Only the main thread can watch signals; elsewhere (and where file descriptors cannot be
    duplicated) the block runs unfiltered.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    try:
        sys.stderr.flush()
        real = os.dup(2)
    except (OSError, ValueError, AttributeError):
        yield
        return
    r, w = os.pipe()
    os.dup2(w, 2)
    os.close(w)
    state = {"drop": False, "stop": False}
    saved_stderr = sys.stderr
    own = open(real, "w", buffering=1, closefd=False, encoding=getattr(saved_stderr, "encoding", None) or "utf-8",
               errors="backslashreplace")
    sys.stderr = own

    def pump():
        pending = collections.deque()
        eof = False
        while True:
            ready = select.select([r], [], [], 0.05)[0] if not eof else []
            if ready:
                data = os.read(r, 65536)
                if data:
                    pending.append((time.monotonic(), data))
                else:
                    eof = True
            now = time.monotonic()
            while pending and (state["stop"] or now - pending[0][0] >= DELAY):
                data = pending.popleft()[1]
                if not state["drop"]:
                    try:
                        os.write(real, data)
                    except OSError:
                        pass
            if state["stop"] and not ready:
                return

    old = {}
    for name in _SIGNALS:
        sig = getattr(signal, name, None)
        prev = signal.getsignal(sig) if sig is not None else None
        if prev is None or prev is signal.SIG_IGN:
            continue
        old[sig] = prev

        def handler(signum, frame, prev=prev):
            _interrupted(state)
            if callable(prev):
                return prev(signum, frame)
            if prev == signal.SIG_DFL:
                signal.signal(signum, signal.SIG_DFL)
                os.kill(os.getpid(), signum)
            return None
        signal.signal(sig, handler)
    thread = threading.Thread(target=pump, name="prr3-worker-stderr", daemon=True)
    thread.start()
    try:
        yield
    except BaseException as e:
        if isinstance(e, KeyboardInterrupt) or type(e).__name__ == "Interrupted":
            _interrupted(state)
        raise
    finally:
        for sig, prev in old.items():
            signal.signal(sig, prev)
        state["stop"] = True
        thread.join(2.0)
        own.flush()
        sys.stderr = saved_stderr
        os.dup2(real, 2)
        own.close()
        os.close(real)
        os.close(r)
