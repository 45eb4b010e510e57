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
"""
from .arch import RPRDesign, RRRDesign, architecture_of, names as architectures
from .arch import get as architecture
from .engine.conditioning import inverse_condition, inverse_condition_diag, inverse_condition_svd
from .arch.design import PAPER_DESIGN, PHI, Design, PlanarDesign
from .motion.forward import ForwardKinematics, forward_kinematics
from .analysis.isotropy import (
    ISOTROPIC_THETA, CharacteristicLengthFit, IsotropySearch, characteristic_length,
    fit_characteristic_length, gamma_angles, isotropic_pose, isotropy_search,
)
from .motion.jacobians import InverseConditions, Jacobians, inverse_conditions, jacobians
from .motion.kinematics import MODES, InverseKinematics, check_mode, inverse_kinematics, mode_signs
from .analysis.index import DesignIndex, ModeIndex, design_index
from .analysis.loci import Loci, PositionGrid, compute_loci, global_index, position_grid
from .analysis.orientation import MATRICES, OrientationOptimum, best_over_theta, reachable_theta_arcs
from .analysis.symmetry import SYMMETRIES, Symmetry, apply_symmetry, mode_of_signs, symmetry_between
from .analysis.table1 import PAPER_TABLE1, Table1, table1
from .analysis.singularities import (
    Curves, constant_orientation_boundary, is_parallel_singular, is_serial_singular,
    leg_axes_meeting_point, orientation_margin, parallel_singularity_curves, workspace_boundary,
    workspace_margin,
)

from ._version import __version__  # noqa: E402

__all__ = [
    "Design", "RPRDesign", "RRRDesign", "PlanarDesign", "PAPER_DESIGN", "PHI",
    "architecture", "architectures", "architecture_of",
    "MODES", "mode_signs", "check_mode", "InverseKinematics", "inverse_kinematics",
    "ForwardKinematics", "forward_kinematics",
    "Jacobians", "jacobians", "InverseConditions", "inverse_conditions",
    "inverse_condition", "inverse_condition_diag", "inverse_condition_svd",
    "is_serial_singular", "is_parallel_singular", "leg_axes_meeting_point", "orientation_margin",
    "workspace_margin", "Curves", "workspace_boundary", "constant_orientation_boundary",
    "parallel_singularity_curves",
    "ISOTROPIC_THETA", "characteristic_length", "isotropic_pose", "gamma_angles",
    "CharacteristicLengthFit", "fit_characteristic_length", "IsotropySearch", "isotropy_search",
    "MATRICES", "OrientationOptimum", "best_over_theta", "reachable_theta_arcs",
    "DesignIndex", "ModeIndex", "design_index",
    "PositionGrid", "position_grid", "Loci", "compute_loci", "global_index",
    "Symmetry", "SYMMETRIES", "apply_symmetry", "mode_of_signs", "symmetry_between",
    "PAPER_TABLE1", "Table1", "table1",
]

# assembly modes (every direct-kinematics solution) and trajectories across working modes (issue 10)
from .motion.assembly import (  # noqa: E402
    AssemblyBatch, AssemblyModes, assembly_modes, assembly_modes_batch, solve_assembly,
)
from .motion.direct import DirectKinematics, direct_kinematics, direct_kinematics_batch, fk_report  # noqa: E402
from .motion.paths import PathStudy, path_report, path_study, read_path_csv  # noqa: E402

__all__ += [
    "AssemblyModes", "AssemblyBatch", "assembly_modes", "solve_assembly", "assembly_modes_batch",
    "DirectKinematics", "direct_kinematics", "direct_kinematics_batch", "fk_report",
    "PathStudy", "path_study", "path_report", "read_path_csv",
]

# the module paths before the layout in layers (prr3.loci, prr3.design, ...) keep working
import sys as _sys  # noqa: E402
import types as _types  # noqa: E402

from . import _moved  # noqa: E402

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
    if name in _moved.MOVED:
        return _moved.resolve(name)
    raise AttributeError(f"module 'prr3' has no attribute {name!r}")
