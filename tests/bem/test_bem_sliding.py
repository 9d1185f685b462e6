"""Full sliding on the half-space with the normal-tangential coupling (continuum/bem/sliding.py,
docs/bem.md "Full sliding with the normal-tangential coupling").

References: dense quadrature of s / (s^2 + t^2) over a cell and the dense sum (the Cerruti
operator, its odd extension); the closed form of a radial traction's normal displacement
(Gauss's law in the plane: for q(r) along +x, int q(x') (x - x') / |x - x'|^2 dA' =
x Q(r) / r^2, Q(r) the traction inside radius r); Hertz (a, p0) and the Hertz friction
integrals of each friction rule; the mirror symmetry beta -> -beta; the FE (slow).
Every scene is the FE tests' flat Hertz scene at 1 mN (tests/fe_cases.py).
"""
import math

import numpy as np
import pytest
from fe_cases import hertz_friction_share, hertz_reference, hertz_scene
from scipy.integrate import dblquad

from continuum.bem.influence import CerrutiInfluence, cerruti_kernel
from continuum.bem.sliding import CouplingNotSettled, solve_sliding
from dem_ref.coating import mu_pointwise_values
from dem_ref.influence import dundurs_beta_rigid

F = 1e-3
MU1, MU2, RATIO, SMOOTHING = 0.01, 0.5, 0.7, 0.02     # tests/fe/test_fe_friction.py's pointwise case


def scene(rule="pointwise", ratio=RATIO, mu=(MU1, MU2), nu=0.3, cells=32.0):
    """The FE tests' flat Hertz scene with p_crit = ratio p0 (p0 the frictionless Hertz peak)."""
    _a, p0, _d = hertz_reference(hertz_scene(material=dict(poisson_ratio=nu)), F)
    sc = hertz_scene(dict(smoothing=SMOOTHING),
                     coating=dict(mu_low=mu[0], mu_high=mu[1], p_crit=ratio * p0, friction_rule=rule),
                     material=dict(poisson_ratio=nu))
    return sc.replace({"bem.cells_per_radius": float(cells), "bem.tolerance": 1e-8}), p0


def smoothed_share(sc, p0):
    """F_t / F_N of the FE's smoothed pointwise law on the frictionless Hertz pressure."""
    co = sc.coating
    return hertz_friction_share(lambda p: mu_pointwise_values(
        p, co.mu_low, co.mu_high, co.p_crit, sc.continuum.smoothing), p0, co.p_crit / p0)


def test_cerruti_coefficients_equal_the_quadrature():
    """C(i, j) = beta / (pi E*) int_cell s / (s^2 + t^2): against dblquad (independent of the
    antiderivative), odd in s (0 on the own cell and on the column s = 0)."""
    h, e_star, beta = 1.0, 1.0 / math.pi, 1.0
    c = cerruti_kernel(5, 5, h, e_star, beta)
    assert c[0, 0] == 0.0 and np.all(c[0, :] == 0.0)
    for i, j in ((1, 0), (1, 1), (2, 3), (4, 1)):
        ref, _ = dblquad(lambda t, s: s / (s * s + t * t), i - 0.5, i + 0.5, j - 0.5, j + 0.5,
                         epsabs=1e-13, epsrel=1e-12)
        assert c[i, j] == pytest.approx(ref, rel=1e-10)


def test_cerruti_fft_product_equals_the_dense_sum():
    """The odd extension in x (C(-s, t) = -C(s, t)) and the zero padding: the FFT product is
    the dense linear sum to round-off."""
    n1, n2, h = 11, 8, 0.2e-6
    op = CerrutiInfluence(n1, n2, h, 5.5e10, 0.29)
    q = np.random.default_rng(5).uniform(0.0, 1e8, (n1, n2))
    k = cerruti_kernel(n1, n2, h, 5.5e10, 0.29)
    i1, i2 = np.meshgrid(np.arange(n1), np.arange(n2), indexing="ij")
    di = i1.ravel()[:, None] - i1.ravel()[None, :]
    dj = np.abs(i2.ravel()[:, None] - i2.ravel()[None, :])
    dense = (np.sign(di) * k[np.abs(di), dj]) @ q.ravel()
    np.testing.assert_allclose(op.apply(q).ravel(), dense, rtol=1e-10,
                               atol=1e-12 * np.abs(dense).max())


def _hertz_traction_error(cells):
    """Largest |C q - u_exact| / max |u_exact| for q = mu p_Hertz sampled at the cell centres
    of a grid of half-width 2 a, u_exact = beta / (pi E*) x Q(r) / r^2,
    Q(r) = mu F (1 - (1 - r^2/a^2)^(3/2)) inside a, mu F outside (Gauss's law)."""
    a, p0, mu, beta, e_star = 1.0, 1.0, 0.5, 0.3, 1.0
    h, half = a / cells, 2 * cells
    x = (np.arange(2 * half + 1) - half) * h
    xx, yy = np.meshgrid(x, x, indexing="ij")
    r2 = xx * xx + yy * yy
    inside = np.clip(1.0 - r2 / a ** 2, 0.0, None)
    q = mu * p0 * np.sqrt(inside)
    u = CerrutiInfluence(len(x), len(x), h, e_star, beta).apply(q)
    q_in = mu * (2.0 * math.pi * a * a * p0 / 3.0) * (1.0 - inside ** 1.5)
    exact = np.divide(beta * xx * q_in, math.pi * e_star * r2, out=np.zeros_like(r2),
                      where=r2 > 0)
    return float(np.abs(u - exact).max() / np.abs(exact).max())


def test_cerruti_displacement_of_a_hertz_traction_is_gauss_law():
    """u_q of q = mu p_Hertz against its closed form. Measured largest error over the grid
    0.67 % / 0.25 % / 0.092 % of the largest displacement at 16 / 32 / 64 cells per a (the
    error sits at the contact's edge, where the sqrt traction sampled at cell centres
    converges as h^1.5; inside 0.9 a it is 0.06 % at 32 cells): 0.4 % at 32, and
    an order above 1.2 from 16 to 32. This checks the discrete operator against the
    integral it stands for (gap opening ahead of the traction); that the integral's sign
    is the elastic body's is checked against the FE (the slow test below: pressure centre)."""
    e16, e32 = _hertz_traction_error(16), _hertz_traction_error(32)
    assert e32 < 4e-3
    assert math.log2(e16 / e32) > 1.2


def test_beta_zero_is_hertz_and_constant_mu_is_coulomb():
    """beta = 0 (no coupling), constant mu = 0.3: the frictionless Hertz state (a, p0 within
    0.5 %: measured +0.03 % / -0.06 % at 16 cells per a, docs/bem.md), F_t = mu F_N to
    round-off (q = mu p exactly) and no pressure shift (x_c = 0 to round-off, the grid is
    mirror-symmetric about the slider's axis)."""
    sc, p0 = scene(mu=(0.3, 0.3), cells=16.0)
    rec, _p, _q = solve_sliding(sc, F, 0, coupling=False)
    a = rec["hertz_reference"]["contact_radius"]
    assert rec["contact_radius_moments"] == pytest.approx(a, rel=5e-3)
    assert rec["pmax_moment"] == pytest.approx(p0, rel=5e-3)
    assert rec["pmax_cell"] == pytest.approx(p0, rel=5e-3)
    assert rec["friction_force"] == pytest.approx(0.3 * F, rel=1e-12)
    assert abs(rec["pressure_centre"]) < 1e-9 * a
    assert rec["coupling_iterations"] == 1 and not rec["edge_contact"]


def test_coupled_constant_mu_keeps_coulomb_and_shifts_the_pressure_backwards():
    """nu = 0.3 (beta = 0.286), constant mu = 0.5: F_t = mu F_N still (the law), the load is
    held, the pressure moves against the sliding (x_c < 0: the surface sinks ahead of the
    traction, module docstring), by x_c / a = -0.0680 (measured, 16-128 cells per a:
    -0.06788, -0.06798, -0.06800, -0.06801, bench/bem_sliding.py); the mirror image
    beta -> -beta moves it forwards by as much (odd in beta) with the same peak pressure."""
    sc, p0 = scene(mu=(MU2, MU2), cells=16.0)
    beta = dundurs_beta_rigid(0.3)
    rec, _p, _q = solve_sliding(sc, F, 0, tolerance=1e-8)
    mirror, _p, _q = solve_sliding(sc, F, 0, tolerance=1e-8, beta=-beta)
    a = rec["hertz_reference"]["contact_radius"]
    assert rec["beta"] == pytest.approx(0.4 / 1.4, rel=1e-12)
    assert rec["normal_load"] == pytest.approx(F, rel=1e-12)
    assert rec["friction_force"] == pytest.approx(MU2 * F, rel=1e-8)
    assert rec["pressure_centre"] / a == pytest.approx(-0.0680, abs=5e-4)
    assert mirror["pressure_centre"] == pytest.approx(-rec["pressure_centre"], rel=1e-6)
    assert mirror["pmax_cell"] == pytest.approx(rec["pmax_cell"], rel=1e-6)


def test_pointwise_rule_without_coupling_is_the_smoothed_hertz_integral():
    """beta = 0, pointwise rule p_crit = 0.7 p0, mu 0.01 / 0.5, smoothing 0.02: F_t against
    int mu(p) p dA on the Hertz pressure (fe_cases.hertz_friction_share), which is 0.050 %
    below the sharp step's mu1 + (mu2 - mu1)(1 - 0.7^3). Measured (bench/bem_sliding.py):
    +0.58 % at 16 cells per a, +0.003 % / +0.007 % / +0.002 % at 32 / 64 / 128 (the cells
    sample the step: not monotone). 0.02 % at 32 cells: 3x the measured spread, and it tells
    the smoothed integral from the sharp one."""
    sc, p0 = scene(cells=32.0)
    rec, _p, _q = solve_sliding(sc, F, 0, coupling=False)
    assert rec["cof"] == pytest.approx(smoothed_share(sc, p0), rel=2e-4)
    sharp = MU1 + (MU2 - MU1) * (1.0 - RATIO ** 3)
    assert abs(rec["cof"] / sharp - 1.0) > 3e-4


@pytest.mark.parametrize("ratio, mu", [(0.7, MU2), (1.05, MU1)])
def test_per_bump_rule_is_mu_of_the_peak_pressure(ratio, mu):
    """Per-bump rule on a flat scene (the whole field one contact, P_max its moment
    estimate): p_crit clear of P_max (0.7 p0: P_max = 0.996 p0 coupled, 1.05 p0: 0.9994 p0),
    so F_t = mu(P_max) F_N exactly, with and without the coupling (nu = 0.3)."""
    sc, _p0 = scene(rule="per_bump", ratio=ratio, cells=16.0)
    for coupling in (False, True):
        rec, _p, _q = solve_sliding(sc, F, 0, coupling=coupling, tolerance=1e-8)
        assert rec["friction_force"] == pytest.approx(mu * F, rel=1e-8)


def test_per_bump_rule_at_the_coupling_knife_edge_has_no_fixed_point():
    """p_crit = 0.998 p0 lies between the coupled peak with mu2 (0.9965 p0) and without
    (0.9994 p0): mu2 lowers P_max below p_crit, mu1 raises it above, so no state is
    consistent; the fixed point stops with a one-line error that says so."""
    sc, _p0 = scene(rule="per_bump", ratio=0.998, cells=16.0)
    with pytest.raises(CouplingNotSettled, match="no fixed point"):
        solve_sliding(sc, F, 0, tolerance=1e-6)


def test_coupling_lowers_the_pointwise_friction():
    """nu = 0.3, pointwise rule p_crit = 0.7 p0 (test_fe_friction.py's case): the coupled
    F_t against the uncoupled smoothed Hertz integral. The coupling moves the pressure
    backwards and lowers its peak (P_max moment 0.985 p0), so less load lies above p_crit:
    measured -3.50 % (32 cells per a: -3.505 %; 64: -3.497 %; 128: -3.496 %,
    bench/bem_sliding.py). Asserted: -3.50 % +- 0.05 % (5x the 32-128 cell change), and the
    coupled fixed point settles (< 60 iterations at 1e-6)."""
    sc, p0 = scene(cells=32.0)
    rec, _p, _q = solve_sliding(sc, F, 0, tolerance=1e-6)
    shift = rec["cof"] / smoothed_share(sc, p0) - 1.0
    assert shift == pytest.approx(-0.0350, abs=5e-4)
    assert rec["coupling_iterations"] < 60 and not rec["edge_contact"]


@pytest.mark.slow
def test_fe_pointwise_against_the_coupled_reference(tmp_path):
    """The FE's pointwise case of tests/fe/test_fe_friction.py (half model, P2, 5 elements across
    a, projected pressure; the FE has the coupling in its elasticity) against the coupled BEM
    reference of the same model (rigid slider on (E', nu = 0.3), 32 cells per a). Measured
    (about 6 min on 2 shared cores): FE F_t / F_N 0.32752, BEM 0.32014: the FE is +2.31 %
    above the coupled reference (and -1.33 % below the uncoupled integral, the
    cancellation test_fe_friction.py's docstring describes); pressure centre x_c / a
    -0.0504 (FE) against -0.0496 (BEM), +1.7 %. Asserted: F_t within 3 % (the FE's
    discretisation error at 5 elements across a: it moves F_t by ~3 % from 5 to 10), x_c
    within 5 % with the BEM's sign, which checks the direction of Cerruti's term
    independently (without the coupling x_c = 0; with the opposite sign it would be > 0)."""
    from fe_cases import solve_flat
    sc, _p0 = scene(cells=32.0)
    ref, _p, _q = solve_sliding(sc, F, 0, tolerance=1e-6)
    fe_scene = sc.replace({"continuum.mu_pressure": "projected"})
    _model, state, _curve = solve_flat(tmp_path / "m", fe_scene, F, n_a=5, width=300)
    ft = state["friction_force"] - state["friction_force_normal_part"]
    cof = ft / state["normal_force"]
    x_c = state["friction_force_normal_part"] * sc.slider.radius / state["normal_force"]
    a = ref["hertz_reference"]["contact_radius"]
    print("FE cof", cof, "BEM cof", ref["cof"], "error", cof / ref["cof"] - 1,
          "x_c/a FE", x_c / a, "BEM", ref["pressure_centre"] / a,
          "normal part FE", state["friction_force_normal_part"], "BEM", ref["normal_part"])
    assert state["slip_fraction"] > 0.999
    assert cof == pytest.approx(ref["cof"], rel=0.03)
    assert ref["pressure_centre"] < 0.0
    assert x_c == pytest.approx(ref["pressure_centre"], rel=0.05)


@pytest.mark.slow
def test_patterned_per_bump_rule_is_the_reductions_law_on_the_bem_forces():
    """Patterned scene, 1 mN, 4 cells per radius, per-bump rule with p_crit = 1.2 GPa (the
    central bump switches: P_max 1.259 GPa, 5 % clear; the first ring at ~1.18 GPa stays
    below, 1.7 % clear), beta = 0: F_t = sum_k mu(P_max,k) f_k over the frictionless BEM
    point's bumps (point.solve_point, Hertz P_max of each force), to round-off (the state is
    the frictionless one). Measured COF 0.05181 (31 contacts, one switched), ~30 s."""
    from continuum.bem.point import solve_point
    from continuum.scene import from_dict
    from dem_ref.coating import friction_coefficient
    sc = from_dict({"load": {"normal_load": [F]},
                    "continuum": dict(method="bem", sliding="no"),
                    "coating": {"mu_low": MU1, "mu_high": MU2, "p_crit": "1.2 GPa", "friction_rule": "per_bump"},
                    "bem": {"cells_per_radius": 4.0}})
    _rec, arrays = solve_point(sc, F, 0, progress=False)
    on = arrays["force"] > 0
    mu = friction_coefficient(arrays["pmax"][on], MU1, MU2, sc.coating.p_crit)
    assert 0 < np.count_nonzero(mu == MU2) < on.sum()
    expected = float((mu * arrays["force"][on]).sum() / arrays["force"][on].sum())
    rec, _p, _q = solve_sliding(sc, F, 0, coupling=False)
    assert rec["cof"] == pytest.approx(expected, rel=1e-9)
    assert not rec["edge_contact"]
