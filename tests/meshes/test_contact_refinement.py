"""[mesh] contact_refinement (meshes/sizes.py, plan.py): level L + c where the contact is,
level L elsewhere, graded between. The size field against its formula written out here for
one source, Gmsh's scalar path against the vector one, and the built mesh measured from the
.msh nodes (meshio): apex edges halved at the touching caps, not at the far ones.
"""
import numpy as np
import pytest

import meshio

from meshes.build import build_mesh
from meshes.plan import CONTACT_REACH, plan
from meshes.sizes import SizeField

SMALL = dict(load={"normal_load": "0.3 mN"}, mesh={"safety_factor": 2.0})   # 19 caps, 7 touching
H, RHO, G, H_FAR = 1.0, 2.0, 0.5, 50.0


def _one_source(s, r):
    return SizeField([[0.0, 0.0, 0.0]], [H], [RHO], G, H_FAR, 0, refine=dict(scale=[s], radius=[r]))


def test_one_refined_source_is_level_l_plus_c_out_to_its_reach_then_graded():
    """h(d) = s (H + G max(0, min(d, r) - RHO)) + G max(0, d - r), capped at H_FAR: the
    plain source times s out to r, beyond it the plain source's slope shifted down by the
    constant (1 - s)(H + G (r - RHO))."""
    d = np.linspace(0.0, 120.0, 241)
    x = np.column_stack([d, np.zeros_like(d), np.zeros_like(d)])
    plain, fine = _one_source(1.0, 0.0)(x), _one_source(0.25, 10.0)(x)
    np.testing.assert_allclose(plain, np.minimum(H + G * np.maximum(0.0, d - RHO), H_FAR), rtol=1e-14)
    inside, beyond = d <= 10.0, (d > 10.0) & (plain < H_FAR)
    np.testing.assert_allclose(fine[inside], 0.25 * plain[inside], rtol=1e-14)
    shift = 0.75 * (H + G * (10.0 - RHO))
    np.testing.assert_allclose(fine[beyond], np.minimum(plain[beyond] - shift, H_FAR), rtol=1e-14)
    # graded: no jump anywhere (slope at most G)
    assert np.max(np.abs(np.diff(fine)) / np.diff(d)) <= G * (1 + 1e-12)


def test_gmshs_scalar_path_equals_the_vector_one_with_refined_sources():
    """SizeField.at (Gmsh's callback, binned sources and a lower bound for the rest) must
    give exactly __call__'s minimum over every source, here with half of 40 sources refined."""
    rng = np.random.default_rng(4)
    pts = np.column_stack([rng.uniform(-20, 20, (40, 2)), rng.uniform(0, 0.5, 40)])
    h = rng.uniform(0.2, 1.0, 40)
    refine = dict(scale=np.where(np.arange(40) % 2 == 0, 0.25, 1.0), radius=rng.uniform(0.0, 4.0, 40))
    f = SizeField(pts, h, 1.2 * h, G, H_FAR, 1, refine=refine)
    x = np.column_stack([rng.uniform(-60, 60, (400, 2)), rng.uniform(-40, 0.5, 400)])
    np.testing.assert_allclose([f.at(*p) for p in x], f(x), rtol=1e-13)


def test_the_plan_refines_the_touching_caps_only(scene_factory):
    sc = scene_factory(load={"normal_load": "1 mN"})
    base, fine = plan(sc, 0), plan(sc.replace({"mesh.contact_refinement": 1}), 0)
    c = fine.caps
    # the rule recomputed: the caps either reduction puts in contact
    near = c.force > 0
    assert near.any() and not near.all(), "the case must have caps on both sides of the rule"
    np.testing.assert_array_equal(near, c.touching)
    apex = np.column_stack([c.xy, c.height])
    ratio = fine.sizes(apex) / base.sizes(apex)
    np.testing.assert_allclose(ratio[near], 0.5, rtol=1e-12)
    np.testing.assert_allclose(ratio[~near], 1.0, rtol=1e-12)
    # beyond CONTACT_REACH a_k of every refined apex the sizes are level 0's again within
    # the graded shift; far away (100 contact radii) they are equal to 0.5 %
    far = np.array([[100 * fine.rules["contact_radius"], 0.0, -10 * fine.rules["contact_radius"]]])
    assert fine.sizes(far)[0] == pytest.approx(base.sizes(far)[0], rel=5e-3)
    assert fine.rules["bumps_contact_refined"] == int(near.sum())
    level_1 = plan(sc.replace({"mesh.max_nodes": 10 ** 6}), 1)
    assert base.estimated_nodes < fine.estimated_nodes < level_1.estimated_nodes
    assert CONTACT_REACH * c.a_micro.max() < sc.pattern.pitch / 2   # the reach stays on its own cap


def _apex_edge(x, tri, apex):
    """Mean edge length [m] of the surface triangles at the node nearest ``apex``."""
    n = np.argmin(np.linalg.norm(x - apex, axis=1))
    around = tri[(tri == n).any(axis=1)]
    return np.mean(np.linalg.norm(x[around] - x[np.roll(around, 1, axis=1)], axis=2))


def test_the_built_mesh_halves_the_apex_edges_where_the_contact_is(tmp_path, scene_factory):
    """Each cap's apex edges of the contact-refined mesh over level 0's size at that apex:
    about 1/2 at the touching caps, about 1 at the others."""
    sc = scene_factory(**SMALL)
    fine = sc.replace({"mesh.contact_refinement": 1})
    res = build_mesh(fine, 0, tmp_path, render=False)
    pl, base = plan(fine, 0), plan(sc, 0)
    c = pl.caps
    refined = pl.sizes.s < 1.0
    assert refined.any() and not refined.all(), "the case must have caps on both sides of the rule"
    m = meshio.read(res.msh_path)
    apex = np.column_stack([c.xy, c.height])
    ratio = np.array([_apex_edge(m.points, m.cells_dict["triangle"], p) for p in apex]) / base.sizes(apex)
    # Gmsh's edges at an apex relative to the field's size there: the same factor (~1.2-1.4)
    # on both kinds of cap; their ratio is the refinement, within the level test's 25 %
    assert np.mean(ratio[refined]) / np.mean(ratio[~refined]) == pytest.approx(0.5, abs=0.12)
    s = res.summary
    assert s["inverted"] == 0 and s["quality_min"] > 0.1
    assert 1 / 1.6 < s["nodes"] / s["rules"]["estimated_nodes"] < 1.6
