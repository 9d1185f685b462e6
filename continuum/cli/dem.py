"""superlub dem SCENE.toml [--mode quasistatic|dynamic] [--model tethered|halfspace] [--out DIR]

Runs the scene's load sweep (and its [sweep] combinations) through the tethered-particle
reduction (or, with tethers.model = "halfspace", the reduction coupled through the
elastic half-space), finds F_trans for each combination, and writes DIR/results.json, per-contact
arrays DIR/points/*.npz and PNG plots. Default DIR: out/<scene name>/. A solve that does not
converge is recorded in results.json with its error (the study goes on); each is printed at
the end and the exit status is then 1. ``--workers N`` / ``--scheduler ADDRESS`` run the
variants on Dask (continuum/studies/distributed.py).
"""
import sys
from pathlib import Path


def add_arguments(p):
    p.add_argument("scene", help="scene file (TOML)")
    p.add_argument("--mode", choices=("quasistatic", "dynamic"),
                   help="override [dem] mode of the scene")
    p.add_argument("--model", choices=("tethered", "halfspace", "independent"),
                   help="override [tethers] model: tethered (independent tethers; 'independent' is its "
                        "old name) or the coupled half-space")
    p.add_argument("--out", type=Path, help="output directory (default: out/<scene name>)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    from continuum.studies.distributed import add_arguments as engine_arguments
    engine_arguments(p)


def run(args):
    from continuum import scene as scene_mod
    from continuum.studies.dem import run_dem
    from continuum.studies.distributed import from_args

    scene = scene_mod.load(args.scene)
    out = args.out or Path("out") / scene.name
    with from_args(args, progress=not args.quiet) as engine:
        results = run_dem(scene, out, mode=args.mode, progress=not args.quiet, model=args.model,
                          engine=engine)
    if not args.no_plots:
        from continuum.report.dem import plot_all
        plot_all(results, out)
    failed = [r["error"] for r in results["points"] + results["f_trans"] if "error" in r]
    for msg in failed:
        print(f"superlub dem: FAILED {msg}", file=sys.stderr)
    print(f"superlub dem: {len(results['points'])} points, results in {out / 'results.json'}"
          f"{f_trans_summary(results['f_trans'])}")
    return 1 if failed else 0


def f_trans_summary(records):
    """'; F_trans 11.1 mN' or '; F_trans 11.1 mN (p_crit=2e+09), ...' (mN below 0.1 N)
    per variant with one, '' without any."""
    from continuum.results import format_params
    parts = []
    for r in records:
        if "error" in r:
            continue
        v = r.get("value")
        text = "none in range" if v is None else (f"{v * 1e3:.4g} mN" if v < 0.1 else f"{v:.4g} N")
        label = format_params(r.get("params") or {})
        parts.append(f"{text} ({label})" if label else text)
    return f"; F_trans {', '.join(parts)}" if parts else ""
