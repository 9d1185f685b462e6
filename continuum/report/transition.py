"""A `superlub transition` study in the report: its figure (the largest P_max against F_N
near P_crit) and its table (F_trans per slider position)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.ticker import FormatStrFormatter

from continuum.results import MODEL_NAMES
from dem_ref.halfspace import HalfSpace
from dem_ref.quasistatic import QuasiStatic

from .doc import Doc, Renderer, fmt
from .figure import save, subplots


def plot(scene, results, path):
    """transition.png: the largest P_max against F_N near P_crit, per slider position: the
    continuum's solves and F_trans with its error bar, both reductions' curves and F_trans."""
    fig, ax = subplots(figsize=(6.4, 4.2))
    pc = results["p_crit"]
    solvers = [(m, style, model(scene)) for m, style, model in
               (("tethered", ":", QuasiStatic), ("halfspace", "--", HalfSpace))]
    for i, r in enumerate(results["positions"]):
        x, tag = r["slider_x"], f"x_s = {r['slider_x'] * 1e6:.2f} um"
        pts = sorted((p["normal_load"], p["pmax_max"]) for p in r["points"])
        if pts:
            f, p = zip(*pts)
            ax.plot(np.asarray(f) * 1e3, np.asarray(p) / 1e9, "s", color=f"C{i}", ms=6,
                    label=f"continuum, {tag}")
        loads = [q for red in r["reductions"].values() for q in red.values() if q] + [q for q, _ in pts]
        grid = np.geomspace(0.8 * min(loads), 1.2 * max(loads), 25)
        for m, style, solver in solvers:
            pm = [float(np.max(solver.solve_at(g, x, 0.0)["pmax"])) for g in grid]
            ax.plot(grid * 1e3, np.asarray(pm) / 1e9, style, color=f"C{i}", lw=1, label=f"{MODEL_NAMES[m]}, {tag}")
        if "f_trans" in r:
            e = r["f_trans_error"] * r["f_trans"]
            ax.errorbar([r["f_trans"] * 1e3], [pc / 1e9], xerr=[[e * 1e3], [e * 1e3]], fmt="o",
                        color=f"C{i}", mfc="white", capsize=4)
    ax.axhline(pc / 1e9, color="k", lw=0.8)
    ax.set_xscale("log")
    ax.xaxis.set_major_formatter(FormatStrFormatter("%g"))
    ax.xaxis.set_minor_formatter(FormatStrFormatter("%g"))
    ax.set(xlabel="normal load F_N [mN]", ylabel="largest bump peak pressure P_max [GPa]",
           title=f"F_trans at P_crit = {pc / 1e9:g} GPa")
    ax.legend(fontsize=7)
    save(fig, path)


def tables(doc: Doc, path: Path, data: dict) -> None:
    """F_trans per slider position: both reductions' and the continuum's with its error bar."""
    doc.heading(f"F_trans at P_crit = {data['p_crit'] / 1e9:g} GPa per slider position", 3)
    rows = []
    for r in data["positions"]:
        red = r["reductions"]
        cont = (f"{r['f_trans'] * 1e3:.3f} +- {r['f_trans_error'] * r['f_trans'] * 1e3:.3f}"
                if "f_trans" in r else r.get("error", "-"))
        rows.append((f"{r['slider_x'] * 1e6:.2f}", f"{red['tethered']['at_position'] * 1e3:.3f}",
                     f"{red['halfspace']['at_position'] * 1e3:.3f}", cont,
                     " - ".join(f"{f * 1e3:.3f}" for f in r.get("bracket", [])) or "-",
                     fmt(r.get("slope")), fmt(r.get("pmax_error")),
                     fmt(r["f_trans_moment"] * 1e3) if r.get("f_trans_moment") else "-",
                     fmt(r["f_trans_cell"] * 1e3) if r.get("f_trans_cell") else "-",
                     len(r.get("points", []))))
    doc.table(("slider x [um]", "tethered [mN]", "half-space [mN]", "continuum [mN]",
               "bracket [mN]", "slope dlnP/dlnF", "P_max error", "from moments [mN]",
               "from largest cell [mN]", "solves"), rows)
    gov = data.get("governing")
    if gov:
        doc.para(f"Governing position: x = {gov['slider_x'] * 1e6:.2f} um, F_trans = "
                 f"{gov['f_trans'] * 1e3:.3f} mN +- {gov['f_trans_error']:.1%}.")


RENDERER = Renderer("The continuum's transition load (superlub transition)", tables)
