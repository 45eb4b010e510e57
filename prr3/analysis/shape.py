"""How round a region of the plane is: the elongation of a set of grid positions.

Section 3.6 of the paper calls the loci of mode 1 "concentric circles" and those
of mode 2 "elliptical curves".  The elongation of the region where
1/kappa >= a level is the ratio of its principal standard deviations (the
square root of the ratio of the eigenvalues of the positions' covariance):
1 for a disk or any shape with three-fold symmetry, a/b for a uniform ellipse
of semi-axes a >= b.
"""
from __future__ import annotations

import numpy as np

__all__ = ["elongation"]


def elongation(x, y, mask) -> float:
    """Ratio (>= 1) of the principal standard deviations of the points (x, y)[mask], mm / mm.

    NaN if fewer than three points are selected.
    """
    x, y, mask = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float),
                                     np.asarray(mask, dtype=bool))
    if mask.sum() < 3:
        return float("nan")
    ev = np.linalg.eigvalsh(np.cov(np.stack([x[mask], y[mask]])))
    return float(np.sqrt(ev[-1] / ev[0]))
