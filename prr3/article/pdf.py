"""The article as a PDF: the page of :mod:`prr3.article.site` printed by headless Chromium
(A4, the page's print CSS; no LaTeX, no network).  ``python -m prr3 pdf`` (:mod:`prr3.cli.article`)
builds the page and prints it.

The page numbers ("3 / 60") and the running title are the print CSS's page-margin boxes
(:mod:`prr3.article.page`), so the page prints the same from a browser's Print dialog.  Chromium
writes an outline of the page's headings (``--generate-pdf-document-outline``); :func:`finish_pdf`
rewrites it with pypdf as the PDF's bookmarks: the title, then every top-level section (the front
matter, each chapter, the references, each appendix, the build note) with its sections under it,
and sets the document's title and authors and opens the viewer on the bookmarks.
"""
from __future__ import annotations

import html.parser
import logging
import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

from ..files import atomic_path
from ..checkout import ROOT

__all__ = ["DEFAULT_PDF", "find_chromium", "build_pdf", "finish_pdf"]

DEFAULT_PDF = ROOT / "build" / "prr3-article.pdf"


def find_chromium() -> str | None:
    """The Chromium executable: ``$PRR3_CHROMIUM``, else chromium/chromium-browser/google-chrome on PATH."""
    env = os.environ.get("PRR3_CHROMIUM")
    if env:
        return env if Path(env).is_file() else None
    for name in ("chromium", "chromium-browser", "google-chrome"):
        p = shutil.which(name)
        if p:
            return p
    return None


def build_pdf(index, pdf, chromium=None, timeout: float = 180.0) -> Path:
    """Print the article page ``index`` to ``pdf`` with headless Chromium (A4, print CSS), with bookmarks.

    Raises
    ------
    ValueError    if no Chromium is found (install the Debian package ``chromium``).
    RuntimeError  if Chromium fails or writes no PDF.
    """
    exe = chromium or find_chromium()
    if exe is None:
        raise ValueError("pdf: chromium not found (apt-get install chromium, or set PRR3_CHROMIUM)")
    pdf = Path(pdf)
    pdf.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="prr3-pdf-") as work, atomic_path(pdf) as tmp:
        printed = Path(work) / "printed.pdf"
        cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-dev-shm-usage",
               "--disable-background-networking", "--disable-component-update",
               f"--user-data-dir={Path(work) / 'profile'}",
               # nothing but the page's own files: any host name fails at once
               "--host-resolver-rules=MAP * ~NOTFOUND",
               # Chromium's own header and footer (date, file path) off: the page's CSS has its own
               "--no-pdf-header-footer", "--generate-pdf-document-outline",
               f"--print-to-pdf={printed}", Path(index).resolve().as_uri()]
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        if r.returncode != 0 or not printed.is_file() or printed.stat().st_size == 0:
            last = (r.stderr.strip().splitlines() or ["no output"])[-1]
            raise RuntimeError(f"chromium --print-to-pdf failed (exit {r.returncode}): {last}")
        finish_pdf(printed, tmp, headings=page_headings(index))
    return pdf


class _Headings(html.parser.HTMLParser):
    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.found, self._open = [], []

    def handle_starttag(self, tag, attrs):
        if re.fullmatch(r"h[1-6]", tag):
            self._open.append([int(tag[1]), []])

    def handle_endtag(self, tag):
        if re.fullmatch(r"h[1-6]", tag) and self._open:
            level, parts = self._open.pop()
            self.found.append((level, " ".join("".join(parts).split())))

    def handle_data(self, data):
        if self._open:
            self._open[-1][1].append(data)


def page_headings(index) -> list:
    """``[(level, text)]`` of the page's headings ``<h1>``..``<h6>``, in order (text: its text
    content, MathML's characters included, white space collapsed)."""
    p = _Headings()
    p.feed(Path(index).read_text(encoding="utf-8"))
    return p.found


def _headings(reader, items, depth=0):
    """``[(depth, title, page index, left, top)]`` of Chromium's outline, in reading order."""
    out = []
    for item in items:
        if isinstance(item, list):
            out += _headings(reader, item, depth + 1)
            continue
        page = reader.get_destination_page_number(item)
        if page is not None and page >= 0:
            out.append((depth, str(item.title).strip(), page, item.get("/Left"), item.get("/Top")))
    return out


def _levels(heads, headings):
    """``heads`` with each entry's heading level: that of the page heading it is (matched in
    order, white space ignored; Chromium drops the space at a line break of a long heading), whose
    text it takes; an entry matching none keeps Chromium's nesting depth + 1."""
    key = lambda t: re.sub(r"\s+", "", t)  # noqa: E731
    out, j = [], 0
    for depth, text, page, left, top in heads:
        k = j
        while k < len(headings) and key(headings[k][1]) != key(text):
            k += 1
        if k < len(headings):
            level, text = headings[k]
            j = k + 1
        else:
            level = depth + 1
        out.append((level, text, page, left, top))
    return out


def _drop_file_links(writer) -> None:
    """Remove the links to files (a figure's link to its own picture): in a PDF they would name a
    path of the build machine.  Links to the web and inside the document stay."""
    from pypdf.generic import ArrayObject, NameObject
    for pg in writer.pages:
        annots = pg.get("/Annots")
        if not annots:
            continue
        keep = [a for a in annots.get_object() if not _OFF_WEB_URI.match(str(a.get_object().get("/A", {}).get("/URI", "")))]
        pg[NameObject("/Annots")] = ArrayObject(keep)


#: a link's URI with a scheme other than http(s) (file:, ...); links inside the document have no URI
_OFF_WEB_URI = re.compile(r"^(?!https?://)[a-z][a-z0-9+.\-]*:", re.I)


def finish_pdf(printed, out, headings=None, title: str | None = None, authors=None) -> Path:
    """Write ``printed`` (Chromium's PDF) to ``out`` with its bookmarks, title and authors.

    The bookmarks: Chromium's outline of the headings, two levels kept.  The h1 (the article's
    title) and each h2 (the front matter's sections, each chapter, the references, each appendix,
    the build note) are top-level bookmarks; the h3s of a chapter or appendix are under it; deeper
    headings are left out.

    Parameters
    ----------
    printed : path-like      the PDF Chromium wrote.
    out : path-like          where to write the result (may not be ``printed``).
    headings : list, optional  ``[(level, text)]`` of the printed page (:func:`page_headings`):
                             the level and text of each bookmark (else Chromium's nesting and text).
    title : str, optional    the document's title (default: the article's, :data:`prr3.article.page.TITLE`).
    authors : iterable of str, optional   (default: the paper's authors).

    Returns
    -------
    Path  ``out``.
    """
    from pypdf import PdfReader, PdfWriter
    from pypdf.generic import Fit, NameObject

    from .page import AUTHORS, TITLE
    # Skia writes a trailer /Size below its object count; pypdf reads the file right and says so
    quiet = logging.getLogger("pypdf")
    level = quiet.level
    quiet.setLevel(logging.ERROR)
    try:
        reader = PdfReader(str(printed))
        heads = _headings(reader, reader.outline)
        writer = PdfWriter(clone_from=reader)
    finally:
        quiet.setLevel(level)
    _drop_file_links(writer)
    heads = _levels(heads, headings or [])
    if NameObject("/Outlines") in writer.root_object:  # Chromium's nesting under the title: rebuilt
        del writer.root_object[NameObject("/Outlines")]
    parent = None
    for lvl, text, page, left, top in heads:
        fit = Fit.xyz(left=left, top=top) if top is not None else Fit.fit()
        if lvl <= 2:
            item = writer.add_outline_item(title=text, page_number=page, fit=fit, is_open=False)
            parent = item if lvl == 2 else None
        elif lvl == 3 and parent is not None:
            writer.add_outline_item(title=text, page_number=page, parent=parent, fit=fit)
    if heads:
        writer.page_mode = "/UseOutlines"
    names = list(authors) if authors is not None else [n for n, _ in AUTHORS]
    writer.add_metadata({"/Title": title or f"{TITLE} — a reproduction", "/Author": ", ".join(names),
                         "/Creator": "prr3 (python -m prr3 pdf): headless Chromium, pypdf"})
    out = Path(out)
    with open(out, "wb") as f:
        writer.write(f)
    return out
