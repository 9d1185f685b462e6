"""The fast solver path against the former one on the same meshes (docs/continuum.md, "Solver").

The former path: the whole Jacobian form assembled each iteration, a new multigrid
hierarchy at each Newton solve, the normal loading from u = 0 with the backtracking line
search, Krylov tolerance 1e-5. The fast one (the defaults): the block stiffness assembled
once plus the contact terms, the hierarchy kept across solves, the start from the
reduction's Hertz pressures and the energy line search, 1e-4. Both solve the same
discrete equations to the same Newton tolerances, so their states agree to those: the
load tolerance is tightened to 1e-9 here (at the default 1e-4 each path's load balance
stops at its own point inside the band, and P_max follows F^(1/3)), leaving the Newton
residual tolerances (1e-10 of F_N) as the difference; the issue's gate is 1e-6 relative
(normal) and 1e-5 (sliding). Constant mu for the slide, so the COF depends only on the
converged slide states (a lagged mu's fixed point stops at a tolerance of its own).
"""
import pytest
from fe_cases import hertz_scene, load_mesh, patterned_scene, run, solve_flat

F = 1e-3
FORMER = dict(jacobian="full", pc_reuse="solve", normal_start="zero", normal_line_search="bt", ksp_rtol=1e-5)
TIGHT = dict(load_tolerance=1e-9)


def _cof(state):
    return (state["friction_force"] - state["friction_force_normal_part"]) / state["normal_force"]


def _compare(new, old, rel, keys=("normal_force", "pmax_max", "contact_area")):
    print({k: new[k] / old[k] - 1 for k in keys})
    for key in keys:
        assert new[key] == pytest.approx(old[key], rel=rel), key


@pytest.mark.parametrize("sliding", ["no", "yes"])
def test_flat_hertz_same_state_on_both_paths(tmp_path, sliding):
    states = {}
    for name, extra in (("new", {}), ("old", FORMER)):
        sc = hertz_scene(dict(TIGHT, sliding=sliding, element_order=2 if sliding == "no" else 1, **extra),
                         coating=dict(mu_low=0.3, mu_high=0.3))
        model, state, _curve = solve_flat(tmp_path / name, sc, F, n_a=2.5, width=300)
        states[name] = state
        model.destroy()
    rel = 1e-6 if sliding == "no" else 1e-5
    _compare(states["new"], states["old"], rel)
    if sliding == "yes":
        print("cof", _cof(states["new"]) / _cof(states["old"]) - 1)
        assert _cof(states["new"]) == pytest.approx(_cof(states["old"]), rel=1e-5)


def _patterned(tmp_path, extra, sliding):
    sc = patterned_scene(continuum=dict(TIGHT, sliding=sliding, **extra),
                         coating=dict(mu_low=0.3, mu_high=0.3))
    if sliding == "yes":
        from continuum.studies.fe import resolve_slide
        sc = resolve_slide(sc)
    model, state, _curve = run(sc, *load_mesh(sc, tmp_path), F)
    model.destroy()
    return state


def test_patterned_normal_same_state_on_both_paths(tmp_path):
    new = _patterned(tmp_path / "new", {}, "no")
    old = _patterned(tmp_path / "old", FORMER, "no")
    _compare(new, old, 1e-6)
    # bump by bump: each force within 1e-6 of the largest
    scale = old["bumps"]["force"].max()
    assert abs(new["bumps"]["force"] - old["bumps"]["force"]).max() <= 1e-6 * scale


@pytest.mark.slow
def test_patterned_sliding_same_state_on_both_paths(tmp_path):
    new = _patterned(tmp_path / "new", {}, "yes")
    old = _patterned(tmp_path / "old", FORMER, "yes")
    _compare(new, old, 1e-5)
    assert _cof(new) == pytest.approx(_cof(old), rel=1e-5)
