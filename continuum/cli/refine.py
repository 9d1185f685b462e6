"""superlub refine SCENE.toml [--levels 0..L] [--contact] [--penalties K1,K2] [--out DIR]

The continuum model at each mesh level (every size halved per level; ``--contact``: halved
only where the contact is, [mesh] contact_refinement, cached in DIR/contact-c): per load and
quantity the values with their DOFs and time, the observed order, the Richardson-
extrapolated value and the grid convergence index; for a flat scene the error against
Hertz; for a patterned scene the change of every bump's force between levels;
``--penalties`` adds the finest level at other penalty values to the work-precision
diagram. Writes DIR/results.json, refine.png, work_precision.json/.png; each level's run
is cached in DIR/level-L. Default DIR: out/<scene>/refine/. --workers N / --scheduler
ADDRESS run the levels as Dask tasks (continuum/studies/distributed.py).
"""
from pathlib import Path


def add_arguments(p):
    p.add_argument("scene", help="scene file (TOML)")
    p.add_argument("--levels", default="0..2", help="levels, '0..2' or '0,1,2' (default 0..2)")
    p.add_argument("--out", type=Path, help="output directory (default: out/<scene>/refine)")
    p.add_argument("--contact", action="store_true",
                   help="the levels are [mesh] contact_refinement (sizes halved where the contact is) "
                        "at the scene's own [mesh] refinement")
    p.add_argument("--penalties", default="",
                   help="extra penalty values kappa0 at the finest level for the work-precision "
                        "diagram, e.g. '10,1000'")
    from continuum.studies.distributed import add_arguments as engine_arguments
    engine_arguments(p, ranks=True)


def run(args):
    from continuum import scene as scene_mod
    from continuum.studies.refine import parse_levels, parse_penalties, run_refine

    scene = scene_mod.load(args.scene)
    levels = parse_levels(args.levels)
    penalties = parse_penalties(args.penalties)
    out = args.out or Path("out") / scene.name / "refine"
    from continuum.studies.distributed import from_args
    with from_args(args, progress=not args.quiet) as engine:
        res = run_refine(scene, out, levels, progress=not args.quiet, penalties=penalties,
                         engine=engine, contact=args.contact)
    for key, c in res["convergence"].items():
        print(f"  {key}: order {c['order']:.2f}, extrapolated {c['extrapolated']:.6g}, "
              f"GCI {c['gci']:.2%} ({c['kind']})")
    for load, steps in res.get("bump_forces", {}).items():
        for st in steps:
            print(f"  bump forces @ {load} N, level {st['levels'][0]} -> {st['levels'][1]}: max change "
                  f"{st['max_change']:.2%}, RMS {st['rms_change']:.2%} of the largest "
                  f"({st['bumps']} bumps, contacts {st['contacts'][0]} -> {st['contacts'][1]})")
    print(f"superlub refine: levels {levels}, {out / 'results.json'}")
    return 0
