"""Benchmark of the continuum model: Hertz levels (time, peak memory, DOFs, iterations).

    PYTHONPATH=. .venv/bin/python bench/continuum.py [--levels 1.25 2.5 5] [--out bench/continuum.json]

Each level is a graded quarter block of the mesher (tests/fe_cases.py), P2, 1 mN at the Hertz
indentation, block 1000 contact radii; it prints a table and writes JSON. The patterned
1 mN / 10 mN scenes and the symmetry/cropping speed-ups of the issue are not in it yet.
"""
import argparse
import json
import resource
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

from fe_cases import hertz_reference, hertz_scene, solve_flat  # noqa: E402

F = 1e-3


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--levels", type=float, nargs="+", default=[1.25, 2.5, 5.0],
                    help="elements across the contact radius")
    ap.add_argument("--out", type=Path, default=Path("bench/continuum.json"))
    args = ap.parse_args()
    sc = hertz_scene()
    _a, _p0, delta = hertz_reference(sc, F)
    sc = hertz_scene(dict(control="indentation", indentation=delta, sliding="no"))
    rows = []
    print(f"{'n_a':>6} {'DOFs':>8} {'force err':>10} {'Newton':>7} {'linear':>7} {'time s':>7} {'peak MiB':>9}")
    for k, n_a in enumerate(args.levels):
        t0 = time.perf_counter()
        model, state, _ = solve_flat(Path(f"/tmp/bench_fe_{k}"), sc, F, n_a=n_a, width=1000)
        wall = time.perf_counter() - t0
        row = dict(n_a=n_a, dofs=model.dofs(), force_error=state["normal_force"] / F - 1,
                   newton=model.counters["newton"], linear=model.counters["linear"], time=wall,
                   peak_mib=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
        rows.append(row)
        print(f"{n_a:6.3g} {row['dofs']:8d} {row['force_error']:+10.4%} {row['newton']:7d} "
              f"{row['linear']:7d} {wall:7.1f} {row['peak_mib']:9.0f}")
        model.destroy()
    args.out.write_text(json.dumps(dict(kind="bench-continuum", hertz=rows), indent=1) + "\n")


if __name__ == "__main__":
    main()
