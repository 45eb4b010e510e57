"""Atomic file writing: a reader never sees a half-written figure, table or notebook.

Everything the project writes to ``figures/``, ``notebooks/`` or a site goes
through :func:`atomic_path`: the content is written to a temporary file in the
destination folder, which is renamed onto the destination only once complete
(and removed if writing fails).
"""
from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

__all__ = ["atomic_path", "write_text_atomic"]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic_path(final):
    """Yield a temporary path beside ``final``; on success rename it onto ``final``.

    The folder is created if missing; the file gets the usual permissions
    (0666 less the umask), not mkstemp's 0600.  On any exception the
    temporary file is removed and ``final`` is left as it was.
    """
    final = Path(final)
    final.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{final.stem}.", suffix=final.suffix, dir=final.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, final)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_text_atomic(path, text: str) -> Path:
    """Write ``text`` (UTF-8, newlines as given) to ``path`` atomically; return the path."""
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8", newline="") as f:
            f.write(text)
    return Path(path)
