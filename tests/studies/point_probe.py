"""One scene through ``continuum.api.reduction_point`` in its own process, under a memory and a
time budget: the probe of tests/studies/test_bounded.py and bench/bounded.py.

    probe(scene_dict, load, out_dir, memory=4 << 30, seconds=300) -> outcome dict

The child (this file run as a script) reads the scene, solves the load through the scene's
own [tethers] model (by the scene's own name for it, old names included, unless ``model`` is
given), and prints one JSON line:
``outcome`` "result" (every number of the point finite, the F_trans search ended with a
value, none, or a note), "failed" (the study recorded the point or the search as failed, with
its one-line error), "input_error" (an InputError: the scene or the point refused) or
"crash" (any other exception, with its traceback). The parent adds "killed" (a signal, e.g.
the address-space limit's) and "timeout" (killed at ``seconds``). ``peak_rss``: the child's
peak resident memory (its VmHWM; of a killed child os.wait4's ru_maxrss, which may include
the parent's resident size at the fork).
"""
from __future__ import annotations

import json
import math
import os
import resource
import signal
import subprocess
import sys
import threading
import time
import traceback
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
NUMBERS = ("n_contacts", "contact_radius", "pmax_max", "pmax_mean", "friction_force", "cof")


def _child(spec):
    from continuum import api
    from dem_ref.errors import InputError
    out = {}
    t0 = time.perf_counter()
    try:
        sc = api.scene(spec["scene"])
        model = spec.get("model") or spec["scene"].get("tethers", {}).get("model", sc.tethers.model)
        point = api.reduction_point(sc, spec["load"], model=model, out=spec["out"])
        ft = json.loads((Path(spec["out"]) / "results.json").read_text())["f_trans"]
        errors = [e for e in [point.error] + [f.get("error") for f in ft] if e]
        if errors:
            out.update(outcome="failed", error=errors[0])
        else:
            nums = {k: getattr(point, k) for k in NUMBERS}
            out.update(outcome="result" if all(math.isfinite(v) for v in nums.values()) else "crash",
                       numbers=nums, f_trans=[f.get("value") for f in ft], notes=[f.get("note") for f in ft])
    except InputError as exc:
        out.update(outcome="input_error", error=str(exc))
    except Exception as exc:                # noqa: BLE001 - the property under test
        out.update(outcome="crash", error=f"{type(exc).__name__}: {exc}", traceback=traceback.format_exc())
    out["wall"] = time.perf_counter() - t0
    out["peak_rss"] = peak_rss()
    print("PROBE " + json.dumps(out, default=str), flush=True)


def peak_rss() -> int:
    """This process's peak resident memory [B]: /proc's VmHWM, which starts afresh at exec
    (getrusage's ru_maxrss keeps the parent's resident size from before the exec)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) * 1024
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def probe(scene: dict, load, out_dir, memory: int = 4 << 30, seconds: float = 300.0, model: str | None = None,
          root: Path = ROOT) -> dict:
    """The outcome of one point (module doc) in a child limited to ``memory`` bytes of address
    space and ``seconds`` of wall time; ``model``: the API's model= (default: the scene's own
    name); ``root``: the source tree the child imports (bench/bounded.py --root)."""
    spec = json.dumps(dict(scene=scene, load=load, out=str(out_dir), model=model))

    def limits():
        resource.setrlimit(resource.RLIMIT_AS, (memory, memory))
    env = dict(os.environ, NUMBA_NUM_THREADS="1", PYTHONPATH=str(root))
    t0 = time.perf_counter()
    proc = subprocess.Popen([sys.executable, __file__, spec], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            preexec_fn=limits, cwd=root, env=env, text=True)
    streams = {}
    readers = [threading.Thread(target=lambda k=k, f=f: streams.__setitem__(k, f.read()))
               for k, f in (("out", proc.stdout), ("err", proc.stderr))]
    for r in readers:
        r.start()
    timed_out = False
    while True:                     # reaped here, not by Popen, to keep the child's own rusage
        pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
        if pid:
            break
        if time.perf_counter() - t0 > seconds:
            os.kill(proc.pid, signal.SIGKILL)
            timed_out = True
            pid, status, usage = os.wait4(proc.pid, 0)
            break
        time.sleep(0.05)
    proc.returncode = os.waitstatus_to_exitcode(status)
    for r in readers:
        r.join()
    stdout, stderr = streams.get("out", ""), streams.get("err", "")
    line = next((ln for ln in stdout.splitlines() if ln.startswith("PROBE ")), None)
    res = json.loads(line[6:]) if line else dict(
        outcome="timeout" if timed_out else "killed", error=stderr.strip()[-600:])
    res.setdefault("peak_rss", usage.ru_maxrss * 1024)    # a killed child: rusage (an upper bound)
    res.update(elapsed=time.perf_counter() - t0, returncode=proc.returncode)
    return res


if __name__ == "__main__":
    _child(json.loads(sys.argv[1]))
