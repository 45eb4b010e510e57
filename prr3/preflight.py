"""The checks of a ``reproduce`` run, before any notebook executes (:mod:`prr3.reproduce`).

Which notebooks run (:func:`notebooks`: all of them, or the chapters for another architecture);
the ``-p NAME VALUE`` parameters (:data:`RULES`, :func:`check_parameters`); a design the
notebooks apply to (:func:`check_design`); grids that fit in memory (:func:`check_sizes`); an
output folder that is not the checkout's (:func:`check_out`).  Each raises ValueError with one
line, exit status 2 from the command line.
"""
from __future__ import annotations

from pathlib import Path

from . import checks
from .checkout import FIGURE_DIR, NOTEBOOK_DIR, ROOT

__all__ = ["RULES", "PAPER_ARCH", "CHAPTERS", "DESIGN_DEFAULTS", "GRID_DEFAULTS", "PREFLIGHT_NODES", "notebooks",
           "notebook_parameters", "check_parameters", "check_design", "check_sizes", "check_out"]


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


def notebooks(only=None, arch: str = PAPER_ARCH, folder=None) -> list:
    """The notebooks of the paper, in order (``notebooks/NN_*.ipynb``, or those of ``folder``); for
    another architecture than the paper's, the chapters only (:data:`CHAPTERS`)."""
    nbs = sorted(p for p in Path(NOTEBOOK_DIR if folder is None else folder).glob("[0-9][0-9]_*.ipynb"))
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
    steps = out.get("scan_grid_steps")
    if steps is not None and 10.0 not in [float(v) for v in steps.split()]:
        # notebook 06 compares the scan with the paper protocol, whose grid step is 10 mm
        raise ValueError(f"parameter scan_grid_steps must include 10 (the paper protocol's grid step, mm) for the "
                         f"paper's {PAPER_ARCH}, got {steps!r}")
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
