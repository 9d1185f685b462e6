"""Benchmark of the continuum's F_trans search (`superlub transition`, issue 11's targets).

    PYTHONPATH=. .venv/bin/python bench/transition.py [--cases bem-2gpa,fe-2gpa] [--out bench/transition.json]

Each case runs `superlub transition` on a validation scene into a fresh directory (so no
cached point is reused) in a child process, and reports per slider position the solves,
their DOFs (FE) or grid cells (BEM), the position's wall time, F_trans, and the whole
run's wall time and peak memory (the largest resident set of the children run so far: with
several cases, run each alone for its own). Target on this 2-core
machine: the bracket at P_crit = 2 GPa in at most 30 minutes per position. Cases:

- ``bem-2gpa``: scenes/validation/transition-2gpa-bem.toml at level 0 (8 cells per radius),
  a few minutes;
- ``bem-2gpa-l1``: the same at level 1 (16 cells per radius, the validation's setting);
- ``fe-2gpa``: scenes/validation/transition-2gpa.toml (FE, P2 level 0), about an hour.

It prints a table and writes JSON, each row with its date, version and machine.
"""
import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# bench/continuum.py beside this file would shadow the continuum package
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]
from continuum.results import recorded  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
CASES = {
    "bem-2gpa": ("scenes/validation/transition-2gpa-bem.toml", 0),
    "bem-2gpa-l1": ("scenes/validation/transition-2gpa-bem.toml", 1),
    "fe-2gpa": ("scenes/validation/transition-2gpa.toml", None),
}


def run_case(name):
    """One case in a fresh directory: its rows (one per slider position) and totals."""
    scene, level = CASES[name]
    with tempfile.TemporaryDirectory(prefix=f"bench_transition_{name}_") as tmp:
        cmd = [sys.executable, "-m", "continuum.cli.main", "transition", str(ROOT / scene),
               "--out", tmp, "--quiet"] + ([] if level is None else ["--level", str(level)])
        t0 = time.perf_counter()
        subprocess.run(cmd, cwd=ROOT, check=True)
        wall = time.perf_counter() - t0
        res = json.loads((Path(tmp) / "results.json").read_text())
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
    rows = []
    for r in res["positions"]:
        pts = r["points"]
        rows.append(dict(case=name, slider_x=r["slider_x"], solves=len(pts),
                         size=max(p.get("dofs") or 0 for p in pts),
                         position_time=sum(p["wall_time"] for p in pts),
                         f_trans=r.get("f_trans"), f_trans_error=r.get("f_trans_error")))
    return rows, dict(case=name, wall_time=wall, peak_mib=peak, governing=res.get("governing"))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", default="bem-2gpa", help=f"comma-separated, of {', '.join(CASES)}")
    ap.add_argument("--out", type=Path, default=ROOT / "bench" / "transition.json")
    args = ap.parse_args()
    names = [c.strip() for c in args.cases.split(",") if c.strip()]
    bad = [c for c in names if c not in CASES]
    if bad:
        sys.exit(f"--cases: unknown {bad}; choose from {', '.join(CASES)}")
    rows, totals, rec = [], [], recorded(ROOT)
    print(f"{'case':>12} {'x_s um':>7} {'solves':>6} {'DOFs/cells':>11} {'time s':>8} {'F_trans mN':>11} {'+-':>6}")
    for name in names:
        r, t = run_case(name)
        rows += [dict(row, recorded=rec) for row in r]
        totals.append(dict(t, recorded=rec))
        for row in r:
            ft = row["f_trans"]
            print(f"{name:>12} {row['slider_x'] * 1e6:7.2f} {row['solves']:6d} {row['size']:11d} "
                  f"{row['position_time']:8.1f} {ft * 1e3 if ft else float('nan'):11.3f} "
                  f"{(row['f_trans_error'] or float('nan')):6.1%}")
        print(f"{name:>12} total {t['wall_time']:.1f} s, peak {t['peak_mib']:.0f} MiB")
    args.out.write_text(json.dumps(dict(kind="bench-transition", rows=rows, totals=totals), indent=1) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
