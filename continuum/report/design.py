"""A design study (`superlub design`) in the report: the contour maps of its results.json
(matplotlib; plots read the data only) and its tables (the map's ranges and exponents, the
inverse design, the continuum check).

design_f_trans.png: F_trans [mN] over the two swept keys, log colour scale, the cells
where the reduction was validated against the continuum hatched '//', those outside its
range hatched 'xx', the paper's operating point (star), and with an inverse design the
target contour, the reference (circle) and the design found (diamond).
design_cof.png: the COF at each of the scene's loads, one panel per load and friction rule
(the scene's rule in the first row(s), the other below).
design_inverse.png (an inverse design without a map): its grid of two free keys as the map.
A map over a choice (e.g. "pattern.lattice" = ["hex", "square"]) draws one line per choice
against the other key instead of contours (nothing lies between two lattices).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .doc import Doc, Renderer, fmt
from .figure import save, subplots

# how people write each key: (label, unit, factor from SI)
DISPLAY = {
    "pattern.pitch": ("pitch p", "um", 1e6), "pattern.bump_radius": ("bump radius R", "um", 1e6),
    "pattern.height_scatter": ("height scatter Dz", "nm", 1e9),
    "coating.p_crit": ("P_crit", "GPa", 1e-9), "coating.mu_low": ("mu1", "", 1.0),
    "coating.mu_high": ("mu2", "", 1.0),
    "material.youngs_modulus": ("E (bumps, substrate)", "GPa", 1e-9),
    "material.poisson_ratio": ("nu (bumps, substrate)", "", 1.0),
    "slider.youngs_modulus": ("E_s (slider)", "GPa", 1e-9), "slider.radius": ("slider radius R_s", "mm", 1e3),
    "tethers.k_z": ("K_z", "N/m", 1.0), "tethers.k_xy": ("K_x = K_y", "N/m", 1.0),
    "tethers.body_compliance": ("cap compliance c_b", "m/N", 1.0),
    "pattern.radius_grading.to": ("graded radius at its end R_o", "um", 1e6),
    "pattern.areal_density": ("bump density n_A", "1/mm^2", 1e-6),
    "pattern.radius_grading.over": ("radius grading length", "um", 1e6),
}


def display(key):
    """(axis label with unit, factor from SI) of a scene key."""
    label, unit, factor = DISPLAY.get(key, (key, "SI", 1.0))
    return (f"{label} [{unit}]" if unit else label), factor


def _log_spaced(values):
    v = np.asarray(values, dtype=float)
    if len(v) < 3 or np.any(v <= 0):
        return False
    r = v[1:] / v[:-1]
    return bool(np.allclose(r, r[0], rtol=1e-6) and not np.allclose(np.diff(v), v[1] - v[0], rtol=1e-6))


def _array(rows):
    return np.array([[np.nan if v is None else float(v) for v in row] for row in rows], dtype=float)


def _axes(ax, res):
    (k1, k2), (v1, v2) = res["keys"], res["values"]
    (l1, f1), (l2, f2) = display(k1), display(k2)
    x, y = np.asarray(v1) * f1, np.asarray(v2) * f2
    ax.set_xlabel(l1)
    ax.set_ylabel(l2)
    from matplotlib.ticker import FuncFormatter
    plain = FuncFormatter(lambda v, _pos: f"{v:g}")
    for values, axis, set_scale in ((v1, ax.xaxis, ax.set_xscale), (v2, ax.yaxis, ax.set_yscale)):
        if _log_spaced(values):
            set_scale("log")
            axis.set_major_formatter(plain)
            axis.set_minor_formatter(plain)
    ax.tick_params(which="minor", labelsize=7)
    return np.meshgrid(x, y, indexing="ij"), (f1, f2)


def _marks(ax, res, factors):
    (k1, k2) = res["keys"]
    op = res["operating_point"]
    if op.get(k1) is not None and op.get(k2) is not None:     # none for a grading's length or offset
        ax.plot(op[k1] * factors[0], op[k2] * factors[1], "*", ms=14, mfc="gold", mec="k",
                label="the paper's operating point", zorder=5)
    inv = res.get("inverse")
    if inv and all(k in (k1, k2) for k in inv["free"]):
        ref = dict(res["reference"], **inv["reference"])
        best = dict(res["reference"], **inv["design"])
        ax.plot(ref[k1] * factors[0], ref[k2] * factors[1], "o", ms=13, mfc="none", mec="k", mew=1.5,
                label="reference design", zorder=5)
        ax.plot(best[k1] * factors[0], best[k2] * factors[1], "D", ms=9, mfc="limegreen", mec="k",
                label="closest design meeting the target", zorder=5)


def _hatch(ax, xx, yy, mask, hatch, label):
    if mask.any():
        ax.contourf(xx, yy, mask.astype(float), levels=[0.5, 1.5], colors="none", hatches=[hatch])
        ax.contour(xx, yy, mask.astype(float), levels=[0.5], colors="k", linewidths=0.8)
        ax.plot([], [], " ", label=f"{hatch}: {label}")


def _choice_axis(res):
    """The axis (0 or 1) of a map whose key is a choice (numeric: False), or None."""
    from continuum.studies.design.study import numeric
    return next((a for a, v in enumerate(res["values"]) if not numeric(v)), None)


def _lines(ax, res, grid, label, log_y):
    """One line per choice of the map's choice axis: ``grid`` (the map's values, SI) against
    the other key, the paper's operating point starred."""
    c = _choice_axis(res)
    o = 1 - c
    key, values = res["keys"][o], res["values"][o]
    name, factor = display(key)
    x = np.asarray(values, dtype=float) * factor
    op = res["operating_point"]
    for j, choice in enumerate(res["values"][c]):
        y = grid[j, :] if c == 0 else grid[:, j]
        ax.plot(x, y, "o-", label=f"{res['keys'][c].split('.')[-1]} = {choice}")
        if op.get(res["keys"][c]) == choice and op.get(key) is not None and op[key] in values:
            ax.plot(op[key] * factor, y[list(values).index(op[key])], "*", ms=14, color="gold", mec="k",
                    zorder=5, label="the paper's operating point")
    ax.set_xlabel(name)
    ax.set_ylabel(label)
    if _log_spaced(values):
        ax.set_xscale("log")
    if log_y:
        ax.set_yscale("log")
    ax.legend(fontsize=7, loc="best", framealpha=0.85)


def plot_f_trans(res, path):
    """The F_trans map (module doc)."""
    from matplotlib.colors import LogNorm
    if _choice_axis(res) is not None:
        fig, ax = subplots(figsize=(7.0, 4.8))
        _lines(ax, res, _array(res["maps"]["f_trans"]) * 1e3, "F_trans [mN]", True)
        ax.set_title(f"F_trans, {res['model']} reduction ({res['scene']['name']})", fontsize=10)
        save(fig, path, dpi=120)
        return
    f = _array(res["maps"]["f_trans"]) * 1e3
    fig, ax = subplots(figsize=(7.5, 5.5))
    (xx, yy), factors = _axes(ax, res)
    ok = np.isfinite(f) & (f > 0)
    if ok.any():
        lo, hi = np.nanmin(f[ok]), np.nanmax(f[ok])
        levels = np.geomspace(lo, hi * (1 + 1e-9), 15) if hi > lo else [lo * 0.9, lo * 1.1]
        cs = ax.contourf(xx, yy, np.where(ok, f, np.nan), levels=levels, norm=LogNorm(), cmap="viridis")
        fig.colorbar(cs, ax=ax, label="F_trans [mN]", format="%.3g")
        decades = [10.0 ** k for k in range(math.floor(math.log10(lo)), math.ceil(math.log10(hi)) + 1)
                   if lo <= 10.0 ** k <= hi]
        if decades:
            cl = ax.contour(xx, yy, np.where(ok, f, np.nan), levels=decades, colors="w", linewidths=0.7)
            ax.clabel(cl, fmt=lambda v: f"{v:g} mN", fontsize=7)
    inv = res.get("inverse")
    if inv and inv.get("f_trans_min") and ok.any() and np.nanmin(f) < inv["f_trans_min"] * 1e3 < np.nanmax(f):
        ax.contour(xx, yy, np.where(ok, f, np.nan), levels=[inv["f_trans_min"] * 1e3], colors="r",
                   linewidths=2.0)
        ax.plot([], [], "r-", lw=2, label=f"target F_trans = {inv['f_trans_min'] * 1e3:g} mN")
    region = res.get("region")
    validated = _array(res["maps"]["validated"]) > 0
    what = (f"validated against the continuum ({region['normal_load'][0] * 1e3:g}-"
            f"{region['normal_load'][1] * 1e3:g} mN, {region['n_contacts'][0]:.0f}-"
            f"{region['n_contacts'][1]:.0f} contacts)") if region else "validated"
    _hatch(ax, xx, yy, validated, "//", what)
    _hatch(ax, xx, yy, ~(_array(res["maps"]["in_range"]) > 0), "xx", "outside the reduction's range")
    _marks(ax, res, factors)
    # "independent": the tethered model's name in a results.json written before the rename
    model = {"tethered": "tethered", "independent": "tethered", "halfspace": "half-space",
             "series": "series model"}[res["model"]]
    ax.set_title(f"F_trans, {model} reduction ({res['scene']['name']})", fontsize=10)
    ax.legend(fontsize=7, loc="best", framealpha=0.85)
    save(fig, path, dpi=120)


def plot_cof(res, path):
    """The COF maps, one panel per load and friction rule (module doc)."""
    loads = list(res["maps"]["cof"])
    if not loads:
        return None
    coating = res["scene"]["coating"]
    rule = coating.get("friction_rule", "per_bump")
    by_rule = res["maps"].get("cof_by_rule") or {rule: res["maps"]["cof"]}
    rules = [rule] + [r for r in by_rule if r != rule]
    n = len(loads)
    cols = min(n, 3)
    per_rule = math.ceil(n / cols)
    fig, axes = subplots(per_rule * len(rules), cols, figsize=(4.6 * cols, 3.9 * per_rule * len(rules)),
                         squeeze=False)
    mu = (coating["mu_low"], coating["mu_high"])
    lines = _choice_axis(res) is not None
    for r_i, r in enumerate(rules):
        block = list(axes[r_i * per_rule:(r_i + 1) * per_rule].flat)
        for ax, load in zip(block, loads):
            cof = _array(by_rule[r][load])
            title = (f"COF, {r.replace('_', ' ')} rule{' (scene)' if r == rule else ''}, "
                     f"F_N = {float(load) * 1e3:g} mN")
            if lines:
                _lines(ax, res, cof, "COF", False)
                ax.set_title(title, fontsize=9)
                continue
            (xx, yy), factors = _axes(ax, res)
            cs = ax.contourf(xx, yy, cof, levels=np.linspace(min(mu), max(mu), 11), cmap="magma_r",
                             extend="both")
            fig.colorbar(cs, ax=ax, label="COF")
            _marks(ax, res, factors)
            ax.set_title(title, fontsize=9)
        for ax in block[n:]:
            ax.axis("off")
    save(fig, path)
    return path


def plot_all(res, out_dir):
    """Every map of a design study into out_dir; returns the paths written."""
    out = [Path(out_dir) / "design_f_trans.png"]
    plot_f_trans(res, out[0])
    cof = plot_cof(res, Path(out_dir) / "design_cof.png")
    return out + ([cof] if cof else [])


def plot_inverse(res, out_dir):
    """Without a map: the inverse design's grid of two free keys as the F_trans map
    (design_inverse.png); other numbers of free keys have no map. Returns the paths."""
    inv = res["inverse"]
    keys = inv["free"]
    if len(keys) != 2:
        return []
    values = [sorted({g[k] for g in inv["grid"]}) for k in keys]
    pos = [{v: i for i, v in enumerate(vals)} for vals in values]

    def grid(key):
        arr = [[None] * len(values[1]) for _ in values[0]]
        for g in inv["grid"]:
            arr[pos[0][g[keys[0]]]][pos[1][g[keys[1]]]] = g[key]
        return arr

    maps = {k: grid(k) for k in ("f_trans", "in_range", "validated")}
    path = Path(out_dir) / "design_inverse.png"
    plot_f_trans(dict(res, keys=keys, values=values, maps=maps), path)
    return [path]


def tables(doc: Doc, path: Path, data: dict) -> None:
    """The map's ranges and exponents, the inverse design, the continuum check (a map's
    cells are in its plots; the tables summarise)."""
    if data.get("maps"):
        f = [v for row in data["maps"]["f_trans"] for v in row if v is not None]
        doc.heading("Map", 3)
        doc.table(("key", "from", "to", "values", "paper's value"),
                  [(k, fmt(v[0]), fmt(v[-1]), len(v), fmt(data["operating_point"].get(k)))
                   for k, v in zip(data["keys"], data["values"])])
        doc.para(f"{len(data['f_trans'])} cells with the {data['model']} reduction; F_trans "
                 + (f"{fmt(min(f))} to {fmt(max(f))} N" if f else "none in range")
                 + f" ({len(data['f_trans']) - len(f)} cells without one); "
                 f"{sum(v for row in data['maps']['validated'] for v in row)} cells in the validated "
                 f"region; {data.get('failed', 0)} failed solves.")
        doc.heading("Exponents of F_trans", 3)
        doc.table(("key", "fit", "local median", "at the operating point", "S limit", "O limit"),
                  [(k, fmt(e.get("fit")), fmt(e["median"]), fmt(e["at_operating_point"]),
                    fmt(e["spring_limit"]), fmt(e["overlap_limit"]))
                   for k, e in data.get("exponents", {}).items()])
    inv = data.get("inverse")
    if inv:
        doc.heading("Inverse design", 3)
        doc.para(f"target {target_text(inv)}; free: "
                 + ", ".join(f"{k} in [{fmt(b[0])}, {fmt(b[1])}]" for k, b in inv["bounds"].items())
                 + f"; {len(inv['feasible'])} of {len(inv['grid'])} grid designs feasible.")
        if inv.get("by_choice"):
            doc.para("per choice: " + "; ".join(
                ", ".join(f"{k.split('.')[-1]} = {c}" for k, c in r["choice"].items())
                + (f": distance {fmt(r['distance'])}, F_trans {fmt(r['f_trans'])} N" if r["feasible_design"]
                   else ": no feasible design") for r in inv["by_choice"])
                + (f"; the closest: {', '.join(f'{k} = {c}' for k, c in inv['choice'].items())}"
                   if inv.get("choice") else "; none feasible"))
        if inv.get("design") is None:
            doc.para(inv.get("note", "no design"))
        else:
            doc.table(("key", "reference", "design", "change"),
                      [(k, fmt(inv["reference"][k]), fmt(v), f"{inv['relative_change'][k]:+.1%}")
                       for k, v in inv["design"].items()])
            cof = (f"; COF at {fmt(inv['cof_load'])} N ({inv['friction_rule'].replace('_', ' ')} rule) "
                   f"{fmt(inv.get('design_cof'))} (reference {fmt(inv.get('reference_cof'))})"
                   if inv.get("cof_max") is not None else "")
            doc.para(f"F_trans of the design {fmt(inv['design_f_trans'].get('value'))} N "
                     f"(reference {fmt(inv.get('reference_f_trans'))} N){cof}; {inv['method']}; "
                     f"{inv['evaluations']} solves (F_trans searches and load points).")
    chk = data.get("check")
    if chk:
        doc.heading("Continuum check of the design", 3)
        doc.table(("load [N]", "method", "continuum P_max [GPa]", "reduction P_max [GPa]",
                   "continuum / P_crit", "continuum F_trans estimate [N]", "how"),
                  [(fmt(chk["load"]), chk.get("method"), fmt(chk["continuum_pmax"] * 1e-9),
                    fmt(chk["reduction_pmax"] * 1e-9), fmt(chk["continuum_over_p_crit"]),
                    fmt(chk["continuum_f_trans_estimate"]), chk["estimate"])])


def target_text(inv: dict) -> str:
    """An inverse design's targets as text: 'F_trans >= 1 N and COF <= 0.05 at 0.03 N'."""
    parts = ([f"F_trans >= {fmt(inv['f_trans_min'])} N"] if inv.get("f_trans_min") is not None else []) + (
        [f"COF <= {fmt(inv['cof_max'])} at {fmt(inv['cof_load'])} N"] if inv.get("cof_max") is not None else [])
    return " and ".join(parts)


RENDERER = Renderer("Design map and inverse design (superlub design)", tables)
