"""superlub compare SCENE.toml [--level L] [--out DIR]

The scene through the tethered reduction, the half-space reduction and the continuum
model (plus a single-bump continuum study for the bump compliance): side-by-side
tables, per-bump forces, exponents against the S and O limits, F_trans, the calibrated
K_z, the neighbours' share of each bump's deflection, and a verdict table. Writes
DIR/results.json, compare_forces.png, compare_scaling.png; the runs in DIR/tethered,
DIR/halfspace, DIR/fe, DIR/fe_single are cached. Default DIR: out/<scene>/compare/.
--workers N / --scheduler ADDRESS run those four studies as Dask tasks. --cross-check DIR
compares the continuum per bump with a finished `superlub fe` run of the other method.
"""
from pathlib import Path

from continuum.results import format_load


def add_arguments(p):
    p.add_argument("scene", help="scene file (TOML)")
    p.add_argument("--level", type=int, help="mesh refinement level (default: [mesh] refinement)")
    p.add_argument("--out", type=Path, help="output directory (default: out/<scene>/compare)")
    p.add_argument("--continuum", type=Path, metavar="DIR",
                   help="use the continuum points of this finished `superlub fe` run (its "
                        "results.json and points/) instead of solving them")
    p.add_argument("--cross-check", type=Path, metavar="DIR", dest="cross_check",
                   help="a finished `superlub fe` run of the same bodies by the other continuum "
                        "method (as a rule the dolfinx FE beside [continuum] method = 'bem'): the two "
                        "methods compared per bump at the loads both solved; a run that left no "
                        "results is recorded as such")
    p.add_argument("--friction", action="store_true",
                   help="friction rows (COF of both switch rules on the continuum's contacts, "
                        "with their sensitivity) also when the continuum did not slide")
    from continuum.studies.distributed import add_arguments as engine_arguments
    engine_arguments(p, ranks=True)


def run(args):
    from continuum import scene as scene_mod
    from continuum.studies.compare import run_compare

    scene = scene_mod.load(args.scene)
    out = args.out or Path("out") / scene.name / "compare"
    from continuum.studies.distributed import from_args
    with from_args(args, progress=not args.quiet) as engine:
        res = run_compare(scene, out, level=args.level, progress=not args.quiet,
                          continuum_dir=args.continuum, friction=args.friction, engine=engine,
                          cross_check_dir=args.cross_check)
    passed = sum(v["passed"] for v in res["verdicts"])
    print(f"superlub compare: {passed}/{len(res['verdicts'])} checks pass; the tethered reduction holds "
          f"{_range(res['holds']['range'])}, the half-space one {_range(res['holds_halfspace']['range'])}; "
          f"{out / 'results.json'}")
    if "cross_check" in res:
        print(f"  {res['cross_check']['sentence']}")
    for row in res.get("friction", []):
        rules, rule = row["rules"], row["rule"]
        own = (f"continuum COF ({rule}) {row['cof']:.4f}; " if row["cof"] is not None
               else f"{row['method']} normal state (no COF for these bodies): ")
        red = ", ".join(f"{m} {row['reductions'][m][rule]['cof_at_position']:.4f}" for m in ("tethered", "halfspace"))
        print(f"  friction @ {format_load(row['load'])}, {own}rules on the continuum's contacts: per-bump "
              f"{rules['per_bump'][0]:.4f} ({_band(rules['per_bump'])} for P_max -/+1 %), pointwise "
              f"{rules['pointwise'][0]:.4f} ({_band(rules['pointwise'])}); reductions ({rule}): {red}; "
              f"{row['switched']} of {row['contacts']} bumps switched, {row['knife_edge']} within 1 % of P_crit")
    return 0


def _band(values):
    return f"{values[1]:.4f}..{values[2]:.4f}"


def _range(rng):
    return "nowhere in the load range" if rng is None else f"from {format_load(rng[0])} to {format_load(rng[1])}"
