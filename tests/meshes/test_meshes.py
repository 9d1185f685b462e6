"""The mesher against the scene it meshes: geometry measured from the written .msh nodes
(read back with meshio, independently of the code that wrote it), the contact-zone rule
recomputed here from the quasi-static reduction, refinement, determinism, bad input.
"""
import math

import numpy as np
import pytest

import meshio

from dem_ref.halfspace import HalfSpace
from dem_ref.lattice import Bumps, cap_height
from dem_ref.quasistatic import QuasiStatic
from meshes import tags
from meshes.build import QUALITY_FLOOR, build_mesh, content_hash
from meshes.plan import MeshError, plan

SMALL = dict(load={"normal_load": "0.3 mN"}, mesh={"safety_factor": 1.2})


def _read(res):
    """Points [m] and per-tag triangle node sets of a written mesh, via meshio."""
    m = meshio.read(res.msh_path)
    phys = m.cell_data_dict["gmsh:physical"]
    tri = m.cells_dict["triangle"]
    return m.points, tri, phys["triangle"], m.cells_dict["tetra"]


@pytest.fixture(scope="module")
def scatter_mesh(tmp_path_factory):
    """A full (unsymmetric) model: 50 nm height scatter breaks the mirror symmetries."""
    from continuum.scene import from_dict
    sc = from_dict(dict(SMALL, pattern={"height_scatter": "50 nm", "seed": 3}), name="scatter")
    return sc, build_mesh(sc, 0, tmp_path_factory.mktemp("scatter"), render=False)


@pytest.fixture(scope="module")
def levels(tmp_path_factory):
    """The small symmetric scene at levels 0 and 1."""
    from continuum.scene import from_dict
    sc = from_dict(SMALL, name="small")
    return sc, [build_mesh(sc, lv, tmp_path_factory.mktemp(f"l{lv}"), render=lv == 0)
                for lv in (0, 1)]


def _fit_sphere(p):
    """Least-squares sphere |x - c|^2 = R^2 through points p (n, 3): (centre, R)."""
    a = np.column_stack([2 * p, np.ones(len(p))])
    b = np.sum(p * p, axis=1)
    sol, *_ = np.linalg.lstsq(a, b, rcond=None)
    c = sol[:3]
    return c, math.sqrt(sol[3] + c @ c)


def test_caps_apex_radius_and_height_scatter_match_the_dem(scatter_mesh):
    sc, res = scatter_mesh
    x, tri, tri_tag, _ = _read(res)
    s = res.summary
    assert s["symmetry"] == "none"
    h0 = cap_height(sc.pattern.bump_radius, s["cap_base_radius"])
    # the DEM's bumps around the origin, by id (the shared lattice function)
    r = 4 * s["rules"]["zone_radius"]
    dem = Bumps(sc.pattern, -r, r, -r, r)
    dz_of = dict(zip(dem.ids.tolist(), dem.dz.tolist()))
    bump_tags = sorted(t for t in set(tri_tag.tolist()) if t >= tags.BUMP0)
    assert len(bump_tags) == s["bumps_meshed"] > 5
    for t in bump_tags:
        nodes = np.unique(tri[tri_tag == t])
        centre, radius = _fit_sphere(x[nodes])
        # nodes lie on the exact sphere: 1e-3 leaves room only for Gmsh's projection
        assert radius == pytest.approx(sc.pattern.bump_radius, rel=1e-3)
        apex = x[nodes, 2].max()          # the sphere's pole is a geometric vertex, hence a node
        dz = dz_of[tags.bump_id(t)]
        assert apex == pytest.approx(h0 + dz, rel=1e-3)
        assert centre[2] + radius == pytest.approx(h0 + dz, rel=1e-3)


def test_meshed_bumps_are_exactly_those_of_the_contact_zone(levels):
    sc, (res, _) = levels
    _, _, tri_tag, _ = _read(res)
    meshed = {tags.bump_id(t) for t in set(tri_tag.tolist()) if t >= tags.BUMP0}
    # the rule, recomputed: the farthest contact of either reduction at the largest load,
    # times the safety factor
    f = max(sc.load.normal_load)
    sites = np.concatenate([cls(sc).solve_at(f, 0.0)["site"] for cls in (QuasiStatic, HalfSpace)])
    a_c = max(np.hypot(sites[:, 0], sites[:, 1]).max(), sc.pattern.pitch / 2)
    r_zone = sc.mesh.safety_factor * a_c
    b = res.summary["cap_base_radius"]
    dem = Bumps(sc.pattern, -2 * r_zone, 2 * r_zone, -2 * r_zone, 2 * r_zone)
    # in the quarter model: caps reaching into x > 0, y > 0 (one touching a plane at a point is out)
    cut = -b + 1e-6 * b
    inside = (np.hypot(dem.xy[:, 0], dem.xy[:, 1]) <= r_zone) & (dem.xy[:, 0] > cut) & (dem.xy[:, 1] > cut)
    assert meshed == set(dem.ids[inside].tolist())


def test_symmetry_planes_bottom_and_top_are_tagged(levels):
    _, (res, _) = levels
    x, tri, tri_tag, _ = _read(res)
    s = res.summary
    assert s["symmetry"] == "quarter"
    for t, axis, value in ((tags.SYM_X, 0, 0.0), (tags.SYM_Y, 1, 0.0), (tags.BOTTOM, 2, -s["depth"])):
        pts = x[np.unique(tri[tri_tag == t])]
        assert len(pts) > 10 and np.allclose(pts[:, axis], value, atol=1e-12)
    top = x[np.unique(tri[tri_tag == tags.TOP_FLAT])]
    assert np.allclose(top[:, 2], 0.0, atol=1e-15)


def test_refinement_multiplies_nodes_by_about_eight_and_halves_apex_sizes(levels):
    _, (r0, r1) = levels
    ratio = r1.summary["nodes"] / r0.summary["nodes"]
    assert 5.0 < ratio < 10.0, ratio
    sizes = []
    for res in (r0, r1):
        x, tri, tri_tag, _ = _read(res)
        centre = np.argmin(np.linalg.norm(x - [0.0, 0.0, res.summary["cap_height"]], axis=1))
        around = tri[(tri == centre).any(axis=1)]
        sizes.append(np.mean(np.linalg.norm(x[around] - x[np.roll(around, 1, axis=1)], axis=2)))
    assert sizes[1] / sizes[0] == pytest.approx(0.5, abs=0.12)


def test_quality_and_orientation(levels, scatter_mesh):
    for res in (*levels[1], scatter_mesh[1]):
        s = res.summary
        assert s["inverted"] == 0
        # mean ratio; the worst elements sit in the narrow gaps between nearly touching caps
        # (0.14 measured with 50 nm scatter, 0.21-0.33 without); 0.1 is docs/meshes.md's bound
        assert s["quality_min"] > 0.1
        assert s["quality_median"] > 0.7


def test_the_node_estimate_is_the_mesh_built(levels, scatter_mesh):
    """[mesh] max_nodes is checked on the node estimate made before meshing (meshes.sizes): it
    against the nodes Gmsh built, levels 0 and 1 and a full model with height scatter, within
    a factor 1.6 either way (docs/meshes.md: actual / estimate 0.80-1.46 on the fitted meshes)."""
    for res in (*levels[1], scatter_mesh[1]):
        s = res.summary
        assert 1 / 1.6 < s["nodes"] / s["rules"]["estimated_nodes"] < 1.6, (s["nodes"], s["rules"]["estimated_nodes"])


def test_square_lattice_mesh_builds_with_its_caps_on_the_square_sites(tmp_path, scene_factory):
    """A small square-lattice mesh (0.3 mN, level 0): the quarter model (y = 0 and x = 0 are
    mirrors of the square lattice at 0 deg), every meshed cap a sphere of radius R with its
    apex at h0 over a site (i p, j p), the bumps meshed exactly the contact-zone rule's
    (recomputed from both reductions on the square lattice), quality above docs/meshes.md's bound."""
    sc = scene_factory(pattern={"lattice": "square"}, **SMALL)
    res = build_mesh(sc, 0, tmp_path, render=False)
    s = res.summary
    assert s["symmetry"] == "quarter" and s["inverted"] == 0 and s["quality_min"] > 0.1
    x, tri, tri_tag, _ = _read(res)
    p, r_b = sc.pattern.pitch, sc.pattern.bump_radius
    h0 = r_b - math.sqrt(r_b ** 2 - p ** 2 / 4)
    centres = {}
    for t in sorted(t for t in set(tri_tag.tolist()) if t >= tags.BUMP0):
        c, radius = _fit_sphere(x[np.unique(tri[tri_tag == t])])
        assert radius == pytest.approx(r_b, rel=1e-3)            # Gmsh's projection only
        assert c[2] + radius == pytest.approx(h0, rel=1e-3)
        ij = np.rint(c[:2] / p)
        np.testing.assert_allclose(c[:2], ij * p, atol=1e-3 * p)
        centres[tags.bump_id(t)] = ij
    f = max(sc.load.normal_load)
    sites = np.concatenate([cls(sc).solve_at(f, 0.0)["site"] for cls in (QuasiStatic, HalfSpace)])
    r_zone = sc.mesh.safety_factor * max(np.hypot(sites[:, 0], sites[:, 1]).max(), p / 2)
    k = np.arange(-20, 21)
    i, j = (a.ravel() for a in np.meshgrid(k, k, indexing="ij"))
    cut = -s["cap_base_radius"] * (1 - 1e-6)
    inside = (np.hypot(i * p, j * p) <= r_zone) & (i * p > cut) & (j * p > cut)
    assert len(centres) == s["bumps_meshed"] == inside.sum() >= 4
    assert {tuple(v) for v in centres.values()} == set(zip(i[inside], j[inside]))


@pytest.mark.parametrize("lattice, deg, slider_x, expected", [
    ("square", 0.0, 0.0, "quarter"), ("square", 45.0, 0.0, "quarter"), ("square", 90.0, 1.5, "quarter"),
    ("square", 0.0, 1.0, "half"), ("square", 30.0, 0.0, "none"), ("square", 45.0, 1.5, "half"),
    ("square", 45.0, 3 / math.sqrt(2), "quarter"), ("hex", 30.0, 0.0, "quarter"), ("hex", 45.0, 0.0, "none"),
    ("hex", 0.0, 1.5, "quarter")])
def test_symmetry_cut_follows_the_lattice_mirrors(scene_factory, lattice, deg, slider_x, expected):
    """The mirror lines of the square lattice lie every 45 deg (hex: 30), and x = slider_x is one
    when slider_x is a multiple of half the period along x (square: p at 0 and 90 deg, sqrt(2) p
    at 45; hex p at 0): over a site or midway between two (p = 3 um, slider_x in um)."""
    from meshes.plan import symmetry
    sc = scene_factory(pattern={"lattice": lattice, "orientation": f"{deg} deg"},
                       continuum={"slider_x": f"{slider_x} um"})
    assert symmetry(sc, 0.0, slider_x * 1e-6)[0] == expected


def test_listed_sites_mesh_the_full_model_without_the_vacancy(tmp_path):
    """[pattern] lattice = "sites" (the hex lattice without its centre bump): the plan is the
    full model (no mirror assumed for listed sites), every meshed cap is a listed site, the
    vacancy is not meshed and the zone is the two reductions' as on the lattice."""
    from continuum.scene import load
    from dem_ref.lattice import lattice_sites
    xy = lattice_sites(3e-6, 0.0, "hex", -60e-6, 60e-6, -60e-6, 60e-6)[1]
    rows = [f"{x * 1e6:.6f}, {y * 1e6:.6f}" for x, y in xy if math.hypot(x, y) > 1e-9]
    (tmp_path / "vac.csv").write_text("\n".join(["x [um], y [um]"] + rows) + "\n")
    (tmp_path / "vac.toml").write_text('[pattern]\nlattice = "sites"\nsites = "vac.csv"\n[load]\n'
                                       'normal_load = "0.3 mN"\n[mesh]\nsafety_factor = 1.2\n')
    pl = plan(load(tmp_path / "vac.toml"), 0)
    assert pl.symmetry == "none" and pl.caps is not None
    assert 0 not in pl.caps.ids.tolist() and len(pl.caps) >= 6
    listed = {(round(x * 1e9), round(y * 1e9)) for x, y in xy}
    assert {(round(x * 1e9), round(y * 1e9)) for x, y in pl.caps.xy} <= listed
    assert np.all(np.hypot(*pl.caps.xy.T) <= pl.rules["zone_radius"] + pl.caps.base.max())


def test_same_scene_gives_the_same_mesh(tmp_path, scene_factory):
    sc = scene_factory(pattern={"lattice": "flat"}, load={"normal_load": "1 mN"})
    a = build_mesh(sc, 0, tmp_path / "a", render=False)
    b = build_mesh(sc, 0, tmp_path / "b", render=False)
    assert a.summary["key"] == b.summary["key"]
    assert a.summary["mesh_hash"] == b.summary["mesh_hash"]
    x, tri, tri_tag, tets = _read(b)
    assert len(x) == b.summary["nodes"] and len(tets) == b.summary["cells"]
    # a third call is served from the cache: same files, not rebuilt
    mtime = (tmp_path / "a" / "mesh.msh").stat().st_mtime_ns
    c = build_mesh(sc, 0, tmp_path / "a", render=False)
    assert (tmp_path / "a" / "mesh.msh").stat().st_mtime_ns == mtime and c.summary == a.summary


def test_two_processes_asking_for_one_mesh_build_it_once(tmp_path):
    """Two processes (two Dask or test workers) asking for the same mesh at once: the second
    waits on the first's lock and reads its files, so both get one build (the same summary,
    its build time included) and the mesh file is written once."""
    import json
    import subprocess
    import sys
    code = ("import json, sys; from continuum.scene import from_dict; from meshes.build import build_mesh; "
            "sc = from_dict({'pattern': {'lattice': 'flat'}, 'load': {'normal_load': '1 mN'}}); "
            "r = build_mesh(sc, 0, sys.argv[1], render=False); "
            "print(json.dumps(r.summary))")
    procs = [subprocess.Popen([sys.executable, "-c", code, str(tmp_path / "m")], stdout=subprocess.PIPE,
                              text=True) for _ in range(2)]
    first, second = (json.loads(p.communicate(timeout=600)[0].strip().splitlines()[-1]) for p in procs)
    assert first == second and first["time"] > 0


def test_png_is_not_blank(levels):
    from matplotlib.image import imread
    img = imread(levels[1][0].directory / "mesh.png")
    assert img.shape[0] > 100 and img[..., :3].std() > 0.05


@pytest.mark.parametrize("sections, needle", [
    (dict(mesh={"cap_base_radius": "1.6 um"}), "overlap their neighbours"),
    (dict(pattern={"height_scatter": "50 nm"}, mesh={"cap_base_radius": "1.45 um"}), "gap"),
    (dict(mesh={"block_depth": 0.005}), "block_depth"),
    (dict(mesh={"block_width": 0.5}), "block_width"),
    (dict(mesh={"max_nodes": 1000}), "max_nodes"),
])
def test_bad_geometry_is_refused_before_meshing(scene_factory, sections, needle):
    sc = scene_factory(load={"normal_load": "1 mN"}, **sections)
    with pytest.raises(MeshError) as err:
        plan(sc, 0)
    msg = str(err.value)
    assert needle in msg and "\n" not in msg


def test_budget_error_states_the_estimate(scene_factory):
    sc = scene_factory(load={"normal_load": "1 mN"}, mesh={"max_nodes": 1000})
    with pytest.raises(MeshError, match=r"estimated at [0-9.e+]+ nodes.*raise max_nodes"):
        plan(sc, 0)


def test_gmsh_failure_is_one_line(tmp_path, scene_factory, monkeypatch):
    import gmsh

    def broken(dim=3):
        raise Exception("Invalid boundary mesh (overlapping facets) on surface 5 surface 6")
    monkeypatch.setattr(gmsh.model.mesh, "generate", broken)
    sc = scene_factory(pattern={"lattice": "flat"}, load={"normal_load": "1 mN"})
    with pytest.raises(MeshError, match="Gmsh failed to mesh the block .*overlapping facets"):
        build_mesh(sc, 0, tmp_path, render=False)


def test_cli_mesh_and_its_errors(tmp_path, capsys):
    from continuum.cli.main import main
    f = tmp_path / "flat.toml"
    f.write_text('[pattern]\nlattice = "flat"\n[load]\nnormal_load = "1 mN"\n')
    assert main(["mesh", str(f), "--out", str(tmp_path / "m"), "--quiet", "--no-png"]) == 0
    assert "nodes" in capsys.readouterr().out and (tmp_path / "m" / "mesh.xdmf").exists()
    f.write_text('[load]\nnormal_load = "1 mN"\n[mesh]\nmax_nodes = 100\n')
    assert main(["mesh", str(f), "--out", str(tmp_path / "m2"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("superlub mesh: error:") and "max_nodes" in err and "\n" not in err


def test_content_hash_sees_a_moved_node(levels):
    res = levels[1][0]
    x, tri, tri_tag, tets = _read(res)
    arrays = dict(x=x, tets=tets, tris=tri, tri_tags=tri_tag)
    h = content_hash(arrays)
    x2 = x.copy()
    x2[5, 0] += 1e-12
    assert content_hash(dict(arrays, x=x2)) != h


def _paper_cases():
    """Each scenes/paper/ file at its first and last sweep value, load 1 mN (one seed)."""
    from pathlib import Path

    from continuum.scene import load
    out = []
    for f in sorted((Path(__file__).resolve().parents[2] / "scenes" / "paper").glob("*.toml")):
        variants = load(f).variants()
        for params, sc in (variants[0], variants[-1]):
            out.append(pytest.param(sc.replace({"load.normal_load": (1e-3,)}),
                                    id=f"{f.stem}-" + "-".join(f"{v:g}" for v in params.values())))
    return out


@pytest.mark.slow
@pytest.mark.parametrize("level", [0, 1])
@pytest.mark.parametrize("scene", _paper_cases())
def test_paper_scenes_mesh_with_quality(tmp_path, scene, level):
    try:
        s = build_mesh(scene, level, tmp_path, render=False).summary
    except MeshError as exc:
        if "max_nodes" not in str(exc):
            raise
        pytest.skip(f"refused by the budget, as it should be: {exc}")
    assert s["inverted"] == 0 and s["quality_min"] > QUALITY_FLOOR and s["quality_median"] > 0.7
    assert s["bumps_meshed"] >= 7


def _big_bump_scene(tmp_path, tail, radius=7e-6, dz=0.0, name="big"):
    """lattice = "sites": the hex lattice within 60 um, the bump at (p, 0) of ``radius`` [m]
    and apex offset ``dz`` [m], every other of R = 5 um at dz = 0."""
    from continuum.scene import load
    from dem_ref.lattice import lattice_sites
    xy = lattice_sites(3e-6, 0.0, "hex", -60e-6, 60e-6, -60e-6, 60e-6)[1]
    big = np.hypot(xy[:, 0] - 3e-6, xy[:, 1]) < 1e-12
    rows = [f"{x * 1e6:.6f}, {y * 1e6:.6f}, {radius * 1e6 if b else 5.0:.9g}, {dz * 1e9 if b else 0.0:.9g}"
            for (x, y), b in zip(xy, big)]
    (tmp_path / f"{name}.csv").write_text("\n".join(["x [um], y [um], radius [um], dz [nm]"] + rows) + "\n")
    (tmp_path / f"{name}.toml").write_text(f'[pattern]\nlattice = "sites"\nsites = "{name}.csv"\n{tail}')
    return load(tmp_path / f"{name}.toml"), int(np.nonzero(big)[0][0]) + 2      # its file line


def test_a_bump_of_its_own_radius_is_meshed_as_a_sphere_of_that_radius(tmp_path):
    """The bump at (p, 0) of radius 7 um among 5 um bumps, every apex at h0 (dz = 0): its cap in
    the written .msh is a sphere of radius 7 um (fitted to its tagged nodes: 1e-3, Gmsh's
    projection), apex at h0 = R - sqrt(R^2 - b^2) of R = 5 um, on a pedestal of height
    h0 - h_7 (h_7 = 7 um - sqrt((7 um)^2 - b^2), its own cap height over the same base b =
    0.45 p: bumps of their own radius leave the scatter's wall gap); the others spheres of
    5 um; the mesh summary lists each bump's apex radius."""
    sc, _line = _big_bump_scene(tmp_path, '[load]\nnormal_load = "0.3 mN"\n[mesh]\nsafety_factor = 1.2\n')
    p, r, b = 3e-6, 5e-6, 0.45 * 3e-6
    h0, h7 = r - math.sqrt(r * r - b * b), 7e-6 - math.sqrt(49e-12 - b * b)
    pl = plan(sc, 0)
    k = int(np.nonzero(np.hypot(pl.caps.xy[:, 0] - p, pl.caps.xy[:, 1]) < 1e-12)[0][0])
    assert pl.caps.apex_radius[k] == 7e-6 and np.all(np.delete(pl.caps.apex_radius, k) == r)
    assert pl.caps.height[k] == pytest.approx(h0, rel=1e-12) and pl.caps.base_z[k] == pytest.approx(h0 - h7, rel=1e-9)
    res = build_mesh(sc, 0, tmp_path / "mesh", render=False)
    assert res.summary["inverted"] == 0
    radius_of = {b["id"]: b["apex_radius"] for b in res.summary["bumps"]}
    assert radius_of[int(pl.caps.ids[k])] == 7e-6
    x, tri, tri_tag, _ = _read(res)
    bump_tags = sorted(t for t in set(tri_tag.tolist()) if t >= tags.BUMP0)
    assert len(bump_tags) == len(pl.caps) >= 7
    for t in bump_tags:
        nodes = np.unique(tri[tri_tag == t])
        centre, radius = _fit_sphere(x[nodes])
        assert radius == pytest.approx(radius_of[tags.bump_id(t)], rel=1e-3)
        assert centre[2] + radius == pytest.approx(h0, rel=1e-3)


def test_a_cap_that_would_overlap_its_neighbours_is_refused_with_its_line(tmp_path):
    """The overlap guard of the cap geometry (meshes.plan._check_overlaps): the base of the
    bump at (p, 0) of a sites file grown to 0.6 p against its neighbours' 0.45 p (which no
    scene reaches through the rules: the guard) is a one-line MeshError naming the file's
    line and the bump; bases that touch (0.5 p each) pass."""
    from meshes.plan import _check_overlaps
    sc, line = _big_bump_scene(tmp_path, "")
    xy = Bumps(sc.pattern, -10e-6, 10e-6, -10e-6, 10e-6).xy
    base = np.full(len(xy), 0.45 * 3e-6)
    base[np.hypot(xy[:, 0] - 3e-6, xy[:, 1]) < 1e-12] = 0.6 * 3e-6
    with pytest.raises(MeshError, match=rf"big.csv line {line}: the bump at \(3, 0\) um: its cap .* overlap") as err:
        _check_overlaps(sc.pattern, xy, base, 1.35e-6)
    assert "\n" not in str(err.value)
    _check_overlaps(sc.pattern, xy, np.full(len(xy), 1.5e-6), 1.5e-6)


def test_a_graded_designs_radii_and_heights_reach_the_mesh(tmp_path, scene_factory):
    """radius_grading {to = 7 um, over = 6 um} and height_grading {to = -20 nm, over = 6 um} on
    hex (0.3 mN, level 0; the gradings keep the lattice's mirrors: the quarter model): every
    meshed cap, fitted to its tagged .msh nodes, is a sphere of radius 5 um + 2 um min(rho / 6
    um, 1) with its apex at h0 - 20 nm min(rho / 6 um, 1), rho its site's distance from the
    axis, h0 the cap height of 5 um over the base 0.45 p (1e-3: Gmsh's projection; the
    formulas written out here), and the summary lists each bump's apex radius."""
    sc = scene_factory(pattern={"radius_grading": {"to": "7 um", "over": "6 um"},
                                "height_grading": {"to": "-20 nm", "over": "6 um"}}, **SMALL)
    res = build_mesh(sc, 0, tmp_path, render=False)
    s = res.summary
    assert s["symmetry"] == "quarter" and s["inverted"] == 0
    p, r_b = sc.pattern.pitch, sc.pattern.bump_radius
    h0 = r_b - math.sqrt(r_b ** 2 - (0.45 * p) ** 2)          # graded bumps: the base 0.45 p
    site = {b["id"]: (b["x"], b["y"], b["apex_radius"]) for b in s["bumps"]}
    x, tri, tri_tag, _ = _read(res)
    bump_tags = sorted(t for t in set(tri_tag.tolist()) if t >= tags.BUMP0)
    radii = []
    for t in bump_tags:
        bx, by, listed = site[tags.bump_id(t)]
        share = min(math.hypot(bx, by) / 6e-6, 1.0)
        want = 5e-6 + 2e-6 * share
        c, radius = _fit_sphere(x[np.unique(tri[tri_tag == t])])
        assert listed == pytest.approx(want, rel=1e-12)
        assert radius == pytest.approx(want, rel=1e-3)
        assert c[2] + radius == pytest.approx(h0 - 20e-9 * share, rel=1e-3)
        radii.append(want)
    assert len(bump_tags) >= 3 and max(radii) > 1.1 * min(radii)      # 5 um at the centre, 6 um at p
