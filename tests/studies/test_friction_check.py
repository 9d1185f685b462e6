"""The friction check (continuum/studies/friction_check.py) on a continuum stand-in whose answer is known.

The stand-in "continuum" point is the tethered reduction's own contact set at 2 mN written in
the continuum's per-bump format (ids, x, y, force, pmax, images 1), with P_crit put between
the first and the second ring of peak pressures. Then:
- the per-bump rule on those contacts is the reduction's own per-bump COF at that position
  (the same contacts and rule: to round-off);
- the pointwise rule switches less load than the per-bump one (only the part above P_crit);
- scaling every P_max by 1 -/+ 1 % brackets each rule's COF, and the knife-edge count is the
  number of contacts within 1 % of P_crit.
"""
import numpy as np
import pytest

from continuum.scene import from_dict
from continuum.studies.friction_check import friction_rows, knife_edge
from dem_ref.quasistatic import QuasiStatic

F = 2e-3


@pytest.fixture(scope="module")
def case():
    sc = from_dict({"load": {"normal_load": [F]}, "continuum": {"sliding": "no"},
                    "coating": {"friction_rule": "per_bump"}})
    st = QuasiStatic(sc).solve_at(F, 0.0, 0.0)
    levels = np.unique(np.round(st["pmax"], -6))[::-1]
    p_crit = float(0.5 * (levels[1] + levels[2]))          # between the first two rings below the top
    sc = sc.replace({"coating.p_crit": p_crit})
    st = QuasiStatic(sc).solve_at(F, 0.0, 0.0)
    arr = dict(ids=st["ids"], x=st["site"][:, 0], y=st["site"][:, 1], force=st["force"],
               pmax=st["pmax"], images=np.ones(len(st["ids"])))
    point = dict(normal_load=F, method="bem", cof=float("nan"))
    solvers = {r: QuasiStatic(sc.replace({"coating.friction_rule": r})) for r in ("per_bump", "pointwise")}
    return sc, st, friction_rows(sc, [point], [arr], {"tethered": solvers})[0]


def test_per_bump_rule_on_the_reductions_contacts_is_its_own_cof(case):
    sc, st, row = case
    assert row["cof"] is None and row["method"] == "bem"
    red = row["reductions"]["tethered"]
    assert row["rules"]["per_bump"][0] == pytest.approx(red["per_bump"]["cof_at_position"], rel=1e-12)
    # the reduction under the pointwise rule is the Hertz share on its own contacts, its
    # equilibrium solved with those mu (the tilt moves its forces by ~1e-4)
    assert row["rules"]["pointwise"][0] == pytest.approx(red["pointwise"]["cof_at_position"], rel=1e-3)
    assert row["switched"] == red["switched"] == int(np.sum(st["pmax"] >= sc.coating.p_crit)) > 1


def test_pointwise_switches_less_and_the_sensitivity_brackets_both_rules(case):
    sc, _st, row = case
    c = sc.coating
    pb, pw = row["rules"]["per_bump"], row["rules"]["pointwise"]
    assert c.mu_low < pw[0] < pb[0] < c.mu_high
    for cof, lo, hi in (pb, pw):
        assert lo <= cof <= hi
    assert pw[1] < pw[0] < pw[2]             # pointwise: smooth in P_max
    n, margin = knife_edge(np.array([1.0, 1.009, 0.995, 1.2]) * 2e9, 2e9)
    assert n == 3 and margin == pytest.approx(0.0)
