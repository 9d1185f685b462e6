"""superlub speed SCENE.toml [--load F] [--dynamic] [--out DIR]

Speed against error at one load: the reductions' settings (slider positions per period
for the tethered and the half-space model, with --dynamic the time step of the dynamic
protocol), each timed and compared with its reference; writes DIR/work_precision.json
and the log-log diagram DIR/work_precision.png. Default DIR: out/<scene>/speed/.
"""
from pathlib import Path


def add_arguments(p):
    p.add_argument("scene", help="scene file (TOML)")
    p.add_argument("--load", help="normal load, e.g. '10 mN' (default: the scene's smallest)")
    p.add_argument("--dynamic", action="store_true", help="add the dynamic protocol's time steps")
    p.add_argument("--out", type=Path, help="output directory (default: out/<scene>/speed)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")


def run(args):
    from continuum import scene as scene_mod
    from continuum.scene.units import to_si
    from continuum.studies.speed import reduction_entries, write
    from meshes.build import stderr_progress

    scene = scene_mod.load(args.scene)
    f_n = to_si(args.load, "N") if args.load else min(scene.load.normal_load)
    out = args.out or Path("out") / scene.name / "speed"
    say = None if args.quiet else stderr_progress
    entries = reduction_entries(scene.variants()[0][1], f_n, dynamic=args.dynamic, progress=say)
    cmd = f"superlub speed {args.scene} --load '{f_n:g} N'" + (" --dynamic" if args.dynamic else "")
    write(entries, out, scene, f_n, cmd)
    print(f"superlub speed: {len(entries)} settings, {out / 'work_precision.png'}")
    return 0
