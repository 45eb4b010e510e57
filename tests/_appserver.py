"""Starting ``python -m prr3 app`` for a browser (tests/test_app.py, ``benchmarks/explorer.py --browser``):
a free port, and waiting until Voilà answers on it."""
from __future__ import annotations

import socket
import time
import urllib.error
import urllib.request


def free_port() -> int:
    """A TCP port of 127.0.0.1 that nothing listens on now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_until_serving(url: str, proc, timeout: float = 120.0) -> None:
    """Return once the server at ``url`` answers HTTP; RuntimeError if ``proc`` exits first or
    ``timeout`` seconds pass (the probe asks for a page that does not exist: any answer will do)."""
    deadline = time.monotonic() + timeout
    while True:
        try:
            with urllib.request.urlopen(url + "voila/api/shutdown/none", timeout=2):
                return
        except urllib.error.HTTPError:
            return
        except OSError:
            if proc.poll() is not None:
                raise RuntimeError(f"prr3 app exited {proc.returncode}") from None
            if time.monotonic() > deadline:
                raise RuntimeError(f"prr3 app did not answer within {timeout:g} s") from None
            time.sleep(0.3)
