"""Examples as tests: every scene shipped under scenes/ loads and validates, and every
command in docs/commands.md exists with the options its example uses; dem and report run
end to end on a tiny scene here (the others on tiny scenes in tests/fe, tests/bem,
tests/meshes and tests/studies: test_compare, test_refinement, test_transition_study,
test_design, test_report)."""
import re
import shlex
from pathlib import Path

import pytest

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
