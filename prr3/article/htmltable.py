"""The tables of ``figures/table*.csv`` as HTML tables of the article."""
from __future__ import annotations

import csv
import html
import io
import re
from pathlib import Path

__all__ = ["table_html", "table_note"]


_COLUMN = {"mode": "working mode", "matrix": "matrix", "paper": "paper", "paper_protocol": "paper protocol",
           "exact": "exact"}
_CELL = {"A_bar": "1/κ(<b>Ā</b>)", "B": "1/κ(<b>B</b>)", "K_bar": "1/κ(<b>K̄</b>)"}


def table_html(csv_text: str, anchor: str = "", caption: str = "") -> str | None:
    """A CSV table (first row the header) as an HTML ``<table class="data">``; None if it is empty."""
    rows = [r for r in csv.reader(io.StringIO(csv_text)) if r]
    if not rows:
        return None
    head, body = rows[0], rows[1:]
    ident = f' id="{anchor}"' if anchor else ""
    out = [f'<table class="data"{ident}>']
    if caption:
        out.append(f"<caption>{caption}</caption>")
    out.append("<thead><tr>" + "".join(f"<th>{_COLUMN.get(h, html.escape(h.replace('_', ' ')))}</th>"
                                       for h in head) + "</tr></thead><tbody>")
    for r in body:
        cells = []
        for v in r:
            num = re.fullmatch(r"[+\-]?(\d+\.?\d*|\.\d+)(e[+\-]?\d+)?", v.strip(), re.I) is not None
            cells.append(f'<td class="{"num" if num else "txt"}">{_CELL.get(v, html.escape(v))}</td>')
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</tbody></table>")
    return "\n".join(out)


def table_note(md_path: Path) -> str:
    """The prose lines of a ``tableN.md`` (its table rows dropped)."""
    if not md_path.is_file():
        return ""
    lines = [ln.strip() for ln in md_path.read_text(encoding="utf-8").splitlines()]
    return " ".join(ln for ln in lines if ln and not ln.startswith("|"))
