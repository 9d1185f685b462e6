"""Benchmarks of the tethered-particle reduction: prints a table, writes bench/dem.json.

    .venv/bin/python bench/dem.py [--full] [--repeat N] [--only CASE]

Cases (issue targets in brackets): the quasi-static load point at 1 N, paper defaults
[<= 10 ms]; every scene of scenes/paper/ [<= 60 s together]; the half-space reduction's
load point (8 slider positions) from 1 mN (~30 contacts) to 8 N (~3000 contacts)
[<= 20 ms at 1 N (issue 14), <= 2 s at ~3000 contacts] and every paper scene with it [<= 5 min]; the dynamic protocol at
10 mN in the documented faster setting [<= 1 min]; with --full, the paper's time step
over the full 120 us [<= 10 min]. Each case runs in its own process, so its peak memory
(ru_maxrss) is its own [<= 2 GiB]. Timings on a shared machine are noisy: medians; the
half-space points also report the median process CPU time (immune to other jobs on the
cores), and a point meets its target when either median does. Every row records its date,
version and machine (continuum.results.recorded); ``--only`` keeps the other rows of the
file. docs/performance.md is generated from the file (tools/performance_page.py).
"""
import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

# bench/continuum.py beside this file would shadow the continuum package
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]
from continuum.results import recorded  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent

CHILD = r"""
import json, resource, sys, time
case, arg, repeat = sys.argv[1], sys.argv[2], int(sys.argv[3])
case, _, rule = case.partition(":")          # "hs:per_bump": the case under that friction rule
from continuum.scene import from_dict as _from_dict, load
def from_dict(d):
    if rule:
        d = dict(d, coating=dict(d.get("coating", {}), friction_rule=rule))
    return _from_dict(d)
out = {}
if case == "qs":
    from dem_ref.quasistatic import QuasiStatic
    qs = QuasiStatic(from_dict({}))
    qs.solve(float(arg))                      # compile / warm caches
    times = []
    for _ in range(repeat):
        qs = QuasiStatic(from_dict({}))
        t = time.perf_counter(); r = qs.solve(float(arg)); times.append(time.perf_counter() - t)
    out = dict(times=times, particles=None, contacts=r.n_contacts, steps=r.iterations, cof=r.cof)
elif case == "hs":
    from dem_ref.halfspace import HalfSpace
    sc = from_dict({"tethers": {"model": "halfspace"}})
    HalfSpace(sc).solve(float(arg))
    times, cpu = [], []
    for _ in range(repeat):
        hs = HalfSpace(sc)
        t, c = time.perf_counter(), time.process_time(); r = hs.solve(float(arg))
        times.append(time.perf_counter() - t); cpu.append(time.process_time() - c)
    out = dict(times=times, cpu_times=cpu, particles=None, contacts=r.n_contacts, steps=r.iterations, cof=r.cof)
elif case.startswith("scenes"):
    import glob, tempfile
    from continuum.studies.dem import run_dem
    model = "halfspace" if case == "scenes_hs" else None
    times, n = [], 0
    for _ in range(repeat):
        with tempfile.TemporaryDirectory() as d:
            t = time.perf_counter()
            for f in sorted(glob.glob(arg + "/*.toml")):
                n = len(run_dem(load(f), d + "/" + f.split("/")[-1], progress=False,
                                model=model)["points"])
            times.append(time.perf_counter() - t)
    out = dict(times=times, particles=None, contacts=None, steps=None)
else:
    from dem_ref.dynamic import Dynamic
    dem = {} if case == "dyn_paper" else {"timestep_rule": "stability", "stability_fraction": 0.1,
                                           "start": "equilibrium", "equilibration_time": "2 us"}
    if case == "dyn_short":                  # above F_trans at 2 GPa: the friction rules differ
        dem["sliding_time"] = "12 us"
    sc = from_dict({"coating": {"p_crit": "2 GPa" if case == "dyn_short" else "4 GPa"}, "dem": dem})
    Dynamic(sc.replace({"dem.sliding_time": 1e-7, "dem.equilibration_time": 1e-7})).solve(float(arg))
    t = time.perf_counter(); r = Dynamic(sc).solve(float(arg)); el = time.perf_counter() - t
    out = dict(times=[el], particles=r.extra["particles"], contacts=r.n_contacts,
               steps=r.extra["steps"], timestep=r.extra["timestep"], cof=r.cof)
out["peak_mib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps(out))
"""

CASES = [
    ("qs", "1.0", "quasi-static point, F_N = 1 N", 0.010),
    ("scenes", str(ROOT / "scenes" / "paper"), "all scenes/paper/ (quasi-static)", 60.0),
    ("hs", "0.001", "half-space point, F_N = 1 mN", None),
    ("hs", "0.1", "half-space point, F_N = 0.1 N", None),
    ("hs", "1.0", "half-space point, F_N = 1 N", 0.020),
    ("hs", "3.0", "half-space point, F_N = 3 N", None),
    ("hs", "8.0", "half-space point, F_N = 8 N", 2.0),
    ("scenes_hs", str(ROOT / "scenes" / "paper"), "all scenes/paper/ (half-space)", 300.0),
    ("dyn_fast", "0.01", "dynamic 10 mN, faster setting", 60.0),
    ("dyn_paper", "0.01", "dynamic 10 mN, paper dt 1e-11 s, 120 us", 600.0),
]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true", help="include the paper-time-step dynamic run")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--only", help="run only the cases whose name starts with this (e.g. hs)")
    args = ap.parse_args(argv)
    rows, rec = [], recorded(ROOT)
    for case, arg, label, target in CASES:
        if case == "dyn_paper" and not args.full:
            continue
        if args.only and not case.startswith(args.only):
            continue
        rep = args.repeat if case in ("qs", "hs") else (1 if case.startswith("dyn") or case == "scenes_hs" else 3)
        proc = subprocess.run([sys.executable, "-c", CHILD, case, arg, str(rep)],
                              capture_output=True, text=True, cwd=ROOT)
        if proc.returncode:
            print(proc.stderr, file=sys.stderr)
            raise SystemExit(f"bench case {case} failed")
        r = json.loads(proc.stdout.strip().splitlines()[-1])
        med = statistics.median(r["times"])
        cpu = statistics.median(r["cpu_times"]) if "cpu_times" in r else None
        rows.append(dict(case=case, label=label, median_s=med, cpu_median_s=cpu, target_s=target,
                         meets_target=target is None or med <= target or (cpu is not None and cpu <= target),
                         **{k: v for k, v in r.items() if k not in ("times", "cpu_times")},
                         times=r["times"], recorded=rec))
    print(f"{'case':44s} {'median':>10s} {'cpu':>9s} {'target':>8s} {'ok':>3s} {'particles':>9s} "
          f"{'contacts':>8s} {'steps':>9s} {'peak MiB':>8s}")
    def fmt(v, f):
        return f.format(v) if v is not None else "-"

    for r in rows:
        tgt = f"{r['target_s']:7.3g}s" if r["target_s"] is not None else "       -"
        cpu = f"{r['cpu_median_s']:8.4f}s" if r["cpu_median_s"] is not None else "        -"
        print(f"{r['label']:44s} {r['median_s']:9.4f}s {cpu} {tgt} {'yes' if r['meets_target'] else 'NO':>3s} "
              f"{fmt(r['particles'], '{:d}'):>9s} {fmt(r['contacts'], '{:.1f}'):>8s} "
              f"{fmt(r['steps'], '{:d}'):>9s} {r['peak_mib']:8.0f}")
    out = ROOT / "bench" / "dem.json"
    if args.only and out.exists():               # keep the other rows of an earlier run
        done = {(r["case"], r["label"]) for r in rows}
        order = [label for _c, _a, label, _t in CASES]
        rows = [r for r in json.loads(out.read_text())["rows"] if (r["case"], r["label"]) not in done] + rows
        rows.sort(key=lambda r: order.index(r["label"]))
    out.write_text(json.dumps(dict(kind="bench-dem", rows=rows), indent=1) + "\n")
    print(f"written {out}")


if __name__ == "__main__":
    main()
