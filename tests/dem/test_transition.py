"""F_trans by bisection: bracketed to its tolerance and near the series model's closed form."""
import pytest

from dem_ref.quasistatic import QuasiStatic
from dem_ref.transition import RTOL, transition_load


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
