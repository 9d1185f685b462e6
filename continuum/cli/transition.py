"""superlub transition SCENE.toml [--positions X1,X2] [--refine DIR [--law DIR]] [--level L] [--out DIR]

The continuum's transition load F_trans (the load at which the largest per-bump peak
pressure reaches [coating] p_crit) from continuum solves that bracket it, per slider
position (default: over a bump, x = 0, and between two bumps, x = p/2), with its error
bar from the peak pressure's shape check and, with --refine, the per-bump force
convergence of a ``superlub refine`` result, beside both reductions' F_trans
(continuum/studies/transition.py). Writes DIR/results.json and transition.png; every solve
is cached in DIR/points. Default DIR: out/<scene>/transition/.
"""
from pathlib import Path


def add_arguments(p):
    p.add_argument("scene", help="scene file (TOML)")
    p.add_argument("--positions", default="",
                   help="slider positions along x with units, e.g. '0 um,1.5 um' "
                        "(default: 0 and half the pitch)")
    p.add_argument("--refine", type=Path,
                   help="a superlub refine directory of the same pattern: its most loaded bump's "
                        "force change between levels and the Hertz-law check at its finest level "
                        "make the error bar")
    p.add_argument("--law", type=Path,
                   help="with --refine: a superlub transition directory of the same scene with a "
                        "converged field (the BEM at --level 1): its field / Hertz ratio at the "
                        "bracket's loads is the Hertz-law part of the error bar")
    p.add_argument("--level", type=int, help="mesh refinement level (default: [mesh] refinement)")
    p.add_argument("--out", type=Path, help="output directory (default: out/<scene>/transition)")
    p.add_argument("--fields", action="store_true", help="write each point's XDMF fields")
    p.add_argument("--reanalyse", action="store_true",
                   help="recompute brackets and error bars from DIR/results.json's stored solves "
                        "(e.g. with another --refine), solving nothing")
    p.add_argument("--quiet", action="store_true", help="no progress lines")


def parse_positions(text):
    """'0 um,1.5 um' -> [0.0, 1.5e-6] [m]; '' -> None (the default positions)."""
    from continuum.scene.units import to_si
    from dem_ref.errors import InputError
    if not text.strip():
        return None
    try:
        return [to_si(v.strip(), "m") for v in text.split(",")]
    except ValueError as exc:
        raise InputError(f"--positions {text!r}: {exc}; expected lengths with units, "
                         "e.g. '0 um,1.5 um'") from None


def run(args):
    from continuum import scene as scene_mod
    from continuum.studies.transition import TransitionStudy
    from dem_ref.errors import InputError

    scene = scene_mod.load(args.scene)
    if scene.pattern.lattice == "flat":
        raise InputError("pattern.lattice = 'flat': F_trans needs bumps (lattice = 'hex' or 'square')")
    refine = None
    if args.refine is not None:
        if not (args.refine / "results.json").exists():
            raise InputError(f"--refine {args.refine}: no results.json there; run superlub refine first")
        from continuum.studies.transition import refine_errors
        refine = refine_errors(args.refine)
    if args.law is not None:
        if refine is None:
            raise InputError("--law needs --refine (the force part of the error bar)")
        if not (args.law / "results.json").exists():
            raise InputError(f"--law {args.law}: no results.json there; run superlub transition "
                             "on the BEM scene first")
        from continuum.studies.transition import law_errors
        refine = dict(refine, law_by_position=law_errors(args.law), law_source=str(args.law))
    out = args.out or Path("out") / scene.name / "transition"
    if args.reanalyse:
        from continuum.studies.transition import reanalyse
        res = reanalyse(scene, out, refine)
        _print(res)
        return 0 if all("f_trans" in r for r in res["positions"]) else 1
    res = TransitionStudy(scene, out, level=args.level, positions=parse_positions(args.positions),
                          refine=refine, progress=not args.quiet, fields=args.fields).run()
    from mpi4py import MPI
    if MPI.COMM_WORLD.rank != 0:
        return 0
    _print(res)
    print(f"superlub transition: {out / 'results.json'}")
    return 0 if all("f_trans" in r for r in res["positions"]) else 1


def _print(res):
    for r in res["positions"]:
        red = r["reductions"]
        head = (f"  x_s = {r['slider_x'] * 1e6:.2f} um: tethered {red['tethered']['at_position'] * 1e3:.2f} mN, "
                f"half-space {red['halfspace']['at_position'] * 1e3:.2f} mN, continuum ")
        if "f_trans" in r:
            print(head + f"{r['f_trans'] * 1e3:.2f} mN +- {r['f_trans_error']:.1%} "
                  f"(bracket {r['bracket'][0] * 1e3:.2f}-{r['bracket'][1] * 1e3:.2f} mN, "
                  f"slope {r['slope']:.3f}, P_max error {r['pmax_error']:.2%})")
        else:
            print(head + r["error"])
