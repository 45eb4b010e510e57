"""Regenerate every figure and table: run the notebooks in order with papermill.

``python -m prr3 reproduce`` executes ``notebooks/NN_*.ipynb`` in order, writes
the executed notebooks back in place and their figures and tables to
``figures/``.  With ``--out DIR`` the executed notebooks go to ``DIR`` and the
figures and tables to ``DIR/figures``; the committed ones are untouched.
``-p NAME VALUE`` overrides a parameter (the cell tagged ``parameters``) in every
notebook that declares it, and needs ``--out`` (a parameter run never rewrites
the committed files).  Names, values, the design, the grid sizes and the output
folder are all checked before anything runs; one run at a time may write into a
folder (a lock), and an interrupted run leaves every file whole and no temporary.

``--arch A`` runs the paper's chapters (notebooks 01-06, :data:`CHAPTERS`) for
another architecture, with its own design parameters (``-p l1 130`` for the 3-RRR;
defaults from the architecture), and needs ``--out``: the committed notebooks are
the paper's 3-PRR.  Each chapter says, where a step of the paper does not apply to
that architecture, why.

The executed notebooks are made deterministic: papermill's timestamps, paths
and durations are stripped from the metadata, so that two runs on one machine
give byte-identical files.
"""
from __future__ import annotations

import os
import sys
import time
from pathlib import Path

from . import checks
from .checkout import FIGURE_DIR, NOTEBOOK_DIR, ROOT
from .files import atomic_path, locked_dir, sweep_temporaries
from .nbclean import WIDGET_VIEW, clean_notebook, coalesce_streams

__all__ = ["ROOT", "NOTEBOOK_DIR", "FIGURE_DIR", "RULES", "CHAPTERS", "PAPER_ARCH", "notebooks", "notebook_parameters",
           "check_parameters", "check_design", "check_sizes", "check_out", "coalesce_streams", "clean_notebook", "reproduce", "WIDGET_VIEW"]



def _length(name, allow_none=False):
    def conv(v):
        if allow_none and str(v).strip().lower() == "none":
            return None
        return checks.length(name, v)
    return conv


def _integer(name, lo, hi):
    return lambda v: checks.integer(name, v, lo, hi)


def _lengths(name):
    """A space-separated list of lengths (mm), returned as the same kind of string."""
    def conv(v):
        parts = str(v).split()
        if not parts:
            raise ValueError(f"{name} must be one or more lengths in mm separated by spaces, got {v!r}")
        return " ".join(f"{checks.length(name, p):g}" for p in parts)
    return conv


#: How a ``-p NAME VALUE`` string is checked and converted, by parameter name (:mod:`prr3.checks`).
#: A notebook parameter without a rule cannot be set from the command line.
RULES = {
    "R": _length("R"), "r": _length("r"), "l": _length("l"),
    "rho_min": _length("rho_min"), "rho_max": _length("rho_max"), "l1": _length("l1"), "l2": _length("l2"),
    "L": _length("L", allow_none=True),
    "step": _length("step"), "exact_step": _length("exact_step"), "aspect_step": _length("aspect_step"),
    "scan_grid_steps": _lengths("scan_grid_steps"),
    "n_theta": _integer("n_theta", checks.N_THETA_MIN, checks.N_THETA_MAX), "n_grid": _integer("n_grid", 3, 5001),
}

#: The architecture of the paper, of the committed notebooks and of ``reproduce`` without ``--arch``.
PAPER_ARCH = "3-PRR"
#: The notebooks that are the paper's chapters, which ``--arch`` runs for any architecture.
CHAPTERS = ("01", "02", "03", "04", "05", "06")

#: Notebook parameters the design is made of, and their defaults (the paper's design).
DESIGN_DEFAULTS = {"R": 200.0, "r": 100.0, "l": 200.0, "L": None}
#: Defaults of the grid parameters, as in the notebooks' ``parameters`` cells.
GRID_DEFAULTS = {"step": 5.0, "exact_step": 2.5, "n_theta": 360}


def notebooks(only=None, arch: str = PAPER_ARCH) -> list:
    """The notebooks of the paper, in order (``notebooks/NN_*.ipynb``); for another architecture
    than the paper's, the chapters only (:data:`CHAPTERS`)."""
    nbs = sorted(p for p in NOTEBOOK_DIR.glob("[0-9][0-9]_*.ipynb"))
    if arch != PAPER_ARCH:
        every = nbs
        nbs = [p for p in nbs if p.stem[:2] in CHAPTERS]
        if only:
            other = [o for o in only if str(o).strip() and not any(p.stem.startswith(o) or p.name == o for p in nbs)
                     and any(p.stem.startswith(o) or p.name == o for p in every)]
            if other:
                raise ValueError(f"--only {other[0]}: --arch {arch} runs the paper's chapters only, choose from "
                                 f"{', '.join(p.stem for p in nbs)}")
    if only is not None and any(not str(o).strip() for o in only):
        # every name starts with "": an empty shell variable would rerun every notebook
        raise ValueError("--only: an empty name matches every notebook; give a prefix such as 01, "
                         f"choose from {', '.join(p.stem for p in nbs)}")
    if only:
        sel = [p for p in nbs if any(p.stem.startswith(o) or p.name == o for o in only)]
        missing = [o for o in only if not any(p.stem.startswith(o) or p.name == o for p in nbs)]
        if missing:
            raise ValueError(f"--only: no notebook matches {', '.join(missing)}; "
                             f"choose from {', '.join(p.stem for p in nbs)}")
        nbs = sel
    return nbs


def notebook_parameters(path) -> dict:
    """Names and default values (as source text) of a notebook's ``parameters`` cell."""
    import papermill
    return {k: v["default"] for k, v in papermill.inspect_notebook(str(path)).items()}


def check_parameters(pairs, nbs, arch: str | None = None) -> dict:
    """Validate ``[(name, value), ...]`` against the notebooks' parameters; return converted values.

    Raises
    ------
    ValueError
        For a name no notebook declares, a name without a rule in :data:`RULES`,
        a value its rule refuses (the message starts with ``parameter NAME``),
        or a design that :class:`prr3.Design` refuses.  With ``arch``, the design
        parameters must be that architecture's, and only its design is checked.
    """
    declared = set()
    for p in nbs:
        declared |= set(notebook_parameters(p))
    declared.discard("out_dir")
    out = {}
    for name, value in pairs:
        if name not in declared:
            raise ValueError(f"unknown parameter {name!r}; the notebooks take: {', '.join(sorted(declared))}")
        conv = RULES.get(name)
        if conv is None:
            raise ValueError(f"parameter {name} cannot be set from the command line (no check for it in "
                             f"prr3.reproduce.RULES); settable: {', '.join(sorted(declared & set(RULES)))}")
        try:
            out[name] = conv(value)
        except ValueError as e:
            raise ValueError(f"parameter {e}") from None
    from .arch import get, names
    if arch is not None:
        a = get(arch)
        design_names = {n for x in names() for n in get(x).parameters}
        wrong = sorted(n for n in out if n in design_names and n not in a.parameters)
        if wrong:
            raise ValueError(f"parameter {wrong[0]} is not a parameter of the {a.name} (its design: "
                             f"{', '.join(a.parameters)})")
        kw = a.defaults()
        kw.update({k: v for k, v in out.items() if k in kw})
        a.design(**kw)
        return out
    for name in names():  # every architecture's design the parameters change must be valid
        arch = get(name)
        if set(arch.parameters) & set(out):
            kw = arch.defaults()
            kw.update({k: v for k, v in out.items() if k in kw})
            arch.design(**kw)
    return out


def _design(params, arch: str = PAPER_ARCH):
    from .arch import design_from
    if arch != PAPER_ARCH:
        return design_from(arch, **params)
    from .arch.design import Design
    return Design(**{k: params.get(k, v) for k, v in DESIGN_DEFAULTS.items()})


def _given(params, names) -> str:
    return " ".join(f"-p {k} {params[k]:g}" for k in names if k in params and params[k] is not None)


#: positions per side of the grid on which :func:`check_design` looks for a reachable position, at most
PREFLIGHT_NODES = 401


def check_design(params, arch: str = PAPER_ARCH) -> None:
    """Refuse, before any notebook runs, a design that the notebooks' story does not apply to.

    Two properties every notebook relies on, both cheap to decide:

    * the workspace is not empty: some node of the ``step`` grid (at most
      :data:`PREFLIGHT_NODES` per side) is reachable with some orientation;
    * the isotropic pose P = O, theta = pi/3 (notebooks 01, 03, 04, 07 are
      built around it) is reachable in working modes 1 and 2;
    * in both modes some characteristic length makes it isotropic: the
      off-diagonal terms of A_bar A_bar^T vanish for L^2 = -k_1 k_2 / (l_1^T l_2)
      (eqs. 9d-f, notebook 03), which must be positive (it is not, e.g., in
      mode 2 for r > 152 mm when R = l = 200 mm).

    Raises
    ------
    ValueError
        One line naming the parameters given and what fails.

    For another architecture (``arch``) only the first property is checked, in its
    first working mode: its chapters find their reference pose themselves (the
    pose of its characteristic length) and say so where a step does not apply.
    """
    if arch != PAPER_ARCH:
        _check_workspace(params, arch)
        return
    if not set(DESIGN_DEFAULTS) & set(params):
        return  # the paper's design
    import numpy as np

    from .analysis.isotropy import isotropic_pose
    from .motion.jacobians import jacobians
    from .motion.kinematics import inverse_kinematics
    from .analysis.loci import position_grid
    from .analysis.orientation import best_over_theta
    d = _design(params)
    given = _given(params, DESIGN_DEFAULTS)
    w = d.R + d.r + d.l
    step = max(params.get("step", GRID_DEFAULTS["step"]), 2 * w / (PREFLIGHT_NODES - 1))
    g = position_grid(d, step=step)
    X, Y = g.mesh()
    reach = best_over_theta(d, X, Y, modes=(1,), n_theta=checks.N_THETA_MIN, method="exact").reachable
    if not np.any(reach):
        raise ValueError(f"{given}: the workspace is empty in this design (R = {d.R:g}, r = {d.r:g}, "
                         f"l = {d.l:g} mm: no position of a {step:.3g} mm grid is reachable with any "
                         "orientation); the notebooks need a workspace")
    x, y, th = isotropic_pose(d)
    bad = [m for m in (1, 2) if not bool(inverse_kinematics(d, x, y, th, m).reachable)]
    if bad:
        raise ValueError(f"{given}: the isotropic pose P = O, theta = pi/3 is not reachable in this design "
                         f"(working mode{'s' if len(bad) > 1 else ''} {' and '.join(map(str, bad))}; "
                         f"R = {d.R:g}, r = {d.r:g}, l = {d.l:g} mm); notebooks 01, 03, 04 and 07 are built "
                         "around it")
    for m in (1, 2):
        J = jacobians(d, x, y, th, m)
        L2 = -J.ik.k[0] * J.ik.k[1] / float(J.ik.l_vec[0] @ J.ik.l_vec[1])
        if not L2 > 0:
            raise ValueError(f"{given}: no characteristic length makes the pose P = O, theta = pi/3 isotropic in "
                             f"working mode {m} (L^2 = -k1 k2 / (l1 . l2) = {L2:.4g} mm^2 is not positive; "
                             f"R = {d.R:g}, r = {d.r:g}, l = {d.l:g} mm); notebook 03 studies the isotropy of "
                             "modes 1 and 2")


def _check_workspace(params, arch: str) -> None:
    import numpy as np

    from .analysis.loci import position_grid
    from .analysis.orientation import best_over_theta
    d = _design(params, arch)
    a = d.architecture
    w = a.extent(d)
    step = max(params.get("step", GRID_DEFAULTS["step"]), 2 * w / (PREFLIGHT_NODES - 1))
    X, Y = position_grid(d, step=step).mesh()
    reach = best_over_theta(d, X, Y, modes=(a.modes[0],), n_theta=checks.N_THETA_MIN, method="exact").reachable
    if not np.any(reach):
        given = " ".join(f"{k} = {getattr(d, k):g}" for k in a.parameters if k != "L")
        raise ValueError(f"--arch {a.name}: the workspace is empty in this design ({given} mm: no position of a "
                         f"{step:.3g} mm grid is reachable with any orientation); the chapters need a workspace")


def check_sizes(params, arch: str = PAPER_ARCH) -> "checks.GridCost":
    """Refuse grid parameters (``step``, ``exact_step``, ``n_theta``) whose computations cannot fit in memory.

    Estimates the two largest computations of the notebooks: the loci of
    notebook 05 on the ``step`` grid and the exact Table 1 of notebook 06 on
    the ``exact_step`` grid (both modes 1 and 2, ``n_theta`` samples).

    Returns
    -------
    GridCost
        Peak memory of the larger, time of both.
    """
    from .analysis.loci import position_grid
    d = _design(params, arch)
    n_theta = params.get("n_theta", GRID_DEFAULTS["n_theta"])
    total = None
    for name, where in (("step", "notebook 05's loci"), ("exact_step", "notebook 06's exact Table 1")):
        s = params.get(name, GRID_DEFAULTS[name])
        try:
            g = position_grid(d, step=s)
        except ValueError as e:
            raise ValueError(f"parameter {name}: {e}") from None
        c = checks.grid_cost(g.x.size * g.y.size, n_theta, 2, "exact")
        checks.check_grid_cost(f"-p {name} {s:g}: {where} ({g.x.size}x{g.y.size} positions, {n_theta} theta "
                               "samples, 2 modes)", c, hint=f"use a larger {name}")
        total = c if total is None else total + c
    return total


def check_out(out) -> Path:
    """The ``--out`` folder of a run, refused if it cannot be written or would rewrite committed files.

    It must not be the checkout itself (its ``figures/`` are the committed
    ones), nor lie inside ``notebooks/``, ``figures/`` or ``tests/`` (where the
    test suite would collect the executed notebooks).
    """
    p = checks.output_dir("--out", out).resolve()
    root = ROOT.resolve()
    if p == root:
        raise ValueError(f"--out must not be the checkout itself ({str(out)!r}): its figures/ are the committed ones")
    for tracked in (NOTEBOOK_DIR, FIGURE_DIR, ROOT / "tests"):
        t = tracked.resolve()
        if p == t or t in p.parents:
            raise ValueError(f"--out must not be inside {tracked.name}/ of the checkout, got {str(out)!r}")
    return p


def _cell_name(path: Path, error) -> str:
    """The failing cell's id in the source notebook (papermill's execution count is shifted by the
    injected parameters cell), with the execution count; the count alone if the id is not found."""
    import nbformat
    try:
        nb = nbformat.read(str(path), as_version=4)
    except (OSError, ValueError):
        return str(error.exec_count)
    for cell in nb.cells:
        if cell.cell_type == "code" and cell.source == error.source and cell.get("id"):
            return f"{cell.id} (execution count {error.exec_count})"
    return str(error.exec_count)


def _atomic_write_nb(nb, path: Path):
    import nbformat
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8") as f:
            nbformat.write(nb, f)


def reproduce(out=None, parameters=(), only=None, log=sys.stderr, arch: str = PAPER_ARCH) -> int:
    """Execute the notebooks in order; return a process exit status (0 ok, 1 a notebook failed).

    Every check runs before any notebook does, and raises ValueError (exit
    status 2 from the command line): an unknown parameter, a bad value, an
    unknown notebook, ``-p`` without ``out`` (a parameter run never rewrites
    the committed notebooks and figures), an ``out`` that cannot be written or
    lies in the checkout's tracked folders, a design the notebooks do not
    apply to (:func:`check_design`), grids too large for memory
    (:func:`check_sizes`), or another run writing into the same folders.

    With ``arch`` another architecture than the paper's, the chapters
    (:data:`CHAPTERS`) run for it; ``out`` is then required.

    A notebook that fails is reported (file, cell, exception) and the others
    still run.  An interruption (Ctrl-C, SIGTERM) stops the kernel; every file
    is then either as it was or completely rewritten, and no temporary is left.
    """
    import papermill
    from papermill.exceptions import PapermillExecutionError

    from .arch import get
    arch = get(arch).name
    nbs = notebooks(only, arch)
    if not nbs:
        raise ValueError(f"no notebooks found in {NOTEBOOK_DIR}")
    if parameters and out is None:
        raise ValueError("-p needs --out DIR: a parameter run writes its notebooks and figures there and never "
                         "rewrites the committed ones")
    if arch != PAPER_ARCH and out is None:
        raise ValueError(f"--arch {arch} needs --out DIR: the committed notebooks are the paper's {PAPER_ARCH}, "
                         "another architecture's chapters are written there")
    params = check_parameters(parameters, nbs, None if arch == PAPER_ARCH else arch)
    if out is None:
        nb_out, fig_out = NOTEBOOK_DIR, FIGURE_DIR
    else:
        nb_out = check_out(out)
        fig_out = nb_out / "figures"
    cost = check_sizes(params, arch)
    check_design(params, arch)
    if arch != PAPER_ARCH:
        params = {"arch": arch, **params}
    os.environ.setdefault("MPLBACKEND", "module://matplotlib_inline.backend_inline")
    # the paper's design: figures are checked for overlapping labels as under the test suite.  A
    # parameter run draws other designs, whose labels may touch: it is not refused for that
    # (the figures' bytes do not depend on the check, see plotting.save_figure)
    from .plotting.style import STRICT_LABELS_ENV
    strict_before = os.environ.get(STRICT_LABELS_ENV)  # put back afterwards: the caller's setting
    if params:
        os.environ.pop(STRICT_LABELS_ENV, None)
    else:
        os.environ[STRICT_LABELS_ENV] = "1"
    try:
        return _run(nbs, params, out, nb_out, fig_out, cost, log, papermill, PapermillExecutionError)
    finally:
        if strict_before is None:
            os.environ.pop(STRICT_LABELS_ENV, None)
        else:
            os.environ[STRICT_LABELS_ENV] = strict_before


def _run(nbs, params, out, nb_out, fig_out, cost, log, papermill, PapermillExecutionError) -> int:
    if cost.seconds > 60:
        print(f"reproduce: the largest computations alone take about {checks.duration(cost.seconds)} "
              f"and {checks._size(cost.bytes)} of memory (a rough estimate)", file=log, flush=True)
    total = time.perf_counter()
    failed = []
    with locked_dir(nb_out), locked_dir(fig_out):
        for folder in (nb_out, fig_out):
            sweep_temporaries(folder)  # left by a run that was killed (SIGKILL)
        try:
            for k, path in enumerate(nbs, 1):
                declared = notebook_parameters(path)
                p = {n: v for n, v in params.items() if n in declared}
                if out is not None and "out_dir" in declared:
                    p["out_dir"] = str(fig_out)
                print(f"[{k}/{len(nbs)}] {path.name} ...", end="", file=log, flush=True)
                t0 = time.perf_counter()
                try:
                    nb = papermill.execute_notebook(  # output_path None: papermill writes nothing itself
                        str(path), None, parameters=p, cwd=str(NOTEBOOK_DIR), kernel_name="python3",
                        progress_bar=False, log_output=False, request_save_on_cell_execute=False,
                        shutdown_kernel="immediate",  # a stopped run must not wait for the kernel
                        extra_arguments=["--IPKernelApp.log_level=CRITICAL"])  # no transport warning on stderr
                except KeyboardInterrupt:  # Ctrl-C, SIGTERM: end the progress line, then stop
                    print(" stopped", file=log, flush=True)
                    import logging  # the killed kernel's pending client tasks: not worth a traceback
                    logging.getLogger("asyncio").setLevel(logging.CRITICAL)
                    raise
                except PapermillExecutionError as e:
                    print(" FAILED", file=log)
                    evalue = str(e.evalue).splitlines()[0] if e.evalue else ""
                    line = f"{path.name}: cell {_cell_name(path, e)} raised {e.ename}: {evalue}"
                    print(line, file=log, flush=True)
                    failed.append(line)
                    continue
                _atomic_write_nb(clean_notebook(nb), nb_out / path.name)
                print(f" done in {time.perf_counter() - t0:.1f} s", file=log, flush=True)
        finally:
            for folder in (nb_out, fig_out):  # a kernel stopped in a save leaves its temporary
                sweep_temporaries(folder, legacy=False)
    if failed:
        print(f"{len(failed)} of {len(nbs)} notebooks failed" + (" with these parameters" if params else "")
              + ":\n  " + "\n  ".join(failed), file=log)
        return 1
    print(f"reproduced {len(nbs)} notebooks in {time.perf_counter() - total:.1f} s; "
          f"figures and tables in {fig_out}", file=log)
    return 0
