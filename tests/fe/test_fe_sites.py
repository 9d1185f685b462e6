"""Listed sites through the dolfinx FE (docs/model.md section 1, "Bumps of their own"): a
vacancy at the centre of the hex lattice moves its load to its neighbours and the total is
kept, as in the reductions and the boundary elements (tests/dem/test_sites.py,
tests/bem/test_bem.py). The coarse P1 test mesh (tests/fe_cases.py), 1 mN; the sites model is
the full block (no mirror is assumed for listed sites), the lattice's a quarter."""
import math

import numpy as np
import pytest
from fe_cases import load_mesh, patterned_scene, run

from dem_ref.halfspace import HalfSpace
from dem_ref.lattice import lattice_sites

F, P = 1e-3, 3e-6


def _bumps(scene, out):
    _model, state, _ = run(scene, *load_mesh(scene, out), F)
    return state["bumps"], state


@pytest.mark.slow      # two FE points, 90 s
def test_a_vacancy_moves_its_load_to_its_neighbours_in_the_fe(tmp_path):
    xy = lattice_sites(P, 0.0, "hex", -60e-6, 60e-6, -60e-6, 60e-6)[1]
    rows = [f"{x * 1e6:.6f}, {y * 1e6:.6f}" for x, y in xy if math.hypot(x, y) > 1e-9]
    (tmp_path / "vac.csv").write_text("\n".join(["x [um], y [um]"] + rows) + "\n")
    vac = patterned_scene(pattern={"lattice": "sites", "sites": str(tmp_path / "vac.csv")})
    b, state = _bumps(vac, tmp_path / "vac")
    full, _ = _bumps(patterned_scene(), tmp_path / "full")
    r = np.hypot(b["x"], b["y"])
    ring = np.isclose(r, P, rtol=1e-6)
    full_ring = np.isclose(np.hypot(full["x"], full["y"]), P, rtol=1e-6)
    total = float(np.sum(b["force"] * b["images"]))
    gain = b["force"][ring] / full["force"][full_ring].mean() - 1
    spread = np.ptp(b["force"][ring]) / b["force"][ring].mean()
    hs = [HalfSpace(sc).solve_at(F, 0.0, 0.0) for sc in (vac, patterned_scene())]
    hs_ring = [st["force"][np.isclose(np.hypot(*st["site"].T), P, rtol=1e-6)] for st in hs]
    hs_gain = hs_ring[0].mean() / hs_ring[1].mean() - 1
    print(f"vacancy FE: total {total:.6e} N, ring gain {100 * gain.min():.2f}-{100 * gain.max():.2f} % "
          f"(half-space reduction {100 * hs_gain:.2f} %), spread {100 * spread:.2f} %")
    # no cap at the centre; the six neighbours at p carry the load the centre carried
    assert r.min() > 0.99 * P and ring.sum() == 6 and gain.min() > 0
    # the total is the target within the load balance's tolerance (1e-4, measured 6e-5)
    assert total == pytest.approx(F, rel=1e-4)
    # their gain is the half-space reduction's within 2 points (measured FE 7.7-9.3 %, mean
    # 8.5 %, against 7.25 %): a gain is the difference of two forces on the coarse P1 mesh,
    # whose per-bump forces are a few % off (the six ring forces spread 1.4 % here)
    assert abs(gain.mean() - hs_gain) < 0.02
