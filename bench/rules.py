"""The pointwise friction rule's cost against the per-bump rule on the same points.

    .venv/bin/python bench/rules.py [--rounds N] [--only qs|hs|dyn]

Each case is bench/dem.py's child process under [coating] friction_rule = "pointwise" and
"per_bump", alternating within seconds (so a ratio survives the machine's speed drifting):
the tethered quasi-static point at 1 N and the half-space point at 1 N (the paper's
defaults, P_crit 2 GPa: far above F_trans, ~60 % of the contacts above P_crit), and the
dynamic protocol at 0.1 N (P_crit 2 GPa, the faster setting, 12 us of sliding). Target:
pointwise at most 10 % dearer (issue 24). Prints a table; writes bench/rules.json, every
row with its date, version and machine (continuum.results.recorded); ``--only`` keeps the
other rows of the file.
"""
import argparse
import json
import statistics
import subprocess
import sys

from dem import CHILD, ROOT

CASES = [("qs", "1.0", "tethered quasi-static, 1 N", 7), ("hs", "1.0", "half-space, 1 N", 7),
         ("dyn_short", "0.1", "dynamic 0.1 N, 12 us sliding", 1)]
RULES = ("pointwise", "per_bump")
TARGET = 1.10


def child(case, arg, rule, repeat):
    proc = subprocess.run([sys.executable, "-c", CHILD, f"{case}:{rule}", arg, str(repeat)],
                          capture_output=True, text=True, cwd=ROOT)
    if proc.returncode:
        raise SystemExit(f"bench case {case}:{rule} failed:\n{proc.stderr}")
    r = json.loads(proc.stdout.strip().splitlines()[-1])
    return statistics.median(r.get("cpu_times", r["times"])), r


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--only", help="run only the cases whose name starts with this")
    args = ap.parse_args(argv)
    from continuum.results import recorded
    rows, rec = [], recorded(ROOT)
    for case, arg, label, repeat in CASES:
        if args.only and not case.startswith(args.only):
            continue
        times = {r: [] for r in RULES}
        last = {}
        for _ in range(args.rounds):
            for rule in RULES:
                t, last[rule] = child(case, arg, rule, repeat)
                times[rule].append(t)
        med = {r: statistics.median(v) for r, v in times.items()}
        ratio = med["pointwise"] / med["per_bump"]
        rows.append(dict(case=case, load=float(arg), label=label, median_s=med, times_s=times, ratio=ratio,
                         target_ratio=TARGET, meets_target=ratio <= TARGET,
                         cof={r: last[r].get("cof") for r in RULES}, steps={r: last[r].get("steps") for r in RULES},
                         recorded=rec))
    print(f"{'case':32s} {'pointwise':>11s} {'per bump':>11s} {'ratio':>6s} {'ok':>3s} {'COF pw / pb':>17s}")
    for r in rows:
        m = r["median_s"]
        print(f"{r['label']:32s} {m['pointwise']:10.4f}s {m['per_bump']:10.4f}s {r['ratio']:6.3f} "
              f"{'yes' if r['meets_target'] else 'NO':>3s} {r['cof']['pointwise']:8.4f} / {r['cof']['per_bump']:.4f}")
    out = ROOT / "bench" / "rules.json"
    if args.only and out.exists():               # keep the other rows of an earlier run
        done = {r["case"] for r in rows}
        order = [case for case, *_ in CASES]
        rows = [r for r in json.loads(out.read_text())["rows"] if r["case"] not in done] + rows
        rows.sort(key=lambda r: order.index(r["case"]))
    out.write_text(json.dumps(dict(kind="bench-rules", rows=rows), indent=1) + "\n")
    print(f"written {out}")


if __name__ == "__main__":
    main()
