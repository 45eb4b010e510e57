"""The live explorer as a web application: ``python -m prr3 app`` (``make app``).

The two views of :mod:`prr3.explore.widgets` (the manipulator at a pose, the
isoconditioning map) under one panel of controls -- the architecture (3-PRR,
3-RPR, 3-RRR), its design parameters and L, the working mode, the pose x, y,
theta (in degrees), the matrix -- served by Voilà on ``http://127.0.0.1:PORT/``:
a reader moves sliders and menus in the browser and never sees code.  On a wide
screen the views stand beside the controls, on a narrow one (a phone, 390 px)
under them, each as wide as the screen.  Voilà runs a Jupyter kernel per page, so
the views are the very objects the notebook explorer (chapter 7) uses.  How fast
the first page and a map update reach the screen is measured in a browser by
``benchmarks/explorer.py --browser`` (goals: 5 s and 0.5 s on a quiet machine).

Nothing is loaded from the network: ipywidgets' scripts and styles ship with
the Voilà and ipywidgets packages, and the ``prr3`` Voilà template written by
:func:`write_template` drops the two Font Awesome stylesheet links that Voilà's
``lab`` template takes from a CDN (Voilà bundles the same CSS).

:class:`ExplorerApp` is the page's content and can be used in any notebook;
:func:`serve` writes the page's notebook and the template into a temporary
folder and runs Voilà on it until interrupted.
"""
from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from ..arch import get as get_architecture, names as arch_names
from ..arch.design import PAPER_DESIGN
from ..analysis.isotropy import ISOTROPIC_THETA
from ..errors import Interrupted
from .controls import CONTROL_WIDTH, control_layout, picture_box, wrapping_box
from .voilaserver import pool_voila_options
from .widgets import MapExplorer, PoseExplorer

__all__ = ["DEFAULT_PORT", "ExplorerApp", "app_notebook", "write_template", "voila_command", "serve"]

#: Voilà's usual port.
DEFAULT_PORT = 8866
#: seconds Voilà has to stop after being asked before it is asked again (twice), then killed
_STOP_GRACE = 5.0
TEMPLATE = "prr3"


class _PoseView(PoseExplorer):
    def set_L(self, L):
        """Use the normalising length ``L`` (mm), or ``sqrt(2) r`` when None; redraw."""
        self._fixed_L = None if L is None else float(L)
        self.refresh()


class _MapView(MapExplorer):
    def set_L(self, L):
        """Use the normalising length ``L`` (mm), or ``sqrt(2) r`` when None; redraw (recomputes the loci)."""
        self._fixed_L = None if L is None else float(L)
        self.refresh()


class ExplorerApp:
    """Both explorer views under one panel of controls, for any architecture.

    Parameters
    ----------
    design : any prr3 design   initial architecture, lengths (3-PRR: R, r, l) and L (mm).  ``L``
                         follows ``sqrt(2) r`` unless the design sets another value.
    x, y : float         initial position of P, mm.   theta : float   rad (default pi/3; shown in degrees).
    mode : int           initial working mode.   matrix : {"A_bar", "B", "K_bar"}
    prepare : bool       compute the maps one step away while the page is idle (see
                         :class:`prr3.explore.widgets.MapExplorer`).

    The architecture menu (3-PRR, 3-RPR, 3-RRR) rebuilds the views for the chosen
    architecture: its design sliders (its parameters; the last values used for it, or its
    defaults), its working modes; the position, theta and matrix are kept, the mode when the
    architecture has it (else mode 1).

    Attributes
    ----------
    widget : ipywidgets.Box     the page: the controls, and the pose and the map beside them on a wide
                                screen, under them on a narrow one.
    pose, map : the views (:class:`prr3.explore.widgets.PoseExplorer`, :class:`prr3.explore.widgets.MapExplorer`)
                of the current architecture.
    controls : dict             the displayed controls by name: arch, the design's parameters (3-PRR:
                                R, r, l), L_auto, L, mode, x, y, theta (degrees), matrix.  Each carries
                                the CSS class ``prr3-control-NAME``; the pictures carry
                                ``prr3-pose-image`` and ``prr3-map-image``.
    """

    def __init__(self, design=PAPER_DESIGN, x: float = 0.0, y: float = 0.0,
                 theta: float = ISOTROPIC_THETA, mode: int = 1, matrix: str = "A_bar", prepare: bool = True):
        import ipywidgets as w
        self._prepare = bool(prepare)

        self._w = w
        self._last = {}  # architecture name -> its design sliders' last values
        self._links = []
        self.arch = w.Dropdown(options=list(arch_names()), value=design.ARCH, layout=control_layout())
        self.arch.add_class("prr3-control-arch")
        auto = math.isclose(design.L, math.sqrt(2.0) * design.r)
        self.L_auto = w.Checkbox(value=auto, description="L = \u221a2 r", indent=False, layout=control_layout())
        self.L = w.FloatSlider(value=design.L, min=10.0, max=600.0, step=1.0, description="L (mm)",
                               readout_format=".1f", continuous_update=False, disabled=auto,
                               style={"description_width": "70px"}, layout=control_layout())
        self.L_auto.add_class("prr3-control-L_auto")
        self.L.add_class("prr3-control-L")
        self._syncing = False
        self.L_auto.observe(self._auto_changed, names="value")
        self.L.observe(self._L_changed, names="value")
        self._design_head = w.HTML()
        self._design_box = w.VBox(layout=w.Layout(max_width="100%"))
        self._mode_box = w.VBox(layout=w.Layout(max_width="100%"))
        self._pose_box = w.VBox(layout=w.Layout(max_width="100%"))
        self._map_box = w.VBox(layout=w.Layout(max_width="100%"))

        def head(text):
            return w.HTML(f"<h4 style='margin: 10px 0 2px'>{text}</h4>")

        panel = w.VBox([head("Architecture"), self.arch, self._design_head, self._design_box, self.L_auto, self.L,
                        head("Working mode"), self._mode_box, head("Pose"), self._pose_box,
                        head("Map"), self._map_box],
                       layout=w.Layout(width=f"{CONTROL_WIDTH + 10}px", max_width="100%", flex="0 0 auto"))
        # basis: the narrower picture; beside the panel when that fits, else wrapped under it
        self._views = wrapping_box([], flex="1 1 520px", min_width="0")
        # controls first, the views beside them if the screen is wide enough, else under them
        self.widget = wrapping_box([panel, self._views], width="100%")
        self._build(design, x, y, theta, mode, matrix)
        self.arch.observe(self._arch_changed, names="value")

    def _build(self, design, x, y, theta, mode, matrix):
        """Make the views of ``design`` (theta in rad) and put their controls into the panel."""
        w = self._w
        self.map = _MapView(design, x, y, mode, matrix, prepare=self._prepare)
        self.pose = _PoseView(design, x, y, theta, mode)
        # the map's controls are the ones shown; the pose view follows them.  The map is the
        # slow view (its loci are recomputed on a change of design or mode): its own observer
        # runs first, the link's second, so the map is redrawn before the pose
        names = design.parameter_names()
        self._links = [w.link((self.map.controls[k], "value"), (self.pose.controls[k], "value"))
                       for k in ("x", "y", "mode") + names]
        self.map.controls["r"].observe(self._r_changed, names="value")
        c = self.map.controls
        self.controls = {"arch": self.arch, **{n: c[n] for n in names}, "L_auto": self.L_auto, "L": self.L,
                         "mode": c["mode"], "x": c["x"], "y": c["y"], "theta": self.pose.controls["theta"],
                         "matrix": c["matrix"]}
        for name in ("mode", "x", "y", "theta", "matrix") + names:
            self.controls[name].add_class(f"prr3-control-{name}")
        self.pose.image.add_class("prr3-pose-image")
        self.map.image.add_class("prr3-map-image")
        self._design_head.value = f"<h4 style='margin: 10px 0 2px'>Design of the {design.ARCH} (mm)</h4>"
        self._design_box.children = [c[n] for n in names]
        self._mode_box.children = [c["mode"]]
        self._pose_box.children = [c["x"], c["y"], self.pose.controls["theta"]]
        self._map_box.children = [c["matrix"]]
        self._views.children = [picture_box(self.pose.image, self.pose.html),
                                picture_box(self.map.image, self.map.html)]

    def _arch_changed(self, change):
        old, new = self.map.design.architecture, get_architecture(change["new"])
        c = self.map.controls
        self._last[old.name] = {n: c[n].value for n in old.design.parameter_names()}
        x, y, mode, matrix = c["x"].value, c["y"].value, c["mode"].value, c["matrix"].value
        theta = math.radians(self.pose.controls["theta"].value)
        kw = {**new.defaults(), **self._last.get(new.name, {})}
        kw["L"] = None if self.L_auto.value else self.L.value
        try:
            design = new.design(**kw)
        except ValueError:  # the last values made no valid design: the architecture's defaults
            design = new.design(**{**new.defaults(), "L": kw["L"]})
        for link in self._links:
            link.unlink()
        old_views = (self.map, self.pose)
        self._build(design, x, y, theta, mode if mode in new.modes else new.modes[0], matrix)
        for v in old_views:
            v.widget.close()
        if self.L_auto.value:
            self._show_auto_L()

    def _set_L(self, L):
        self.map.set_L(L)
        self.pose.set_L(L)

    def _auto_changed(self, change):
        self.L.disabled = bool(change["new"])
        if change["new"]:
            self._show_auto_L()
            self._set_L(None)
        else:
            self._set_L(self.L.value)

    def _L_changed(self, change):
        if not self._syncing and not self.L_auto.value:
            self._set_L(change["new"])

    def _r_changed(self, change):
        if self.L_auto.value:
            self._show_auto_L()

    def _show_auto_L(self):
        # the slider shows sqrt(2) r while it is not in use; moving it there redraws nothing
        self._syncing = True
        try:
            self.L.value = min(self.L.max, max(self.L.min, math.sqrt(2.0) * self.map.controls["r"].value))
        finally:
            self._syncing = False


def app_notebook(design=PAPER_DESIGN, prepare: bool = True):
    """The notebook Voilà serves: a title, a line of help and one cell showing :class:`ExplorerApp`
    (``prepare``: its argument)."""
    import nbformat
    nb = nbformat.v4.new_notebook()
    L = "None" if math.isclose(design.L, math.sqrt(2.0) * design.r) else repr(float(design.L))
    nb.cells = [
        nbformat.v4.new_markdown_cell(
            "## A planar three-DOF parallel manipulator: pose and isoconditioning map\n\n"
            "Choose the architecture (3-PRR, the paper's; 3-RPR; 3-RRR), then move a slider (the views "
            "update when you release it) or choose a working mode or a matrix.  First picture: the "
            "manipulator at the pose (x, y, θ in degrees) with its inverse condition numbers 1/κ; second: "
            "the best 1/κ over θ at every position of a 10 mm grid, the current position starred. "
            "Changing the design or the mode recomputes the map."),
        nbformat.v4.new_code_cell(
            f"import prr3\nfrom prr3.explore.app import ExplorerApp\n"
            f"app = ExplorerApp(prr3.{type(design).__name__}("
            + ", ".join(f"{n}={float(getattr(design, n))!r}" for n in design.parameter_names())
            + f", L={L}){'' if prepare else ', prepare=False'})\napp.widget"),
    ]
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    return nb


_INDEX = """{%- extends 'lab/index.html.j2' -%}
{#- Voila's lab template, without the two Font Awesome links to a CDN (Voila bundles that CSS) -#}
{%- block notebook_css -%}
{%- set voila_css = super() -%}
{{ voila_css | replace('<link rel="stylesheet" href="https://cdn.jsdelivr.net/npm/@fortawesome/fontawesome-free@^5/css/all.min.css" type="text/css" />', '') | replace('<link rel="stylesheet" href="https://cdn.jsdelivr.net/npm/@fortawesome/fontawesome-free@^5/css/v4-shims.min.css" type="text/css" />', '') }}
{%- endblock notebook_css -%}
"""


def write_template(root) -> Path:
    """Write the ``prr3`` Voilà template under ``root/voila/templates/prr3``; return ``root``.

    Put ``root`` on ``JUPYTER_PATH`` and pass ``--template=prr3`` to Voilà.
    """
    d = Path(root) / "voila" / "templates" / TEMPLATE
    d.mkdir(parents=True, exist_ok=True)
    (d / "conf.json").write_text(json.dumps({"base_template": "lab"}) + "\n", encoding="utf-8")
    (d / "index.html.j2").write_text(_INDEX, encoding="utf-8")
    return Path(root)


def voila_command(notebook, port: int = DEFAULT_PORT, open_browser: bool = False) -> list:
    """The Voilà command line serving ``notebook`` on 127.0.0.1:``port``."""
    # Voila through voilaserver: a kernel runs the page's notebook before the page is asked for
    cmd = [sys.executable, "-m", "prr3.explore.voilaserver", str(notebook), f"--port={int(port)}",
           "--Voila.ip=127.0.0.1", f"--template={TEMPLATE}", "--theme=light", "--Voila.port_retries=0",
           *pool_voila_options()]
    if not open_browser:
        cmd.append("--no-browser")
    return cmd


def _check_port_free(port: int) -> None:
    """Refuse a port that something on 127.0.0.1 already listens on (Voila would fail, later and at length)."""
    import socket
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as Voila's server binds
        try:
            s.bind(("127.0.0.1", int(port)))
        except OSError as e:
            raise ValueError(f"--port {port}: 127.0.0.1:{port} is in use ({e.strerror or e}); "
                             "choose another --port") from None


def _note_children(proc, seen: dict) -> None:
    """Add every live descendant of ``proc`` to ``seen`` (pid -> psutil.Process)."""
    import psutil
    try:
        for c in psutil.Process(proc.pid).children(recursive=True):
            seen.setdefault(c.pid, c)
    except psutil.Error:
        pass


def _stop_orphans(seen: dict) -> None:
    """Stop the processes Voila started that outlived it: a kernel its pool was starting when it
    was stopped is not shut down by Voila (it fails to find it) and would run on, an orphan."""
    import psutil
    alive = [p for p in seen.values() if p.is_running()]
    for p in alive:
        try:
            p.terminate()
        except psutil.Error:
            pass
    _, alive = psutil.wait_procs(alive, timeout=3)
    for p in alive:
        try:
            p.kill()
        except psutil.Error:
            pass


def serve(design=PAPER_DESIGN, port: int = DEFAULT_PORT, open_browser: bool = False, prepare: bool = True) -> int:
    """Serve the explorer on ``http://127.0.0.1:port/`` until Voilà stops; return its status.

    A stop signal (Ctrl-C, SIGTERM, SIGHUP) stops Voilà too and is raised, once it has stopped,
    as :class:`prr3.errors.Interrupted` (the command exits 128 + the signal).  A port in use is
    refused (ValueError) before anything starts.

    Parameters
    ----------
    design : any prr3 design   the initial design.
    port : int          TCP port on 127.0.0.1 (1..65535).
    open_browser : bool open the page in the default browser.
    prepare : bool      compute the maps one step away while a page is idle (:class:`ExplorerApp`).
    """
    import importlib.util
    if importlib.util.find_spec("voila") is None:
        raise ValueError("app: Voila is not installed (pip install -r requirements.txt)")
    import nbformat
    _check_port_free(port)
    with tempfile.TemporaryDirectory(prefix="prr3-app-") as tmp:
        nb_path = Path(tmp) / "prr3-explorer.ipynb"
        nbformat.write(app_notebook(design, prepare), nb_path)
        write_template(Path(tmp) / "jupyter")
        env = dict(os.environ)
        env["JUPYTER_PATH"] = os.pathsep.join(p for p in (str(Path(tmp) / "jupyter"), env.get("JUPYTER_PATH")) if p)
        print(f"prr3 app: serving the explorer on http://127.0.0.1:{port}/ (Ctrl-C stops it)", file=sys.stderr)
        proc = subprocess.Popen(voila_command(nb_path, port, open_browser), cwd=tmp, env=env)
        stopped_by = []  # the stop signal, once one came: the command then exits 128 + it

        def terminate(signum, frame):  # SIGTERM/SIGHUP stop Voila too (which stops its kernels)
            stopped_by.append(signum)
            proc.terminate()

        previous = {sig: signal.signal(sig, terminate) for sig in (signal.SIGTERM, signal.SIGHUP)}
        seen = {}  # every process Voila started (its kernels), as psutil.Process by pid
        try:
            asked, since = 0, None  # times this loop asked Voila to stop; when the stop was asked for
            while True:
                try:
                    status = proc.wait(timeout=0.2)
                    break
                except subprocess.TimeoutExpired:
                    _note_children(proc, seen)
                    # a SIGTERM that reaches Voila while it is starting is logged and lost (its event
                    # loop is not running yet): ask again, then kill it, rather than serve on
                    if stopped_by:
                        since = since or time.monotonic()
                        if time.monotonic() - since > _STOP_GRACE * (asked + 1):
                            asked += 1
                            (proc.terminate if asked < 3 else proc.kill)()
                except KeyboardInterrupt:
                    # a terminal's Ctrl-C reaches Voila too (same process group), a SIGINT sent to
                    # this process alone does not: stop it either way, and wait for it to finish
                    stopped_by.append(signal.SIGINT)
                    if proc.poll() is None:
                        proc.terminate()
            if stopped_by:
                raise Interrupted(stopped_by[0])
            return status
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
            if proc.poll() is None:
                proc.kill()
                proc.wait()
            _stop_orphans(seen)  # before the folder they run in is removed
