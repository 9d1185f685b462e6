"""Benchmark of the continuum model: Hertz levels (time, peak memory, DOFs, iterations).

    PYTHONPATH=. .venv/bin/python bench/continuum.py [--levels 1.25 2.5 5] [--rules] [--patterned]
                                                     [--out bench/continuum.json]

Each level is a graded quarter block of the mesher (tests/fe_cases.py), P2, 1 mN at the Hertz
indentation, block 1000 contact radii. ``--rules`` adds the speed-up of two "model only
what the scene needs" rules on the paper's patterned scene at 1 mN, normal loading, P1 on
the coarse test mesh (tests/fe/test_fe_patterned.py): the quarter model against the full one
([mesh] symmetry = "none"), and the cropped zone (safety_factor 1.5) against bumps meshed
twice as far (safety_factor 3). ``--patterned`` adds the issue's patterned rows:
scenes/validation/patterned.toml (P2, level 0) at 1 mN normal, 1 mN normal then sliding,
and 10 mN normal. ``--bem`` adds the boundary-element rows (continuum/bem, docs/bem.md):
Hertz (flat, 1 mN) and the validation scene with [continuum] method = "bem" at 1 mN to 1 N,
each in its own process (its own peak memory): cells, wall time, peak memory, CG
iterations. ``--friction`` adds issue 11's item-3 sliding points [<= 30 min each]:
scenes/validation/friction-1p1gpa.toml (P_crit 1.1 GPa, 1 and 2 mN, both rules),
friction-2gpa-per-bump.toml and friction-2gpa-pointwise.toml (2 GPa, 17 mN), each scene a
`superlub fe` process of its own, all selected scenes at once (one core each on this 2-core machine; ``--only`` picks
scenes by a part of their name, ``--ranks N`` runs each under mpirun -n N): per point its
DOFs, Newton and linear iterations, wall time and COF from the scene's results.json, and
the peak memory of the scene's process (its ranks' largest under mpirun). ``--solver``
adds the FE solver's levers (docs/continuum.md, "Solver"): the 1 mN normal point of
scenes/validation/patterned.toml (quarter model) on the former path and with each lever
added in turn up to the defaults, and the former path against the defaults on the 1 mN
normal and per-bump sliding points of friction-1p1gpa-1mn-pointwise.toml (half model),
each run in a process of its own, a case's configurations interleaved over ``--repeats``
rounds: DOFs, Newton and GMRES iterations, multigrid builds, wall and CPU time, peak
memory, and per configuration the median times and their ratio to the former path's. It prints a
table and writes JSON, each new row with its date, version and machine; sections not
rerun keep their last values.
"""
import argparse
import json
import os
import resource
import sys
import time
from pathlib import Path

# this file's own directory first on sys.path would shadow the continuum package
_HERE = Path(__file__).resolve().parent
# the code under test: this tree, or (--solver's "old code" runs) the tree SUPERLUB_BENCH_CODE
_CODE = Path(os.environ.get("SUPERLUB_BENCH_CODE", _HERE.parent)).resolve()
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]
sys.path[:0] = [str(_CODE / "tests"), str(_CODE)]

from fe_cases import hertz_reference, hertz_scene, solve_flat  # noqa: E402

F = 1e-3


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--levels", type=float, nargs="+", default=[1.25, 2.5, 5.0],
                    help="elements across the contact radius")
    ap.add_argument("--out", type=Path, default=Path("bench/continuum.json"))
    ap.add_argument("--rules", action="store_true", help="symmetry and cropping speed-ups")
    ap.add_argument("--patterned", action="store_true", help="the patterned P2 level-0 rows")
    ap.add_argument("--only", default="",
                    help="patterned, BEM cases or friction scenes whose name contains this (sliding, 2gpa)")
    ap.add_argument("--no-hertz", action="store_true", help="skip the Hertz levels")
    ap.add_argument("--bem", action="store_true", help="the boundary-element rows")
    ap.add_argument("--friction", action="store_true", help="issue 11's sliding points (long: ~30 min)")
    ap.add_argument("--ranks", type=int, default=1, help="MPI ranks per --friction scene (default 1)")
    ap.add_argument("--solver", action="store_true",
                    help="the FE solver's levers on the 1 mN points, interleaved (long: ~1 h)")
    ap.add_argument("--repeats", type=int, default=2, help="interleaved rounds of --solver")
    ap.add_argument("--old-code", type=Path, default=None,
                    help="--solver: a tree of the former code, run as the configuration 'old code' of each case")
    ap.add_argument("--one-case", default=None, help=argparse.SUPPRESS)
    ap.add_argument("--bem-cells", type=float, default=None,
                    help="[bem] cells_per_radius of the patterned BEM rows (default: the scene's)")
    args = ap.parse_args()
    if args.one_case:               # a child of solver_rows: one point, its row as JSON on stdout
        print("ROW " + json.dumps(solver_case(*json.loads(args.one_case))))
        return
    # sections not rerun keep their last values
    out = json.loads(args.out.read_text()) if args.out.exists() else {}
    previous = json.loads(json.dumps(out))
    out["kind"] = "bench-continuum"
    if not args.no_hertz:
        out["hertz"] = hertz_levels(args.levels)
    if args.rules:
        out["rules"] = rules()
    if args.patterned:
        old = {r["case"]: r for r in out.get("patterned", [])}
        old.update({r["case"]: r for r in patterned(args.only)})
        out["patterned"] = list(old.values())
    if args.bem:
        old = {r["case"]: r for r in out.get("bem", [])}
        old.update({r["case"]: r for r in bem_rows(args.only, args.bem_cells)})
        out["bem"] = list(old.values())
    if args.friction:
        old = {(r["scene"], r["case"], r["ranks"]): r for r in out.get("friction", [])}
        old.update({(r["scene"], r["case"], r["ranks"]): r for r in friction_rows(args.only, args.ranks)})
        out["friction"] = list(old.values())
    if args.solver:
        runs = solver_rows(args.only, args.repeats, args.old_code)
        old = {(r["case"], r["config"], r["round"]): r for r in out.get("solver", [])}
        old.update({(r["case"], r["config"], r["round"]): r for r in runs})
        out["solver"] = list(old.values())
        out["solver_summary"] = solver_summary(out["solver"])
    stamp_new_rows(out, previous)
    args.out.write_text(json.dumps(out, indent=1) + "\n")


def stamp_new_rows(out, previous):
    """Each row this run wrote records its date, version and machine (rows kept from an
    earlier run keep theirs, or none)."""
    from continuum.results import recorded
    rec = recorded(_HERE.parent)
    old = {json.dumps(r, sort_keys=True) for rows in previous.values() if isinstance(rows, list) for r in rows}
    for rows in out.values():
        if isinstance(rows, list):
            for r in rows:
                if json.dumps(r, sort_keys=True) not in old:
                    r.setdefault("recorded", rec)


def peak_mib():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def hertz_levels(levels):
    """Hertz levels (elements across a): DOFs, force error, iterations, time, peak memory."""
    sc = hertz_scene()
    _a, _p0, delta = hertz_reference(sc, F)
    sc = hertz_scene(dict(control="indentation", indentation=delta, sliding="no"))
    rows = []
    print(f"{'n_a':>6} {'DOFs':>8} {'force err':>10} {'Newton':>7} {'linear':>7} {'time s':>7} {'peak MiB':>9}")
    for k, n_a in enumerate(levels):
        t0 = time.perf_counter()
        model, state, _ = solve_flat(Path(f"/tmp/bench_fe_{k}"), sc, F, n_a=n_a, width=1000)
        wall = time.perf_counter() - t0
        row = dict(n_a=n_a, dofs=model.dofs(), force_error=state["normal_force"] / F - 1,
                   newton=model.counters["newton"], linear=model.counters["linear"], time=wall,
                   peak_mib=peak_mib())
        rows.append(row)
        print(f"{n_a:6.3g} {row['dofs']:8d} {row['force_error']:+10.4%} {row['newton']:7d} "
              f"{row['linear']:7d} {wall:7.1f} {row['peak_mib']:9.0f}")
        model.destroy()
    return rows


def patterned(only=""):
    """The validation scene's level-0 P2 points: normal at 1 mN, 1 mN with sliding, 10 mN."""
    from continuum.scene import load
    from continuum.studies.fe import resolve_slide
    base = load(Path(__file__).resolve().parent.parent / "scenes" / "validation" / "patterned.toml")
    cases = [("1 mN normal", 1e-3, "no"), ("1 mN + sliding", 1e-3, "yes"), ("10 mN normal", 1e-2, "no")]
    rows = []
    print(f"{'case':>16} {'bumps':>6} {'DOFs':>8} {'contacts':>8} {'Newton':>7} {'linear':>7} "
          f"{'mesh s':>7} {'solve s':>8} {'peak MiB':>9}")
    for k, (name, f, sliding) in enumerate(cases):
        if only not in name:
            continue
        sc = resolve_slide(base.replace({"load.normal_load": (f,), "continuum.sliding": sliding}))
        model, state, summary, t_mesh, t_solve = timed_point(sc, f"/tmp/bench_fe_pattern_{k}", f)
        b = state["bumps"]
        row = dict(case=name, bumps=summary["bumps_meshed"], dofs=model.dofs(),
                   contacts=float((b["images"] * (b["force"] > 0)).sum()),
                   normal_force=state["normal_force"], newton=model.counters["newton"],
                   linear=model.counters["linear"], mesh_time=t_mesh, solve_time=t_solve,
                   peak_mib=peak_mib(), symmetry=summary["symmetry"],
                   cof=(state["friction_force"] - state["friction_force_normal_part"]) / state["normal_force"],
                   slip_fraction=state["slip_fraction"])
        rows.append(row)
        print(f"{name:>16} {row['bumps']:6d} {row['dofs']:8d} {row['contacts']:8.0f} {row['newton']:7d} "
              f"{row['linear']:7d} {row['mesh_time']:7.1f} {row['solve_time']:8.1f} {row['peak_mib']:9.0f}")
        model.destroy()
    return rows


BEM_CASES = (("Hertz 1 mN", 1e-3, True), ("1 mN", 1e-3, False), ("10 mN", 1e-2, False),
             ("0.1 N", 0.1, False), ("0.3 N", 0.3, False), ("1 N", 1.0, False))


def bem_rows(only="", cells=None):
    """The BEM cases, each solved in a fresh process; returns the rows."""
    import multiprocessing
    rows = []
    print(f"{'case':>10} {'cells':>10} {'padded':>11} {'contacts':>8} {'CG':>4} {'time s':>7} "
          f"{'peak MiB':>9}")
    ctx = multiprocessing.get_context("spawn")
    for name, f, flat in BEM_CASES:
        if only not in name:
            continue
        with ctx.Pool(1) as pool:
            row = pool.apply(bem_case, (name, f, flat, cells))
        rows.append(row)
        print(f"{name:>10} {row['cells']:10d} {'x'.join(map(str, row['padded_grid'])):>11} "
              f"{row['n_contacts']:8.0f} {row['iterations']:4d} {row['wall_time']:7.1f} "
              f"{row['peak_mib']:9.0f}")
    return rows


def bem_case(name, f, flat, cells):
    """One BEM point (run in a child process): its record's cost and result keys."""
    from continuum.bem.point import solve_point
    from continuum.scene import from_dict, load
    if flat:
        sc = from_dict({"pattern": {"lattice": "flat"}, "load": {"normal_load": [f]},
                        "continuum": {"method": "bem", "sliding": "no"},
                        "bem": {"cells_per_radius": 16.0}}, name="hertz-bem")
    else:
        sc = load(Path(__file__).resolve().parent.parent / "scenes" / "validation" / "patterned.toml")
        sc = sc.replace({"continuum.method": "bem", "load.normal_load": (f,)})
        if cells:
            sc = sc.replace({"bem.cells_per_radius": float(cells)})
    rec, _ = solve_point(sc, f, 0, progress=False)
    keys = ("normal_load", "n_contacts", "pmax_max", "pmax_cell_max", "approach", "cells",
            "grid", "padded_grid", "cells_in_contact", "cells_per_radius", "cell_size",
            "iterations", "products", "wall_time", "cap_compliance", "hertz_reference")
    return dict(case=name, peak_mib=peak_mib(), **{k: rec[k] for k in keys})


FRICTION_SCENES = ("friction-1p1gpa", "friction-2gpa-per-bump", "friction-2gpa-pointwise")
FRICTION_TARGET_S = 1800.0


def friction_rows(only="", ranks=1):
    """Issue 11's sliding points: every selected scene in its own `superlub fe` process, all
    at once; returns a row per point (module doc)."""
    import shutil
    import subprocess

    from continuum.scene import load
    root = Path(__file__).resolve().parent.parent
    exe = Path(sys.executable).with_name("superlub")
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    procs = {}
    for name in FRICTION_SCENES:
        if only not in name:
            continue
        out = Path(f"/tmp/bench_fe_friction_{name}_np{ranks}")
        shutil.rmtree(out, ignore_errors=True)
        cmd = [str(exe), "fe", str(root / "scenes" / "validation" / f"{name}.toml"), "--no-fields",
               "--quiet", "--out", str(out)]
        if ranks > 1:
            cmd = ["mpirun", "-n", str(ranks)] + cmd
        procs[subprocess.Popen(cmd, env=env, cwd=root).pid] = (name, out, time.perf_counter())
    rows = []
    print(f"{'scene':>16} {'case':>22} {'ranks':>5} {'DOFs':>8} {'Newton':>7} {'linear':>7} "
          f"{'wall min':>8} {'COF':>9} {'peak MiB':>9}")
    while procs:
        pid, status, usage = os.wait4(-1, 0)
        name, out, t0 = procs.pop(pid)
        if not (out / "results.json").exists():
            print(f"{name}: no results.json (exit status {status})", file=sys.stderr)
            continue
        res = json.loads((out / "results.json").read_text())
        scene = load(root / "scenes" / "validation" / f"{name}.toml")
        for p in res["points"]:
            rule = p["params"].get("coating.friction_rule", scene.coating.friction_rule)
            case = f"{rule} {1e3 * p['normal_load']:.3g} mN"
            row = dict(scene=name, case=case, ranks=ranks, error=p.get("error"),
                       peak_mib=usage.ru_maxrss / 1024, process_wall_s=time.perf_counter() - t0,
                       target_s=FRICTION_TARGET_S,
                       **{k: p.get(k) for k in ("normal_load", "dofs", "newton_iterations", "linear_iterations",
                                                "wall_time", "cof", "slip_fraction", "n_contacts")})
            row["meets_target"] = row["wall_time"] is not None and row["wall_time"] <= FRICTION_TARGET_S
            rows.append(row)
            print(f"{name:>16} {case:>22} {ranks:5d} {row['dofs'] or 0:8d} {row['newton_iterations'] or 0:7d} "
                  f"{row['linear_iterations'] or 0:7d} {(row['wall_time'] or 0) / 60:8.1f} "
                  f"{row['cof'] or float('nan'):9.6f} {row['peak_mib']:9.0f}")
    return rows


# the former solver path, and the levers added one after the other up to the defaults
# (docs/continuum.md, "Solver"): [continuum] overrides of each configuration
FORMER = dict(jacobian="full", pc_reuse="solve", normal_start="zero", normal_line_search="bt", ksp_rtol=1e-5)
LEVERS = (("former", {}), ("+ block", dict(jacobian="block")), ("+ reuse", dict(pc_reuse="adaptive")),
          ("+ start", dict(normal_start="hertz")), ("+ cp", dict(normal_line_search="cp")),
          ("+ rtol 1e-4 (defaults)", dict(ksp_rtol=1e-4)))
# (case, scene file, normal only on the scene's own mesh, overrides, configurations)
SOLVER_CASES = (
    ("1 mN normal, quarter", "patterned.toml", False, {}, [name for name, _ in LEVERS]),
    ("1 mN normal, half", "friction-1p1gpa-1mn-pointwise.toml", True, {},
     ["former", "+ rtol 1e-4 (defaults)"]),
    ("1 mN per-bump sliding, half", "friction-1p1gpa-1mn-pointwise.toml", False,
     {"coating.friction_rule": "per_bump"}, ["former", "+ rtol 1e-4 (defaults)"]),
)


def lever_overrides(config):
    """The [continuum] overrides of a configuration of LEVERS (cumulative)."""
    ov = dict(FORMER)
    for name, change in LEVERS:
        ov.update(change)
        if name == config:
            return {f"continuum.{k}": v for k, v in ov.items()}
    raise KeyError(config)


def solver_rows(only="", repeats=2, old_code=None):
    """Each SOLVER_CASES configuration in a process of its own, the configurations of a case
    interleaved and repeated ``repeats`` times (the machine is shared: ratios, not times),
    with the tree ``old_code`` (if given) as the configuration "old code" of each case, its
    own defaults but the case's scene overrides; returns a row per run."""
    rows = []
    print(f"{'case':>28} {'config':>24} {'DOFs':>7} {'Newton':>6} {'linear':>6} {'rebuilds':>8} "
          f"{'wall s':>7} {'cpu s':>7} {'peak MiB':>8}", flush=True)
    for case, scene, normal_only, extra, configs in SOLVER_CASES:
        if only not in case:
            continue
        for k in range(repeats):
            for config in (["old code"] if old_code else []) + configs:
                overrides = dict(extra) if config == "old code" else dict(extra, **lever_overrides(config))
                row = _child_case([case, scene, normal_only, overrides], old_code if config == "old code" else None)
                row.update(config=config, round=k)
                rows.append(row)
                print(f"{case:>28} {config:>24} {row['dofs']:7d} {row['newton']:6d} {row['linear']:6d} "
                      f"{row['pc_rebuilds'] if row['pc_rebuilds'] is not None else '-':>8} "
                      f"{row['solve_time']:7.1f} {row['cpu_time']:7.1f} {row['peak_mib']:8.0f}", flush=True)
    return rows


def _child_case(arguments, code=None):
    """solver_case(*arguments) in a process of its own (its own peak memory), on the tree
    ``code`` (None: this one)."""
    import subprocess
    env = dict(os.environ)
    if code is not None:
        env["SUPERLUB_BENCH_CODE"] = str(Path(code).resolve())
    res = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--one-case", json.dumps(arguments)],
                         env=env, stdout=subprocess.PIPE, text=True, check=True)
    return json.loads(next(line[4:] for line in res.stdout.splitlines() if line.startswith("ROW ")))


def solver_case(case, scene_file, normal_only, overrides):
    """One point (run in a child process): counts, wall and CPU time of the solve, result."""
    from fe_cases import load_mesh

    import continuum
    from continuum.fe.model import FeModel
    from continuum.scene import load
    from continuum.studies.fe import resolve_slide
    from meshes.build import mesh_key
    sc = load(_HERE.parent / "scenes" / "validation" / scene_file).replace(overrides)
    sc = resolve_slide(sc)
    f = sc.load.normal_load[0]
    mesh = load_mesh(sc, Path("/tmp") / f"bench_fe_solver_{mesh_key(sc, 0)[:16]}")
    cpu0, t0 = os.times(), time.perf_counter()
    model = FeModel(sc, *mesh)
    state = model.normal(f)
    if sc.continuum.sliding == "yes" and not normal_only:
        state, _curve, _d = model.slide(f, state)
    wall, cpu1 = time.perf_counter() - t0, os.times()
    row = dict(case=case, dofs=model.dofs(), newton=model.counters["newton"], linear=model.counters["linear"],
               pc_rebuilds=getattr(model, "pc_rebuilds", None), solve_time=wall,
               cpu_time=(cpu1.user - cpu0.user) + (cpu1.system - cpu0.system), peak_mib=peak_mib(),
               normal_force=state["normal_force"], pmax_max=state["pmax_max"],
               load_average=os.getloadavg()[0], overrides=overrides,
               code=str(Path(continuum.__file__).resolve().parent.parent))
    if sc.continuum.sliding == "yes" and not normal_only:
        row.update(cof=(state["friction_force"] - state["friction_force_normal_part"]) / state["normal_force"],
                   slip_fraction=state["slip_fraction"])
    model.destroy()
    return row


def solver_summary(rows):
    """Per case and configuration: the median wall and CPU time over the rounds and their
    ratio to the old code's (``base``; the former path's where the old code was not run):
    the levers' shares are each row's drop from the one before."""
    import statistics
    out = []
    for case in dict.fromkeys(r["case"] for r in rows):
        runs = [r for r in rows if r["case"] == case]
        med = {c: {k: statistics.median(r[k] for r in runs if r["config"] == c) for k in ("solve_time", "cpu_time")}
               for c in dict.fromkeys(r["config"] for r in runs)}
        name = "old code" if "old code" in med else "former"
        base = med.get(name)
        for config, m in med.items():
            one = next(r for r in runs if r["config"] == config)
            out.append(dict(case=case, config=config, dofs=one["dofs"], newton=one["newton"], linear=one["linear"],
                            pc_rebuilds=one["pc_rebuilds"], rounds=sum(r["config"] == config for r in runs), **m,
                            base=name if base else None,
                            speedup_wall=base["solve_time"] / m["solve_time"] if base else None,
                            speedup_cpu=base["cpu_time"] / m["cpu_time"] if base else None))
    return out


def timed_point(scene, out_dir, force):
    """Mesh ``scene`` into out_dir and solve it at ``force`` [N]: (model, state, mesher
    summary, mesh seconds, solve seconds)."""
    from fe_cases import load_mesh, run
    t0 = time.perf_counter()
    m, ft, summary = load_mesh(scene, Path(out_dir))
    t1 = time.perf_counter()
    model, state, _ = run(scene, m, ft, summary, force)
    return model, state, summary, t1 - t0, time.perf_counter() - t1


def rules():
    """Wall times of a rule on and off on the same patterned point; returns the rows."""
    from fe_cases import patterned_scene
    cases = [("symmetry", "quarter (auto)", {}), ("symmetry", "full (none)", {"symmetry": "none"}),
             ("cropping", "safety 1.5", {}), ("cropping", "safety 3", {"safety_factor": 3.0})]
    rows = []
    print(f"{'rule':>9} {'case':>15} {'bumps':>6} {'DOFs':>7} {'F_N mN':>8} {'Newton':>7} "
          f"{'mesh s':>7} {'solve s':>8}")
    for k, (rule, name, mesh) in enumerate(cases):
        model, state, summary, t_mesh, t_solve = timed_point(patterned_scene(mesh=mesh),
                                                             f"/tmp/bench_fe_rule_{k}", F)
        row = dict(rule=rule, case=name, bumps=summary["bumps_meshed"], dofs=model.dofs(),
                   normal_force=state["normal_force"], newton=model.counters["newton"],
                   mesh_time=t_mesh, solve_time=t_solve)
        rows.append(row)
        print(f"{rule:>9} {name:>15} {row['bumps']:6d} {row['dofs']:7d} {1e3 * row['normal_force']:8.4f} "
              f"{row['newton']:7d} {row['mesh_time']:7.1f} {row['solve_time']:8.1f}")
        model.destroy()
    for a, b in ((0, 1), (2, 3)):
        print(f"speed-up of {rows[a]['rule']}: {rows[b]['solve_time'] / rows[a]['solve_time']:.2f}x solve, "
              f"{rows[b]['dofs'] / rows[a]['dofs']:.2f}x DOFs")
    return rows


if __name__ == "__main__":
    main()
