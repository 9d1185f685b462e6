"""Studies on Dask (continuum/studies/distributed.py) give the serial results, and a worker killed
mid-study costs no finished point.

Distributed equals serial: the same sweep through `superlub dem` serially and on a
two-worker local cluster writes the same per-point records and F_trans entries, exactly
(every float bit for bit; only wall times and the engine entry differ): each variant is
one task running its loads in the serial order, and the cache is the record. Killing a
worker: its task is retried on the other one, which reuses the loads already in the
cache; no cache file written before the kill is rewritten, then or by a rerun.
"""
import json
import os
import signal

import pytest

from continuum.cli.main import main
from continuum.scene import from_dict, load
from continuum.studies.dem import run_dem
from continuum.studies.distributed import Engine, _workers_in_processes

SWEEP = """[load]
normal_load = ["1 mN", "10 mN", "0.1 N"]
[sweep]
"coating.p_crit" = ["2 GPa", "4 GPa"]
"pattern.bump_radius" = ["4 um", "5 um"]
"""


def _strip(points):
    """The records without their wall times, as JSON text (NaN equals NaN there)."""
    return json.dumps([{k: v for k, v in p.items() if k != "wall_time"} for p in points], sort_keys=True)


def test_distributed_equals_serial(tmp_path):
    scene = tmp_path / "sweep.toml"
    scene.write_text(SWEEP)
    for out, extra in (("serial", []), ("dask", ["--workers", "2"])):
        assert main(["dem", str(scene), "--out", str(tmp_path / out), "--no-plots", "--quiet"] + extra) == 0
    a, b = (json.loads((tmp_path / o / "results.json").read_text()) for o in ("serial", "dask"))
    assert len(a["points"]) == 12 and len(a["f_trans"]) == 4
    assert _strip(a["points"]) == _strip(b["points"])
    assert a["f_trans"] == b["f_trans"]
    assert b["engine"]["kind"] == "dask" and a["engine"]["kind"] == "serial"
    assert set(a) == set(b)


def test_design_map_on_threads_equals_serial(tmp_path):
    """The design map on a threaded two-worker cluster (fast to start) and serially."""
    from continuum.studies.design.study import run_design
    sc = from_dict({"load": {"normal_load": ["1 mN"]},
                    "sweep": {"coating.p_crit": ["2 GPa", "3 GPa"], "pattern.bump_radius": ["4 um", "5 um"]}})
    serial = run_design(sc, tmp_path / "s", progress=False)
    with Engine(workers=2, processes=False, progress=False) as eng:
        dask = run_design(sc, tmp_path / "d", engine=eng, progress=False)
    assert dask["maps"] == serial["maps"] and dask["f_trans"] == serial["f_trans"]
    assert _strip(dask["points"]) == _strip(serial["points"])


KILL = """[load]
normal_load = ["1 mN", "1.5 mN", "2 mN"]
[dem]
mode = "dynamic"
timestep_rule = "stability"
start = "equilibrium"
equilibration_time = "1 us"
sliding_time = "2 us"
[sweep]
"coating.p_crit" = ["2 GPa", "3 GPa"]
"""


def _files(points):
    return {f.name: (f.stat().st_ino, f.stat().st_mtime_ns) for f in points.glob("*.json")}


def _die_after_first_point(flag):
    """Run in each worker: the first worker to store a point (the flag file, created
    exclusively, says which) writes that point's name and the cache's files into the flag
    and kills itself with SIGKILL right after it, mid-task (the first of its task's four
    files); every later store, on any worker, runs as usual."""
    from continuum import results
    put = results.PointCache.put

    def put_then_die(self, key, record, arrays=None):
        out = put(self, key, record, arrays)
        try:
            fd = os.open(flag, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            return out
        with os.fdopen(fd, "w") as f:
            json.dump({"point": f"{key}.json", "files": _files(self.dir)}, f)
        os.kill(os.getpid(), signal.SIGKILL)
    results.PointCache.put = put_then_die


def test_killed_worker_recomputes_no_finished_point(tmp_path):
    scene = tmp_path / "kill.toml"
    scene.write_text(KILL)
    sc = load(scene)
    out, flag = tmp_path / "out", tmp_path / "killed.json"
    points = out / "points"
    with Engine(workers=2, progress=False) as eng:
        pids = eng.client().run(os.getpid)
        assert _workers_in_processes(eng.client()) is True      # what --scheduler would record
        eng.client().run(_die_after_first_point, str(flag))
        res = run_dem(sc, out, progress=False, engine=eng)
        alive = eng.client().run(os.getpid)
    killed = json.loads(flag.read_text())
    before = {k: tuple(v) for k, v in killed["files"].items()}
    assert killed["point"] in before and len(before) < 8          # killed mid-study
    assert len(set(pids.values()) - set(alive.values())) == 1      # that worker is gone
    assert len(res["points"]) == 6 and len(res["f_trans"]) == 2 and not res["failed"]
    after = _files(points)
    assert all(after[k] == v for k, v in before.items())        # not rewritten by the retry
    again = run_dem(sc, out, progress=False)                    # and a rerun recomputes nothing
    assert _files(points) == after
    assert _strip(again["points"]) == _strip(res["points"]) and again["f_trans"] == res["f_trans"]


def test_engine_options_are_checked():
    from dem_ref.errors import InputError
    with pytest.raises(InputError, match="--workers 0"):
        Engine(workers=0)
    with pytest.raises(InputError, match="give one"):
        Engine(workers=2, scheduler="tcp://127.0.0.1:1")
    assert Engine().describe() == {"kind": "serial"}


def test_bem_fe_study_on_dask_equals_serial(tmp_path):
    """`superlub fe` of a boundary-element scene (flat Hertz, two slider radii): the
    continuum's variants as tasks in worker processes give the serial records."""
    scene = tmp_path / "bem.toml"
    scene.write_text('[pattern]\nlattice = "flat"\n[load]\nnormal_load = ["1 mN", "2 mN"]\n'
                     '[continuum]\nmethod = "bem"\nsliding = "no"\n'
                     '[sweep]\n"slider.radius" = ["4 mm", "5 mm"]\n')
    for out, extra in (("serial", []), ("dask", ["--workers", "2"])):
        assert main(["fe", str(scene), "--out", str(tmp_path / out), "--no-fields", "--quiet"] + extra) == 0
    a, b = (json.loads((tmp_path / o / "results.json").read_text()) for o in ("serial", "dask"))
    assert len(a["points"]) == 4 and _strip(a["points"]) == _strip(b["points"])


def test_scheduler_address_runs_on_that_clusters_workers(tmp_path):
    """--scheduler ADDRESS: a study attached to a running scheduler (here a threaded local
    cluster started apart) runs its tasks there and gives the serial records; its engine
    entry says the workers are threads, as that cluster started them."""
    from distributed import LocalCluster

    from continuum.studies.design.study import run_design
    sc = from_dict({"load": {"normal_load": ["1 mN"]},
                    "sweep": {"coating.p_crit": ["2 GPa", "3 GPa"], "pattern.bump_radius": ["4 um", "5 um"]}})
    serial = run_design(sc, tmp_path / "s", progress=False)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        with Engine(scheduler=cluster.scheduler_address, progress=False) as eng:
            dask = run_design(sc, tmp_path / "d", engine=eng, progress=False)
            ran = eng.client().run(lambda dask_worker: dask_worker.state.executed_count)
        assert dask["engine"] == {"kind": "dask", "workers": None, "scheduler": cluster.scheduler_address,
                                  "processes": False, "ranks": 1}
    assert sum(ran.values()) >= 4                   # the four cells ran on that cluster's workers
    assert dask["maps"] == serial["maps"] and _strip(dask["points"]) == _strip(serial["points"])


def test_an_mpirun_task_streams_its_lines_and_fails_with_its_tail(capfd):
    """--ranks K runs a task under mpirun and passes its lines on as they come (a long FE
    point's progress), rank 0's result returned; a task that exits non-zero is one
    RuntimeError with the exit code and the task's last lines."""
    import sys

    from continuum.studies.distributed import run_under_mpi
    assert run_under_mpi(print, ("progress line of a rank",), 2) is None
    assert capfd.readouterr().err.count("progress line of a rank") == 2
    with pytest.raises(RuntimeError, match=r"mpirun -n 2 task failed \(exit [1-9].*a task's own last words"):
        run_under_mpi(sys.exit, ("a task's own last words",), 2)


def test_one_local_worker_shows_its_tasks_lines(capfd):
    """A task's own progress lines (a long FE point's) are shown where they cannot mix: serial
    or one local worker, whose output reaches this terminal (the worker inherits this
    process's descriptors); two workers' lines would interleave, so there the studies print
    the engine's per-task lines only."""
    assert Engine().task_lines and Engine(workers=1).task_lines and not Engine(workers=2).task_lines
    with Engine(workers=1, progress=False) as eng:
        eng.map(print, [("line of a task on the worker",)], label="probe")
    assert "line of a task on the worker" in capfd.readouterr().out
