"""A continuum study survives a point that does not converge, says what it is doing, and
writes each point's fields as a time series over its increments (docs/continuum.md)."""
import json
import re

import numpy as np
import pytest

h5py = pytest.importorskip("h5py")

# a flat Hertz block coarse enough for seconds per point (P1: 762 DOFs)
MESH = """
[pattern]
lattice = "flat"

[mesh]
flat_size = 0.5
block_width = 30.0
block_depth = 30.0
far_size = 0.3
"""


def _scene_file(tmp_path, continuum, loads):
    text = MESH + f"\n[load]\nnormal_load = {json.dumps(loads)}\n\n[continuum]\n"
    text += "".join(f"{k} = {json.dumps(v)}\n" for k, v in continuum.items())
    path = tmp_path / "robust.toml"
    path.write_text(text)
    return path


def test_a_point_that_cannot_converge_is_recorded_and_the_next_load_runs(tmp_path, capsys, monkeypatch):
    """At most 4 Newton iterations and no step cut: 1 mN on this mesh needs more in its
    first increment (fails), 10 uN converges; the study records the first with its reason,
    solves the second, caches only that one and exits 1. Progress lines on stderr."""
    from continuum.cli.main import main
    from continuum.fe import progress
    monkeypatch.setattr(progress, "NEWTON_EVERY", 0.0)     # every Newton iteration printed
    # the ramp from u = 0: the start from the reduction's Hertz pressures converges in 4
    scene = _scene_file(tmp_path, dict(element_order=1, sliding="no", snes_max_it=4, max_step_cuts=0,
                                       normal_start="zero"), ["1 mN", "10 uN"])
    out = tmp_path / "out"
    code = main(["fe", str(scene), "--out", str(out), "--no-fields"])
    err = capsys.readouterr().err
    assert code == 1
    res = json.loads((out / "results.json").read_text())
    bad, good = res["points"]
    assert res["failed"] == 1
    assert bad["normal_load"] == pytest.approx(1e-3) and "Newton did not converge" in bad["error"]
    assert "cof" not in bad
    assert "error" not in good and good["normal_load"] == pytest.approx(1e-5, rel=2e-4)
    cached = [json.loads(p.read_text()) for p in (out / "points").glob("*.json")]
    assert len(cached) == 1 and "error" not in cached[0]
    assert "superlub fe: FAILED scene, F_N = 0.001 N: normal loading: Newton did not converge" in err
    assert "[2/2]  F_N=1e-05 N: solving; 1 of 2 points done, 1 left, ETA ~" in err
    assert re.search(r"normal loading: newton \d+ \|R\| [0-9.e+-]+ N", err)
    assert re.search(r"normal loading: increment at [0-9.e+-]+ m \(100 %\), \d+ newton, .*; point .*, left ~", err)
    assert "load balance: F_N " in err


def test_quiet_prints_no_progress(tmp_path, capsys):
    from continuum.cli.main import main
    scene = _scene_file(tmp_path, dict(element_order=1, sliding="no"), ["10 uN"])
    assert main(["fe", str(scene), "--out", str(tmp_path / "out"), "--no-fields", "--quiet"]) == 0
    err = capsys.readouterr().err
    assert not re.search(r"newton|increment|points done|mesh:", err), err


def test_the_field_series_has_one_step_per_increment_at_p2(tmp_path):
    """Indentation control (no load corrections), 3 normal and 4 sliding increments: the
    series in fields/F=1mN/ holds 7 steps of the P2 displacement on the P2 nodes (10-node
    tetrahedra), steps.json says which, and the last step is the solved state."""
    from continuum.cli.main import main
    indent = 5e-9
    scene = _scene_file(tmp_path, dict(element_order=2, control="indentation", indentation="5 nm",
                                       load_steps=3, slide_steps=4, sliding="yes"), ["1 mN"])
    out = tmp_path / "out"
    assert main(["fe", str(scene), "--out", str(out), "--quiet"]) == 0
    rec = json.loads((out / "results.json").read_text())["points"][0]
    directory = out / "fields" / "F=1mN"
    assert {f"fields/F=1mN/{f}" for f in ("fields.xdmf", "fields.h5", "steps.json")} <= set(rec["fields"])
    n_steps = rec["load_steps"]["normal"] + rec["load_steps"]["slide"]
    assert rec["load_steps"]["normal"] >= 3 and len(rec["slide_curve"]) == rec["load_steps"]["slide"]
    steps = json.loads((directory / "steps.json").read_text())["steps"]
    assert len(steps) == n_steps
    assert [s["stage"] for s in steps] == ["normal loading"] * rec["load_steps"]["normal"] + \
        ["sliding"] * rec["load_steps"]["slide"]
    approaches = [s["approach"] for s in steps[:rec["load_steps"]["normal"]]]
    assert np.all(np.diff(approaches) > 0) and approaches[-1] == pytest.approx(indent)
    assert steps[-1]["offset"] == pytest.approx(rec["slide_distance"])
    assert [float(t) for t in re.findall(r'<Time Value="([^"]+)"', (directory / "fields.xdmf").read_text())] \
        == list(range(n_steps))
    with h5py.File(directory / "fields.h5", "r") as f:
        assert sorted(int(k) for k in f["Step"]) == list(range(n_steps))
        assert f["Mesh/topology"].shape[1] == 10
        assert f["Mesh/geometry"].shape == (rec["dofs"] // 3, 3)     # serial: one node per P2 dof
        u = f[f"Step/{n_steps - 1}/displacement"][:]
        p = f[f"Step/{n_steps - 1}/pressure"][:]
    # the block's top under the slider sinks by the indentation less the penalty's penetration
    assert -u[:, 2].min() == pytest.approx(indent, rel=0.01)
    assert p.max() == pytest.approx(rec["pmax_nodal"], rel=1e-6)


def test_a_normal_point_of_identical_bodies_has_the_friction_of_its_field(tmp_path):
    """The paper's identical bodies (beta = 0): `superlub fe` does not slide ([continuum]
    sliding 'auto') and its COF is the pointwise rule on its normal field, int mu(p) p ds /
    F_N with the sharp step on the recovered pressure: for Hertz mu1 + (mu2 - mu1)(1 - 0.7^3)
    at P_crit = 0.7 p0. P2, 5 elements across the contact radius: measured +1.9 %, asserted
    within 3 %: the field's peak there is 1-2 % above Hertz (docs/continuum.md, "Peak
    pressure") and the share above 0.7 p0 moves 3 (0.7)^3 = 1.03 % per 1 % of it."""
    from continuum.cli.main import main
    from dem_ref import hertz
    e = hertz.effective_modulus(1e11, 0.3, 1e11, 0.3)
    p0 = float(hertz.peak_pressure(1e-3, e, 5e-3))
    text = MESH.replace("flat_size = 0.5", "flat_size = 0.2").replace("block_width = 30.0", "block_width = 60.0")
    text += f'\n[load]\nnormal_load = ["1 mN"]\n\n[coating]\np_crit = {0.7 * p0!r}\n'
    path = tmp_path / "field.toml"
    path.write_text(text)
    out = tmp_path / "out"
    assert main(["fe", str(path), "--out", str(out), "--no-fields", "--quiet"]) == 0
    rec = json.loads((out / "results.json").read_text())["points"][0]
    assert rec["slide_distance"] == 0.0 and rec["beta_scene"] == 0.0 and rec["coupling_is_scene"]
    assert rec["cof"] == rec["cof_field"]
    assert rec["cof"] == pytest.approx(0.01 + 0.49 * (1 - 0.7 ** 3), rel=0.03)
