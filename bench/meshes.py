"""Benchmarks of the mesher: prints a table, writes bench/meshes.json.

    .venv/bin/python bench/meshes.py [--loads 1mN,10mN,0.1N,1N] [--levels 0,1] [--max-nodes 2000000]

Per paper load (the default scene, docs/model.md section 1) and level: nodes (and the
estimate made before meshing), cells, bumps meshed, min quality, wall time, peak
memory (each case in its own process, ru_maxrss). Targets (issue 3): 1 mN at level 0
in <= 30 s, 1 N at level 0 in <= 5 min, memory within the budget. The mesher alone is
measured, so [mesh] max_nodes is --max-nodes (2e6, the mesher's ~7 GiB; the scene default,
5e4, is the FE's budget); a case whose estimate exceeds it is reported as refused. Every row
records its date, version and machine (continuum.results.recorded); rows of cases not run
keep their values from the file.
"""
import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

# bench/continuum.py beside this file would shadow the continuum package
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]
from continuum.results import recorded  # noqa: E402
from continuum.scene import from_dict  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent

CHILD = r"""
import json, resource, sys, time
from continuum.scene import from_dict
from meshes.build import build_mesh
from meshes.plan import MeshError
load, level, out, max_nodes = sys.argv[1], int(sys.argv[2]), sys.argv[3], int(sys.argv[4])
sc = from_dict({"load": {"normal_load": load}, "mesh": {"max_nodes": max_nodes}}, name="bench")
t = time.perf_counter()
try:
    s = build_mesh(sc, level, out, render=False).summary
    res = {k: s[k] for k in ("nodes", "cells", "bumps_meshed", "quality_min", "estimated_nodes",
                             "symmetry", "size_min", "size_max")}
except MeshError as exc:
    res = {"refused": str(exc)}
res["time"] = time.perf_counter() - t
res["peak_mib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps(res))
"""

TARGETS = {("1 mN", 0): 30.0, ("1 N", 0): 300.0}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--loads", default="1 mN,10 mN,0.1 N,1 N")
    ap.add_argument("--levels", default="0,1")
    ap.add_argument("--max-nodes", type=int, default=2_000_000, help="[mesh] max_nodes of the cases")
    ap.add_argument("--out", type=Path, default=ROOT / "bench" / "meshes.json")
    args = ap.parse_args(argv)
    rows, rec = [], recorded(ROOT)
    print(f"{'load':>7} {'L':>2} {'nodes':>9} {'estimate':>9} {'cells':>9} {'bumps':>6} "
          f"{'q_min':>6} {'time s':>8} {'MiB':>7}  target")
    for load in [s.strip() for s in args.loads.split(",")]:
        for level in [int(v) for v in args.levels.split(",")]:
            with tempfile.TemporaryDirectory() as d:
                p = subprocess.run([sys.executable, "-c", CHILD, load, str(level), d, str(args.max_nodes)],
                                   capture_output=True, text=True, cwd=ROOT)
            if p.returncode != 0:
                r = {"error": p.stderr.strip().splitlines()[-1] if p.stderr.strip() else "failed"}
            else:
                r = json.loads(p.stdout.strip().splitlines()[-1])
            r.update(load=load, level=level, recorded=rec)
            target = TARGETS.get((load, level))
            r["target_s"] = target
            rows.append(r)
            if "nodes" in r:
                ok = "" if target is None else ("met" if r["time"] <= target else "MISSED")
                print(f"{load:>7} {level:>2} {r['nodes']:>9} {r['estimated_nodes']:>9.0f} "
                      f"{r['cells']:>9} {r['bumps_meshed']:>6} {r['quality_min']:>6.3f} "
                      f"{r['time']:>8.1f} {r['peak_mib']:>7.0f}  "
                      f"{'' if target is None else f'<= {target:g} s {ok}'}")
            else:
                print(f"{load:>7} {level:>2}  {r.get('refused') or r.get('error')}")
            sys.stdout.flush()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    if args.out.exists():                        # keep the rows of the (load, level) cases not run now
        ran = {(r["load"], r["level"]) for r in rows}
        old = json.loads(args.out.read_text())
        old = old["rows"] if isinstance(old, dict) else old
        rows = [r for r in old if (r["load"], r["level"]) not in ran] + rows
        rows.sort(key=lambda r: (r["level"], from_dict({"load": {"normal_load": r["load"]}}).load.normal_load))
    args.out.write_text(json.dumps(dict(kind="bench-meshes", rows=rows), indent=1) + "\n")
    print(f"written {args.out}")


if __name__ == "__main__":
    main()
