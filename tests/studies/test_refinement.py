"""The refinement analysis recovers a known order and limit from manufactured sequences."""
import math

import numpy as np
import pytest

from continuum.studies.convergence import analyse, fit_slope, gci, observed_order, richardson


@pytest.mark.parametrize("p, f0, c", [(1.0, 2.5, 0.7), (2.0, -1.0, 3.0), (1.37, 10.0, -0.2)])
def test_manufactured_sequence_gives_order_and_limit(p, f0, c):
    h = [0.8 / 2 ** k for k in range(4)]           # coarse to fine, ratio 2
    values = [f0 + c * hk ** p for hk in h]
    res = analyse(values)
    assert res.kind == "monotone"
    assert res.order == pytest.approx(p, rel=1e-10)          # exact for f0 + C h^p
    assert res.extrapolated == pytest.approx(f0, rel=1e-10, abs=1e-12)
    # GCI bounds the finest value's true error with the 1.25 safety factor
    true_rel = abs((values[-1] - f0) / values[-1])
    assert res.gci == pytest.approx(1.25 * true_rel, rel=1e-9)
    assert fit_slope(h, [v - f0 for v in values]) == pytest.approx(p, rel=1e-10)


def test_higher_order_terms_make_the_order_approximate_but_close():
    h = [0.1 / 2 ** k for k in range(3)]
    values = [1.0 + 0.5 * hk + 2.0 * hk ** 2 for hk in h]
    res = analyse(values)
    assert 1.0 < res.order < 1.4
    assert abs(res.extrapolated - 1.0) < abs(values[-1] - 1.0) / 4    # extrapolation helps (5.2x here)


def test_oscillatory_and_converged_sequences():
    osc = analyse([1.0, 1.2, 1.1])
    assert osc.kind == "oscillatory" and math.isnan(osc.order)
    assert osc.gci == pytest.approx(1.25 * 0.2 / 1.1)
    assert analyse([3.0, 3.0, 3.0]).kind == "converged"
    assert analyse([1.0, 2.0]).kind == "too few levels"
    assert math.isnan(observed_order(1.0, 1.0, 2.0))


def test_formulas_against_hand_values():
    # f = 1 + h with h = 4, 2, 1: p = 1, f_ext = 1, GCI = 1.25 * (1/2) / 1
    assert observed_order(5.0, 3.0, 2.0) == pytest.approx(1.0)
    assert richardson(3.0, 2.0, 1.0) == pytest.approx(1.0)
    assert gci(3.0, 2.0, 1.0) == pytest.approx(0.625)


def test_bump_force_change_between_levels(tmp_path):
    """Manufactured per-bump forces: level 1 = level 0 x (1 + 2 %) with bump 7 opening, so
    the largest change is bump 7's whole force over the finer level's largest force."""
    from continuum.studies.refine import bump_forces
    ids = np.array([0, 1, 7])
    f0 = np.array([2e-4, 1e-4, 1e-5])
    f1 = np.array([2e-4, 1e-4, 0.0]) * 1.02
    per_level, dirs = {}, {}
    for lv, f in ((0, f0), (1, f1)):
        d = tmp_path / f"level-{lv}"
        (d / "points").mkdir(parents=True)
        np.savez(d / "points" / "p.npz", ids=ids, force=f)
        dirs[lv] = d
        per_level[lv] = {"points": [{"normal_load": 1e-3, "target_load": 1e-3, "arrays": "points/p.npz"}]}
    out = bump_forces(dirs, [0, 1], per_level, [1e-3])
    (step,) = out["0.001"]
    assert step["contacts"] == [3, 2] and step["bumps"] == 3
    assert step["max_change"] == pytest.approx(1e-5 / (2e-4 * 1.02), rel=1e-12)
    rel = np.array([0.02 * 2e-4, 0.02 * 1e-4, 1e-5]) / (2e-4 * 1.02)
    assert step["rms_change"] == pytest.approx(float(np.sqrt(np.mean(rel ** 2))), rel=1e-12)


def test_refine_refuses_a_swept_scene_in_one_line(tmp_path, capsys):
    """A refinement follows one variant: a [sweep] would mix its variants' points per load."""
    from continuum.cli.main import main
    scene = tmp_path / "swept.toml"
    scene.write_text('[load]\nnormal_load = ["1 mN"]\n[sweep]\n"coating.p_crit" = ["1 GPa", "2 GPa"]\n')
    assert main(["refine", str(scene), "--levels", "0..1", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert "sweeps coating.p_crit" in err and len(err.splitlines()) == 1


def test_refine_contact_levels_refine_where_the_contact_is(tmp_path, monkeypatch):
    """superlub refine --contact on a flat P1 Hertz point: each level c is [mesh]
    contact_refinement = c at the scene's own level 0, its smallest edge about half the one
    before (Gmsh follows the size field to ~25 %), and the approach moves towards Hertz's."""
    import json

    from continuum.cli.main import main
    monkeypatch.chdir(tmp_path)            # the meshes' cache, out/meshes
    scene = tmp_path / "hertz.toml"
    scene.write_text('[pattern]\nlattice = "flat"\n[load]\nnormal_load = ["1 mN"]\n'
                     '[continuum]\nelement_order = 1\nsliding = "no"\n'
                     '[mesh]\nflat_size = 0.5\nblock_width = 30\nblock_depth = 30\nfar_size = 0.3\n')
    out = tmp_path / "o"
    assert main(["refine", str(scene), "--contact", "--levels", "0..2", "--out", str(out), "--quiet"]) == 0
    res = json.loads((out / "results.json").read_text())
    assert res["contact_refinement"] and "--contact" in res["command"]
    pts = sorted(res["points"], key=lambda p: p["level"])
    assert [p["level"] for p in pts] == [0, 1, 2]
    edges = np.array([p["mesh_size_min"] for p in pts])
    np.testing.assert_allclose(edges[1:] / edges[:-1], 0.5, atol=0.125)
    assert pts[0]["dofs"] < pts[1]["dofs"] < pts[2]["dofs"]
    errors = res["convergence"]["approach @ 0.001 N"]["hertz_error"]
    assert errors[2] < errors[1] < errors[0], errors
