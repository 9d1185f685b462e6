"""examples/tutorial.py runs end to end at its small size, and the numbers its API calls
return are the command line's on the same scenes (superlub dem, superlub fe)."""
import json
import re
import runpy
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TUTORIAL = ROOT / "examples" / "tutorial.py"


def toml_of(scene):
    """A scene file of a Scene's resolved values (SI numbers, which the reader accepts)."""
    d = scene.to_dict()
    lines = []
    for sec, values in d.items():
        if sec in ("name", "sweep", "design"):
            continue
        lines.append(f"[{sec}]")
        lines += [f"{k} = {json.dumps(v)}" for k, v in values.items()]
    return "\n".join(lines) + "\n"


@pytest.fixture(scope="module")
def tutorial(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("tutorial")
    mp = pytest.MonkeyPatch()
    mp.setenv("SUPERLUB_TUTORIAL", "small")
    mp.chdir(run_dir)
    try:
        g = runpy.run_path(str(TUTORIAL), run_name="__main__")
    finally:
        mp.undo()
    return run_dir, g


def test_the_tutorial_writes_its_figures_and_report(tutorial):
    run_dir, g = tutorial
    out = run_dir / "out" / "tutorial"
    for name in ("cof.png", "pmax.png", "report.html"):
        assert (out / name).stat().st_size > 10_000, name
    assert g["report"] == Path("out/tutorial/report.html")
    assert 1e-3 < g["f_trans_halfspace"] < 0.1 and g["f_trans_tethered"] < g["f_trans_halfspace"]


@pytest.mark.parametrize("model", ["halfspace", "tethered"])
def test_the_api_f_trans_and_points_are_the_cli_ones(tutorial, tmp_path, model):
    from continuum.cli.main import main
    _run_dir, g = tutorial
    scene_file = tmp_path / "tutorial.toml"
    scene_file.write_text(toml_of(g["scene"]))
    assert main(["dem", str(scene_file), "--model", model, "--out", str(tmp_path / "cli"),
                 "--no-plots", "--quiet"]) == 0
    cli = json.loads((tmp_path / "cli" / "results.json").read_text())
    study = g[model]
    assert cli["f_trans"][0]["value"] == study.f_trans[0].value == g[f"f_trans_{model}"]
    assert [p["pmax_max"] for p in cli["points"]] == [p.pmax_max for p in study.points]
    assert [p["cof"] for p in cli["points"]] == [p.cof for p in study.points]


def test_the_api_continuum_point_is_the_cli_one(tutorial, tmp_path):
    from continuum.cli.main import main
    _run_dir, g = tutorial
    scene_file = tmp_path / "fe.toml"
    scene_file.write_text(toml_of(g["fe_scene"]))
    assert main(["fe", str(scene_file), "--out", str(tmp_path / "cli"), "--no-fields", "--quiet"]) == 0
    cli = json.loads((tmp_path / "cli" / "results.json").read_text())["points"]
    api_points = g["fe"].points
    assert len(cli) == len(api_points) == 1
    for key in ("normal_load", "n_contacts", "pmax_max", "contact_radius"):
        assert cli[0][key] == pytest.approx(getattr(api_points[0], key), rel=1e-9), key


def test_the_docs_tutorial_code_is_the_tested_code():
    """Every line of docs/tutorial.md's python blocks is a line of examples/tutorial.py."""
    text = (ROOT / "docs" / "tutorial.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks
    source = {line.strip() for line in TUTORIAL.read_text().splitlines()}
    missing = [line for b in blocks for line in b.splitlines() if line.strip() and line.strip() not in source]
    assert not missing, missing
