"""The [pattern] sites file (continuum/scene/sites.py): header with units, one bump a line;
every fault a one-line SceneError naming the file's line."""
import pytest

from continuum.scene import SceneError, load

GOOD = ["x [um], y [um]", "0, 0", "3, 0", "1.5, 2.598076"]


def _load(tmp_path, lines, pattern='lattice = "sites"\nsites = "s.csv"\n'):
    (tmp_path / "s.csv").write_text("\n".join(lines) + "\n")
    (tmp_path / "scene.toml").write_text(f"[pattern]\n{pattern}")
    return load(tmp_path / "scene.toml")


def test_a_good_file_in_any_units_and_column_order(tmp_path):
    """Columns in any order and length unit, comments and blank lines skipped, SI inside."""
    sc = _load(tmp_path, ["# bumps of sample 3", "dz [nm], y [mm], x [um]", "", "5, 0, 0", "-5, 0.003, 0",
                          "# a comment", "0, 0, 3000"])
    t = sc.pattern.sites
    assert t.x == (0.0, 0.0, 3e-3) and t.y == (0.0, 3e-6, 0.0)
    assert t.dz == pytest.approx((5e-9, -5e-9, 0.0), rel=1e-12) and t.radius == ()
    assert t.lines == (4, 5, 7) and t.source == str((tmp_path / "s.csv").resolve())


@pytest.mark.parametrize("lines, needle", [
    (["x [um]", "0", "3"], "line 1: no column 'y'"),
    (["x [um], y [um], radius [um]", "0, 0, 5", "3, 0"], "line 3: 2 values for the 3 columns of line 1"),
    (["x [um], y [um]", "0, 0", "3, 0, 7"], "line 3: 3 values for the 2 columns"),
    (["x [GPa], y [um]", "0, 0"], "line 1: column 'x [GPa]': 'GPa' is not a length"),
    (["x, y", "0, 0"], "line 1: column 'x' has no unit in brackets"),
    (["x [um], y [um], height [um]", "0, 0, 1"], "line 1: unknown column 'height'"),
    (["x [um], y [um]", "0, 0", "3, abc"], "line 3: y = 'abc' is not a finite number"),
    (["x [um], y [um]", "0, 0", "3, nan"], "line 3: y = 'nan' is not a finite number"),
    (GOOD + ["3, 0"], "line 5: duplicate site (3e-06, 0) m, the site of line 3"),
    (["x [um], y [um]", "0, 0", "3, 0", "4, 0.5"], "line 4: the cap at (4e-06, 5e-07) m overlaps the cap of line 3"),
    (["x [um], y [um], radius [um]", "0, 0, 5", "3, 0, 1"], "line 3: radius 1e-06 m is below half the pitch"),
    (["x [um], y [um], radius [um]", "0, 0, 5", "3, 0, -1"], "line 3: radius -1e-06 m; allowed: a radius > 0"),
    (["x [um], y [um]"], "line 1: a header but no sites"),
    (["# nothing"], "line 1: no header"),
])
def test_bad_files_are_one_line_errors_naming_the_line(tmp_path, lines, needle):
    with pytest.raises(SceneError) as err:
        _load(tmp_path, lines)
    msg = str(err.value)
    assert needle in msg and "s.csv" in msg and "allowed:" in msg and "\n" not in msg, msg


@pytest.mark.parametrize("pattern, needle", [
    ('lattice = "sites"\n', 'lattice = "sites": no [pattern] sites'),
    ('sites = "s.csv"\n', 'sites: given without lattice = "sites"'),
    ('lattice = "sites"\nsites = "missing.csv"\n', "cannot read"),
    ('lattice = "sites"\nsites = 3\n', "expected the name of a CSV file"),
])
def test_sites_and_lattice_come_together(tmp_path, pattern, needle):
    with pytest.raises(SceneError) as err:
        _load(tmp_path, GOOD, pattern=pattern)
    assert needle in str(err.value) and "\n" not in str(err.value)


def test_the_cli_prints_a_bad_file_as_one_line(tmp_path, capsys):
    """superlub dem on a scene whose sites file has an overlapping cap: exit 2, one line."""
    from continuum.cli.main import main
    (tmp_path / "s.csv").write_text("x [um], y [um]\n0, 0\n2, 0\n")
    (tmp_path / "scene.toml").write_text('[pattern]\nlattice = "sites"\nsites = "s.csv"\n')
    assert main(["dem", str(tmp_path / "scene.toml"), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("superlub dem: error:") and "s.csv line 3" in err and "\n" not in err
