"""The executed notebooks as chapters: their titles, and their code cells and outputs as HTML.

:func:`chapters` lists the notebooks ``NN_*.ipynb`` in order, each a :class:`Chapter`
titled by its first ``#`` heading; :func:`render_chapter` renders one notebook's cells
(its Markdown through :mod:`prr3.article.markdown`; its code folded away under "Code",
highlighted; its printed outputs, a Markdown table among them as a table, numbered figures and
placed tables).  A code cell tagged ``remove-output`` (:data:`HIDE_OUTPUT_TAG`) shows no output in
the article: its log lines stay in the notebook.
"""
from __future__ import annotations

import html
import itertools
import re
from dataclasses import dataclass
from pathlib import Path

from ..checkout import NOTEBOOK_DIR
from ..nbclean import WIDGET_VIEW
from .markdown import Renderer
from .xref import Refs, plain_text

__all__ = ["Chapter", "HIDE_OUTPUT_TAG", "chapters", "read_notebook", "render_chapter"]


@dataclass(frozen=True)
class Chapter:
    """One notebook as a chapter.

    Attributes
    ----------
    number : int        the notebook's ``NN`` prefix.
    path : Path         the notebook.
    anchor : str        id of the chapter's section (``chapter-N``).
    title_html : str    its first ``#`` heading, rendered (MathML for its TeX).
    title_text : str    the same as plain text (TeX dropped to its letters).
    """

    number: int
    path: Path
    anchor: str
    title_html: str
    title_text: str


def read_notebook(path):
    import nbformat
    return nbformat.read(path, as_version=4)


def _notebook_paths(notebook_dir) -> list:
    return sorted(Path(notebook_dir).glob("[0-9][0-9]_*.ipynb"))


def _title_tokens(md, nb):
    """The inline tokens of the notebook's first ``#`` heading, or None."""
    for cell in nb.cells:
        if cell.cell_type != "markdown":
            continue
        toks = md.parse(cell.source)
        for i, t in enumerate(toks):
            if t.type == "heading_open" and t.tag == "h1":
                return toks[i + 1]
    return None


def chapters(notebook_dir=NOTEBOOK_DIR) -> list:
    """The chapters (:class:`Chapter`) of the notebooks ``NN_*.ipynb`` in ``notebook_dir``, in order."""
    refs = Refs()
    rend = Renderer(refs)
    out = []
    for p in _notebook_paths(notebook_dir):
        nb = read_notebook(p)
        number = int(p.name[:2])
        tok = _title_tokens(rend.md, nb)
        if tok is None:
            title_html = title_text = html.escape(p.stem)
        else:
            for c in tok.children or ():
                c.meta["plain"] = True
            title_html = rend.md.renderer.renderInline(tok.children, rend.md.options, {})
            title_text = plain_text(tok.children)
        out.append(Chapter(number, p, f"chapter-{number}", title_html, title_text))
    return out


def _is_widget(output) -> bool:
    data = output.get("data", {})
    return WIDGET_VIEW in data or str(data.get("text/plain", "")).startswith("(interactive")


def _highlight(code: str) -> str:
    from pygments import highlight
    from pygments.formatters import HtmlFormatter
    from pygments.lexers import PythonLexer
    return highlight(code, PythonLexer(), HtmlFormatter(nowrap=True))


def render_chapter(plan, rend, render_table) -> str:
    ch = plan.chapter
    parts = [f'<section class="chapter" id="{ch.anchor}" data-notebook="{html.escape(ch.path.name)}">']
    title_done = False
    for ci, cell in enumerate(plan.nb.cells):
        if cell.cell_type == "markdown":
            toks = plan.md_tokens[ci]
            for t in toks if not title_done else ():
                if t.type == "heading_open" and t.tag == "h1":
                    t.attrSet("id", ch.anchor + "-title")
                    t.attrSet("class", "chapter-title")
                    title_done = True
                    break
            parts.append(rend.render(toks))
        elif cell.cell_type == "code":
            parts.append(_code_cell(cell, ci, plan, rend))
            parts += [render_table(stem) for stem in plan.tables.get(ci, [])]
    parts.append('<p class="back"><a href="#contents">↑ Back to the contents</a></p></section>')
    return "\n".join(parts)


#: a code cell tagged so keeps its outputs in the notebook but shows none in the article (the name
#: Jupyter Book gives the same tag): a log line, a design's repr, a table the article shows elsewhere
HIDE_OUTPUT_TAG = "remove-output"

_PIPE_RULE = re.compile(r"^\s*\|(\s*:?-+:?\s*\|)+\s*$")


#: a printed line longer than this (characters) makes its block "wide": printed, the block's type
#: is made small enough for its longest line to fit the page (no line of a table wraps)
WIDE_OUTPUT = 88
WIDEST_OUTPUT = 170


def _pre(block: str) -> str:
    cols = max(len(ln) for ln in block.split("\n"))
    # beyond what 4.5 pt type fits on the page (170 characters: a sentence, not a row of a table)
    # the block keeps its type and its long lines wrap
    if WIDE_OUTPUT < cols <= WIDEST_OUTPUT:
        return f'<pre class="output wide" style="--cols: {cols}">{html.escape(block)}</pre>'
    return f'<pre class="output">{html.escape(block)}</pre>'


def _printed_html(text: str, rend) -> str:
    """Printed text as HTML: a Markdown pipe table in it as a table, the other lines preformatted."""
    parts, pending = [], []

    def flush():
        block = "\n".join(pending).strip("\n")
        if block.strip():
            parts.append(_pre(block))
        pending.clear()

    for piped, run in itertools.groupby(text.rstrip().split("\n"), key=lambda ln: ln.lstrip().startswith("|")):
        run = list(run)
        if piped and len(run) >= 2 and _PIPE_RULE.match(run[1]):
            flush()
            table = rend.render(rend.parse("\n".join(run)))
            parts.append(f'<div class="output table-output">{table}</div>')
        else:
            pending += run
    flush()
    return "\n".join(parts)


def _code_cell(cell, ci, plan, rend) -> str:
    tags = cell.get("metadata", {}).get("tags", [])
    summary = "Parameters" if "parameters" in tags else "Code"
    parts = []
    if cell.source.strip():
        parts.append(f'<details class="code"><summary>{summary}</summary><pre>{_highlight(cell.source)}</pre>'
                     "</details>")
    for oi, o in enumerate(cell.get("outputs", []) if HIDE_OUTPUT_TAG not in tags else ()):
        kind = o.get("output_type")
        if (ci, oi) in plan.images:
            f = plan.images[ci, oi]
            alt = re.sub(r"<[^>]+>", "", f.caption_html)
            # the picture is a link to its own file: a click opens it full size (a wide multi-panel
            # figure is shown at the column's width)
            src = html.escape(f.src)
            parts.append(f'<figure id="{f.anchor}" class="figure"><a class="zoom" href="{src}" '
                         f'title="open Figure {f.label} full size"><img src="{src}" alt="{html.escape(alt)}"></a>'
                         f"<figcaption><b>Figure {f.label}.</b> {f.caption_html}</figcaption></figure>")
        elif kind == "stream":
            if o.get("name") == "stdout" and o.get("text", "").strip():
                parts.append(_printed_html(o["text"], rend))
        elif kind in ("execute_result", "display_data"):
            data = o.get("data", {})
            if _is_widget(o):
                parts.append('<p class="live">This view is interactive: <code>make app</code> serves it in the '
                             "browser (or run the notebook in JupyterLab, <code>make lab</code>).</p>")
            elif "text/html" in data and "<script" not in data["text/html"].lower():
                parts.append(f'<div class="output">{data["text/html"]}</div>')
            elif "text/markdown" in data:
                parts.append(f'<div class="output">{rend.render(rend.parse(data["text/markdown"]))}</div>')
            elif "text/plain" in data:
                parts.append(_pre(data["text/plain"].rstrip()))
        elif kind == "error":
            parts.append(f'<pre class="output error">{html.escape(o.get("ename", ""))}: '
                         f'{html.escape(o.get("evalue", ""))}</pre>')
    return '<div class="cell">' + "\n".join(parts) + "</div>" if parts else ""
