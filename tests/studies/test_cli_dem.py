"""superlub dem end to end: outputs, resume, and every validation rule as a one-line exit 2."""
import json

import numpy as np
import pytest

from continuum.cli.main import main

SMALL = """
[coating]
p_crit = "2 GPa"
[load]
normal_load = ["1 mN", "10 mN", "50 mN"]
[sweep]
"coating.p_crit" = ["2 GPa", "4 GPa"]
"""


def _write(tmp_path, text, name="s.toml"):
    f = tmp_path / name
    f.write_text(text)
    return f


def test_dem_writes_results_arrays_and_plots(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["dem", str(_write(tmp_path, SMALL)), "--out", str(out)]) == 0
    res = json.loads((out / "results.json").read_text())
    assert res["kind"] == "dem" and len(res["points"]) == 6 and len(res["f_trans"]) == 2
    keys = {"params", "normal_load", "n_contacts", "contact_radius", "pmax_mean", "pmax_std",
            "pmax_max", "friction_force", "cof", "wall_time"}
    assert keys <= set(res["points"][0])
    assert res["points"][0]["params"] == {"coating.p_crit": 2e9}
    assert res["scene"]["coating"]["p_crit"] == 2e9
    arr = np.load(out / res["points"][1]["arrays"])
    assert arr["force"].shape[0] == arr["pmax"].shape[0] > 0
    for png in ("cof_vs_load.png", "contacts_vs_load.png", "pmax_map.png", "f_trans.png"):
        assert (out / png).stat().st_size > 1000


def test_halfspace_model_writes_the_same_outputs(tmp_path, capsys):
    """--model halfspace: the same results keys, per-contact arrays and plots as the tethers."""
    scene = _write(tmp_path, SMALL)
    runs = {}
    for model in ("tethered", "halfspace"):
        out = tmp_path / model
        assert main(["dem", str(scene), "--out", str(out), "--model", model]) == 0
        runs[model] = (out, json.loads((out / "results.json").read_text()))
    (oi, ri), (oh, rh) = runs["tethered"], runs["halfspace"]
    assert rh["model"] == "halfspace" and rh["scene"]["tethers"]["model"] == "halfspace"
    assert set(ri["points"][0]) <= set(rh["points"][0])
    assert rh["points"][0]["model"] == "halfspace" and len(rh["f_trans"]) == 2
    a_i, a_h = np.load(oi / ri["points"][1]["arrays"]), np.load(oh / rh["points"][1]["arrays"])
    assert set(a_i.files) == set(a_h.files)
    for k in a_i.files:
        assert a_i[k].shape[1:] == a_h[k].shape[1:] and a_i[k].dtype == a_h[k].dtype
    for png in ("cof_vs_load.png", "contacts_vs_load.png", "pmax_map.png", "f_trans.png"):
        assert (oh / png).stat().st_size > 1000


def test_rerun_reuses_finished_points(tmp_path, capsys):
    out = tmp_path / "out"
    scene = _write(tmp_path, SMALL)
    main(["dem", str(scene), "--out", str(out), "--no-plots"])
    capsys.readouterr()
    main(["dem", str(scene), "--out", str(out), "--no-plots"])
    err = capsys.readouterr().err
    assert err.count("cached") == 6


BAD = [
    ('[pattern]\nbump_radius = "-5 um"\n', "bump_radius"),
    ('[pattern]\nbump_radius = "5"\n', "missing unit"),
    ('[pattern]\npitch = "3 GPa"\n', "wrong dimension"),
    ('[pattern]\nradius = "5 um"\n', "unknown key"),
    ('[patern]\npitch = "3 um"\n', "unknown section"),
    ('[material]\npoisson_ratio = 0.5\n', "poisson_ratio"),
    ('[slider]\npoisson_ratio = -1.2\n', "poisson_ratio"),
    ('[coating]\np_crit = "0 GPa"\n', "p_crit"),
    ('[coating]\nmu_high = -0.5\n', "mu_high"),
    ('[load]\nnormal_load = []\n', "empty list"),
    ('[load]\nnormal_load = ["-1 mN"]\n', "normal_load"),
    ('[dem]\nmode = "fast"\n', "mode"),
    ('[sweep]\n"coating.pcrit" = ["1 GPa"]\n', "coating.pcrit"),
    ('[sweep]\n"coating.p_crit" = ["-1 GPa"]\n', "p_crit"),
    ('[pattern]\nlattice = "flat"\n', "flat"),
    ('[tethers]\nmodel = "coupled"\n', "model"),
    ('[tethers]\nbody_compliance = "-1e-6 m/N"\n', "body_compliance"),
    ('[tethers]\nmodel = "halfspace"\n[dem]\nmode = "dynamic"\n', "tethers.model"),
    ('[pattern\n', "not valid TOML"),
]


@pytest.mark.parametrize("text,needle", BAD)
def test_bad_scene_is_one_line_exit_2(tmp_path, capsys, text, needle):
    code = main(["dem", str(_write(tmp_path, text)), "--out", str(tmp_path / "o"), "--no-plots"])
    err = capsys.readouterr().err
    assert code == 2
    assert needle in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_missing_scene_file(tmp_path, capsys):
    assert main(["dem", str(tmp_path / "nope.toml")]) == 2
    assert "cannot read" in capsys.readouterr().err


def test_a_failed_solve_is_recorded_and_the_study_goes_on(tmp_path, monkeypatch, capsys):
    """One load of one variant does not converge: its record names variant and load, the other
    points and F_trans searches are kept, the exit status is 1."""
    from dem_ref.quasistatic import QuasiStatic
    real = QuasiStatic.solve

    def flaky(self, f_n):
        if f_n == 0.01 and self.scene.coating.p_crit == 4e9:
            raise RuntimeError("did not converge (injected)")
        return real(self, f_n)
    monkeypatch.setattr(QuasiStatic, "solve", flaky)
    out = tmp_path / "out"
    assert main(["dem", str(_write(tmp_path, SMALL)), "--out", str(out), "--quiet"]) == 1
    res = json.loads((out / "results.json").read_text())
    bad = [p for p in res["points"] if "error" in p]
    assert res["failed"] == 1 and len(bad) == 1 and len(res["points"]) == 6
    assert "p_crit=4e+09" in bad[0]["error"] and "F_N = 0.01 N" in bad[0]["error"]
    assert all("cof" in p for p in res["points"] if "error" not in p)
    assert len(res["f_trans"]) == 2 and "FAILED" in capsys.readouterr().err


def test_the_last_line_names_f_trans_per_variant(tmp_path, capsys):
    """The command's last line carries each variant's F_trans, as its results.json."""
    out = tmp_path / "out"
    assert main(["dem", str(_write(tmp_path, SMALL)), "--out", str(out), "--no-plots", "--quiet"]) == 0
    last = capsys.readouterr().out.strip().splitlines()[-1]
    res = json.loads((out / "results.json").read_text())
    for rec in res["f_trans"]:
        v = rec["value"]
        text = f"{v * 1e3:.4g} mN" if v < 0.1 else f"{v:.4g} N"
        assert f"{text} (p_crit={rec['params']['coating.p_crit']:g})" in last
    assert last.startswith("superlub dem: 6 points")
