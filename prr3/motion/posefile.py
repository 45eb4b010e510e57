"""A batch of poses from a CSV file or standard input (``pose --csv``).

The header names ``x`` and ``y`` (mm) and, optionally, ``theta`` (rad) and ``mode``;
other columns are ignored.  An empty theta cell asks for the best over theta; a row
without a mode takes the command's ``--mode``.  Every row is checked with the limits
of :mod:`prr3.checks` before any is computed.
"""
from __future__ import annotations

import csv
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import checks
from .csvrows import read_columns

__all__ = ["PoseRows", "read_pose_csv"]


@dataclass(frozen=True)
class PoseRows:
    """The rows of a pose file, shape (n,) each: x, y (mm), theta (rad, NaN: best over theta), mode."""

    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    mode: np.ndarray

    @property
    def size(self) -> int:
        return int(self.x.size)


def _rows(name, f, arch, mode) -> PoseRows:
    a = read_columns(name, csv.reader(f), ("x", "y"), ("theta", "mode"), min_rows=1,
                     max_rows=checks.POSE_ROWS_MAX, expected="x,y[,theta][,mode]", what="poses")
    x, y, theta, md = a.T
    for col, v in (("x", x), ("y", y)):
        bad = np.flatnonzero(np.abs(v) > checks.COORDINATE_MAX)
        if bad.size:
            raise ValueError(f"{name}, pose {bad[0] + 1}: {col} must be a coordinate in mm, "
                             f"|{col}| <= {checks.COORDINATE_MAX:g}, got {float(v[bad[0]])!r}")
    given = np.isfinite(theta)
    theta = theta.copy()
    theta[given] = checks.angle("theta", theta[given])
    empty = np.isnan(md)
    if empty.any():
        if mode is None:
            raise ValueError(f"{name}, pose {np.flatnonzero(empty)[0] + 1}: no mode; give the file a mode column "
                             "or the command --mode")
        md = np.where(empty, float(mode), md)
    for j in np.flatnonzero(~np.isin(md, arch.modes)):
        v = float(md[j])
        try:
            arch.check_mode(int(v) if v.is_integer() else v)
        except ValueError as e:
            raise ValueError(f"{name}, pose {j + 1}: {e}") from None
    return PoseRows(x=x.copy(), y=y.copy(), theta=theta, mode=md.astype(np.int64))


def read_pose_csv(source, arch, mode: int | None = None) -> PoseRows:
    """Read and check a batch of poses for the architecture ``arch``.

    Parameters
    ----------
    source : str or path   a CSV file, or ``"-"`` for standard input.
    arch : Architecture    whose working modes the ``mode`` values must be.
    mode : int, optional   the mode of rows that name none.

    Raises
    ------
    ValueError
        One line naming the file and the line or pose (the n-th data row): see
        :func:`prr3.motion.csvrows.read_columns`, a coordinate beyond
        :data:`prr3.checks.COORDINATE_MAX`, a mode the architecture does not have, more
        than :data:`prr3.checks.POSE_ROWS_MAX` rows.
    """
    if str(source) == "-":
        return _rows("<stdin>", sys.stdin, arch, mode)
    name = str(source)
    try:
        with open(Path(source), encoding="utf-8-sig", newline="") as f:
            return _rows(name, f, arch, mode)
    except OSError as e:
        raise ValueError(f"{name}: cannot read the pose file ({e.strerror or e})") from None
    except UnicodeDecodeError:
        raise ValueError(f"{name}: not a UTF-8 text file") from None
