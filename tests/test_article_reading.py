"""The article as a reader meets it: references by number, clean captions, outputs worth reading,
and a page one can find one's way in on a phone and on a wide screen (headless Chromium).

Built once from the committed notebooks (nothing re-executed).  Without a browser: no figure or
table is cited by its file name, no caption holds a stray backslash, no log line, design repr or
printed Markdown table is shown, Table 1 is shown once; the same rules on a small notebook made
here.  In Chromium: at 390 px nothing scrolls sideways and the contents stay at the top of the
window; at 1440 px they are a side bar; every heading is an anchor, every chapter ends with a way
back to the contents, and every figure opens full size.
"""
from __future__ import annotations

import html
import re

import nbformat
import pytest

from prr3.article.notebook import HIDE_OUTPUT_TAG
from prr3.article.site import build_site
from prr3.reproduce import FIGURE_DIR

from _chromium import page
# the committed article, built once for this module, and a local server for it (base URL)
from test_site import _png_output, article, server  # noqa: F401 (fixtures)


def _prose(text: str) -> str:
    """The page's prose: code folded under "Code", printed outputs, formulas, style and tags removed."""
    for pattern in (r"<style>.*?</style>", r"<details.*?</details>", r"<pre.*?</pre>", r"<math.*?</math>"):
        text = re.sub(pattern, " ", text, flags=re.S)
    return html.unescape(re.sub(r"<[^>]+>", " ", text))


def _outputs(text: str) -> list:
    return [html.unescape(m) for m in re.findall(r'<pre class="output[^"]*">(.*?)</pre>', text, re.S)]


def test_figures_and_tables_are_cited_by_number_not_by_file_name(article):
    prose = _prose(article.index.read_text(encoding="utf-8"))
    stems = {p.stem for p in FIGURE_DIR.glob("*.png")} | {p.stem for p in FIGURE_DIR.glob("table*.csv")}
    assert len(stems) > 20
    named = sorted(s for s in stems if re.search(rf"(?<![\w/.]){re.escape(s)}(?!\w)", prose))
    assert named == []
    assert "Figure S3" in prose and "Figure S7" in prose


def test_no_caption_holds_a_stray_backslash(article):
    text = article.index.read_text(encoding="utf-8")
    captions = re.findall(r"<(figcaption|caption)>(.*?)</\1>", text, re.S)
    assert len(captions) >= len(article.figures) > 20
    bad = [c for _, c in captions if "\\" in _prose(c)]
    assert bad == []
    assert any("|sin γ|" in _prose(c) for _, c in captions)  # the README's "\|sin γ\|", unescaped


def test_outputs_a_reader_wants(article):
    text = article.index.read_text(encoding="utf-8")
    outs = _outputs(text)
    assert outs, "no printed output at all?"
    for o in outs:
        assert not re.search(r"\b(RPR|RRR)?Design\(R=", o), o[:120]
        assert not re.search(r"(?m)^\s*wrote \S+\.(csv|md|png|pdf|json)\s*$", o), o[:120]
        assert "computed with prr3" not in o, o[:120]
        assert not re.search(r"(?m)^\s*\|.*\|\s*$\n^\s*\|[\s:|-]+\|\s*$", o), o[:120]  # a Markdown table as text
    assert text.count('id="table-1"') == 1
    assert not [o for o in outs if re.search(r"paper\s+paper protocol", o)]  # Table 1 not printed beside it
    # chapter 8's table of the three architectures is an HTML table
    ch8 = re.search(r'<section class="chapter" id="chapter-8".*?</section>', text, re.S).group(0)
    assert re.search(r"<th>architecture</th>", ch8)


def test_hidden_outputs_printed_tables_and_file_names_on_a_small_notebook(tmp_path):
    hidden = nbformat.v4.new_code_cell("print(design)", metadata={"tags": [HIDE_OUTPUT_TAG]})
    hidden.outputs = [nbformat.v4.new_output("stream", name="stdout", text="Design(R=1.0)\nwrote a.csv\n")]
    shown = nbformat.v4.new_code_cell("print(table)")
    shown.outputs = [nbformat.v4.new_output("stream", name="stdout",
                                            text="before\n| a | b |\n|---|---|\n| 1 | 2 |\nafter\n")]
    md = nbformat.v4.new_code_cell("display(markdown)")
    md.outputs = [nbformat.v4.new_output("display_data", data={"text/markdown": "| c |\n|---|\n| 3 |",
                                                               "text/plain": "| c |"})]
    _save = nbformat.v4.new_code_cell('save_figure(fig, "fig_thing", out_dir)')
    _save.outputs = [_png_output(tmp_path)]
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_markdown_cell("# One\n\nThe picture `fig_thing` and `figures/fig_thing.png`."),
                hidden, shown, md, _save]
    nbformat.write(nb, tmp_path / "01_one.ipynb")
    (tmp_path / "README.md").write_text("| what | file |\n|---|---|\n"
                                        "| the \\|x\\| picture | `figures/fig_thing.png` |\n", encoding="utf-8")
    art = build_site(tmp_path / "html", notebook_dir=tmp_path, figure_dir=tmp_path, readme=tmp_path / "README.md")
    text = art.index.read_text(encoding="utf-8")
    assert "Design(R=1.0)" not in text and "wrote a.csv" not in text
    assert '<pre class="output">before</pre>' in text and '<pre class="output">after</pre>' in text
    assert "<td>1</td>" in text and "<td>2</td>" in text and "<td>3</td>" in text
    chapter = re.search(r'<section class="chapter".*?</section>', text, re.S).group(0)
    assert chapter.count('<a class="xref" href="#fig-s1">Figure S1</a>') == 2 and "fig_thing" not in _prose(text)
    assert "<b>Figure S1.</b> The |x| picture." in text


# ---------------------------------------------------------------------------- in Chromium

def _visible_links(pg, selector):
    return pg.evaluate(f"Array.from(document.querySelectorAll('{selector} a')).filter(a => "
                       "a.getBoundingClientRect().height > 0).map(a => a.getAttribute('href'))")


def test_on_a_phone_nothing_scrolls_sideways_and_the_contents_stay_in_reach(article, server):
    with page(390, 844) as (pg, net):
        pg.goto(f"{server}/index.html", wait_until="load")
        assert pg.evaluate("document.documentElement.scrollWidth") <= 390
        assert pg.evaluate("getComputedStyle(document.querySelector('nav.sidebar')).display") == "none"
        # half-way down the page the bar is still at the top of the window
        pg.evaluate("window.scrollTo(0, document.body.scrollHeight / 2)")
        box = pg.evaluate("(() => {const r = document.querySelector('nav.topbar').getBoundingClientRect(); "
                          "return [r.top, r.height]})()")
        assert abs(box[0]) < 1 and box[1] > 10
        chapters = [f"#{c.anchor}" for c in article.chapters]
        assert [h for h in _visible_links(pg, "nav.topbar") if h in chapters] == chapters
        target = article.chapters[4].anchor
        pg.click(f'nav.topbar a[href="#{target}"]')
        pg.wait_for_function(f"Math.abs(document.getElementById('{target}').getBoundingClientRect().top) < 80")
        bar = pg.evaluate("document.querySelector('nav.topbar').getBoundingClientRect().bottom")
        top = pg.evaluate(f"document.getElementById('{target}').getBoundingClientRect().top")
        assert top >= bar - 1, (top, bar)  # the chapter's title is not under the bar
        assert pg.evaluate("document.documentElement.scrollWidth") <= 390
        assert net.blocked == [] and net.failed == []


def test_on_a_wide_screen_the_contents_are_a_side_bar(article, server):
    with page(1440, 900) as (pg, net):
        pg.goto(f"{server}/index.html", wait_until="load")
        assert pg.evaluate("getComputedStyle(document.querySelector('nav.topbar')).display") == "none"
        pg.evaluate("window.scrollTo(0, document.body.scrollHeight * 0.7)")
        chapters = [f"#{c.anchor}" for c in article.chapters]
        assert [h for h in _visible_links(pg, "nav.sidebar") if h in chapters] == chapters
        side = pg.evaluate("document.querySelector('nav.sidebar').getBoundingClientRect().right")
        text = pg.evaluate("document.querySelector('main').getBoundingClientRect().left")
        assert side <= text, (side, text)  # beside the text, not over it
        assert pg.evaluate("document.documentElement.scrollWidth") <= 1440


def test_headings_are_anchors_chapters_lead_back_and_figures_open_full_size(article, server):
    with page(1100, 900) as (pg, net):
        pg.goto(f"{server}/index.html", wait_until="load")
        heads = pg.evaluate("Array.from(document.querySelectorAll('section.chapter :is(h2, h3, h4)')).map(h => "
                            "[h.id, (h.querySelector('a.anchor') || {}).hash || ''])")
        assert len(heads) > 3 * len(article.chapters)
        assert [h for h in heads if not h[0] or h[1] != "#" + h[0]] == []
        assert len({h[0] for h in heads}) == len(heads)
        backs = pg.evaluate("Array.from(document.querySelectorAll('section.chapter')).map(s => "
                            "(s.querySelector(':scope > p.back a') || {}).hash || '')")
        assert backs == ["#contents"] * len(article.chapters)
        zooms = pg.evaluate("Array.from(document.querySelectorAll('figure.figure img')).map(i => "
                            "[i.getAttribute('src'), i.closest('a.zoom') ? i.closest('a.zoom').getAttribute('href') : ''])")
        assert len(zooms) == len(article.figures) and [z for z in zooms if z[0] != z[1]] == []
        # a click on the widest figure opens its picture at its own size
        widest = max(article.figures, key=lambda f: (article.index.parent / f.src).stat().st_size)
        pg.click(f"#{widest.anchor} a.zoom")
        pg.wait_for_url(re.compile(re.escape(widest.src) + "$"))
        natural = pg.evaluate("document.images[0].naturalWidth")
        assert natural > 1100


def test_a_panel_of_a_figure_links_to_the_figure():
    from prr3.article.xref import Refs, linkify
    refs = Refs()
    refs.figures.update({"4": "fig-4", "S2": "fig-s2"})
    assert linkify("the paper's Fig. 4a and Figure S2", refs) == (
        'the paper&#x27;s <a class="xref" href="#fig-4">Fig. 4a</a> and <a class="xref" href="#fig-s2">Figure S2</a>')
    assert linkify("Figure 5b", refs) == "Figure 5b"  # no Figure 5: plain text


def test_what_the_reproduction_adds_names_its_extensions(article):
    text = article.index.read_text(encoding="utf-8")
    adds = _prose(re.search(r"<h2>What this reproduction adds</h2><ul>(.*?)</ul>", text, re.S).group(1))
    for claim in ("3-RPR", "3-RRR", "characteristic length", "atlas", "assembly mode", "architecture"):
        assert claim in adds, claim
    assert re.search(r'<h2>What this reproduction adds</h2><ul>.*?<a class="xref" href="#chapter-8">chapter 8</a>',
                     text, re.S)


def test_printed_wide_outputs_fit_the_page_without_wrapping(article, server):
    """Printed (A4, 176 mm of text), a wide block of numbers is set in type small enough that its
    longest line fits (a block too wide even for 4.5 pt type, a sentence, keeps its type and wraps)."""
    text = article.index.read_text(encoding="utf-8")
    wide = re.findall(r'<pre class="output wide" style="--cols: (\d+)">', text)
    assert len(wide) > 10 and all(88 < int(c) <= 170 for c in wide)
    with page(665, 900) as (pg, net):
        pg.goto(f"{server}/index.html", wait_until="load")
        pg.emulate_media(media="print")
        boxes = pg.evaluate("Array.from(document.querySelectorAll('pre.output.wide')).map(p => "
                            "[p.scrollWidth, p.clientWidth, parseFloat(getComputedStyle(p).fontSize)])")
    assert len(boxes) == len(wide)
    assert [b for b in boxes if b[0] > b[1] + 1] == []  # every line within the block's width
    assert min(b[2] for b in boxes) >= 4.5 * 96 / 72 - 0.01  # never below 4.5 pt


def test_every_number_of_an_equation_range_or_list_is_a_link():
    from prr3.article.xref import Refs, linkify
    refs = Refs()
    refs.equations.update({"4a": "eq-tag-4a", "4b": "eq-tag-4b", "1c": "eq-tag-1c"})
    assert linkify("eqs. (4a)–(4b) hold", refs) == (
        '<a class="xref" href="#eq-tag-4a">eqs. (4a</a>)–(<a class="xref" href="#eq-tag-4b">4b</a>) hold')
    assert linkify("Eqs. (1c) and (2c)", refs) == '<a class="xref" href="#eq-tag-1c">Eqs. (1c</a>) and (2c)'
    assert linkify("eq. (4b) and 5 more", refs) == '<a class="xref" href="#eq-tag-4b">eq. (4b</a>) and 5 more'
