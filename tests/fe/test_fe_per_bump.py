"""The per-bump friction rule of the continuum model ([coating] friction_rule =
"per_bump", docs/model.md section 4): each bump's mu is the DEM's rule
(dem_ref.coating.friction_coefficient) on that bump's FE peak pressure, set as a DG0
field and iterated to a fixed point per sliding increment (continuum/fe/model.py).

References, independent of the FE:
- the DEM's step mu(P_max) = mu_low if P_max < P_crit else mu_high, applied to each
  bump's FE peak pressure;
- full sliding of a Coulomb contact: every point's tangential traction is mu_i p, so
  F_t = sum_i mu_i f_i images_i (f_i the full-bump normal force, images_i its copies in
  the full model). Tolerance: the regularised law |t_T| = mu p |s| / sqrt(|s|^2 + eps^2)
  falls short of mu p by (eps / |s|)^2 / 2 (< 5e-3 only at |s| < 10 eps, which carries
  less than 1 - slip_fraction <= 1e-3 of the load), and the slip direction leaves x by
  the substrate's lateral displacement; 2e-3 of F_t covers both.
- a flat Hertz contact has one "bump" (its peak pressure p0): p_crit below p0 gives
  COF = mu_high, above p0 mu_low, within the Coulomb regularisation (1e-3).
"""
import numpy as np
import pytest
from fe_cases import hertz_reference, hertz_scene, load_mesh, patterned_scene, solve_flat

from dem_ref.coating import friction_coefficient

F = 1e-3
MU_LOW, MU_HIGH = 0.01, 0.5
SUM_TOL = 2e-3


def _cof(state):
    return (state["friction_force"] - state["friction_force_normal_part"]) / state["normal_force"]


@pytest.mark.parametrize("ratio, mu", [(0.5, MU_HIGH), (1.5, MU_LOW)])
def test_flat_hertz_per_bump_cof(tmp_path, ratio, mu):
    """P1, 2.5 elements across a (the COF of full sliding at constant mu does not depend on
    the resolution); p_crit = ratio x the Hertz p0, far from the FE's peak pressure (P1:
    1.03 / 1.02 p0). Measured COF 0.499985 and 0.0099999, 3 s each."""
    _a, p0, _d = hertz_reference(hertz_scene(), F)
    sc = hertz_scene(dict(element_order=1),
                     coating=dict(mu_low=MU_LOW, mu_high=MU_HIGH, p_crit=ratio * p0, friction_rule="per_bump"))
    model, state, _ = solve_flat(tmp_path / "m", sc, F, n_a=2.5, width=300)
    print("ratio", ratio, "cof", _cof(state), "pmax/p0", state["pmax_max"] / p0, model.counters)
    assert state["slip_fraction"] > 0.999
    assert _cof(state) == pytest.approx(mu, rel=1e-3)


def _split_pcrit(pmax):
    """A p_crit [Pa] in the widest relative gap between the touching bumps' peak pressures."""
    p = np.sort(np.unique(np.round(pmax[pmax > 0], -3)))
    assert len(p) >= 2, "need bumps with different peak pressures"
    gaps = p[1:] / p[:-1]
    k = int(np.argmax(gaps))
    return float(np.sqrt(p[k] * p[k + 1])), float(gaps[k])


@pytest.mark.slow
def test_per_bump_mu_and_friction_sum_on_a_patterned_scene(tmp_path):
    """Coarse P1 patterned scene (the paper's lattice, 1 mN, half model for sliding).
    p_crit is put between the bumps' FE peak pressures of the normal state (the widest
    relative gap), so the central bumps switch to mu_high and the outer ones stay at
    mu_low; then full sliding. Measured (1 min 45 s): p_crit 0.61 GPa in a gap of 2.5x,
    18 bumps touching in the half model, 12 at mu_high, 6 at mu_low; F_t / sum - 1 =
    -1.2e-4, slip fraction 0.999994; 15 solves, 118 Newton, 0 mu re-solves (no bump near
    p_crit)."""
    from continuum.fe.model import FeModel
    from continuum.studies.fe import resolve_slide
    sc = resolve_slide(patterned_scene(dict(sliding="yes"),
                                       coating=dict(mu_low=MU_LOW, mu_high=MU_HIGH, friction_rule="per_bump")))
    mesh, ft, summary = load_mesh(sc, tmp_path)
    model = FeModel(sc, mesh, ft, summary)
    normal = model.normal(F)
    pc, gap = _split_pcrit(normal["bumps"]["pmax"])
    # the coating's p_crit is read by the per-bump rule at run time (model._bump_mu)
    model.scene = sc.replace({"coating.p_crit": pc})
    state, _curve, _ = model.slide(F, normal)
    b = state["bumps"]
    touching = b["force"] > 0
    mu_fe = np.array([np.unique(model.pb.mu_cell.x.array[:len(model.post.cell_bump)]
                                [model.post.cell_bump == k]) for k in range(len(b["ids"]))],
                     dtype=object)
    assert all(len(m) == 1 for m in mu_fe), "a bump's cells carry one mu"
    mu_fe = np.array([m[0] for m in mu_fe])
    mu_ref = friction_coefficient(b["pmax"], MU_LOW, MU_HIGH, pc)
    high = touching & (mu_ref == MU_HIGH)
    low = touching & (mu_ref == MU_LOW)
    ft_sum = float(np.sum(mu_fe * b["force"] * b["images"]))
    ft = state["friction_force"] - state["friction_force_normal_part"]
    print("p_crit", pc, "gap", gap, "touching", touching.sum(), "high", high.sum(), "low", low.sum(),
          "F_t", ft, "sum", ft_sum, "rel", ft / ft_sum - 1, "slip", state["slip_fraction"],
          model.counters)
    assert high.sum() >= 1 and low.sum() >= 1, "p_crit must split the touching bumps"
    np.testing.assert_array_equal(mu_fe, mu_ref)
    assert state["slip_fraction"] > 0.999
    assert ft == pytest.approx(ft_sum, rel=SUM_TOL)
