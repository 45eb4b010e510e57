"""The article's first pass: its figures, tables and display equations numbered in reading order.

A figure that reproduces the paper's Figure N (its file is ``figN_*.png``, as in
``save_figure(fig, "fig6_...")``) is Figure N; the figures the reproduction adds are S1,
S2, ... in reading order.  Tables likewise (``table1.csv`` is Table 1), each placed after
the code cell that writes it.  Display equations are numbered (chapter.k), or by their
``\\tag{..}``; ``\\label{name}`` names one.  The labels and anchors go into the
:class:`prr3.article.xref.Refs` that the second pass links the text with.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

from .mathml import split_tag_label
from .notebook import Chapter
from .xref import slug

__all__ = ["Figure", "Plan", "number_equations", "number_figures", "place_tables"]


@dataclass(frozen=True)
class Figure:
    """One numbered figure: ``label`` "6" (the paper's Figure 6) or "S3" (added by the reproduction)."""

    label: str
    anchor: str
    chapter: int
    stem: str | None
    src: str
    caption_html: str


_SAVE = re.compile(r"save_figure\(\s*[\w.\[\]]+\s*,\s*[fr]?[\"']([^\"'{}]+)[\"']")


def _text_of(output) -> str:
    if output.get("output_type") == "stream":
        return output.get("text", "")
    data = output.get("data", {})
    return data.get("text/plain", "") if isinstance(data.get("text/plain", ""), str) else ""


@dataclass
class Plan:
    """First pass over one notebook: its figures, tables and equations, numbered."""

    chapter: Chapter
    nb: object
    md_tokens: dict = field(default_factory=dict)    # cell index -> tokens
    n_equations: int = 0
    images: dict = field(default_factory=dict)       # (cell, output) -> Figure
    tables: dict = field(default_factory=dict)       # cell index -> [(label, anchor, stem)]


def number_equations(plan, tokens, refs):
    """Number the display equations of one Markdown cell: (chapter.k), or their \\tag; note \\label."""
    ch = plan.chapter
    for t in tokens:
        if t.type not in ("math_block", "math_block_label"):
            continue
        tex, tag, label = split_tag_label(t.content)
        if tag is None:
            plan.n_equations += 1
            num, anchor = f"{ch.number}.{plan.n_equations}", f"eq-{ch.number}-{plan.n_equations}"
        else:
            num, anchor = tag, f"eq-tag-{slug(tag)}"
        if label:
            anchor = f"eq-{slug(label)}"
            refs.eq_labels[label] = (num, anchor)
        refs.equations.setdefault(num, anchor)
        t.meta["prr3_eq"], t.meta["prr3_tex"] = (num, anchor), tex


def number_figures(plan, ci, cell, refs, rend, desc, figure_dir):
    """Number the PNG outputs of one code cell; the k-th is the k-th ``save_figure`` name of its code."""
    names = _SAVE.findall(cell.source)
    images = [oi for oi, o in enumerate(cell.get("outputs", [])) if "image/png" in o.get("data", {})]
    for k, oi in enumerate(images):
        stem = names[k] if k < len(names) else None
        m = re.match(r"fig(\d+)([a-z]?)_", stem or "")
        if m and (m.group(1) + m.group(2)) not in refs.figures:
            label, paper = m.group(1) + m.group(2), f"Reproduces the paper's Figure {m.group(1)}."
        else:
            label = f"S{1 + sum(lab.startswith('S') for lab in refs.figures)}"
            paper = "Not in the paper: added by this reproduction."
        anchor = f"fig-{label.lower()}"
        refs.figures[label] = anchor
        if stem:
            refs.stems.setdefault(stem, (anchor, f"Figure {label}"))
        text = desc.get(stem) if stem else None
        caption = (rend.inline(text[0].upper() + text[1:]) + ". " if text else "") + paper
        if stem and (Path(figure_dir) / f"{stem}.png").is_file():
            src = f"figures/{stem}.png"   # the committed 200 dpi file: sharper in print
        else:
            src = f"figures/ch{plan.chapter.number:02d}-{ci:03d}-{oi}.png"
        plan.images[ci, oi] = Figure(label, anchor, plan.chapter.number, stem, src, caption)


def place_tables(plans, stems, refs) -> dict:
    """Number the tables ``stems`` (tableN is Table N, others S1, ...) and place each in a chapter.

    A table goes after the first code cell whose printed output says it wrote
    ``STEM.csv`` or ``STEM.md``, else after the first whose code names that
    file; a table placed nowhere is shown in the front matter.  Returns
    ``{stem: label}``.
    """
    labels, placed = {}, set()
    for stem in stems:
        m = re.fullmatch(r"table(\d+)", stem)
        labels[stem] = m.group(1) if m else f"S{1 + sum(v.startswith('S') for v in labels.values())}"
        refs.tables[labels[stem]] = f"table-{labels[stem].lower()}"
        refs.stems[stem] = (refs.tables[labels[stem]], f"Table {labels[stem]}")
    for where in ("output", "code"):
        for plan in plans:
            for ci, cell in enumerate(plan.nb.cells):
                if cell.cell_type != "code":
                    continue
                said = (" ".join(_text_of(o) for o in cell.get("outputs", [])) if where == "output"
                        else cell.source)
                for stem in stems:
                    if stem not in placed and (f"{stem}.csv" in said or f"{stem}.md" in said):
                        placed.add(stem)
                        plan.tables.setdefault(ci, []).append(stem)
    return labels
