"""MPI: two ranks give the one-rank answer (the issue: within 1e-6 relative in F_N, F_t).

Both runs solve the same coarse half-model Hertz contact with sliding (constant mu) in a
subprocess; the solver tolerances (SNES rtol 1e-9, load 1e-4 relative but the same secant
path) leave partition-dependent differences far below 1e-6.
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
from fe_cases import hertz_scene, solve_flat
sc = hertz_scene(dict(slide_steps=3, control="indentation", indentation=2e-9),
                 coating=dict(mu_low=0.3, mu_high=0.3))
model, state, curve = solve_flat({mesh!r}, sc, 1e-3, n_a=1.25, width=100)
if MPI.COMM_WORLD.rank == 0:
    json.dump(dict(f_n=state["normal_force"], f_t=state["friction_force"]), open({out!r}, "w"))
"""


def _run(tmp_path, ranks):
    out = tmp_path / f"r{ranks}.json"
    script = tmp_path / "run.py"
    script.write_text(SCRIPT.format(tests=str(Path(__file__).parent), mesh=str(tmp_path / f"m{ranks}"),
                                    out=str(out)))
    cmd = [sys.executable, str(script)]
    if ranks > 1:
        cmd = [shutil.which("mpirun"), "-n", str(ranks), "--oversubscribe"] + cmd
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", PYTHONPATH=str(Path(__file__).parent.parent) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    subprocess.run(cmd, check=True, capture_output=True, env=env, timeout=600)
    return json.loads(out.read_text())


@pytest.mark.skipif(shutil.which("mpirun") is None, reason="no mpirun")
def test_two_ranks_equal_one_rank(tmp_path):
    one, two = _run(tmp_path, 1), _run(tmp_path, 2)
    assert two["f_n"] == pytest.approx(one["f_n"], rel=1e-6)
    assert two["f_t"] == pytest.approx(one["f_t"], rel=1e-6)
