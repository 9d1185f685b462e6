"""compare's analysis: its verdicts follow from the numbers.

The continuum run is stood in for by a reduction run written in the FE's per-bump
format (ids, x, y, force): the same model must pass every check, and a tethered
reduction with a deliberately wrong K_z (/ 100) must fail the per-bump force and
contact-count checks it should fail.
"""
import json

import numpy as np
import pytest

from continuum.results import format_load
from continuum.scene import from_dict
from continuum.studies.compare import analyse
from continuum.studies.dem import run_dem
from continuum.studies.matching import matched_forces
from continuum.studies.transition import bracketed_f_trans
from continuum.studies.verdicts import holding_range, verdict

LOADS = ("1 mN", "3 mN", "10 mN")


def _as_fe(directory, results):
    """Rewrite a dem run's per-contact arrays in the FE's per-bump format, in place."""
    for p in results["points"]:
        f = directory / p["arrays"]
        a = dict(np.load(f))
        np.savez(f, ids=a["ids"], x=a["site"][:, 0], y=a["site"][:, 1], force=a["force"],
                 pmax=a["pmax"])
        # the continuum's slider stands over the origin: its count and peak pressure are
        # those of the stored position-0 contacts, not the period averages
        p["n_contacts"], p["pmax_max"] = float(len(a["force"])), float(np.max(a["pmax"]))
    return results


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("cmp")
    sc = from_dict({"load": {"normal_load": list(LOADS)}, "continuum": {"sliding": "no"}})
    out = {}
    for name, k_z in (("tethered", None), ("right", None), ("wrong", 1.1e3)):
        s = sc if k_z is None else sc.replace({"tethers.k_z": k_z})
        out[name] = (root / name, run_dem(s, root / name, progress=False))
    _as_fe(*out["right"])
    _as_fe(*out["wrong"])
    out["halfspace"] = out["tethered"]
    return sc, out


def _checks(res):
    return {(v["model"], v["quantity"], v["load"]): v["passed"] for v in res["verdicts"]}


def test_same_model_passes_every_check(runs):
    sc, r = runs
    res = analyse(sc, dict(tethered=r["tethered"], halfspace=r["halfspace"], fe=r["right"]))
    assert all(v["passed"] for v in res["verdicts"]), [v for v in res["verdicts"] if not v["passed"]]
    assert res["holds"]["range"] == [1e-3, 1e-2]
    assert res["calibration"]["k_z_fit"] == pytest.approx(sc.tethers.k_z, rel=0.05)
    json.dumps(res)                      # results are data


def test_wrong_kz_fails_the_checks_it_should(runs):
    sc, r = runs
    res = analyse(sc, dict(tethered=r["tethered"], halfspace=r["halfspace"], fe=r["wrong"]))
    checks = _checks(res)
    for model in ("tethered", "halfspace"):
        for load in (1e-3, 3e-3, 1e-2):
            assert checks[(model, "forces", load)] is False
            assert checks[(model, "n_contacts", load)] is False
    assert res["holds"]["range"] is None
    # the calibration finds the K_z the "continuum" was made with
    assert res["calibration"]["k_z_fit"] == pytest.approx(1.1e3, rel=0.05)


def test_fitted_kz_is_a_minimum_of_its_cost(runs):
    """fit_kz returns the cost at the K_z it returns, and that cost is below the cost 1 %
    to either side (a minimum, not just a stopping point of the search)."""
    from continuum.studies.calibration import fit_kz, kz_cost
    from continuum.studies.matching import load_arrays
    sc, r = runs
    directory, fe = r["wrong"]
    arrays = [load_arrays(directory, p) for p in fe["points"]]
    k, cost = fit_kz(sc, fe["points"], arrays)
    assert cost == kz_cost(sc, fe["points"], arrays, k)
    assert cost < kz_cost(sc, fe["points"], arrays, 1.01 * k)
    assert cost < kz_cost(sc, fe["points"], arrays, 0.99 * k)


def test_verdict_rows_follow_the_numbers():
    v = verdict("pmax_max", 1.029e9, 1.0e9, load=1e-3)
    assert v["passed"] and v["difference"] == pytest.approx(0.029) and v["tolerance"] == 0.03
    assert not verdict("pmax_max", 1.031e9, 1.0e9)["passed"]
    assert verdict("n_contacts", 2.0, 1.0, floor=1.0)["passed"]       # one bump of slack
    assert not verdict("F_trans", None, 0.1, tol_key="f_trans")["passed"]


def test_f_trans_interpolation_between_bracketing_loads():
    pts = [dict(normal_load=f, pmax_max=2e9 * (f / 1e-2) ** 0.2) for f in (1e-3, 1e-2, 1e-1)]
    value, note, (lo, hi, slope) = bracketed_f_trans(pts, 2.5e9)
    assert note == "interpolated" and (lo["normal_load"], hi["normal_load"]) == (1e-2, 1e-1)
    assert value == pytest.approx(1e-2 * 1.25 ** 5, rel=1e-12)      # exact for a power law
    assert slope == pytest.approx(0.2, rel=1e-12)
    assert bracketed_f_trans(pts, 9e9)[:2] == (None, "above 0.1 N")


def test_matched_forces_fill_open_bumps_with_zero():
    fe = dict(ids=np.array([1, 2, 3]), x=np.zeros(3), y=np.array([0.0, 1.0, 2.0]),
              force=np.array([3.0, 2.0, 1.0]))
    ids, r, f_dem, f_fe = matched_forces(dict(ids=np.array([2, 1]), force=np.array([5.0, 4.0])), fe)
    assert f_dem.tolist() == [4.0, 5.0, 0.0] and r.tolist() == [0.0, 1.0, 2.0]


def test_a_compare_result_makes_a_report(runs, tmp_path):
    """The report reads compare's results (per-model F_trans, verdicts for both models)."""
    from continuum.cli.main import main
    from continuum.results import write_json
    sc, r = runs
    res = analyse(sc, dict(tethered=r["tethered"], halfspace=r["halfspace"], fe=r["right"]))
    assert {(v["model"], v["quantity"]) for v in res["verdicts"]} >= {("tethered", "forces"), ("halfspace", "forces")}
    assert all("half-space" not in v["quantity"] for v in res["verdicts"])     # the model is a field
    write_json(tmp_path / "compare" / "results.json", dict(res, scene=sc.to_dict()))
    assert main(["report", str(tmp_path)]) == 0
    page = (tmp_path / "report.html").read_text()
    assert "Transition load F_trans" in page and "Verdict: " in page
    md = (tmp_path / "report.md").read_text()
    # every check: one row per reduction, load and quantity, the reduction in its own column
    for model in ("tethered", "half-space"):
        for load in ("1", "3", "10"):
            assert f"| {model} | forces | {load} |" in md, (model, load)


def test_a_results_json_of_the_older_verdict_format_still_reads(runs, tmp_path):
    """A results.json written before verdict rows carried their model (the half-space's
    quantity suffixed " (half-space)") makes the same report rows."""
    from continuum.cli.main import main
    from continuum.results import verdict_rows, write_json
    sc, r = runs
    res = analyse(sc, dict(tethered=r["tethered"], halfspace=r["halfspace"], fe=r["right"]))
    old = [{k: v for k, v in dict(row, quantity=row["quantity"] + (" (half-space)" if row["model"] == "halfspace"
                                                                    else "")).items() if k != "model"}
           for row in res["verdicts"]]
    assert verdict_rows(old) == res["verdicts"]
    pages = {}
    for name, verdicts in (("new", res["verdicts"]), ("old", old)):
        write_json(tmp_path / "compare" / "results.json", dict(res, scene=sc.to_dict(), verdicts=verdicts))
        assert main(["report", str(tmp_path)]) == 0
        pages[name] = (tmp_path / "report.md").read_text()
    assert pages["old"] == pages["new"]


def test_holding_range_is_the_unbroken_run_of_passing_loads():
    """A reduction that passes at 1-5 mN, fails at 10 mN and passes again at 30 mN holds
    over 1-5 mN (the longest unbroken run), not 1-30 mN."""
    holds = [(0.03, True), (0.001, True), (0.002, True), (0.005, True), (0.01, False)]
    assert holding_range(holds) == [0.001, 0.005]
    assert holding_range([(0.001, False), (0.002, True), (0.005, True)]) == [0.002, 0.005]
    assert holding_range([(0.001, False)]) is None


@pytest.mark.parametrize("f_n, text", [(0.017, "17 mN"), (0.3, "0.3 N"), (2.12, "2.12 N"),
                                        (2.5e-6, "2.5 uN"), (1e-3, "1 mN")])
def test_loads_print_in_the_unit_people_write(f_n, text):
    assert format_load(f_n) == text


def test_cross_check_matches_bumps_by_id_and_refuses_other_bodies(tmp_path):
    """--cross-check: the other method's bumps matched by id to the compare's continuum,
    over the bumps touching in either, as shares of the compare continuum's largest force
    and P_max (numbers worked by hand below); a run of other bodies is refused naming the
    section; a run that left no results is recorded as a note, not an error."""
    from continuum.results import write_json
    from continuum.studies.cross_check import cross_check
    from dem_ref.errors import InputError
    sc = from_dict({"load": {"normal_load": ["1 mN", "2 mN"]}}).to_dict()
    ref_dir, fe_dir = tmp_path / "bem", tmp_path / "fe"
    for d, ids, force, pmax in ((ref_dir, [7, 3, 5, 9], [4.0, 2.0, 1.0, 0.0], [2.0, 1.6, 1.2, 0.0]),
                                (fe_dir, [3, 7, 5, 9], [2.0, 4.04, 0.0, 0.1], [1.6, 2.02, 0.0, 0.5])):
        d.mkdir()
        np.savez(d / "a.npz", ids=np.array(ids), force=np.array(force), pmax=np.array(pmax))
    point = dict(normal_load=1e-3, n_contacts=3.0, pmax_max=2.0, arrays="a.npz", wall_time=2.0, method="bem", level=0)
    ref = [point, dict(point, normal_load=2e-3, arrays="none.npz")]
    write_json(fe_dir / "results.json", dict(kind="fe", scene=sc, points=[dict(
        point, n_contacts=3.0, pmax_max=2.02, wall_time=60.0, method="fe", element_order=2, dofs=1000)]))
    out = cross_check(sc, ref_dir, ref, fe_dir)
    (a,) = out["loads"]
    d = np.array([0.04, 0.0, -1.0, 0.1]) / 4.0           # bumps 7, 3, 5, 9: FE minus BEM over 4 N
    assert a["bumps_compared"] == 4 and not a["same_contacts"] and a["worst_bump"] == 5
    assert a["force_rms"] == pytest.approx(np.sqrt(np.mean(d ** 2)), rel=1e-12)
    assert a["force_max"] == pytest.approx(0.25, rel=1e-12)
    assert a["pmax_max"] == pytest.approx(1.2 / 2.0, rel=1e-12)      # bump 5 opens: its 1.2 of 2.0
    assert a["pmax_max_difference"] == pytest.approx(0.01, rel=1e-9) and not a["passed"]
    assert out["reference_only"] == [2e-3] and "At 2 mN the continuum is the boundary elements alone" in out["sentence"]
    assert "dolfinx FE (P2, level 0, 1000 DOFs)" in out["sentence"]
    other = from_dict({"pattern": {"pitch": "4 um"}}).to_dict()
    write_json(fe_dir / "results.json", dict(kind="fe", scene=other, points=[point]))
    with pytest.raises(InputError, match=r"\[pattern\] differs"):
        cross_check(sc, ref_dir, ref, fe_dir)
    missing = cross_check(sc, ref_dir, ref, tmp_path / "never-ran")
    assert missing["loads"] == [] and "no finished continuum points" in missing["sentence"]


def test_speed_error_has_each_models_wall_time_and_its_checked_errors(runs):
    """One speed_error entry per model and load: the wall time of the load point as its run
    recorded it, and the difference compare checks (largest P_max, per-bump forces: the same
    numbers as the verdict rows; the force error recomputed here from the matched arrays);
    the continuum is the reference (no error of its own: these points carry none)."""
    from continuum.studies.matching import force_mismatch, load_arrays
    sc, r = runs
    res = analyse(sc, dict(tethered=r["tethered"], halfspace=r["halfspace"], fe=r["wrong"]))
    entries = res["speed_error"]
    assert sorted((e["model"], e["load"]) for e in entries) == sorted(
        (m, f) for m in ("tethered", "halfspace", "continuum") for f in (1e-3, 3e-3, 1e-2))
    recorded = {(m, p["normal_load"]): p["wall_time"] for m, key in
                (("tethered", "tethered"), ("halfspace", "halfspace"), ("continuum", "wrong"))
                for p in r[key][1]["points"]}
    for e in entries:
        assert e["wall_time"] == recorded[(e["model"], e["load"])] > 0
        if e["model"] == "continuum":
            assert e["pmax_error"] is None and e["force_error"] is None and e["own_error"] is None
            continue
        red = next(p for p in r["tethered"][1]["points"] if p["normal_load"] == e["load"])
        con = next(p for p in r["wrong"][1]["points"] if p["normal_load"] == e["load"])
        _, _, f_red, f_con = matched_forces(load_arrays(r["tethered"][0], red), load_arrays(r["wrong"][0], con))
        assert e["force_error"] == pytest.approx(force_mismatch(f_red, f_con), rel=1e-12)
        assert e["force_error"] > 0.02           # K_z / 100: the forces check fails (test above)
    assert {e["model"] for e in entries if e["force_error"]} == {"tethered", "halfspace"}
    assert all(row["wall_time_tethered"] > 0 and row["wall_time_fe"] > 0 for row in res["rows"])
