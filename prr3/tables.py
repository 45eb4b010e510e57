"""Result tables as Markdown pipe tables: aligned text in a notebook, a table in the article.

The cells are strings the caller formats (digits and units are the caller's choice);
:func:`markdown_table` only lays them out, with **tabulate**'s ``pipe`` format, so that a
notebook prints readable columns and the article's converter
(:mod:`prr3.article`) turns the printed block into an HTML table.
"""
from __future__ import annotations

from typing import Sequence

__all__ = ["markdown_table"]


def markdown_table(rows: Sequence[Sequence], headers: Sequence[str], align: Sequence[str] | None = None) -> str:
    """A Markdown pipe table of ``rows`` under ``headers``.

    Parameters
    ----------
    rows : sequence of rows, each a sequence of cells (formatted strings; other values are
           shown with ``str``, never re-parsed as numbers).
    headers : sequence of str   one per column.
    align : sequence of {"left", "right", "center"}, optional   per column (default: right).

    Returns
    -------
    str   the table's lines, joined by newlines (no trailing newline).
    """
    from tabulate import tabulate  # imported here: only notebooks and the article's runs need it
    headers = [str(h) for h in headers]
    align = tuple(align) if align is not None else ("right",) * len(headers)
    if len(align) != len(headers):
        raise ValueError(f"align must name one alignment per column ({len(headers)}), got {len(align)}")
    for k, r in enumerate(rows):
        if len(r) != len(headers):
            raise ValueError(f"row {k} has {len(r)} cells, the headers {len(headers)}")
    return tabulate([[str(c) for c in r] for r in rows], headers=headers, tablefmt="pipe",
                    disable_numparse=True, colalign=align)
