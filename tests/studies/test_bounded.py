"""Every scene a result or a one-line error, in bounded time and memory (docs/scenes.md,
"Ranges and budgets").

The property: a scene drawn across every key's range (continuum.scene.strategies, from the
schema's own metadata) through ``api.reduction_point`` in its own process, under an
address-space limit and a wall-clock limit, ends in a result (finite numbers), a recorded
failed point with a one-line error, or a one-line InputError, never a traceback, a kill or
a hang. Beside it: the size estimates against the sizes the solvers build, the physical range
said the same way by the CLI and the API, the F_trans search stopping at the range, and the
scene's and the API's names of the models.
"""
import json
import math
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from point_probe import probe

from continuum import api
from continuum.cli.main import main
from continuum.scene import SceneError, from_dict
from continuum.scene.schema import SECTIONS, fields_of
from continuum.scene.strategies import field_values, scene_dicts
from dem_ref import sizing
from dem_ref.errors import BeyondRange, InputError
from dem_ref.halfspace import HalfSpace
from dem_ref.params import Load
from dem_ref.quasistatic import QuasiStatic
from dem_ref.transition import transition_load

ROOT = Path(__file__).resolve().parents[2]
# Per point: the address space a point may map (numba and numpy reserve ~1 GB of it before a
# solve), the resident memory it may reach (a point at the default [dem] max_bumps = 2.5e5:
# ~0.2 GB over the ~0.15 GB baseline, sizing.BYTES_PER_BUMP) and its wall time (the slowest
# point at the default budgets, a half-space F_trans search probing loads near the bump
# budget: about ten solves of ~20 s; a hang, the failure this guards against, ran 17 min).
ADDRESS_SPACE = 4 << 30
RESIDENT = 1 << 30
SECONDS = 400.0
LOADS = field_values(fields_of(Load)["normal_load"])
# the dynamic protocol's time is bounded by [dem] max_steps x max_bumps (tens of minutes at
# the defaults, the paper's protocol itself is 1.2e7 steps): its refusals are tested directly
QUASISTATIC = {"dem": {"mode": "quasistatic"}}


def _check_outcome(res):
    assert res["outcome"] in ("result", "failed", "input_error"), res
    if res["outcome"] != "result":
        assert res["error"] and "\n" not in res["error"], res
    assert res["peak_rss"] < RESIDENT, res


def _property(scene, load):
    with tempfile.TemporaryDirectory() as tmp:
        _check_outcome(probe(scene, load, Path(tmp) / "out", memory=ADDRESS_SPACE, seconds=SECONDS))


@settings(max_examples=6, derandomize=True, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(scene=scene_dicts(fixed=QUASISTATIC), load=LOADS)
def test_every_scene_ends_in_a_result_or_a_one_line_error(scene, load):
    _property(scene, load)


@pytest.mark.slow
@settings(max_examples=80, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow])
@given(scene=scene_dicts(fixed=QUASISTATIC), load=LOADS)
def test_every_scene_ends_in_a_result_or_a_one_line_error_many(scene, load):
    _property(scene, load)


def test_every_numeric_key_has_a_finite_range():
    """The strategies draw every key from its range: a key without one would not be covered."""
    for sec, cls in SECTIONS.items():
        for name, meta in fields_of(cls).items():
            if meta["kind"] in (int, float):
                assert math.isfinite(meta["lo"]) and math.isfinite(meta["hi"]), f"[{sec}] {name}"


@given(scene_dicts(sections=["pattern", "slider", "load"]))
@settings(max_examples=40, derandomize=True, deadline=None, database=None)
def test_the_strategies_draw_inside_each_range(scene):
    """A drawn value is one the reader accepts key by key (a cross-field rule may still refuse)."""
    try:
        from_dict(scene)
    except SceneError as exc:
        assert "out of range" not in str(exc) and "not an allowed choice" not in str(exc), exc


# --- the estimates against what the solvers build ----------------------------------------
@pytest.mark.parametrize("cls", [QuasiStatic, HalfSpace])
@pytest.mark.parametrize("sections,load", [
    ({}, 1.0),                                                     # the paper's pattern at 1 N
    ({"pattern": {"pitch": "1 um"}, "slider": {"radius": "2 mm"}}, 0.3),
    ({"pattern": {"height_scatter": "100 nm", "orientation": "30 deg"}}, 0.05),
    ({"pattern": {"orientation": "17 deg"}}, 0.05),                # no lattice vector along x
])
def test_the_bump_estimate_is_the_bumps_generated(cls, sections, load):
    """candidate_bumps against the bumps the solver generated: never below them (a budget must
    not admit what does not fit; the estimate counts a row of sites along each edge, an upper
    bound of a lattice's sites in a rectangle) and above by less than 15 % (the edge rows'
    share, ~p/r: 2-8 % on these regions of 700-6000 bumps, 1 % from 1e5)."""
    solver = cls(from_dict(sections))
    estimate = sizing.candidate_bumps(solver, load)
    solver.solve(load)
    assert 0.85 * estimate < len(solver._bumps) <= estimate


@pytest.fixture(scope="module")
def compiled():
    """numba's cache filled in a process of its own: a compile's memory peak is no solve's."""
    code = ("from continuum.scene import from_dict\nfrom dem_ref.halfspace import HalfSpace\n"
            "from dem_ref.quasistatic import QuasiStatic\n"
            "for cls in (QuasiStatic, HalfSpace):\n    cls(from_dict({})).solve(1e-3)\n")
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)


@pytest.mark.parametrize("model,pitch,load,positions", [
    ("tethered", "0.3 um", 1000.0, 8),
    pytest.param("tethered", "0.3 um", 1000.0, 2, marks=pytest.mark.slow),
    pytest.param("halfspace", "1 um", 60.0, 8, marks=pytest.mark.slow)])
def test_the_memory_estimate_is_the_memory_used(compiled, model, pitch, load, positions):
    """sizing.point_bytes against the resident memory a solve adds in a fresh process (the rise
    of its peak, VmHWM, over that after a small warm solve), at 3.2e5-4.4e5 bumps: within
    0.8-1.25x (the model's fit: -10/+13 %; measured 0.92-0.99, the same in repeated runs)."""
    code = f"""
import json
from continuum.scene import from_dict
from dem_ref.halfspace import HalfSpace
from dem_ref.quasistatic import QuasiStatic
from dem_ref.sizing import point_bytes
from point_probe import peak_rss
cls = {{"tethered": QuasiStatic, "halfspace": HalfSpace}}["{model}"]
cls(from_dict({{}})).solve(1e-3)
base = peak_rss()
s = cls(from_dict({{"pattern": {{"pitch": "{pitch}"}}, "dem": {{"qs_positions": {positions}, "max_bumps": 10 ** 6}}}}))
estimate = point_bytes(s, {load})
s.solve({load})
print(json.dumps([len(s._bumps), estimate, peak_rss() - base]))
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT,
                         env=dict(os.environ, PYTHONPATH=str(ROOT / "tests" / "studies")))
    n, estimate, grown = json.loads(out.stdout)
    assert n > 3e5
    assert 0.8 < grown / estimate < 1.25, grown / estimate


def test_the_bem_grid_is_the_planned_one(scene_factory):
    """The boundary elements' budget counts the cells solve_point allocates: its record's grid."""
    from continuum.bem.grid import plan_grid
    from continuum.bem.point import solve_point
    sc = scene_factory(load={"normal_load": "0.3 mN"}, continuum={"method": "bem", "sliding": "no"},
                       bem={"cells_per_radius": 3})
    grid = plan_grid(sc, 3e-4, 0)
    rec, _ = solve_point(sc, 3e-4, 0, progress=False)
    assert rec["cells"] == grid.cells == rec["grid"][0] * rec["grid"][1]
    with pytest.raises(InputError, match=r"\[bem\] max_cells = 100: .*cells"):
        plan_grid(sc.replace({"bem.max_cells": 100}), 3e-4, 0)


# --- the range, the same from the CLI and the API ------------------------------------------
def _scene_file(tmp_path, text):
    path = tmp_path / "s.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("text,needle", [
    ('[slider]\nradius = "0.5 mm"\n[load]\nnormal_load = "100 N"\n', "buries the slider"),
    ('[pattern]\npitch = "1e300 um"\n', "[pattern] pitch"),
    ('[pattern]\npitch = "20 um"\n', "outside the cap model"),
    ('[load]\nnormal_load = "1 mN"\n[dem]\nmax_bumps = 100\n', "[dem] max_bumps = 100"),
])
def test_the_cli_and_the_api_refuse_with_the_same_line(tmp_path, capsys, text, needle):
    path = _scene_file(tmp_path, text)
    assert main(["dem", str(path), "--out", str(tmp_path / "out"), "--no-plots", "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and needle in err and err.startswith("superlub dem: error: ")
    with pytest.raises(InputError) as exc:
        api.reduction(path, out=tmp_path / "api")
    assert err.endswith(str(exc.value))
    assert not (tmp_path / "out" / "points").exists()          # refused before the first solve


@pytest.mark.parametrize("cls,sections,bound", [
    (QuasiStatic, {"slider": {"radius": "0.5 mm"}}, "contact radius"),
    (HalfSpace, {"slider": {"radius": "0.5 mm"}}, "contact radius"),
    (HalfSpace, {"dem": {"max_bumps": 20000}}, "bumps"),
])
def test_the_range_states_the_largest_load(scene_factory, cls, sections, bound):
    """load_limit is where the first bound binds: the predicted contact radius reaches a
    tenth of R_s, or the candidate region [dem] max_bumps bumps; just above it a solve is
    refused with that limit, at it the solve runs."""
    solver = cls(scene_factory(**sections))
    limit = solver.load_limit()
    if bound == "bumps":
        assert sizing.candidate_bumps(solver, limit) == pytest.approx(20000, rel=1e-4)
    else:
        assert sizing.contact_radius(solver, limit) == pytest.approx(0.1 * solver.scene.slider.radius, rel=1e-5)
    with pytest.raises(BeyondRange, match=re.escape(f"allowed: F_N <= {limit:.3g} N")):
        solver.solve_at(1.0001 * limit, 0.0)
    assert len(solver.solve_at(limit, 0.0).force) > 100


def test_fe_refuses_a_buried_slider_in_one_line(tmp_path, capsys):
    """superlub fe on scenes/default.toml at 1e9 N (outside the scene reader's load range) and
    at 1e4 N (inside it, but the slider would be buried): one line each, before any mesh."""
    default = (ROOT / "scenes" / "default.toml").read_text()
    for load, needle in (("1e9 N", "[load] normal_load[0] = '1e9 N': out of range"), ("1e4 N", "buries the slider")):
        path = _scene_file(tmp_path, re.sub(r"^normal_load = .*$", f'normal_load = ["{load}"]', default, flags=re.M))
        assert main(["fe", str(path), "--out", str(tmp_path / "fe"), "--no-fields", "--quiet"]) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith("superlub fe: error: ") and "\n" not in err and needle in err, err
    assert not (tmp_path / "fe" / "points").exists()


@pytest.mark.parametrize("dem,needle", [
    ({"timestep": "1e-15 s"}, "[dem] max_steps = 20000000: the dynamic run at F_N = 0.001 N takes 1.2e+11 steps"),
    ({"sliding_velocity": "1000 m/s", "sliding_time": "1 ms"}, "[dem] max_bumps = 250000: the dynamic run"),
])
def test_the_dynamic_protocol_is_refused_beyond_its_budgets(tmp_path, capsys, dem, needle):
    """Too many time steps ([dem] max_steps) or a sliding band of too many particles ([dem]
    max_bumps: 1 m of sliding): one line before the first step."""
    text = "[load]\nnormal_load = \"1 mN\"\n[dem]\nmode = \"dynamic\"\n" + "".join(
        f'{k} = "{v}"\n' for k, v in dem.items())
    path = _scene_file(tmp_path, text)
    assert main(["dem", str(path), "--out", str(tmp_path / "out"), "--no-plots", "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and needle in err, err


# --- the F_trans search at the range ------------------------------------------------------
def test_f_trans_beyond_the_range_is_an_outcome(scene_factory):
    """Soft tethers under a small slider: the transition lies where the slider is buried;
    the search ends at the limit with its note instead of a crash."""
    sc = scene_factory(tethers={"k_z": "200 N/m"}, slider={"radius": "1 mm"}, coating={"p_crit": "4 GPa"})
    solver = QuasiStatic(sc)
    res = transition_load(solver, 1e-3)
    assert res["value"] is None and res["range_limit"] == solver.load_limit()
    assert res["note"] == f"F_trans beyond the model's range (above {solver.load_limit():.4g} N)"
    assert solver.superlubric(solver.load_limit())


def test_a_search_starting_beyond_the_coupling_is_an_outcome(scene_factory):
    """The half-space reduction whose microcontacts at the search's start already leave its
    point-load coupling (1.17 x p/2; a draw of bench/bounded.py's issue row): a note, not a
    failure."""
    sc = scene_factory(pattern={"pitch": "1.894 um", "bump_radius": "27.68 um"},
                       material={"youngs_modulus": "500.1 GPa"}, slider={"radius": "0.2046 mm"},
                       coating={"p_crit": "18.67 GPa"})
    res = transition_load(HalfSpace(sc), 0.3012)
    assert res["value"] is None and res["evaluations"] == 1
    assert res["note"].startswith("no F_trans within the model's range: its start 0.3012 N is beyond it")


def test_a_design_map_marks_the_cells_beyond_the_range(tmp_path):
    """A cell whose load exceeds its bump budget is recorded and marked out of range; the
    others are solved, and the map is not a failure."""
    scene = _scene_file(tmp_path, '[load]\nnormal_load = ["1 mN", "3 N"]\n[dem]\nqs_positions = 2\n'
                                  '[sweep]\n"pattern.pitch" = ["3 um", "0.3 um"]\n"dem.max_bumps" = [250000, 20000]\n')
    assert main(["design", str(scene), "--out", str(tmp_path / "map"), "--no-plots", "--quiet"]) == 0
    res = json.loads((tmp_path / "map" / "results.json").read_text())
    refused = [p for p in res["points"] if p.get("out_of_range")]
    assert refused and all("max_bumps" in p["error"] for p in refused)
    assert res["failed"] == 0 and res["out_of_range"] == len(refused)
    in_range = np.array(res["maps"]["in_range"], dtype=bool)
    assert in_range[0, 0] and not in_range[1, 1]


# --- one vocabulary -----------------------------------------------------------------------
def test_the_scene_and_the_api_take_each_others_model_names(tmp_path):
    old = from_dict({"tethers": {"model": "independent"}})
    assert old.tethers.model == "tethered" == from_dict({"tethers": {"model": "tethered"}}).tethers.model
    a = api.reduction_point({"load": {"normal_load": "1 mN"}}, "1 mN", model="independent", out=tmp_path / "a")
    b = api.reduction_point({"load": {"normal_load": "1 mN"}}, "1 mN", model="tethered", out=tmp_path / "b")
    assert a.pmax_max == b.pmax_max and a.params == b.params
    res = json.loads((tmp_path / "a" / "results.json").read_text())
    assert res["model"] == "tethered" and res["scene"]["tethers"]["model"] == "tethered"
    with pytest.raises(SceneError, match="the old name of 'tethered'"):
        from_dict({"tethers": {"model": "springs"}})


def test_every_choice_the_scene_takes_the_cli_takes():
    """--model of superlub dem and design takes every name [tethers] model takes."""
    from continuum.cli.main import build_parser
    from dem_ref.params import Tethers, choice_names
    for name in choice_names(Tethers, "model"):
        for cmd in ("dem", "design"):
            assert build_parser().parse_args([cmd, "s.toml", "--model", name]).model == name
