"""Numeric columns of a CSV file, row by row: the one reader of the path and pose files.

The header names the columns (any order, any case, other columns ignored); blank
lines are skipped.  Values are read into a flat array of doubles (8 bytes a value,
not a Python list of lists), so that the memory of a long file is that of its numbers.
"""
from __future__ import annotations

import math
from array import array

import numpy as np

__all__ = ["read_columns"]


def read_columns(name: str, reader, required: tuple, optional: tuple = (), *, min_rows: int = 1,
                 max_rows: int | None = None, expected: str = "", what: str = "rows",
                 too_few: str = "") -> np.ndarray:
    """Read the columns ``required + optional`` of a CSV ``reader`` into an (n, k) float array.

    Parameters
    ----------
    name : str          the file's name, for messages (``"<stdin>"`` for standard input).
    reader              a :func:`csv.reader`.
    required : tuple    column names that must be in the header and have a number in every row.
    optional : tuple    column names that may be absent or empty (NaN then).
    min_rows : int      fewer rows is an error.
    max_rows : int      more rows is an error, raised as soon as the row after the last allowed is read.
    expected : str      how the header should read, for the message of an empty file.
    what : str          what the rows are ("poses"), for messages.
    too_few : str       the message for too few rows (default: "at least N rows of ... are needed").

    Raises
    ------
    ValueError
        One line naming the file and the line: an empty file, a missing column, a row with too
        few values, text or a non-finite value where a number is expected, too few or too many rows.
    """
    cols_wanted = tuple(required) + tuple(optional)
    header = None
    line = 0
    for row in reader:
        line = reader.line_num
        if any(cell.strip() for cell in row):
            header = row
            break
    if header is None:
        raise ValueError(f"{name}: empty file; expected a header line {expected} and at least {min_rows} "
                         f"row{'s' if min_rows != 1 else ''}")
    cols = [h.strip().lower() for h in header]
    missing = [c for c in required if c not in cols]
    if missing:
        raise ValueError(f"{name}, line {line}: the header must name the columns {', '.join(required)}; "
                         f"missing {', '.join(missing)} (got {','.join(h.strip() for h in header)})")
    where = [cols.index(c) if c in cols else -1 for c in cols_wanted]
    need = max(where[:len(required)])
    k = len(cols_wanted)
    out = array("d")
    n = 0
    for row in reader:
        if not any(cell.strip() for cell in row):
            continue
        line = reader.line_num
        if len(row) <= need:
            raise ValueError(f"{name}, line {line}: expected {len(cols)} values ({', '.join(required)}), "
                             f"got {len(row)}")
        n += 1
        if max_rows is not None and n > max_rows:
            raise ValueError(f"{name}, line {line}: more than {max_rows:.0e} {what}; at most {max_rows:.0e} "
                             "are read")
        for j, (cname, c) in enumerate(zip(cols_wanted, where)):
            cell = row[c].strip() if 0 <= c < len(row) else ""
            if j >= len(required) and not cell:
                out.append(math.nan)
                continue
            try:
                v = float(cell)
            except ValueError:
                raise ValueError(f"{name}, line {line}: {cname} must be a number, got {cell!r}") from None
            if not math.isfinite(v):
                raise ValueError(f"{name}, line {line}: {cname} must be finite, got {cell!r}")
            out.append(v)
    if n < min_rows:
        why = too_few or (f"at least {min_rows} row{'s' if min_rows != 1 else ''} of {','.join(required)} "
                          f"{'are' if min_rows != 1 else 'is'} needed")
        raise ValueError(f"{name}, line {line}: {why}, got {n}")
    return np.frombuffer(out, dtype=np.float64).reshape(-1, k).copy()
