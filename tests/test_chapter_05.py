"""Chapter 05 (the isoconditioning loci) for every architecture: the aspects' reference pose,
the aspect-restricted optimum, the workspace extent and scale case, the figure titles."""
import math

import numpy as np
import pytest

import prr3
from prr3.analysis.aspects import aspect_sign, best_over_theta_in_aspect, reference_pose
from prr3.analysis.scale import _inside_arcs, scale_case, workspace_extent
from prr3.plotting.lociplot import design_title


@pytest.fixture(scope="module")
def rrr():
    return prr3.design_from("3-RRR")


@pytest.fixture(scope="module")
def rpr():
    return prr3.design_from("3-RPR")


def test_reference_pose_of_the_3prr_is_the_isotropic_pose():
    assert reference_pose(prr3.Design()) == (0.0, 0.0, math.pi / 3)


@pytest.mark.parametrize("arch", ["3-RPR", "3-RRR"])
def test_reference_pose_of_another_architecture_is_its_characteristic_length_pose(arch):
    d = prr3.design_from(arch)
    cl = prr3.find_characteristic_length(d, 1)
    assert reference_pose(d) == tuple(float(v) for v in cl.pose)
    # isotropic there (3-RPR, 3-RRR mode 1, P = O): K_bar with L = sqrt(2) r has 1/kappa = 1
    assert cl.isotropic
    c = prr3.inverse_conditions(d, *reference_pose(d), 1)
    assert float(c.K_bar) == pytest.approx(1.0, abs=1e-9)


def test_aspect_sign_for_every_mode_of_the_chapter(rrr, rpr):
    x, y, t = reference_pose(rrr)
    for mode in (1, 2):
        det = float(prr3.jacobians(rrr, x, y, t, mode).det_A)
        assert aspect_sign(rrr, mode) == (1 if det > 0 else -1)
    assert aspect_sign(rpr, 1) in (-1, 1)
    with pytest.raises(ValueError, match="one working mode"):
        aspect_sign(rpr, 2)
    with pytest.raises(ValueError, match="defines no aspect"):
        aspect_sign(rrr, 1, x=400.0)


@pytest.mark.parametrize("arch", ["3-RPR", "3-RRR"])
def test_aspect_optimum_of_another_architecture(arch):
    d = prr3.design_from(arch)
    g = prr3.position_grid(d, step=40.0)
    X, Y = g.mesh()
    modes = d.architecture.modes[:2]
    asp = best_over_theta_in_aspect(d, X, Y, modes=modes, n_theta=72, maxima="all")
    assert asp.modes == modes and asp.signs == tuple(aspect_sign(d, m) for m in modes)
    ex = prr3.best_over_theta(d, X, Y, modes=modes, n_theta=72, method="exact")
    assert np.array_equal(asp.reachable, ex.reachable)
    for k, mode in enumerate(modes):
        a, u = asp.value("A_bar", mode), asp.value("A_bar", mode, restricted=False)
        ok = np.isfinite(a)
        assert ok.sum() > 0.5 * asp.reachable.sum()
        assert np.all(a[ok] <= u[ok] + 1e-12)
        # the unrestricted sampling is close to the exact optimiser, never above it
        np.testing.assert_array_less(u[asp.reachable], ex.value("A_bar", mode)[asp.reachable] + 1e-9)
        t = asp.theta[..., k, 0][ok]
        det = prr3.jacobians(d, X[ok], Y[ok], t, mode).det_A
        fin = np.isfinite(det)
        assert fin.mean() > 0.9 and np.all(np.sign(det[fin]) == asp.signs[k])


@pytest.mark.parametrize("arch", ["3-RPR", "3-RRR"])
def test_workspace_extent_of_another_architecture(arch):
    # R = 200, r = 100, leg 3 reaches at most 300 mm from A3 = (0, 200) (3-RRR: l1 + l2; 3-RPR: rho_max):
    # on the negative y axis the workspace ends at (0, -200), where C3 = (0, -100)
    d = prr3.design_from(arch)
    s = workspace_extent(d, -math.pi / 2)
    assert s == pytest.approx(200.0, abs=1e-6)
    assert bool(prr3.best_over_theta(d, 0.0, -(s - 1e-6), modes=1, n_theta=8).reachable)
    assert not bool(prr3.best_over_theta(d, 0.0, -(s + 1e-6), modes=1, n_theta=8).reachable)


def test_workspace_extent_refuses_a_ray_starting_outside():
    d = prr3.design_from("3-RRR", l1=40.0, l2=40.0)   # |C_i - A_i| >= R - r = 100 > l1 + l2 at P = O
    with pytest.raises(ValueError, match="O is outside the workspace"):
        workspace_extent(d, -math.pi / 2)


def test_scale_case_of_the_3rrr_at_its_vertex(rrr):
    c = scale_case(rrr, 0.0, -199.0)
    assert c.inverse_condition_B == pytest.approx(np.min(np.abs(c.m)) / np.max(np.abs(c.m)))
    assert np.max(np.abs(c.m)) <= rrr.l1 * rrr.l2
    assert c.rate_gain == pytest.approx(1 / np.min(np.abs(c.m)))
    with pytest.raises(ValueError, match="outside the workspace"):
        scale_case(rrr, 0.0, -201.0)


def test_scale_case_with_the_best_b_at_an_arc_end(rpr):
    # at (0, -100) the 3-RPR's best B is at an arc end (a leg at a joint limit, B regular there)
    opt = prr3.best_over_theta(rpr, 0.0, -100.0, modes=1)
    assert bool(opt.at_edge[0, 1])
    c = scale_case(rpr, 0.0, -100.0)
    assert c.inverse_condition_B == pytest.approx(float(opt.best[0, 1]), abs=1e-9)
    assert np.all(np.abs(c.m) >= rpr.rho_min * (1 - 1e-9)) and np.all(np.abs(c.m) <= rpr.rho_max * (1 + 1e-9))
    arcs = prr3.reachable_theta_arcs(rpr, 0.0, -100.0)
    assert any(a <= c.theta <= b or a <= c.theta + 2 * math.pi <= b for a, b in arcs)


def test_inside_arcs_moves_an_arc_end_inside_and_keeps_an_interior_point():
    arcs = np.array([[0.0, 1.0], [2.0, 3.5]])
    assert _inside_arcs(0.5, arcs) == 0.5
    assert _inside_arcs(1.0, arcs) == pytest.approx(1.0 - 1e-12, abs=1e-15) and _inside_arcs(1.0, arcs) < 1.0
    assert _inside_arcs(2.0, arcs) > 2.0
    # an arc crossing theta = pi, its end given wrapped to [-pi, pi)
    end = 3.5 - 2 * math.pi
    t = _inside_arcs(end, arcs)
    assert -math.pi <= t < math.pi and t + 2 * math.pi < 3.5


def test_the_best_b_is_the_same_in_modes_1_and_2_of_the_3rrr(rrr):
    # |m_i| = l1 D_i sin beta_i does not depend on the elbow, nor does the reachability
    lc = prr3.compute_loci(rrr, step=40.0, n_theta=36, modes=(1, 2))
    np.testing.assert_array_equal(lc.value("B", 1), lc.value("B", 2))


def test_design_title():
    prefix = r"Figure 6: isoconditioning loci of $\bar{\mathbf{A}}$"
    d = prr3.Design()
    assert design_title(prefix, d) == f"{prefix}, r = {d.r:g}, R = {d.R:g}, l = {d.l:g} mm"
    t = design_title(prefix, prr3.design_from("3-RRR", l1=130.0))
    assert t == f"{prefix}\n3-RRR: R = 200, r = 100, l1 = 130, l2 = 150 mm"
    assert design_title("x", prr3.design_from("3-RPR")).endswith("rho_min = 100, rho_max = 300 mm")


def test_aspects_figure_clips_its_regions_to_the_workspace(rrr):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from prr3.plotting import aspects_figure
    g = prr3.position_grid(rrr, step=40.0)
    asp = best_over_theta_in_aspect(rrr, *g.mesh(), modes=(1, 2), n_theta=36)
    for clip in (False, True):
        fig, axes = aspects_figure(rrr, g, asp, "A_bar", clip_regions=clip)
        clipped = [c.get_clip_path() is not None for c in axes[0].collections]
        assert all(clipped) == clip and any(clipped)
        plt.close(fig)


def test_refining_every_peak_finds_the_exact_optimum_where_the_best_sample_does_not(rrr):
    # 3-RRR, 40 mm grid: at some position the best of 72 samples sits on a lower peak of
    # 1/kappa(A_bar) over theta; refining every local maximum finds the exact optimum
    g = prr3.position_grid(rrr, step=40.0)
    X, Y = g.mesh()
    ex = prr3.best_over_theta(rrr, X, Y, modes=(1,), n_theta=360, method="exact").value("A_bar", 1)
    gap = {m: np.nanmax(ex - best_over_theta_in_aspect(rrr, X, Y, modes=(1,), n_theta=72, maxima=m)
                        .value("A_bar", 1, restricted=False)) for m in ("best", "all")}
    assert gap["best"] > 0.05 and gap["all"] < 1e-5
    with pytest.raises(ValueError, match="maxima"):
        best_over_theta_in_aspect(rrr, 0.0, 0.0, modes=(1,), maxima="some")
