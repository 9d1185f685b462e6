"""A `superlub dem` result: its PNG plots (matplotlib, off-screen) and its report section
(load points, F_trans per variant, a 3D view of the largest load's P_max map)."""
from __future__ import annotations

import functools
import subprocess
import sys
from pathlib import Path

import numpy as np

from dem_ref.analytic import series_model
from dem_ref.coating import switched
from dem_ref.contact import contact_constants
from dem_ref.hertz import peak_pressure

from .doc import Doc, Renderer
from .figure import friction_axes, save, subplots
from .pattern import plot_pattern
from .points import f_trans_table, points_table

# swept keys as people name them: (symbol, name, scale, unit)
KEYS = {"p_crit": ("P_crit", "critical pressure", 1e9, "GPa"),
        "bump_radius": ("R", "bump radius", 1e-6, "um"),
        "youngs_modulus": ("E", "Young's modulus", 1e9, "GPa"),
        "height_scatter": ("Dz", "height scatter", 1e-9, "nm"),
        "k_z": ("K_z", "tether stiffness", 1.0, "N/m"), "seed": ("seed", "seed", 1.0, ""),
        "radius_grading.to": ("R_o", "graded radius at its end", 1e-6, "um"),
        "radius_grading.over": ("L_R", "radius grading length", 1e-6, "um"),
        "height_grading.to": ("dz_o", "graded apex offset at its end", 1e-9, "nm"),
        "height_grading.over": ("L_h", "height grading length", 1e-6, "um")}


def _key(name):
    parts = name.split(".")
    last, table = parts[-1], ".".join(parts[-2:])
    return KEYS.get(table) or KEYS.get(last, (last, last, 1.0, ""))


def _label(params):
    keyed = [(_key(k), v) for k, v in (params or {}).items()]
    return ", ".join(f"{sym} = {v / scale:g} {unit}".strip() for (sym, _, scale, unit), v in keyed) or "scene"


def axis_label(key):
    """'critical pressure P_crit [GPa]' of a scene key."""
    sym, name, _scale, unit = _key(key)
    return f"{name} {sym}" + (f" [{unit}]" if unit else "")


def _groups(results, drop=()):
    """Points grouped by their swept parameters, leaving out the keys in ``drop``."""
    groups = {}
    for p in results["points"]:
        key = tuple(sorted((k, v) for k, v in p["params"].items() if k not in drop))
        groups.setdefault(key, []).append(p)
    return groups


def _scene_of(results, params):
    from continuum.scene import from_dict
    d = {k: v for k, v in results["scene"].items() if k not in ("sweep", "name")}
    return from_dict(d).replace(dict(params))


RULE_NAMES = {"pointwise": "pointwise", "per_bump": "per bump"}


def _rule_values(p, key, rule):
    """A point's ``key`` ("cof" or "friction_force") under ``rule``: its *_by_rule entry, or
    the point's own value when it has none (results written before the rules were both kept)."""
    by = p.get(f"{key}_by_rule")
    return by[rule] if by else (p[key] if rule == p.get("friction_rule", rule) else None)


def plot_cof(results, out):
    """COF and friction force against F_N under both friction rules (the scene's solid, the
    other dashed, same colour per variant); swept seeds become mean and spread (error bars)."""
    fig, (a1, a2) = subplots(1, 2, figsize=(10, 4))
    rule = results["scene"]["coating"].get("friction_rule", "per_bump")
    rules = [rule] + [r for r in RULE_NAMES if r != rule]
    for i, (params, pts) in enumerate(_groups(results, drop=("pattern.seed",)).items()):
        f = sorted({p["normal_load"] for p in pts})
        for r, fmt in zip(rules, ("o-", "s--")):
            for ax, key, scale in ((a1, "cof", 1.0), (a2, "friction_force", 1e3)):
                vals = [[v * scale for p in pts if p["normal_load"] == x
                         for v in [_rule_values(p, key, r)] if v is not None] for x in f]
                if not all(vals):
                    continue
                label = f"{_label(dict(params))}, {RULE_NAMES[r]}"
                ax.errorbar(np.asarray(f) * 1e3, [np.mean(v) for v in vals], yerr=[np.std(v) for v in vals],
                            fmt=fmt, ms=4, capsize=2, color=f"C{i % 10}", mfc="none" if r != rule else None,
                            label=label)
        if len(results["f_trans"]) <= 10:
            for ft in results["f_trans"]:
                if ft["value"] and all(ft["params"].get(k) == v for k, v in params):
                    a1.axvline(ft["value"] * 1e3, ls=":", color=f"C{i % 10}")
    friction_axes(a1, a2, cof_title=f"COF: {RULE_NAMES[rule]} rule (scene's) solid, the other dashed; "
                                    "dotted: F_trans")
    a1.title.set_fontsize(9)
    a1.legend(fontsize=7)
    save(fig, out / "cof_vs_load.png")


def plot_contacts(results, out):
    """N and mean P_max against F_N with the S (springs) and O (overlap) limits."""
    fig, (a1, a2) = subplots(1, 2, figsize=(10, 4))
    for i, (params, pts) in enumerate(_groups(results).items()):
        f = np.array([p["normal_load"] for p in pts])
        color = f"C{i}"
        a1.loglog(f * 1e3, [p["n_contacts"] for p in pts], "o", color=color, label=_label(dict(params)))
        a2.loglog(f * 1e3, [p["pmax_mean"] / 1e9 for p in pts], "o", color=color, label=_label(dict(params)))
        sc = _scene_of(results, params)
        c = contact_constants(sc.pattern, sc.material, sc.slider, sc.coating)
        s = series_model(sc.pattern, sc.tethers, sc.slider, c)
        ff = np.geomspace(f.min(), f.max(), 50)
        # the limit lines are the central (largest) contact's P_max
        a1.loglog(ff * 1e3, s.spring_n_contacts(ff), "--", color=color, lw=0.8)
        a1.loglog(ff * 1e3, s.overlap_n_contacts(ff), ":", color=color, lw=0.8)
        a2.loglog(ff * 1e3, peak_pressure(s.spring_fmax(ff), c.e_eff, c.r_eff) / 1e9, "--", color=color, lw=0.8)
        a2.loglog(ff * 1e3, peak_pressure(s.overlap_fmax(ff), c.e_eff, c.r_eff) / 1e9, ":", color=color, lw=0.8)
        a2.loglog(f * 1e3, [p["pmax_max"] / 1e9 for p in pts], "^", color=color, ms=4, mfc="none")
    a1.set(xlabel="normal load F_N [mN]", ylabel="bumps in contact N", title="N  (-- S limit, : O limit)")
    a2.set(xlabel="normal load F_N [mN]", ylabel="peak pressure P_max [GPa]",
           title="P_max: mean (o), max (^); lines S (--), O (:)")
    a1.legend(fontsize=7)
    save(fig, out / "contacts_vs_load.png")


def plot_pmax_map(results, out):
    """The P_max of every contact at the largest load of the first group."""
    p = next(iter(_groups(results).values()))[-1]
    arr = np.load(out / p["arrays"])
    sl = arr["slider"]
    fig, ax = subplots(figsize=(5.5, 4.5))
    x, y = (arr["site"][:, 0] - sl[0]) * 1e6, (arr["site"][:, 1] - sl[1]) * 1e6
    sc = ax.scatter(x, y, c=arr["pmax"] / 1e9, s=12, cmap="viridis")
    p_crit = _scene_of(results, p["params"]).coating.p_crit
    failed = switched(arr["pmax"], p_crit)
    ax.scatter(x[failed], y[failed], s=30, facecolors="none", edgecolors="r", lw=0.6,
               label=f"P_max >= P_crit ({p_crit / 1e9:g} GPa)")
    fig.colorbar(sc, label="P_max [GPa]")
    ax.set(aspect="equal", xlabel="x [um]", ylabel="y [um]",
           title=f"P_max map, F_N = {p['normal_load'] * 1e3:g} mN, {_label(p['params'])}")
    if failed.any():
        ax.legend(fontsize=7, loc="upper right")
    save(fig, out / "pmax_map.png")


def plot_f_trans(results, out):
    """F_trans against each swept parameter, with the fitted power-law exponent.

    Without a sweep there is nothing to plot (F_trans is one number, in results.json and
    the report's table): no file is written, and a stale one is removed.
    """
    fts = [ft for ft in results["f_trans"] if ft["value"]]
    keys = sorted({k for ft in fts for k in ft["params"]})
    if not keys or len(fts) < 2:
        (Path(out) / "f_trans.png").unlink(missing_ok=True)
        return
    fig, ax = subplots(figsize=(5.5, 4))
    key, others = keys[0], keys[1:]
    scale = _key(key)[2]
    series = {}
    for ft in fts:
        series.setdefault(tuple((k, ft["params"][k]) for k in others), []).append(
            (ft["params"][key] / scale, ft["value"] * 1e3))
    for i, (rest, xy) in enumerate(series.items()):
        xy = np.array(sorted(xy))
        lab = _label(dict(rest)) if rest else ""
        if len(xy) >= 2 and np.all(xy[:, 0] > 0):
            slope = np.polyfit(np.log(xy[:, 0]), np.log(xy[:, 1]), 1)[0]
            lab = f"{lab} slope {slope:.2f}".strip()
        ax.loglog(xy[:, 0], xy[:, 1], "o-", color=f"C{i}", label=lab)
    ax.set(xlabel=axis_label(key), ylabel="transition load F_trans [mN]", title="transition load")
    ax.legend(fontsize=7)
    save(fig, out / "f_trans.png")


def plot_all(results, out):
    """Every plot of a results dict into out/ (failed points, which carry ``error``, left out)."""
    from continuum.results import ok_points
    out = Path(out)
    results = dict(results, points=ok_points(results))
    if not results["points"]:
        return
    for plot in (plot_cof, plot_contacts, plot_pmax_map, plot_f_trans, plot_trace, plot_pattern_at_f_trans):
        plot(results, out)


def plot_pattern_at_f_trans(results, out):
    """pattern.png (report/pattern.py): the first variant with an F_trans, its bumps coloured by
    radius and its contact at F_trans; none (a stale one removed) without an F_trans."""
    ft = next((f for f in results.get("f_trans", []) if f.get("value")), None)
    if ft is None:
        (Path(out) / "pattern.png").unlink(missing_ok=True)
        return
    sc = _scene_of(results, ft["params"])
    plot_pattern(sc, ft["value"], Path(out) / "pattern.png",
                 f"the pattern, contact at F_trans = {ft['value'] * 1e3:.3g} mN, {_label(ft['params'])}")


def plot_trace(results, out):
    """spring_force.png: the dynamic protocol's pulling-spring force against time at each
    load (stored per point as ``trace``), its mean over the sliding phase (the friction
    force) dashed, the start of the pull dotted. Quasi-static results have no trace."""
    pts = [p for p in results["points"] if p.get("arrays")]
    traces = []
    for p in pts:
        with np.load(Path(out) / p["arrays"]) as a:
            if "trace" in a.files and len(a["trace"]):
                traces.append((p, a["trace"]))
    if not traces:
        (Path(out) / "spring_force.png").unlink(missing_ok=True)
        return
    t_eq = results["scene"]["dem"]["equilibration_time"] * 1e6
    fig, ax = subplots(figsize=(7, 4))
    for i, (p, tr) in enumerate(traces):
        ax.plot(tr[:, 0] * 1e6, tr[:, 1] * 1e3, color=f"C{i}", lw=0.8,
                label=f"F_N = {p['normal_load'] * 1e3:g} mN" + (f", {_label(p['params'])}" if p["params"] else ""))
        ax.axhline(p["friction_force"] * 1e3, color=f"C{i}", ls="--", lw=1,
                   label=f"mean over the pull: {p['friction_force'] * 1e3:.4g} mN (COF {p['cof']:.4f})")
    ax.axvline(t_eq, color="k", ls=":", lw=0.8, label="pull starts")
    ax.set(xlabel="time [us]", ylabel="pulling-spring force [mN]",
           title="dynamic protocol: the spring force the slider is pulled with")
    ax.legend(fontsize=7)
    save(fig, Path(out) / "spring_force.png")


PMAX_VIEW = "report_pmax_3d.png"


def pmax_view(directory: Path, data: dict) -> Path | None:
    """PMAX_VIEW of the largest load's contacts (continuum.report.views, own process: VTK
    next to dolfinx aborts), None without per-contact arrays or when it fails."""
    pts = [p for p in data.get("points", []) if p.get("arrays") and "error" not in p]
    if not pts:
        return None
    p = max(pts, key=lambda r: r["normal_load"])
    arrays = directory / p["arrays"]
    if not arrays.exists():
        return None
    out = directory / PMAX_VIEW
    proc = subprocess.run([sys.executable, "-m", "continuum.report.views", "pmax", str(arrays), str(out),
                           f"F_N = {p['normal_load']:g} N"], capture_output=True, text=True)
    return out if proc.returncode == 0 and out.exists() else None


@functools.cache
def pyvista_available() -> bool:
    """True when pyvista imports (the 3D view is left out without it)."""
    try:
        import pyvista  # noqa: F401
    except ImportError:
        return False
    return True


def tables(doc: Doc, path: Path, data: dict) -> None:
    """The load points, F_trans per variant and, with pyvista, the 3D P_max view."""
    points_table(doc, data)
    f_trans_table(doc, data)
    if pyvista_available():
        view = pmax_view(path.parent, data)
        if view is not None:
            doc.image(view, "P_max of every contact at the largest load, 3D (pyvista)")


RENDERER = Renderer("Reduction sweep (superlub dem)", tables, frozenset({PMAX_VIEW}))
