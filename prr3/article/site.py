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
* the bibliography (:mod:`prr3.article.bibliography`) and a build note (prr3 version,
  git commit, package versions, date).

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
"""
from __future__ import annotations

import base64
import datetime
import html
import os
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

from .. import checks
from ..files import atomic_path, locked_dir, sweep_temporaries, write_text_atomic
from .htmltable import table_html, table_note
from .mathml import split_tag_label
from .readme import figure_descriptions, readme_figure_table, readme_section
from ..checkout import FIGURE_DIR, NOTEBOOK_DIR, ROOT
from ..nbclean import WIDGET_VIEW
from .xref import Refs, linkify, math_html, plain_text

__all__ = ["TITLE", "AUTHORS", "DEFAULT_OUT", "Chapter", "Figure", "Article", "chapters", "build_site", "main"]

TITLE = "The Isoconditioning Loci of Planar Three-DOF Parallel Manipulators"
AUTHORS = (
    ("Damien Chablat", "IRCCyN, Nantes"),
    ("Stéphane Caro", "IRCCyN, Nantes"),
    ("Philippe Wenger", "IRCCyN, Nantes"),
    ("Jorge Angeles", "Centre for Intelligent Machines, McGill University, Montreal"),
)
DEFAULT_OUT = ROOT / "build" / "html"
README = ROOT / "README.md"

#: Packages whose versions the build note lists (those that make the numbers and the page).
NOTE_PACKAGES = ("numpy", "scipy", "matplotlib", "contourpy", "numba", "llvmlite", "nbformat",
                 "markdown-it-py", "mdit-py-plugins", "latex2mathml", "Pygments")

ADDS = (
    "Every figure and table regenerated from code (the Python package <code>prr3</code>) by notebooks "
    "that are executed and checked by the tests (<code>make reproduce</code>, <code>make test</code>).",
    "The conventions the paper leaves unstated pinned down: base frame, slider directions, the origin of "
    "θ, the numbering of the eight working modes.",
    "Slips in the paper found and corrected, with both numbers side by side.",
    "The best conditioning over the orientation computed exactly (reachable arcs of θ in closed form, "
    "arc ends included), next to a sampling protocol that reproduces the paper's Table 1.",
    "A live explorer: <code>make app</code> serves sliders for the design, the working mode and the pose "
    "in the browser.",
)


# ---------------------------------------------------------------------------- values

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


@dataclass(frozen=True)
class Figure:
    """One numbered figure: ``label`` "6" (the paper's Figure 6) or "S3" (added by the reproduction)."""

    label: str
    anchor: str
    chapter: int
    stem: str | None
    src: str
    caption_html: str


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
    """

    index: Path
    chapters: tuple
    figures: tuple
    tables: dict
    equations: dict
    references: tuple
    warnings: tuple = ()


# ---------------------------------------------------------------------------- markdown

def _markdown():
    from markdown_it import MarkdownIt
    from mdit_py_plugins.dollarmath import dollarmath_plugin
    md = MarkdownIt("commonmark", {"html": True}).enable("table")
    # $..$ inline, $$..$$ display; "$5 and $6" is not math (allow_digits=False)
    md.use(dollarmath_plugin, allow_space=True, allow_digits=False, double_inline=True)
    return md


def _slug(text: str) -> str:
    s = re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")
    return s or "x"


class _Renderer:
    """markdown-it rendering with MathML, numbered equations and cross-reference links."""

    def __init__(self, refs: Refs):
        self.md = _markdown()
        self.refs = refs
        r = self.md.renderer
        r.rules["math_inline"] = lambda tokens, idx, options, env: math_html(tokens[idx].content, False, refs)
        r.rules["math_inline_double"] = lambda tokens, idx, options, env: math_html(tokens[idx].content, True, refs)
        r.rules["math_block"] = self._math_block
        r.rules["math_block_label"] = self._math_block
        r.rules["text"] = self._text

    def _text(self, tokens, idx, options, env):
        t = tokens[idx]
        if t.meta.get("plain"):
            return html.escape(t.content)
        return linkify(t.content, self.refs)

    def _math_block(self, tokens, idx, options, env):
        t = tokens[idx]
        num, anchor = t.meta["prr3_eq"]
        return (f'<div class="equation" id="{anchor}">{math_html(t.meta["prr3_tex"], True, self.refs)}'
                f'<span class="eqno">({html.escape(num)})</span></div>\n')

    def parse(self, text: str):
        return self.md.parse(text)

    def render(self, tokens, heading_shift: int = 1) -> str:
        # headings: one level down (the article's title is the only h1), text not linkified
        for i, t in enumerate(tokens):
            if t.type in ("heading_open", "heading_close"):
                t.tag = f"h{min(6, int(t.tag[1]) + heading_shift)}"
            if t.type == "inline" and i > 0 and tokens[i - 1].type == "heading_open":
                for c in t.children or ():
                    c.meta["plain"] = True
        return self.md.renderer.render(tokens, self.md.options, {})

    def inline(self, text: str) -> str:
        return self.md.renderInline(text)


# ---------------------------------------------------------------------------- inputs

def _read(path):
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
    rend = _Renderer(refs)
    out = []
    for p in _notebook_paths(notebook_dir):
        nb = _read(p)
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


# ---------------------------------------------------------------------------- the article

_SAVE = re.compile(r"save_figure\(\s*[\w.\[\]]+\s*,\s*[fr]?[\"']([^\"'{}]+)[\"']")


def _text_of(output) -> str:
    if output.get("output_type") == "stream":
        return output.get("text", "")
    data = output.get("data", {})
    return data.get("text/plain", "") if isinstance(data.get("text/plain", ""), str) else ""


def _is_widget(output) -> bool:
    data = output.get("data", {})
    return WIDGET_VIEW in data or str(data.get("text/plain", "")).startswith("(interactive")


@dataclass
class _Plan:
    """First pass over one notebook: its figures, tables and equations, numbered."""

    chapter: Chapter
    nb: object
    md_tokens: dict = field(default_factory=dict)    # cell index -> tokens
    n_equations: int = 0
    images: dict = field(default_factory=dict)       # (cell, output) -> Figure
    tables: dict = field(default_factory=dict)       # cell index -> [(label, anchor, stem)]


def _highlight(code: str) -> str:
    from pygments import highlight
    from pygments.formatters import HtmlFormatter
    from pygments.lexers import PythonLexer
    return highlight(code, PythonLexer(), HtmlFormatter(nowrap=True))


def _pygments_css() -> str:
    from pygments.formatters import HtmlFormatter
    return HtmlFormatter(style="default").get_style_defs(".code pre")


def _build_info() -> list:
    """``[(name, value), ...]`` for the build note."""
    from importlib import metadata

    from .._version import __version__
    rows = [("prr3", __version__)]
    try:
        commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True, text=True,
                                timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        commit, dirty = "", ""
    rows.append(("git commit", (commit + (" (with uncommitted changes)" if dirty else "")) if commit else "unknown"))
    rows.append(("Python", sys.version.split()[0]))
    for name in NOTE_PACKAGES:
        try:
            rows.append((name, metadata.version(name)))
        except metadata.PackageNotFoundError:
            pass
    # SOURCE_DATE_EPOCH (reproducible-builds convention) pins the date for byte-identical rebuilds
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    when = (datetime.datetime.fromtimestamp(int(epoch), datetime.timezone.utc) if epoch and epoch.isdigit()
            else datetime.datetime.now(datetime.timezone.utc))
    rows.append(("built", when.strftime("%Y-%m-%d %H:%M UTC")))
    return rows


def build_site(out=None, notebook_dir=NOTEBOOK_DIR, figure_dir=FIGURE_DIR, readme=README) -> Article:
    """Write the article into ``out`` (default ``build/html``): ``index.html`` and ``figures/``.

    Parameters
    ----------
    out : path-like, optional   output folder, created if missing (its old files are overwritten).
    notebook_dir : path-like    the executed ``NN_*.ipynb`` (default ``notebooks/``).
    figure_dir : path-like      ``*.png`` (used for a figure the notebook saved, at print
                                resolution) and ``table*.csv``/``.md`` (default ``figures/``).
    readme : path-like          the README whose figure table names the figures and whose
                                "Replication summary" section, if any, is shown.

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
        return _build(out, chaps, figure_dir, readme)


def _build(out: Path, chaps, figure_dir: Path, readme) -> Article:
    rows = readme_figure_table(readme)
    desc = figure_descriptions(rows)
    refs = Refs()
    rend = _Renderer(refs)

    # ---- pass 1: number figures, tables and equations, in reading order
    plans = []
    for ch in chaps:
        refs.chapters[ch.number] = ch.anchor
        plan = _Plan(ch, _read(ch.path))
        for ci, cell in enumerate(plan.nb.cells):
            if cell.cell_type == "markdown":
                plan.md_tokens[ci] = rend.parse(cell.source)
                _number_equations(plan, plan.md_tokens[ci], refs)
            elif cell.cell_type == "code":
                _number_figures(plan, ci, cell, refs, rend, desc, figure_dir)
        plans.append(plan)
    tables = _place_tables(plans, sorted(p.stem for p in figure_dir.glob("table*.csv")), refs)

    def render_table(stem):
        label = tables[stem]
        text = desc.get(stem)
        cap = f"<b>Table {label}.</b> " + (rend.inline(text[0].upper() + text[1:]) + ". " if text else "")
        cap += html.escape(table_note(figure_dir / f"{stem}.md"))
        return table_html((figure_dir / f"{stem}.csv").read_text(encoding="utf-8"),
                          anchor=refs.tables[label], caption=cap) or ""

    # ---- pass 2: render (the front matter first: citations are numbered as they appear)
    placed = {stem for plan in plans for stems in plan.tables.values() for stem in stems}
    front = _front_matter(rend, refs, chaps, rows, readme, [render_table(s) for s in tables if s not in placed])
    body = [_render_chapter(plan, rend, render_table) for plan in plans]
    (out / "figures").mkdir(parents=True, exist_ok=True)
    for plan in plans:
        for (ci, oi), fig in plan.images.items():
            if fig.src.startswith("figures/ch"):  # no committed PNG: the notebook's own output
                with atomic_path(out / fig.src) as tmp:
                    Path(tmp).write_bytes(base64.b64decode(plan.nb.cells[ci]["outputs"][oi]["data"]["image/png"]))
            else:
                with atomic_path(out / fig.src) as tmp:
                    shutil.copyfile(figure_dir / f"{fig.stem}.png", tmp)
    write_text_atomic(out / "index.html", _page(front, "\n".join(body), _bibliography(refs), _build_note()))
    figs = tuple(f for plan in plans for f in plan.images.values())
    return Article(out / "index.html", tuple(chaps), figs, dict(refs.tables), dict(refs.equations),
                   tuple(refs.cited), tuple(refs.warnings))


def _number_equations(plan, tokens, refs):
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
            num, anchor = tag, f"eq-tag-{_slug(tag)}"
        if label:
            anchor = f"eq-{_slug(label)}"
            refs.eq_labels[label] = (num, anchor)
        refs.equations.setdefault(num, anchor)
        t.meta["prr3_eq"], t.meta["prr3_tex"] = (num, anchor), tex


def _number_figures(plan, ci, cell, refs, rend, desc, figure_dir):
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


def _place_tables(plans, stems, refs) -> dict:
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


def _render_chapter(plan, rend, render_table) -> str:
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
            parts.append(_code_cell(cell, ci, plan))
            parts += [render_table(stem) for stem in plan.tables.get(ci, [])]
    parts.append("</section>")
    return "\n".join(parts)


def _code_cell(cell, ci, plan) -> str:
    tags = cell.get("metadata", {}).get("tags", [])
    summary = "Parameters" if "parameters" in tags else "Code"
    parts = []
    if cell.source.strip():
        parts.append(f'<details class="code"><summary>{summary}</summary><pre>{_highlight(cell.source)}</pre>'
                     "</details>")
    for oi, o in enumerate(cell.get("outputs", [])):
        kind = o.get("output_type")
        if (ci, oi) in plan.images:
            f = plan.images[ci, oi]
            alt = re.sub(r"<[^>]+>", "", f.caption_html)
            parts.append(f'<figure id="{f.anchor}" class="figure"><img src="{html.escape(f.src)}" '
                         f'alt="{html.escape(alt)}"><figcaption><b>Figure {f.label}.</b> {f.caption_html}'
                         "</figcaption></figure>")
        elif kind == "stream":
            if o.get("name") == "stdout" and o.get("text", "").strip():
                parts.append(f'<pre class="output">{html.escape(o["text"].rstrip())}</pre>')
        elif kind in ("execute_result", "display_data"):
            data = o.get("data", {})
            if _is_widget(o):
                parts.append('<p class="live">This view is interactive: <code>make app</code> serves it in the '
                             "browser (or run the notebook in JupyterLab, <code>make lab</code>).</p>")
            elif "text/html" in data and "<script" not in data["text/html"].lower():
                parts.append(f'<div class="output">{data["text/html"]}</div>')
            elif "text/plain" in data:
                parts.append(f'<pre class="output">{html.escape(data["text/plain"].rstrip())}</pre>')
        elif kind == "error":
            parts.append(f'<pre class="output error">{html.escape(o.get("ename", ""))}: '
                         f'{html.escape(o.get("evalue", ""))}</pre>')
    return '<div class="cell">' + "\n".join(parts) + "</div>" if parts else ""


def _front_matter(rend, refs, chaps, rows, readme, extra_tables) -> str:
    authors = ", ".join(html.escape(n) for n, _ in AUTHORS)
    affil = "; ".join(dict.fromkeys(a for _, a in AUTHORS))
    intro = (
        "This is a reproduction of the paper of the same title [@chablat2002] as code: the Python package "
        "`prr3` does the mathematics, and the chapters below, executed Jupyter notebooks, tell the story "
        "and regenerate every figure and table. The paper measures how well a planar 3-PRR parallel "
        "manipulator transmits motion by the condition number of its Jacobian matrices, the design "
        "criterion of [@salisbury1982], normalised by the characteristic length [@angeles1992]; it maps "
        "the isoconditioning loci over the workspace and averages them into a global index "
        "[@gosselin1991] that compares working modes [@chablat1998], away from the singularities "
        "[@gosselin1990] where the condition number diverges [@golub1989].")
    head = [f'<header><h1 id="title">{html.escape(TITLE)}</h1>',
            f'<p class="authors">{authors}<br><small>{html.escape(affil)}</small></p>',
            '<p class="subtitle">A reproducible article, built from the executed notebooks of '
            "<code>prr3</code></p></header>",
            '<section id="introduction">', rend.render(rend.parse(intro)),
            "<h2>What this reproduction adds</h2><ul>" + "".join(f"<li>{a}</li>" for a in ADDS) + "</ul>",
            "</section>"]
    toc = ['<nav id="contents"><h2>Contents</h2><ul>',
           '<li class="front"><a href="#replication-summary">Replication summary</a></li>']
    toc += [f'<li><a href="#{ch.anchor}">{ch.title_html}</a></li>' for ch in chaps]
    toc.append('<li class="front"><a href="#references">References</a></li>'
               '<li class="front"><a href="#build-note">Build note</a></li></ul></nav>')
    summary = ['<section id="replication-summary"><h2>Replication summary</h2>']
    text = readme_section(readme, r"replication summary")
    if text:
        summary.append(rend.render(rend.parse(text), heading_shift=2))
    else:
        summary += ["<p>Every figure and table of this reproduction: the paper's own first, as the "
                    "README's figure table lists them, with where each is in this article and which "
                    "chapter makes it.</p>",
                    '<table class="data summary"><thead><tr><th>in the paper</th><th>what</th>'
                    "<th>in this article</th><th>made by</th></tr></thead><tbody>"]
        for desc, files, nb in rows:
            anchor, where = refs.stems.get(files[0].rpartition(".")[0], (None, ""))
            m = re.match(r"^((?:Figure|Table)\s+\w+)\s*:\s*(.*)$", desc)
            paper, what = (m.group(1), m.group(2)) if m else ("— (added)", desc)
            cell = f'<a class="xref" href="#{anchor}">{html.escape(where)}</a>' if anchor else "not in the article"
            made = f'<a class="xref" href="#{refs.chapters[nb]}">chapter {nb}</a>' if nb in refs.chapters else "—"
            summary.append(f"<tr><td>{html.escape(paper)}</td><td>{rend.inline(what)}</td><td>{cell}</td>"
                           f"<td>{made}</td></tr>")
        summary.append("</tbody></table>")
    summary += list(extra_tables) + ["</section>"]
    return "\n".join(head + toc + summary)


def _bibliography(refs) -> str:
    from .bibliography import reference
    items = [f'<li id="ref-{k}">{reference(k).html()}</li>' for k in refs.cited]
    return '<section id="references"><h2>References</h2><ol class="references">' + "".join(items) + "</ol></section>"


def _build_note() -> str:
    rows = "".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>" for k, v in _build_info())
    return ('<section id="build-note"><h2>Build note</h2><p>This page was built by <code>python -m prr3 html</code> '
            "from the committed, executed notebooks (not re-executed), with:</p>"
            f'<table class="data note"><tbody>{rows}</tbody></table></section>')


_CSS = """
:root { --ink: #1d1d1f; --muted: #5a5a5f; --rule: #d8d8dc; --accent: #1f5fa8; }
html { font-size: 17px; }
body { font-family: "Latin Modern Roman", "STIX Two Text", "Times New Roman", Georgia, serif; color: var(--ink);
       background: #fff; max-width: 46rem; margin: 2.5rem auto 4rem; padding: 0 1.2rem; line-height: 1.55; }
header { text-align: center; margin-bottom: 2rem; }
h1#title { font-size: 1.9rem; line-height: 1.25; margin: 0 0 .6rem; }
.authors { margin: .2rem 0; } .subtitle { color: var(--muted); font-style: italic; }
h2 { font-size: 1.45rem; margin-top: 2.6rem; border-bottom: 1px solid var(--rule); padding-bottom: .2rem; }
h3 { font-size: 1.15rem; margin-top: 1.8rem; } h4 { font-size: 1rem; }
a { color: var(--accent); text-decoration: none; } a:hover { text-decoration: underline; }
code, pre { font-family: "DejaVu Sans Mono", "Liberation Mono", monospace; font-size: .82rem; }
pre { overflow-x: auto; }
pre.output { background: #f7f7f8; border-left: 3px solid var(--rule); padding: .5rem .8rem; margin: .6rem 0; }
pre.output.error { border-left-color: #c33; }
details.code { margin: .5rem 0; } details.code summary { cursor: pointer; color: var(--muted); font-size: .85rem;
  font-family: system-ui, sans-serif; }
details.code pre { background: #fbfbfc; border: 1px solid #eee; padding: .5rem .8rem; }
figure.figure { margin: 1.6rem 0; text-align: center; break-inside: avoid; }
figure.figure img { max-width: 100%; height: auto; }
figcaption { font-size: .9rem; color: var(--muted); text-align: left; margin-top: .4rem; }
.equation { display: flex; align-items: center; margin: 1rem 0; }
.equation math { flex: 1; } .eqno { min-width: 3.5rem; text-align: right; }
math { font-family: "Latin Modern Math", "STIX Two Math", "STIXGeneral", math; }
table { border-collapse: collapse; margin: 1rem auto; font-size: .92rem; }
th, td { border-bottom: 1px solid var(--rule); padding: .25rem .7rem; text-align: left; vertical-align: top; }
thead th { border-bottom: 2px solid var(--ink); }
table.data caption { caption-side: top; font-size: .9rem; color: var(--muted); text-align: left; padding-bottom: .4rem; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
table.note th { font-weight: normal; color: var(--muted); }
nav#contents ul { list-style: none; padding-left: 0; } nav#contents li { margin: .15rem 0; }
nav#contents li:not(.front) { padding-left: 1.2rem; }
.live { border: 1px dashed var(--accent); padding: .4rem .8rem; font-size: .9rem; }
.tex-error { color: #b00; background: #fee; }
ol.references li { margin-bottom: .4rem; }
@page { size: A4; margin: 18mm 16mm; }
@media print {
  html { font-size: 11pt; } body { max-width: none; margin: 0; padding: 0; }
  details.code { display: none; } section.chapter, #references { break-before: page; }
  a { color: inherit; } h2, h3 { break-after: avoid; } pre, table { break-inside: avoid; }
  pre { white-space: pre-wrap; overflow: visible; }
  figure.figure img { max-height: 115mm; width: auto; }
}
"""


def _page(front, chapters_html, biblio, note) -> str:
    return "\n".join([
        "<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{html.escape(TITLE)} — a reproduction</title>",
        f"<style>{_CSS}{_pygments_css()}</style></head><body>",
        front, "<main>", chapters_html, "</main>", biblio, note, "</body></html>\n"])


# ---------------------------------------------------------------------------- commands

def main(out=None) -> int:
    """``python -m prr3 html``: build the article and say where it is."""
    art = build_site(out)
    for w in art.warnings:
        print(f"warning: {w}", file=sys.stderr)
    print(f"wrote {art.index} ({len(art.chapters)} chapters, {len(art.figures)} figures)", file=sys.stderr)
    return 0
