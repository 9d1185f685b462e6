"""Examples as tests: every scene shipped under scenes/ loads and validates, and every
command in docs/commands.md exists with the options its example uses; dem, report,
transition and refine run end to end on tiny scenes here, the others through the same CLI
in tests/meshes (mesh), tests/fe/test_fe_robust.py (fe), tests/studies/test_demo_report.py
(compare), test_design.py (design) and test_report.py (speed)."""
import json
import re
import shlex
from pathlib import Path

import pytest
from test_demo_report import COMPARE, SLIDING

from continuum.cli.main import SUBCOMMANDS, build_parser, main
from continuum.scene import load

ROOT = Path(__file__).resolve().parents[2]
SCENES = sorted((ROOT / "scenes").rglob("*.toml"))


def documented_examples():
    """(command, example argv) of every row of docs/commands.md's command table."""
    rows = re.findall(r"^\| `superlub (\w+)` \|.*\| `([^`]+)` \|$", (ROOT / "docs" / "commands.md").read_text(), re.M)
    out = []
    for name, example in rows:
        argv = shlex.split(example)
        out.append((name, argv[argv.index(name):]))
    return out


@pytest.mark.parametrize("path", SCENES, ids=[str(p.relative_to(ROOT / "scenes")) for p in SCENES])
def test_every_shipped_scene_validates(path):
    scene = load(path)
    assert scene.name == path.stem and scene.pattern.bump_radius > 0


def test_every_subcommand_is_documented_with_an_example():
    assert sorted(name for name, _ in documented_examples()) == sorted(SUBCOMMANDS)


@pytest.mark.parametrize("name,argv", documented_examples(), ids=[n for n, _ in documented_examples()])
def test_the_documented_example_parses(name, argv):
    """The example's options are the subcommand's (argparse rejects an unknown one with exit 2)."""
    args = build_parser().parse_args(argv)
    assert args.command == name
    for a in argv[1:]:
        if not a.startswith("-") and a.endswith(".toml"):
            assert (ROOT / a).is_file(), f"{name}: the example's scene {a} does not exist"


TINY = """
[load]
normal_load = ["1 mN", "3 mN"]
[dem]
qs_positions = 2
"""


def test_cheap_commands_run_on_a_tiny_scene(tmp_path):
    """dem on a two-load scene, then report over what it wrote (speed: tests/studies/test_report.py)."""
    scene = tmp_path / "tiny.toml"
    scene.write_text(TINY)
    out = tmp_path / "out"
    for argv in (["dem", str(scene), "--out", str(out / "dem")],
                 ["report", str(out)]):
        assert main(argv) in (0, None), argv
    for f in ("dem/results.json", "report.html", "report.md"):
        assert (out / f).stat().st_size > 0, f


# the demo report test's coarse scenes: the boundary elements at 3 cells per microcontact
# radius, and a coarse P1 Hertz contact (here without its slide)
REFINE = SLIDING.replace('sliding = "yes"\nslide_distance = "1.6 nm"\nslide_steps = 4', 'sliding = "no"')


def test_transition_and_refine_run_on_tiny_scenes(tmp_path):
    """superlub transition on a coarse boundary-element scene (P_crit = 1.35 GPa lies between
    the continuum's P_max at 1 and 2 mN, docs/validation.md, so it brackets F_trans there) and
    superlub refine over two coarse P1 levels of a Hertz contact."""
    (tmp_path / "t.toml").write_text(COMPARE)
    (tmp_path / "r.toml").write_text(REFINE)
    assert main(["transition", str(tmp_path / "t.toml"), "--positions", "0 um", "--quiet",
                 "--out", str(tmp_path / "t")]) in (0, None)
    res = json.loads((tmp_path / "t" / "results.json").read_text())
    assert 1e-3 < res["positions"][0]["f_trans"] < 2e-3
    assert main(["refine", str(tmp_path / "r.toml"), "--levels", "0..1", "--quiet",
                 "--out", str(tmp_path / "r")]) in (0, None)
    assert (tmp_path / "r" / "results.json").stat().st_size > 0
    # --reanalyse re-summarises the stored solves without solving: the same F_trans, no new point
    solved = sorted((tmp_path / "t" / "points").iterdir())
    assert main(["transition", str(tmp_path / "t.toml"), "--reanalyse", "--quiet",
                 "--out", str(tmp_path / "t")]) == 0
    again = json.loads((tmp_path / "t" / "results.json").read_text())
    assert again["positions"][0]["f_trans"] == res["positions"][0]["f_trans"]
    assert sorted((tmp_path / "t" / "points").iterdir()) == solved
    # each kind's section in the report: the transition per position, the refine convergence
    assert main(["report", str(tmp_path)]) == 0
    md = (tmp_path / "report.md").read_text()
    assert "## The continuum's transition load (superlub transition): t" in md
    assert "F_trans at P_crit = 1.35 GPa per slider position" in md
    assert "## Mesh refinement (superlub refine): r" in md and "### Convergence" in md
