"""Headless Chromium for the browser tests, driven by Playwright for Python.

Playwright drives the system Chromium (Debian's ``chromium``, found by
:func:`prr3.article.pdf.find_chromium`) through ``executable_path``: no browser is
downloaded.  :func:`page` opens one page whose network is cut off: requests to
127.0.0.1 (the test's own servers), ``file:``, ``data:`` and ``blob:`` URLs go
through, anything else is aborted and recorded, so a test can assert that a
page needs nothing from the internet.

Without Chromium (or Playwright) the browser tests skip, saying why, unless
``PRR3_REQUIRE_BROWSER`` is set (CI sets it): then they fail.
"""
from __future__ import annotations

import os
import re
from contextlib import contextmanager
from dataclasses import dataclass, field

import pytest

from prr3.article.pdf import find_chromium

_LOCAL = re.compile(r"^(?:(?:https?|wss?)://(?:127\.0\.0\.1|localhost)(?::\d+)?(?:/|$)|file:|data:|blob:|about:)")


def browser_missing() -> str | None:
    """Why the browser tests cannot run here, or None."""
    if find_chromium() is None:
        return "chromium is not installed (apt-get install chromium)"
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "playwright is not installed (pip install -r requirements.txt)"
    return None


def require_browser():
    """Skip the calling test without a browser; fail instead when PRR3_REQUIRE_BROWSER is set."""
    why = browser_missing()
    if why is None:
        return
    if os.environ.get("PRR3_REQUIRE_BROWSER"):
        pytest.fail(f"PRR3_REQUIRE_BROWSER is set but {why}")
    pytest.skip(why)


@dataclass
class NetLog:
    """What the page asked for that it should not have, or did not get."""

    blocked: list = field(default_factory=list)   # URLs off this machine (aborted)
    failed: list = field(default_factory=list)    # requests that failed, as "url (reason)"
    errors: list = field(default_factory=list)    # responses with status >= 400, as "status url"


@contextmanager
def page(width: int = 1200, height: int = 900):
    """``(playwright Page, NetLog)`` in a fresh headless Chromium with the network cut off."""
    from playwright.sync_api import sync_playwright

    require_browser()
    log = NetLog()
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=find_chromium(), headless=True,
                                    args=["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"])
        try:
            ctx = browser.new_context(viewport={"width": width, "height": height})

            def route(r):
                if _LOCAL.match(r.request.url):
                    r.continue_()
                else:
                    log.blocked.append(r.request.url)
                    r.abort("internetdisconnected")

            ctx.route("**/*", route)
            pg = ctx.new_page()
            pg.on("requestfailed", lambda rq: log.failed.append(f"{rq.url} ({rq.failure})"))
            pg.on("response", lambda rs: log.errors.append(f"{rs.status} {rs.url}") if rs.status >= 400 else None)
            yield pg, log
        finally:
            browser.close()
