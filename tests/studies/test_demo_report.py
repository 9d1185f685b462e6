"""The demo's report (make demo) on a small job built here: the verdict first, every figure
non-blank, no column of a quantity a run did not compute, a failed step shown as failed.

The job: `superlub compare --friction` of the paper's pattern against the boundary elements
(coarse: 3 cells per microcontact radius) at 0.5, 1 and 2 mN with P_crit = 1.35 GPa, between
the continuum's P_max at 1 and 2 mN (1.26 and 1.43 GPa, docs/validation.md), so its F_trans
is bracketed; the dolfinx FE on the same pattern at 1 mN (frictionless normal, coarse P1:
2 elements per microcontact radius, a block of 20 contact radii), run first and handed to
compare as its --cross-check; the dynamic protocol over 3 us; a coarse P1 FE point sliding
on a flat block; and a step that fails (a scene file that does not exist), each run through
the demo's step runner (continuum.report.steps), as the Makefile does.
"""
import base64
import io
import json
import re
import sys
from pathlib import Path

import numpy as np
import pytest
from test_report import Checker

from continuum.cli.main import main
from continuum.report import steps

COMPARE = '''[load]
normal_load = ["0.5 mN", "1 mN", "2 mN"]
[coating]
p_crit = "1.35 GPa"
[continuum]
method = "bem"
sliding = "no"
[bem]
cells_per_radius = 3
'''
PATTERNED = '''[load]
normal_load = ["1 mN"]
[coating]
p_crit = "1.35 GPa"
[continuum]
method = "fe"
element_order = 1
sliding = "no"
[mesh]
apex_size = 0.5
growth = 0.5
block_width = 20
block_depth = 20
far_size = 0.3
'''
DYNAMIC = '''[load]
normal_load = ["1 mN"]
[dem]
mode = "dynamic"
timestep_rule = "stability"
stability_fraction = 0.1
start = "equilibrium"
equilibration_time = "1 us"
sliding_time = "3 us"
'''
SLIDING = '''[pattern]
lattice = "flat"
[load]
normal_load = ["1 mN"]
[coating]
mu_low = 0.3
mu_high = 0.3
[continuum]
element_order = 1
sliding = "yes"
slide_distance = "1.6 nm"
slide_steps = 4
[mesh]
flat_size = 1.0
growth = 0.5
block_width = 50
block_depth = 50
far_size = 0.3
'''


def _step(root, name, *args):
    return steps.run(root, name, [sys.executable, "-m", "continuum.cli.main", *args])


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    root = tmp_path_factory.mktemp("demo")
    with pytest.MonkeyPatch.context() as mp:      # the steps' processes import this tree
        mp.setenv("PYTHONPATH", str(Path(__file__).resolve().parents[2]))
        return _job(root)


def _job(root):
    for name, text in (("compare", COMPARE), ("patterned", PATTERNED), ("dynamic", DYNAMIC), ("sliding", SLIDING)):
        (root / f"{name}.toml").write_text(text)
    codes = {"patterned": _step(root, "patterned", "fe", str(root / "patterned.toml"), "--quiet",
                                "--out", str(root / "patterned")),
             "compare": _step(root, "compare", "compare", str(root / "compare.toml"), "--friction",
                              "--cross-check", str(root / "patterned"), "--quiet", "--out", str(root / "compare")),
             "dynamic": _step(root, "dynamic", "dem", str(root / "dynamic.toml"), "--quiet",
                              "--out", str(root / "dynamic")),
             "sliding": _step(root, "sliding", "fe", str(root / "sliding.toml"), "--quiet",
                              "--out", str(root / "sliding")),
             "broken": _step(root, "broken", "dem", str(root / "missing.toml"), "--out", str(root / "broken"))}
    assert main(["report", str(root)]) == 0
    return root, codes


def _html(root):
    checker = Checker()
    checker.feed((root / "report.html").read_text())
    checker.close()
    assert checker.stack == []
    return checker


def test_the_report_opens_with_the_verdict(demo):
    root, codes = demo
    assert codes["compare"] == 0
    heads = _html(root).headings            # [0] is the page title
    assert heads[1].startswith("Verdict") and "Where each reduction holds" in heads
    cmp = json.loads((root / "compare" / "results.json").read_text())
    fe = json.loads((root / "compare" / "fe" / "results.json").read_text())
    pmax = [p["pmax_max"] for p in sorted(fe["points"], key=lambda p: p["normal_load"])]
    # the continuum's own P_max brackets P_crit between 1 and 2 mN: its F_trans lies there
    assert pmax[1] < 1.35e9 <= pmax[2]
    ft = cmp["f_trans"]
    assert 1e-3 < ft["fe"] < 2e-3 and ft["fe_error"] > 0
    # the half-space reduction's F_trans is the converged continuum's within 1 %
    # (docs/validation.md): the coarse continuum's error bar must cover it
    assert abs(ft["halfspace"] / ft["fe"] - 1) <= ft["fe_error"]
    md = (root / "report.md").read_text()
    verdict = md[: md.index("## Steps of this run")]
    assert f"{ft['fe'] * 1e3:.4g} mN" in verdict and "the tethered reduction" in verdict
    assert "half-space" in verdict and "tolerance" in verdict


def test_every_figure_is_non_blank(demo):
    from matplotlib.image import imread
    root, _ = demo
    md = (root / "report.md").read_text()
    shown = {rel.split("/")[-1] for rel in re.findall(r"!\[[^]]*\]\(([^)]+)\)", md)}
    assert {"compare_maps.png", "compare_friction.png", "compare_errors.png", "compare_speed.png",
            "spring_force.png", "slide_curve.png", "surface.png"} <= shown
    for src in _html(root).images:
        img = imread(io.BytesIO(base64.b64decode(src.split(",", 1)[1])), format="png")
        assert np.asarray(img)[..., :3].std() > 0.03


def test_no_column_of_an_absent_quantity(demo):
    """The boundary elements' points of the paper's identical bodies have the COF of their
    field (beta = 0), shown; no cell shows nan."""
    root, _ = demo
    md = (root / "report.md").read_text()
    assert not re.search(r"\|\s*nan\s*\|", md)
    sliding = md[md.index("Continuum model (superlub fe): sliding"):]
    header = next(line for line in sliding.splitlines() if line.startswith("| F_N"))
    assert "COF" in header                       # the point that slid has one


def test_a_continuum_point_without_a_cof_has_no_cof_column(tmp_path):
    """A normal FE point of bodies that couple (beta != 0) has no COF (None): the report
    leaves the column out instead of showing an empty one."""
    from continuum.results import write_json
    point = dict(method="fe", normal_load=1e-3, n_contacts=31.0, pmax_max=1.26e9, cof=None,
                 friction_force=None, slide_distance=0.0, contact_radius=7.9e-6, dofs=1000, beta_scene=0.07)
    write_json(tmp_path / "fe" / "results.json", dict(kind="fe", points=[point, dict(point, normal_load=2e-3)]))
    assert main(["report", str(tmp_path)]) == 0
    header = next(line for line in (tmp_path / "report.md").read_text().splitlines() if line.startswith("| F_N"))
    assert "COF" not in header and "P_max [GPa]" in header


def test_a_failed_step_is_shown_as_failed(demo):
    root, codes = demo
    assert codes["broken"] != 0 and codes["sliding"] == 0 and codes["dynamic"] == 0
    md = (root / "report.md").read_text()
    rows = {line.split("|")[1].strip(): line for line in md.splitlines()
            if line.startswith("| ") and line.count("|") == 5}
    assert "FAILED" in rows["broken"] and "ok" in rows["compare"] and "FAILED" not in rows["compare"]
    assert "Step broken FAILED" in md and "missing.toml" in md
    assert steps.main(["check", str(root)]) == 1


def test_scene_changes_and_the_appendix(demo):
    """A scene section lists what differs from the defaults; the full scene is in the appendix."""
    root, _ = demo
    md = (root / "report.md").read_text()
    section = md[md.index("### Scene compare"):md.index("### Side by side")]
    assert "| [coating] | p_crit | 1.35 GPa | 2 GPa |" in section
    assert "youngs_modulus" not in section       # unchanged from the paper's value
    appendix = md[md.index("## Appendix: the resolved scenes"):]
    assert "youngs_modulus" in appendix and "1.35e+09" in appendix


def test_the_fe_runs_on_the_pattern_and_the_verdict_says_how_it_agrees(demo):
    """The demo's FE step solves the hex pattern with dolfinx (method "fe", its bumps in
    contact), and the verdict says, before the reductions' checks, how that FE agrees per
    bump with the boundary elements compare used. Two independent discretisations of the
    same contact: the same bumps touch, and the per-bump forces agree within 5 % of the
    largest force in RMS, 10 % at most (coarse on both sides: P1 with 2 elements per
    microcontact radius and a block of 20 contact radii against 3 cells per radius; the
    defaults, P2 and 8 cells, agree to 0.40 % RMS and 0.77 % at most, docs/bem.md; measured
    here 3.1 % and 6.0 %)."""
    root, codes = demo
    assert codes["patterned"] == 0
    fe = json.loads((root / "patterned" / "results.json").read_text())
    assert fe["scene"]["pattern"]["lattice"] == "hex"
    point = fe["points"][0]
    assert point["method"] == "fe" and point["normal_load"] == pytest.approx(1e-3, rel=1e-3)
    assert point["n_contacts"] > 1                       # microcontacts, not one Hertz contact
    cross = json.loads((root / "compare" / "results.json").read_text())["cross_check"]
    (a,) = cross["loads"]
    assert a["load"] == pytest.approx(1e-3) and a["same_contacts"] and a["n_contacts"] == point["n_contacts"]
    assert a["force_rms"] < 0.05 and a["force_max"] < 0.10
    # P_max is Hertz of each bump's force in both, so the most loaded bump's P_max moves by a
    # third of its force's relative change, at most force_max / 3 (x 1.05: (1 - x)^(1/3) for x <= 0.1)
    assert a["pmax_max_difference"] <= a["force_max"] / 3 * 1.05
    md = (root / "report.md").read_text()
    verdict = md[: md.index("Where each reduction holds")]
    assert "The continuum by two methods" in verdict and "dolfinx FE (P1" in verdict
    assert "boundary elements (3 cells per radius" in verdict
    assert f"{a['force_rms']:.2%} RMS" in verdict
    assert "At 2 mN the continuum is the boundary elements alone" in verdict
    # the FE step's own section shows its surface picture (rendered in its own process)
    assert "patterned/fields/F=1mN/surface.png" in md
