"""[mesh] contact_refinement through the continuum (meshes/plan.py, docs/meshes.md): the mesh
refined where the contact is must move the per-bump forces towards the uniformly refined
mesh's, not shift load onto the refined caps (one refined apex alone drew +1.9 % of its
force against the uniform level's +0.67 %, docs/validation.md).

The paper's pattern at 1 mN on the coarse P1 test mesh (tests/fe_cases.py), quarter model.
"""
import numpy as np
import pytest
from fe_cases import load_mesh, patterned_scene, run

F = 1e-3


def _forces(scene, out, level=0):
    _model, state, _ = run(scene, *load_mesh(scene, out, level=level), F)
    b = state["bumps"]
    return {int(i): float(f) for i, f in zip(b["ids"], b["force"])}, state


@pytest.mark.slow
def test_contact_refinement_moves_bump_forces_towards_level_1(tmp_path):
    sc = patterned_scene()
    f0, s0 = _forces(sc, tmp_path / "l0")
    fc, sc1 = _forces(sc.replace({"mesh.contact_refinement": 1}), tmp_path / "c1")
    f1, s1 = _forces(sc, tmp_path / "l1", level=1)
    ids = sorted(set(f0) | set(fc) | set(f1))
    a, c, b = (np.array([f.get(i, 0.0) for i in ids]) for f in (f0, fc, f1))
    top = b.max()
    off_0, off_c = np.abs(a - b).max() / top, np.abs(c - b).max() / top
    print(f"max |f - f_level1| / largest: level 0 {off_0:.4%}, contact-refined {off_c:.4%}")
    # closer to level 1 than level 0 is, in the largest and in the RMS change: a shift of
    # load onto the refined caps would push their forces past level 1's
    assert off_c < off_0
    assert np.sqrt(np.mean((c - b) ** 2)) < np.sqrt(np.mean((a - b) ** 2))
    # the contact set is the same on the three meshes
    assert ((a > 0) == (b > 0)).all() and ((c > 0) == (b > 0)).all()
