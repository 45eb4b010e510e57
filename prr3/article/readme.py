"""What the article reads from the README: its figure table and its sections.

The figure table's rows name their files as ```figures/NAME.ext``` and their notebook
as ```notebooks/NN_x.ipynb``` (see tests/test_figures.py).
"""
from __future__ import annotations

import re
from pathlib import Path

__all__ = ["readme_figure_table", "readme_section", "figure_descriptions"]


_ROW = re.compile(r"^\|(.*)\|\s*$")
_FILE = re.compile(r"`figures/([A-Za-z0-9_.\-]+)`")


def readme_figure_table(readme) -> list:
    """Rows ``(description, [file names], notebook or None)`` of the README's figure table.

    A row names its files as ```figures/NAME.ext``` (see tests/test_figures.py)
    and its notebook as ```notebooks/NN_x.ipynb```.
    """
    p = Path(readme)
    if not p.is_file():
        return []
    rows = []
    for line in p.read_text(encoding="utf-8").splitlines():
        m = _ROW.match(line.strip())
        if not m:
            continue
        # a GFM table cell may hold an escaped bar, backslash-bar: split only at the others, then unescape
        cells = [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", m.group(1))]
        files = _FILE.findall(line)
        if not files:
            continue
        nbm = re.search(r"`notebooks/(\d\d)_[^`]*`", line)
        rows.append((cells[0], files, int(nbm.group(1)) if nbm else None))
    return rows


def readme_section(readme, pattern: str) -> str | None:
    """The Markdown under the README heading matching ``pattern`` (to the next heading as high)."""
    p = Path(readme)
    if not p.is_file():
        return None
    lines = p.read_text(encoding="utf-8").splitlines()
    for i, line in enumerate(lines):
        m = re.match(r"^(#{1,6})\s+(.*)$", line)
        if m and re.search(pattern, m.group(2), re.I):
            level = len(m.group(1))
            body = []
            for ln in lines[i + 1:]:
                h = re.match(r"^(#{1,6})\s", ln)
                if h and len(h.group(1)) <= level:
                    break
                body.append(ln)
            return "\n".join(body).strip()
    return None


def figure_descriptions(rows) -> dict:
    """``{file stem: README description}``, the "Figure N:" prefix dropped."""
    out = {}
    for desc, files, _ in rows:
        if re.fullmatch(r"(Fig\.|Figure|Table)\s+\w+", desc.strip()):
            continue  # a bare number (the replication summary's row of Table 1) describes nothing
        d = re.sub(r"^(Figure|Table)\s+\w+\s*:\s*", "", desc)
        for f in files:
            out.setdefault(f.rpartition(".")[0], d)
    return out
