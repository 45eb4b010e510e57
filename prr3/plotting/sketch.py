"""Any architecture drawn at one pose: base, actuated and passive links, platform.

Drawn from the inverse kinematics alone (points A_i, B_i, C_i and P), so the same
function serves every architecture: the base triangle (for the 3-PRR its sides are
the sliders' lines), the first link A_i B_i (3-PRR: the slider's travel along its
rail; 3-RRR: the actuated proximal link; the 3-RPR has B_i = A_i), the second link
B_i C_i (3-RPR: the actuated prismatic leg), and the platform C_1 C_2 C_3 with P.
"""
from __future__ import annotations

import numpy as np

from ..motion.kinematics import inverse_kinematics
from .poseplot import draw_base, draw_manipulator, sign_label

__all__ = ["draw_architecture", "draw", "DRAWERS"]


def draw_architecture(ax, design, x: float, y: float, theta: float, mode: int, title: str | None = None,
                      color="C0", link_color="C3", labels: bool = True) -> bool:
    """Draw ``design`` (any architecture) at the pose (x mm, y mm, theta rad) in ``mode``.

    Returns
    -------
    bool
        Whether the pose is reachable (an unreachable pose is said to be so, not drawn).
    """
    arch = design.architecture
    ik = inverse_kinematics(design, float(x), float(y), float(theta), int(mode))
    draw_base(ax, design, labels=False)  # O is marked, not labelled: P is often next to it
    if labels:
        for i in range(3):
            ax.annotate(f"$A_{i + 1}$", design.A[i] * (1 + 14 / np.linalg.norm(design.A[i])),
                        ha="center", va="center", fontsize=9)
    ax.set_aspect("equal")
    ax.set_title(title if title is not None else f"{arch.name}, mode {mode} ({sign_label(mode)})", fontsize=10)
    if not bool(ik.reachable):
        ax.text(0.5, 0.5, f"pose not reachable:\n{arch.unreachable}", transform=ax.transAxes, ha="center",
                va="center", color="C3", fontsize=9, wrap=True, bbox=dict(boxstyle="round", fc="white", ec="C3"))
        return False
    A, B, C = design.A, ik.B, ik.C
    for i in range(3):
        if np.linalg.norm(B[i] - A[i]) > 1e-9 * design.R:
            ax.plot([A[i, 0], B[i, 0]], [A[i, 1], B[i, 1]], color="0.15", lw=3.0, solid_capstyle="round", zorder=3)
        ax.plot([B[i, 0], C[i, 0]], [B[i, 1], C[i, 1]], color=link_color, lw=2.0, zorder=4)
    ax.plot(B[:, 0], B[:, 1], "o", color="k", ms=4, zorder=5)
    tri = np.vstack([C, C[:1]])
    ax.fill(tri[:, 0], tri[:, 1], color=color, alpha=0.25, zorder=4)
    ax.plot(tri[:, 0], tri[:, 1], color=color, lw=1.5, zorder=4)
    ax.plot(C[:, 0], C[:, 1], "o", mfc="white", mec=color, ms=5, zorder=6)
    ax.plot([x], [y], "x", color="k", ms=6, zorder=6)
    if labels:
        for i in range(3):
            ax.annotate(f"$C_{i + 1}$", C[i] + 0.08 * (C[i] - [x, y]), fontsize=8, ha="center", va="center")
        ax.annotate("$P$", (x + 6, y + 6), fontsize=8)
    ext = arch.extent(design)
    pts = np.vstack([A, B, C])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = 0.12 * max(np.ptp(pts[:, 0]), np.ptp(pts[:, 1]), 0.1 * ext)
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    return True


#: Drawers richer than :func:`draw_architecture`, by architecture (the paper's figures of the 3-PRR).
DRAWERS = {"3-PRR": draw_manipulator}


def draw(ax, design, x: float, y: float, theta: float, mode: int, labels: bool = True) -> bool:
    """Draw ``design`` at a pose with its architecture's drawer (default :func:`draw_architecture`);
    return whether the pose is reachable."""
    drawer = DRAWERS.get(design.ARCH)
    if drawer is None:
        return draw_architecture(ax, design, x, y, theta, mode, title="", labels=labels)
    return drawer(ax, design, x, y, theta, mode, labels=labels)
