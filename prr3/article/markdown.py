"""The article's Markdown: markdown-it with MathML, numbered display equations and cross-reference links.

:func:`markdown_parser` is the parser (CommonMark, tables, ``$..$`` and ``$$..$$`` maths);
:class:`Renderer` renders a notebook's Markdown with its maths as MathML
(:func:`prr3.article.xref.math_html`), its display equations numbered (the numbers the first
pass, :mod:`prr3.article.numbering`, put on their tokens) and the references in its text
as links (:func:`prr3.article.xref.linkify`).

Links to the repository's documents: a relative link (``[notes](docs/paper-notes.md)``, resolved
from the folder of the Markdown being rendered) to a document the article shows as an appendix
(:attr:`Renderer.doc_anchors`) points at that appendix, and so does a code span naming it from the
repository's root (```docs/paper-notes.md```); a relative link to any other file, which is not part
of the site, keeps its text and loses its link (in the PDF it would be a path of the build machine).
"""
from __future__ import annotations

import html
import re
from pathlib import Path

from .xref import Refs, linkify, math_html, plain_text, slug

__all__ = ["markdown_parser", "Renderer"]


def markdown_parser():
    from markdown_it import MarkdownIt
    from mdit_py_plugins.dollarmath import dollarmath_plugin
    md = MarkdownIt("commonmark", {"html": True}).enable("table")
    # $..$ inline, $$..$$ display; "$5 and $6" is not math (allow_digits=False)
    md.use(dollarmath_plugin, allow_space=True, allow_digits=False, double_inline=True)
    return md


_SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.\-]*:")


class Renderer:
    """markdown-it rendering with MathML, numbered equations and cross-reference links.

    Attributes
    ----------
    doc_anchors : dict   ``{resolved Path of a document: anchor of its appendix}``.
    root : Path or None  the folder code spans name documents from (the repository's root).
    base : Path or None  the folder relative links resolve from when :meth:`render` is given none.
    """

    def __init__(self, refs: Refs, doc_anchors=None, root=None):
        self.md = markdown_parser()
        self.refs = refs
        self.doc_anchors = dict(doc_anchors or {})
        self.root = Path(root) if root is not None else None
        self.base = None
        r = self.md.renderer
        # an inline formula in a box of its own, which a phone's narrow column can scroll (see the CSS)
        r.rules["math_inline"] = lambda tokens, idx, options, env: (
            f'<span class="imath">{math_html(tokens[idx].content, False, refs)}</span>')
        r.rules["math_inline_double"] = lambda tokens, idx, options, env: math_html(tokens[idx].content, True, refs)
        r.rules["math_block"] = self._math_block
        r.rules["math_block_label"] = self._math_block
        r.rules["text"] = self._text
        r.rules["code_inline"] = self._code_inline
        r.rules["heading_close"] = self._heading_close
        self._heading_ids = set()

    def _heading_id(self, text: str) -> str:
        """A new id for a heading: ``sec-`` and its words (``-2``, ``-3``... when taken)."""
        base = "sec-" + (slug(text)[:60].strip("-") or "x")
        anchor, k = base, 1
        while anchor in self._heading_ids:
            k += 1
            anchor = f"{base}-{k}"
        self._heading_ids.add(anchor)
        return anchor

    def _heading_close(self, tokens, idx, options, env):
        # every heading is an anchor one can link to: its link is empty text drawn by the CSS
        # (::before), so that the heading's text, and the PDF's bookmark made from it, stay its own
        anchor = tokens[idx - 2].attrGet("id") if idx >= 2 and tokens[idx - 2].type == "heading_open" else None
        link = f'<a class="anchor" href="#{anchor}" aria-label="link to this section"></a>' if anchor else ""
        return f"{link}</{tokens[idx].tag}>\n"

    def _text(self, tokens, idx, options, env):
        t = tokens[idx]
        if t.meta.get("plain"):
            return html.escape(t.content)
        return linkify(t.content, self.refs)

    def _code_inline(self, tokens, idx, options, env):
        t = tokens[idx]
        depth = sum((x.type == "link_open") - (x.type == "link_close") for x in tokens[:idx])
        shown = self._shown_as(t.content.strip())
        if shown is not None:
            # a figure's or table's file named in the prose is cited by its number in the article
            anchor, label = shown
            return f'<a class="xref" href="#{anchor}">{html.escape(label)}</a>' if not depth else html.escape(label)
        code = f"<code>{html.escape(t.content)}</code>"
        anchor = self._doc_anchor(self.root, t.content.strip()) if self.root is not None and not depth else None
        return f'<a class="xref" href="#{anchor}">{code}</a>' if anchor else code

    def _shown_as(self, name: str):
        """``(anchor, "Figure S7")`` when ``name`` is the file of a numbered figure or table
        (``fig_x``, ``fig_x.png``, ``figures/table1.csv``), else None."""
        stem = re.sub(r"\.(png|pdf|svg|csv|md)$", "", name.removeprefix("figures/"))
        return self.refs.stems.get(stem)

    def _doc_anchor(self, base, target: str):
        """The appendix anchor of the document ``target`` names from ``base``, or None."""
        if not target or _SCHEME.match(target) or target.startswith(("#", "/")):
            return None
        try:
            return self.doc_anchors.get((Path(base) / target).resolve())
        except (OSError, ValueError):
            return None

    def _relink(self, tokens, base):
        """Relative links: to an appendix's document -> its anchor; to any other file -> text only."""
        for t in tokens:
            if t.type != "inline" or not t.children:
                continue
            open_links = []
            for c in t.children:
                if c.type == "link_open":
                    href = c.attrGet("href") or ""
                    target = href.split("#", 1)[0]
                    relative = target and not _SCHEME.match(href) and not href.startswith(("#", "/"))
                    if relative:
                        anchor = self._doc_anchor(base, target) if base is not None else None
                        if anchor:
                            c.attrSet("href", f"#{anchor}")
                            c.attrSet("class", "xref")
                        else:
                            c.hidden = True
                    open_links.append(c)
                elif c.type == "link_close" and open_links:
                    c.hidden = open_links.pop().hidden

    def _math_block(self, tokens, idx, options, env):
        t = tokens[idx]
        if "prr3_eq" not in t.meta:  # not numbered by the first pass (an appendix's Markdown)
            return f'<div class="equation">{math_html(t.content, True, self.refs)}</div>\n'
        num, anchor = t.meta["prr3_eq"]
        return (f'<div class="equation" id="{anchor}">{math_html(t.meta["prr3_tex"], True, self.refs)}'
                f'<span class="eqno">({html.escape(num)})</span></div>\n')

    def parse(self, text: str):
        return self.md.parse(text)

    def render(self, tokens, heading_shift: int = 1, base=None) -> str:
        """HTML of ``tokens``; headings ``heading_shift`` levels down (the article's title is the
        only h1), relative links resolved from the folder ``base`` (default :attr:`base`)."""
        self._relink(tokens, self.base if base is None else base)
        for i, t in enumerate(tokens):
            if t.type in ("heading_open", "heading_close"):
                t.tag = f"h{min(6, int(t.tag[1]) + heading_shift)}"
            if t.type == "inline" and i > 0 and tokens[i - 1].type == "heading_open":
                for c in t.children or ():
                    c.meta["plain"] = True
                if not tokens[i - 1].attrGet("id"):
                    tokens[i - 1].attrSet("id", self._heading_id(plain_text(t.children)))
        return self.md.renderer.render(tokens, self.md.options, {})

    def inline(self, text: str) -> str:
        return self.md.renderInline(text)
