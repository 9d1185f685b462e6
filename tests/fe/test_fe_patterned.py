"""Patterned scenes through the continuum model: per-bump post-processing (docs/model.md section 4).

The paper's hexagonal lattice (p = 3 um, R = 5 um) under the 5 mm slider at 1 mN, on
coarse meshes of the mesher (P1, 2 elements per predicted microcontact radius, a block
of 20 contact radii): the assertions hold at any resolution.

- Conservation: the caps carry the whole load (the flat top, 0.23 um below the apexes,
  stays open at 1 mN), so the full-bump forces times their copies in the full model sum
  to F_N; both are the same facet integrals split by tags, hence 1e-9.
- Mirror images: in the full model the six nearest neighbours of the central bump are
  images under the lattice's 60-degree rotations and mirrors; their forces agree to the
  discretisation error of the unstructured mesh (stated tolerance, measured below). On the
  square lattice the neighbours at (p, 0) and (0, p) are images under its 90-degree rotation.
"""
import numpy as np
import pytest
from fe_cases import load_mesh, patterned_scene, run

F = 1e-3
MIRROR_TOL = 0.05


@pytest.fixture(scope="module")
def quarter(tmp_path_factory):
    sc = patterned_scene()
    return run(sc, *load_mesh(sc, tmp_path_factory.mktemp("q")), F)


def test_per_bump_forces_sum_to_the_normal_force(quarter):
    model, state, _ = quarter
    b = state["bumps"]
    assert model.post.symmetry == "quarter"
    touching = b["force"] > 0
    assert touching.sum() >= 3, "1 mN touches the central bump and at least two rings"
    assert set(np.unique(b["images"][touching])) <= {1.0, 2.0, 4.0}
    total = float(np.sum(b["images"] * b["force"]))
    assert total == pytest.approx(state["normal_force"], rel=1e-9)
    assert state["normal_force"] == pytest.approx(F, rel=1e-4)


@pytest.mark.slow
def test_square_lattice_caps_carry_the_load_and_its_rotation_images_agree(tmp_path):
    """(about 20 s) The square lattice ([pattern] lattice = "square") through the mesher and the FE, quarter
    model at 1 mN: the full-bump forces times their copies sum to F_N (1e-9, as above), and the
    neighbours at (p, 0) and (0, p), images under the square's 90-degree rotation but meshed
    apart, agree to MIRROR_TOL (measured 3.7 % on this coarse P1 mesh)."""
    sc = patterned_scene(pattern={"lattice": "square"})
    model, state, _ = run(sc, *load_mesh(sc, tmp_path), F)
    b = state["bumps"]
    assert model.post.symmetry == "quarter"
    assert float(np.sum(b["images"] * b["force"])) == pytest.approx(state["normal_force"], rel=1e-9)
    assert state["normal_force"] == pytest.approx(F, rel=1e-4)
    p = sc.pattern.pitch
    pair = [int(np.argmin(np.hypot(b["x"] - dx, b["y"] - dy))) for dx, dy in ((p, 0.0), (0.0, p))]
    f = b["force"][pair]
    assert np.hypot(b["x"][pair[0]] - p, b["y"][pair[0]]) < 1e-9 * p and f.min() > 0
    assert abs(f[0] / f[1] - 1) < MIRROR_TOL


@pytest.mark.slow
def test_mirror_bumps_carry_equal_forces(tmp_path):
    """Full model, 55k P1 DOFs (about 2 min); measured spread 2.4 %."""
    sc = patterned_scene(mesh=dict(symmetry="none"))
    _model, state, _ = run(sc, *load_mesh(sc, tmp_path), F)
    b = state["bumps"]
    r = np.hypot(b["x"], b["y"])
    ring = np.isclose(r, 3e-6, rtol=1e-6)
    assert ring.sum() == 6
    f = b["force"][ring]
    print("ring forces", f, "spread", np.ptp(f) / f.mean())
    assert np.ptp(f) / f.mean() < MIRROR_TOL
    assert float(np.sum(b["images"] * b["force"])) == pytest.approx(state["normal_force"], rel=1e-9)



@pytest.mark.slow
def test_per_bump_peak_pressure_converges_over_three_levels(tmp_path):
    """The paper's pattern at 0.1 mN, P2, three levels (1 element per predicted microcontact
    radius at each apex, sizes growing by 1.0 per unit distance, every size halved per level;
    block 20 contact radii: the far field is the same at every level, so it cancels from the
    differences). The central bump decides F_trans: its force, and with it pmax (Hertz of
    the force), must converge with an observed order >= 1 (its change shrinks at least
    twofold per level), and at the finest level the field's own moment estimate must agree
    with pmax within 1 % (the 1 mN validation measured 0.1-0.25 % at 2 elements per radius)."""
    from continuum.studies.convergence import observed_order
    sc = patterned_scene(continuum=dict(element_order=2, method="fe"), load=1e-4,
                         mesh=dict(apex_size=1.0, growth=1.0, far_size=0.2))
    centre = []
    for level in (0, 1, 2):
        _m, state, _ = run(sc, *load_mesh(sc, tmp_path / f"l{level}", level=level), 1e-4)
        b = state["bumps"]
        k = int(np.argmin(np.hypot(b["x"], b["y"])))
        centre.append((b["force"][k], b["pmax"][k], b["pmax_moment"][k]))
    print("centre bump (force, pmax, pmax_moment) per level", centre)
    f = [c[0] for c in centre]
    assert observed_order(*f) >= 1.0
    assert abs(centre[2][2] / centre[2][1] - 1) < 0.01
