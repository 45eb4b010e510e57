"""TeX to MathML Core, at build time, for the article (:mod:`prr3.article.site`).

The article's equations are converted once, when ``python -m prr3 html`` runs,
by ``latex2mathml`` (pure Python), and shipped as MathML inside the page:
Chromium (and Firefox, Safari) render MathML natively, so the page needs no
script, no font and no network to show its equations, and the PDF printed from
it has them too.

Two things are done on top of ``latex2mathml``:

* ``mathvariant`` is not part of MathML Core (browsers ignore ``bold``), so the
  letters it styles are mapped to the Unicode mathematical alphanumeric symbols
  (``\\mathbf A`` becomes U+1D400, MATHEMATICAL BOLD CAPITAL A), which is what
  MathML Core prescribes; without it **A** and *A* would look the same;
* a command that ``latex2mathml`` does not know comes out as the text
  ``\\name``; :func:`tex_to_mathml` raises :class:`UnsupportedTeX` instead, so
  that raw TeX never reaches a reader unnoticed.
"""
from __future__ import annotations

import html
import re

__all__ = ["UnsupportedTeX", "tex_to_mathml", "math_alphanumeric", "split_tag_label"]


class UnsupportedTeX(ValueError):
    """A TeX command that the converter does not know (it would show as raw TeX)."""


# first code points of the Unicode "Mathematical Alphanumeric Symbols" alphabets:
# (capital A, small a, digit 0, capital Alpha, small alpha); None where the alphabet has none
_ALPHABETS = {
    "bold": (0x1D400, 0x1D41A, 0x1D7CE, 0x1D6A8, 0x1D6C2),
    "italic": (0x1D434, 0x1D44E, None, 0x1D6E2, 0x1D6FC),
    "bold-italic": (0x1D468, 0x1D482, None, 0x1D71C, 0x1D736),
    "double-struck": (0x1D538, 0x1D552, 0x1D7D8, None, None),
    "sans-serif": (0x1D5A0, 0x1D5BA, 0x1D7E2, None, None),
    "monospace": (0x1D670, 0x1D68A, 0x1D7F6, None, None),
}
# letters that sit outside the block (older Letterlike Symbols): the block has holes there
_HOLES = {
    ("italic", "h"): "\u210e",
    ("double-struck", "C"): "\u2102", ("double-struck", "H"): "\u210d", ("double-struck", "N"): "\u2115",
    ("double-struck", "P"): "\u2119", ("double-struck", "Q"): "\u211a", ("double-struck", "R"): "\u211d",
    ("double-struck", "Z"): "\u2124",
}
# the Greek part of each alphabet: capitals Alpha..Omega with theta-symbol in the slot of
# U+03A2 (unassigned), then alpha..omega, then nabla/partial and the variant letters
_GREEK_CAPITAL = "\u0391\u0392\u0393\u0394\u0395\u0396\u0397\u0398\u0399\u039a\u039b\u039c\u039d\u039e\u039f" \
                 "\u03a0\u03a1\u03f4\u03a3\u03a4\u03a5\u03a6\u03a7\u03a8\u03a9"
_GREEK_SMALL = "\u03b1\u03b2\u03b3\u03b4\u03b5\u03b6\u03b7\u03b8\u03b9\u03ba\u03bb\u03bc\u03bd\u03be\u03bf" \
               "\u03c0\u03c1\u03c2\u03c3\u03c4\u03c5\u03c6\u03c7\u03c8\u03c9\u2202\u03f5\u03d1\u03f0\u03d5\u03f1\u03d6"


def math_alphanumeric(text: str, variant: str) -> str | None:
    """``text`` in the Unicode mathematical alphabet ``variant`` ("bold", "italic", ...).

    Returns None when some character has no such form (the caller keeps the
    text as it is); "normal" returns the text unchanged.
    """
    if variant == "normal":
        return text
    starts = _ALPHABETS.get(variant)
    if starts is None:
        return None
    cap, small, digit, gcap, gsmall = starts
    out = []
    for ch in text:
        if (variant, ch) in _HOLES:
            out.append(_HOLES[variant, ch])
        elif "A" <= ch <= "Z":
            out.append(chr(cap + ord(ch) - ord("A")))
        elif "a" <= ch <= "z":
            out.append(chr(small + ord(ch) - ord("a")))
        elif "0" <= ch <= "9" and digit is not None:
            out.append(chr(digit + ord(ch) - ord("0")))
        elif ch in _GREEK_CAPITAL and gcap is not None:
            out.append(chr(gcap + _GREEK_CAPITAL.index(ch)))
        elif ch in _GREEK_SMALL and gsmall is not None:
            # the small Greek run starts after the 25 capitals and nabla (gsmall = gcap + 26)
            out.append(chr(gsmall + _GREEK_SMALL.index(ch)))
        else:
            return None
    return "".join(out)


_VARIANT_TOKEN = re.compile(r'<(mi|mn|mo|mtext) mathvariant="([a-z\-]+)"([^>]*)>([^<]*)</\1>')
_UNKNOWN = re.compile(r"<m[iot][^>]*>(\\[A-Za-z]+)</m[iot]>")


def _unicode_variants(mathml: str) -> str:
    def repl(m):
        tag, variant, rest, body = m.groups()
        text = html.unescape(body)
        mapped = math_alphanumeric(text, variant)
        if mapped is None:
            return m.group(0)
        if tag == "mi" and len(mapped) == 1 and variant != "italic":
            # a one-letter <mi> is italic by default in MathML: say that this one is not
            rest = ' mathvariant="normal"' + rest
        return f"<{tag}{rest}>{html.escape(mapped, quote=False)}</{tag}>"
    return _VARIANT_TOKEN.sub(repl, mathml)


_TAG = re.compile(r"\\tag\*?\{([^{}]*)\}")
_LABEL = re.compile(r"\\label\{([^{}]*)\}")


def split_tag_label(tex: str) -> tuple:
    """``(tex without \\tag{..} and \\label{..}, tag or None, label or None)``."""
    tag = _TAG.search(tex)
    label = _LABEL.search(tex)
    tex = _LABEL.sub("", _TAG.sub("", tex))
    return tex.strip(), (tag.group(1).strip() if tag else None), (label.group(1).strip() if label else None)


def tex_to_mathml(tex: str, display: bool = False) -> str:
    """One ``<math>`` element (MathML Core) for a TeX formula.

    Parameters
    ----------
    tex : str        the formula, without its ``$`` delimiters (and without \\tag/\\label,
                     see :func:`split_tag_label`).
    display : bool   block (``display="block"``) rather than inline.

    Raises
    ------
    UnsupportedTeX   if the formula uses a command the converter does not know,
                     or cannot be parsed.
    """
    import latex2mathml.converter

    try:
        out = latex2mathml.converter.convert(tex, display="block" if display else "inline")
    except Exception as e:  # latex2mathml raises several private exception types
        raise UnsupportedTeX(f"cannot convert TeX {tex!r}: {e}") from None
    bad = _UNKNOWN.search(out)
    if bad:
        raise UnsupportedTeX(f"unsupported TeX command {bad.group(1)} in {tex!r}")
    out = _unicode_variants(out)
    # "/" and "|" are ordinary symbols in TeX (no space around them); MathML's operator
    # dictionary would space them like binary operators / fences
    out = re.sub(r'<mo( stretchy="false")?>(&#x0002F;|&#x0007C;)</mo>', r'<mo lspace="0" rspace="0"\1>\2</mo>', out)
    # keep the source as an annotation-free attribute: copy/paste and search find the TeX
    return out.replace("<math ", f'<math alttext="{html.escape(tex)}" ', 1)
