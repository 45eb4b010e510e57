"""The package layout: public names, old module paths, layers that import one way, module sizes.

The layers, lowest first (README, "The package"):

    arch -> engine -> motion -> analysis -> atlas -> plotting -> article, explore -> cli

A module may import its own layer and the layers below it, never one above; ``article``
and ``explore`` are siblings and do not import each other.  The package root's utilities
(``checks``, ``errors``, ``files``, ``checkout``, ``nbclean``, ``_version``, ``_moved``, ``jit``, ``tables``)
import nothing of prr3; ``reproduce`` runs the notebooks (``preflight`` checks a run first) and sits beside the article.
"""
from __future__ import annotations

import ast
import importlib
import re
import sys
from pathlib import Path

import pytest

import prr3
from prr3 import _moved

PKG = Path(prr3.__file__).resolve().parent
ROOT = PKG.parent

LAYERS = ["arch", "engine", "motion", "analysis", "atlas", "plotting", "article", "explore", "cli"]
RANK = {"arch": 1, "engine": 2, "motion": 3, "analysis": 4, "atlas": 5, "plotting": 6,
        "article": 7, "explore": 7, "reproduce": 7, "preflight": 6.5, "cli": 8}
ROOT_UTILITIES = {"checks", "errors", "files", "checkout", "nbclean", "_version", "_moved", "jit", "tables"}

#: every name ``import prr3`` offered before the layout in layers (it must keep them all)
PUBLIC_NAMES = sorted("""
AssemblyBatch AssemblyModes CharacteristicLengthFit Curves Design DesignIndex DirectKinematics
ForwardKinematics ISOTROPIC_THETA InverseConditions InverseKinematics IsotropySearch Jacobians Loci
MATRICES MODES ModeIndex OrientationOptimum PAPER_DESIGN PAPER_TABLE1 PHI PathStudy PlanarDesign
PositionGrid RPRDesign RRRDesign SYMMETRIES Symmetry Table1 apply_symmetry architecture
architecture_of architectures assembly_modes assembly_modes_batch best_over_theta design_from design_length with_design_length
characteristic_length check_mode compute_loci constant_orientation_boundary design_index
direct_kinematics direct_kinematics_batch fit_characteristic_length fk_report forward_kinematics
gamma_angles global_index inverse_condition inverse_condition_diag inverse_condition_svd
inverse_conditions inverse_kinematics is_parallel_singular is_serial_singular isotropic_pose
isotropy_search jacobians leg_axes_meeting_point mode_of_signs mode_signs orientation_margin
parallel_singularity_curves path_report path_study position_grid reachable_theta_arcs read_path_csv
solve_assembly symmetry_between table1 workspace_boundary workspace_margin
ModeSymmetry find_symmetries induced_mode_map mode_classes
CharacteristicLength find_characteristic_length isotropy_residual kappa_K_bar AspectRegions aspect_regions
""".split())


def _modules():
    out = {}
    for p in sorted(PKG.rglob("*.py")):
        parts = p.relative_to(ROOT).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = p
    return out


def _imports(name: str, path: Path) -> set:
    """Every prr3 module ``name`` imports, at the top or inside a function."""
    pkg = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    mods = _modules()
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg.split(".")[: len(pkg.split(".")) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if not target.startswith("prr3"):
                continue
            for a in node.names:
                sub = f"{target}.{a.name}"
                found.add(sub if sub in mods else target)
        elif isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("prr3")}
    found.discard(name)
    return found


def _layer(name: str):
    parts = name.split(".")
    if len(parts) == 1:
        return None  # the package itself: re-exports every layer
    return parts[1]


def test_every_public_name_is_kept_and_resolves():
    assert sorted(prr3.__all__) == PUBLIC_NAMES
    for name in prr3.__all__:
        assert getattr(prr3, name) is not None, name


def _forget(monkeypatch, old):
    """As if ``prr3.<old>`` had never been reached in this process (it warns once)."""
    monkeypatch.delitem(sys.modules, "prr3." + old, raising=False)
    if old not in prr3.__all__:
        monkeypatch.delitem(vars(prr3), old, raising=False)


@pytest.mark.parametrize("old", sorted(_moved.MOVED))
def test_an_old_module_path_reaches_the_moved_module_and_warns(old, monkeypatch):
    new = importlib.import_module("prr3." + _moved.MOVED[old])
    message = rf"prr3\.{old} moved to prr3\.{re.escape(_moved.MOVED[old])}"
    _forget(monkeypatch, old)
    with pytest.warns(DeprecationWarning, match=message):
        mod = importlib.import_module("prr3." + old)
    assert mod is new
    if old in prr3.__all__:
        return  # prr3.<old> is a public function: see the next test
    _forget(monkeypatch, old)
    with pytest.warns(DeprecationWarning, match=message):
        assert getattr(prr3, old) is new


@pytest.mark.parametrize("name", sorted(set(_moved.MOVED) & set(prr3.__all__)))
def test_an_old_module_path_does_not_replace_the_public_function_of_its_name(name, monkeypatch):
    function = getattr(prr3, name)
    assert callable(function) and not isinstance(function, type(prr3))
    monkeypatch.delitem(sys.modules, "prr3." + name, raising=False)
    with pytest.warns(DeprecationWarning):
        module = importlib.import_module("prr3." + name)
    assert module is importlib.import_module("prr3." + _moved.MOVED[name])
    assert getattr(prr3, name) is function


def test_old_from_imports_work(monkeypatch):
    _forget(monkeypatch, "design")
    _forget(monkeypatch, "loci")
    with pytest.warns(DeprecationWarning, match="prr3.design moved to prr3.arch.design"):
        from prr3.design import Design
    with pytest.warns(DeprecationWarning, match="prr3.loci moved to prr3.analysis.loci"):
        from prr3.loci import compute_loci
    assert Design is prr3.Design and compute_loci is prr3.compute_loci


def test_no_old_module_path_is_used_in_the_repository():
    names = "|".join(sorted(_moved.MOVED, key=len, reverse=True))
    rx = re.compile(rf"\b(?:from prr3\.({names}) import|import prr3\.({names})\b(?!\.))")
    hits = []
    for p in [*ROOT.glob("prr3/**/*.py"), *ROOT.glob("tests/*.py"), *ROOT.glob("benchmarks/*.py"),
              *ROOT.glob("notebooks/*.ipynb")]:
        if p.name in ("_moved.py", "test_layout.py"):
            continue
        for i, line in enumerate(p.read_text().splitlines(), 1):
            if rx.search(line):
                hits.append(f"{p.relative_to(ROOT)}:{i}: {line.strip()}")
    assert not hits, "\n".join(hits)


def test_the_layers_import_one_way():
    wrong = []
    for name, path in _modules().items():
        here = _layer(name)
        if here is None or here == "__main__":
            continue
        for target in _imports(name, path):
            there = _layer(target)
            if there is None:
                wrong.append(f"{name} imports the package prr3 itself")
            elif here in ROOT_UTILITIES:
                wrong.append(f"{name} (a root utility) imports {target}")
            elif there in ROOT_UTILITIES or there == here:
                continue
            elif RANK.get(there, 99) > RANK.get(here, 0) or (RANK[there] == RANK[here]):
                wrong.append(f"{name} ({here}) imports {target} ({there})")
    assert not wrong, "\n".join(wrong)


def test_no_import_cycle():
    mods = _modules()
    graph = {n: _imports(n, p) & set(mods) for n, p in mods.items()}
    state: dict = {}
    cycles = []

    def visit(n, stack):
        state[n] = 1
        for m in sorted(graph[n]):
            if state.get(m) == 1:
                cycles.append(" -> ".join(stack[stack.index(m):] + [m]))
            elif m not in state:
                visit(m, stack + [m])
        state[n] = 2

    for n in sorted(graph):
        if n not in state:
            visit(n, [n])
    assert not cycles, "\n".join(cycles)


def test_no_module_over_400_lines():
    long = {str(p.relative_to(ROOT)): n for p in PKG.rglob("*.py")
            if (n := len(p.read_text().splitlines())) > 400}
    assert not long, long


@pytest.mark.parametrize("layer", LAYERS)
def test_every_layer_says_what_it_is_and_what_it_may_import(layer):
    doc = importlib.import_module(f"prr3.{layer}").__doc__ or ""
    assert len(doc.strip().splitlines()) >= 3, doc
    assert "import" in doc, f"prr3.{layer}'s docstring does not say what it may import"


def test_readme_module_table_matches_the_tree():
    readme = (ROOT / "README.md").read_text()
    assert "arch → engine → motion → analysis → atlas → plotting → article, explore → cli" in readme
    section = readme.split("| module | what it is |", 1)[1].split("\n\n", 1)[0]
    listed = set()
    for cell in re.findall(r"^\| ([^|]+) \|", section, re.M):
        for path in re.findall(r"`([\w/]+\.py)`", cell):
            listed.add(path)
    # every module, the package's __init__.py (the public API) included; a subpackage's
    # __init__.py is its docstring and re-exports
    tree = {p.relative_to(PKG).as_posix() for p in PKG.rglob("*.py")}
    tree = {t for t in tree if not t.endswith("/__init__.py") and t != "__main__.py"}
    assert tree - listed == set(), f"modules missing from the README's table: {sorted(tree - listed)}"
    assert listed - tree == set(), f"the README's table lists modules that do not exist: {sorted(listed - tree)}"
