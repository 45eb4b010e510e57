"""Input validation: the one home of every check and of its limits.

The array API, the command line and the notebook parameters (``python -m prr3
reproduce -p NAME VALUE``) all call these functions, so that one input is
accepted or refused the same way everywhere, with one line naming the
parameter and the allowed range (a ``ValueError``).

The limits are those within which every quantity prr3 computes stays well inside
double precision: det A scales as length^4 and the Gram matrices of the
cofactors as length^8, so lengths from 1 um to 1 km keep every intermediate
between 1e-48 and 1e48, far from under- or overflow.  Positions may lie up to
ten times the largest length from O.  Angles may be any finite number; they are
reduced exactly to (-pi, pi] (through sin and cos, whose argument reduction is
exact) before use, so that theta = 1e12 means what it says.
"""
from __future__ import annotations

import math
import operator
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["LENGTH_MIN", "LENGTH_MAX", "COORDINATE_MAX", "N_THETA_MIN", "N_THETA_MAX", "GRID_NODES_MAX",
           "length", "finite", "coordinate", "angle", "integer", "choice",
           "output_file", "output_dir", "GridCost", "grid_cost", "memory_budget", "check_grid_cost"]

#: Smallest and largest accepted design length, mm (1 um .. 1 km).
LENGTH_MIN = 1e-3
LENGTH_MAX = 1e6
#: Largest accepted |x|, |y| of a position, mm.
COORDINATE_MAX = 1e7
#: Accepted numbers of theta samples on [-pi, pi).
N_THETA_MIN = 8
N_THETA_MAX = 100_000
#: Largest number of grid nodes per side of a map of positions.
GRID_NODES_MAX = 20001


def _as_float(name, value, what):
    try:
        return float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be {what}, got {value!r}") from None


def length(name: str, value, lo: float = LENGTH_MIN, hi: float = LENGTH_MAX) -> float:
    """A design length in mm, ``lo <= value <= hi``; returned as a float.

    Raises
    ------
    ValueError
        Naming ``name`` and the range, for a non-number, NaN, infinity, or a
        value outside the range.
    """
    what = f"a positive finite length in mm, {lo:g} <= {name} <= {hi:g}"
    v = _as_float(name, value, what)
    if not (math.isfinite(v) and lo <= v <= hi):
        raise ValueError(f"{name} must be {what}, got {value!r}")
    return v


def finite(name: str, value) -> np.ndarray:
    """``value`` as a float array whose entries are all finite."""
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a finite number, got {value!r}") from None
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite (-inf < {name} < inf), got {value!r}")
    return a


def coordinate(name: str, value) -> np.ndarray:
    """A position coordinate in mm, ``|value| <= COORDINATE_MAX``, as a float array."""
    a = finite(name, value)
    if np.any(np.abs(a) > COORDINATE_MAX):
        raise ValueError(f"{name} must be a coordinate in mm, |{name}| <= {COORDINATE_MAX:g}, got {value!r}")
    return a


def angle(name: str, value) -> np.ndarray:
    """A finite angle in rad, reduced exactly to (-pi, pi] where it lies outside [-pi, pi].

    Angles already in [-pi, pi] are returned unchanged (bit for bit); others
    are mapped to ``atan2(sin value, cos value)``, which is exact to one ulp of
    the result because libm reduces the argument of sin and cos exactly.
    """
    a = finite(name, value)
    out = np.where(np.abs(a) <= math.pi, a, np.arctan2(np.sin(a), np.cos(a)))
    return out if out.ndim else out[()]


def integer(name: str, value, lo: int, hi: int) -> int:
    """An integer ``lo <= value <= hi`` (integral floats such as 8.0 are accepted)."""
    what = f"an integer in {lo}..{hi}"
    if isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be {what}, got {value!r}")
    try:
        v = operator.index(value)
    except TypeError:
        try:
            f = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"{name} must be {what}, got {value!r}") from None
        if not (math.isfinite(f) and f == int(f)):
            raise ValueError(f"{name} must be {what}, got {value!r}")
        v = int(f)
    if not lo <= v <= hi:
        raise ValueError(f"{name} must be {what}, got {value!r}")
    return int(v)


def choice(name: str, value, options) -> str:
    """One of ``options`` (strings)."""
    if value not in options:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, options))}, got {value!r}")
    return value


# --- output paths ---------------------------------------------------------------------------
# Checked before any computation, so that a run never ends, minutes later, with "cannot write".

def _probe_writable(name: str, folder: Path) -> None:
    """Create and remove a file in ``folder``: the only test that also holds for root and read-only mounts."""
    try:
        fd, probe = tempfile.mkstemp(prefix=".prr3-probe-", dir=folder)
    except OSError as e:
        raise ValueError(f"{name}: cannot write into {str(folder)!r}: {e.strerror or e}") from None
    os.close(fd)
    os.unlink(probe)


def _nonempty(name: str, path) -> Path:
    if path is None or not str(path).strip():
        raise ValueError(f"{name} must be a path, got {'' if path is None else str(path)!r}")
    return Path(os.path.expanduser(str(path)))


def output_file(name: str, path, suffix: str | None = None) -> Path:
    """A file that can be (re)written: returned as an absolute Path.

    The folder must exist and be writable, the path must not be a folder and,
    if ``suffix`` is given (e.g. ``".npz"``), must end with it (nothing is
    appended behind the user's back).

    Raises
    ------
    ValueError
        Naming ``name`` and the reason.
    """
    p = _nonempty(name, path)
    if str(path).endswith(os.sep) or p.is_dir():
        raise ValueError(f"{name} must be a file name, {str(path)!r} is a folder")
    if suffix is not None and p.suffix != suffix:
        raise ValueError(f"{name} must be a file name ending in {suffix}, got {str(path)!r}")
    folder = p.absolute().parent
    if not folder.exists():
        raise ValueError(f"{name}: folder {str(folder)!r} does not exist")
    if not folder.is_dir():
        raise ValueError(f"{name}: {str(folder)!r} is not a folder")
    _probe_writable(name, folder)
    return p.absolute()


def output_dir(name: str, path) -> Path:
    """A folder that exists and is writable, or can be created: returned as an absolute Path.

    Nothing is created here; a missing folder must have a writable existing
    ancestor (the run creates it).

    Raises
    ------
    ValueError
        If the path is empty, is a file, or lies under a file or a place that cannot be written.
    """
    p = _nonempty(name, path).absolute()
    if p.exists() and not p.is_dir():
        raise ValueError(f"{name} must be a folder, {str(path)!r} is a file")
    q = p
    while not q.exists():
        q = q.parent
    if not q.is_dir():
        raise ValueError(f"{name}: {str(q)!r} is a file, so {str(path)!r} cannot be a folder")
    _probe_writable(name, q)
    return p


# --- sizes ------------------------------------------------------------------------------------
# Grids of positions x theta samples x working modes; the numbers below were measured on the
# development machine (2 cores; see README, "Input ranges and interruption") and are meant as
# estimates within a factor of about two, not as promises.

#: poses (position x theta sample x mode) per second of the exact and the sampling optimiser, 2 cores
RATE = {"exact": 3.0e7, "grid": 8.0e7}
#: peak bytes per position and working mode of a loci computation (results, their concatenation,
#: the mesh and the .npz writer's copies; measured 100-110), per position whatever the modes,
#: and of the process itself (Python, numpy, numba, the compiled kernels)
BYTES_PER_POSITION_MODE = 120
BYTES_PER_POSITION = 24
BYTES_BASE = 300 * 2**20
#: the most memory a run may plan to use, bytes (or 70 % of what the system has available, if less)
MEMORY_MAX = 8 * 2**30


@dataclass(frozen=True)
class GridCost:
    """Estimated cost of a best-over-theta computation on a grid.

    Attributes: positions (count), poses (positions x theta samples x modes),
    bytes (peak memory), seconds (on 2 cores, within a factor of about two).
    """

    positions: int
    poses: int
    bytes: int
    seconds: float

    def __add__(self, other: "GridCost") -> "GridCost":  # two computations run one after the other
        return GridCost(self.positions + other.positions, self.poses + other.poses,
                        max(self.bytes, other.bytes), self.seconds + other.seconds)

    def describe(self, what: str = "positions") -> str:
        """E.g. '4.0e+08 positions, about 41 GB of memory and 2.5 h'."""
        return f"{self.positions:.3g} {what}, about {_size(self.bytes)} of memory and {duration(self.seconds)}"


def _size(b: float) -> str:
    for unit, k in (("GB", 2**30), ("MB", 2**20)):
        if b >= k:
            return f"{b / k:.3g} {unit}"
    return f"{b / 2**10:.3g} kB"


def duration(s: float) -> str:
    """Seconds as a person reads them: '45 s', '12 min', '2.5 h', '71 days'."""
    if s >= 2 * 86400:
        return f"{s / 86400:.3g} days"
    if s >= 3600:
        return f"{s / 3600:.2g} h"
    if s >= 60:
        return f"{s / 60:.2g} min"
    return f"{s:.2g} s"


def grid_cost(positions: int, n_theta: int, n_modes: int, method: str = "exact") -> GridCost:
    """Estimated memory and time of the best over ``n_theta`` theta samples at ``positions`` positions."""
    positions, n_theta, n_modes = int(positions), int(n_theta), int(n_modes)
    poses = positions * n_theta * n_modes
    nbytes = BYTES_BASE + positions * (BYTES_PER_POSITION + BYTES_PER_POSITION_MODE * n_modes)
    return GridCost(positions, poses, nbytes, poses / RATE.get(method, RATE["exact"]))


def memory_budget() -> int:
    """Bytes a run may plan to use: MEMORY_MAX, or 70 % of the available memory if that is less."""
    avail = None
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    avail = int(line.split()[1]) * 1024
                    break
    except (OSError, ValueError, IndexError):
        pass
    return MEMORY_MAX if avail is None else min(MEMORY_MAX, int(0.7 * avail))


#: the path command: at most this many poses; samples x modes a second (2 cores; 3.2e5 measured
#: on a 10^5-sample circle, 8 modes); peak bytes of one piece of the study (10^4 samples at
#: about 12 kB each) beside the poses themselves (24 bytes each); the largest file read
PATH_ROWS_MAX = 10_000_000
PATH_RATE = 3.0e5
PATH_PIECE_BYTES = 10_000 * 12 * 2**10
PATH_FILE_MAX = 2 * 2**30


def path_file(name: str, path) -> Path:
    """A path file that exists and is not larger than :data:`PATH_FILE_MAX` (ValueError otherwise)."""
    p = _nonempty(name, path)
    try:
        size = p.stat().st_size
    except OSError as e:
        raise ValueError(f"{name}: cannot read {str(path)!r} ({e.strerror or e})") from None
    if size > PATH_FILE_MAX:
        raise ValueError(f"{name}: {str(path)!r} is {_size(size)}; at most {_size(PATH_FILE_MAX)} "
                         f"(at most {PATH_ROWS_MAX:.0e} poses) are read")
    return p


def path_cost(rows: int, n_modes: int) -> GridCost:
    """Estimated memory and time of the path study of ``rows`` poses in ``n_modes`` working modes."""
    rows, n_modes = int(rows), int(n_modes)
    return GridCost(rows, rows * n_modes, BYTES_BASE + 24 * rows + PATH_PIECE_BYTES, rows * n_modes / PATH_RATE)


def check_path_cost(name: str, rows: int, n_modes: int) -> GridCost:
    """Refuse a path of more than :data:`PATH_ROWS_MAX` poses (ValueError, one line with the estimate)."""
    cost = path_cost(rows, n_modes)
    if rows > PATH_ROWS_MAX:
        raise ValueError(f"{name}: a path of {rows} poses in {n_modes} mode(s) would need "
                         f"{cost.describe('poses')}; at most {PATH_ROWS_MAX:.0e} poses")
    return check_grid_cost(f"{name}: a path of {rows} poses", cost)


#: the pose command's batch (``pose --csv``): at most this many rows; rows with theta given are
#: evaluated at about PATH_RATE a second, rows without it cost a best over theta (RATE)
POSE_ROWS_MAX = 10_000_000


def pose_batch_cost(n_fixed: int, n_best: int, n_theta: int, method: str = "exact") -> GridCost:
    """Estimated memory and time of ``pose --csv``: ``n_fixed`` rows with theta, ``n_best`` without."""
    n_fixed, n_best = int(n_fixed), int(n_best)
    best = grid_cost(n_best, n_theta, 1, method)
    return GridCost(n_fixed + n_best, n_fixed + best.poses, BYTES_BASE + 32 * (n_fixed + n_best) + PATH_PIECE_BYTES,
                    n_fixed / PATH_RATE + best.seconds)


def check_pose_batch_cost(name: str, n_fixed: int, n_best: int, n_theta: int, method: str = "exact") -> GridCost:
    """Refuse a batch of poses above :data:`POSE_ROWS_MAX` rows, :data:`ATLAS_SECONDS_MAX` or the memory
    budget (ValueError, one line with the estimate)."""
    cost = pose_batch_cost(n_fixed, n_best, n_theta, method)
    if cost.positions > POSE_ROWS_MAX or cost.seconds > ATLAS_SECONDS_MAX:
        raise ValueError(f"{name}: {cost.positions} poses ({n_best} of them best over {n_theta} theta samples) "
                         f"would need {cost.describe('poses')}; at most {POSE_ROWS_MAX:.0e} poses and "
                         f"{duration(ATLAS_SECONDS_MAX)}")
    return check_grid_cost(f"{name}: {cost.positions} poses", cost)


#: the longest atlas accepted: an upper bound of its computing time on 2 cores, seconds (a week)
ATLAS_SECONDS_MAX = 7 * 86400


def check_atlas_cost(n_designs: int, positions: int, n_theta: int, n_modes: int) -> GridCost:
    """Refuse an atlas whose estimated time exceeds :data:`ATLAS_SECONDS_MAX` (ValueError, one line).

    ``positions``: the grid of the sweep's largest design; every design is costed as it, at
    the rate of a whole grid (most of a grid is often out of the workspace), so this is an
    upper bound: the full 41 x 41 atlas of the README is costed at 43 min and took 5.
    """
    one = grid_cost(positions, n_theta, n_modes, "exact")
    cost = GridCost(int(n_designs), one.poses * int(n_designs), one.bytes, one.seconds * int(n_designs))
    if cost.seconds > ATLAS_SECONDS_MAX:
        raise ValueError(f"vary: {int(n_designs)} designs of up to {positions:.3g} positions each would take up to "
                         f"about {duration(cost.seconds)} on 2 cores; the limit is {duration(ATLAS_SECONDS_MAX)} "
                         "(fewer designs, a larger --step or a smaller --n-theta)")
    return cost


#: worker processes of a local Dask cluster per core, at most: more only share the cores and the memory
WORKERS_PER_CORE_MAX = 4
#: planned memory of one local worker process: 190 MiB measured with prr3 and its kernels loaded
#: (2 cores, numba 0.68), plus a chunk's grids
WORKER_BYTES = 250 * 2**20


def local_workers(name: str, workers: int, cores: int) -> int:
    """Refuse more local worker processes than the machine holds (ValueError, one line with the estimate).

    At most :data:`WORKERS_PER_CORE_MAX` per core, and no more than fit in the memory
    budget (:func:`memory_budget`) at :data:`WORKER_BYTES` each.
    """
    cores = max(1, int(cores))
    budget = memory_budget()
    allowed = max(1, min(WORKERS_PER_CORE_MAX * cores, int(budget // WORKER_BYTES)))
    if int(workers) > allowed:
        raise ValueError(f"{name} {int(workers)}: at most {allowed} worker processes on this machine ({cores} cores, "
                         f"at most {WORKERS_PER_CORE_MAX} per core; each needs about {_size(WORKER_BYTES)}, "
                         f"{int(workers)} would need {_size(int(workers) * WORKER_BYTES)} of {_size(budget)})")
    return int(workers)


def check_grid_cost(what: str, cost: GridCost, hint: str = "") -> GridCost:
    """Refuse (ValueError, one line with the estimate) a computation that would not fit in memory."""
    budget = memory_budget()
    if cost.bytes > budget:
        raise ValueError(f"{what} would need {cost.describe()}; the limit is {_size(budget)} of memory"
                         + (f"; {hint}" if hint else ""))
    return cost
