"""The article's Markdown: markdown-it with MathML, numbered display equations and cross-reference links.

:func:`markdown_parser` is the parser (CommonMark, tables, ``$..$`` and ``$$..$$`` maths);
:class:`Renderer` renders a notebook's Markdown with its maths as MathML
(:func:`prr3.article.xref.math_html`), its display equations numbered (the numbers the first
pass, :mod:`prr3.article.numbering`, put on their tokens) and the references in its text
as links (:func:`prr3.article.xref.linkify`).
"""
from __future__ import annotations

import html

from .xref import Refs, linkify, math_html

__all__ = ["markdown_parser", "Renderer"]


def markdown_parser():
    from markdown_it import MarkdownIt
    from mdit_py_plugins.dollarmath import dollarmath_plugin
    md = MarkdownIt("commonmark", {"html": True}).enable("table")
    # $..$ inline, $$..$$ display; "$5 and $6" is not math (allow_digits=False)
    md.use(dollarmath_plugin, allow_space=True, allow_digits=False, double_inline=True)
    return md


class Renderer:
    """markdown-it rendering with MathML, numbered equations and cross-reference links."""

    def __init__(self, refs: Refs):
        self.md = markdown_parser()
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
