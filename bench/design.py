"""Benchmarks of the design maps and the distributed engine: prints a table, writes JSON.

    PYTHONPATH=. .venv/bin/python bench/design.py [--only NAME] [--out bench/design.json]

Rows (issue 14's targets in brackets), each a fresh `superlub design` process with an
empty cache, timed as a whole (Python start, the Dask cluster's start, every cell, the
maps and plots):

- map_tethered: scenes/design/paper-radius-pcrit.toml, 40 x 40 cells (R x P_crit),
  tethered reduction, --workers 2 [<= 120 s];
- map_halfspace: the same map with the half-space reduction, --workers 2 [<= 600 s];
- speedup: a 20 x 20 map of the same ranges (tethered; --speedup-cells N for N x N),
  --workers 1 and --workers 2 in one run, the ratio of their wall times (and of the load
  points' summed solve times, which shows how much slower each solve ran beside a second
  worker);
- hs_1n: the half-space reduction's load point at 1 N (8 slider positions, warm), the
  case "hs" of bench/dem.py in its own process, median of 5 [<= 20 ms].

Also recorded: each process's CPU time (its reaped children's included), the load average
of the machine before each row (other jobs share its 2 cores: timings are wall-clock), and
the maps' F_trans range, and per row its date, version and machine. The maps'
results.json are kept in out/bench-design/<row>/.
"""
import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

# bench/continuum.py beside this file would shadow the continuum package
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]
from continuum.results import recorded  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
MAP = ROOT / "scenes" / "design" / "paper-radius-pcrit.toml"
OUT = ROOT / "out" / "bench-design"


def _small_map(n):
    """The paper map's scene at n x n cells (for the speed-up row)."""
    text = MAP.read_text().replace("count = 40", f"count = {n}")
    path = OUT / f"paper-radius-pcrit-{n}.toml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def run_design(scene, model, workers, name):
    """One fresh `superlub design` process; returns its row data."""
    out = OUT / name
    shutil.rmtree(out, ignore_errors=True)
    cmd = [sys.executable, "-m", "continuum.cli.main", "design", str(scene), "--model", model,
           "--workers", str(workers), "--out", str(out), "--quiet"]
    load = os.getloadavg()[0]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode:
        print(proc.stderr[-2000:], file=sys.stderr)
        raise SystemExit(f"bench row {name} failed: {' '.join(cmd)}")
    res = json.loads((out / "results.json").read_text())
    f = [v for row in res["maps"]["f_trans"] for v in row if v is not None]
    solve = sum(p.get("wall_time", 0.0) for p in res["points"])
    return dict(wall_s=wall, cpu_s=(after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime),
                cells=len(res["f_trans"]), load_points=len(res["points"]), failed=res.get("failed", 0),
                f_trans_range=[min(f), max(f)] if f else None, cells_without_f_trans=len(res["f_trans"]) - len(f),
                load_points_solve_s=solve, load_average=load, workers=workers, model=model,
                command=" ".join(["superlub"] + cmd[3:]), results=str(out.relative_to(ROOT) / "results.json"))


def speedup(scene, repeat):
    """Two workers against one on the same map: a warm-up run (numba's and Dask's first-use
    costs), then ``repeat`` pairs run in turn (1, 2, 1, 2, ...); the ratio is the median of
    the pairs' wall-time ratios, so a drift of the machine's speed moves both runs of a pair."""
    run_design(_small_map(3), "tethered", 1, "speedup-warm")
    pairs = [(run_design(scene, "tethered", 1, f"speedup-1-{k}"), run_design(scene, "tethered", 2, f"speedup-2-{k}"))
             for k in range(repeat)]
    ratios = [one["wall_s"] / two["wall_s"] for one, two in pairs]
    med = statistics.median(ratios)
    one, two = pairs[min(range(repeat), key=lambda k: abs(ratios[k] - med))]
    return dict(one_worker=one, two_workers=two, ratio=med, ratios=ratios,
                solve_ratio=one["load_points_solve_s"] / two["load_points_solve_s"],
                wall_s=two["wall_s"], cpu_s=sum(a["cpu_s"] + b["cpu_s"] for a, b in pairs),
                load_average=one["load_average"])


def run_hs_1n(repeat=5):
    """bench/dem.py's half-space case at 1 N in its own process."""
    sys.path.insert(0, str(ROOT / "bench"))
    from dem import CHILD
    load = os.getloadavg()[0]
    proc = subprocess.run([sys.executable, "-c", CHILD, "hs", "1.0", str(repeat)], cwd=ROOT,
                          capture_output=True, text=True)
    if proc.returncode:
        print(proc.stderr[-2000:], file=sys.stderr)
        raise SystemExit("bench row hs_1n failed")
    r = json.loads(proc.stdout.strip().splitlines()[-1])
    return dict(wall_s=statistics.median(r["times"]), cpu_s=statistics.median(r["cpu_times"]),
                times=r["times"], contacts=r["contacts"], load_average=load,
                command="python bench/dem.py --only hs (case hs 1.0)")


ROWS = [
    ("map_tethered", "40 x 40 F_trans map, tethered, 2 workers", 120.0),
    ("map_halfspace", "40 x 40 F_trans map, half-space, 2 workers", 600.0),
    ("speedup", "20 x 20 map, tethered: 1 worker / 2 workers", None),
    ("hs_1n", "half-space load point, F_N = 1 N", 0.020),
]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", help="run only the rows whose name starts with this")
    ap.add_argument("--out", type=Path, default=ROOT / "bench" / "design.json")
    ap.add_argument("--speedup-cells", type=int, default=20, metavar="N",
                    help="the speed-up row's map is N x N (default 20)")
    ap.add_argument("--speedup-repeat", type=int, default=3, metavar="K",
                    help="pairs of 1- and 2-worker runs of the speed-up row (default 3)")
    args = ap.parse_args(argv)
    rows, rec = [], recorded(ROOT)
    for name, label, target in ROWS:
        if args.only and not name.startswith(args.only):
            continue
        print(f"[bench] {label} ...", file=sys.stderr, flush=True)
        if name == "map_tethered":
            r = run_design(MAP, "tethered", 2, name)
        elif name == "map_halfspace":
            r = run_design(MAP, "halfspace", 2, name)
        elif name == "speedup":
            r = speedup(_small_map(args.speedup_cells), args.speedup_repeat)
        else:
            r = run_hs_1n()
        if name == "speedup":
            label = f"{args.speedup_cells} x {args.speedup_cells} map, tethered: 1 worker / 2 workers"
        r.update(case=name, label=label, target_s=target, recorded=rec,
                 meets_target=None if target is None else bool(r["wall_s"] <= target))
        rows.append(r)
    print(f"{'case':46s} {'wall':>9s} {'cpu':>9s} {'target':>8s} {'ok':>3s} {'load':>5s}  note")
    for r in rows:
        tgt = f"{r['target_s']:7.3g}s" if r["target_s"] is not None else "       -"
        ok = "-" if r["meets_target"] is None else ("yes" if r["meets_target"] else "NO")
        note = ""
        if r["case"].startswith("map"):
            note = (f"{r['cells']} cells, F_trans {r['f_trans_range'][0]:.3g}-{r['f_trans_range'][1]:.3g} N, "
                    f"{r['cells_without_f_trans']} below 0.1 mN, {r['failed']} failed")
        elif r["case"] == "speedup":
            note = (f"ratio {r['ratio']:.2f} (1 worker {r['one_worker']['wall_s']:.1f} s, 2 workers "
                    f"{r['two_workers']['wall_s']:.1f} s); load points' own solve time ratio {r['solve_ratio']:.2f}")
        elif r["case"] == "hs_1n":
            note = f"{r['contacts']:.1f} contacts, cpu median {r['cpu_s'] * 1e3:.1f} ms"
        print(f"{r['label']:46s} {r['wall_s']:8.3f}s {r['cpu_s']:8.2f}s {tgt} {ok:>3s} "
              f"{r['load_average']:5.2f}  {note}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    if args.only and args.out.exists():          # keep the other rows of an earlier run
        done = {r["case"] for r in rows}
        rows = [r for r in json.loads(args.out.read_text())["rows"] if r["case"] not in done] + rows
        rows.sort(key=lambda r: [n for n, _l, _t in ROWS].index(r["case"]))
    args.out.write_text(json.dumps(dict(kind="bench-design", rows=rows), indent=1) + "\n")
    print(f"written {args.out}")


if __name__ == "__main__":
    main()
