"""A study killed part-way and restarted recomputes nothing it had finished."""
import json
import signal
import subprocess
import sys
from pathlib import Path

from continuum.cli.main import main

SCENE = """[load]
normal_load = ["1 mN", "1.5 mN", "2 mN", "2.5 mN", "3 mN"]
[dem]
mode = "dynamic"
timestep_rule = "stability"
start = "equilibrium"
equilibration_time = "1 us"
sliding_time = "2 us"
"""


# The study's process, killed (SIGKILL: no chance to clean up) right after the cache
# stores its STOP-th file: the interruption point is the test's, not a deadline's.
KILLED_RUN = """
import os, signal, sys
from continuum import results
from continuum.cli.main import main
stop, put = int(sys.argv[1]), results.PointCache.put
def put_then_die(self, key, record, arrays=None):
    out = put(self, key, record, arrays)
    if len(list(self.dir.glob("*.json"))) >= stop:
        os.kill(os.getpid(), signal.SIGKILL)
    return out
results.PointCache.put = put_then_die
main(sys.argv[2:])
"""


def test_killed_study_resumes_without_recomputing(tmp_path, capsys):
    scene = tmp_path / "s.toml"
    scene.write_text(SCENE)
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-c", KILLED_RUN, "2", "dem", str(scene),
                           "--out", str(out), "--no-plots", "--quiet"],
                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=600)
    assert proc.returncode == -signal.SIGKILL
    points = out / "points"
    finished = {f.name: f.stat().st_mtime_ns for f in points.glob("*.json")}
    assert len(finished) == 2, "killed after its second point"
    assert main(["dem", str(scene), "--out", str(out), "--no-plots"]) == 0
    err = capsys.readouterr().err
    assert err.count("(cached)") == len(finished)
    for name, mtime in finished.items():
        assert (points / name).stat().st_mtime_ns == mtime      # not rewritten
    res = json.loads((out / "results.json").read_text())
    assert len(res["points"]) == 5 and not res.get("failed")


def test_cache_keys_hash_the_solver_layers_not_the_report(tmp_path):
    """A point's key hashes the sources of the layers that compute it (continuum.results
    FE_SOURCES, DEM_SOURCES): editing a report or study module keeps every cached point,
    editing the FE solver does not."""
    import shutil

    from continuum.results import DEM_SOURCES, FE_SOURCES
    from dem_ref.store import code_version
    root = Path(__file__).resolve().parents[2]
    copy = tmp_path / "tree"
    for pkg in ("dem_ref", "meshes", "continuum"):
        shutil.copytree(root / pkg, copy / pkg, ignore=shutil.ignore_patterns("__pycache__"))
    before = {k: code_version(v, root=copy) for k, v in (("fe", FE_SOURCES), ("dem", DEM_SOURCES))}
    page = copy / "continuum" / "report" / "page.py"
    page.write_text(page.read_text() + "\n# edit\n")
    study = copy / "continuum" / "studies" / "compare.py"
    study.write_text(study.read_text() + "\n# edit\n")
    assert {k: code_version(v, root=copy) for k, v in (("fe", FE_SOURCES), ("dem", DEM_SOURCES))} == before
    model = copy / "continuum" / "fe" / "model.py"
    model.write_text(model.read_text() + "\n# edit\n")
    assert code_version(FE_SOURCES, root=copy) != before["fe"]
    assert code_version(DEM_SOURCES, root=copy) == before["dem"]
