"""The article's page: its front matter, bibliography, appendices, build note, style and HTML template.

:func:`front_matter` writes the title, the authors, what this reproduction adds, the
table of contents and the replication summary; :func:`bibliography_html` the cited works
(:mod:`prr3.article.bibliography`); :func:`appendices` and :func:`appendix_html` the
repository's documents (``docs/*.md``) as appendices; :func:`build_note` the versions the page
was built with; :func:`page_html` puts them and the chapters into one HTML document with its
inline CSS, whose print rules (A4, page numbers and the running title in the page margins, each
chapter and appendix on a new page, a figure never parted from its caption) are what
:mod:`prr3.article.pdf` prints.
"""
from __future__ import annotations

import datetime
import html
import os
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

from ..checkout import ROOT
from .readme import readme_section
from .xref import slug

__all__ = ["TITLE", "RUNNING_TITLE", "AUTHORS", "Appendix", "appendices", "appendix_html", "front_matter",
           "navigation", "bibliography_html", "build_note", "page_html"]

TITLE = "The Isoconditioning Loci of Planar Three-DOF Parallel Manipulators"
#: The printed pages' running title (top margin of every page but the first).
RUNNING_TITLE = "Chablat et al. — " + TITLE + ": a reproduction"
AUTHORS = (
    ("Damien Chablat", "IRCCyN, Nantes"),
    ("Stéphane Caro", "IRCCyN, Nantes"),
    ("Philippe Wenger", "IRCCyN, Nantes"),
    ("Jorge Angeles", "Centre for Intelligent Machines, McGill University, Montreal"),
)

#: Packages whose versions the build note lists (those that make the numbers and the page).
NOTE_PACKAGES = ("numpy", "scipy", "matplotlib", "contourpy", "numba", "llvmlite", "nbformat",
                 "markdown-it-py", "mdit-py-plugins", "latex2mathml", "Pygments")

ADDS = (
    "Every figure and table regenerated from code (the Python package `prr3`) by notebooks "
    "that are executed and checked by the tests (`make reproduce`, `make test`).",
    "The conventions the paper leaves unstated pinned down: base frame, slider directions, the origin of "
    "θ, the numbering of the eight working modes.",
    "Slips in the paper found and corrected, with both numbers side by side.",
    "The best conditioning over the orientation computed exactly (reachable arcs of θ in closed form, "
    "arc ends included), next to a sampling protocol that reproduces the paper's Table 1.",
    "The method run on three architectures, the paper's 3-PRR, a 3-RPR and a 3-RRR, each with its own "
    "characteristic length, singularities, isotropy, symmetries and aspects (chapter 8).",
    "A design atlas: the global indices over a grid of designs, computed in parallel with Dask, with "
    "error bars from grid refinement before two designs are ranked (chapter 9).",
    "Every assembly mode of a joint vector (up to six real solutions of the direct kinematics) and the "
    "best working mode along a path (chapter 10).",
    "A live explorer: `make app` serves, in the browser, a menu for the architecture and "
    "sliders for the design, the working mode and the pose.",
)


#: ``docs/NAME.md`` shown first, in this order, as appendices A, B, ...; any other ``docs/*.md`` follows by name.
APPENDIX_ORDER = ("paper-notes", "bibliography")


@dataclass(frozen=True)
class Appendix:
    """One document of ``docs/`` shown as an appendix.

    Attributes
    ----------
    letter : str   "A", "B", ...
    anchor : str   id of its section (``appendix-<file stem>``).
    path : Path    the Markdown file.
    title : str    its first ``#`` heading (else its file name).
    """

    letter: str
    anchor: str
    path: Path
    title: str


def appendices(docs_dir) -> list:
    """The :class:`Appendix` of every ``*.md`` in ``docs_dir`` (none if it is None or missing)."""
    if docs_dir is None or not Path(docs_dir).is_dir():
        return []
    paths = sorted(Path(docs_dir).glob("*.md"),
                   key=lambda p: (APPENDIX_ORDER.index(p.stem) if p.stem in APPENDIX_ORDER else len(APPENDIX_ORDER),
                                  p.name))
    if len(paths) > 26:
        raise ValueError(f"{docs_dir}: {len(paths)} documents, more than the appendix letters A-Z")
    out = []
    for i, p in enumerate(paths):
        m = re.search(r"^#\s+(.+?)\s*#*\s*$", p.read_text(encoding="utf-8"), re.M)
        out.append(Appendix(chr(ord("A") + i), "appendix-" + slug(p.stem),
                            p, m.group(1) if m else p.name))
    return out


def _without_title(text: str) -> str:
    """``text`` without its first ``#`` heading (the appendix's own title replaces it)."""
    return re.sub(r"^#\s+.*$\n?", "", text, count=1, flags=re.M)


def appendix_html(rend, app: Appendix) -> str:
    """The section of one appendix: "Appendix A. <title>" and the document, its relative links
    resolved from its own folder (a link to another appendix's document points at that appendix)."""
    body = rend.render(rend.parse(_without_title(app.path.read_text(encoding="utf-8"))), base=app.path.parent)
    return (f'<section class="appendix" id="{app.anchor}" data-file="{html.escape(app.path.name)}">'
            f'<h2 class="appendix-title" id="{app.anchor}-title">Appendix {app.letter}. '
            f"{rend.inline(app.title)}</h2>\n{body}</section>")


def front_matter(rend, refs, chaps, rows, readme, extra_tables, apps=()) -> str:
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
            "<h2>What this reproduction adds</h2><ul>" + "".join(f"<li>{rend.inline(a)}</li>" for a in ADDS) + "</ul>",
            "</section>"]
    toc = ['<nav id="contents"><h2>Contents</h2><ul>', _toc_items(rend, chaps, apps), "</ul></nav>"]
    summary = ['<section id="replication-summary"><h2>Replication summary</h2>']
    text = readme_section(readme, r"replication summary")
    if text:
        summary.append(rend.render(rend.parse(text), heading_shift=2, base=Path(readme).resolve().parent))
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


def _toc_items(rend, chaps, apps, plain=False) -> str:
    """The ``<li>`` of the contents: the front matter's summary, each chapter, the references, the
    appendices, the build note (the contents, the top bar and the side bar list the same; ``plain``:
    the chapter titles as text, for the bars, whose hidden copies should hold no formula)."""
    items = ['<li class="front"><a href="#replication-summary">Replication summary</a></li>']
    items += [f'<li><a href="#{ch.anchor}">{html.escape(ch.title_text) if plain else ch.title_html}</a></li>'
              for ch in chaps]
    items.append('<li class="front"><a href="#references">References</a></li>')
    items += [f'<li class="front"><a href="#{a.anchor}">Appendix {a.letter}. {rend.inline(a.title)}</a></li>'
              for a in apps]
    items.append('<li class="front"><a href="#build-note">Build note</a></li>')
    return "".join(items)


def navigation(rend, chaps, apps=()) -> str:
    """The chapters within reach on every screen, without a script: a bar that stays at the top of a
    narrow window (the contents, then each chapter by its number, its title as the link's tooltip),
    a side bar with the whole contents beside the text of a wide one."""
    numbers = "".join(f'<a href="#{ch.anchor}" title="{html.escape(ch.title_text)}">{ch.number}</a>'
                      for ch in chaps)
    return ('<nav class="topbar" aria-label="Chapters"><a href="#contents">Contents</a>'
            f'<span class="chapter-numbers">{numbers}</span><a href="#references">Refs</a></nav>'
            '<nav class="sidebar" aria-label="Chapters"><a class="sidebar-title" href="#contents">Contents</a>'
            f"<ul>{_toc_items(rend, chaps, apps, plain=True)}</ul></nav>")


def bibliography_html(refs) -> str:
    from .bibliography import reference
    items = [f'<li id="ref-{k}">{reference(k).html()}</li>' for k in refs.cited]
    return '<section id="references"><h2>References</h2><ol class="references">' + "".join(items) + "</ol></section>"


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


def build_note() -> str:
    rows = "".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>" for k, v in _build_info())
    return ('<section id="build-note"><h2>Build note</h2><p>This page was built by <code>python -m prr3 html</code> '
            "from the committed, executed notebooks (not re-executed), with:</p>"
            f'<table class="data note"><tbody>{rows}</tbody></table></section>')


def _pygments_css() -> str:
    from pygments.formatters import HtmlFormatter
    return HtmlFormatter(style="default").get_style_defs(".code pre")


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
.equation math { flex: 1; overflow-x: auto; } .eqno { min-width: 3.5rem; text-align: right; }
math { font-family: "Latin Modern Math", "STIX Two Math", "STIXGeneral", math; }
table { border-collapse: collapse; margin: 1rem auto; font-size: .92rem; }
th, td { border-bottom: 1px solid var(--rule); padding: .25rem .7rem; text-align: left; vertical-align: top; }
thead th { border-bottom: 2px solid var(--ink); }
table.data caption { caption-side: top; font-size: .9rem; color: var(--muted); text-align: left; padding-bottom: .4rem; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
table.note th { font-weight: normal; color: var(--muted); }
nav#contents ul, nav.topbar ul, nav.sidebar ul { list-style: none; padding-left: 0; }
nav#contents li { margin: .15rem 0; } nav#contents li:not(.front) { padding-left: 1.2rem; }
/* the chapters within reach: a bar at the top of a narrow window, a side bar beside a wide one */
nav.topbar { position: sticky; top: 0; z-index: 10; display: flex; gap: .9rem; align-items: baseline;
  background: rgba(255, 255, 255, .97); border-bottom: 1px solid var(--rule); padding: .4rem 0;
  margin: -1rem 0 1rem; font: .85rem/1.35 system-ui, sans-serif; overflow-x: auto; white-space: nowrap; }
nav.topbar .chapter-numbers { flex: 1; display: flex; gap: .2rem; }
nav.topbar .chapter-numbers a { min-width: 1.6rem; text-align: center; padding: .05rem 0; border-radius: 3px; }
nav.topbar .chapter-numbers a:hover { background: #eef3fa; text-decoration: none; }
nav.sidebar li { margin: .25rem 0; } nav.sidebar li:not(.front) { padding-left: .8rem; }
nav.sidebar { display: none; }
@media (min-width: 80rem) {
  nav.topbar { display: none; }
  nav.sidebar { display: block; position: fixed; top: 0; bottom: 0; left: 0; box-sizing: border-box;
    width: min(17rem, calc(50vw - 24.5rem)); overflow-y: auto; padding: 1.5rem .9rem;
    border-right: 1px solid var(--rule); font: .78rem/1.35 system-ui, sans-serif; }
  nav.sidebar .sidebar-title { font-weight: 600; }
}
[id] { scroll-margin-top: 3rem; }
h2 a.anchor, h3 a.anchor, h4 a.anchor { margin-left: .4rem; color: var(--muted); opacity: .35; font-weight: normal; }
h2:hover a.anchor, h3:hover a.anchor, h4:hover a.anchor, a.anchor:focus { opacity: 1; }
a.anchor::before { content: "#"; }
p.back { font: .8rem system-ui, sans-serif; text-align: right; margin-top: 2rem; }
figure.figure a.zoom { cursor: zoom-in; }
div.output { overflow-x: auto; }
/* a phone: nothing wider than the screen; a wide table or formula scrolls inside its own box (on
   screen only: a printed page is as narrow, and a printed table does not scroll) */
@media screen and (max-width: 48rem) {
  html { font-size: 16px; } body { padding: 0 .75rem; margin-top: 1rem; overflow-wrap: anywhere; }
  table { display: block; overflow-x: auto; max-width: 100%; } .equation { overflow-x: auto; }
  pre { overflow-wrap: normal; }
  span.imath { display: inline-block; max-width: 100%; overflow-x: auto; overflow-y: hidden; vertical-align: middle; }
}
.live { border: 1px dashed var(--accent); padding: .4rem .8rem; font-size: .9rem; }
.tex-error { color: #b00; background: #fee; }
ol.references li { margin-bottom: .4rem; }
section.appendix h2.appendix-title { font-size: 1.45rem; }
/* printed (make pdf, or the browser's Print): A4, the running title at the head of every page but
   the first, its number at the foot; each chapter, the references and each appendix on a new page;
   a figure never parted from its caption, and nothing forces a break before a figure */
@page { size: A4; margin: 18mm 16mm 17mm;
  @top-center { content: RUNNING_TITLE; font: italic 8.5pt "Latin Modern Roman", "STIX Two Text", serif;
                color: #5a5a5f; vertical-align: bottom; padding-bottom: 3mm; }
  @bottom-center { content: counter(page) " / " counter(pages); font: 9pt "Latin Modern Roman", "STIX Two Text", serif;
                   color: #5a5a5f; vertical-align: top; padding-top: 3mm; } }
@page :first { @top-center { content: none; } @bottom-center { content: none; } }
@media print {
  html { font-size: 11pt; } body { max-width: none; margin: 0; padding: 0; }
  details.code, nav.topbar, nav.sidebar, a.anchor, p.back { display: none; }
  section.chapter, #references, section.appendix { break-before: page; }
  [id] { scroll-margin-top: 0; }
  a { color: inherit; } h2, h3, h4 { break-after: avoid; } .equation { break-inside: avoid; }
  /* a table stays whole, but one of 6 rows or more may break between its rows (its head repeated) */
  table { break-inside: avoid; } table:has(tbody > tr:nth-child(6)) { break-inside: auto; }
  tr { break-inside: avoid; } caption { break-after: avoid; }
  tbody tr:first-child, tbody tr:nth-last-child(2) { break-after: avoid; }  /* no row alone on a page */
  pre { white-space: pre-wrap; overflow: visible; orphans: 4; widows: 4; }
  /* a wide printed block (a table of numbers): its type small enough for its longest line to fit
     the 178 mm of text less the block's padding (a monospace character is 0.6 em wide), down to 4.5 pt;
     its lines never wrap */
  pre.output.wide { white-space: pre; overflow: hidden; font-size: max(4.5pt, min(.82rem, calc((176mm - 1.6rem - 3px) / (.61 * var(--cols))))); }
  figure.figure { break-inside: avoid; break-before: auto; margin: 1rem 0; }
  figure.figure img { max-height: 80mm; width: auto; }
}
"""


def _css_string(text: str) -> str:
    """``text`` as a CSS string literal."""
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def page_html(front, chapters_html, biblio, note, appendices_html="", nav="") -> str:
    css = _CSS.replace("RUNNING_TITLE", _css_string(RUNNING_TITLE))
    return "\n".join([
        "<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{html.escape(TITLE)} — a reproduction</title>",
        f"<style>{css}{_pygments_css()}</style></head><body>",
        nav, front, "<main>", chapters_html, "</main>", biblio, appendices_html, note, "</body></html>\n"])
