"""The coupled BEM reference of the FE's pressure-switched Hertz test (docs/bem.md, "Full
sliding with the normal-tangential coupling"; continuum/bem/sliding.py).

    PYTHONPATH=. .venv/bin/python bench/bem_sliding.py [--cells 16 32 64 128] [--out out/bem-sliding.json]
    PYTHONPATH=. .venv/bin/python bench/bem_sliding.py --scene SCENE.toml --cells 4 [--loads 1e-3]
        [--rules pointwise] [--coupling both|yes|no] [--tolerance 1e-5] --out out/x.json

Hertz scene of the FE tests (tests/fe_cases.py hertz_scene: flat block, composite modulus),
1 mN, full sliding, pointwise rule p_crit = 0.7 p0 (p0 the frictionless Hertz peak), mu
0.01 / 0.5, the FE's smoothed step (smoothing 0.02), CG tolerance 1e-8, coupling tolerance
1e-6. Cases: nu = 0.3 without the coupling (beta = 0), nu = 0.3 and 0.49 with it, and
constant mu = 0.5 at nu = 0.3 (the per-bump rule's state: peak pressure and centre shift).
Per case and cell count: the effective load share above p_crit (F_t / F_N - mu_low) /
(mu_high - mu_low), the sharp share of the state, F_t against the frictionless-Hertz
integral mu_low F + (mu_high - mu_low) F (1 - 0.7^3), the pressure centre x_c / a, peak
pressures / p0, iterations and wall time; then the observed orders of the effective share,
x_c and the moment peak pressure from the three finest grids. Prints a table and writes JSON.
With --scene (a patterned scene): each of its loads, both friction rules, coupled and
uncoupled, at one cell count.
"""
import argparse
import json
import math
import sys
from pathlib import Path

_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]
sys.path[:0] = [str(_HERE.parent / "tests"), str(_HERE.parent)]

from fe_cases import hertz_friction_share, hertz_reference, hertz_scene  # noqa: E402

from continuum.bem.sliding import solve_sliding  # noqa: E402
from dem_ref.coating import mu_pointwise_values  # noqa: E402

F = 1e-3
MU1, MU2, RATIO = 0.01, 0.5, 0.7
SMOOTHING = 0.02
CASES = {"uncoupled nu 0.3": (0.3, False, None), "coupled nu 0.3": (0.3, True, None),
         "coupled nu 0.4": (0.4, True, None), "coupled nu 0.49": (0.49, True, None),
         "constant mu 0.5, nu 0.3": (0.3, True, MU2)}


def scene(nu, cells, mu=None):
    """The FE test's scene at Poisson's ratio nu, with [bem] cells per Hertz radius."""
    _a, p0, _d = hertz_reference(hertz_scene(material=dict(poisson_ratio=nu)), F)
    coating = dict(mu_low=MU1, mu_high=MU2, p_crit=RATIO * p0) if mu is None else \
        dict(mu_low=mu, mu_high=mu, p_crit=RATIO * p0)
    return hertz_scene(dict(smoothing=SMOOTHING), coating=dict(coating, friction_rule="pointwise"),
                       material=dict(poisson_ratio=nu)).replace(
        {"bem.cells_per_radius": float(cells), "bem.tolerance": 1e-8}), p0


def row(nu, coupling, mu, cells):
    sc, p0 = scene(nu, cells, mu)
    rec, _p, _q = solve_sliding(sc, F, 0, coupling=coupling, tolerance=1e-6)
    a = rec["hertz_reference"]["contact_radius"]
    integral = MU1 + (MU2 - MU1) * (1.0 - RATIO ** 3)
    co = sc.coating
    smoothed = hertz_friction_share(lambda v: mu_pointwise_values(
        v, co.mu_low, co.mu_high, co.p_crit, SMOOTHING), p0, RATIO)
    return dict(cells=cells, beta=rec["beta"], share_effective=rec["share_effective"],
                share_above=rec["share_above"], cof=rec["cof"],
                ft_vs_integral=rec["cof"] / integral - 1.0,
                ft_vs_smoothed=rec["cof"] / smoothed - 1.0, smoothed_share=smoothed,
                x_c_over_a=rec["pressure_centre"] / a,
                normal_part_over_ft=rec["normal_part"] / rec["friction_force"],
                pmax_cell_over_p0=rec["pmax_cell"] / p0, pmax_moment_over_p0=rec["pmax_moment"] / p0,
                radius_moments_over_a=rec["contact_radius_moments"] / a,
                iterations=rec["coupling_iterations"], products=rec["products"],
                wall_time=rec["wall_time"], grid=rec["grid"])


def order(values):
    """Observed order log2((v1 - v2) / (v2 - v3)) of the last three values (halving h)."""
    v1, v2, v3 = values[-3:]
    return math.log2(abs((v1 - v2) / (v2 - v3))) if v2 != v3 and v1 != v2 else float("nan")


def patterned(path, cells, out, loads=None, rules=("per_bump", "pointwise"),
              couplings=(False, True), tolerance=1e-5):
    """--scene: each load of the scene's [load] (or ``loads`` [N]), each friction rule,
    coupled (the FE's model, beta of nu) and uncoupled (the frictionless state), coupling
    tolerance ``tolerance``: COF, pressure centre, iterations, wall."""
    from continuum.scene import load
    base = load(path).replace({"bem.cells_per_radius": float(cells)})
    rows = []
    for f_n in loads or base.load.normal_load:
        for rule in rules:
            sc = base.replace({"coating.friction_rule": rule})
            for coupling in couplings:
                rec, _p, _q = solve_sliding(sc, f_n, 0, coupling=coupling, tolerance=tolerance,
                                            progress=True)
                r = dict(load=f_n, rule=rule, coupling=coupling, cells=cells,
                         **{k: rec[k] for k in ("cof", "beta", "share_above", "pressure_centre",
                                                "pmax_cell", "coupling_iterations", "products",
                                                "wall_time", "edge_contact", "grid")})
                rows.append(r)
                print(f"{f_n * 1e3:6.2f} mN {rule:9s} beta {r['beta']:.3f} COF {r['cof']:.5f} "
                      f"x_c {r['pressure_centre'] * 1e9:+.1f} nm it {r['coupling_iterations']} "
                      f"{r['wall_time']:.0f} s edge {r['edge_contact']}", flush=True)
                out.parent.mkdir(parents=True, exist_ok=True)
                out.write_text(json.dumps(rows, indent=1))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cells", type=float, nargs="+", default=[16, 32, 64, 128])
    ap.add_argument("--cases", nargs="+", default=list(CASES))
    ap.add_argument("--scene", type=Path, help="a patterned scene: its loads, both rules, "
                    "coupled and not, at the first --cells per radius")
    ap.add_argument("--loads", type=float, nargs="+", help="--scene: these loads [N]")
    ap.add_argument("--rules", nargs="+", default=["per_bump", "pointwise"])
    ap.add_argument("--coupling", choices=["both", "yes", "no"], default="both")
    ap.add_argument("--tolerance", type=float, default=1e-5, help="--scene: coupling tolerance")
    ap.add_argument("--out", type=Path, default=Path("out/bem-sliding.json"))
    args = ap.parse_args()
    if args.scene:
        couplings = {"both": (False, True), "yes": (True,), "no": (False,)}[args.coupling]
        return patterned(args.scene, args.cells[0], args.out, args.loads, args.rules,
                         couplings, args.tolerance)
    out = {}
    for name in args.cases:
        nu, coupling, mu = CASES[name]
        rows = []
        for n in args.cells:
            r = row(nu, coupling, mu, n)
            rows.append(r)
            print(f"{name:26s} {n:5.0f} share_eff {r['share_effective']:.6f} sharp "
                  f"{r['share_above']:.6f} F_t/int-1 {100 * r['ft_vs_integral']:+.3f} % x_c/a "
                  f"{r['x_c_over_a']:+.5f} pmax/p0 {r['pmax_cell_over_p0']:.5f} / "
                  f"{r['pmax_moment_over_p0']:.5f} it {r['iterations']} {r['wall_time']:.1f} s",
                  flush=True)
        keys = ("share_effective", "x_c_over_a", "pmax_moment_over_p0", "cof")
        orders = {k: order([r[k] for r in rows]) for k in keys} if len(rows) >= 3 else {}
        out[name] = dict(rows=rows, order=orders)
        print(f"{name}: observed orders {orders}", flush=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
