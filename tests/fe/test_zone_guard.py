"""The contact-zone guard (continuum.studies.zone_guard): the continuum's contact must stay inside the
meshed zone, or the zone is re-planned larger and the point solved again.

- Geometry (no solve): the edge bumps of a planned zone are exactly the meshed bumps with a
  lattice neighbour outside it, i.e. the outer ring; with the slider between two bumps
  (slider_x = p/2) the zone is centred there.
- A solve (coarse P1 patterned scene, 1 mN, the paper's lattice): with the default safety
  factor (1.5) the contact stays inside and nothing is re-planned; with safety_factor 1.0 the
  zone ends at the predicted contact radius, so its outer ring (bumps the continuum loads) is
  the edge: the guard re-plans, and the point ends with the default scene's contact set.
"""
import math

import numpy as np
import pytest
from fe_cases import patterned_scene


def _summary(scene):
    """A mesher-like summary (rules, bumps) from the plan alone (no Gmsh)."""
    from meshes.plan import plan
    pl = plan(scene)
    c = pl.caps
    bumps = [dict(id=int(k), x=float(x), y=float(y)) for k, (x, y) in zip(c.ids, c.xy)]
    return dict(rules=pl.rules, bumps=bumps)


@pytest.mark.parametrize("slider_x", [0.0, 1.5e-6])
def test_edge_bumps_are_the_outer_ring_of_the_zone(slider_x):
    from continuum.studies import zone_guard
    sc = patterned_scene(continuum=dict(slider_x=slider_x))
    s = _summary(sc)
    edge = zone_guard.edge_mask(s, sc.pattern)
    xy = np.array([[b["x"], b["y"]] for b in s["bumps"]])
    r = np.hypot(xy[:, 0] - slider_x, xy[:, 1])
    r_zone, p = s["rules"]["zone_radius"], sc.pattern.pitch
    assert s["rules"]["symmetry"] == "quarter"
    assert edge.any() and not edge.all()
    # a neighbour lies at most p farther out: edge bumps sit within p of the zone's edge,
    # and the bumps nearer the slider than r_zone - p are never edge bumps
    assert r[edge].min() > r_zone - p
    assert not edge[r <= r_zone - p].any()
    assert r.max() <= r_zone * (1 + 1e-9)


def test_slider_between_bumps_centres_the_quarter_model():
    """slider_x = p/2: the plane x = p/2 mirrors the lattice, so the quarter model is cut
    there; the site (p, 0) (image of the origin) is halved by y = 0 only, the site
    (p/2, p sqrt(3)/2) by x = p/2 only, the origin lies outside. slider_x = p/3 is no
    mirror: the half model."""
    from meshes.plan import plan, symmetry
    p = 3e-6
    pl = plan(patterned_scene(continuum=dict(slider_x=p / 2)))
    assert pl.symmetry == "quarter" and pl.box_lo[0] == pytest.approx(p / 2)
    c = pl.caps
    frac = {(round(2 * x / p), round(2 * y / (p * math.sqrt(3)))): f for (x, y), f in zip(c.xy, c.fraction)}
    assert frac[(2, 0)] == pytest.approx(0.5)
    assert frac[(1, 1)] == pytest.approx(0.5)
    assert (0, 0) not in frac
    sym, why = symmetry(patterned_scene(continuum=dict(slider_x=p / 3)), 0.0, p / 3)
    assert sym == "half" and "not a mirror" in why


def _contact_set(results):
    arr = np.load(results["points"][0]["arrays"].replace("points/", str(results["_dir"]) + "/points/"))
    return set(int(k) for k, f in zip(arr["ids"], arr["force"]) if f > 0)


@pytest.fixture(scope="module")
def guarded_runs(tmp_path_factory):
    from continuum.studies.fe import run_fe
    out = {}
    for name, safety in (("default", 1.5), ("small", 1.0)):
        d = tmp_path_factory.mktemp(name)
        res = run_fe(patterned_scene(mesh=dict(safety_factor=safety)), d, progress=False, fields=False)
        res["_dir"] = d
        out[name] = res
    return out


def test_default_zone_is_not_replanned(guarded_runs):
    p = guarded_runs["default"]["points"][0]
    assert p["zone_replans"] == 0
    g = p["zone_guard"][0]
    assert g["ok"] and g["edge_touching"] == [] and g["edge_force_max"] == 0.0
    assert g["contact_reach"] < g["zone_radius"] - 3e-6


def test_small_safety_factor_is_replanned_to_the_default_contact_set(guarded_runs):
    small, default = guarded_runs["small"], guarded_runs["default"]
    p = small["points"][0]
    assert p["zone_replans"] >= 1
    first = p["zone_guard"][0]
    assert not first["ok"] and first["edge_touching"], first
    assert first["safety_factor"] == pytest.approx(1.0)
    assert p["zone_guard"][-1]["ok"]
    assert _contact_set(small) == _contact_set(default)
    assert p["n_contacts"] == default["points"][0]["n_contacts"]
    assert math.isclose(p["normal_load"], 1e-3, rel_tol=1e-4)
