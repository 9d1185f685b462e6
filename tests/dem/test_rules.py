"""The coating's two friction rules ([coating] friction_rule) in every reduction.

The pointwise rule gives each Hertz microcontact the coefficient
mu_low + (mu_high - mu_low) [1 - (P_crit/P_max)^3]_+ (dem_ref.coating.pointwise_mu): checked
against a quadrature of the Hertz pressure field, then through the tethered and half-space
reductions (limits, continuity in the load, consistency of each contact's mu with its own
force) and the scene key.
"""
import math

import numpy as np
import pytest
from scipy.integrate import quad

from continuum.scene import SceneError, from_dict
from dem_ref import coating, hertz
from dem_ref.halfspace import HalfSpace
from dem_ref.quasistatic import QuasiStatic

MU1, MU2 = 0.01, 0.5


def _hertz_share_by_quadrature(ratio):
    """Load share of p(r) = P sqrt(1 - r^2) (unit radius) where p > P / ratio, by scipy's
    adaptive quadrature of p 2 pi r dr over r < r_c against the whole integral 2 pi P / 3."""
    if ratio <= 1.0:
        return 0.0
    r_c = math.sqrt(1.0 - 1.0 / ratio ** 2)
    above, _err = quad(lambda r: math.sqrt(1.0 - r * r) * 2.0 * math.pi * r, 0.0, r_c, epsabs=0, epsrel=1e-13)
    return above / (2.0 * math.pi / 3.0)


@pytest.mark.parametrize("ratio", [0.5, 1.0, 1.0 + 1e-6, 1.001, 1.01, 1.1, 1.5, 2.0, 10.0, 1e3])
def test_pointwise_share_is_the_hertz_field_above_p_crit(ratio):
    """[1 - (P_crit/P_max)^3]_+ against the quadrature (1e-9: the quadrature's tolerance;
    just above P_crit the share is ~3 (ratio - 1), so a wrong exponent shows there), in numpy
    and in the kernels' force form."""
    expected = _hertz_share_by_quadrature(ratio)
    assert float(coating.load_share_above(ratio)) == pytest.approx(expected, rel=1e-9, abs=1e-15)
    f_crit = 1e-3                           # the force form of the kernels: f / f_crit = ratio^3
    mu = coating.pointwise_mu_of_force(ratio ** 3 * f_crit, f_crit, MU1, MU2)
    assert mu == pytest.approx(MU1 + (MU2 - MU1) * expected, rel=1e-9, abs=1e-15)
    if ratio <= 1.0:
        assert mu == MU1                    # mu_low exactly up to P_crit


def test_contact_mu_of_both_rules():
    class Co:
        mu_low, mu_high, p_crit = MU1, MU2, 1e9
    p = np.array([0.5e9, 1e9, 1.2e9, 3e9])
    np.testing.assert_array_equal(coating.contact_mu(p, Co, "per_bump"), [MU1, MU2, MU2, MU2])
    shares = np.array([_hertz_share_by_quadrature(v) for v in p / 1e9])
    np.testing.assert_allclose(coating.contact_mu(p, Co, "pointwise"), MU1 + (MU2 - MU1) * shares, rtol=1e-9)


def _solver(kind, rule, p_crit, **sections):
    sc = from_dict(dict({"coating": {"p_crit": p_crit, "friction_rule": rule},
                         "dem": {"qs_positions": 2}}, **sections), name="rules")
    return (HalfSpace if kind == "halfspace" else QuasiStatic)(sc)


@pytest.mark.parametrize("kind", ["tethered", "halfspace"])
@pytest.mark.parametrize("rule", ["per_bump", "pointwise"])
def test_p_crit_above_or_below_every_pressure_gives_one_coefficient(kind, rule):
    """P_crit = 50 GPa (above every P_max at 30 mN, ~2.5 GPa): every contact at mu_low,
    exactly; P_crit = 1 MPa (the scene's lowest, below every local pressure): every contact
    at mu_high, under the pointwise rule within (mu_high - mu_low)(P_crit/P_max)^3. The
    COF is then mu sum f t_x / F_N, mu times a geometric factor within 1e-5 of 1 (the
    contact normals tilt by r/R_s < 4e-3 rad)."""
    for p_crit, mu in (("50 GPa", MU1), ("1 MPa", MU2)):
        res = _solver(kind, rule, p_crit).solve(0.03)
        if mu == MU1 or rule == "per_bump":
            assert np.all(res.contacts["mu"] == mu)
        else:           # 1 - share = (P_crit / P_max)^3 on each contact, mu to the solvers' 1e-9
            bound = (MU2 - MU1) * (1e6 / res.contacts["pmax"]) ** 3
            assert np.all(np.abs(res.contacts["mu"] - mu) <= bound + 1e-9)
        assert res.cof == pytest.approx(mu, rel=1e-5)
        assert res.extra["friction_rule"] == rule


def _peaks(solver, st):
    """The contacts' pressure peaks [Pa]: Hertz of each force, and for the half-space
    reduction times (1 + kappa R_eff)^(2/3), kappa = sum_j f_j / (2 pi E_eff r_ij^3) over
    the other contacts (a dense sum over their rest sites)."""
    if not isinstance(solver, HalfSpace):
        return st["pmax"]
    xy, f = st["site"], st["force"]
    r = np.hypot(xy[:, None, 0] - xy[None, :, 0], xy[:, None, 1] - xy[None, :, 1])
    np.fill_diagonal(r, np.inf)
    kappa = np.sum(f[None, :] / r ** 3, axis=1) / (2 * math.pi * solver.c.e_eff)
    return st["pmax"] * (1 + kappa * solver.c.r_eff) ** (2 / 3)


@pytest.mark.parametrize("kind", ["tethered", "halfspace"])
def test_each_contact_carries_the_pointwise_mu_of_its_own_force(kind):
    """Above F_trans (30 mN, P_crit 2 GPa): each contact's mu is pointwise_mu of its own
    pressure peak to 1e-9 (the solvers' tolerances: quasistatic.MU_TOL 1e-9, the
    half-space's Newton to its load and separation tolerances; its peak includes the
    curvature its neighbours' loads give the substrate, _peaks), some above mu_low and all
    below mu_high (a continuum of values, where the per-bump rule has two)."""
    solver = _solver(kind, "pointwise", "2 GPa")
    st = solver.solve_at(0.03, 0.0)
    expected = coating.contact_mu(_peaks(solver, st), solver.scene.coating)
    np.testing.assert_allclose(st["mu"], expected, rtol=0, atol=1e-9)
    assert np.any(st["mu"] > MU1 + 1e-3) and np.all(st["mu"] < MU2)
    assert len(np.unique(np.round(st["mu"], 6))) > 3
    per_bump = _solver(kind, "per_bump", "2 GPa").solve_at(0.03, 0.0)
    assert set(np.round(per_bump["mu"], 12)) == {MU1, MU2}
    # the same contacts switch under both rules (the switch is P_max >= P_crit)
    assert st["switched"].sum() == pytest.approx(per_bump["switched"].sum(), abs=2)


@pytest.mark.parametrize("kind", ["tethered", "halfspace"])
def test_pointwise_cof_is_continuous_where_a_ring_switches(kind):
    """A fine load sweep (0.8 % steps, slider over a bump) across the loads where the first
    ring of six bumps reaches P_crit: there the per-bump COF jumps by (mu_high - mu_low) x
    the ring's share of the load (> 0.05, 50x its steps before and after); the pointwise
    COF's step there is like its neighbours' (within 3x: a smooth curve), and every step is
    below (mu_high - mu_low) x 3 x the step in ln F_N (d share / d ln f <= 3 (P_crit/P_max)^3
    <= 3 on each contact)."""
    pb, pw = _solver(kind, "per_bump", "2 GPa"), _solver(kind, "pointwise", "2 GPa")
    loads = 0.012 * 1.008 ** np.arange(50)
    cof_pb, cof_pw, switched = [], [], []
    for f in loads:
        a, b = pb.solve_at(f, 0.0), pw.solve_at(f, 0.0)
        cof_pb.append(_cof_at(a, f))
        cof_pw.append(_cof_at(b, f))
        switched.append(int(a["switched"].sum()))
    d_pb, d_pw = np.abs(np.diff(cof_pb)), np.abs(np.diff(cof_pw))
    assert max(switched) >= 7 and min(switched) <= 1          # a ring switched inside the sweep
    k = int(np.argmax(d_pb))
    around = np.r_[d_pb[max(k - 3, 0):k], d_pb[k + 1:k + 4]]
    assert d_pb[k] > 0.05 and d_pb[k] > 50 * around.max()
    around_pw = np.r_[d_pw[max(k - 3, 0):k], d_pw[k + 1:k + 4]]
    assert d_pw[k] < 3 * around_pw.max()
    assert d_pw.max() < (MU2 - MU1) * 3.0 * math.log(1.008)


def _cof_at(state, f_n):
    """sum mu f t_x / F_N of one slider position (period._position_sums' friction)."""
    tx = np.sqrt(np.maximum(1.0 - state["normal"][:, 0] ** 2, 0.0))
    return float(np.sum(state["mu"] * state["force"] * tx) / f_n)


def test_cerruti_pointwise_point_converges_with_consistent_mu():
    """E = 200 GPa on 100 GPa (the Cerruti term on), 0.5 N, P_crit 4 GPa, second slider
    position (tests/dem/test_halfspace.py's per-bump case): under the pointwise rule the
    lagged mu converges with the Newton iteration, each contact's mu that of its own
    pressure peak (_peaks) to 1e-10, and the state is in equilibrium (load to 1e-9 F_N)."""
    hs = _solver("halfspace", "pointwise", "4 GPa", material={"youngs_modulus": "200 GPa"})
    assert hs.beta_c < 0
    st = hs.solve_at(0.5, hs.positions[1])
    assert st["iterations"] < 40
    np.testing.assert_allclose(st["mu"], coating.contact_mu(_peaks(hs, st), hs.scene.coating), rtol=0, atol=1e-10)
    assert np.any(st["mu"] > MU1 + 1e-3)
    lift = -np.sum(st["force"] * st["direction"][:, 2])
    assert lift == pytest.approx(0.5, rel=1e-9)
    assert st["pmax"] == pytest.approx(hertz.peak_pressure(st["force"], hs.c.e_eff, hs.c.r_eff), rel=1e-12)


@pytest.mark.parametrize("where", [{"continuum": {"friction_rule": "pointwise"}},
                                   {"sweep": {"continuum.friction_rule": ["pointwise", "per_bump"]}}])
def test_the_old_continuum_key_names_the_new_one(where):
    with pytest.raises(SceneError) as exc:
        from_dict(where)
    msg = str(exc.value)
    assert "\n" not in msg
    assert "moved to [coating] friction_rule" in msg or "moved to coating.friction_rule" in msg


def test_the_rule_is_a_coating_choice_defaulting_to_pointwise():
    assert from_dict({}).coating.friction_rule == "pointwise"
    assert from_dict({"coating": {"friction_rule": "per_bump"}}).coating.friction_rule == "per_bump"
    with pytest.raises(SceneError) as exc:
        from_dict({"coating": {"friction_rule": "whole"}})
    assert "[coating] friction_rule = 'whole'" in str(exc.value) and "'per_bump'" in str(exc.value)
