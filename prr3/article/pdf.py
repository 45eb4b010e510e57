"""The article as a PDF: the page of :mod:`prr3.article.site` printed by headless Chromium
(A4, the page's print CSS; no LaTeX, no network).  ``python -m prr3 pdf`` (:mod:`prr3.cli.article`)
builds the page and prints it."""
from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

from ..files import atomic_path
from ..checkout import ROOT

__all__ = ["DEFAULT_PDF", "find_chromium", "build_pdf"]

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
    """Print the article page ``index`` to ``pdf`` with headless Chromium (A4, print CSS).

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
    import tempfile
    with tempfile.TemporaryDirectory(prefix="prr3-pdf-") as profile, atomic_path(pdf) as tmp:
        cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-dev-shm-usage",
               "--disable-background-networking", "--disable-component-update", f"--user-data-dir={profile}",
               # nothing but the page's own files: any host name fails at once
               "--host-resolver-rules=MAP * ~NOTFOUND", "--no-pdf-header-footer",
               f"--print-to-pdf={tmp}", Path(index).resolve().as_uri()]
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        if r.returncode != 0 or not Path(tmp).is_file() or Path(tmp).stat().st_size == 0:
            last = (r.stderr.strip().splitlines() or ["no output"])[-1]
            raise RuntimeError(f"chromium --print-to-pdf failed (exit {r.returncode}): {last}")
    return pdf
