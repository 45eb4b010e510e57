"""prr3: kinematics and conditioning of planar three-DOF parallel manipulators (3-PRR, 3-RPR, 3-RRR).

Reproduces and checks *The Isoconditioning Loci of Planar Three-DOF Parallel
Manipulators* (Chablat, Caro, Wenger, Angeles).

Conventions (the paper leaves them unstated; they are contracts):

* lengths in mm, angles in rad; O is the origin;
* ``A_i = R (cos phi_i, sin phi_i)``, ``phi = (210, 330, 90)`` deg: A1 lower left,
  A2 lower right, A3 top;
* ``alpha_i`` is the unit vector from A_i to A_{i+1} (mod 3): the sliders run
  along the sides of the base triangle, ``B_i = A_i + rho_i alpha_i``, rho_i unbounded;
* ``C_i = P + r (cos(theta + phi_i), sin(theta + phi_i))``: at theta = 0 the
  platform is the base triangle scaled by r/R; the isotropic pose is P = O,
  theta = pi/3;
* ``m_i = (c_i - b_i)^T alpha_i`` (eq. 8c); a working mode is the sign vector of
  (m_1, m_2, m_3), numbered 1..8 as (+,+,+), (-,+,+), (+,-,+), (+,+,-),
  (-,-,-), (+,-,-), (-,+,-), (-,-,+): mode k+4 is the sign reverse of mode k;
* A as eq. (4a), B = diag(m_i) (4b), A_bar = A with column 3 divided by L (7),
  K_bar = B^-1 A_bar, L = sqrt(2) r by default;
* conditioning is reported as 1/kappa = sigma_min / sigma_max in [0, 1].

Every public name (``prr3.__all__``) is imported from its layer when it is first used, so
that ``import prr3`` itself loads nothing but this file (numba, scipy and the kernels come
with the first name that needs them).
"""
import importlib as _importlib
import sys as _sys
import types as _types

from . import _moved
from ._version import __version__

#: where each public name lives: module (under ``prr3.``) -> its names; ``a=b`` is the
#: module's ``b`` offered as ``a``
_API = {
    "arch.design": ("Design", "PlanarDesign", "PAPER_DESIGN", "PHI",),
    "arch": (
        "RPRDesign", "RRRDesign", "architecture=get", "architectures=names", "architecture_of", "design_from",
    ),
    "motion.kinematics": (
        "MODES", "mode_signs", "check_mode", "InverseKinematics", "inverse_kinematics",
    ),
    "motion.forward": ("ForwardKinematics", "forward_kinematics",),
    "motion.jacobians": ("Jacobians", "jacobians", "InverseConditions", "inverse_conditions",),
    "engine.conditioning": (
        "inverse_condition", "inverse_condition_diag", "inverse_condition_svd",
    ),
    "analysis.singularities": (
        "is_serial_singular", "is_parallel_singular", "leg_axes_meeting_point",
        "orientation_margin", "workspace_margin", "Curves", "workspace_boundary",
        "constant_orientation_boundary", "parallel_singularity_curves",
    ),
    "analysis.isotropy": (
        "ISOTROPIC_THETA", "characteristic_length", "isotropic_pose", "gamma_angles",
        "CharacteristicLengthFit", "fit_characteristic_length", "IsotropySearch",
        "isotropy_search",
    ),
    "analysis.orientation": (
        "MATRICES", "OrientationOptimum", "best_over_theta", "reachable_theta_arcs",
    ),
    "analysis.index": ("DesignIndex", "ModeIndex", "design_index",),
    "analysis.loci": ("PositionGrid", "position_grid", "Loci", "compute_loci", "global_index",),
    "analysis.symmetry": (
        "Symmetry", "SYMMETRIES", "apply_symmetry", "mode_of_signs", "symmetry_between",
        "ModeSymmetry", "find_symmetries", "induced_mode_map", "mode_classes",
    ),
    "analysis.characteristic": (
        "CharacteristicLength", "find_characteristic_length", "isotropy_residual", "kappa_K_bar",
        "design_length", "with_design_length",
    ),
    "analysis.regions": ("AspectRegions", "aspect_regions",),
    "analysis.table1": ("PAPER_TABLE1", "Table1", "table1",),
    "motion.assembly": (
        "AssemblyModes", "AssemblyBatch", "assembly_modes", "solve_assembly",
        "assembly_modes_batch",
    ),
    "motion.direct": (
        "DirectKinematics", "direct_kinematics", "direct_kinematics_batch", "fk_report",
    ),
    "motion.paths": ("PathStudy", "path_study", "path_report", "read_path_csv",),
}
_WHERE = {}
for _module, _names in _API.items():
    for _entry in _names:
        _name, _, _attr = _entry.partition("=")
        _WHERE[_name] = (_module, _attr or _name)
del _module, _names, _entry, _name, _attr

__all__ = list(_WHERE)

#: the layers, reachable as attributes (``prr3.analysis``) as they were when they were imported eagerly
_LAYERS = frozenset({"arch", "engine", "motion", "analysis", "atlas", "plotting", "article", "explore",
                     "cli"})

# the module paths before the layout in layers (prr3.loci, prr3.design, ...) keep working
_moved.install()

#: public functions named like an old module path (``prr3.jacobians``, ``prr3.table1``)
_SHADOWED = frozenset(_moved.MOVED) & frozenset(__all__)


class _Package(_types.ModuleType):
    """The type of the ``prr3`` module: importing an old module path must not replace a function.

    The import system sets ``prr3.<name>`` to every submodule it loads, the aliases of
    :mod:`prr3._moved` included: importing the old path of the module ``jacobians`` would
    otherwise turn the public function ``prr3.jacobians`` into a module.
    """

    def __setattr__(self, name, value):
        if name in _SHADOWED and isinstance(value, _types.ModuleType):
            return
        super().__setattr__(name, value)


_sys.modules[__name__].__class__ = _Package


def __getattr__(name):
    where = _WHERE.get(name)
    if where is not None:
        value = getattr(_importlib.import_module("prr3." + where[0]), where[1])
        globals()[name] = value  # found once; later lookups do not come here
        return value
    if name in _LAYERS:
        return _importlib.import_module("prr3." + name)
    if name in _moved.MOVED:
        return _moved.resolve(name)
    raise AttributeError(f"module 'prr3' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__) | _LAYERS)
