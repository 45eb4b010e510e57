"""The live explorer app: ``python -m prr3 app`` serves :class:`prr3.explore.app.ExplorerApp` with Voilà.

Without a browser: the one panel of controls drives both views (a change of
mode or design reaches the pose and the map), and L is a design control like
R, r, l (checked against :func:`prr3.explore.explorer.position_report` on the design
it names).  In Chromium (Playwright, network cut off): start the server, open
the page, change the working mode and the R slider through the page (a real
<select> choice and a real key press on the slider) and check that both
pictures change; choose the 3-RRR in the architecture menu and check that its
sliders replace the 3-PRR's; then narrow the window to 390 px and check that
the views stack under the controls, the page does not scroll sideways and no
control collapses.  How long a change takes to reach the screen is measured by
``benchmarks/explorer.py --browser``, not here (the suite must pass on a busy machine).
"""
from __future__ import annotations

import math
import os
import signal
import subprocess
import sys

import pytest

import prr3

from prr3 import Design, PAPER_DESIGN
from prr3.explore.app import ExplorerApp, app_notebook
from prr3.explore.pagescripts import MAP_RECORDER_JS, NARROW_PAGE_JS
from prr3.explore.explorer import explorer_loci, position_report

from _appserver import free_port, wait_until_serving
from _chromium import page, require_browser


def test_one_panel_drives_both_views():
    app = ExplorerApp(PAPER_DESIGN, x=20.0, y=-10.0, mode=1)
    assert set(app.controls) == {"arch", "R", "r", "l", "L_auto", "L", "mode", "x", "y", "theta", "matrix"}
    app.controls["mode"].value = 2
    assert app.pose.report.mode == 2 and app.map.report.mode == 2
    app.controls["R"].value = 220.0
    assert app.pose.report.design.R == 220.0
    expect = position_report(explorer_loci(Design(220.0, 100.0, 200.0), 2), "A_bar", 2, 20.0, -10.0)
    assert app.map.report.value == pytest.approx(expect.value, abs=1e-12)
    app.controls["theta"].value = 30.0  # degrees on the slider, radians in the computation
    assert app.pose.report.theta == pytest.approx(math.pi / 6, abs=1e-15)


def test_architecture_menu_rebuilds_the_design_sliders():
    app = ExplorerApp(PAPER_DESIGN, x=10.0, y=5.0, mode=3, matrix="K_bar")
    assert list(app.controls["arch"].options) == list(prr3.arch.names()) == ["3-PRR", "3-RPR", "3-RRR"]
    app.controls["R"].value = 210.0
    app.controls["arch"].value = "3-RRR"
    assert {"l1", "l2"} <= set(app.controls) and "l" not in app.controls
    assert isinstance(app.pose.report.design, prr3.RRRDesign) and app.pose.report.design == prr3.RRRDesign()
    assert app.controls["mode"].value == 3 and app.controls["matrix"].value == "K_bar"  # kept: the 3-RRR has mode 3
    expect = position_report(explorer_loci(prr3.RRRDesign(), 3), "K_bar", 3, 10.0, 5.0)
    assert app.map.report.value == pytest.approx(expect.value, abs=1e-12)
    assert app.controls["l1"] in app._design_box.children and "3-RRR" in app._design_head.value
    app.controls["l1"].value = 160.0  # the new sliders drive both views
    assert app.pose.report.design.l1 == 160.0 and app.map.report.mean == pytest.approx(
        explorer_loci(prr3.RRRDesign(l1=160.0), 3).mean("K_bar", 3))
    app.controls["arch"].value = "3-RPR"  # one working mode: mode 1
    assert app.controls["mode"].value == 1 and [o[1] for o in app.controls["mode"].options] == [1]
    assert {"rho_min", "rho_max"} <= set(app.controls)
    app.controls["arch"].value = "3-PRR"  # back: the last values of its sliders
    assert app.controls["R"].value == 210.0 and app.pose.report.design == Design(210.0, 100.0, 200.0)
    assert all(f"prr3-control-{n}" in c._dom_classes for n, c in app.controls.items())


def test_L_is_a_design_control():
    app = ExplorerApp()
    assert app.controls["L_auto"].value and app.controls["L"].disabled
    assert app.controls["L"].value == pytest.approx(math.sqrt(2) * 100.0)
    app.controls["L_auto"].value = False
    app.controls["L"].value = 120.0
    assert app.pose.report.design.L == 120.0
    d = Design(200.0, 100.0, 200.0, 120.0)
    for name in ("A_bar", "K_bar"):  # L scales A's third column: A_bar and K_bar change, B does not
        app.controls["matrix"].value = name
        assert app.map.report.value == pytest.approx(position_report(explorer_loci(d, 1), name, 1, 0.0, 0.0).value)
    app.controls["L_auto"].value = True
    assert app.pose.report.design.L == pytest.approx(math.sqrt(2) * 100.0)
    # with L automatic, a change of r moves the L slider to sqrt(2) r and redraws once, not twice
    n = {"map": 0}
    original = app.map.refresh

    def counted():
        n["map"] += 1
        original()
    app.map.refresh = counted
    app.controls["r"].value = 80.0
    assert app.controls["L"].value == pytest.approx(math.sqrt(2) * 80.0)
    assert app.pose.report.design.L == pytest.approx(math.sqrt(2) * 80.0)
    assert n["map"] == 1


def test_app_notebook_builds_the_design():
    nb = app_notebook(Design(210.0, 90.0, 190.0, 150.0))
    code = [c.source for c in nb.cells if c.cell_type == "code"]
    assert code == ["import prr3\nfrom prr3.explore.app import ExplorerApp\n"
                    "app = ExplorerApp(prr3.Design(R=210.0, r=90.0, l=190.0, L=150.0))\napp.widget"]
    assert "L=None))" in app_notebook(PAPER_DESIGN).cells[1].source
    rrr = app_notebook(prr3.RRRDesign(l1=120.0)).cells[1].source
    assert "prr3.RRRDesign(R=200.0, r=100.0, l1=120.0, l2=150.0, L=None)" in rrr


@pytest.mark.parametrize("args, word", [(["--port", "0"], "port"), (["--port", "x"], "port"), (["--R", "-1"], "R")])
def test_cli_app_bad_input(args, word):
    r = subprocess.run([sys.executable, "-m", "prr3", "app", *args], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and word in r.stderr, r.stderr


@pytest.fixture(scope="module")
def app_server():
    """``python -m prr3 app`` on a free port; stopped (with its Voilà and kernel) afterwards."""
    require_browser()
    port = free_port()
    proc = subprocess.Popen([sys.executable, "-m", "prr3", "app", "--port", str(port)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    url = f"http://127.0.0.1:{port}/"
    try:
        wait_until_serving(url, proc)
    except RuntimeError as e:
        pytest.fail(f"{e}: {proc.stderr.read()[-2000:] if proc.poll() is not None else ''}")
    yield url
    os.killpg(proc.pid, signal.SIGTERM)  # the process group this fixture started: app, Voila, kernel
    try:
        proc.wait(20)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()


def test_app_in_headless_chromium(app_server, tmp_path):
    with page(1500, 1000) as (pg, net):
        pg.goto(app_server, wait_until="load", timeout=300_000)
        # the first visit runs the notebook in a new kernel (a fresh clone also compiles numba)
        pg.wait_for_function("(() => { const i = document.querySelector('img.prr3-map-image');"
                             " return i && i.naturalWidth > 0; })()", timeout=300_000)
        pg.wait_for_function("document.querySelector('img.prr3-pose-image').naturalWidth > 0")
        assert "import" not in pg.inner_text("body")  # no code on the page
        map_img, pose_img = pg.locator("img.prr3-map-image"), pg.locator("img.prr3-pose-image")
        readout_R = pg.locator(".prr3-control-R .widget-readout")
        assert readout_R.inner_text().strip() == "200.0"
        assert pg.locator(".prr3-control-theta .widget-readout").inner_text().strip() == "60.0"  # degrees

        def press_R():
            pg.locator(".prr3-control-R .noUi-handle").focus()
            pg.keyboard.press("ArrowRight")

        def changed(what, act, wait_pose=True):
            before_map, before_pose = map_img.screenshot(), pose_img.screenshot()
            pg.evaluate(MAP_RECORDER_JS)
            act()
            pg.wait_for_function("window.__prr3.changes.length > 0", timeout=60_000)
            rec = pg.evaluate("window.__prr3")
            assert rec["input"] is not None and rec["changes"][0]["w"] > 0, (what, rec)
            assert map_img.screenshot() != before_map, f"{what}: the map did not change"
            for _ in range(50):  # the pose view is redrawn after the map: give it up to ~10 s
                if not wait_pose or pose_img.screenshot() != before_pose:
                    break
                pg.wait_for_timeout(200)
            else:
                pytest.fail(f"{what}: the pose view did not change")

        changed("mode 1 -> 2", lambda: pg.select_option(".prr3-control-mode select", index=1))
        changed("R 200 -> 205", press_R)
        assert readout_R.inner_text().strip() == "205.0"
        # the architecture menu: the 3-RRR's sliders replace the 3-PRR's, and its views are drawn
        pg.select_option(".prr3-control-arch select", "3-RRR")
        pg.wait_for_selector(".prr3-control-l1 .widget-readout", timeout=60_000)
        pg.wait_for_function("(() => { const i = document.querySelector('img.prr3-map-image');"
                             " return i && i.naturalWidth > 0 && i.complete; })()", timeout=60_000)
        assert pg.locator(".prr3-control-l1 .widget-readout").inner_text().strip() == "150.0"
        assert pg.locator(".prr3-control-l").count() == 0
        map_img, pose_img = pg.locator("img.prr3-map-image"), pg.locator("img.prr3-pose-image")
        changed("3-RRR mode 2 -> 3", lambda: pg.select_option(".prr3-control-mode select", index=2))
        (tmp_path / "app.png").write_bytes(pg.screenshot())
        # a phone's width: the views stack under the controls, each as wide as the screen,
        # nothing scrolls sideways and no control collapses into a narrow column
        pg.set_viewport_size({"width": 390, "height": 844})
        pg.wait_for_timeout(500)
        fit = pg.evaluate(NARROW_PAGE_JS)
        (tmp_path / "app-390.png").write_bytes(pg.screenshot(full_page=True))
        assert fit["page"] <= fit["window"] == 390, fit
        for name in ("pose", "map"):
            b = fit[name]
            assert b["x"] >= 0 and b["x"] + b["w"] <= 390 and b["w"] >= 300, (name, fit)
            assert b["y"] > fit["slider"]["y"], (name, fit)  # under the controls
        assert fit["map"]["y"] > fit["pose"]["y"] + fit["pose"]["h"] - 1, fit  # one under the other
        assert fit["narrowest"] >= 300 and fit["slider"]["x"] + fit["slider"]["w"] <= 390, fit
        assert net.blocked == [] and net.failed == [] and net.errors == []
    # how fast the page and an update reach the screen is measured by benchmarks/explorer.py --browser
