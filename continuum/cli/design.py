"""superlub design SCENE.toml [--model tethered|halfspace|series] [--check] [--workers N] [--out DIR]

Design maps and inverse design (docs/design.md). With a two-key [sweep] (lists or ranges
{from, to, count, spacing}): F_trans and the COF at the scene's loads over the grid, with
the same ``points`` and ``f_trans`` entries as ``superlub dem`` on the scene, contour maps
with the paper's operating point and the region where the reduction was validated against
the continuum. With a [design] section (targets f_trans_min and/or cof_max at cof_load,
and [design.free] keys with bounds): the feasible designs and the one closest to the
scene's own (reference) design, by scipy.optimize on the reduction's F_trans and COF;
``--check`` solves that design with the boundary elements at min(its F_trans, [design]
check_load = 1 N) and compares P_max with P_crit. Writes DIR/results.json (kind "design"),
design_f_trans.png, design_cof.png (design_inverse.png without a map). Default DIR: out/<scene>/design-<model>/.
"""
from pathlib import Path


def add_arguments(p):
    p.add_argument("scene", help="scene file (TOML) with a two-key [sweep] and/or a [design] section")
    p.add_argument("--model", default="tethered", choices=("tethered", "halfspace", "series", "independent"),
                   help="the reduction: tethered (independent tethers; 'independent' is its old name), "
                        "halfspace (coupled), or the closed-form series model (F_trans only)")
    p.add_argument("--out", type=Path, help="output directory (default: out/<scene>/design-<model>)")
    p.add_argument("--check", action="store_true",
                   help="solve the inverse design's result with the boundary elements (~1 min at 1 N)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG maps")
    from continuum.studies.distributed import add_arguments as engine_arguments
    engine_arguments(p)


def run(args):
    from continuum import scene as scene_mod
    from continuum.studies.design.run import run
    from continuum.studies.distributed import from_args

    scene = scene_mod.load(args.scene)
    out = args.out or Path("out") / scene.name / f"design-{args.model}"
    with from_args(args, progress=not args.quiet) as engine:
        res = run(scene, out, args.model, engine=engine, check=args.check, plots=not args.no_plots,
                  progress=not args.quiet)
    for line in summary(res):
        print(line)
    print(f"superlub design: {out / 'results.json'}")
    return 1 if res.get("failed") else 0


def summary(res):
    """The lines printed at the end of a design run."""
    lines = []
    if "maps" in res:
        f = [v for row in res["maps"]["f_trans"] for v in row if v is not None]
        lines.append(f"  map {res['keys'][0]} x {res['keys'][1]}: {len(res['f_trans'])} cells, F_trans "
                     + (f"{min(f):.4g} to {max(f):.4g} N" if f else "none in range")
                     + f", {sum(v for row in res['maps']['validated'] for v in row)} cells validated")
        for k, e in res["exponents"].items():
            lines.append(f"  d ln F_trans / d ln {k}: fit {_g(e.get('fit'))}, local median {_g(e['median'])}, "
                         f"at the operating point "
                         f"{_g(e['at_operating_point'])} (S limit {_g(e['spring_limit'])}, O limit "
                         f"{_g(e['overlap_limit'])})")
    inv = res.get("inverse")
    if inv:
        if inv.get("design") is None:
            lines.append(f"  inverse design: {inv['note']}")
        else:
            ft = inv["design_f_trans"]["value"]
            cof = (f", COF at {inv['cof_load']:g} N = {inv['design_cof']:.4g} ({inv['friction_rule']} rule)"
                   if inv.get("cof_max") is not None else "")
            lines.append(f"  inverse design: {len(inv['feasible'])} of {len(inv['grid'])} grid designs feasible; "
                         "closest to the reference: "
                         + ", ".join(f"{k} = {v:.4g} ({inv['relative_change'][k]:+.1%})"
                                     for k, v in inv["design"].items())
                         + (f", F_trans = {ft:.5g} N" if ft is not None else "") + cof
                         + f" ({inv['evaluations']} solves)")
    chk = res.get("check")
    if chk:
        lines.append(f"  continuum check ({chk['method']}) at {chk['load']:g} N: "
                     f"P_max {chk['continuum_pmax'] / 1e9:.4g} GPa "
                     f"= {chk['continuum_over_p_crit']:.4f} P_crit; "
                     f"the reduction's {chk['reduction_pmax'] / 1e9:.4g} GPa; "
                     f"continuum F_trans ~ {chk['continuum_f_trans_estimate']:.4g} N ({chk['estimate']})")
    return lines


def _g(v):
    return "-" if v is None else f"{v:.3g}"
