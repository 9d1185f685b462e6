"""Ctrl-C on a study keeps what it finished: superlub dem, fe, compare and design interrupted at
a point the test controls (a solve that raises KeyboardInterrupt, or sends the process SIGINT,
after N solves) write results.json with the finished points, print one line, exit 130, and
the rerun recomputes none of them."""
import json
import subprocess
import sys
from pathlib import Path

from test_demo_report import COMPARE

from continuum.cli.main import main
from dem_ref.halfspace import HalfSpace
from dem_ref.quasistatic import QuasiStatic

ROOT = Path(__file__).resolve().parents[2]
SWEEP = '[load]\nnormal_load = ["1 mN", "2 mN", "3 mN"]\n[dem]\nqs_positions = 2\n'
MAP = SWEEP + '[sweep]\n"pattern.bump_radius" = ["4 um", "6 um"]\n"coating.p_crit" = ["2 GPa", "3 GPa"]\n'


class Interrupter:
    """Wraps ``cls.method``: counts the calls, raises KeyboardInterrupt at call ``after + 1``."""

    def __init__(self, monkeypatch, cls, method, after=None):
        self.calls, self.after = 0, after
        real = getattr(cls, method)

        def wrapped(solver, *args, **kwargs):
            if self.after is not None and self.calls == self.after:
                raise KeyboardInterrupt
            self.calls += 1
            return real(solver, *args, **kwargs)
        monkeypatch.setattr(cls, method, wrapped)


def _interrupted(capsys, argv):
    """Run argv, expecting the interrupt: its one stderr line."""
    assert main(argv) == 130
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, lines
    return lines[0]


def _write(tmp_path, text):
    path = tmp_path / "s.toml"
    path.write_text(text)
    return path


def test_dem_keeps_the_finished_points_and_resumes(tmp_path, capsys, monkeypatch):
    scene, out = _write(tmp_path, SWEEP), tmp_path / "out"
    argv = ["dem", str(scene), "--out", str(out), "--no-plots", "--quiet"]
    with monkeypatch.context() as m:
        Interrupter(m, QuasiStatic, "solve", after=2)
        line = _interrupted(capsys, argv)
    assert line == f"superlub dem: interrupted; 2 finished points written to {out / 'results.json'}; " \
                   "the next run resumes from them"
    res = json.loads((out / "results.json").read_text())
    assert res["interrupted"] and [p["normal_load"] for p in res["points"]] == [1e-3, 2e-3]
    assert main(["report", str(out)]) == 0                         # an interrupted study reads back
    assert "INTERRUPTED" in (out / "report.md").read_text()
    finished = {f: f.stat().st_mtime_ns for f in (out / "points").glob("*.json")}
    assert len(finished) == 2
    again = Interrupter(monkeypatch, QuasiStatic, "solve")
    assert main(argv) == 0
    assert again.calls == 1                                        # only the third load
    assert all(f.stat().st_mtime_ns == t for f, t in finished.items())
    res = json.loads((out / "results.json").read_text())
    assert len(res["points"]) == 3 and "interrupted" not in res and res["f_trans"][0]["value"] > 0


def test_a_real_sigint_ends_dem_with_one_line_and_130(tmp_path):
    """SIGINT from the process to itself after the first point (Python turns it into a
    KeyboardInterrupt at its next bytecode): exit status 130, stderr one line."""
    scene, out = _write(tmp_path, SWEEP), tmp_path / "out"
    driver = f"""
import os, signal, sys
signal.signal(signal.SIGINT, signal.default_int_handler)   # as at a terminal (a background job ignores it)
from dem_ref.quasistatic import QuasiStatic
from continuum.cli.main import main
real, calls = QuasiStatic.solve, []
def solve(self, f_n):
    if calls:
        os.kill(os.getpid(), signal.SIGINT)
    calls.append(f_n)
    return real(self, f_n)
QuasiStatic.solve = solve
sys.exit(main(["dem", {str(scene)!r}, "--out", {str(out)!r}, "--no-plots", "--quiet"]))
"""
    proc = subprocess.run([sys.executable, "-c", driver], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 130, proc.stderr
    assert proc.stderr.strip().splitlines() == [
        f"superlub dem: interrupted; 1 finished point written to {out / 'results.json'}; "
        "the next run resumes from them"]
    assert len(json.loads((out / "results.json").read_text())["points"]) == 1


def test_fe_keeps_the_finished_points_and_resumes(tmp_path, capsys, monkeypatch):
    """The continuum study (its boundary-element points, coarse): interrupted in its second."""
    import continuum.bem.point as bem_point
    scene, out = _write(tmp_path, COMPARE), tmp_path / "fe"
    argv = ["fe", str(scene), "--out", str(out), "--no-fields", "--quiet"]
    real = bem_point.solve_point
    calls = []

    def solve_point(*args, **kwargs):
        if stop and len(calls) == 1:
            raise KeyboardInterrupt
        calls.append(args[1])
        return real(*args, **kwargs)
    monkeypatch.setattr(bem_point, "solve_point", solve_point)
    stop = True
    line = _interrupted(capsys, argv)
    assert line.startswith("superlub fe: interrupted; 1 finished point written to ")
    assert len(json.loads((out / "results.json").read_text())["points"]) == 1
    stop, calls[:] = False, []
    assert main(argv) == 0
    assert calls == [1e-3, 2e-3]                                   # 0.5 mN was kept
    assert len(json.loads((out / "results.json").read_text())["points"]) == 3


def test_compare_keeps_each_studys_points_and_resumes(tmp_path, capsys, monkeypatch):
    """Interrupted in the half-space reduction's second point: the tethered study is whole on
    disk, the half-space one holds its first point; the rerun solves only the rest. A point
    above F_trans takes a second solve (the other friction rule, studies.dem.by_rule)."""
    scene, out = _write(tmp_path, COMPARE), tmp_path / "cmp"
    argv = ["compare", str(scene), "--out", str(out), "--quiet"]
    with monkeypatch.context() as m:
        tethered = Interrupter(m, QuasiStatic, "solve")
        Interrupter(m, HalfSpace, "solve", after=1)
        line = _interrupted(capsys, argv)
    assert line == (f"superlub compare: interrupted; 1 finished point written to "
                    f"{out / 'halfspace' / 'results.json'}; the next run resumes from them")
    points = json.loads((out / "tethered" / "results.json").read_text())["points"]
    assert len(points) == 3 and tethered.calls == sum(1 + p["switched"] for p in points)
    first = json.loads((out / "halfspace" / "results.json").read_text())["points"]
    tethered, halfspace = Interrupter(monkeypatch, QuasiStatic, "solve"), Interrupter(monkeypatch, HalfSpace, "solve")
    assert main(argv) == 0
    rest = json.loads((out / "halfspace" / "results.json").read_text())["points"][len(first):]
    assert tethered.calls == 0 and len(rest) == 2 and halfspace.calls == sum(1 + p["switched"] for p in rest)
    assert (out / "results.json").is_file()


def test_design_keeps_the_finished_cells_and_resumes(tmp_path, capsys, monkeypatch):
    """A 2 x 2 map interrupted in its second cell's first solve (after the validated region's
    two solves, region.load_region, and the first cell's three): results.json holds the first
    cell; the rerun solves the region again and the other cells' nine points only."""
    scene, out = _write(tmp_path, MAP), tmp_path / "map"
    argv = ["design", str(scene), "--out", str(out), "--no-plots", "--quiet"]
    with monkeypatch.context() as m:
        Interrupter(m, QuasiStatic, "solve", after=5)
        line = _interrupted(capsys, argv)
    assert line == f"superlub design: interrupted; 3 finished points written to {out / 'results.json'}; " \
                   "the next run resumes from them"
    res = json.loads((out / "results.json").read_text())
    assert res["interrupted"] and len(res["f_trans"]) == 1 and len(res["cells"]) == 1
    assert main(["report", str(out)]) == 0 and "INTERRUPTED" in (out / "report.md").read_text()
    again = Interrupter(monkeypatch, QuasiStatic, "solve")
    assert main(argv) == 0
    assert again.calls == 2 + 9
    res = json.loads((out / "results.json").read_text())
    assert len(res["points"]) == 12 and "maps" in res
