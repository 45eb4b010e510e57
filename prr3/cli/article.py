"""The commands of the article and the explorer: ``html``, ``pdf`` and ``app``."""
from __future__ import annotations

import sys

from .. import checks
from ..errors import PROG, UsageError
from .registry import add_design, arg, command, design

__all__ = []  # nothing but the commands, reached through prr3.cli.COMMANDS


def _html_arguments(q):
    q.add_argument("--out", default=None, help="output folder (default build/html)")


@command("html", "render the executed notebooks, figures and Table 1 as a static web site", _html_arguments)
def _cmd_html(a):
    from ..article.site import main as site_main
    return site_main(out=a.out)


def _pdf_arguments(q):
    q.add_argument("--out", default=None, help="output PDF file (default build/prr3-article.pdf)")
    q.add_argument("--site", default=None, help="folder the article is built in first (default build/html)")


def _article_pdf(out=None, site=None) -> int:
    """Build the article (into ``site``, default build/html) and print it to ``out`` with headless Chromium.

    Here, not in :mod:`prr3.article.pdf`: checking ``--site`` and saying what was written on stderr are the
    command line's.
    """
    from pathlib import Path

    from ..article.pdf import DEFAULT_PDF, build_pdf, find_chromium
    from ..article.site import build_site
    if site is not None and Path(site).exists() and not Path(site).is_dir():
        raise ValueError(f"--site must be a folder, {str(site)!r} is a file")
    chromium = find_chromium()
    if chromium is None:  # said before the site is built, not after
        raise ValueError("pdf: chromium not found (apt-get install chromium, or set PRR3_CHROMIUM)")
    art = build_site(site)
    for w in art.warnings:
        print(f"warning: {w}", file=sys.stderr)
    pdf = build_pdf(art.index, DEFAULT_PDF if out is None else out, chromium=chromium)
    print(f"wrote {pdf}", file=sys.stderr)
    return 0


@command("pdf", "the web article printed to PDF by headless Chromium", _pdf_arguments)
def _cmd_pdf(a):
    if a.out is not None:
        checks.output_file("--out", a.out, ".pdf")
    try:
        return _article_pdf(out=a.out, site=a.site)
    except RuntimeError as e:  # no Chromium, or it failed to print
        raise UsageError(f"{PROG} pdf: {e}") from None


def _app_arguments(q):
    q.add_argument("--port", type=arg(checks.integer, "port", 1, 65535), default=8866,
                   help="TCP port on 127.0.0.1 (default 8866)")
    q.add_argument("--open", action="store_true", help="open the page in the default browser")
    q.add_argument("--no-prepare", dest="prepare", action="store_false",
                   help="do not compute the maps one slider step away while a page is idle "
                        "(less CPU for each open page, slower map updates)")
    add_design(q)


@command("app", "serve the live explorer (Voila) on http://127.0.0.1:PORT/", _app_arguments)
def _cmd_app(a):
    from ..explore.app import serve
    return serve(design(a), port=a.port, open_browser=a.open, prepare=a.prepare)
