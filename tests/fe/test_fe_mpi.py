"""MPI: two ranks give the one-rank answer (the issue: within 1e-6 relative in F_N, F_t).

Both runs solve the same coarse half-model Hertz contact with sliding in a subprocess,
with constant mu and with the pointwise pressure-switched mu (p_crit = 0.7 p0), whose
projected pressure is a parallel surface solve (measured: F_t equal to 1.4e-13); the solver
tolerances (SNES rtol 1e-9, load 1e-4 relative but the same secant path) leave
partition-dependent differences far below 1e-6.
"""
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

SCRIPT = """
import json, sys
sys.path.insert(0, {tests!r})
from mpi4py import MPI
from fe_cases import hertz_reference, hertz_scene, solve_flat
_a, p0, _d = hertz_reference(hertz_scene(), 1e-3)
coating = {coating!r}
coating["p_crit"] = coating.pop("p_crit_over_p0") * p0
sc = hertz_scene(dict(slide_steps=3, control="indentation", indentation=2e-9), coating=coating)
model, state, curve = solve_flat({mesh!r}, sc, 1e-3, n_a=1.25, width=100)
if MPI.COMM_WORLD.rank == 0:
    json.dump(dict(f_n=state["normal_force"], f_t=state["friction_force"]), open({out!r}, "w"))
"""


def _run(tmp_path, ranks, coating):
    out = tmp_path / f"r{ranks}.json"
    script = tmp_path / "run.py"
    script.write_text(SCRIPT.format(tests=str(Path(__file__).resolve().parents[1]), mesh=str(tmp_path / f"m{ranks}"),
                                    out=str(out), coating=coating))
    cmd = [sys.executable, str(script)]
    if ranks > 1:
        cmd = [shutil.which("mpirun"), "-n", str(ranks), "--oversubscribe"] + cmd
    path = str(Path(__file__).resolve().parents[2]) + os.pathsep + os.environ.get("PYTHONPATH", "")
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", PYTHONPATH=path)
    subprocess.run(cmd, check=True, capture_output=True, env=env, timeout=600)
    return json.loads(out.read_text())


@pytest.mark.skipif(shutil.which("mpirun") is None, reason="no mpirun")
@pytest.mark.parametrize("coating", [
    # constant mu: in the slow suite (20 s); the switched case's default run covers the
    # same ranks with the lagged mu's reductions on top
    pytest.param(dict(mu_low=0.3, mu_high=0.3, p_crit_over_p0=1.0), marks=pytest.mark.slow),
    dict(mu_low=0.01, mu_high=0.5, p_crit_over_p0=0.7)], ids=["constant_mu", "switched_mu"])
def test_two_ranks_equal_one_rank(tmp_path, coating):
    one, two = _run(tmp_path, 1, coating), _run(tmp_path, 2, coating)
    assert two["f_n"] == pytest.approx(one["f_n"], rel=1e-6)
    assert two["f_t"] == pytest.approx(one["f_t"], rel=1e-6)


@pytest.mark.skipif(shutil.which("mpirun") is None, reason="no mpirun")
def test_a_mesh_refused_on_rank_0_ends_every_rank_with_one_error_line(tmp_path):
    """The mesher runs on rank 0 only; its refusal (here: over the node budget, before any
    meshing) must reach the other ranks, which would otherwise wait in the broadcast
    forever: exit status 2 and the one-line error said once, well inside the timeout."""
    scene = tmp_path / "small-budget.toml"
    scene.write_text('[load]\nnormal_load = ["1 mN"]\n[mesh]\nmax_nodes = 1000\n[continuum]\nmethod = "fe"\n')
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               PYTHONPATH=str(Path(__file__).resolve().parents[2]) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    cmd = [shutil.which("mpirun"), "-n", "2", "--oversubscribe", sys.executable, "-m", "continuum.cli.main",
           "fe", str(scene), "--no-fields", "--quiet", "--out", str(tmp_path / "out")]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=120)
    errors = [line for line in proc.stderr.splitlines() if line.startswith("superlub fe: error:")]
    assert proc.returncode != 0
    assert len(errors) == 1 and "max_nodes = 1000" in errors[0]
