"""The multigrid hierarchy kept across Newton solves (continuum/fe/newton.py, RetryingKsp).

A solve whose contact set differs much from the one the hierarchy was built on (the slider
pressed 4x deeper at once, no predictor: the contact radius doubles) must still converge,
rebuilding the hierarchy, and give the state a fresh solver gives at the same approach
(indentation control, its own hierarchies). Both solve the same equations to the Newton
tolerances (residual 1e-10 of F_N; the forces then agree to 1.6e-8 measured), checked at
the issue's 1e-6 for results unchanged on a normal point.
"""
import pytest
from fe_cases import hertz_scene, load_mesh

from continuum.studies.fe import resolve_slide

F = 1e-3


def _scene(tmp_path, **cont):
    sc = resolve_slide(hertz_scene(dict(dict(element_order=1, sliding="no"), **cont)).replace({
        "load.normal_load": (F,), "mesh.flat_size": 0.4, "mesh.growth": 0.3,
        "mesh.block_width": 100.0, "mesh.block_depth": 100.0, "mesh.far_size": 0.3}))
    return sc, load_mesh(sc, tmp_path)


def test_a_large_contact_change_rebuilds_the_hierarchy_and_converges(tmp_path):
    from continuum.fe.model import FeModel
    sc, mesh = _scene(tmp_path / "m")
    model = FeModel(sc, *mesh)
    model.normal(F)
    snes = model.snes("normal")
    before, d = snes.rebuilds, float(model.pb.slider.approach.value)
    model.pb.slider.approach.value = 4.0 * d
    stats = model._solve("normal")
    assert stats.converged
    assert snes.rebuilds > before           # the kept hierarchy did not serve; recorded
    f_kept = model.post.normal_force()
    model.destroy()

    sc2 = sc.replace({"continuum.control": "indentation", "continuum.indentation": 4.0 * d})
    fresh = FeModel(sc2, *mesh)
    f_fresh = fresh.normal(F)["normal_force"]
    fresh.destroy()
    assert f_kept == pytest.approx(f_fresh, rel=1e-6)
    assert f_kept > 4.0 * F                 # the contact grew (Hertz: 8 F at 4 d)
