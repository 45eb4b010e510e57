import math

import numpy as np
import pytest

import prr3
from prr3.analysis.singularities import arc_start_pose, first_restricted_position, parallel_singularity_on_line


def test_parallel_singularity_on_line_is_a_root_with_concurrent_axes(design):
    y = parallel_singularity_on_line(design, 0.0, 2)
    assert y is not None
    J = prr3.jacobians(design, 0.0, y, 0.0, 2)
    typical = abs(float(prr3.jacobians(design, 0.0, 0.0, 0.0, 2).det_A))
    assert abs(float(J.det_A)) < 1e-9 * typical
    Q = prr3.leg_axes_meeting_point(design, 0.0, y, 0.0, 2)
    for i in range(3):
        lv, c = J.ik.l_vec[i], J.ik.C[i]
        assert abs(lv[0] * (Q[1] - c[1]) - lv[1] * (Q[0] - c[0])) / np.linalg.norm(lv) < 1e-6


def test_first_restricted_position_is_the_first_on_the_ray(design):
    fr = np.linspace(0.2, 1.5, 27)
    x, y, arcs = first_restricted_position(design, math.radians(-60), fr)
    span = design.R + design.r + design.l
    f = math.hypot(x, y) / span
    k = int(np.argmin(np.abs(fr - f)))
    assert len(arcs) >= 1 and np.sum(arcs[:, 1] - arcs[:, 0]) < 2 * math.pi
    if k > 0:   # the step before still reaches every orientation
        prev = prr3.reachable_theta_arcs(design, *(fr[k - 1] * span * np.array([0.5, -math.sqrt(3) / 2])))
        assert len(prev) == 1 and prev[0, 1] - prev[0, 0] >= 2 * math.pi - 1e-6
    with pytest.raises(ValueError, match="no position"):
        first_restricted_position(design, 0.0, [2.0])   # outside the workspace: no arcs


def test_arc_start_pose_is_reachable_and_serial(design):
    x, y, arcs = first_restricted_position(design, math.radians(-60))
    t = arc_start_pose(design, x, y, arcs[0, 0], 1)
    assert 0 <= t - arcs[0, 0] <= 1e-10
    assert bool(prr3.is_serial_singular(design, x, y, t, 1, tol=1e-6))
