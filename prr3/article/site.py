"""The paper as a web article: ``python -m prr3 html`` (:mod:`prr3.article.pdf` prints it).

One page, ``build/html/index.html``, built from the committed, executed
notebooks ``notebooks/NN_*.ipynb`` in their order (they are *not*
re-executed: their stored outputs are the article's figures and numbers):

* a title, the authors and what this reproduction adds, then the replication
  summary (the README's section of that name, else a table made from the
  README's figure table) and a table of contents;
* one chapter per notebook: its Markdown, its code folded away under
  "Code", its printed outputs, its figures numbered and captioned, the
  tables of ``figures/table*.csv`` as HTML tables where the notebook writes
  them;
* the bibliography (:mod:`prr3.article.bibliography`), the repository's documents
  ``docs/*.md`` as appendices (``docs/paper-notes.md`` is Appendix A, ``docs/bibliography.md``
  Appendix B; every link to one of them in the article points at its appendix) and a build note
  (prr3 version, git commit, package versions, date).

Numbering and cross-references.  A figure that reproduces the paper's
Figure N (its file is ``figN_*.png``, as in ``save_figure(fig, "fig6_...")``)
is Figure N, so that the notebooks' "Figure 6" is right; the figures the
reproduction adds are S1, S2, ... in reading order.  Tables likewise
(``table1.csv`` is Table 1).  Display equations (``$$...$$``) are numbered
(chapter.k), or by their ``\\tag{..}``; ``\\label{name}`` names one for
``\\eqref{name}``.  In the text, "Figure 6", "Figs. 6–8", "Table 1",
"chapter 5", "notebook 5", "eq. (8c)" (when an equation has that tag) and
``[@key]`` citations become links to the element they name (:mod:`prr3.article.xref`).

Nothing is loaded from the network: equations are converted to MathML when
the page is built (:mod:`prr3.article.mathml`), styles are inline, images are files
next to the page, there is no script.  ``python -m prr3 pdf`` prints the same
page with headless Chromium (no LaTeX, :mod:`prr3.article.pdf`).

This module builds the page: the notebooks become chapters in :mod:`prr3.article.notebook`,
their figures, tables and equations are numbered in :mod:`prr3.article.numbering`, their
Markdown is rendered by :mod:`prr3.article.markdown`, and :mod:`prr3.article.page` assembles
the front matter, the bibliography, the build note and the HTML document.
"""
from __future__ import annotations

import base64
import html
import shutil
import sys
from dataclasses import dataclass, field
from pathlib import Path

from .. import checks
from ..checkout import FIGURE_DIR, NOTEBOOK_DIR, ROOT
from ..files import atomic_path, locked_dir, sweep_temporaries, write_text_atomic
from .htmltable import table_html, table_note
from .markdown import Renderer
from .notebook import Chapter, read_notebook, render_chapter, chapters
from .numbering import Figure, number_equations, number_figures, place_tables, Plan
from .page import (AUTHORS, TITLE, appendices, appendix_html, bibliography_html, build_note, front_matter, navigation,
                   page_html)
from .readme import figure_descriptions, readme_figure_table
from .xref import Refs

__all__ = ["TITLE", "AUTHORS", "DEFAULT_OUT", "Chapter", "Figure", "Article", "chapters", "build_site", "main"]

DEFAULT_OUT = ROOT / "build" / "html"
README = ROOT / "README.md"
DOCS_DIR = ROOT / "docs"


@dataclass(frozen=True)
class Article:
    """What :func:`build_site` wrote.

    Attributes
    ----------
    index : Path                 the page.
    chapters : tuple of Chapter
    figures : tuple of Figure
    tables : dict                ``{label: anchor}`` of the numbered tables.
    equations : dict             ``{number: anchor}`` of the numbered display equations.
    references : tuple           keys of the cited works, in citation order.
    warnings : tuple of str      references that resolved to nothing (left as plain text).
    appendices : dict            ``{file name in docs/: anchor of its appendix}``.
    """

    index: Path
    chapters: tuple
    figures: tuple
    tables: dict
    equations: dict
    references: tuple
    warnings: tuple = ()
    appendices: dict = field(default_factory=dict)


def build_site(out=None, notebook_dir=NOTEBOOK_DIR, figure_dir=FIGURE_DIR, readme=README,
               docs_dir=DOCS_DIR) -> Article:
    """Write the article into ``out`` (default ``build/html``): ``index.html`` and ``figures/``.

    Parameters
    ----------
    out : path-like, optional   output folder, created if missing (its old files are overwritten).
    notebook_dir : path-like    the executed ``NN_*.ipynb`` (default ``notebooks/``).
    figure_dir : path-like      ``*.png`` (used for a figure the notebook saved, at print
                                resolution) and ``table*.csv``/``.md`` (default ``figures/``).
    readme : path-like          the README whose figure table names the figures and whose
                                "Replication summary" section, if any, is shown.
    docs_dir : path-like        the ``*.md`` shown as appendices (default ``docs/``; None: none);
                                code spans name them from its parent folder (```docs/NAME.md```).

    Returns
    -------
    Article

    Raises
    ------
    ValueError   if ``out`` is empty, a file, cannot be written, or is being written by another
                 run (checked before anything is written), or there is no notebook.
    """
    out = checks.output_dir("--out", DEFAULT_OUT if out is None else out)
    figure_dir = Path(figure_dir)
    chaps = chapters(notebook_dir)
    if not chaps:
        raise ValueError(f"no notebooks NN_*.ipynb in {notebook_dir}")
    with locked_dir(out):
        sweep_temporaries(out)
        sweep_temporaries(out / "figures")
        return _build(out, chaps, figure_dir, readme, Path(notebook_dir), docs_dir)


def _build(out: Path, chaps, figure_dir: Path, readme, notebook_dir: Path, docs_dir) -> Article:
    rows = readme_figure_table(readme)
    desc = figure_descriptions(rows)
    refs = Refs()
    apps = appendices(docs_dir)
    rend = Renderer(refs, {a.path.resolve(): a.anchor for a in apps},
                    root=Path(docs_dir).resolve().parent if docs_dir is not None else None)

    # ---- pass 1: number figures, tables and equations, in reading order
    plans = []
    for ch in chaps:
        refs.chapters[ch.number] = ch.anchor
        plan = Plan(ch, read_notebook(ch.path))
        for ci, cell in enumerate(plan.nb.cells):
            if cell.cell_type == "markdown":
                plan.md_tokens[ci] = rend.parse(cell.source)
                number_equations(plan, plan.md_tokens[ci], refs)
            elif cell.cell_type == "code":
                number_figures(plan, ci, cell, refs, rend, desc, figure_dir)
        plans.append(plan)
    tables = place_tables(plans, sorted(p.stem for p in figure_dir.glob("table*.csv")), refs)

    def render_table(stem):
        label = tables[stem]
        text = desc.get(stem)
        cap = f"<b>Table {label}.</b> " + (rend.inline(text[0].upper() + text[1:]) + ". " if text else "")
        cap += html.escape(table_note(figure_dir / f"{stem}.md"))
        return table_html((figure_dir / f"{stem}.csv").read_text(encoding="utf-8"),
                          anchor=refs.tables[label], caption=cap) or ""

    # ---- pass 2: render (the front matter first: citations are numbered as they appear)
    placed = {stem for plan in plans for stems in plan.tables.values() for stem in stems}
    front = front_matter(rend, refs, chaps, rows, readme, [render_table(s) for s in tables if s not in placed], apps)
    rend.base = notebook_dir.resolve()  # the chapters' relative links are relative to their notebook
    body = [render_chapter(plan, rend, render_table) for plan in plans]
    rend.base = None
    appendix = "\n".join(appendix_html(rend, a) for a in apps)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    for plan in plans:
        for (ci, oi), fig in plan.images.items():
            if fig.src.startswith("figures/ch"):  # no committed PNG: the notebook's own output
                with atomic_path(out / fig.src) as tmp:
                    Path(tmp).write_bytes(base64.b64decode(plan.nb.cells[ci]["outputs"][oi]["data"]["image/png"]))
            else:
                with atomic_path(out / fig.src) as tmp:
                    shutil.copyfile(figure_dir / f"{fig.stem}.png", tmp)
    # the bibliography last: the appendices' citations are numbered too
    write_text_atomic(out / "index.html", page_html(front, "\n".join(body), bibliography_html(refs), build_note(),
                                                    appendix, navigation(rend, chaps, apps)))
    figs = tuple(f for plan in plans for f in plan.images.values())
    return Article(out / "index.html", tuple(chaps), figs, dict(refs.tables), dict(refs.equations),
                   tuple(refs.cited), tuple(refs.warnings), {a.path.name: a.anchor for a in apps})


def main(out=None) -> int:
    """``python -m prr3 html``: build the article and say where it is."""
    art = build_site(out)
    for w in art.warnings:
        print(f"warning: {w}", file=sys.stderr)
    print(f"wrote {art.index} ({len(art.chapters)} chapters, {len(art.figures)} figures)", file=sys.stderr)
    return 0
