"""Benchmark of issue 28: random scenes through ``continuum.api.reduction_point``, each point
(the load and its F_trans search) in its own process under 4 GiB of address space and a
wall-clock limit; the outcomes counted, the peak memory and the wall times.

    PYTHONPATH=. .venv/bin/python bench/bounded.py [--rows issue,schema] [--scenes 60]
        [--seconds 60] [--before DIR] [--out bench/bounded.json]

Rows:

- ``issue``: issue 28's draws, each log-uniform: pitch 0.5-30 um, bump radius 0.5-50 um,
  E 1-1000 GPa (bumps), K_z and K_xy 1e2-1e8 N/m, slider radius 0.01-100 mm, P_crit
  0.1-20 GPa, one load 1 uN-10 N; the tethered and the half-space reduction alternating
  (random.Random(1)), the model by the API's name;
- ``schema``: scenes drawn by continuum.scene.strategies across every key's range ([dem]
  mode quasistatic: the dynamic protocol's time is bounded by its step budget, beyond a
  benchmark's), through the scene's own [tethers] model name (hypothesis seed 28).

Outcomes (tests/studies/point_probe.py): result (finite numbers), failed (a point or
F_trans search the study recorded as failed, one line), input_error (one line), crash (a
traceback), killed (a signal: the address-space limit), timeout (past --seconds).
``--before DIR`` also runs the issue row on another source tree (``git archive`` of an older
commit unpacked there), as the row ``issue-before``. Prints a table and writes JSON with the
machine, the date and the code versions.
"""
import argparse
import datetime
import json
import math
import os
import platform
import random
import statistics
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# not this script's folder (its continuum.py would hide the package), the probe's instead
sys.path[:] = [str(ROOT), str(ROOT / "tests" / "studies")] + [
    p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]
from point_probe import probe  # noqa: E402

OUTCOMES = ("result", "failed", "input_error", "crash", "killed", "timeout")


def _lu(rng, lo, hi):
    return math.exp(rng.uniform(math.log(lo), math.log(hi)))


def issue_draws(n, seed=1):
    """(scene, load, model) of issue 28's ranges (module doc)."""
    rng = random.Random(seed)
    out = []
    for k in range(n):
        scene = {"pattern": {"pitch": f"{_lu(rng, 0.5, 30):.4g} um", "bump_radius": f"{_lu(rng, 0.5, 50):.4g} um"},
                 "material": {"youngs_modulus": f"{_lu(rng, 1, 1000):.4g} GPa"},
                 "tethers": {"k_z": f"{_lu(rng, 1e2, 1e8):.4g} N/m", "k_xy": f"{_lu(rng, 1e2, 1e8):.4g} N/m"},
                 "slider": {"radius": f"{_lu(rng, 0.01, 100):.4g} mm"},
                 "coating": {"p_crit": f"{_lu(rng, 0.1, 20):.4g} GPa"}}
        out.append((scene, f"{_lu(rng, 1e-6, 10):.4g} N", ("tethered", "halfspace")[k % 2]))
    return out


def schema_draws(n, seed=28):
    """(scene, load, None) drawn by the schema's strategies (module doc), in hypothesis' order."""
    from hypothesis import given, settings
    from hypothesis import seed as hyp_seed

    from continuum.scene.schema import fields_of
    from continuum.scene.strategies import field_values, scene_dicts
    from dem_ref.params import Load
    out = []

    @hyp_seed(seed)
    @settings(max_examples=n, database=None, deadline=None)
    @given(scene_dicts(fixed={"dem": {"mode": "quasistatic"}}), field_values(fields_of(Load)["normal_load"]))
    def collect(scene, load):
        out.append((scene, load, None))
    collect()
    return out[:n]


def run_row(name, draws, seconds, root):
    """Every draw through the probe (after one uncounted point of each reduction, which fills
    the tree's numba cache): the row's counts, memory and times, and each outcome."""
    for model in ("tethered", "halfspace"):
        with tempfile.TemporaryDirectory(prefix="bench_bounded_") as tmp:
            probe({"load": {"normal_load": "1 mN"}}, "1 mN", Path(tmp) / "out", seconds=600, model=model, root=root)
    outcomes = []
    for k, (scene, load, model) in enumerate(draws):
        with tempfile.TemporaryDirectory(prefix="bench_bounded_") as tmp:
            res = probe(scene, load, Path(tmp) / "out", seconds=seconds, model=model, root=root)
        res.update(scene=scene, load=load, model=model)
        outcomes.append(res)
        print(f"  {name} {k + 1}/{len(draws)}: {res['outcome']} {res['elapsed']:.1f} s "
              f"{res['peak_rss'] / 2 ** 20:.0f} MiB {(res.get('error') or '')[:100]}", file=sys.stderr, flush=True)
    counts = Counter(r["outcome"] for r in outcomes)
    rss = [r["peak_rss"] for r in outcomes]
    wall = [r["elapsed"] for r in outcomes]
    return dict(row=name, scenes=len(draws), **{o: counts.get(o, 0) for o in OUTCOMES},
                peak_rss_max=max(rss), peak_rss_median=statistics.median(rss), wall_max=max(wall),
                wall_median=statistics.median(wall), seconds_limit=seconds, outcomes=outcomes)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", default="issue,schema")
    ap.add_argument("--scenes", type=int, default=60)
    ap.add_argument("--seconds", type=float, default=60.0, help="wall-clock limit per point (the issue's 60 s)")
    ap.add_argument("--before", type=Path, help="also run the issue row on this source tree")
    ap.add_argument("--out", type=Path, default=ROOT / "bench" / "bounded.json")
    args = ap.parse_args()
    from dem_ref.store import code_version
    rows, versions = [], {"this": code_version()}
    doc = dict(rows=rows, machine=dict(platform=platform.platform(), cpus=os.cpu_count(), node=platform.node()),
               date=datetime.date.today().isoformat(), versions=versions,
               command="bench/bounded.py " + " ".join(sys.argv[1:]))
    runs = [(name, ROOT) for name in args.rows.split(",")]
    if args.before is not None:
        runs.append(("issue-before", args.before.resolve()))
        versions["before"] = code_version(root=args.before.resolve())
    for name, root in runs:
        draws = schema_draws(args.scenes) if name == "schema" else issue_draws(args.scenes)
        rows.append(run_row(name, draws, args.seconds, root))
        doc["load_average"] = os.getloadavg()[0]
        args.out.write_text(json.dumps(doc, indent=1, default=str))        # after each row
    print(f"{'row':8} {'scenes':>6} " + " ".join(f"{o:>11}" for o in OUTCOMES) + "  peak RSS max  wall max")
    for r in rows:
        print(f"{r['row']:8} {r['scenes']:>6} " + " ".join(f"{r[o]:>11}" for o in OUTCOMES)
              + f"  {r['peak_rss_max'] / 2 ** 20:8.0f} MiB {r['wall_max']:7.1f} s")


if __name__ == "__main__":
    t0 = time.perf_counter()
    main()
    print(f"bench/bounded.py: {time.perf_counter() - t0:.0f} s", file=sys.stderr)
