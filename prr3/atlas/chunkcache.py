"""A folder of finished atlas chunks: written atomically, verified on read.

A long sweep (:mod:`prr3.atlas`) keeps every finished chunk of designs in a
folder named after a key: the SHA-256 of everything that determines the numbers
(:func:`result_key`: architecture, every design's parameters, modes, step,
n_theta, prr3 version, the hash of prr3's numerical source and the numpy/numba
versions).  A different question, or different code, gets a different folder, so
a cache entry is never used for a result it does not belong to.

One file per chunk, ``chunk-FIRST-LAST.json``::

    {"format": 1, "key": "<64 hex>", "indices": [i, ...], "values": [["<float.hex>", ...], ...],
     "sha256": "<64 hex of the rest, canonical JSON>"}

``indices`` are flat design numbers (C order over the varied parameters) and
``values`` one row per design of ``n_values`` floats written with
:meth:`float.hex` (exact, NaN included).  A file is written to a temporary name
beside it and renamed (:func:`prr3.files.atomic_path`), so a killed writer leaves
either the whole file or none; a file that is truncated, edited, of another key or
of the wrong shape fails :meth:`ChunkCache.load`'s checks and is deleted, so
that its designs are computed again.
"""
from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..files import write_text_atomic

__all__ = ["FORMAT", "ChunkCache", "CacheContents", "result_key", "source_hash", "is_presentation"]

#: Version of the chunk file layout (part of every key).
FORMAT = 1

#: Parts of prr3 that do not change any number an atlas holds (drawing, notebooks, web,
#: command line): editing them keeps the caches valid.  Every other module is hashed, with
#: its path in the package, so that a module moved elsewhere changes the key too.
_PRESENTATION_LAYERS = frozenset({"cli", "plotting", "article", "explore"})
_PRESENTATION = frozenset({"__main__.py", "reproduce.py", "files.py", "checkout.py", "nbclean.py",
                           "atlas/pareto.py"})


def is_presentation(rel: str) -> bool:
    """Whether the module at ``rel`` (a path inside the package, e.g. ``"cli/atlas.py"``) is presentation."""
    return rel in _PRESENTATION or rel.split("/", 1)[0] in _PRESENTATION_LAYERS


def source_hash(root=None) -> str:
    """SHA-256 over the source of prr3's numerical modules (every ``prr3/**/*.py`` but presentation).

    ``root`` is the package folder (default: this installation's ``prr3/``).
    """
    root = Path(__file__).resolve().parent.parent if root is None else Path(root)
    h = hashlib.sha256()
    for p in sorted(root.rglob("*.py")):
        rel = p.relative_to(root).as_posix()
        if is_presentation(rel):
            continue
        h.update(rel.encode() + b"\0" + p.read_bytes() + b"\0")
    return h.hexdigest()


def _canonical(obj) -> bytes:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False).encode()


def result_key(**fields) -> str:
    """SHA-256 of the canonical JSON of ``fields`` plus the format, versions and source hash.

    Floats in ``fields`` must be given as :meth:`float.hex` strings (exact); lists,
    strings, ints and dicts as they are.
    """
    import numba

    from .._version import __version__
    full = dict(fields, format=FORMAT, prr3=__version__, source=source_hash(),
                numpy=np.__version__, numba=numba.__version__)
    return hashlib.sha256(_canonical(full)).hexdigest()


@dataclass(frozen=True)
class CacheContents:
    """What :meth:`ChunkCache.load` found.

    Attributes
    ----------
    values : ndarray (n_designs, n_values)  finished rows; NaN rows where ``done`` is False.
    done : ndarray of bool (n_designs,)     designs whose values came from a valid file.
    files : tuple of str                    names of the valid files read.
    rejected : tuple of str                 names of the files found corrupt (and deleted).
    """

    values: np.ndarray
    done: np.ndarray
    files: tuple
    rejected: tuple


class ChunkCache:
    """The chunk files of one result key in ``folder``.

    Parameters
    ----------
    folder : path
        Created on the first :meth:`save`.
    key : str
        :func:`result_key` of the sweep.
    n_designs, n_values : int
        Number of designs in the sweep and of floats per design.
    """

    def __init__(self, folder, key: str, n_designs: int, n_values: int):
        self.folder = Path(folder)
        self.key = key
        self.n_designs = int(n_designs)
        self.n_values = int(n_values)

    def _name(self, indices) -> str:
        return f"chunk-{int(indices[0]):07d}-{int(indices[-1]):07d}.json"

    def save(self, indices, values) -> Path:
        """Write one finished chunk atomically: design numbers ``indices`` (k,), ``values`` (k, n_values)."""
        indices = [int(i) for i in indices]
        values = np.asarray(values, dtype=np.float64).reshape(len(indices), self.n_values)
        body = {"format": FORMAT, "key": self.key, "indices": indices,
                "values": [[float(v).hex() for v in row] for row in values]}
        body["sha256"] = hashlib.sha256(_canonical(body)).hexdigest()
        return write_text_atomic(self.folder / self._name(indices), json.dumps(body) + "\n")

    def _read(self, path: Path):
        """``(indices, values)`` of a valid file, else None (unreadable, wrong checksum, key or shape)."""
        try:
            body = json.loads(path.read_text(encoding="utf-8"))
            digest = body.pop("sha256")
            if hashlib.sha256(_canonical(body)).hexdigest() != digest:
                return None
            if body["format"] != FORMAT or body["key"] != self.key:
                return None
            idx = np.array(body["indices"], dtype=np.int64)
            vals = np.array([[float.fromhex(v) for v in row] for row in body["values"]], dtype=np.float64)
        except (OSError, ValueError, KeyError, TypeError, AttributeError):
            return None
        if (idx.ndim != 1 or idx.size == 0 or vals.shape != (idx.size, self.n_values)
                or idx.min() < 0 or idx.max() >= self.n_designs or np.unique(idx).size != idx.size
                or path.name != self._name(idx)):
            return None
        return idx, vals

    def load(self) -> CacheContents:
        """Read every chunk file; delete those that fail verification (their designs are redone)."""
        values = np.full((self.n_designs, self.n_values), np.nan)
        done = np.zeros(self.n_designs, dtype=bool)
        files, rejected = [], []
        if self.folder.is_dir():
            for path in sorted(self.folder.glob("chunk-*.json")):
                got = self._read(path)
                if got is None:
                    rejected.append(path.name)
                    try:
                        os.unlink(path)
                    except OSError:
                        pass
                    continue
                idx, vals = got
                new = ~done[idx]  # chunks of another chunking may overlap: the values are the same
                values[idx[new]] = vals[new]
                done[idx] = True
                files.append(path.name)
        return CacheContents(values=values, done=done, files=tuple(files), rejected=tuple(rejected))
