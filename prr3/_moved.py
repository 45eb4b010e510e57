"""The module paths of prr3 before its layout in layers, kept working for users' code.

``import prr3.loci`` and ``from prr3.loci import compute_loci`` reach
:mod:`prr3.analysis.loci` (the same module object, so a monkeypatch on either name holds
for both) and warn once with a :class:`DeprecationWarning` naming the new path; so does
the attribute ``prr3.loci``.  Nothing in the repository imports an old path.
"""
from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import warnings

__all__ = ["MOVED", "install", "resolve"]

#: old module (under ``prr3.``) -> its module now (under ``prr3.``)
MOVED = {
    "aspects": "analysis.aspects",
    "boundary": "analysis.boundary",
    "clearance": "analysis.clearance",
    "edge_peak": "analysis.edge_peak",
    "index": "analysis.index",
    "isotropy": "analysis.isotropy",
    "loci": "analysis.loci",
    "orientation": "analysis.orientation",
    "protocols": "analysis.protocols",
    "quadrature": "analysis.quadrature",
    "scale": "analysis.scale",
    "shape": "analysis.shape",
    "singularities": "analysis.singularities",
    "symmetry": "analysis.symmetry",
    "table1": "analysis.table1",
    "design": "arch.design",
    "bibliography": "article.bibliography",
    "htmltable": "article.htmltable",
    "mathml": "article.mathml",
    "pdf": "article.pdf",
    "provenance": "article.provenance",
    "readme": "article.readme",
    "site": "article.site",
    "xref": "article.xref",
    "chunkcache": "atlas.chunkcache",
    "cluster": "atlas.cluster",
    "pareto": "atlas.pareto",
    "arcs": "engine.arcs",
    "conditioning": "engine.conditioning",
    "optimiser": "engine.optimiser",
    "posekernel": "engine.posekernel",
    "template": "engine.template",
    "app": "explore.app",
    "explorer": "explore.explorer",
    "widgets": "explore.widgets",
    "assembly": "motion.assembly",
    "closure": "motion.closure",
    "direct": "motion.direct",
    "forward": "motion.forward",
    "jacobians": "motion.jacobians",
    "kinematics": "motion.kinematics",
    "paths": "motion.paths",
    "atlasplot": "plotting.atlasplot",
    "fidelityplot": "plotting.fidelityplot",
    "labels": "plotting.labels",
    "lociplot": "plotting.lociplot",
    "poseplot": "plotting.poseplot",
    "sketch": "plotting.sketch",
}


def _warn(old: str, new: str, stacklevel: int) -> None:
    warnings.warn(f"prr3.{old} moved to prr3.{new}; import it from there (the old path will go)",
                  DeprecationWarning, stacklevel=stacklevel)


def resolve(old: str, stacklevel: int = 4):
    """The module now behind ``prr3.<old>``, imported (with the deprecation warning)."""
    new = MOVED[old]
    _warn(old, new, stacklevel)
    return importlib.import_module("prr3." + new)


class _Alias(importlib.abc.Loader):
    def __init__(self, old: str):
        self.old = old

    def create_module(self, spec):
        return None

    def exec_module(self, module):
        # importlib returns what sys.modules holds under the name after exec_module: the moved
        # module itself, not a copy
        sys.modules[module.__name__] = resolve(self.old, stacklevel=4)


class _Finder(importlib.abc.MetaPathFinder):
    def find_spec(self, fullname, path=None, target=None):
        head, _, old = fullname.partition(".")
        if head != "prr3" or old not in MOVED:
            return None
        return importlib.util.spec_from_loader(fullname, _Alias(old))


def install() -> None:
    """Put the finder of the old paths on ``sys.meta_path`` (once)."""
    if not any(isinstance(f, _Finder) for f in sys.meta_path):
        sys.meta_path.insert(0, _Finder())
