"""F_trans: bracketed to its tolerance, near the series model's closed form, and the secant
search against bisection."""
import pytest

from dem_ref.halfspace import HalfSpace
from dem_ref.quasistatic import QuasiStatic
from dem_ref.transition import RTOL, bisect_transition, secant_transition, transition_load


@pytest.mark.parametrize("p_crit", ["2 GPa", "4 GPa"])
def test_transition_is_bracketed_and_matches_series_model(scene_factory, p_crit):
    qs = QuasiStatic(scene_factory(coating={"p_crit": p_crit}))
    res = transition_load(qs, 1e-4)
    lo, hi = res["bracket"]
    assert hi / lo <= 1 + RTOL
    assert qs.superlubric(lo) and not qs.superlubric(hi)
    # the continuum-averaged series model: same physics, no lattice; within 3%
    assert res["value"] == pytest.approx(qs.series.transition_load(qs.scene.coating.p_crit), rel=0.03)


def test_none_when_the_smallest_load_already_fails(scene_factory):
    qs = QuasiStatic(scene_factory(coating={"p_crit": "1 GPa"}))
    assert transition_load(qs, 0.1)["value"] is None


def _power_law(f_star, s, calls):
    """A peak ratio (f / f_star)^s [-] (P_max ~ F_N^s, docs/model.md section 3) that counts its calls."""
    def ratio(f):
        calls.append(f)
        return (f / f_star) ** s
    return ratio


@pytest.mark.parametrize("s", [1 / 8, 1 / 6, 1 / 3])
def test_secant_search_brackets_a_power_law_root_in_a_few_solves(s):
    # the exact root is known; bisection from the same bracket needs ln(1e6)/ln(1+RTOL) -> 18 solves
    f_star, calls = 0.0123, []
    lo, hi, n = secant_transition(_power_law(f_star, s, calls), 1e-5, 10.0,
                                  (1e-5 / f_star) ** s, (10.0 / f_star) ** s)
    assert lo < f_star <= hi and hi / lo <= 1 + RTOL
    assert n == len(calls) <= 5
    assert bisect_transition(lambda f: f < f_star, 1e-5, 10.0)[2] >= 18


def test_secant_search_survives_a_step_shaped_ratio():
    # a ratio that jumps (a ring of bumps switching at once): the secant line is useless,
    # the bisection safeguard bounds the count at about twice bisection's
    f_star, calls = 0.5, []
    lo, hi, n = secant_transition(lambda f: calls.append(f) or (0.5 if f < f_star else 2.0),
                                  1e-3, 10.0, 0.5, 2.0)
    assert lo < f_star <= hi and hi / lo <= 1 + RTOL
    assert n <= 2 * bisect_transition(lambda f: f < f_star, 1e-3, 10.0)[2] + 2


@pytest.mark.parametrize("solver_cls", [QuasiStatic, HalfSpace])
def test_secant_search_agrees_with_bisection_on_the_reductions(scene_factory, solver_cls):
    # two independent searches of the same transition: each F_trans lies in the other's
    # bracket widened by its tolerance, and the secant one takes fewer solves
    solver = solver_cls(scene_factory(coating={"p_crit": "2 GPa"}))
    res = transition_load(solver, 1e-4)
    lo, hi = res["bracket"]
    b_lo, b_hi, n_bisect = bisect_transition(solver.superlubric, lo / 2.0, hi * 2.0)
    assert b_lo / (1 + RTOL) <= res["value"] <= b_hi * (1 + RTOL)
    assert res["evaluations"] < n_bisect
    assert solver.peak_ratio(lo) < 1.0 <= solver.peak_ratio(hi)


@pytest.mark.parametrize("solver_cls", [QuasiStatic, HalfSpace])
def test_contacts_at_f_trans_are_those_of_a_fresh_solve_there(scene_factory, solver_cls):
    # the search's last superlubric solve is at F_trans itself (every such solve becomes lo),
    # so its contact count and P_max are a fresh solver's at that load, to the solver's tolerance
    scene = scene_factory(coating={"p_crit": "2 GPa"})
    res = transition_load(solver_cls(scene), 1e-4)
    fresh = solver_cls(scene).solve(res["value"])
    assert res["at_value"]["n_contacts"] == fresh.n_contacts
    assert res["at_value"]["pmax_max"] == pytest.approx(fresh.pmax_max, rel=1e-6)
    assert res["at_value"]["pmax_max"] < scene.coating.p_crit
