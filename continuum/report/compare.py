"""A `superlub compare` result (continuum.studies.compare) in the report: its figures (per-bump
forces against distance and as maps over the lattice, each reduction's error against load,
COF and friction force against load with F_trans, the scaling exponents; axes in mN, um,
GPa) and its section's tables (side by side, friction above F_trans, every check, K_z, speed
against error: continuum.report.compare_speed). Its verdict opens the report
(continuum.report.verdict)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from continuum.results import MODEL_NAMES, verdict_rows

from . import compare_speed
from .doc import Doc, Renderer, computed, fmt
from .figure import friction_axes, save, subplots
from .verdict import VERDICT_FIGURES, compare_rows, verdict_table


def plot(res, out_dir):
    """compare_forces.png (per-bump force against distance), compare_maps.png,
    compare_errors.png, compare_friction.png and compare_scaling.png."""
    out_dir = Path(out_dir)
    plot_maps(res, out_dir / "compare_maps.png")
    plot_friction(res, out_dir / "compare_friction.png")
    loads = sorted({f["load"] for f in res["forces"] if "r" in f})
    if loads:
        fig, axes = subplots(1, len(loads), figsize=(4.2 * len(loads), 3.6), squeeze=False)
        for ax, load in zip(axes[0], loads):
            for i, f in enumerate(x for x in res["forces"] if x["load"] == load and "r" in x):
                r = np.asarray(f["r"]) * 1e6
                if i == 0:
                    ax.plot(r, np.asarray(f["continuum"]) * 1e3, "ks", ms=4, label="continuum")
                ax.plot(r, np.asarray(f["reduction"]) * 1e3, "o", mfc="none", color=f"C{i}",
                        label=f"{MODEL_NAMES[f['model']]} ({f['mismatch']:.1%} RMS)")
            ax.set(xlabel="distance from the contact centre [um]", ylabel="bump force [mN]",
                   title=f"F_N = {load * 1e3:g} mN")
            ax.legend(fontsize=7)
        save(fig, out_dir / "compare_forces.png")
    plot_errors(res, out_dir / "compare_errors.png")
    rows = res["rows"]
    fig, axes = subplots(1, 2, figsize=(9, 3.8))
    for ax, q, scale, unit in ((axes[0], "n_contacts", 1.0, "N (bumps in contact)"),
                               (axes[1], "pmax_max", 1e-9, "largest P_max [GPa]")):
        for i, m in enumerate(MODEL_NAMES):
            pts = [(r["normal_load"], r[f"{q}_{m}"]) for r in rows if r.get(f"{q}_{m}")]
            if pts:
                x, y = zip(*pts)
                s = res["exponents"][q][m]
                ax.loglog(np.asarray(x) * 1e3, np.asarray(y) * scale, "o-", color=f"C{i}",
                          label=f"{MODEL_NAMES[m]}: slope {s:.3f}")
        ax.set(xlabel="normal load F_N [mN]", ylabel=unit,
               title=f"S limit {res['exponents'][q]['S']:.3f}, O limit {res['exponents'][q]['O']:.3f}")
        ax.legend(fontsize=7)
    save(fig, out_dir / "compare_scaling.png")


ERROR_PANELS = (("n_contacts", "bumps in contact: |dN| / N"),
                ("forces", "per-bump forces: RMS / largest"),
                ("pmax_max", "largest P_max: |dP| / P"))


def plot_errors(res, path):
    """Each reduction's error against the continuum over the load, one panel per checked
    quantity, its tolerance dashed: where a reduction holds, at a glance."""
    fig, axes = subplots(1, len(ERROR_PANELS), figsize=(4.0 * len(ERROR_PANELS), 3.4))
    verdicts = verdict_rows(res["verdicts"])
    tolerances = {v["quantity"]: v["tolerance"] for v in verdicts if v["model"] == "tethered"}
    for ax, (q, title) in zip(axes, ERROR_PANELS):
        tol = tolerances.get(q)
        for i, m in enumerate(("tethered", "halfspace")):
            pts = sorted((v["load"], v["difference"]) for v in verdicts
                         if v["quantity"] == q and v["model"] == m and v["difference"] is not None)
            if pts:
                x, y = zip(*pts)
                ax.loglog(np.asarray(x) * 1e3, np.maximum(y, 1e-5), "o-", color=f"C{i}", label=MODEL_NAMES[m])
        if tol is not None:
            ax.axhline(tol, ls="--", color="k", lw=0.8, label=f"tolerance {tol:.0%}")
        ax.set(xlabel="normal load F_N [mN]", ylabel="difference to the continuum", title=title)
        ax.legend(fontsize=7)
    save(fig, path)


DIFF = " - "          # a difference panel's title: "tethered - continuum"
MAP_ROWS = (("force", "bump force [uN]", 1e6), ("pmax", "P_max [GPa]", 1e-9))


def map_load(res):
    """The load [N] the maps show: the largest at which both reductions have per-bump data."""
    loads = [f["load"] for f in res["forces"] if "x" in f]
    both = [f for f in set(loads) if loads.count(f) == 2]
    return max(both or loads, default=None)


def _map_values(entries, quantity):
    """{panel title: per-bump values} of one quantity at one load: the tethered, half-space
    and continuum values, and each reduction minus the continuum."""
    red, con = {"force": ("reduction", "continuum"), "pmax": ("pmax_reduction", "pmax_continuum")}[quantity]
    panels = {MODEL_NAMES[e["model"]]: np.asarray(e[red]) for e in entries}
    cont = panels["continuum"] = np.asarray(entries[0][con])
    return dict(panels, **{f"{MODEL_NAMES[e['model']]}{DIFF}continuum": np.asarray(e[red]) - cont for e in entries})


def plot_maps(res, path):
    """Per-bump maps over the lattice at ``map_load``: force and P_max of the tethered and
    half-space reductions and the continuum (one colour scale per row), and each reduction
    minus the continuum (diverging, symmetric). Each bump is a disc of 0.45 pitch at its
    site (grey: no contact), over the bumps the continuum solved, zoomed to the touching ones."""
    load = map_load(res)
    entries = [f for f in res["forces"] if f["load"] == load and "x" in f]
    if not entries:
        return
    from matplotlib import colormaps
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle
    x, y = np.asarray(entries[0]["x"]) * 1e6, np.asarray(entries[0]["y"]) * 1e6
    pitch = res["scene"]["pattern"]["pitch"] * 1e6
    touching = np.asarray(entries[0]["continuum"]) > 0
    reach = float(np.max(np.hypot(x[touching], y[touching]), initial=0.0)) + 1.5 * pitch
    show = np.hypot(x, y) <= reach
    titles = list(_map_values(entries, "force"))
    fig, axes = subplots(2, len(titles), figsize=(3.3 * len(titles), 6.4), squeeze=False)
    for row, (q, label, scale) in zip(axes, MAP_ROWS):
        panels = _map_values(entries, q)
        top = max(float(np.max(v[show], initial=0.0)) for k, v in panels.items() if DIFF not in k)
        diff = max((float(np.max(np.abs(v[show]), initial=0.0)) for k, v in panels.items() if DIFF in k),
                   default=0.0) or 1.0
        for ax, (title, v) in zip(row, panels.items()):
            signed = DIFF in title
            cmap = colormaps["RdBu_r" if signed else "viridis"].with_extremes(bad="0.9")
            discs = PatchCollection([Circle((a, b), 0.45 * pitch) for a, b in zip(x[show], y[show])],
                                    cmap=cmap, edgecolor="0.6", lw=0.3)
            vals = v[show] * scale
            discs.set_array(vals if signed else np.ma.masked_equal(vals, 0.0))
            discs.set_clim(*((-diff * scale, diff * scale) if signed else (0.0, top * scale)))
            ax.add_collection(discs)
            ax.set(xlim=(-reach, reach), ylim=(-reach, reach), aspect="equal", title=title,
                   xlabel="x [um]", ylabel="y [um]" if ax is row[0] else None)
            fig.colorbar(discs, ax=ax, shrink=0.75, label=label if ax is row[0] or signed else None)
    fig.suptitle(f"per-bump force and peak pressure at F_N = {load * 1e3:g} mN "
                 "(slider over the bump at the origin)")
    save(fig, path)


def _cof_series(res):
    """[(label, loads [N], COF, style)] of every model that has a COF: the reductions' (over
    the lattice period), the continuum's own sliding COF where it slid, both switch rules on
    the continuum's contacts where compare ran --friction."""
    rows = res["rows"]
    out = []
    for i, m in enumerate(MODEL_NAMES):
        pts = [(r["normal_load"], r[f"cof_{m}"]) for r in rows if r.get(f"cof_{m}") is not None]
        if pts:
            label = MODEL_NAMES[m] + (" (sliding)" if m == "fe" else ", lattice-period mean")
            out.append((label, *zip(*pts), f"C{i}o-"))
    fr = res.get("friction") or []
    for rule, style in (("per_bump", "C2s--"), ("pointwise", "C3^--")):
        pts = [(r["load"], r["rules"][rule][0]) for r in fr]
        if pts:
            out.append((f"continuum contacts, {rule.replace('_', '-')} rule", *zip(*pts), style))
    return out


def plot_friction(res, path):
    """COF and friction force against F_N for every model on one pair of axes, each
    model's F_trans a vertical line (the continuum's with its error band)."""
    series = _cof_series(res)
    if not series:
        return
    fig, (a1, a2) = subplots(1, 2, figsize=(10.5, 4))
    for label, f, cof, style in series:
        f = np.asarray(f)
        a1.plot(f * 1e3, cof, style, ms=5, label=label)
        a2.plot(f * 1e3, np.asarray(cof) * f * 1e3, style, ms=5, label=label)
    ft = res["f_trans"]
    for i, m in enumerate(MODEL_NAMES):
        v = ft.get(m)
        if v is None:
            continue
        for ax in (a1, a2):
            ax.axvline(v * 1e3, color=f"C{i}", ls=":", lw=1.2, label=f"F_trans {MODEL_NAMES[m]} {v * 1e3:.3g} mN"
                       if ax is a1 else None)
            if m == "fe" and ft.get("fe_range"):
                ax.axvspan(ft["fe_range"][0] * 1e3, ft["fe_range"][1] * 1e3, color=f"C{i}", alpha=0.15)
    friction_axes(a1, a2)
    a1.legend(fontsize=7)
    save(fig, path)


def tables(doc: Doc, path: Path, data: dict) -> None:
    """Side by side, the friction rows (when compare ran them), every check, K_z, speed
    against error (its figure drawn into the result's directory)."""
    doc.heading("Side by side", 3)
    doc.table(*compare_rows(data))
    doc.para("The reductions' N and P_max: slider over the bump at the origin, where the "
             "continuum's stands (what the checks compare); their COF and contact radius a: "
             "over the lattice period.")
    if data.get("friction"):
        friction_table(doc, data["friction"])
    doc.heading("Every check", 3)
    doc.table(*verdict_table(data["verdicts"]))
    calibration_table(doc, data)
    compare_speed.section(doc, path, data)


def calibration_table(doc: Doc, data: dict) -> None:
    """K_z: the scene's, the single-bump continuum's (when it ran), the fitted one; the
    neighbours' share of each bump's substrate deflection (needs the single-bump K_z)."""
    cal = data.get("calibration") or {}
    cols = [(k, title) for k, title in (("k_z_scene", "scene K_z [N/m]"),
                                        ("k_z_single_bump", "single-bump K_z [N/m]"),
                                        ("k_z_fit", "fitted K_z [N/m]"), ("fit_cost", "fit cost"))
            if computed(cal, k)]
    share = [r for r in data.get("neighbour_share", []) if computed(r, "median")]
    if not (cols or share or cal.get("single_bump_note")):
        return
    doc.heading("Tether stiffness K_z and the neighbours' share", 3)
    if cols:
        doc.table([t for _, t in cols], [[fmt(cal[k]) for k, _ in cols]])
    if cal.get("single_bump_note"):
        doc.para(cal["single_bump_note"] + ".")
    if share:
        doc.table(("F_N [mN]", "neighbours' share of the substrate deflection: median", "max"),
                  [(fmt(r["load"] * 1e3), fmt(r["median"]), fmt(r["max"])) for r in share])


def _rule_cells(rule):
    """A rule's COF and its band at P_max -/+ 1 %: two table cells."""
    return fmt(rule[0]), f"{fmt(rule[1])}..{fmt(rule[2])}"


def friction_table(doc: Doc, rows: list[dict]) -> None:
    """compare's friction rows: the continuum's COF under the scene's rule (and what coupling
    it is), both rules on its contacts, the reductions' COF under both rules with the slider
    where the continuum's stands."""
    rule = rows[0]["rule"] if rows else "pointwise"
    other = "per_bump" if rule == "pointwise" else "pointwise"

    def name(r):
        return r.replace("_", " ")
    doc.heading("Friction above F_trans: the rules against the continuum", 3)
    doc.para(f"The scene's rule is {name(rule)}. The continuum's COF is for the scene's bodies "
             "(its coupling below; error: the change of the apex refinement when halved); "
             "beside it both rules applied to its own contacts (each with every P_max 1 % lower .. "
             "1 % higher) and both reductions' COF under both rules, slider at the continuum's position.")
    doc.table(("F_N [mN]", f"continuum ({name(rule)})", "error", "per-bump rule on its contacts",
               "P_max -/+1 %", "pointwise rule on its contacts", "P_max -/+1 %",
               f"tethered ({name(rule)} / {name(other)})", f"half-space ({name(rule)} / {name(other)})",
               "switched / contacts", "within 1 % of P_crit"),
              [(fmt(r["load"] * 1e3), fmt(r["cof"]),
                f"{r['cof_error']:.1%}" if r.get("cof_error") is not None else "-",
                *_rule_cells(r["rules"]["per_bump"]), *_rule_cells(r["rules"]["pointwise"]),
                *(f"{fmt(r['reductions'][m][rule]['cof_at_position'])} / "
                  f"{fmt(r['reductions'][m][other]['cof_at_position'])}" for m in ("tethered", "halfspace")),
                f"{r['switched']} / {r['contacts']}", r["knife_edge"]) for r in rows])
    couplings = sorted({r["coupling"] for r in rows if r.get("coupling")})
    if couplings:
        doc.para("Continuum coupling: " + "; ".join(couplings) + ".")


RENDERER = Renderer("Reduction against continuum (superlub compare)", tables,
                    frozenset(VERDICT_FIGURES) | {compare_speed.FIGURE})
