"""superlub fe SCENE.toml [--level L] [--out DIR]

Runs the scene's load sweep (and its [sweep] combinations) through the continuum model
(dolfinx, docs/model.md section 4): the mesher's block, a rigid sphere pressed by normal load
and slid along x. Writes DIR/results.json (the per-point keys of ``superlub dem`` plus
DOFs, iterations, load steps), per-bump arrays DIR/points/*.npz and, per point,
DIR/fields/<load>_<variant>/fields.xdmf (the time series over the increments) and
surface.png. Default DIR: out/<scene name>-fe/.
Runs under MPI: mpirun -n 2 superlub fe SCENE.toml; or its variants on Dask
(--workers N / --scheduler ADDRESS, each task under mpirun -n K with --ranks K).
A point that does not converge is recorded in results.json with its error and the study
goes on; each is printed at the end and the exit status is then 1.
"""
import sys
from pathlib import Path


def add_arguments(p):
    p.add_argument("scene", help="scene file (TOML)")
    p.add_argument("--level", type=int, help="mesh refinement level (default: [mesh] refinement)")
    p.add_argument("--out", type=Path, help="output directory (default: out/<scene name>-fe)")
    p.add_argument("--no-fields", action="store_true", help="skip the field series (XDMF) and PNGs")
    from continuum.studies.distributed import add_arguments as engine_arguments
    engine_arguments(p, ranks=True)


def run(args):
    from continuum import scene as scene_mod
    from continuum.studies.fe import run_fe

    scene = scene_mod.load(args.scene)
    if args.level is not None and args.level < 0:
        raise scene_mod.SceneError(f"--level {args.level}: must be >= 0")
    out = args.out or Path("out") / f"{scene.name}-fe"
    from mpi4py import MPI

    from continuum.studies.distributed import from_args
    engine = from_args(args, progress=not args.quiet)
    if engine.distributed and MPI.COMM_WORLD.size > 1:
        raise scene_mod.SceneError("--workers/--scheduler under mpirun: run superlub fe without "
                                   "mpirun and give each task its ranks with --ranks K")
    with engine:
        results = run_fe(scene, out, level=args.level, progress=not args.quiet,
                         fields=not args.no_fields, engine=engine)
    failed = [r["error"] for r in results["points"] if "error" in r]
    if MPI.COMM_WORLD.rank == 0:
        for msg in failed:
            print(f"superlub fe: FAILED {msg}", file=sys.stderr)
        print(f"superlub fe: {len(results['points'])} points"
              + (f" ({len(failed)} failed)" if failed else "") + f", results in {out / 'results.json'}")
    return 1 if failed else 0
