"""Cross-references, citations and maths in the article's text (:mod:`prr3.article.site`).

:class:`Refs` holds the labels the first pass collects (figures, tables, chapters,
equations, cited works); :func:`linkify` turns "Figure 6", "Figs. 6–8", "Table 1",
"chapter 5", "eq. (8c)", ``\\eqref{name}`` and ``[@key]`` in a text into links to
them, and :func:`math_html` renders TeX as MathML (:mod:`prr3.article.mathml`).
"""
from __future__ import annotations

import html
import re

from .bibliography import REFERENCES
from .mathml import UnsupportedTeX, tex_to_mathml

__all__ = ["Refs", "linkify", "eqref", "cite", "math_html", "plain_text", "slug"]


_GREEK = {"theta": "θ", "kappa": "κ", "gamma": "γ", "rho": "ρ", "alpha": "α", "sigma": "σ", "tau": "τ",
          "varphi": "φ", "phi": "φ", "pi": "π", "beta": "β", "varepsilon": "ε", "epsilon": "ε", "lambda": "λ"}


def slug(text: str) -> str:
    """``text`` as an anchor: its lower-case letters and digits, runs of anything else one ``-``."""
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "x"


class Refs:
    """Labels collected in the first pass, and the links written in the second."""

    def __init__(self):
        self.figures = {}      # "6" / "S1" -> anchor
        self.tables = {}       # "1" / "S1" -> anchor
        self.chapters = {}     # 5 -> anchor
        self.equations = {}    # number text ("1.2", "8c") -> anchor
        self.eq_labels = {}    # \label name -> (number, anchor)
        self.cited = []        # reference keys in citation order
        self.stems = {}        # file stem -> (anchor, "Figure 6" / "Table 1")
        self.keys = {r.key for r in REFERENCES}
        self.warnings = []

    def cite_number(self, key):
        if key not in self.cited:
            self.cited.append(key)
        return self.cited.index(key) + 1


_NUM = r"S?\d+[a-z]?"
_SEP = r"(?:\s*(?:,|and|&|–|—|-|to)\s*)"
_XREF = re.compile(
    rf"(?P<fig>\b(?:Fig(?:ure)?s?\.?))(?P<fs>\s+)(?P<fn>{_NUM}(?:{_SEP}{_NUM}\b)*)"
    rf"|(?P<tab>\bTables?)(?P<ts>\s+)(?P<tn>{_NUM}(?:{_SEP}{_NUM}\b)*)"
    rf"|(?P<ch>\b(?:[Cc]hapters?|[Nn]otebooks?))(?P<cs>\s+)(?P<cn>\d+(?:{_SEP}\d+\b)*)"
    rf"|(?P<eq>\b(?:[Ee]qs?\.|[Ee]quations?))(?P<es>\s*\(?)(?P<en>\d+[a-z]?(?:\)?{_SEP}\(\d+[a-z]?)*)"
    r"|\\(?:eq)?ref\{(?P<lab>[^{}]+)\}"
    r"|\[(?P<cite>@[\w:\-]+(?:\s*;\s*@[\w:\-]+)*)\]")


def _link_list(head: str, space: str, nums: str, table: dict) -> str:
    """``head space nums`` with each known number linked (the first together with the head)."""
    out, first = [], True
    for part in re.split(rf"({_SEP})", nums):
        if re.fullmatch(_SEP, part) or not part:
            out.append(html.escape(part))
            continue
        key = (part.lstrip("0") or part) if not part.startswith("S") else part
        # a panel ("Fig. 4a") is a link to its figure when the article numbers no panel
        anchor = table.get(key) or table.get(re.sub(r"(?<=\d)[a-z]$", "", key))
        text = html.escape((head + space + part) if first else part)
        out.append(f'<a class="xref" href="#{anchor}">{text}</a>' if anchor else text)
        first = False
    return "".join(out)


def linkify(text: str, refs: Refs) -> str:
    out, pos = [], 0
    for m in _XREF.finditer(text):
        out.append(html.escape(text[pos:m.start()]))
        pos = m.end()
        g = m.groupdict()
        if g["fig"]:
            out.append(_link_list(g["fig"], g["fs"], g["fn"], refs.figures))
        elif g["tab"]:
            out.append(_link_list(g["tab"], g["ts"], g["tn"], refs.tables))
        elif g["ch"]:
            out.append(_link_list(g["ch"], g["cs"], g["cn"], {str(k): v for k, v in refs.chapters.items()}))
        elif g["eq"]:
            # "eq. (8c)", and each number of "eqs. (4a)–(4b)" or "Eqs. (1c) and (2c)"
            head = g["eq"] + g["es"]
            for k, part in enumerate(re.split(r"(\d+[a-z]?)", g["en"])):
                if k % 2 == 0:  # what separates the numbers (before the first: nothing)
                    out.append(html.escape(part))
                    continue
                anchor = refs.equations.get(part)
                t = html.escape((head if k == 1 else "") + part)
                out.append(f'<a class="xref" href="#{anchor}">{t}</a>' if anchor else t)
        elif g["lab"]:
            out.append(eqref(g["lab"], refs))
        else:
            out.append(cite(g["cite"], refs))
    out.append(html.escape(text[pos:]))
    return "".join(out)


def eqref(label: str, refs: Refs) -> str:
    if label in refs.eq_labels:
        num, anchor = refs.eq_labels[label]
        return f'<a class="xref" href="#{anchor}">({html.escape(num)})</a>'
    refs.warnings.append(f"\\eqref{{{label}}}: no equation has \\label{{{label}}}")
    return f"({html.escape(label)}?)"


def cite(body: str, refs: Refs) -> str:
    parts = []
    for key in (k.strip().lstrip("@") for k in body.split(";")):
        if key in refs.keys:
            parts.append(f'<a class="cite" href="#ref-{key}">{refs.cite_number(key)}</a>')
        else:
            refs.warnings.append(f"[@{key}]: no such reference in prr3.article.bibliography")
            parts.append(html.escape("@" + key + "?"))
    return "[" + ", ".join(parts) + "]"


def math_html(tex: str, display: bool, refs: Refs) -> str:
    m = re.fullmatch(r"\s*\\(?:eq)?ref\{([^{}]+)\}\s*", tex)
    if m:
        return eqref(m.group(1), refs)
    try:
        return tex_to_mathml(tex, display=display)
    except UnsupportedTeX as e:
        # shown as TeX in a marked box, and reported: the tests fail on it
        refs.warnings.append(str(e))
        return f'<code class="tex-error">{html.escape(tex)}</code>'


def plain_text(tokens) -> str:
    """Plain text of inline tokens: TeX reduced to its letters, for <title> and alt texts."""
    out = []
    for t in tokens or ():
        if t.type in ("text", "code_inline"):
            out.append(t.content)
        elif t.type.startswith("math"):
            tex = re.sub(r"\\(mathbf|boldsymbol|mathrm|bar|overline|operatorname)\b", "", t.content)
            tex = re.sub(r"\\([A-Za-z]+)", lambda m: _GREEK.get(m.group(1), ""), tex)
            out.append(re.sub(r"[{}_^$\\ ]", "", tex))
        elif t.children:
            out.append(plain_text(t.children))
    return "".join(out).strip()
