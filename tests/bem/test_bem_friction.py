"""The continuum's friction from its frictionless field (beta = 0; continuum/bem/friction.py,
apex.py) and the coupling each continuum result says it solved."""
import math

import numpy as np
import pytest

from continuum.bem.moduli import fe_coupling, fe_slides, scene_beta
from continuum.bem.point import solve_point
from continuum.scene import from_dict
from continuum.studies.convergence import gci, observed_order, richardson
from dem_ref import hertz
from dem_ref.influence import dundurs_beta, dundurs_beta_rigid

F = 1e-3
MU1, MU2, RATIO = 0.01, 0.5, 0.7


def _dundurs_textbook(e1, nu1, e2, nu2):
    """Dundurs' beta in its textbook form (Johnson, Contact Mechanics, eq. 5.4b, plane strain
    kappa = 3 - 4 nu), body 1 the slider."""
    g1, g2 = e1 / (2 * (1 + nu1)), e2 / (2 * (1 + nu2))
    k1, k2 = 3 - 4 * nu1, 3 - 4 * nu2
    return (g1 * (k2 - 1) - g2 * (k1 - 1)) / (g1 * (k2 + 1) + g2 * (k1 + 1))


@pytest.mark.parametrize("e_s, nu_s, e_b, nu_b", [(1e11, 0.3, 1e11, 0.3), (2e11, 0.25, 1e11, 0.3),
                                                  (7e10, 0.35, 4e11, 0.2), (1e20, 0.3, 1e11, 0.45)])
def test_dundurs_beta_is_the_textbook_one(e_s, nu_s, e_b, nu_b):
    assert dundurs_beta(e_b, nu_b, e_s, nu_s) == pytest.approx(_dundurs_textbook(e_s, nu_s, e_b, nu_b),
                                                               rel=1e-12, abs=1e-15)
    if e_s > 1e19:
        assert dundurs_beta(e_b, nu_b, e_s, nu_s) == pytest.approx(dundurs_beta_rigid(nu_b), rel=1e-8)


def test_the_fe_slides_where_its_coupling_is_the_scene_s():
    """'auto': identical bodies (beta 0) do not slide (their COF is the normal field's); a
    slider 100 times stiffer than the block (10 TPa, the scene's largest modulus: beta
    0.0057 below the rigid 0.286) slides with the FE's coupling called the scene's within
    BETA_MATCH = 0.01."""
    same = from_dict({})
    assert scene_beta(same) == 0.0 and not fe_slides(same)
    assert fe_coupling(same, slid=True)[2] is False          # a slide there is not the scene's coupling
    rigid = from_dict({"slider": {"youngs_modulus": "1e4 GPa"}})
    assert fe_slides(rigid) and fe_coupling(rigid, slid=True)[2] is True
    assert fe_slides(from_dict({"continuum": {"sliding": "yes"}}))
    assert not fe_slides(rigid.replace({"continuum.sliding": "no"}))


@pytest.fixture(scope="module")
def flat_runs():
    """A flat Hertz contact at 1 mN, P_crit = 0.7 p0, the sharp pointwise step, at 16, 32 and
    64 cells per Hertz radius."""
    sc0 = from_dict({"pattern": {"lattice": "flat"}})
    e = hertz.effective_modulus(sc0.material.youngs_modulus, sc0.material.poisson_ratio,
                                sc0.slider.youngs_modulus, sc0.slider.poisson_ratio)
    p0 = float(hertz.peak_pressure(F, e, sc0.slider.radius))
    runs = {}
    for n in (16.0, 32.0, 64.0):
        sc = from_dict({"pattern": {"lattice": "flat"}, "load": {"normal_load": [F]},
                        "continuum": {"method": "bem", "sliding": "no"},
                        "coating": {"p_crit": RATIO * p0, "mu_low": MU1, "mu_high": MU2},
                        "bem": {"cells_per_radius": n}})
        runs[n] = solve_point(sc, F, 0, progress=False)[0]
    return runs


def test_field_cof_of_a_hertz_contact_converges_to_the_hertz_share(flat_runs):
    """beta = 0: the COF of the frictionless field is int mu(p) p dA / F_N, for Hertz's field
    mu1 + (mu2 - mu1) (1 - (P_crit/p0)^3). The sharp step on the field's bilinear
    interpolant converges to it (measured errors -0.28, -0.065, -0.016 % at 16, 32, 64 cells
    per radius, order 2.1); the Richardson value within twice its GCI of the closed form, the
    finest value within 0.05 %; the point says it solved the scene's coupling."""
    exact = MU1 + (MU2 - MU1) * (1.0 - RATIO ** 3)
    f16, f32, f64 = (flat_runs[n]["cof"] for n in (16.0, 32.0, 64.0))
    p = observed_order(f16, f32, f64)
    assert p > 1.0
    ext = richardson(f32, f64, p)
    assert abs(ext / exact - 1.0) <= 2.0 * gci(f32, f64, p)
    assert f64 == pytest.approx(exact, rel=5e-4)
    rec = flat_runs[64.0]
    assert rec["cof"] == rec["cof_field"] and rec["beta_scene"] == 0.0 and "beta = 0" in rec["coupling"]
    assert rec["friction_force"] == pytest.approx(rec["cof"] * rec["normal_load"], rel=1e-12)


def test_coupled_bodies_have_no_normal_field_cof():
    """A slider of twice the modulus (beta = 0.075): the frictionless field is not the sliding
    one, so the BEM point has cof NaN and keeps cof_field, saying why."""
    sc = from_dict({"pattern": {"lattice": "flat"}, "continuum": {"method": "bem", "sliding": "no"},
                    "slider": {"youngs_modulus": "200 GPa"}, "bem": {"cells_per_radius": 8.0}})
    rec = solve_point(sc, F, 0, progress=False)[0]
    assert math.isnan(rec["cof"]) and math.isfinite(rec["cof_field"])
    assert rec["beta_scene"] == pytest.approx(scene_beta(sc)) and "couples the traction" in rec["coupling"]


@pytest.fixture(scope="module")
def patterned_point():
    """The paper's pattern at 1 mN, P_crit 1.1 GPa (13 bumps within 5 % of P_crit or above),
    the global grid at 4 cells per radius."""
    from continuum.bem.grid import plan_grid
    from continuum.bem.moduli import moduli
    from continuum.bem.point import operator
    from continuum.bem.solver import solve
    from continuum.bem.start import start_pressure
    from continuum.bem.surface import build_surface
    sc = from_dict({"coating": {"p_crit": "1.1 GPa"}, "continuum": {"method": "bem", "sliding": "no"},
                    "bem": {"cells_per_radius": 4.0}})
    e_star = moduli(sc)[0]
    grid = plan_grid(sc, F, 0)
    surf = build_surface(sc, grid)
    sol = solve(operator(sc, grid, surf, e_star), surf.gap0, F, grid.h ** 2,
                start_pressure(sc, grid, F, e_star), sc.bem.tolerance, sc.bem.max_iterations)
    return sc, grid, surf, sol, e_star


def test_apex_patches_converge_and_keep_each_bump_force(patterned_point):
    """Each re-solved contact stays inside its patch; the COF over 16, 32, 64 cells per Hertz
    radius converges
    monotonically (observed order > 1), the finest within its GCI of the Richardson value,
    and the refined bumps are those near or above P_crit."""
    from continuum.bem.apex import refined_friction
    sc, grid, surf, sol, e_star = patterned_point
    runs = {n: refined_friction(sc, grid, surf, sol, e_star, n) for n in (16, 32, 64)}
    cof = [runs[n]["friction_force"] / F for n in (16, 32, 64)]
    p = observed_order(*cof)
    assert p > 1.0
    assert abs(cof[2] / richardson(cof[1], cof[2], p) - 1.0) <= gci(cof[1], cof[2], p)
    r_eff = hertz.effective_radius(sc.pattern.bump_radius, sc.slider.radius)
    for patch in runs[64]["patches"]:
        assert hertz.peak_pressure(patch["force"], e_star, r_eff) > 0.9 * sc.coating.p_crit
    assert len(runs[64]["refined"]) >= 7                       # the centre and its ring switch at 1 mN
    assert np.all([pt["grown"] == 0 for pt in runs[64]["patches"]])


def test_the_patterned_point_reports_its_resolved_apexes_as_the_continuum_cof():
    """A BEM point of the pattern at 1 mN (P_crit 1.1 GPa, 4 cells per radius): its cof is the
    apex-refined value at [bem] apex_cells (16) beside the half-resolution one, not the grid's
    own field (9 % low here, the apexes spanned by two cells), and it is the COF compare's
    friction check takes for the scene's bodies."""
    from continuum.studies.friction_check import continuum_cof
    sc = from_dict({"coating": {"p_crit": "1.1 GPa"}, "continuum": {"method": "bem", "sliding": "no"},
                    "bem": {"cells_per_radius": 4.0, "apex_cells": 16}})
    rec, _arrays = solve_point(sc, F, 0, progress=False)
    assert rec["cof"] == rec["cof_apex"] and rec["apex_refined"] >= 7 and rec["coupling_is_scene"]
    assert abs(rec["cof_field"] / rec["cof"] - 1.0) > 0.05
    assert rec["apex_change"] == pytest.approx(abs(rec["cof_apex"] / rec["cof_apex_half"] - 1.0))
    assert continuum_cof(rec) == rec["cof"]


@pytest.mark.slow      # ~5 min: a 0.5 N boundary-element point with 257 apexes re-solved twice
def test_the_half_space_pointwise_cof_is_the_continuum_s_at_half_a_newton():
    """0.5 N, P_crit 3 GPa, slider over a bump: the half-space reduction's pointwise COF (its
    peaks curved by the neighbours' loads, dem_ref.hertz.curved_force_factor) against the
    continuum's for the paper's identical bodies (boundary elements, 4 cells per radius,
    apexes at 32: within 0.1 % of the converged 0.05940, docs/validation.md). Within 3 %,
    the design target; measured -0.1 % (without the curvature -5.6 %)."""
    from dem_ref.halfspace import HalfSpace
    sc = from_dict({"coating": {"p_crit": "3 GPa"}, "continuum": {"method": "bem", "sliding": "no"},
                    "bem": {"cells_per_radius": 4.0, "apex_cells": 32}})
    rec, _arrays = solve_point(sc, 0.5, 0, progress=False)
    st = HalfSpace(sc).solve_at(0.5, 0.0)
    cof = float(np.sum(st["mu"] * st["force"]) / np.sum(st["force"]))
    assert cof == pytest.approx(rec["cof"], rel=0.03)
