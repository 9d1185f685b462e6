"""Contact laws against closed forms: Hertz, Cattaneo-Mindlin, the mu(P_max) switch."""
import math

import numpy as np
import pytest

from dem_ref import coating, hertz, mindlin

E, NU, R, RS = 100e9, 0.3, 5e-6, 5e-3


def test_hertz_force_radius_pressure_are_consistent():
    e_eff = hertz.effective_modulus(E, NU, E, NU)
    assert e_eff == pytest.approx(E / (2 * (1 - NU ** 2)), rel=1e-14)
    r_eff = hertz.effective_radius(R, RS)
    delta = np.array([1e-10, 1e-9, 1e-8, 3e-8])
    f = hertz.normal_force(delta, e_eff, r_eff)
    a = hertz.contact_radius(delta, r_eff)
    # Hertz: a^3 = 3 F R / (4 E*), p0 = 3F / (2 pi a^2) (Johnson, Contact Mechanics 4.2)
    np.testing.assert_allclose(a ** 3, 3 * f * r_eff / (4 * e_eff), rtol=1e-12)
    np.testing.assert_allclose(hertz.peak_pressure(f, e_eff, r_eff), 3 * f / (2 * math.pi * a ** 2),
                               rtol=1e-12)
    np.testing.assert_allclose(hertz.overlap(f, e_eff, r_eff), delta, rtol=1e-12)
    # stiffness = derivative of the force (central difference)
    h = delta * 1e-6
    df = (hertz.normal_force(delta + h, e_eff, r_eff) - hertz.normal_force(delta - h, e_eff, r_eff)) / (2 * h)
    np.testing.assert_allclose(hertz.normal_stiffness(delta, e_eff, r_eff), df, rtol=1e-8)
    assert hertz.normal_force(-1e-9, e_eff, r_eff) == 0.0


def test_critical_force_gives_p_crit():
    e_eff, r_eff = hertz.effective_modulus(E, NU, E, NU), hertz.effective_radius(R, RS)
    for p in (1e9, 2e9, 4e9):
        assert hertz.peak_pressure(hertz.critical_force(p, e_eff, r_eff), e_eff, r_eff) == pytest.approx(p, rel=1e-12)


def _shear_curve(n_steps, d_max, kta, f_limit):
    """Tangential force against imposed displacement from the history rule."""
    xi = np.zeros(3)
    normal = np.array([0.0, 0.0, -1.0])
    dt = 1.0
    v = np.array([d_max / n_steps, 0.0, 0.0])
    q, force = [], np.zeros(3)
    for _ in range(n_steps):
        mindlin.update_history(xi, normal, v, dt, kta, f_limit, force)
        q.append(-force[0])
    return np.arange(1, n_steps + 1) * d_max / n_steps, np.array(q)


def test_mindlin_press_then_shear_against_cattaneo_mindlin():
    """Johnson 7.2: Q(d) = mu F [1 - (1 - d/d_s)^(3/2)], d_s = 3 mu F / (16 G* a)."""
    e_eff, r_eff = hertz.effective_modulus(E, NU, E, NU), hertz.effective_radius(R, RS)
    g_eff = mindlin.effective_shear_modulus(E, NU, E, NU)
    # 1/G* = (2-nu)/G per body for equal bodies
    assert g_eff == pytest.approx(E / (2 * (1 + NU)) / (2 * (2 - NU)), rel=1e-14)
    delta, mu = 2e-8, 0.5
    f, a = hertz.normal_force(delta, e_eff, r_eff), hertz.contact_radius(delta, r_eff)
    kta = mindlin.tangential_stiffness(g_eff, a)
    d_s = 3 * mu * f / (16 * g_eff * a)
    d, q = _shear_curve(4000, 2 * d_s, kta, mu * f)
    cm = mu * f * (1 - np.clip(1 - d / d_s, 0, None) ** 1.5)
    # same initial stiffness 8 G* a: within 1% while d < 1% of d_s
    small = d < 0.01 * d_s
    np.testing.assert_allclose(q[small], cm[small], rtol=0.01)
    # full sliding at Q = mu F, reached by both beyond d_s
    np.testing.assert_allclose(q[d >= d_s], mu * f, rtol=1e-12)
    np.testing.assert_allclose(cm[d >= d_s], mu * f, rtol=1e-12)
    # the linear-capped law bounds the Cattaneo-Mindlin curve from above
    assert np.all(q >= cm * (1 - 1e-12))


def test_mindlin_history_keeps_length_when_the_normal_turns():
    xi = np.array([1e-9, 0.0, 0.0])
    n = np.array([math.sin(0.1), 0.0, -math.cos(0.1)])
    mindlin.update_history(xi, n, np.zeros(3), 1.0, 1.0, 1.0, np.zeros(3))
    assert np.linalg.norm(xi) == pytest.approx(1e-9, rel=1e-12)
    assert abs(xi @ n) < 1e-24


def test_mu_switches_at_p_crit_and_back():
    p = np.array([1.0e9, 1.999e9, 2.0e9, 2.5e9, 1.5e9])
    np.testing.assert_array_equal(coating.friction_coefficient(p, 0.01, 0.5, 2e9),
                                  [0.01, 0.01, 0.5, 0.5, 0.01])
    assert coating.friction_coefficient_jit(2.0e9, 0.01, 0.5, 2e9) == 0.5
    assert coating.friction_coefficient_jit(1.9e9, 0.01, 0.5, 2e9) == 0.01


def test_peak_pressure_from_moments_recovers_a_rotated_elliptical_hertz_field():
    """A sampled p0 sqrt(1 - x'^2/a^2 - y'^2/b^2) (semi-axes 2:1, rotated 30 deg, off-centre):
    its integrals give p0 back to the quadrature error of a 1500^2 midpoint grid (the
    square-root edge limits it to ~h^1.5 relative: 1e-4 here)."""
    p0, a, b, th, xc, yc = 2.5e9, 0.4e-6, 0.2e-6, math.radians(30.0), 0.1e-6, -0.05e-6
    n = 1500
    x = (np.arange(n) + 0.5) / n * 1.2e-6 - 0.6e-6 + xc
    y = (np.arange(n) + 0.5) / n * 1.2e-6 - 0.6e-6 + yc
    X, Y = np.meshgrid(x, y, indexing="ij")
    u = (X - xc) * math.cos(th) + (Y - yc) * math.sin(th)
    v = -(X - xc) * math.sin(th) + (Y - yc) * math.cos(th)
    p = p0 * np.sqrt(np.maximum(0.0, 1.0 - (u / a) ** 2 - (v / b) ** 2))
    dA = (x[1] - x[0]) * (y[1] - y[0])
    f = p.sum() * dA
    mx, my = (p * X).sum() * dA / f, (p * Y).sum() * dA / f
    sxx, syy = (p * (X - mx) ** 2).sum() * dA, (p * (Y - my) ** 2).sum() * dA
    sxy = (p * (X - mx) * (Y - my)).sum() * dA
    assert hertz.peak_pressure_from_moments(f, sxx, syy, sxy) == pytest.approx(p0, rel=1e-4)
    # the Hertz force-radius law agrees with the moment estimator on a circular Hertz field
    e_eff, r_eff = hertz.effective_modulus(E, NU, E, NU), hertz.effective_radius(R, RS)
    force = 1e-4
    a_h = float(hertz.radius_at_force(force, e_eff, r_eff))
    s = force * a_h ** 2 / 5.0
    assert hertz.peak_pressure_from_moments(force, s, s, 0.0) == pytest.approx(
        hertz.peak_pressure(force, e_eff, r_eff), rel=1e-12)
    assert hertz.peak_pressure_from_moments(0.0, 0.0, 0.0, 0.0) == 0.0


def test_macroscopic_cof_of_the_two_switch_rules():
    """Per-bump: the load-weighted mu of whole contacts. Pointwise on Hertz contacts: the
    load above P_crit is f (1 - (P_crit/P_max)^3); checked against a direct radial
    quadrature of p0 sqrt(1 - r^2/a^2) over r < r_c (1e-5: the quadrature)."""
    f = np.array([2.0, 1.0, 1.0])
    p = np.array([1.3e9, 1.05e9, 0.9e9])
    mu1, mu2, pc = 0.01, 0.5, 1.0e9
    assert coating.cof_per_bump(f, p, mu1, mu2, pc) == pytest.approx((2 * mu2 + mu2 + mu1) / 4)
    r = (np.arange(200000) + 0.5) / 200000
    shares = []
    for pi in p:
        prof = pi * np.sqrt(1 - r ** 2)
        w = prof * r
        shares.append(np.sum(w * (prof > pc)) / np.sum(w))
    expected = mu1 + (mu2 - mu1) * np.sum(f * np.array(shares)) / f.sum()
    assert coating.cof_pointwise_hertz(f, p, mu1, mu2, pc) == pytest.approx(expected, rel=1e-5)
    assert coating.cof_pointwise_hertz(f, 0.5 * p, mu1, mu2, pc) == pytest.approx(mu1)


def test_plane_strain_modulus_is_an_elastic_body_under_a_rigid_one():
    """E* = E / (1 - nu^2) is the composite modulus when the other body is rigid (E2 -> inf)."""
    for e, nu in ((100e9, 0.3), (3e9, 0.49), (200e9, -0.2)):
        assert hertz.plane_strain_modulus(e, nu) == pytest.approx(hertz.effective_modulus(e, nu, 1e300, 0.3),
                                                                  rel=1e-14)
        # the inverse recovers E to round-off
        assert hertz.modulus_from_plane_strain(hertz.plane_strain_modulus(e, nu), nu) == pytest.approx(e, rel=1e-15)


def test_profile_peak_carries_its_force():
    """p0 sqrt(1 - r^2/a^2) with p0 = profile_peak(f, a) integrates to f over the disc
    (midpoint rule in r, 1e5 rings: error ~ 1e-7 from the square-root edge)."""
    f, a = 2e-4, 3e-6
    r = (np.arange(100_000) + 0.5) * a / 100_000
    total = np.sum(hertz.profile_peak(f, a) * np.sqrt(1 - (r / a) ** 2) * 2 * math.pi * r) * a / 100_000
    assert total == pytest.approx(f, rel=1e-6)
    e_eff, r_eff = hertz.effective_modulus(E, NU, E, NU), hertz.effective_radius(R, RS)
    a_h = hertz.radius_at_force(f, e_eff, r_eff)     # with the Hertz radius it is P_max
    assert hertz.profile_peak(f, a_h) == pytest.approx(hertz.peak_pressure(f, e_eff, r_eff), rel=1e-13)


def test_sag_and_cap_height_against_the_sphere():
    """sag(rho, R) = R - sqrt(R^2 - rho^2): equal to that form where it does not cancel, to
    the series rho^2/(2R) + rho^4/(8R^3) + rho^6/(16R^5) where it does (next term
    (5/128) (rho/R)^6 of the first: < 1e-17 here), and cap_height is it at the base."""
    from dem_ref.lattice import cap_height, sag
    assert sag(3e-6, 5e-6) == pytest.approx(1e-6, rel=1e-15)           # 3-4-5 triangle
    rho = np.array([1e-6, 1e-5, 3e-6])
    series = rho ** 2 / (2 * RS) + rho ** 4 / (8 * RS ** 3) + rho ** 6 / (16 * RS ** 5)
    np.testing.assert_allclose(sag(rho, RS), series, rtol=1e-14)
    assert cap_height(5e-6, 1.5e-6) == pytest.approx(5e-6 - math.sqrt(25e-12 - 2.25e-12), rel=1e-12)
    assert cap_height(5e-6, 1e-5) == pytest.approx(5e-6, rel=1e-15)     # base capped at R: a hemisphere
