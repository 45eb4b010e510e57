"""The paper as a web page: ``python -m prr3 html`` builds it; headless Chromium renders it.

The browser test serves the built site from a local http.server on
127.0.0.1 and drives Chromium over the DevTools protocol (tests/_chromium.py,
standard library only): it checks that the title is in the DOM, that every
image loaded (naturalWidth > 0), that Table 1 is a table, and that a
screenshot is not blank.  It skips only when no chromium executable exists.
"""
from __future__ import annotations

import functools
import http.server
import io
import os
import shutil
import subprocess
import sys
import threading

import pytest

from prr3.reproduce import FIGURE_DIR, NOTEBOOK_DIR
from prr3.site import TITLE, build_site, chapters, table1_html

from _chromium import Browser, chromium_path

TABLE1_CSV = """mode,matrix,paper,paper_protocol,exact
1,A_bar,0.354,0.3540,0.3850
1,B,0.709,0.7090,0.7090
1,K_bar,0.329,0.3290,0.3300
2,A_bar,0.511,0.5110,0.5300
2,B,0.709,0.7090,0.7090
2,K_bar,0.460,0.4600,0.4700
"""


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """The site built from the committed notebooks and a copy of figures/ (with a Table 1 if none yet)."""
    tmp = tmp_path_factory.mktemp("site")
    figs = tmp / "figures"
    shutil.copytree(FIGURE_DIR, figs)
    if not (figs / "table1.csv").exists() and not (figs / "table1.md").exists():
        # notebook 06 writes it; until it exists here, use a stand-in with the paper's numbers
        (figs / "table1.csv").write_text(TABLE1_CSV)
    index = build_site(tmp / "html", notebook_dir=NOTEBOOK_DIR, figure_dir=figs)
    return index.parent, figs


def test_site_files(site):
    out, figs = site
    index = (out / "index.html").read_text(encoding="utf-8")
    assert TITLE in index
    for author in ("Chablat", "Caro", "Wenger", "Angeles"):
        assert author in index
    assert 'id="table1"' in index
    chaps = chapters(NOTEBOOK_DIR)
    assert chaps, "no notebooks"
    for path, name, title in chaps:
        assert (out / name).is_file()
        assert f'href="{name}"' in index
    for png in figs.glob("*.png"):
        assert (out / "figures" / png.name).read_bytes() == png.read_bytes()
        assert f'src="figures/{png.name}"' in index
    # executed outputs are rendered, not re-executed: the chapter holds the notebook's images
    first = (out / chaps[0][1]).read_text(encoding="utf-8")
    assert "data:image/png;base64" in first and 'href="index.html"' in first


def test_table1_html_from_csv_and_md(tmp_path):
    assert table1_html(tmp_path) is None
    (tmp_path / "table1.md").write_text("| mode | matrix | paper |\n|---|---|---|\n| 1 | A_bar | 0.354 |\n")
    t = table1_html(tmp_path)
    assert t.startswith('<table class="table1" id="table1">') and "<td>0.354</td>" in t
    (tmp_path / "table1.csv").write_text(TABLE1_CSV)
    t = table1_html(tmp_path)
    assert t.count("<tr>") == 7 and "0.511" in t


def test_cli_html(tmp_path):
    out = tmp_path / "web"
    r = subprocess.run([sys.executable, "-m", "prr3", "html", "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (out / "index.html").is_file()
    bad = tmp_path / "a-file"
    bad.write_text("x")
    r = subprocess.run([sys.executable, "-m", "prr3", "html", "--out", str(bad)], capture_output=True, text=True)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and "--out" in r.stderr


@pytest.fixture(scope="module")
def server(site):
    out, _ = site
    handler = functools.partial(_QuietHandler, directory=str(out))
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    t = threading.Thread(target=httpd.serve_forever, daemon=True)
    t.start()
    yield f"http://127.0.0.1:{httpd.server_address[1]}"
    httpd.shutdown()
    httpd.server_close()


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


def _not_blank(png: bytes) -> tuple:
    from PIL import Image
    im = Image.open(io.BytesIO(png)).convert("RGB")
    small = im.resize((120, 90))
    colours = len(small.getcolors(maxcolors=1 << 16) or ())
    extrema = im.getextrema()
    return im.size, colours, extrema


@pytest.mark.skipif(chromium_path() is None and not os.environ.get("PRR3_REQUIRE_BROWSER"),
                    reason="chromium is not installed (apt-get install chromium)")
def test_site_in_headless_chromium(site, server, tmp_path):
    out, figs = site
    chaps = chapters(NOTEBOOK_DIR)
    with Browser() as b:
        b.goto(f"{server}/index.html")
        assert b.eval("document.getElementById('title').textContent") == TITLE
        assert TITLE in b.eval("document.title")
        imgs = b.eval("Array.from(document.images).map(i => [i.getAttribute('src'), i.complete, i.naturalWidth])")
        assert len(imgs) == len(list(figs.glob("*.png"))) > 0
        for src, complete, width in imgs:
            assert complete and width > 0, f"image {src} did not load"
        rows = b.eval("document.querySelectorAll('table#table1 tr').length")
        assert rows >= 3, "Table 1 is not rendered as a table"
        links = b.eval("Array.from(document.querySelectorAll('ol.chapters a')).map(a => a.getAttribute('href'))")
        assert links == [name for _, name, _ in chaps]
        shot = b.screenshot()
        (tmp_path / "index.png").write_bytes(shot)
        size, colours, extrema = _not_blank(shot)
        assert size[0] >= 800 and colours > 20, f"index screenshot looks blank ({colours} colours)"

        # one chapter: the first notebook, its rendered outputs (inline PNG images) loaded
        b.goto(f"{server}/{chaps[0][1]}")
        text = b.eval("document.body.innerText")
        assert chaps[0][2] in text
        widths = b.eval("Array.from(document.images).map(i => i.naturalWidth)")
        assert widths and all(wd > 0 for wd in widths)
        shot = b.screenshot()
        (tmp_path / "chapter.png").write_bytes(shot)
        size, colours, _ = _not_blank(shot)
        assert colours > 20, f"chapter screenshot looks blank ({colours} colours)"
