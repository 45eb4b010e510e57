"""The paper's numbered equations in the article (issue 20): shown, tagged once, and linked.

Every equation number the chapters' prose cites ("eq. (8c)", "eqs. (9a)–(9f)", read with the
article's own pattern, :data:`prr3.article.xref._XREF`) must be the ``\\tag{..}`` of exactly one
display equation of the article, shown no later than the first chapter that cites it; every
equation the paper numbers is shown; each tagged equation converts to MathML; and the article's
own passes (:func:`prr3.article.numbering.number_equations`, :func:`prr3.article.xref.linkify`,
:class:`prr3.article.markdown.Renderer`) turn every citation into a link to that equation.
Only the committed notebooks are read: nothing is executed, no browser.
"""
from __future__ import annotations

import re
from collections import Counter

import pytest

from prr3.article.markdown import Renderer, markdown_parser
from prr3.article.mathml import split_tag_label
from prr3.article.notebook import chapters, read_notebook
from prr3.article.numbering import Plan, number_equations
from prr3.article.xref import _XREF, Refs, linkify, math_html
from prr3.checkout import NOTEBOOK_DIR

# The equation numbers printed in the paper (Chablat, Caro, Wenger, Angeles), in its order:
# (1a-c) loop velocities, (2a-c) their projections, (3) A t = B rho_dot, (4a-b) A and B,
# (5) kappa, (6) A_1 and A_2, (7) A_bar, (8a-d) l_i, k_i, m_i, gamma_i, (9a-f) isotropy of
# K_bar, (10a-d) the conditions derived from it.
PAPER_EQUATIONS = ("1a 1b 1c 2a 2b 2c 3 4a 4b 5 6 7 8a 8b 8c 8d "
                   "9a 9b 9c 9d 9e 9f 10a 10b 10c 10d").split()


def _walk(tokens):
    stack = list(tokens)[::-1]
    while stack:
        t = stack.pop()
        yield t
        stack.extend((t.children or [])[::-1])


@pytest.fixture(scope="module")
def article():
    """Per chapter, in the article's order: (chapter, notebook, {cell index: tokens})."""
    md = markdown_parser()
    out = []
    for ch in chapters(NOTEBOOK_DIR):
        nb = read_notebook(ch.path)
        out.append((ch, nb, {ci: md.parse(c.source) for ci, c in enumerate(nb.cells) if c.cell_type == "markdown"}))
    assert [ch.number for ch, _, _ in out] == sorted(ch.number for ch, _, _ in out) and len(out) >= 3
    return out


def _citations(tokens):
    """(number, matched text) of every equation citation in the prose (text tokens) of one cell."""
    for t in _walk(tokens):
        if t.type == "text":
            for m in _XREF.finditer(t.content):
                if m.group("eq"):  # each number of "eq. (8c)", "eqs. (4a)–(4b)", "Eqs. (1c) and (2c)"
                    for num in re.findall(r"\d+[a-z]?", m.group("en")):
                        yield num, m.group(0)


def _tags(tokens):
    """The \\tag of every display equation of one cell (None for an untagged one) and its TeX."""
    for t in _walk(tokens):
        if t.type in ("math_block", "math_block_label"):
            tex, tag, _ = split_tag_label(t.content)
            yield tag, tex


def test_every_cited_equation_is_shown_once_and_not_after_its_first_citation(article):
    shown, cited = {}, {}
    counts = Counter()
    for ch, _, cells in article:
        for toks in cells.values():
            for tag, _ in _tags(toks):
                if tag is not None:
                    counts[tag] += 1
                    shown.setdefault(tag, ch.number)
            for num, text in _citations(toks):
                cited.setdefault(num, (ch.number, text))
    assert cited, "no equation citation found in the prose: the pattern or the notebooks changed"
    twice = sorted(t for t, n in counts.items() if n > 1)
    assert not twice, f"equation tags shown more than once in the article: {twice}"
    missing = sorted(f"{text!r} (chapter {c})" for num, (c, text) in cited.items() if num not in shown)
    assert not missing, f"the prose cites equations the article does not show: {missing}"
    late = sorted(f"({num}): cited in chapter {c}, shown in chapter {shown[num]}"
                  for num, (c, _) in cited.items() if shown[num] > c)
    assert not late, f"equations shown only after a chapter that cites them: {late}"


def test_the_papers_numbered_equations_are_all_shown_and_nothing_else_wears_a_paper_number(article):
    tags = [tag for _, _, cells in article for toks in cells.values() for tag, _ in _tags(toks) if tag]
    assert sorted(set(PAPER_EQUATIONS) - set(tags)) == []
    # a tag in the paper's style (a number, maybe a letter) that the paper does not have would mislead
    paperlike = {t for t in tags if re.fullmatch(r"\d+[a-z]?", t)}
    assert sorted(paperlike - set(PAPER_EQUATIONS)) == []


def test_tags_only_on_display_equations(article):
    """A \\tag inside inline maths or code is not numbered by the article: it would be a silent no-op."""
    for ch, nb, cells in article:
        in_source = sum(len(re.findall(r"\\tag\*?\{", nb.cells[ci].source)) for ci in cells)
        in_displays = sum(tag is not None for toks in cells.values() for tag, _ in _tags(toks))
        assert in_source == in_displays, f"chapter {ch.number}: a \\tag outside a $$..$$ display equation"


def test_every_citation_is_linked_to_its_equation_by_the_articles_passes(article):
    refs = Refs()
    plans = []
    for ch, nb, cells in article:               # the article's first pass, as prr3.article.site runs it
        plan = Plan(ch, nb)
        for ci, toks in cells.items():
            number_equations(plan, toks, refs)
        plans.append((plan, cells))
    for num in PAPER_EQUATIONS:
        assert refs.equations.get(num) == f"eq-tag-{num}", num
    n = 0
    for _, cells in plans:
        for toks in cells.values():
            for t in _walk(toks):
                if t.type != "text":
                    continue
                out = linkify(t.content, refs)
                for m in _XREF.finditer(t.content):
                    if m.group("eq"):
                        nums = re.findall(r"\d+[a-z]?", m.group("en"))
                        head = m.group("eq") + m.group("es")
                        for k, num in enumerate(nums):  # the first linked with "eq. (", the others alone
                            link = f'<a class="xref" href="#eq-tag-{num}">' + (head if k == 0 else "") + num + "</a>"
                            assert link.replace("&", "&amp;") in out, (m.group(0), out)
                            n += 1
    assert n >= 20   # the chapters cite the paper's equations about 20 times or more
    # and the second pass writes the anchors those links point to, with the paper's number
    rend = Renderer(refs)
    html = "".join(rend.render(toks) for _, cells in plans for toks in cells.values())
    for num in PAPER_EQUATIONS:
        assert html.count(f'<div class="equation" id="eq-tag-{num}">') == 1, num
        assert f'<span class="eqno">({num})</span>' in html, num
    assert not refs.warnings, refs.warnings


def test_linkify_links_a_citation_to_a_tagged_equation_and_leaves_an_unknown_one_plain():
    refs = Refs()
    refs.equations.update({"9a": "eq-tag-9a", "8c": "eq-tag-8c"})
    out = linkify("From eqs. (9a)–(9f) and eq. 8c, not eq. (11).", refs)
    assert '<a class="xref" href="#eq-tag-9a">eqs. (9a</a>)–(9f)' in out
    assert '<a class="xref" href="#eq-tag-8c">eq. 8c</a>' in out
    assert "eq. (11)" in out and "#eq-tag-11" not in out and out.count("<a ") == 2


def test_every_display_equation_converts_to_mathml(article):
    n_tagged = 0
    for ch, _, cells in article:
        for toks in cells.values():
            for tag, tex in _tags(toks):
                refs = Refs()
                out = math_html(tex, True, refs)
                assert not refs.warnings, (ch.number, tag, refs.warnings)
                assert out.startswith("<math ") and 'display="block"' in out, (ch.number, tag)
                # no TeX command left as text in the MathML (the alttext attribute keeps the source)
                body = re.sub(r'alttext="[^"]*"', "", out)
                assert not re.search(r">[^<]*\\[A-Za-z]", body), (ch.number, tag, body)
                n_tagged += tag is not None
    assert n_tagged >= len(PAPER_EQUATIONS)
