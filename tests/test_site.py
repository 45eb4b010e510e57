"""The web article: ``python -m prr3 html`` builds it, ``pdf`` prints it; headless Chromium reads it.

The article is built once per module from the committed notebooks (their
stored outputs: nothing is re-executed).  Without a browser: its structure,
that it references nothing on the network (a page that did is detected), that
every in-page link has a target, the numbering and cross-references on a small
notebook made here.  In Chromium (Playwright, tests/_chromium.py), with the
network cut off: no failed request, every image decoded, every equation a
MathML box of non-zero size and no raw TeX in the text, every cross-reference
resolving, one visible section per notebook, formulas drawn in a math font; and
the PDF has a page for each chapter or more, page numbers and the running title,
one bookmark per chapter, every figure on the page of its caption, and no link to
a file of the build machine.  The repository's documents (docs/*.md) are the
article's appendices, and every link to one of them points at its appendix.
"""
from __future__ import annotations

import functools
import html.parser
import http.server
import io
import os
import re
import shutil
import subprocess
import sys
import threading
import unicodedata
from pathlib import Path

import nbformat
import pytest

from prr3 import __version__
from prr3.article.mathml import UnsupportedTeX, math_alphanumeric, split_tag_label, tex_to_mathml
from prr3.reproduce import FIGURE_DIR, NOTEBOOK_DIR, ROOT
from prr3.article.htmltable import table_html
from prr3.article.page import RUNNING_TITLE
from prr3.article.pdf import build_pdf
from prr3.article.readme import readme_figure_table
from prr3.article.site import TITLE, build_site

from _chromium import page, require_browser


# ---------------------------------------------------------------------------- helpers

class _Scan(html.parser.HTMLParser):
    """Resources a page loads (src, <link href>, CSS url()), its ids, its in-page links, its scripts."""

    _URL = re.compile(r"""url\(\s*['"]?([^'")\s]+)|@import\s+['"]([^'"]+)""")

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.resources, self.ids, self.hashes, self.scripts, self.links = [], set(), [], 0, []
        self._in_style = False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        for key in ("src", "data", "poster"):
            if a.get(key) and tag in ("img", "script", "iframe", "embed", "object", "video", "audio", "source",
                                      "track", "input"):
                self.resources.append(a[key])
        if a.get("srcset"):
            self.resources += [part.split()[0] for part in a["srcset"].split(",") if part.strip()]
        if tag == "link" and a.get("href"):
            self.resources.append(a["href"])
        if a.get("style"):
            self.resources += [u or i for u, i in self._URL.findall(a["style"])]
        if tag == "script":
            self.scripts += 1
        if tag == "style":
            self._in_style = True
        if tag == "a" and a.get("href"):
            (self.hashes if a["href"].startswith("#") else self.links).append(a["href"])

    def handle_endtag(self, tag):
        if tag == "style":
            self._in_style = False

    def handle_data(self, data):
        if self._in_style:
            self.resources += [u or i for u, i in self._URL.findall(data)]


def scan(path) -> _Scan:
    s = _Scan()
    s.feed(Path(path).read_text(encoding="utf-8"))
    return s


def network_resources(path) -> list:
    """Resources of the page at ``path`` that would be fetched from another machine."""
    return [u for u in scan(path).resources if re.match(r"^(https?:)?//", u.strip(), re.I)]


def _notebook(path, cells):
    nb = nbformat.v4.new_notebook()
    nb.cells = cells
    nbformat.write(nb, path)


def _png_output(tmp):
    """A display_data output holding a small real PNG."""
    import base64

    from PIL import Image
    buf = io.BytesIO()
    Image.new("RGB", (40, 30), (200, 30, 30)).save(buf, format="PNG")
    return nbformat.v4.new_output("display_data", data={"image/png": base64.b64encode(buf.getvalue()).decode(),
                                                        "text/plain": "<Figure>"})


# ---------------------------------------------------------------------------- the committed article

@pytest.fixture(scope="module")
def article(tmp_path_factory):
    return build_site(tmp_path_factory.mktemp("site") / "html", notebook_dir=NOTEBOOK_DIR, figure_dir=FIGURE_DIR)


def test_article_has_every_notebook_in_order(article):
    text = article.index.read_text(encoding="utf-8")
    notebooks = sorted(p.name for p in NOTEBOOK_DIR.glob("[0-9][0-9]_*.ipynb"))
    assert [c.path.name for c in article.chapters] == notebooks
    found = re.findall(r'<section class="chapter" id="chapter-(\d+)" data-notebook="([^"]+)"', text)
    assert [nb for _, nb in found] == notebooks
    assert [int(n) for n, _ in found] == [int(nb[:2]) for nb in notebooks]
    assert TITLE in text
    for author in ("Chablat", "Caro", "Wenger", "Angeles"):
        assert author in text
    assert not article.warnings, article.warnings


def test_article_figures_numbered_from_the_notebooks(article):
    out = article.index.parent
    labels = [f.label for f in article.figures]
    assert len(labels) == len(set(labels)), labels
    n_images = sum("image/png" in o.get("data", {})
                   for p in NOTEBOOK_DIR.glob("[0-9][0-9]_*.ipynb") for c in nbformat.read(p, 4).cells
                   if c.cell_type == "code" for o in c.outputs)
    assert len(article.figures) == n_images > 0
    text = article.index.read_text(encoding="utf-8")
    paper_seen = set()
    for f in article.figures:
        assert (out / f.src).is_file() and (out / f.src).stat().st_size > 0
        assert f'<figure id="{f.anchor}"' in text and f"<b>Figure {f.label}.</b>" in text
        m = re.match(r"fig(\d+)([a-z]?)_", f.stem or "")
        if m:  # the paper's Figure N is reproduced as Figure N, its image the committed figures/ PNG
            assert (out / f.src).read_bytes() == (FIGURE_DIR / f"{f.stem}.png").read_bytes()
        if m and m.group(1) + m.group(2) not in paper_seen:
            assert f.label == m.group(1) + m.group(2)
            paper_seen.add(f.label)
        else:  # added by the reproduction (or a second picture for the same paper figure)
            assert re.fullmatch(r"S\d+", f.label)
    supp = [int(f.label[1:]) for f in article.figures if f.label.startswith("S")]
    assert supp == list(range(1, len(supp) + 1))


def test_article_tables_equations_references_build_note(article):
    text = article.index.read_text(encoding="utf-8")
    if (FIGURE_DIR / "table1.csv").is_file():
        assert article.tables.get("1") == "table-1"
        rows = (FIGURE_DIR / "table1.csv").read_text(encoding="utf-8").strip().splitlines()
        table = re.search(r'<table class="data" id="table-1">(.*?)</table>', text, re.S).group(1)
        assert table.count("<tr>") == len(rows)
        for value in rows[1].split(",")[2:]:
            assert f">{value}<" in table
    for n, anchor in article.equations.items():
        assert f'<div class="equation" id="{anchor}">' in text and f'<span class="eqno">({n})</span>' in text
    assert article.references and article.references[0] == "chablat2002"
    refs = re.search(r'<ol class="references">(.*?)</ol>', text, re.S).group(1)
    assert refs.count("<li") == len(article.references)
    assert "The Isoconditioning Loci of Planar Three-DOF Parallel Manipulators" in refs and "2002" in refs
    note = re.search(r'<section id="build-note">(.*?)</section>', text, re.S).group(1)
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
    import numpy
    assert f"<td>{__version__}</td>" in note and head in note and f"<td>{numpy.__version__}</td>" in note
    assert re.search(r"<td>\d{4}-\d\d-\d\d \d\d:\d\d UTC</td>", note)


def test_replication_summary_lists_every_readme_figure(article):
    """The README's own "Replication summary" section when it has one (every figure and table of
    the paper), else a table generated from the README's figure table, every figure linked."""
    text = article.index.read_text(encoding="utf-8")
    summary = re.search(r'<section id="replication-summary">(.*?)</section>', text, re.S).group(1)
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    own = re.search(r"^#+ Replication summary\s*$(.*?)(?=^#+ )", readme, re.S | re.M)
    if own:
        # every figure of the paper is in it
        plain = re.sub(r"<[^>]+>", "", summary)
        covered = set()
        for a, b in re.findall(r"Fig(?:ure|s?\.)\s+(\d+)(?:\s*[-\u2013]\s*(\d+))?", plain):
            covered |= set(range(int(a), int(b or a) + 1))
        assert covered >= set(range(1, 9)), covered
        assert "Table 1" in plain
        return
    rows = readme_figure_table(ROOT / "README.md")
    assert rows
    anchors = {f.stem: f.anchor for f in article.figures}
    for _, files, _ in rows:
        stem = files[0].rpartition(".")[0]
        if stem in anchors:
            assert f'href="#{anchors[stem]}"' in summary, stem


def test_article_loads_nothing_from_the_network(article):
    s = scan(article.index)
    assert s.resources, "the page references no image at all?"
    assert network_resources(article.index) == []
    assert s.scripts == 0
    for r in s.resources:  # every resource is a file shipped next to the page
        assert (article.index.parent / r).is_file(), r


def test_network_check_catches_a_remote_resource(tmp_path):
    nbdir = tmp_path / "nb"
    nbdir.mkdir()
    _notebook(nbdir / "01_x.ipynb", [nbformat.v4.new_markdown_cell(
        '# 1. X\n\nA logo <img src="https://example.org/logo.png"> and '
        '<span style="background: url(//cdn.example.org/a.png)">x</span>.')])
    art = build_site(tmp_path / "html", notebook_dir=nbdir, figure_dir=tmp_path, readme=tmp_path / "none.md")
    assert network_resources(art.index) == ["https://example.org/logo.png", "//cdn.example.org/a.png"]


def test_every_in_page_link_has_a_target(article):
    s = scan(article.index)
    assert len(s.hashes) > 20
    missing = sorted({h for h in s.hashes if h[1:] not in s.ids})
    assert missing == []
    text = article.index.read_text(encoding="utf-8")
    # the notebooks' prose references became links: chapters, the paper's figures, Table 1
    assert re.search(r'<a class="xref" href="#chapter-\d+">(notebook|chapter)s? \d+</a>', text)
    assert re.search(r'<a class="xref" href="#fig-\d+">Fig(ure)?s?\.? \d+</a>', text)


def test_numbering_and_cross_references_on_a_small_notebook(tmp_path):
    nbdir, figs = tmp_path / "nb", tmp_path / "figs"
    nbdir.mkdir()
    figs.mkdir()
    (figs / "table1.csv").write_text("mode,value\n1,0.5\n2,0.25\n")
    (figs / "table_extra.csv").write_text("a,b\nx,1\n")
    code = nbformat.v4.new_code_cell('save_figure(fig, "fig2_thing", out_dir)\nsave_figure(g, "other", out_dir)')
    code.outputs = [_png_output(tmp_path), _png_output(tmp_path),
                    nbformat.v4.new_output("stream", name="stdout", text="wrote table1.csv\n")]
    _notebook(nbdir / "03_first.ipynb", [
        nbformat.v4.new_markdown_cell(
            "# Three\n\nSee Figure 2, Figs. 2–S1, Table 1, notebook 4, eq. (8c), $\\eqref{ik}$, \\eqref{ik} "
            "and [@gosselin1991; @chablat2002].\n\n$$a = b$$\n\n$$c = d \\tag{8c}$$\n\n$$e = f \\label{ik}$$"),
        code])
    _notebook(nbdir / "04_second.ipynb", [nbformat.v4.new_markdown_cell(
        "# Four\n\n$$g = h$$\n\nBack to chapter 3 and Figure S1; Figure 9 does not exist.")])
    art = build_site(tmp_path / "html", notebook_dir=nbdir, figure_dir=figs, readme=tmp_path / "none.md")
    assert [c.number for c in art.chapters] == [3, 4]
    assert [(f.label, f.stem) for f in art.figures] == [("2", "fig2_thing"), ("S1", "other")]
    assert art.equations == {"3.1": "eq-3-1", "8c": "eq-tag-8c", "3.2": "eq-ik", "4.1": "eq-4-1"}
    assert art.tables == {"1": "table-1", "S1": "table-s1"}
    assert art.references == ("chablat2002", "salisbury1982", "angeles1992", "gosselin1991", "chablat1998",
                              "gosselin1990", "golub1989")
    text = art.index.read_text(encoding="utf-8")
    for link in ('<a class="xref" href="#fig-2">Figure 2</a>', '<a class="xref" href="#fig-2">Figs. 2</a>–'
                 '<a class="xref" href="#fig-s1">S1</a>', '<a class="xref" href="#table-1">Table 1</a>',
                 '<a class="xref" href="#chapter-4">notebook 4</a>', '<a class="xref" href="#eq-tag-8c">eq. (8c</a>',
                 '<a class="xref" href="#eq-ik">(3.2)</a>', '<a class="xref" href="#chapter-3">chapter 3</a>',
                 '[<a class="cite" href="#ref-gosselin1991">4</a>, <a class="cite" href="#ref-chablat2002">1</a>]'):
        assert link in text, link
    assert "Figure 9 does not exist" in text  # no such figure: plain text, no dangling link
    assert text.index('id="table-1"') > text.index("wrote table1.csv")  # placed after the cell that wrote it
    assert text.index('id="table-s1"') < text.index('id="chapter-3"')  # never written: in the front matter
    s = scan(art.index)
    assert sorted({h for h in s.hashes if h[1:] not in s.ids}) == []
    assert not art.warnings


def test_bad_references_and_tex_are_reported(tmp_path):
    _notebook(tmp_path / "01_x.ipynb", [nbformat.v4.new_markdown_cell(
        "# X\n\n$\\eqref{nope}$ [@nobody] $\\notacommand{x}$")])
    art = build_site(tmp_path / "html", notebook_dir=tmp_path, figure_dir=tmp_path, readme=tmp_path / "none.md")
    assert len(art.warnings) == 3
    assert "nope" in art.warnings[0] and "nobody" in art.warnings[1] and "\\notacommand" in art.warnings[2]


def test_readme_replication_summary_section_is_used(tmp_path):
    _notebook(tmp_path / "01_x.ipynb", [nbformat.v4.new_markdown_cell("# X")])
    (tmp_path / "README.md").write_text("# R\n\n## Replication summary\n\n| a | b |\n|---|---|\n| Figure 6 | yes |\n\n"
                                        "## Next\n\nnot this\n")
    art = build_site(tmp_path / "html", notebook_dir=tmp_path, figure_dir=tmp_path, readme=tmp_path / "README.md")
    summary = re.search(r'<section id="replication-summary">(.*?)</section>',
                        art.index.read_text(encoding="utf-8"), re.S).group(1)
    assert "<table>" in summary and "<td>Figure 6</td>" in summary and "not this" not in summary


def test_docs_are_appendices_and_every_link_to_them_points_there(article):
    text = article.index.read_text(encoding="utf-8")
    docs = sorted((ROOT / "docs").glob("*.md"))
    assert docs and sorted(article.appendices) == [p.name for p in docs]
    toc = re.search(r'<nav id="contents">(.*?)</nav>', text, re.S).group(1)
    for p in docs:
        anchor = article.appendices[p.name]
        title = re.search(r"^#\s+(.+)$", p.read_text(encoding="utf-8"), re.M).group(1)
        m = re.search(rf'<section class="appendix" id="{anchor}"[^>]*><h2[^>]*>Appendix ([A-Z])\. (.*?)</h2>', text)
        assert m and re.sub(r"<[^>]+>", "", m.group(2)).startswith(title.split("*")[0].strip()), p.name
        assert f'href="#{anchor}"' in toc
    # docs/paper-notes.md first (Appendix A), then docs/bibliography.md
    assert text.index('id="appendix-paper-notes"') < text.index('id="appendix-bibliography"')
    # no link of the page leads off it except to the web (or to a figure's own picture, a file of the
    # site): nothing else relative, no file of this machine
    hrefs = re.findall(r'<a\b[^>]*\bhref="([^"]*)"', text)
    pictures = {f.src for f in article.figures}
    assert [h for h in hrefs if not re.match(r"^(#|https?://|mailto:)", h) and h not in pictures] == []
    assert "file:" not in text and str(ROOT) not in text
    # the README's replication summary links both documents: each link now points at its appendix
    summary = re.search(r'<section id="replication-summary">(.*?)</section>', text, re.S).group(1)
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    own = re.search(r"^#+ Replication summary\s*$(.*?)(?=^#+ )", readme, re.S | re.M)
    if own:
        for name in ("paper-notes.md", "bibliography.md"):
            n = len(re.findall(rf"\]\(docs/{re.escape(name)}[#)]", own.group(1)))
            assert summary.count(f'href="#{article.appendices[name]}"') >= n, name
    # a code span naming a document is a link to its appendix
    spans = re.findall(r'(<a\b[^>]*href="#([\w-]+)"[^>]*>)?<code>docs/([\w.-]+\.md)</code>', text)
    assert spans and all(a and anchor == article.appendices[name] for a, anchor, name in spans), spans


def test_links_to_the_docs_on_a_small_article(tmp_path):
    docs, nbdir = tmp_path / "docs", tmp_path / "notebooks"
    docs.mkdir()
    nbdir.mkdir()
    (docs / "notes.md").write_text("# Notes on *it*\n\nSee [the other](other.md#part), [a module](../prr3/x.py), "
                                   "[the web](https://example.org/a) and `docs/other.md`.\n\n## Part one\n\n$x^2$\n")
    (docs / "other.md").write_text("# Other things\n\nBack to [the notes](notes.md).\n\n$$y = 1$$\n")
    (tmp_path / "README.md").write_text("# R\n\n## Replication summary\n\nSlips in [the notes](docs/notes.md); "
                                        "[a script](scripts/run.sh).\n\n## Next\n")
    _notebook(nbdir / "01_x.ipynb", [nbformat.v4.new_markdown_cell(
        "# 1. X\n\n[other](../docs/other.md) and `docs/notes.md`; [in a link: `docs/notes.md`](../docs/notes.md)")])
    art = build_site(tmp_path / "html", notebook_dir=nbdir, figure_dir=tmp_path, readme=tmp_path / "README.md",
                     docs_dir=docs)
    assert art.appendices == {"notes.md": "appendix-notes", "other.md": "appendix-other"}
    assert not art.warnings
    text = art.index.read_text(encoding="utf-8")
    assert re.search(r'<h2 class="appendix-title" id="appendix-notes-title">Appendix A\. Notes on <em>it</em></h2>', text)
    assert '<h2 class="appendix-title" id="appendix-other-title">Appendix B. Other things</h2>' in text
    assert re.search(r'<h3 id="sec-part-one">Part one<a class="anchor" href="#sec-part-one"[^>]*></a></h3>', text)
    assert text.count('<div class="equation">') == 1
    for link in ('<a href="#appendix-notes" class="xref">the notes</a>',   # README -> docs/notes.md
                 '<a href="#appendix-other" class="xref">other</a>',       # notebook -> ../docs/other.md
                 '<a href="#appendix-other" class="xref">the other</a>',   # notes.md -> other.md#part
                 '<a href="#appendix-notes" class="xref">the notes</a>',   # other.md -> notes.md
                 '<a class="xref" href="#appendix-other"><code>docs/other.md</code></a>',
                 '<a class="xref" href="#appendix-notes"><code>docs/notes.md</code></a>',
                 '<a href="https://example.org/a">the web</a>'):
        assert link in text, link
    # a link inside a link is not made; a file that is not in the site keeps its text, not its link
    assert '<a href="#appendix-notes" class="xref">in a link: <code>docs/notes.md</code></a>' in text
    assert "a module" in text and "a script" in text
    assert [h for h in re.findall(r'href="([^"]*)"', text) if not re.match(r"^(#|https?://)", h)] == []
    s = scan(art.index)
    assert sorted({h for h in s.hashes if h[1:] not in s.ids}) == []
    none = build_site(tmp_path / "html2", notebook_dir=nbdir, figure_dir=tmp_path, readme=tmp_path / "README.md",
                      docs_dir=None)
    assert none.appendices == {} and 'class="appendix"' not in none.index.read_text(encoding="utf-8")


def test_table_html():
    assert table_html("") is None
    t = table_html("mode,matrix,exact\n1,A_bar,0.3847\n2,B,0.7109\n", anchor="table-1", caption="C")
    assert t.startswith('<table class="data" id="table-1">') and "<caption>C</caption>" in t
    assert t.count("<tr>") == 3 and '<td class="num">0.3847</td>' in t and "1/κ(<b>Ā</b>)" in t


# ---------------------------------------------------------------------------- TeX -> MathML

def test_math_alphanumeric_against_unicode_names():
    for variant, name in (("bold", "BOLD"), ("italic", "ITALIC"), ("bold-italic", "BOLD ITALIC"),
                          ("double-struck", "DOUBLE-STRUCK"), ("sans-serif", "SANS-SERIF"),
                          ("monospace", "MONOSPACE")):
        for ch in "AZaz":
            case = "CAPITAL" if ch.isupper() else "SMALL"
            mapped = math_alphanumeric(ch, variant)
            assert unicodedata.name(mapped).endswith(f"{name} {case} {ch.upper()}"), (variant, ch)
    greek = "ΑΡϴΣΩαρςσωϵϑϕ"
    for variant, name in (("bold", "BOLD"), ("italic", "ITALIC"), ("bold-italic", "BOLD ITALIC")):
        for ch in greek:
            # GREEK CAPITAL LETTER ALPHA -> MATHEMATICAL BOLD CAPITAL ALPHA (LUNATE EPSILON -> EPSILON)
            expect = (unicodedata.name(ch).replace("GREEK", f"MATHEMATICAL {name}").replace(" LETTER", "")
                      .replace("LUNATE ", ""))
            assert unicodedata.name(math_alphanumeric(ch, variant)) == expect, (variant, ch)
    assert math_alphanumeric("x", "fraktur") is None and math_alphanumeric("A", "normal") == "A"


def test_tex_to_mathml():
    m = tex_to_mathml(r"\bar{\mathbf A} = \mathbf B^{-1}\boldsymbol\rho", display=True)
    assert m.startswith("<math ") and 'display="block"' in m and "mathvariant=\"bold" not in m
    assert "\U0001D400" in m and "\U0001D401" in m and "\U0001D746" in m  # bold A, bold B, bold-italic rho
    assert split_tag_label(r"a = b \tag{8c} \label{eq:x}") == ("a = b", "8c", "eq:x")
    with pytest.raises(UnsupportedTeX, match=r"\\notacommand"):
        tex_to_mathml(r"\notacommand{x}")


def test_every_formula_of_the_notebooks_converts():
    from prr3.article.markdown import markdown_parser
    md = markdown_parser()
    n = 0
    for p in sorted(NOTEBOOK_DIR.glob("[0-9][0-9]_*.ipynb")):
        for cell in nbformat.read(p, 4).cells:
            if cell.cell_type != "markdown":
                continue
            stack = list(md.parse(cell.source))
            while stack:
                t = stack.pop()
                stack += t.children or []
                if t.type.startswith("math"):
                    tex_to_mathml(split_tag_label(t.content)[0], display="block" in t.type)
                    n += 1
    assert n > 50


# ---------------------------------------------------------------------------- command line

def test_cli_html(tmp_path):
    out = tmp_path / "web"
    r = subprocess.run([sys.executable, "-m", "prr3", "html", "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (out / "index.html").is_file() and "wrote" in r.stderr
    bad = tmp_path / "a-file"
    bad.write_text("x")
    for cmd in (["html", "--out", str(bad)], ["pdf", "--site", str(bad)]):
        r = subprocess.run([sys.executable, "-m", "prr3", *cmd], capture_output=True, text=True)
        assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and cmd[1] in r.stderr, r.stderr


# ---------------------------------------------------------------------------- in Chromium

@pytest.fixture(scope="module")
def server(article):
    handler = functools.partial(_QuietHandler, directory=str(article.index.parent))
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    t = threading.Thread(target=httpd.serve_forever, daemon=True)
    t.start()
    yield f"http://127.0.0.1:{httpd.server_address[1]}"
    httpd.shutdown()
    httpd.server_close()


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


_RAW_TEX = r"""() => {
  const w = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT, {acceptNode: n =>
      n.parentElement.closest('pre, code, details, math, style') ? NodeFilter.FILTER_REJECT : NodeFilter.FILTER_ACCEPT});
  const bad = [];
  while (w.nextNode()) { const t = w.currentNode.data; if (/\\[A-Za-z]{2,}|\$\$|\$\\|\\\(/.test(t)) bad.push(t.trim().slice(0, 80)); }
  return bad; }"""


@pytest.fixture(scope="module")
def loaded(article, server):
    """``(page, NetLog)``: the article opened in headless Chromium (1100 x 900), shared by the tests."""
    with page(1100, 900) as (pg, net):
        pg.goto(f"{server}/index.html", wait_until="load")
        yield pg, net


def test_article_in_headless_chromium(article, loaded, tmp_path):
    from PIL import Image
    pg, net = loaded
    assert pg.title().startswith(TITLE)
    assert net.blocked == [] and net.failed == [] and net.errors == []
    # every image decoded (the page has no lazy images: all load with the page)
    imgs = pg.evaluate("Array.from(document.images).map(i => [i.getAttribute('src'), i.complete, i.naturalWidth])")
    assert len(imgs) == len(article.figures) > 0
    assert [src for src, ok, w in imgs if not ok or w == 0] == []
    # every equation rendered as a MathML box, and no TeX left in the text
    boxes = pg.evaluate("Array.from(document.querySelectorAll('math')).map(m => "
                        "{const r = m.getBoundingClientRect(); return [r.width, r.height]})")
    n_math = article.index.read_text(encoding="utf-8").count("<math ")
    assert len(boxes) == n_math > 50
    assert [b for b in boxes if not (b[0] > 0 and b[1] > 0)] == []
    assert pg.evaluate("document.querySelectorAll('math merror, .tex-error').length") == 0
    assert pg.evaluate(_RAW_TEX) == []
    # every cross-reference resolves to an element of the page
    hashes = pg.evaluate("Array.from(document.querySelectorAll('a[href^=\"#\"]')).map(a => a.getAttribute('href'))")
    assert len(hashes) > 20
    assert [h for h in hashes if pg.evaluate("h => !document.getElementById(h.slice(1))", h)] == []
    # every chapter is on the page, visible, under its title
    sections = pg.evaluate("Array.from(document.querySelectorAll('section.chapter')).map(s => "
                           "[s.dataset.notebook, s.getBoundingClientRect().height, "
                           "s.querySelector('.chapter-title') ? s.querySelector('.chapter-title').textContent : ''])")
    assert [s[0] for s in sections] == [c.path.name for c in article.chapters]
    for (name, height, title), ch in zip(sections, article.chapters):
        assert height > 100 and title.strip(), (name, height, title)
    # following a link scrolls to its target
    pg.click(f'nav#contents a[href="#{article.chapters[-1].anchor}"]')
    # (the title lands just below the bar at the top of the window: its scroll-margin-top)
    pg.wait_for_function(f"Math.abs(document.getElementById('{article.chapters[-1].anchor}')"
                         ".getBoundingClientRect().top - 51) < 10")
    shot = pg.screenshot()
    (tmp_path / "chapter.png").write_bytes(shot)
    colours = len(Image.open(io.BytesIO(shot)).convert("RGB").resize((120, 90)).getcolors(1 << 16) or ())
    assert colours > 20, f"screenshot looks blank ({colours} colours)"


_MATH_FONTS = ("Latin Modern Math", "STIX Two Math")


def _math_font_missing() -> str | None:
    """Why no math font the page names is installed, or None (also when fontconfig cannot tell)."""
    fc = shutil.which("fc-list")
    if fc is None:
        return None
    families = subprocess.run([fc, ":", "family"], capture_output=True, text=True).stdout
    if any(f in families for f in _MATH_FONTS):
        return None
    return "no math font installed (apt-get install fonts-lmodern; .ci/run installs it)"


def test_formulas_are_drawn_in_a_math_font(loaded):
    """The glyphs of the formulas come from an OpenType math font, not a text-font fallback."""
    require_browser()
    why = _math_font_missing()
    if why:
        if os.environ.get("PRR3_REQUIRE_BROWSER"):
            pytest.fail(f"PRR3_REQUIRE_BROWSER is set but {why}")
        pytest.skip(why)
    pg, _ = loaded
    family = pg.evaluate("getComputedStyle(document.querySelector('math')).fontFamily")
    assert family.strip('"').startswith(_MATH_FONTS[0]), family
    # the fonts Chromium drew the glyphs with (DevTools protocol), one token in 25 of the formulas
    cdp = pg.context.new_cdp_session(pg)
    cdp.send("DOM.enable")
    cdp.send("CSS.enable")
    root = cdp.send("DOM.getDocument", {"depth": 0})["root"]["nodeId"]
    tokens = cdp.send("DOM.querySelectorAll", {"nodeId": root, "selector": "math mi, math mn, math mo"})["nodeIds"]
    assert len(tokens) > 500
    glyphs = {}
    for node in tokens[::25]:
        for f in cdp.send("CSS.getPlatformFontsForNode", {"nodeId": node})["fonts"]:
            glyphs[f["familyName"]] = glyphs.get(f["familyName"], 0) + f["glyphCount"]
    assert sum(glyphs.values()) > 50
    assert [f for f in glyphs if f not in _MATH_FONTS] == [], glyphs


@pytest.fixture(scope="module")
def printed(article, tmp_path_factory):
    require_browser()
    return build_pdf(article.index, tmp_path_factory.mktemp("pdf") / "article.pdf")


def _images(resources) -> int:
    """Image XObjects of a page's (or form's) resources, forms included (nothing decoded)."""
    xobjects = resources.get("/XObject") if resources else None
    n = 0
    for ref in (xobjects.get_object().values() if xobjects else ()):
        o = ref.get_object()
        n += 1 if o.get("/Subtype") == "/Image" else _images(o.get("/Resources")) if o.get("/Subtype") == "/Form" else 0
    return n


def _plain(fragment: str) -> str:
    import html as _html
    return "".join(_html.unescape(re.sub(r"<[^>]+>", "", fragment)).split())


def test_pdf_pages_numbers_bookmarks_captions_links(article, printed):
    from pypdf import PdfReader
    reader = PdfReader(str(printed))
    n = len(reader.pages)
    texts = {}

    def text_of(k):  # page k (from 0), its text extracted once
        if k not in texts:
            texts[k] = reader.pages[k].extract_text()
        return texts[k]

    # each chapter, the references and each appendix start on a new page, after the front matter
    assert n >= len(article.chapters) + len(article.appendices) + 2
    first = text_of(0)
    assert "Isoconditioning" in first and "Chablat" in first
    assert RUNNING_TITLE not in first and f"1 / {n}" not in first  # the title page has neither
    # every other page: the running title at its head, "k / n" at its foot (a sample of pages)
    for k in sorted({2, n // 2, n}):
        t = text_of(k - 1)
        assert RUNNING_TITLE in " ".join(t.split()) and re.search(rf"(?m)^\s*{k} / {n}\s*$", t), (k, t[:200])
    # bookmarks: one top-level entry per chapter, in order, opening its first page; appendices too
    top = [(e, i) for i, e in enumerate(reader.outline) if not isinstance(e, list)]
    kids = {i: reader.outline[i + 1] for _, i in top if i + 1 < len(reader.outline)
            and isinstance(reader.outline[i + 1], list)}
    titles = [_plain(str(e.title)) for e, _ in top]
    text = article.index.read_text(encoding="utf-8")
    chapter_titles = [_plain(t) for t in re.findall(r'<h2 id="chapter-\d+-title" class="chapter-title">(.*?)</h2>', text)]
    assert len(chapter_titles) == len(article.chapters)
    assert [t for t in titles if t in chapter_titles] == chapter_titles  # each once, in reading order
    pages = [reader.get_destination_page_number(e) for e, _ in top]
    assert pages == sorted(pages) and pages[0] == 0
    for (e, i), t in zip(top, titles):
        if t in chapter_titles:
            start = "".join(text_of(reader.get_destination_page_number(e)).split())
            head = re.match(r"[ -~]*", t).group(0)[:30]  # up to its first formula (extracted out of order)
            assert len(head) >= 10 and head in start[:400], t
    assert sum(bool(kids.get(i)) for e, i in top if _plain(str(e.title)) in chapter_titles) >= len(chapter_titles) // 2
    assert sum(t.startswith("Appendix") for t in titles) == len(article.appendices) > 0
    assert reader.page_mode == "/UseOutlines" and "Chablat" in reader.metadata.author
    # every figure is on the page of its caption (a figure moved to the next page takes its caption)
    images = [_images(p.get("/Resources").get_object()) for p in reader.pages]
    assert sum(images) == len(article.figures)
    for k, m in enumerate(images):
        if m:
            captions = re.findall(r"(?m)^Figure S?\d+[a-z]?\. ", text_of(k))
            assert len(captions) >= m, (k + 1, m, captions)
    # links: to the web, or inside the PDF (the appendices' anchors are its named destinations)
    uris = [a.get_object()["/A"].get("/URI") for p in reader.pages for a in (p.get("/Annots") or ())
            if a.get_object().get("/A", {}).get("/S") == "/URI"]
    assert [u for u in uris if not re.match(r"^https?://", str(u))] == []
    dests = reader.named_destinations
    for anchor in article.appendices.values():
        assert f"/{anchor}" in dests or anchor in dests, anchor
