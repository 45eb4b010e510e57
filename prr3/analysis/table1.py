"""Table 1 of the paper: the global index (mean best-over-theta 1/kappa) of modes 1 and 2.

The paper does not say how it sampled theta nor which region it averaged
over.  Two protocols are computed here, both averaging over every grid
position reachable with at least one orientation:

* ``paper_protocol``: theta sampled every 15 degrees (24 samples, from -pi),
  best sample kept, on a 10 mm grid: this reproduces every entry of the
  paper's table to within about 0.004;
* ``exact``: the exact best over the reachable orientations (arc ends
  included, see :mod:`prr3.analysis.orientation`) on a finer grid (2.5 mm by default).

For A_bar the two differ by about 0.03: its best orientation often lies at an
end of a reachable arc, a square-root shaped peak that a 15 degree sampling
misses.
"""
from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from pathlib import Path

from ..arch.design import PAPER_DESIGN, Design
from ..files import write_text_atomic
from .loci import compute_loci, position_grid
from .orientation import MATRICES

__all__ = ["PAPER_TABLE1", "TABLE1_MODES", "Table1", "table1", "table1_modes"]

#: Table 1 as printed in the paper (mean 1/kappa; the paper labels it kappa).
PAPER_TABLE1 = {
    1: {"A_bar": 0.354, "B": 0.709, "K_bar": 0.329},
    2: {"A_bar": 0.511, "B": 0.709, "K_bar": 0.460},
}

#: The working modes of the paper's Table 1 (section 3.5: every other mode is a symmetric image of one).
TABLE1_MODES = (1, 2)

#: theta samples of the paper protocol (every 15 degrees) and its grid step (mm).
PROTOCOL_N_THETA = 24
PROTOCOL_STEP = 10.0


@dataclass(frozen=True)
class Table1:
    """Rows (mode, matrix, paper, paper_protocol, exact) and the settings that produced them."""

    rows: tuple
    design: Design
    protocol_step: float
    protocol_n_theta: int
    exact_step: float
    exact_n_theta: int

    def as_json(self) -> dict:
        """``{"1": {"A_bar": {"paper": .., "paper_protocol": .., "exact": ..}, ...}, "2": {...}}``."""
        out: dict = {}
        for mode, name, paper, proto, exact in self.rows:
            out.setdefault(str(mode), {})[name] = {"paper": paper, "paper_protocol": proto, "exact": exact}
        return out

    def csv(self) -> str:
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(["mode", "matrix", "paper", "paper_protocol", "exact"])
        for mode, name, paper, proto, exact in self.rows:
            w.writerow([mode, name, "" if paper is None else f"{paper:.3f}", f"{proto:.4f}", f"{exact:.4f}"])
        return buf.getvalue()

    def markdown(self) -> str:
        lines = ["| mode | matrix | paper | paper protocol | exact |", "|---|---|---|---|---|"]
        for mode, name, paper, proto, exact in self.rows:
            p = "" if paper is None else f"{paper:.3f}"
            lines.append(f"| {mode} | {name} | {p} | {proto:.4f} | {exact:.4f} |")
        lines.append("")
        lines.append(f"paper protocol: theta every {360 / self.protocol_n_theta:g} deg, {self.protocol_step:g} mm grid; "
                     f"exact: exact optimum over theta ({self.exact_n_theta} coarse samples, refined), "
                     f"{self.exact_step:g} mm grid; both average over positions reachable with some theta.")
        if self.design != PAPER_DESIGN:  # the paper's file is as the paper's table; another names its design
            d = self.design
            lines.append(f"design: {d.architecture.name}, " + ", ".join(f"{n} = {getattr(d, n):g}" for n in
                                                                       type(d).parameter_names())
                         + f", L = {d.L:.6g} mm; no paper values (the paper's Table 1 is its 3-PRR design's).")
        return "\n".join(lines) + "\n"

    def write(self, out_dir, stem: str = "table1") -> list:
        """Write ``out_dir/<stem>.csv`` (:meth:`csv`) and ``out_dir/<stem>.md`` (:meth:`markdown`).

        Each file is written atomically (a temporary file in ``out_dir``, then
        ``os.replace``), so a reader never sees a half-written table.
        ``out_dir`` is created if missing.

        Returns
        -------
        list of pathlib.Path
            The two paths written, csv first.
        """
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        paths = []
        for ext, text in (("csv", self.csv()), ("md", self.markdown())):
            final = write_text_atomic(out / f"{stem}.{ext}", text)
            paths.append(final)
        return paths


def table1_modes(design) -> tuple:
    """The modes of Table 1 that ``design``'s architecture has: :data:`TABLE1_MODES` (1, 2) for the
    3-PRR and the 3-RRR, (1,) for the 3-RPR (one working mode)."""
    have = design.architecture.modes
    return tuple(m for m in TABLE1_MODES if m in have)


def table1(design: Design = PAPER_DESIGN, step: float = PROTOCOL_STEP, exact_step: float = 2.5,
           exact_n_theta: int = 360, progress: bool = False, exact_loci=None) -> Table1:
    """Compute Table 1 for ``design``, any architecture (paper values only for the paper's design).

    The rows are the modes of :func:`table1_modes` (modes 1 and 2, or mode 1 for the 3-RPR)
    times the matrices A_bar, B, K_bar; the paper column is None unless ``design`` is
    :data:`prr3.PAPER_DESIGN`.

    ``exact_loci``: an exact :class:`prr3.Loci` of those modes already computed on the
    ``exact_step`` grid (reused, not recomputed).
    """
    modes = table1_modes(design)
    proto = compute_loci(design, grid=position_grid(design, step=step), modes=modes,
                         n_theta=PROTOCOL_N_THETA, method="grid", progress=progress)
    if exact_loci is not None:
        if exact_loci.design != design or exact_loci.grid.step != float(exact_step) or \
                not set(modes) <= set(exact_loci.modes) or exact_loci.optimum.method != "exact":
            raise ValueError(f"exact_loci must be exact loci of modes {modes} of this design on the exact_step grid")
        exact = exact_loci
    else:
        exact = compute_loci(design, grid=position_grid(design, step=exact_step), modes=modes,
                             n_theta=exact_n_theta, method="exact", progress=progress)
    same = design == PAPER_DESIGN
    rows = []
    for mode in modes:
        for name in MATRICES:
            paper = PAPER_TABLE1[mode][name] if same else None
            rows.append((mode, name, paper, round(proto.mean(name, mode), 6), round(exact.mean(name, mode), 6)))
    return Table1(rows=tuple(rows), design=design, protocol_step=float(step), protocol_n_theta=PROTOCOL_N_THETA,
                  exact_step=float(exact_step), exact_n_theta=int(exact_n_theta))
