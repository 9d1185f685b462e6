"""Speed against error of every model on the paper's pattern: writes bench/speed.json.

    .venv/bin/python bench/speed.py [--loads 1e-3 1e-2 0.1] [--fe-loads 1e-3] [--fe-levels 0]

What a user choosing a model weighs: per load, each model's cost for one load point and its
error against the converged continuum. The scene is scenes/validation/reference-bem.toml
(the paper's pattern, frictionless normal loading, slider over a bump). The reference is
the boundary elements at level 1 (16 cells per largest microcontact radius; they agree with
the FE's level 1 to 0.16 % of the largest bump force at 1 mN, docs/bem.md). The rows:

- tethered and half-space reductions: a load point (8 slider positions; the median of 5
  fresh solvers after a first that compiles), compared at slider position 0;
- boundary elements at 4 and 8 cells per radius (the default 8 is level 0);
- the FE (P2, level 0 by default, ``--fe-levels``) at ``--fe-loads`` (one `superlub fe`
  process per point, rerun once if it had to compile forms; its own record's wall time,
  the process's beside it).

Errors: ``pmax`` = |largest per-bump P_max - the reference's| / the reference's (every
model's P_max is Hertz of its bump force, docs/model.md section 4: what F_trans hangs on),
``forces`` = RMS over the reference's touching bumps of the per-bump force difference over
the reference's largest force (a quarter-model FE over its own bumps), ``contacts`` the
difference in bumps touching. Every row records its date, version and machine; rows of
loads not run keep their values from the file. docs/performance.md is generated from the
file (tools/performance_page.py).
"""
import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

# bench/continuum.py beside this file would shadow the continuum package
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]
from continuum.results import format_load, recorded  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
SCENE = ROOT / "scenes" / "validation" / "reference-bem.toml"
BEM_CELLS = (4, 8)


def reduction_row(scene, model, f_n, repeat=5):
    """A reduction's load point: the median wall time of ``repeat`` fresh solvers after one
    that compiles and warms the caches; its position-0 contacts."""
    from dem_ref.halfspace import HalfSpace
    from dem_ref.quasistatic import QuasiStatic
    cls = HalfSpace if model == "half-space" else QuasiStatic
    cls(scene).solve(f_n)
    times = []
    for _ in range(repeat):
        solver = cls(scene)
        t = time.perf_counter()
        res = solver.solve(f_n)
        times.append(time.perf_counter() - t)
    c = res.contacts
    return dict(model=model, setting="8 slider positions", wall_s=float(np.median(times)),
                bumps=dict(ids=np.asarray(c["ids"]), force=np.asarray(c["force"]), pmax=np.asarray(c["pmax"])))


def bem_row(scene, f_n, cells, level=0):
    """The boundary elements at ``cells`` cells per radius and ``level``."""
    from continuum.bem.point import solve_point
    sc = scene.replace({"bem.cells_per_radius": float(cells)})
    rec, arr = solve_point(sc, f_n, level, progress=False)
    per = cells * 2 ** level
    return dict(model="boundary elements", setting=f"{per:g} cells per radius", wall_s=rec["wall_time"],
                size=rec["cells"], bumps=dict(ids=np.asarray(arr["ids"]), force=np.asarray(arr["force"]),
                                              pmax=np.asarray(arr["pmax"])))


def fe_row(f_n, level):
    """The FE (P2) at ``level``, frictionless normal, in a `superlub fe` process of its own;
    run again when the first run compiled forms (dolfinx's JIT cache was cold), so the
    time is the solve's, not the compiler's."""
    for _ in range(2):
        with tempfile.TemporaryDirectory(prefix="bench_speed_fe_") as tmp:
            scene = Path(tmp) / "fe.toml"
            scene.write_text(SCENE.read_text().split("[load]")[0]
                             + f'[load]\nnormal_load = [{f_n!r}]\n[continuum]\nmethod = "fe"\nsliding = "no"\n')
            t = time.perf_counter()
            proc = subprocess.run([sys.executable, "-m", "continuum.cli.main", "fe", str(scene), "--level",
                                   str(level), "--no-fields", "--out", tmp], cwd=ROOT, check=True,
                                  capture_output=True, text=True)
            process = time.perf_counter() - t
            res = json.loads((Path(tmp) / "results.json").read_text())
            p = res["points"][0]
            arr = dict(np.load(Path(tmp) / p["arrays"]))
        if "compiling forms" not in proc.stderr:
            break
    return dict(model="FE", setting=f"P2 level {level}", wall_s=p["wall_time"], process_s=process,
                size=p["dofs"], bumps=dict(ids=arr["ids"], force=arr["force"], pmax=arr["pmax"]),
                symmetric_cut=True, n_contacts=int(round(p["n_contacts"])))     # the full model's


def errors(row, ref):
    """The row's errors against the reference's bumps (module doc)."""
    b, r = row["bumps"], ref["bumps"]
    touching = r["force"] > 0
    ids = r["ids"][touching]
    if row.get("symmetric_cut"):                            # a quarter model lists its own bumps only
        ids = np.intersect1d(ids, b["ids"])
    force = dict(zip(b["ids"].tolist(), b["force"].tolist()))
    ref_force = dict(zip(r["ids"].tolist(), r["force"].tolist()))
    diff = np.array([force.get(i, 0.0) - ref_force[i] for i in ids.tolist()])
    top = float(np.max(r["force"]))
    return dict(pmax=abs(float(np.max(b["pmax"])) / float(np.max(r["pmax"])) - 1.0),
                forces=float(np.sqrt(np.mean(diff ** 2))) / top,
                contacts=int(np.sum(b["force"] > 0)) - int(np.sum(touching)) if not row.get("symmetric_cut") else None)


def main(argv=None):
    from continuum.scene import load
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--loads", type=float, nargs="+", default=[1e-3, 1e-2, 0.1], help="loads [N]")
    ap.add_argument("--fe-loads", type=float, nargs="*", default=[1e-3], help="loads [N] of the FE rows")
    ap.add_argument("--fe-levels", type=int, nargs="*", default=[0])
    ap.add_argument("--out", type=Path, default=ROOT / "bench" / "speed.json")
    args = ap.parse_args(argv)
    scene = load(SCENE)
    rec, rows = recorded(ROOT), []
    for f_n in args.loads:
        print(f"[bench] {format_load(f_n)}: reference (boundary elements, level 1) ...", file=sys.stderr, flush=True)
        ref = bem_row(scene, f_n, 8, level=1)
        models = [reduction_row(scene, "tethered", f_n), reduction_row(scene, "half-space", f_n)]
        models += [bem_row(scene, f_n, c) for c in BEM_CELLS]
        models += [fe_row(f_n, lv) for lv in args.fe_levels if any(abs(f_n / g - 1) < 1e-9 for g in args.fe_loads)]
        for row in models + [ref]:
            err = None if row is ref else errors(row, ref)
            touching = row.get("n_contacts", int(np.sum(row["bumps"]["force"] > 0)))
            rows.append(dict({k: v for k, v in row.items() if k not in ("bumps", "symmetric_cut")},
                             normal_load=f_n, reference=row is ref, errors=err, n_contacts=touching,
                             pmax_max=float(np.max(row["bumps"]["pmax"])), recorded=rec))
            e = "reference" if err is None else f"P_max {err['pmax']:.2e}, forces {err['forces']:.2e}"
            print(f"{format_load(f_n):>7} {row['model']:18s} {row['setting']:22s} {row['wall_s']:10.4f} s  {e}",
                  flush=True)
    if args.out.exists():                       # keep the rows of the loads not run now
        ran = set(args.loads)
        rows = [r for r in json.loads(args.out.read_text())["rows"] if r["normal_load"] not in ran] + rows
        rows.sort(key=lambda r: r["normal_load"])
    args.out.write_text(json.dumps(dict(kind="bench-speed", scene=str(SCENE.relative_to(ROOT)),
                                        reference="boundary elements, 16 cells per radius", rows=rows),
                                   indent=1) + "\n")
    print(f"written {args.out}")


if __name__ == "__main__":
    main()
