"""The boundary-element solver (continuum/bem) against closed forms, symmetry, the half-space
reduction and the FE (docs/bem.md).

References: dense quadrature of 1/r over a cell and the dense influence sum (the FFT
operator); Hertz's smooth contact (a flat scene); the lattice's mirror symmetries; the
half-space reduction (dem_ref.halfspace: the same half-space with Hertz per bump and
point-load coupling); the FE continuum model (slow).
"""
import math

import numpy as np
import pytest
from scipy.integrate import dblquad

from continuum.bem.grid import BudgetError
from continuum.bem.influence import Influence, love_kernel
from continuum.bem.point import solve_point
from continuum.scene import SceneError, from_dict
from dem_ref.halfspace import HalfSpace

F = 1e-3
PITCH = 3e-6


def flat(cells, load=F):
    return from_dict({"pattern": {"lattice": "flat"}, "load": {"normal_load": [load]},
                      "continuum": {"method": "bem", "sliding": "no"},
                      "bem": {"cells_per_radius": cells}})


def patterned(load=F, cells=4.0, **continuum):
    return from_dict({"load": {"normal_load": [load]},
                      "continuum": dict(method="bem", sliding="no", **continuum),
                      "bem": {"cells_per_radius": cells}})


def test_love_coefficients_equal_the_quadrature_of_one_over_r():
    h, e_eff = 1.0, 1.0 / math.pi          # K = D, the integral of 1/r over the cell
    k = love_kernel(4, 4, h, e_eff)
    assert k[0, 0] == pytest.approx(4.0 * math.log(1.0 + math.sqrt(2.0)), rel=1e-14)
    for i, j in ((1, 0), (2, 3), (3, 1)):
        ref, _ = dblquad(lambda y, x: 1.0 / math.hypot(i - x, j - y), -0.5, 0.5, -0.5, 0.5,
                         epsabs=1e-13, epsrel=1e-13)
        assert k[i, j] == pytest.approx(ref, rel=1e-11)


def test_fft_product_equals_the_dense_sum():
    """Zero padding makes the circular convolution the linear one (non-periodic)."""
    n1, n2, h = 13, 9, 0.3e-6
    op = Influence(n1, n2, h, 5.5e10)
    p = np.random.default_rng(2).uniform(0.0, 1e9, (n1, n2))
    k = love_kernel(n1, n2, h, 5.5e10)
    i1, i2 = np.meshgrid(np.arange(n1), np.arange(n2), indexing="ij")
    dense = k[np.abs(i1.ravel()[:, None] - i1.ravel()[None, :]),
              np.abs(i2.ravel()[:, None] - i2.ravel()[None, :])] @ p.ravel()
    np.testing.assert_allclose(op.apply(p).ravel(), dense, rtol=1e-12)


def test_cap_compliance_adds_each_caps_force_on_its_cells():
    """K' p = K p + c_b A (sum of p over the cap) on the cap's cells, against the dense sum."""
    from continuum.bem.influence import WithCapCompliance
    n, h, c_b = 7, 0.2e-6, 3e-7
    owner = np.full((n, n), -1, dtype=np.int32)
    owner[1:3, 1:4], owner[4:6, 3:6] = 0, 1
    p = np.random.default_rng(3).uniform(0.0, 1e9, (n, n))
    op = Influence(n, n, h, 5.5e10)
    plain = op.apply(p)
    caps = WithCapCompliance(op, owner, h * h, c_b).apply(p)
    for k in (0, 1):
        on = owner == k
        np.testing.assert_allclose(caps[on] - plain[on], c_b * h * h * p[on].sum(), rtol=1e-12)
    np.testing.assert_array_equal(caps[owner < 0], plain[owner < 0])


@pytest.fixture(scope="module")
def hertz_runs():
    return {n: solve_point(flat(n), F, 0, progress=False)[0] for n in (8.0, 16.0, 32.0)}


def test_hertz_contact_radius_peak_pressure_and_approach(hertz_runs):
    """Within 0.5 % at 16 cells per radius (measured: a -0.05 %, p0 +0.02 % (cell) / +0.10 %
    (moments), approach -0.008 %). The radius of the contact's area, sqrt(A / pi), counts whole
    cells: its error is the perimeter's share of half a cell, up to h / (2 a) = 3 %
    (measured +0.54 %)."""
    rec = hertz_runs[16.0]
    ref = rec["hertz_reference"]
    assert rec["normal_load"] == pytest.approx(F, rel=1e-12)
    assert rec["contact_radius_moments"] == pytest.approx(ref["contact_radius"], rel=5e-3)
    assert rec["pmax_cell_max"] == pytest.approx(ref["peak_pressure"], rel=5e-3)
    assert rec["pmax_max"] == pytest.approx(ref["peak_pressure"], rel=5e-3)
    assert rec["approach"] == pytest.approx(ref["approach"], rel=5e-3)
    assert rec["contact_radius"] == pytest.approx(ref["contact_radius"], rel=0.5 / 16)
    assert rec["gap_residual"] < 1e-6 and rec["penetration"] < 1e-6


def test_hertz_error_converges_at_second_order(hertz_runs):
    """Fitted slope of log|error| against log h over 8, 16, 32 cells per radius (measured:
    peak pressure by the moments 1.92, largest cell pressure 2.22, radius by the moments
    1.93, approach 1.52); asserted >= 1.5 (1.3 for the approach)."""
    h = [1.0 / n for n in hertz_runs]
    ref = next(iter(hertz_runs.values()))["hertz_reference"]

    def slope(key, ref_value):
        err = [abs(r[key] / ref_value - 1.0) for r in hertz_runs.values()]
        return np.polyfit(np.log(h), np.log(err), 1)[0]

    assert slope("pmax_max", ref["peak_pressure"]) >= 1.5
    assert slope("pmax_cell_max", ref["peak_pressure"]) >= 1.5
    assert slope("contact_radius_moments", ref["contact_radius"]) >= 1.5
    assert slope("approach", ref["approach"]) >= 1.3


@pytest.fixture(scope="module")
def over_bump():
    return solve_point(patterned(), F, 0, progress=False)


def test_per_bump_forces_sum_to_the_normal_force(over_bump):
    rec, b = over_bump
    assert rec["method"] == "bem" and rec["normal_load"] == pytest.approx(F, rel=1e-12)
    assert float(np.sum(b["force"] * b["images"])) == pytest.approx(F, rel=1e-12)
    assert rec["n_contacts"] == np.count_nonzero(b["force"]) >= 7
    assert rec["domain_replans"] == 0 and not rec["edge_contact"]


def test_six_neighbours_of_the_central_bump_carry_equal_forces(over_bump):
    """Images under the lattice's 60-degree rotations: the square grid samples each cap in
    another orientation, so they agree to its discretisation (measured spread 0.14 % of their
    mean at 4 cells per radius, 0.08 % at 8); tolerance 0.5 %."""
    _rec, b = over_bump
    ring = np.isclose(np.hypot(b["x"], b["y"]), PITCH, rtol=1e-6)
    assert ring.sum() == 6
    f = b["force"][ring]
    assert np.ptp(f) / f.mean() < 5e-3


def test_slider_between_two_bumps_loads_the_mirror_pair_equally():
    """slider_x = p/2: the grid is centred on the axis, so the bumps at x = 0 and x = p are
    mirror images on it too (rounding only)."""
    rec, b = solve_point(patterned(load=3e-4, slider_x="1.5 um"), 3e-4, 0, progress=False)
    assert rec["slider_x"] == pytest.approx(1.5e-6)
    on_axis = np.isclose(b["y"], 0.0, atol=1e-12)
    pair = on_axis & (np.isclose(b["x"], 0.0, atol=1e-12) | np.isclose(b["x"], PITCH, rtol=1e-9))
    f = b["force"][pair]
    assert len(f) == 2 and f.min() > 0
    assert f[0] == pytest.approx(f[1], rel=1e-9)
    assert f.max() == pytest.approx(b["force"].max(), rel=1e-9)


def test_against_the_half_space_reduction(over_bump):
    """Two models of the same half-space: the reduction takes a Hertz contact per bump and
    couples the bumps by point loads; both get the same cap compliance in series (the BEM's
    'auto'). Same contact set; per-bump forces within 0.5 % of the largest (measured with
    rigid caps: 0.37 % at 4 cells per radius, 0.06 % at 8, 0.03 % at 16, i.e. the BEM's
    own discretisation at the 4 used here)."""
    rec, b = over_bump
    assert rec["cap_compliance"] > 0
    sc = patterned().replace({"tethers.body_compliance": rec["cap_compliance"]})
    st = HalfSpace(sc).solve_at(F, 0.0, 0.0)
    mine = dict(zip(b["ids"].tolist(), b["force"]))
    theirs = dict(zip(st["ids"].tolist(), st["force"]))
    assert {k for k, v in mine.items() if v > 0} == set(theirs)
    ids = sorted(theirs)
    diff = np.array([mine[k] - theirs[k] for k in ids])
    assert np.abs(diff).max() < 5e-3 * max(theirs.values())


def test_square_lattice_surface_caps_tags_and_heights():
    """The BEM surface of a square lattice (p = 3 um, 20 deg): every cell within p/2 of a
    site i p (cos t, sin t) + j p (-sin t, cos t) (its nearest: the cell's coordinates along
    the lattice vectors, rounded) belongs to that site's cap
    and sits at h0 - sag(r, R), h0 = R - sqrt(R^2 - p^2/4); every other cell is the flat z = 0
    (owner -1); the gap adds the slider's sag from the highest apex. Rounding only (1e-18 m)."""
    from continuum.bem.grid import plan_grid
    from continuum.bem.surface import build_surface
    from dem_ref.lattice import site_ids
    sc = from_dict({"pattern": {"lattice": "square", "orientation": "20 deg"}, "load": {"normal_load": [F]},
                    "continuum": {"method": "bem", "sliding": "no"}, "bem": {"cells_per_radius": 2.0}})
    grid = plan_grid(sc, F, 0)
    surf = build_surface(sc, grid)
    x, y = grid.axes()
    xx, yy = np.meshgrid(x, y, indexing="ij")
    t, r_b, r_s = math.radians(20.0), 5e-6, 5e-3
    i = np.rint((xx * math.cos(t) + yy * math.sin(t)) / PITCH)
    j = np.rint((-xx * math.sin(t) + yy * math.cos(t)) / PITCH)
    r = np.hypot(xx - PITCH * (i * math.cos(t) - j * math.sin(t)), yy - PITCH * (i * math.sin(t) + j * math.cos(t)))
    on = r < PITCH / 2
    assert on.sum() > 0.5 * on.size
    owner_ids = np.where(surf.owner >= 0, surf.caps.ids[np.maximum(surf.owner, 0)], -1)
    expected_ids = site_ids(np.column_stack([i.ravel(), j.ravel()]).astype(np.int64)).reshape(i.shape)
    np.testing.assert_array_equal(owner_ids[on], expected_ids[on])
    assert np.all(surf.owner[~on] == -1)
    h0 = r_b - math.sqrt(r_b ** 2 - PITCH ** 2 / 4)
    z = np.where(on, h0 - r * r / (r_b + np.sqrt(r_b ** 2 - r * r)), 0.0)
    rho = np.hypot(xx - grid.centre[0], yy - grid.centre[1])
    gap = h0 + rho ** 2 / (r_s + np.sqrt(r_s ** 2 - rho ** 2)) - z
    np.testing.assert_allclose(surf.gap0, gap, rtol=0, atol=1e-18)


def _bem_and_half_space(sc, load):
    """The BEM point at ``load`` (slider over a site; its images carry the load) and the
    half-space reduction with the BEM's cap compliance: (per-bump forces of each by id, the
    half-space state, the BEM's bump arrays)."""
    rec, b = solve_point(sc, load, 0, progress=False)
    assert float(np.sum(b["force"] * b["images"])) == pytest.approx(load, rel=1e-12)
    st = HalfSpace(sc.replace({"tethers.body_compliance": rec["cap_compliance"]})).solve_at(load, 0.0, 0.0)
    return dict(zip(b["ids"].tolist(), b["force"])), dict(zip(st["ids"].tolist(), st["force"])), st, b


@pytest.mark.parametrize("load, cells", [
    (F, 4.0),
    pytest.param(F, 8.0, marks=pytest.mark.slow), pytest.param(1e-2, 8.0, marks=pytest.mark.slow),
    pytest.param(0.1, 8.0, marks=pytest.mark.slow), pytest.param(1.0, 8.0, marks=pytest.mark.slow)])
def test_square_lattice_against_the_half_space_reduction(load, cells):
    """The square lattice, slider over a site, the same cap compliance in series in both
    models: same contact set, per-bump forces within 0.5 % of the largest (the BEM's
    discretisation, as on hex; measured 0.19 % at 1 mN and 4 cells per radius, 0.07-0.15 % at
    8 from 1 mN to 1 N, docs/bem.md; slow: 3.5 min). The four neighbours at p are images of
    each other under the grid's own 90-degree rotation (the grid is aligned with the
    lattice): equal to rounding."""
    sc = from_dict({"pattern": {"lattice": "square"}, "load": {"normal_load": [load]},
                    "continuum": {"method": "bem", "sliding": "no"}, "bem": {"cells_per_radius": cells}})
    mine, theirs, st, b = _bem_and_half_space(sc, load)
    assert {k for k, v in mine.items() if v > 0} == set(theirs) and len(theirs) >= 9
    diff = np.array([mine[k] - theirs[k] for k in sorted(theirs)]) / max(theirs.values())
    print(f"square, {load:g} N, {cells:g} cells per radius: {len(theirs)} contacts, forces max "
          f"{100 * np.abs(diff).max():.3f} % / RMS {100 * np.sqrt(np.mean(diff ** 2)):.3f} % of the largest")
    assert np.abs(diff).max() < 5e-3
    ring = np.isclose(np.hypot(b["x"], b["y"]), PITCH, rtol=1e-6)      # four neighbours at p
    assert ring.sum() == 4 and np.ptp(b["force"][ring]) / b["force"][ring].mean() < 1e-9


def test_a_vacancy_at_the_centre_moves_its_load_to_its_neighbours(tmp_path):
    """[pattern] lattice = "sites", the hex lattice without its centre bump (1 mN, 4 cells per
    radius): no cap there (the cells are the flat), the caps carry F_N (1e-12), the six
    neighbours gain most and equally (the grid's rounding: 0.5 %, as their spread on the full
    lattice), and as in the half-space reduction on the same sites (0.5 % of the largest
    force, the BEM's discretisation)."""
    from dem_ref.lattice import lattice_sites
    xy = lattice_sites(PITCH, 0.0, "hex", -60e-6, 60e-6, -60e-6, 60e-6)[1]
    rows = [f"{x * 1e6:.6f}, {y * 1e6:.6f}" for x, y in xy if math.hypot(x, y) > 1e-9]
    (tmp_path / "vac.csv").write_text("\n".join(["x [um], y [um]"] + rows) + "\n")
    (tmp_path / "vac.toml").write_text('[pattern]\nlattice = "sites"\nsites = "vac.csv"\n[continuum]\n'
                                       'method = "bem"\nsliding = "no"\n[bem]\ncells_per_radius = 4.0\n')
    from continuum.scene import load
    sc = load(tmp_path / "vac.toml")
    full_rec, full = solve_point(patterned(), F, 0, progress=False)
    rec, b = solve_point(sc, F, 0, progress=False)
    r = np.hypot(b["x"], b["y"])
    assert r.min() > 0.99 * PITCH and float(np.sum(b["force"] * b["images"])) == pytest.approx(F, rel=1e-12)
    ring, full_ring = np.isclose(r, PITCH, rtol=1e-6), np.isclose(np.hypot(full["x"], full["y"]), PITCH, rtol=1e-6)
    gain = b["force"][ring] - full["force"][full_ring].mean()
    assert ring.sum() == 6 and gain.min() > 0 and np.ptp(b["force"][ring]) / b["force"][ring].mean() < 5e-3
    st = HalfSpace(sc.replace({"tethers.body_compliance": rec["cap_compliance"]})).solve_at(F, 0.0, 0.0)
    mine, theirs = dict(zip(b["ids"].tolist(), b["force"])), dict(zip(st["ids"].tolist(), st["force"]))
    assert {k for k, v in mine.items() if v > 0} == set(theirs)
    assert max(abs(mine[k] - theirs[k]) for k in theirs) < 5e-3 * max(theirs.values())


def test_height_scatter_pedestals_and_wells_against_the_half_space_reduction():
    """Dz = 250 nm (seed 1): caps on pedestals and in wells (meshes.plan._caps), 1 mN. Same
    contacts as the reduction, forces within 0.5 % of the largest (measured 0.04 % at 8 cells
    per radius; the four bumps touching are the high ones)."""
    sc = from_dict({"pattern": {"height_scatter": "250 nm", "seed": 1}, "load": {"normal_load": [F]},
                    "continuum": {"method": "bem", "sliding": "no"}, "bem": {"cells_per_radius": 4.0}})
    rec, b = solve_point(sc, F, 0, progress=False)
    st = HalfSpace(sc.replace({"tethers.body_compliance": rec["cap_compliance"]})).solve_at(F, 0.0, 0.0)
    mine = dict(zip(b["ids"].tolist(), b["force"]))
    theirs = dict(zip(st["ids"].tolist(), st["force"]))
    assert {k for k, v in mine.items() if v > 0} == set(theirs)
    assert rec["z_top"] > 0.3e-6          # the highest apex stands on a pedestal
    diff = np.array([mine[k] - theirs[k] for k in theirs])
    assert np.abs(diff).max() < 5e-3 * max(theirs.values())


def test_budget_exceeded_is_one_line():
    sc = patterned().replace({"bem.max_cells": 1000})
    with pytest.raises(BudgetError) as exc:
        solve_point(sc, F, 0, progress=False)
    msg = str(exc.value)
    assert "[bem] max_cells = 1000" in msg and "\n" not in msg


def test_cg_out_of_iterations_is_one_line():
    from continuum.bem.solver import NotConverged
    with pytest.raises(NotConverged) as exc:
        solve_point(flat(8.0).replace({"bem.max_iterations": 2}), F, 0, progress=False)
    msg = str(exc.value)
    assert "[bem] max_iterations" in msg and "\n" not in msg


@pytest.mark.parametrize("key,value,fragment", [
    ("cells_per_radius", 0, "[bem] cells_per_radius = 0"),
    ("domain", 0.5, "[bem] domain = 0.5"),
    ("nonsense", 1, "[bem] nonsense: unknown key"),
])
def test_bad_bem_key_is_one_line(key, value, fragment):
    with pytest.raises(SceneError) as exc:
        from_dict({"bem": {key: value}})
    assert fragment in str(exc.value) and "\n" not in str(exc.value)


FE_KEYS = ("normal_load", "n_contacts", "contact_radius", "pmax_mean", "pmax_std", "pmax_max",
           "approach", "friction_force", "cof", "wall_time", "iterations", "dofs", "cells", "level",
           "switched", "target_load", "hertz_reference")


def test_superlub_fe_runs_a_bem_scene_with_the_fe_keys(tmp_path):
    """run_fe dispatches each point to the BEM (no mesh is built) and writes the FE's keys,
    ``method = "bem"`` and the per-bump arrays through the same PointCache; a rerun reuses them."""
    from continuum.studies.fe import run_fe
    sc = patterned(load=1e-4).replace({"load.normal_load": (1e-4, 2e-4)})
    res = run_fe(sc, tmp_path, progress=False, fields=False)
    assert [p["method"] for p in res["points"]] == ["bem", "bem"]
    for p, f in zip(res["points"], (1e-4, 2e-4)):
        assert all(k in p for k in FE_KEYS)
        assert p["normal_load"] == pytest.approx(f, rel=1e-12)
        # the paper's identical bodies, every bump below P_crit: the field's COF is mu_low
        assert p["cof"] == pytest.approx(sc.coating.mu_low, rel=1e-12) and p["beta_scene"] == 0.0
        with np.load(tmp_path / p["arrays"]) as z:
            assert {"ids", "x", "y", "force", "pmax", "pmax_cell", "contact_radius",
                    "slip_fraction", "images"} <= set(z.files)
            assert float(np.sum(z["force"] * z["images"])) == pytest.approx(f, rel=1e-12)
    assert not (tmp_path / "fields").exists() and not list(tmp_path.glob("**/*.msh"))
    again = run_fe(sc, tmp_path, progress=False, fields=False)
    assert [p["wall_time"] for p in again["points"]] == [p["wall_time"] for p in res["points"]]


def test_auto_picks_the_bem_beyond_the_fe_budget():
    from continuum.bem.method import choose
    sc = from_dict({"load": {"normal_load": ["1 mN"]}, "continuum": {"sliding": "no"}})
    assert sc.continuum.method == "auto"
    assert choose(sc.replace({"bem.fe_max_nodes": 1e9}), 1e-3, 0) == "fe"
    assert choose(sc.replace({"bem.fe_max_nodes": 1.0}), 1e-3, 0) == "bem"
    sliding = from_dict({"load": {"normal_load": ["1 mN"]}, "bem": {"fe_max_nodes": 1.0},
                         "continuum": {"sliding": "yes"}})
    assert choose(sliding, 1e-3, 0) == "fe"
    assert choose(flat(8.0).replace({"continuum.method": "auto"}), 1e-3, 0) == "fe"
    # a refinement study keeps one method: the FE budget is judged at the scene's own level
    from meshes.plan import plan
    nodes0 = plan(sc, 0).estimated_nodes
    tight = sc.replace({"bem.fe_max_nodes": 1.5 * nodes0})
    assert [choose(tight, 1e-3, level) for level in (0, 1, 2)] == ["fe", "fe", "fe"]


def test_auto_splits_a_sweep_and_meshes_the_fe_for_its_own_loads():
    """The validation mesh: 5.6k nodes estimated at 1 mN (FE), 149k at 1 N (BEM)."""
    from continuum.bem.method import split
    sc = from_dict({"load": {"normal_load": ["1 mN", "1 N"]}, "continuum": {"sliding": "no"},
                    "mesh": {"apex_size": 0.5, "growth": 0.5}})
    methods, fe_scene = split(sc, 0)
    assert methods == {1e-3: "fe", 1.0: "bem"}
    assert fe_scene.load.normal_load == (1e-3,)


@pytest.mark.slow
def test_against_the_fe_on_the_patterned_scene(tmp_path):
    """scenes/validation/patterned.toml at 1 mN: the FE (P2 level 0, 126k DOFs, 80-140 s)
    and the BEM (defaults: 8 cells per radius, cap compliance auto, ~30 s). Same bumps in
    contact; per-bump forces within 1 % of the largest bump force, max and RMS (measured
    0.77 % / 0.40 %, mostly the FE's level-0 error: against its level 1 0.16 % / 0.07 %,
    docs/bem.md)."""
    from pathlib import Path

    from continuum.scene import load
    from continuum.studies.fe import run_fe
    sc = load(Path(__file__).resolve().parents[2] / "scenes" / "validation" / "patterned.toml")
    fe = run_fe(sc.replace({"continuum.method": "fe"}), tmp_path, progress=False, fields=False)
    p = fe["points"][0]
    assert p["method"] == "fe"
    with np.load(tmp_path / p["arrays"]) as z:
        ids, f_fe = z["ids"], z["force"]
    rec, b = solve_point(sc.replace({"continuum.method": "bem"}), F, 0, progress=False)
    mine = dict(zip(b["ids"].tolist(), b["force"]))
    f_bem = np.array([mine[k] for k in ids.tolist()])
    assert set(ids[f_fe > 0].tolist()) == set(ids[f_bem > 0].tolist())
    assert rec["n_contacts"] == p["n_contacts"]
    rel = (f_bem - f_fe)[(f_fe > 0) | (f_bem > 0)] / f_fe.max()
    print("max", np.abs(rel).max(), "rms", np.sqrt(np.mean(rel ** 2)))
    assert np.abs(rel).max() < 0.01
    assert np.sqrt(np.mean(rel ** 2)) < 0.01


def test_a_larger_bump_takes_more_load_and_its_cap_is_of_its_own_radius(tmp_path):
    """[pattern] lattice = "sites": the hex lattice, the bump at (p, 0) of radius 7 um among
    5 um bumps, every apex at h0 (1 mN, 4 cells per radius). Its cells sit at
    h0 - sag(r, 7 um) (rounding: 1e-18 m); the caps carry F_N (1e-12); it carries more than
    each of its five ring-mates; and the forces are the half-space reduction's on the same
    sites (0.5 % of the largest: the BEM's discretisation, as for the vacancy; measured 0.48 %
    at 4 cells per radius and 0.11 % at 8, on the large bump)."""
    from continuum.bem.grid import plan_grid
    from continuum.bem.surface import build_surface
    from continuum.scene import load
    from dem_ref.lattice import lattice_sites
    xy = lattice_sites(PITCH, 0.0, "hex", -60e-6, 60e-6, -60e-6, 60e-6)[1]
    big = np.hypot(xy[:, 0] - PITCH, xy[:, 1]) < 1e-12
    rows = [f"{x * 1e6:.6f}, {y * 1e6:.6f}, {7.0 if b else 5.0}" for (x, y), b in zip(xy, big)]
    (tmp_path / "big.csv").write_text("\n".join(["x [um], y [um], radius [um]"] + rows) + "\n")
    (tmp_path / "big.toml").write_text('[pattern]\nlattice = "sites"\nsites = "big.csv"\n[continuum]\n'
                                       'method = "bem"\nsliding = "no"\n[bem]\ncells_per_radius = 4.0\n')
    sc = load(tmp_path / "big.toml")
    grid = plan_grid(sc, F, 0)
    surf = build_surface(sc, grid)
    k = int(np.nonzero(np.hypot(surf.caps.xy[:, 0] - PITCH, surf.caps.xy[:, 1]) < 1e-12)[0][0])
    x, y = grid.axes()
    xx, yy = np.meshgrid(x, y, indexing="ij")
    on = surf.owner == k
    r = np.hypot(xx[on] - PITCH, yy[on])
    h0 = 5e-6 - math.sqrt(25e-12 - PITCH ** 2 / 4)
    z = h0 - r * r / (7e-6 + np.sqrt(49e-12 - r * r))
    rho = np.hypot(xx[on] - grid.centre[0], yy[on] - grid.centre[1])
    gap = h0 + rho ** 2 / (5e-3 + np.sqrt(25e-6 - rho ** 2)) - z
    np.testing.assert_allclose(surf.gap0[on], gap, rtol=0, atol=1e-18)
    assert on.sum() > 10 and r.max() < PITCH / 2
    rec, b = solve_point(sc, F, 0, progress=False)
    assert float(np.sum(b["force"] * b["images"])) == pytest.approx(F, rel=1e-12)
    rr = np.hypot(b["x"], b["y"])
    ring = np.isclose(rr, PITCH, rtol=1e-6)
    is_big = np.isclose(b["x"], PITCH) & np.isclose(b["y"], 0.0, atol=1e-12)
    assert ring.sum() == 6 and b["force"][is_big][0] > b["force"][ring & ~is_big].max()
    st = HalfSpace(sc.replace({"tethers.body_compliance": rec["cap_compliance"]})).solve_at(F, 0.0, 0.0)
    mine, theirs = dict(zip(b["ids"].tolist(), b["force"])), dict(zip(st["ids"].tolist(), st["force"]))
    assert {k for k, v in mine.items() if v > 0} == set(theirs)
    diff = max(abs(mine[k] - theirs[k]) for k in theirs) / max(theirs.values())
    print(f"7 um bump at (p, 0), 1 mN, 4 cells per radius: BEM - half-space max {100 * diff:.3f} % of the largest")
    assert diff < 5e-3


def test_a_graded_designs_caps_have_their_radii_and_heights():
    """radius_grading {to = 8 um, over = 20 um}, height_grading {to = -50 nm, over = 20 um}
    (1 mN, 2 cells per radius): each cell of cap k sits at h0 + dz_k - sag(r, R_k),
    R_k = 5 um + 3 um min(rho_k / 20 um, 1), dz_k = -50 nm min(rho_k / 20 um, 1) (written out
    here), h0 the height of a 5 um cap of base 0.45 p (graded bumps leave the scatter's wall
    gap, docs/meshes.md), within p/2 of its site; rounding only (1e-18 m). The caps carry F_N
    (1e-12) and the central cap the most."""
    from continuum.bem.grid import plan_grid
    from continuum.bem.surface import build_surface
    sc = from_dict({"pattern": {"radius_grading": {"to": "8 um", "over": "20 um"},
                                "height_grading": {"to": "-50 nm", "over": "20 um"}},
                    "load": {"normal_load": [F]}, "continuum": {"method": "bem", "sliding": "no"},
                    "bem": {"cells_per_radius": 2.0}})
    grid = plan_grid(sc, F, 0)
    surf = build_surface(sc, grid)
    x, y = grid.axes()
    xx, yy = np.meshgrid(x, y, indexing="ij")
    h0 = 5e-6 - math.sqrt(25e-12 - (0.45 * PITCH) ** 2)
    z = np.zeros_like(xx)
    rk = []
    for k, (cx, cy) in enumerate(surf.caps.xy):
        on = surf.owner == k
        share = min(math.hypot(cx, cy) / 20e-6, 1.0)
        r_k, dz_k = 5e-6 + 3e-6 * share, -50e-9 * share
        r = np.hypot(xx[on] - cx, yy[on] - cy)
        assert r.max(initial=0.0) < PITCH / 2
        z[on] = h0 + dz_k - r * r / (r_k + np.sqrt(r_k * r_k - r * r))
        rk.append(r_k)
    rho = np.hypot(xx - grid.centre[0], yy - grid.centre[1])
    gap = h0 + rho ** 2 / (5e-3 + np.sqrt(25e-6 - rho ** 2)) - z
    np.testing.assert_allclose(surf.gap0, gap, rtol=0, atol=1e-18)
    assert np.ptp(rk) > 2e-6 and (surf.owner >= 0).sum() > 0.5 * surf.owner.size
    rec, b = solve_point(sc, F, 0, progress=False)
    assert float(np.sum(b["force"] * b["images"])) == pytest.approx(F, rel=1e-12)
    assert b["force"][np.argmin(np.hypot(b["x"], b["y"]))] == b["force"].max()


@pytest.mark.parametrize("load, cells", [
    (F, 4.0),
    pytest.param(F, 8.0, marks=pytest.mark.slow), pytest.param(1e-2, 8.0, marks=pytest.mark.slow),
    pytest.param(0.1, 8.0, marks=pytest.mark.slow), pytest.param(1.0, 8.0, marks=pytest.mark.slow)])
def test_graded_pattern_against_the_half_space_reduction(load, cells):
    """A graded hex pattern (radius_grading 5 um at the axis to 8 um at 20 um), slider over a
    site, the BEM's cap compliance in both models: the same contacts, per-bump forces within
    0.5 % of the largest (the BEM's discretisation, as on the plain lattices; measured 0.06 %
    at 1 mN to 0.18 % at 1 N at 8 cells per radius, docs/bem.md; slow: 6 min)."""
    sc = from_dict({"pattern": {"radius_grading": {"to": "8 um", "over": "20 um"}}, "load": {"normal_load": [load]},
                    "continuum": {"method": "bem", "sliding": "no"}, "bem": {"cells_per_radius": cells}})
    mine, theirs, st, b = _bem_and_half_space(sc, load)
    assert {k for k, v in mine.items() if v > 0} == set(theirs) and len(theirs) >= 19
    diff = np.array([mine[k] - theirs[k] for k in sorted(theirs)]) / max(theirs.values())
    print(f"graded, {load:g} N, {cells:g} cells per radius: {len(theirs)} contacts, radii "
          f"{st['bump_radius'].min() * 1e6:.2f}-{st['bump_radius'].max() * 1e6:.2f} um, forces max "
          f"{100 * np.abs(diff).max():.3f} % / RMS {100 * np.sqrt(np.mean(diff ** 2)):.3f} % of the largest")
    assert np.abs(diff).max() < 5e-3
