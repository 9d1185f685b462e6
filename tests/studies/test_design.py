"""superlub design: every map cell is `superlub dem` on that cell's scene, and the inverse
design recovers a closed-form optimum within the bisection tolerance.

Map = dem: a 2 x 2 map (one key a list, the other a log range) of each reduction against
`superlub dem` run on each cell's scene alone (a scene with the cell's values set in
its sections, no [sweep]): the load points (every number but the wall time), their
per-contact arrays and the F_trans records are equal to the bit, because a cell runs the
dem study's own variant code (continuum.studies.dem.run_variant).

Inverse design: the series model (dem_ref.analytic.SeriesReduction) with K_z far below
(S limit) or far above (O limit) the Hertz stiffness, where F_trans = C R_eff^e_R P_crit^e_P
with (e_R, e_P) = (4, 6) or (3, 5) (docs/model.md section 3); the series model's F_trans differs
from that power law by the other limit's share, below 1e-6 here (asserted). With
u = ln(x / x_ref) the closest design to the reference with F_trans >= target minimises
|u|^2 on the line e_R w(u_R) + e_P u_P = ln(target / F_ref), w = ln(R_eff / R_eff,ref)
(R_eff = R R_s / (R + R_s) makes it a curve, solved here in one variable to 1e-12).
"""
import json
import math

import numpy as np
import pytest

from continuum.cli.main import main
from continuum.scene import SceneError, from_dict
from continuum.studies.design.inverse import FD_STEP, inverse_design
from dem_ref.analytic import SeriesReduction
from dem_ref.errors import InputError
from dem_ref.transition import RTOL

MAP = """[load]
normal_load = ["0.1 mN", "10 mN"]
[sweep]
"pattern.bump_radius" = ["4 um", "6 um"]
"coating.p_crit" = {from = "1.5 GPa", to = "3 GPa", count = 2, spacing = "log"}
"""


def _strip(p):
    return {k: v for k, v in p.items() if k not in ("wall_time", "params", "arrays")}


@pytest.mark.parametrize("model", ["tethered", "halfspace"])
def test_every_map_cell_is_superlub_dem_on_its_scene(tmp_path, model):
    scene = tmp_path / "map.toml"
    scene.write_text(MAP)
    assert main(["design", str(scene), "--model", model, "--out", str(tmp_path / "map"),
                 "--no-plots", "--quiet"]) == 0
    res = json.loads((tmp_path / "map" / "results.json").read_text())
    assert res["kind"] == "design" and len(res["f_trans"]) == 4 and len(res["points"]) == 8
    # the whole scene through superlub dem: the same f_trans entries and points
    assert main(["dem", str(scene), "--model", model, "--out", str(tmp_path / "dem"),
                 "--no-plots", "--quiet"]) == 0
    whole = json.loads((tmp_path / "dem" / "results.json").read_text())
    assert res["f_trans"] == whole["f_trans"]
    assert [dict(_strip(p), params=p["params"]) for p in res["points"]] == \
        [dict(_strip(p), params=p["params"]) for p in whole["points"]]
    for c, ft in enumerate(res["f_trans"]):
        r, p = ft["params"]["pattern.bump_radius"], ft["params"]["coating.p_crit"]
        cell = tmp_path / f"cell{c}.toml"
        cell.write_text(f'[pattern]\nbump_radius = {r!r}\n[coating]\np_crit = {p!r}\n'
                        '[load]\nnormal_load = ["0.1 mN", "10 mN"]\n')
        assert main(["dem", str(cell), "--model", model, "--out", str(tmp_path / f"dem{c}"),
                     "--no-plots", "--quiet"]) == 0
        dem = json.loads((tmp_path / f"dem{c}" / "results.json").read_text())
        assert dem["scene"]["pattern"]["bump_radius"] == r and dem["scene"]["coating"]["p_crit"] == p
        (dft,) = dem["f_trans"]
        assert {k: v for k, v in ft.items() if k != "params"} == {k: v for k, v in dft.items() if k != "params"}
        assert res["maps"]["f_trans"][c // 2][c % 2] == dft["value"]
        for mp, dp in zip(res["points"][2 * c:2 * c + 2], dem["points"]):
            assert mp["params"] == ft["params"]
            assert _strip(mp) == _strip(dp)
            a, b = np.load(tmp_path / "map" / mp["arrays"]), np.load(tmp_path / f"dem{c}" / dp["arrays"])
            assert set(a.files) == set(b.files) and all(np.array_equal(a[k], b[k]) for k in a.files)
    # F_trans grows with R and P_crit on this map, and every value was found (not None)
    f = np.array(res["maps"]["f_trans"], dtype=float)
    assert np.all(np.diff(f, axis=0) > 0) and np.all(np.diff(f, axis=1) > 0)


def _closest(e_r, e_p, b, r_ref, r_s):
    """The closed-form optimum (u_R, u_P): minimise u_R^2 + u_P^2 on e_R w(u_R) + e_P u_P = b."""
    from scipy.optimize import minimize_scalar
    r_eff = lambda r: r * r_s / (r + r_s)                                    # noqa: E731
    w = lambda u: math.log(r_eff(r_ref * math.exp(u)) / r_eff(r_ref))        # noqa: E731
    obj = lambda u: u * u + ((b - e_r * w(u)) / e_p) ** 2                    # noqa: E731
    u_r = minimize_scalar(obj, bounds=(-1, 1), method="bounded", options=dict(xatol=1e-12)).x
    return np.array([u_r, (b - e_r * w(u_r)) / e_p]), w


@pytest.mark.parametrize("limit, k_z, exps", [("S", "0.01 N/m", (4.0, 6.0)), ("O", "1e12 N/m", (3.0, 5.0))])
def test_inverse_design_recovers_the_power_law_optimum(tmp_path, limit, k_z, exps):
    base = {"load": {"normal_load": ["1 uN"]}, "tethers": {"k_z": k_z}}
    sc0 = from_dict(base)
    series = SeriesReduction(sc0).series
    p_ref, r_ref, r_s = sc0.coating.p_crit, sc0.pattern.bump_radius, sc0.slider.radius
    f_ref = float(series.transition_load(p_ref))
    law = series.spring_transition(p_ref) if limit == "S" else series.overlap_transition(p_ref)
    assert abs(law / f_ref - 1) < 1e-6          # the series model is in this limit
    target = 3.0 * f_ref
    sc = from_dict(dict(base, design={"f_trans_min": f"{target!r} N", "free": {
        "pattern.bump_radius": ["3 um", "10 um"], "coating.p_crit": ["1 GPa", "4 GPa"]}}))
    inv = inverse_design(sc, tmp_path / "inv", "series", progress=False)
    assert inv["design"] is not None and inv["feasible_design"]
    u = np.array([math.log(inv["design"]["pattern.bump_radius"] / r_ref),
                  math.log(inv["design"]["coating.p_crit"] / p_ref)])
    e_r, e_p = exps
    u_star, w = _closest(e_r, e_p, math.log(3.0), r_ref, r_s)
    # the design's F_trans by the power law: never below the target (its bisected F_trans,
    # the superlubric end of its bracket, is >= target), at most 3 RTOL above it (the
    # feasibility step aims at g = RTOL, g is known to RTOL, the bracket is RTOL wide)
    f_design = f_ref * math.exp(e_r * w(u[0]) + e_p * u[1])
    assert target * (1 - 1e-6) <= f_design <= target * (1 + 3 * RTOL)
    # the distance to the optimum: along the contour's normal the 3 RTOL above, over
    # |grad ln F| = |(e_R, e_P)|; along it the constraint gradient's direction error,
    # RTOL / FD_STEP (the noise of g over the difference step) over |grad ln F|, times |u*|
    grad = math.hypot(e_r, e_p)
    tol = 3 * RTOL / grad + float(np.linalg.norm(u_star)) * (RTOL / FD_STEP) / grad
    assert np.linalg.norm(u - u_star) <= tol, (u, u_star, tol)
    assert inv["distance"] <= float(np.linalg.norm(u_star)) + 3 * RTOL / grad


def test_inverse_design_reports_an_unreachable_target(tmp_path):
    sc = from_dict({"load": {"normal_load": ["1 uN"]}, "design": {
        "f_trans_min": "1e5 N", "free": {"coating.p_crit": ["1 GPa", "4 GPa"]}}})
    inv = inverse_design(sc, tmp_path / "inv", "series", progress=False)
    assert inv["design"] is None and "no design within the bounds" in inv["note"]


@pytest.mark.parametrize("text, fragment", [
    ('[sweep]\n"coating.p_crit" = ["2 GPa", "4 GPa"]\n', "exactly two keys, the scene has 1"),
    ('[sweep]\n"coating.p_crit" = {from = "1 GPa", to = "4 GPa", count = 1}\n'
     '"pattern.bump_radius" = ["4 um", "5 um"]\n', "count = 1: expected an integer >= 2"),
    ('[sweep]\n"coating.p_crit" = {from = "1 GPa", to = "4 GPa", count = 3, spacing = "cubic"}\n'
     '"pattern.bump_radius" = ["4 um", "5 um"]\n', "spacing = 'cubic'"),
    ('[sweep]\n"coating.p_crit" = {from = "1 GPa", to = "4 GPa", num = 3}\n'
     '"pattern.bump_radius" = ["4 um", "5 um"]\n', "unknown: num"),
    ('[sweep]\n"coating.pcrit" = ["2 GPa"]\n"pattern.bump_radius" = ["4 um"]\n', "coating.pcrit"),
    ('[design]\nf_trans_min = "1 N"\ngoal = 2\n', "[design] goal: unknown key"),
    ('[design]\nf_trans_min = "1 N"\n[design.free]\n"pattern.bump_radius" = ["6 um", "10 um"]\n',
     "reference design's value 5e-06 lies outside"),
    ('[design]\n[design.free]\n"pattern.bump_radius" = ["3 um", "10 um"]\n', "f_trans_min: missing"),
    ("", "neither a two-key [sweep]"),
])
def test_bad_design_input_is_one_line(tmp_path, capsys, text, fragment):
    scene = tmp_path / "bad.toml"
    scene.write_text('[load]\nnormal_load = ["1 mN"]\n' + text)
    assert main(["design", str(scene), "--out", str(tmp_path / "o"), "--no-plots", "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert fragment in err and len(err.splitlines()) == 1, err


def test_unknown_model_is_an_input_error():
    from continuum.studies.design.study import model_name
    with pytest.raises(InputError, match="--model 'spring'"):
        model_name("spring")


def test_a_design_map_makes_a_report(tmp_path):
    scene = tmp_path / "map.toml"
    scene.write_text(MAP)
    assert main(["design", str(scene), "--out", str(tmp_path / "map"), "--quiet"]) == 0
    assert main(["report", str(tmp_path)]) == 0
    page = (tmp_path / "report.html").read_text()
    assert "Design map and inverse design (superlub design)" in page
    assert "Exponents of F_trans" in page and page.count("<img") == 2     # the F_trans and COF maps
    assert "Load points" not in page                # the cells are in the maps, not in 8 rows


def test_inverse_design_meets_a_friction_target_where_a_bisection_puts_it(tmp_path):
    """COF <= 0.1 at 30 mN (tethered reduction, pointwise rule), P_crit free in [1, 6] GPa
    from the paper's 2 GPa (COF 0.094 there, so infeasible at 1.9 GPa): the COF falls with
    P_crit, so the closest feasible design is the P_crit where COF = 0.1. A bisection of
    direct QuasiStatic solves (no inverse-design code) finds it; the design lies on the
    feasible side within 1e-3 in ln P_crit (SLSQP's forward differences of 2 % on a smooth
    COF, then the feasibility step)."""
    from dem_ref.quasistatic import QuasiStatic
    base = {"load": {"normal_load": ["1 mN"]}, "coating": {"p_crit": "1.9 GPa"}, "dem": {"qs_positions": 4}}
    sc = from_dict(dict(base, design={"cof_max": 0.1, "cof_load": "30 mN",
                                      "free": {"coating.p_crit": ["1 GPa", "6 GPa"]}}))
    inv = inverse_design(sc, tmp_path / "inv", "tethered", progress=False)
    assert inv["targets"] == ["COF"] and inv["reference_cof"] > 0.1
    assert inv["design"] is not None and inv["feasible_design"] and inv["design_cof"] <= 0.1

    def cof(p):
        return QuasiStatic(from_dict(dict(base, coating={"p_crit": p}))).solve(0.03).cof
    lo, hi = 1.9e9, 6e9
    while hi / lo > 1 + 1e-6:
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if cof(mid) > 0.1 else (lo, mid)
    assert math.log(inv["design"]["coating.p_crit"] / hi) == pytest.approx(0.0, abs=1e-3)
    assert inv["design"]["coating.p_crit"] >= lo


def test_a_friction_target_needs_its_load_and_a_model_with_friction(tmp_path):
    with pytest.raises(SceneError, match="cof_load: missing"):
        from_dict({"design": {"cof_max": 0.1, "free": {"coating.p_crit": ["1 GPa", "6 GPa"]}}})
    sc = from_dict({"design": {"cof_max": 0.1, "cof_load": "30 mN", "free": {"coating.p_crit": ["1 GPa", "6 GPa"]}}})
    with pytest.raises(InputError, match="series model has no COF"):
        inverse_design(sc, tmp_path / "inv", "series", progress=False)


GRADED_MAP = """[pattern]
radius_grading = {to = "5 um", over = "20 um"}
[load]
normal_load = ["1 mN"]
[sweep]
"pattern.radius_grading.to" = ["5 um", "8 um"]
"coating.p_crit" = ["2 GPa", "4 GPa"]
"""


def test_a_design_map_over_a_gradings_end_radius(tmp_path):
    """[sweep] "pattern.radius_grading.to" (a grading's key) is a map axis: each cell's scene
    carries the grading with that end radius; the cells at to = bump_radius are the plain
    lattice's F_trans bit for bit (the grading is then none); F_trans grows with the end
    radius (larger outer bumps); the operating point is the ungraded pattern (to = 5 um);
    the report draws the map. Sweeping a grading the scene does not set is one line."""
    scene = tmp_path / "graded.toml"
    scene.write_text(GRADED_MAP)
    assert main(["design", str(scene), "--out", str(tmp_path / "map"), "--quiet"]) == 0
    res = json.loads((tmp_path / "map" / "results.json").read_text())
    assert res["operating_point"] == {"pattern.radius_grading.to": 5e-6, "coating.p_crit": 2e9}
    f = np.array(res["maps"]["f_trans"], dtype=float)
    for j, p_crit in enumerate(("2 GPa", "4 GPa")):
        cell = tmp_path / f"plain{j}.toml"
        cell.write_text(f'[coating]\np_crit = "{p_crit}"\n[load]\nnormal_load = ["1 mN"]\n')
        assert main(["dem", str(cell), "--out", str(tmp_path / f"dem{j}"), "--no-plots", "--quiet"]) == 0
        (plain,) = json.loads((tmp_path / f"dem{j}" / "results.json").read_text())["f_trans"]
        assert f[0, j] == plain["value"] and f[1, j] > f[0, j]
    assert main(["report", str(tmp_path / "map")]) == 0
    assert (tmp_path / "map" / "design_f_trans.png").exists()
    with pytest.raises(SceneError, match=r"\[sweep\] pattern.radius_grading.to: \[pattern\] has no radius_grading"):
        from_dict({"sweep": {"pattern.radius_grading.to": ["5 um", "8 um"]}})


def test_inverse_design_over_a_gradings_end_radius(tmp_path):
    """A grading's key is a free key of the inverse design: F_trans >= 12 mN (tethered, 1 mN
    start, P_crit 2 GPa) with "pattern.radius_grading.to" free in [5, 12] um from the plain
    lattice (to = bump_radius = 5 um, F_trans 11.1 mN, docs/design.md). F_trans grows with the
    end radius, so the closest design is the end radius where F_trans = 12 mN: a bisection of
    direct transition searches (dem_ref.transition on QuasiStatic, no inverse-design code)
    finds it; the design lies on the feasible side within 1e-3 in ln(to) (the feasibility step
    aims at g = RTOL over the local exponent d ln F / d ln to, ~1). A free grading key of a
    scene without that grading is one line."""
    from dem_ref.quasistatic import QuasiStatic
    from dem_ref.transition import transition_load
    base = {"pattern": {"radius_grading": {"to": "5 um", "over": "20 um"}}, "load": {"normal_load": ["1 mN"]}}
    free = {"pattern.radius_grading.to": ["5 um", "12 um"]}
    sc = from_dict(dict(base, design={"f_trans_min": "12 mN", "free": free}))
    inv = inverse_design(sc, tmp_path / "inv", "tethered", progress=False)
    assert inv["design"] is not None and inv["feasible_design"]

    def f_trans(to):
        grading = {"to": f"{to!r} m", "over": "20 um"}
        return transition_load(QuasiStatic(from_dict(dict(base, pattern={"radius_grading": grading}))), 1e-3)["value"]
    assert f_trans(5e-6) < 0.012
    lo, hi = 5e-6, 12e-6
    while hi / lo > 1 + 1e-5:
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if f_trans(mid) < 0.012 else (lo, mid)
    to = inv["design"]["pattern.radius_grading.to"]
    assert math.log(to / hi) == pytest.approx(0.0, abs=1e-3) and to >= lo
    with pytest.raises(SceneError, match=r"\[design.free\] pattern.radius_grading.to: \[pattern\] has no radius_grad"):
        from_dict({"design": {"f_trans_min": "12 mN", "free": free}})


LATTICE_MAP = """[pattern]
{pattern}
[load]
normal_load = ["1 mN"]
[sweep]
"pattern.lattice" = ["hex", "square"]
"coating.p_crit" = ["2 GPa", "4 GPa"]
"""


def test_a_map_of_hex_against_square_at_equal_density(tmp_path):
    """[sweep] "pattern.lattice" = ["hex", "square"] is a map axis (a choice: lines per
    lattice, no exponent along it). With [pattern] areal_density the two lattices have the
    same bumps per area, and F_trans is n_A times a lattice-free factor in both the S and the
    O limit (F_S = pi n_A R_s f_c^2 / K_z, F_O ∝ n_A, docs/model.md section 3): hex and square
    agree within 0.3 % (the lattices' discreteness at ~80 contacts; measured 0.09 %). At the
    same pitch instead, the ratio is the density ratio 2 / sqrt(3) within 1 % (measured
    1.149-1.155). A pitch beside the density is one line."""
    f = {}
    for how, pattern in (("density", 'areal_density = "1.283e5 1/mm^2"'), ("pitch", 'pitch = "3 um"')):
        scene = tmp_path / f"{how}.toml"
        scene.write_text(LATTICE_MAP.format(pattern=pattern))
        assert main(["design", str(scene), "--out", str(tmp_path / how), "--quiet"]) == 0
        res = json.loads((tmp_path / how / "results.json").read_text())
        assert list(res["exponents"]) == ["coating.p_crit"]
        f[how] = np.array(res["maps"]["f_trans"], dtype=float)
    np.testing.assert_allclose(f["density"][0] / f["density"][1], 1.0, atol=3e-3)
    np.testing.assert_allclose(f["pitch"][0] / f["pitch"][1], 2 / math.sqrt(3), rtol=1e-2)
    assert main(["report", str(tmp_path / "density")]) == 0
    assert (tmp_path / "density" / "design_f_trans.png").exists()
    with pytest.raises(SceneError, match=r"pitch and areal_density: give one"):
        from_dict({"pattern": {"pitch": "2 um", "areal_density": "1.283e5 1/mm^2"}})


def test_inverse_design_chooses_the_lattice(tmp_path):
    """[design.free] "pattern.lattice" = ["hex", "square"] beside a real key: one inverse design
    per lattice, each the inverse design of that lattice's scene alone (the same design to
    the bit), and the result the one closest to its reference. At equal pitch the square
    lattice has sqrt(3)/2 of hex's bumps per area, so it needs the larger radius change to
    reach F_trans >= 15 mN: hex is chosen. The report names the choice."""
    base = {"load": {"normal_load": ["1 mN"]}}
    free = {"pattern.bump_radius": ["3 um", "10 um"]}
    target = {"f_trans_min": "15 mN"}
    choice = dict(free, **{"pattern.lattice": ["hex", "square"]})
    inv = inverse_design(from_dict(dict(base, design=dict(target, free=choice))), tmp_path / "inv", "tethered",
                         progress=False)
    alone = {lat: inverse_design(from_dict(dict(base, pattern={"lattice": lat}, design=dict(target, free=free))),
                                 tmp_path / lat, "tethered", progress=False) for lat in ("hex", "square")}
    for r in inv["by_choice"]:
        assert r["design"] == alone[r["choice"]["pattern.lattice"]]["design"] and r["feasible_design"]
    assert alone["square"]["distance"] > alone["hex"]["distance"]
    assert inv["choice"] == {"pattern.lattice": "hex"} and inv["design"] == alone["hex"]["design"]
    scene = tmp_path / "choice.toml"
    scene.write_text('[load]\nnormal_load = ["1 mN"]\n[design]\nf_trans_min = "15 mN"\n[design.free]\n'
                     '"pattern.bump_radius" = ["3 um", "10 um"]\n"pattern.lattice" = ["hex", "square"]\n')
    assert main(["design", str(scene), "--out", str(tmp_path / "run"), "--quiet"]) == 0
    assert main(["report", str(tmp_path / "run")]) == 0
    assert "the closest: pattern.lattice = hex" in (tmp_path / "run" / "report.md").read_text()
