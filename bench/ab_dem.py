"""Interleaved A/B timing of one bench/dem.py case between two source trees.

    python bench/ab_dem.py OLD_TREE [NEW_TREE] --case hs --arg 1.0 --rounds 3

Runs bench/dem.py's child process for the case alternately in OLD_TREE and NEW_TREE (each a
checkout of this repository, e.g. `git worktree add ../old <commit>`; NEW_TREE defaults to
this one), ROUNDS times each, and prints each run's CPU median and the medians' ratio. On a
shared machine whose speed drifts between minutes, a ratio measured this way (old and new
alternating within seconds) means more than two times taken apart. Writes nothing.
"""
import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

from dem import CHILD, ROOT


def run(tree, case, arg, repeat):
    """CPU (or wall) median [s] and Newton steps of one child run in ``tree``."""
    proc = subprocess.run([sys.executable, "-c", CHILD, case, arg, str(repeat)], cwd=tree,
                          capture_output=True, text=True)
    if proc.returncode:
        raise SystemExit(f"bench case {case} failed in {tree}:\n{proc.stderr}")
    r = json.loads(proc.stdout.strip().splitlines()[-1])
    return statistics.median(r.get("cpu_times", r["times"])), r.get("steps")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old", type=Path)
    ap.add_argument("new", type=Path, nargs="?", default=ROOT)
    ap.add_argument("--case", default="hs", help="a bench/dem.py case: hs or qs (default hs)")
    ap.add_argument("--arg", default="1.0", help="its argument, the load [N] (default 1.0)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--repeat", type=int, default=7, help="repeats per child run (its median)")
    args = ap.parse_args(argv)
    res = {"old": [], "new": []}
    for _ in range(args.rounds):
        for name, tree in (("old", args.old), ("new", args.new)):
            t, steps = run(tree, args.case, args.arg, args.repeat)
            res[name].append(t)
            print(f"{name} {tree}: {1e3 * t:.2f} ms, steps {steps}", flush=True)
    a, b = statistics.median(res["old"]), statistics.median(res["new"])
    print(f"{args.case} {args.arg}: median old {1e3 * a:.2f} ms, new {1e3 * b:.2f} ms, ratio {a / b:.2f}")


if __name__ == "__main__":
    main()
