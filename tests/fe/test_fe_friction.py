"""Sliding on a Hertz contact (docs/model.md section 4 cross-checks), half model, P2.

References: Cattaneo-Mindlin for a rigid sphere on an elastic half-space,
    Q(dx) = mu F [1 - (1 - dx / dx_full)^(3/2)],  dx_full = 3 mu F (2 - nu) / (16 G a),
full sliding at Q = mu F; the pressure-switched integral of a Hertz contact,
    F_t = mu_low F + (mu_high - mu_low) F (1 - (p_crit / p0)^3)
(the load carried where p > p_crit). Tolerances: the issue's; the Coulomb regularisation
(eps = 1e-3 of the approach) moves full-sliding traction by (eps / s)^2 / 2 < 1e-5, the
rigid-on-elastic normal-tangential coupling (Dundurs beta = 0.29 at nu = 0.3) shifts the
pressure antisymmetrically, which leaves F and the p > p_crit integral unchanged to first
order; at second order it lowers the pressure-switched F_t by 3.50 % (the coupled BEM,
tests/bem/test_bem_sliding.py), which the pressure-switched test's reference includes.
"""
import numpy as np
import pytest
from fe_cases import hertz_reference, hertz_scene, solve_flat

F = 1e-3
MU = 0.3
N_A_SWITCH = 5


@pytest.fixture(scope="module")
def constant_mu(tmp_path_factory):
    sc = hertz_scene(dict(slide_steps=8), coating=dict(mu_low=MU, mu_high=MU))
    model, state, curve = solve_flat(tmp_path_factory.mktemp("cm"), sc, F, n_a=2.5,
                                     width=300)
    return sc, model, state, curve


def test_full_sliding_cof_equals_mu(constant_mu):
    _sc, _model, state, _curve = constant_mu
    cof = (state["friction_force"] - state["friction_force_normal_part"]) / state["normal_force"]
    assert state["slip_fraction"] > 0.999
    assert cof == pytest.approx(MU, rel=1e-3)


def test_cattaneo_mindlin_force_displacement(constant_mu):
    sc, model, _state, curve = constant_mu
    nu = sc.material.poisson_ratio
    g = model.e_sub / (2 * (1 + nu))
    a, _p0, _d = hertz_reference(sc, F)
    dx_full = 3 * MU * F * (2 - nu) / (16 * g * a)
    x = np.array([c["offset"] for c in curve])
    q = np.array([c["friction_force"] for c in curve])
    f_n = np.array([c["normal_force"] for c in curve])
    partial = x < 0.9 * dx_full
    assert partial.sum() >= 2, "the slide increments must sample the partial-slip branch"
    q_cm = MU * f_n * (1 - np.clip(1 - x / dx_full, 0, 1) ** 1.5)
    np.testing.assert_allclose(q[partial], q_cm[partial], rtol=0.05)
    full = x > 1.5 * dx_full
    assert full.any()
    np.testing.assert_allclose(q[full], MU * f_n[full], rtol=0.01)


# The coupled reference's shift of the pointwise F_t from the uncoupled smoothed Hertz
# integral at nu = 0.3, p_crit = 0.7 p0, mu 0.01 / 0.5 (the BEM with Cerruti's coupling,
# 32-128 cells per a: -3.505 / -3.497 / -3.496 %; asserted to +-0.05 % by
# tests/bem/test_bem_sliding.py::test_coupling_lowers_the_pointwise_friction).
COUPLING_SHIFT = -0.0350


@pytest.mark.slow
def test_pressure_switched_mu_matches_hertz_integral(tmp_path):
    """mu(p) on the projected pressure (mu_pressure = "projected", the default; P1 L2
    projection of kappa <g>_+, lagged), against a reference that includes the
    normal-tangential coupling: the smoothed step's Hertz integral (fe_cases.
    hertz_friction_share, 0.05 % below the sharp step's) times 1 + COUPLING_SHIFT, the
    coupled BEM's (rigid slider on (E', nu = 0.3), Dundurs beta = 0.29: the pressure moves
    backwards, its peak drops, less load lies above p_crit). Measured at 5 elements across a
    (32k DOFs, 15 solves, 6 mu fixed-point re-solves, 62 Newton iterations since the slide's
    tangent predictor, 25 and 16 before; 165 s on 2 shared cores): F_t +2.31 % above the
    coupled reference (tests/bem/test_bem_sliding.py, slow, which
    also checks the FE's pressure centre against the BEM's: 1.7 %); against the uncoupled
    integral it is -1.33 %, a pass by cancellation of the coupling (-3.50 %) against the
    discretisation error. The tolerance, 3 %, is the FE's discretisation error at 5
    elements: at 2.5 it was -1.92 % against the uncoupled integral (+1.6 % against the
    coupled), refined to 10 -4.22 % (-0.75 %; both pressures then gave a load share 0.63
    above p_crit, the coupled BEM's effective share is 0.633, Hertz's 0.657), at nu = 0.49
    (coupling -0.001 %) +1.88 % at 5. On the quadrature-point
    pressure kappa <g>_+ (mu_pressure = "quadrature") it was +15.5 % at 2.5 and -2.75 % at
    5 against the uncoupled integral: that pressure oscillates from facet to facet and
    over-states the load above p_crit (docs/continuum.md)."""
    from fe_cases import hertz_friction_share

    from dem_ref.coating import mu_pointwise_values
    mu1, mu2 = 0.01, 0.5
    sc0 = hertz_scene()
    _a, p0, _d = hertz_reference(sc0, F)
    pc = 0.7 * p0
    sc = hertz_scene(dict(smoothing=0.02, mu_pressure="projected"),
                     coating=dict(mu_low=mu1, mu_high=mu2, p_crit=pc, friction_rule="pointwise"))
    model, state, _curve = solve_flat(tmp_path / "m", sc, F, n_a=N_A_SWITCH, width=300)
    f_n = state["normal_force"]
    share = hertz_friction_share(lambda p: mu_pointwise_values(p, mu1, mu2, pc, 0.02), p0, 0.7)
    expected = share * f_n * (1.0 + COUPLING_SHIFT)
    uncoupled = mu1 * f_n + (mu2 - mu1) * f_n * (1 - (pc / p0) ** 3)
    ft = state["friction_force"] - state["friction_force_normal_part"]
    print("F_t", ft, "expected (coupled)", expected, "error", ft / expected - 1,
          "against the uncoupled sharp integral", ft / uncoupled - 1, model.counters)
    assert state["slip_fraction"] > 0.999
    assert ft == pytest.approx(expected, rel=0.03)
