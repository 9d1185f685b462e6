"""The dynamic protocol against the quasi-static solver, and each cheaper setting against the plain one.

Protocol times are shortened here (the full 20 + 100 us runs are in the slow test and
bench/dem.py); the comparisons hold because the slider settles within a few us
(global damping tau = 1 us) and friction is averaged over several lattice periods.
"""
import pytest

from dem_ref.dynamic import Dynamic
from dem_ref.quasistatic import QuasiStatic

FAST = {"timestep_rule": "stability", "stability_fraction": 0.1, "start": "equilibrium",
        "equilibration_time": "2 us", "sliding_time": "12 us"}


def _dyn(scene_factory, f_n, p_crit="4 GPa", **dem):
    sc = scene_factory(coating={"p_crit": p_crit}, dem=dict(FAST, **dem))
    return Dynamic(sc).solve(f_n), sc


@pytest.mark.parametrize("p_crit", ["2 GPa", "4 GPa"])
@pytest.mark.parametrize("f_n", [0.01, 0.1])
def test_dynamic_matches_quasistatic(scene_factory, f_n, p_crit):
    dyn, sc = _dyn(scene_factory, f_n, p_crit)
    qs = QuasiStatic(sc).solve(f_n)
    assert dyn.extra["leaks"] == 0
    assert dyn.cof == pytest.approx(qs.cof, rel=0.03)
    assert dyn.n_contacts == pytest.approx(qs.n_contacts, rel=0.03)


def test_near_window_equals_all_particles(scene_factory):
    near, _ = _dyn(scene_factory, 0.01, integrate="near", sliding_time="8 us")
    full, _ = _dyn(scene_factory, 0.01, integrate="all", sliding_time="8 us")
    assert near.cof == pytest.approx(full.cof, rel=0.02)
    assert near.n_contacts == pytest.approx(full.n_contacts, rel=0.02)


def test_stability_timestep_equals_paper_timestep(scene_factory):
    """dt = 0.1 * 2/omega_max (~4e-11 s at 10 mN) against the paper's 1e-11 s."""
    big, _ = _dyn(scene_factory, 0.01, sliding_time="5 us")
    paper, _ = _dyn(scene_factory, 0.01, sliding_time="5 us", timestep_rule="fixed", timestep="1e-11 s")
    assert big.extra["timestep"] > 3 * paper.extra["timestep"]
    assert big.cof == pytest.approx(paper.cof, rel=0.02)
    assert big.n_contacts == pytest.approx(paper.n_contacts, rel=0.02)


def test_equilibrium_start_equals_contact_start(scene_factory):
    """Starting at the quasi-static state with 2 us of equilibration against the paper's
    touching start with its 20 us."""
    warm, _ = _dyn(scene_factory, 0.01, sliding_time="5 us")
    cold, _ = _dyn(scene_factory, 0.01, sliding_time="5 us", start="contact", equilibration_time="20 us")
    assert warm.cof == pytest.approx(cold.cof, rel=0.02)
    assert warm.n_contacts == pytest.approx(cold.n_contacts, rel=0.02)


def test_mu_switch_in_dynamics_is_reversible(scene_factory):
    """Above F_trans (2 GPa, 0.1 N) contacts switch to mu_high; the final per-contact
    coefficients follow their own pressures, both ways."""
    dyn, sc = _dyn(scene_factory, 0.1, "2 GPa", sliding_time="3 us")
    c = dyn.contacts
    hi = c["pmax"] >= sc.coating.p_crit
    assert hi.any() and (~hi).any()
    assert (c["mu"][hi] == 0.5).all() and (c["mu"][~hi] == 0.01).all()


@pytest.mark.slow
def test_full_paper_protocol_equals_faster_setting(scene_factory):
    """The paper's dt = 1e-11 s over 20 + 100 us against the documented faster setting."""
    sc = scene_factory(coating={"p_crit": "4 GPa"})
    paper = Dynamic(sc).solve(0.01)
    fast, _ = _dyn(scene_factory, 0.01, sliding_time="100 us")
    assert fast.cof == pytest.approx(paper.cof, rel=0.02)
    assert fast.n_contacts == pytest.approx(paper.n_contacts, rel=0.02)
