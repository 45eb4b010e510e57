"""The sampling protocols' global index against a reference index, any design (notebook 06).

For the paper's design, :func:`prr3.plotting.protocol_scan_figure` asks which sampling
protocol reproduces the paper's printed Table 1.  For another design there is no printed
table: :func:`protocol_gap_figure` draws the analogue, how far each protocol's index
(theta step and phase, grid step and offset, :func:`prr3.analysis.protocols.scan_protocols`)
lies from a reference, normally the exact index of the design.

Imports nothing of prr3 (it draws the results a scan holds); matplotlib inside the function.
"""
from __future__ import annotations

import numpy as np

__all__ = ["protocol_gap_figure"]

_NAMES = {"A_bar": r"$\bar{\mathbf{A}}$", "B": r"$\mathbf{B}$", "K_bar": r"$\bar{\mathbf{K}}$"}
_COLORS = {"A_bar": "C0", "B": "C2", "K_bar": "C1"}


def _color_range(values) -> tuple:
    """(vmin, vmax): the range of ``values`` (>= 0) widened to multiples of a round unit (1, 2 or 5
    times a power of ten, a tenth of the range or less), vmax > vmin."""
    lo, hi = float(np.nanmin(values)), float(np.nanmax(values))
    span = max(hi - lo, 1e-4)
    e = np.floor(np.log10(span / 10))
    unit = min((f * 10 ** e for f in (1.0, 2.0, 5.0) if f * 10 ** e >= span / 10), default=10 ** (e + 1))
    vmin = max(0.0, np.floor(lo / unit) * unit)
    vmax = np.ceil(hi / unit) * unit
    return float(vmin), float(vmax if vmax > vmin else vmin + unit)


def protocol_gap_figure(scan, reference: dict, title: str | None = None):
    """Each protocol's global index minus ``reference``: left, the signed gap of every entry
    against the theta step (the band: every phase; the line: their mean) on the finest grid
    with nodes through O; right, one panel per grid (step, offset) with the largest |gap| over
    the entries of every theta step and phase.

    Parameters
    ----------
    scan : prr3.analysis.protocols.ProtocolScan   unrestricted protocols are drawn (not the aspect ones).
    reference : dict   ``{mode: {matrix: index}}`` (dimensionless), e.g. the exact index.
    title : str, optional   the figure's title.

    Returns
    -------
    (Figure, ndarray of Axes)   the gap panel first.
    """
    import matplotlib.pyplot as plt
    res = [r for r in scan.results if not r.protocol.aspect]
    if not res:
        raise ValueError("the scan holds no unrestricted protocol")
    grids = sorted({(r.protocol.grid_step, r.protocol.grid_offset) for r in res})
    entries = [(m, n) for m in sorted(reference) for n in ("A_bar", "B", "K_bar") if n in reference[m]]
    gaps = {id(r): {e: r.index[e[0]][e[1]] - reference[e[0]][e[1]] for e in entries} for r in res}
    worst = np.array([max(abs(v) for v in gaps[id(r)].values()) for r in res])
    vmin, vmax = _color_range(worst)
    fig = plt.figure(figsize=(4.4 + 2.3 * len(grids) + 1.0, 3.9), layout="constrained")
    gs = fig.add_gridspec(1, 1 + len(grids), width_ratios=[1.8] + [1.0] * len(grids))
    ax = fig.add_subplot(gs[0, 0])
    heat = []
    for k in range(len(grids)):
        heat.append(fig.add_subplot(gs[0, 1 + k], sharey=heat[0] if heat else None))
    axes = np.array([ax] + heat, dtype=object)
    on_o = [g for g in grids if g[1] == 0.0]
    h0 = min(on_o)[0] if on_o else grids[0][0]
    off0 = 0.0 if on_o else grids[0][1]
    sel = [r for r in res if (r.protocol.grid_step, r.protocol.grid_offset) == (h0, off0)]
    steps = sorted({r.protocol.theta_step for r in sel})
    styles = {m: ls for m, ls in zip(sorted(reference), ("-", "--", ":", "-."))}
    for e in entries:
        per = [np.array([gaps[id(r)][e] for r in sel if r.protocol.theta_step == s]) for s in steps]
        lo = np.array([p.min() for p in per])
        hi = np.array([p.max() for p in per])
        mean = np.array([p.mean() for p in per])
        c = _COLORS[e[1]]
        ax.fill_between(steps, lo, hi, color=c, alpha=0.15, lw=0)
        label = f"{_NAMES[e[1]]}, mode {e[0]}" if len(reference) > 1 else _NAMES[e[1]]
        ax.plot(steps, mean, styles[e[0]], color=c, marker="o", ms=3.5, lw=1.3, label=label)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xticks(steps)
    ax.set_xlabel(r"$\theta$ step (deg)")
    ax.set_ylabel("protocol index $-$ exact index")
    ax.set_title(f"grid {h0:g} mm through O: every phase (band) and their mean", fontsize=9)
    ax.legend(fontsize=7, ncol=2 if len(entries) > 3 else 1, loc="best")
    sc = None
    for axg, (h, off) in zip(axes[1:], grids):
        rr = [(r, w) for r, w in zip(res, worst) if (r.protocol.grid_step, r.protocol.grid_offset) == (h, off)]
        x = np.array([r.protocol.theta_step for r, _ in rr])
        y = np.array([r.protocol.theta_phase for r, _ in rr])
        g = np.array([w for _, w in rr])
        sc = axg.scatter(x, y, c=g, cmap="magma_r", vmin=vmin, vmax=vmax, s=14, marker="s")
        axg.set_title(f"grid {h:g} mm, offset {off:g} step", fontsize=9)
        axg.set_xlabel(r"$\theta$ step (deg)")
        axg.set_xticks(sorted(set(x)))
        axg.tick_params(axis="x", labelsize=7)
        if axg is heat[0]:
            axg.set_ylabel(r"$\theta$ phase (deg)")
        else:
            axg.tick_params(axis="y", labelleft=False)
    fig.colorbar(sc, ax=list(axes[1:]), shrink=0.9, label=f"largest |protocol $-$ exact| over the {len(entries)} entries")
    if title is not None:
        fig.suptitle(title, fontsize=9)
    return fig, axes
