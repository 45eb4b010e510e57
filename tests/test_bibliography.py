"""One bibliography: references.bib, read by prr3.article.bibliography and rendered into docs/bibliography.md.

Checked: the reader (bibtexparser and pylatexenc) and the checks the module adds on top of it; every entry of
references.bib carries a DOI or arXiv id of the right form, or says that it was not checked (and
both renderings print that); every [@key] cited by the article builder or a notebook resolves; and
the committed docs/bibliography.md is exactly the rendering of references.bib (the drift test).
"""
import re

import nbformat
import pytest

from prr3.article import bibliography as bib
from prr3.checkout import NOTEBOOK_DIR, ROOT


# ---------------------------------------------------------------------------------------------
# the reader: bibtexparser and pylatexenc, with the project's checks on top

SAMPLE = r"""
Text before the first entry is a comment, and so is % this.
@comment{ anything {nested} here }
@string{ijrr = {The International Journal of Robotics Research}}
@Article{one2001,
  Author  = {L{\'o}pez, F. and Other-Name, G. H.},
  title   = {A {Title} with {{nested}}
             braces, pages 1--2, 50\%~off},
  journal = ijrr,
  year    = 2001,
  volume  = "3",
}
@book(two1999, author = {Solo, A.}, title = {Book}, publisher = {P}, year = {1999})
"""


def test_reader_reads_what_the_file_says():
    e1, e2 = bib.parse_bibtex(SAMPLE)
    assert e1["ENTRYTYPE"] == "article" and e1["ID"] == "one2001"
    assert e1["author"] == "López, F. and Other-Name, G. H."        # field names case-folded, TeX accent decoded
    # braces dropped, a line break one space, -- an en dash, \% a percent sign, ~ a no-break space
    assert e1["title"] == "A Title with nested braces, pages 1\u20132, 50%\u00a0off"
    assert e1["journal"] == "The International Journal of Robotics Research"     # @string resolved
    assert e1["year"] == "2001" and e1["volume"] == "3"
    assert e2 == {"ENTRYTYPE": "book", "ID": "two1999", "author": "Solo, A.", "title": "Book",
                  "publisher": "P", "year": "1999"}


@pytest.mark.parametrize("text, match", [
    ("@article{a, title = {unbalanced}", "line 1: Unexpectedly reached end of file"),
    ("@article{a, title = {x}}\n@book{a, title = {y}}", "line 2: Duplicate entry key 'a'"),
    ("@article{a, title = {x}, title = {y}}", "line 1: field 'title' twice in 'a'"),
    ("@article{a,\n title = {x},\n Title = {y}}", "line 3: a.title given twice"),
    ("@article{a, title = {x}\n year = {2000}}", "line 1: a.title is not one .* missing ','"),
    ("@article{a, journal = j}", "undefined @string name"),
    ("@article{a, title = {x} # {y}}", "'#' concatenation"),
    ("@article{a,\n author = {L\\'opez},\n title = {\\foo{x}}}", r"line 3: a.title: TeX command \\foo is not known"),
    ("@article{a, annote = {50% of it}}", "bare '%'"),
    ("@article{title = {x}}", "Expected comma after entry key"),
    ("@preamble{x}", "@preamble is not supported"),
])
def test_reader_refuses_what_would_be_rendered_wrong(text, match):
    with pytest.raises(ValueError, match=match):
        bib.parse_bibtex(text)


def test_reader_names_the_line_in_a_file(tmp_path):
    p = tmp_path / "x.bib"
    p.write_text("% c\n\n@book{a, title = {x} # {y}}\n", encoding="utf-8")
    with pytest.raises(ValueError, match=r"x\.bib: line 3: a\.title"):
        bib.load_references(p)


def test_author_names():
    assert bib.format_authors("Golub, G. H. and Van Loan, C. F.") == "G. H. Golub, C. F. Van Loan"
    assert bib.format_authors("Gosselin, C. M. and Merlet, J.-P.") == "C. M. Gosselin, J.-P. Merlet"
    assert bib.format_authors("Anonymous") == "Anonymous"
    # BibTeX's name rules, from the library: "von" parts, "Jr" parts, a name written first-name-first
    assert bib.format_authors("de la Fontaine, Jean") == "Jean de la Fontaine"
    assert bib.format_authors("King, Jr, M. L. and Alan Turing") == "M. L. King Jr, Alan Turing"
    with pytest.raises(ValueError):
        bib.format_authors("A, B, C, D")


_OK = "@book{k, author = {A, B.}, title = {T}, publisher = {P}, year = {2000}, note = {DOI not checked}}"


def _load(tmp_path, body):
    p = tmp_path / "x.bib"
    p.write_text(body, encoding="utf-8")
    return bib.load_references(p)


def test_entry_rules(tmp_path):
    (r,) = _load(tmp_path, _OK)
    assert r.key == "k" and r.year == 2000 and r.url is None and r.note == "DOI not checked"
    (r,) = _load(tmp_path, _OK.replace("note = {DOI not checked}", "eprint = {0707.2006}, archiveprefix = {arXiv}"))
    assert r.url == "https://arxiv.org/abs/0707.2006"


@pytest.mark.parametrize("old, new, match", [
    (", note = {DOI not checked}", "", "neither a doi"),
    ("note = {DOI not checked}", "doi = {doi:10.1/x}", "not of the form 10"),
    ("note = {DOI not checked}", "eprint = {0707.2006}", "archiveprefix"),
    ("publisher = {P}, ", "", "missing publisher"),
    ("year", "keywords = {misc}, year", "keywords must be"),
    ("{A, B.}", "{A, B, C, D}", "k: author: "),
    ("@book", "@misc", "entry type @misc is not supported"),
])
def test_entry_rules_refuse(tmp_path, old, new, match):
    with pytest.raises(ValueError, match=match):
        _load(tmp_path, _OK.replace(old, new))


# ---------------------------------------------------------------------------------------------
# references.bib

def test_every_entry_has_an_identifier_or_says_it_was_not_checked():
    refs = bib.REFERENCES
    assert len({r.key for r in refs}) == len(refs) >= 10
    for r in refs:
        assert r.doi or r.eprint or "DOI not checked" in (r.note or ""), r.key
        if r.note and "not checked" in r.note:
            assert r.note in r.html() and r.note in r.markdown()
        if r.doi:
            assert r.url == f"https://doi.org/{r.doi}" and r.doi in r.html()


def test_the_works_the_issue_names_are_there():
    """The disagreements of the two former copies resolved, and the works the project relies on."""
    assert bib.reference("golub1989").details.endswith("second edition") and bib.reference("golub1989").year == 1989
    assert bib.reference("chablat1998").eprint == "0707.2006"
    assert "López-Cajún" in bib.reference("angeles1992").authors
    assert "Fundamentals of Robotic Mechanical Systems" == bib.reference("angeles1997").title
    assert bib.reference("zein2008").eprint == "0711.0574"
    for key in ("innocenti1998", "tandirci1992", "gosselin1994"):
        bib.reference(key)
    with pytest.raises(KeyError, match="no reference 'nope'; known: chablat2002"):
        bib.reference("nope")


def _cited_keys():
    """Every [@key] in the article builder's sources and in the notebooks' Markdown."""
    pat = re.compile(r"\[(@[\w:\-]+(?:\s*;\s*@[\w:\-]+)*)\]")
    texts = [p.read_text(encoding="utf-8") for p in (ROOT / "prr3" / "article").glob("*.py")
             if p.name != "bibliography.py"]
    for path in sorted(NOTEBOOK_DIR.glob("*.ipynb")):
        nb = nbformat.read(path, as_version=4)
        texts += [c.source for c in nb.cells if c.cell_type == "markdown"]
    keys = set()
    for t in texts:
        for m in pat.finditer(t):
            keys |= {k.strip().lstrip("@") for k in m.group(1).split(";")}
    return keys - {"key", "key1", "key2"}       # the placeholders of the docstrings


def test_every_cited_key_resolves():
    keys = _cited_keys()
    assert "chablat2002" in keys and "golub1989" in keys      # the article's front matter cites them
    known = {r.key for r in bib.REFERENCES}
    assert keys <= known, sorted(keys - known)


def test_docs_bibliography_is_the_rendering_of_references_bib():
    """Fails when docs/bibliography.md drifts from references.bib: regenerate it with
    ``.venv/bin/python -c "from prr3.article.bibliography import write_markdown; write_markdown()"``."""
    committed = bib.MARKDOWN_PATH.read_text(encoding="utf-8")
    assert committed == bib.render_markdown()
    for r in bib.REFERENCES:
        assert f"Key `{r.key}`." in committed
    assert committed.count("(DOI not checked") == sum("DOI not checked" in (r.note or "") for r in bib.REFERENCES)


def test_rendering_follows_the_file(tmp_path):
    """The drift test can fail: a changed entry changes the rendering."""
    text = bib.BIB_PATH.read_text(encoding="utf-8").replace("{Matrix Computations}", "{Matrix Computations (x)}")
    p = tmp_path / "references.bib"
    p.write_text(text, encoding="utf-8")
    changed = bib.render_markdown(bib.load_references(p))
    assert changed != bib.render_markdown() and "*Matrix Computations (x)*" in changed
