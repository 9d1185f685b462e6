"""superlub report: any results directory as one self-contained HTML page and a Markdown file.

The report walks DIR (and its subdirectories) for study outputs, each a JSON file with a
``kind``: ``results.json`` of ``superlub dem`` / ``fe`` / ``compare`` / ``refine``, and
``summary.json`` of ``superlub mesh``, ``work_precision.json`` of ``superlub speed``. It
opens with the verdict of every compare result and the steps of the job that wrote DIR
(continuum.report.verdict, DIR/steps.json: a failed step is shown as FAILED). Then each
study is a section: the scene's values that differ from the defaults (once per distinct
scene), its tables (only the columns a run computed: a continuum point that did not slide
has no COF), its PNG images (embedded in the HTML as data URIs, linked from the Markdown),
the command that reproduces it. Last the software versions and machine, every command,
and an appendix with every resolved scene. A 3D view of the P_max map of the largest load
is rendered off-screen with pyvista (own process) for reductions that kept their arrays.
"""
from __future__ import annotations

import base64
import html
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np

from continuum.results import atomic_write_text

POINT_COLUMNS = (("params", "variant", None), ("normal_load", "F_N [mN]", 1e3),
                 ("n_contacts", "N", 1.0), ("pmax_max", "P_max [GPa]", 1e-9),
                 ("pmax_mean", "mean P_max [GPa]", 1e-9), ("cof", "COF", 1.0),
                 ("contact_radius", "a [um]", 1e6), ("dofs", "DOFs", 1.0),
                 ("newton_iterations", "Newton its", 1.0), ("wall_time", "time [s]", 1.0))
TITLES = {"dem": "Reduction sweep (superlub dem)", "fe": "Continuum model (superlub fe)",
          "mesh": "Mesh (superlub mesh)", "compare": "Reduction against continuum (superlub compare)",
          "refine": "Mesh refinement (superlub refine)", "work_precision": "Speed against error",
          "transition": "The continuum's transition load (superlub transition)",
          "design": "Design map and inverse design (superlub design)"}


def find_results(root):
    """[(path, data)] of every study output under ``root``, sorted by path."""
    out = []
    for f in sorted(Path(root).rglob("*.json")):
        if f.name not in ("results.json", "summary.json", "work_precision.json") or "points" in f.parts:
            continue
        try:
            data = json.loads(f.read_text())
        except (OSError, json.JSONDecodeError):
            continue
        if isinstance(data, dict) and "kind" in data:
            out.append((f, data))
    # the runs a refine or compare study made (level-L/, fe/, ...) are shown by that study
    owners = [f.parent for f, d in out if d["kind"] in ("refine", "compare", "design")]
    return [(f, d) for f, d in out
            if not any(o != f.parent and o in f.parents for o in owners)]


class Doc:
    """Builds the HTML and the Markdown side by side."""

    def __init__(self, root):
        self.root = Path(root)
        self.html, self.md = [], []

    def heading(self, text, level=2):
        self.html.append(f"<h{level}>{html.escape(text)}</h{level}>")
        self.md.append("#" * level + " " + text + "\n")

    def para(self, text):
        self.html.append(f"<p>{html.escape(text)}</p>")
        self.md.append(text + "\n")

    def code(self, lines):
        self.html.append("<pre>" + html.escape("\n".join(lines)) + "</pre>")
        self.md.append("```\n" + "\n".join(lines) + "\n```\n")

    def table(self, header, rows):
        if not rows:
            return
        h = "".join(f"<th>{html.escape(str(c))}</th>" for c in header)
        body = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in r) + "</tr>"
                       for r in rows)
        self.html.append(f"<table><thead><tr>{h}</tr></thead><tbody>{body}</tbody></table>")
        lines = ["| " + " | ".join(str(c) for c in r) + " |" for r in (header, *rows)]
        self.md.extend([lines[0], "|" + "---|" * len(header), *lines[1:], ""])

    def image(self, path, caption):
        data = base64.b64encode(Path(path).read_bytes()).decode()
        self.html.append(f'<figure><img src="data:image/png;base64,{data}" alt="{html.escape(caption)}">'
                         f"<figcaption>{html.escape(caption)}</figcaption></figure>")
        self.md.append(f"![{caption}]({self.rel(path)})\n")

    def rel(self, path):
        """``path`` relative to the report's root, '/'-separated ('.' for the root)."""
        return Path(path).resolve().relative_to(self.root.resolve()).as_posix()

    def page(self, title):
        style = ("body{font-family:sans-serif;max-width:1100px;margin:auto;padding:1em}"
                 "table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #bbb;"
                 "padding:2px 6px;text-align:right}img{max-width:100%}pre{background:#f4f4f4;"
                 "padding:0.5em;overflow-x:auto}.fail{color:#b00}.pass{color:#070}")
        return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
                f"<title>{html.escape(title)}</title><style>{style}</style></head><body>"
                f"<h1>{html.escape(title)}</h1>" + "\n".join(self.html) + "</body></html>\n",
                f"# {title}\n\n" + "\n".join(self.md) + "\n")


def fmt(v):
    """A table cell: numbers to 4 significant digits, dicts as k=v."""
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.4g}"
    if isinstance(v, dict):
        return " ".join(f"{k.split('.')[-1]}={fmt(x)}" for k, x in v.items()) or "-"
    return str(v)


# how a scene value is shown: SI unit -> (scale, unit people use)
DISPLAY_UNITS = {"m": (1e6, "um"), "Pa": (1e-9, "GPa"), "N": (1e3, "mN"), "s": (1e6, "us")}


def _scene_value(sec, key, value):
    """A scene value in the units people use ('5 um', '2 GPa', '1, 2 mN')."""
    from continuum.scene.schema import SECTIONS, fields_of
    unit = fields_of(SECTIONS[sec]).get(key, {}).get("unit") if sec in SECTIONS else None
    scale, shown = DISPLAY_UNITS.get(unit, (1.0, unit or ""))
    if isinstance(value, (list, tuple)):
        return ", ".join(fmt(v * scale if isinstance(v, float) else v) for v in value) + f" {shown}".rstrip()
    if isinstance(value, float):
        return f"{fmt(value * scale)} {shown}".rstrip()
    return fmt(value)


def scene_changes(scene):
    """[(section, key, value, default)] of the scene's values that differ from the defaults
    (the paper's, docs/model.md section 1), formatted; a sweep as its own rows."""
    from continuum.scene import from_dict
    defaults = from_dict({}).to_dict()
    rows = []
    for sec, values in scene.items():
        if sec == "sweep":
            rows.extend(("[sweep]", k, ", ".join(fmt(x) for x in v), "-") for k, v in values.items())
        elif isinstance(values, dict) and sec in defaults:
            rows.extend((f"[{sec}]", k, _scene_value(sec, k, v), _scene_value(sec, k, defaults[sec].get(k)))
                        for k, v in values.items() if v != defaults[sec].get(k))
    return rows


def _scene_section(doc, scene):
    """The scene's values that differ from the defaults (the full scene: the appendix)."""
    doc.heading(f"Scene {scene.get('name', '')}: what differs from the defaults", 3)
    rows = scene_changes(scene)
    doc.table(("section", "key", "value", "default"), rows)       # nothing without rows
    if not rows:
        doc.para("The paper's defaults throughout.")


def _appendix(doc, scenes):
    """Every distinct resolved scene, every key, as the solver saw it (SI)."""
    if not scenes:
        return
    doc.heading("Appendix: the resolved scenes")
    for scene in scenes:
        doc.heading(f"Scene {scene.get('name', '')}", 3)
        doc.table(("section", "key", "value (SI)"), [(f"[{sec}]", k, fmt(v)) for sec, values in scene.items()
                                                     if isinstance(values, dict) for k, v in values.items()])


def computed(point, key):
    """True when ``point`` has a computed value for ``key``: present, not NaN, not an empty
    variant (an unswept scene). A continuum point's COF is None or NaN where it has none
    (a normal point of bodies that couple, beta != 0, continuum/bem/moduli.fe_coupling)."""
    v = point.get(key)
    return not (v is None or v == {} or (isinstance(v, float) and math.isnan(v)))


def _rule_columns(points):
    """The friction rules of the points' ``cof_by_rule``, the points' own rule first ([] without)."""
    by = next((p for p in points if "cof_by_rule" in p), None)
    if by is None:
        return []
    return sorted(by["cof_by_rule"], key=lambda r: r != by.get("friction_rule"))


def _points_table(doc, data):
    if data["kind"] == "design":              # a map's cells are in its plots; tables summarise
        return _design_section(doc, data)
    points = data.get("points")
    if not points:
        return
    doc.heading("Load points", 3)
    ok = [p for p in points if "error" not in p]
    cols = [(k, title, s) for k, title, s in POINT_COLUMNS if any(computed(p, k) for p in ok)]
    head = [c[1] for c in cols]
    rows = [[fmt(p[k] if s is None else p[k] * s) if computed(p, k) else "-" for k, _, s in cols] for p in ok]
    rules = _rule_columns(ok)
    if rules and "COF" in head:          # the COF under each friction rule, the scene's first
        at = head.index("COF")
        head[at:at + 1] = [f"COF, {r.replace('_', ' ')}" for r in rules]
        for row, p in zip(rows, ok):
            row[at:at + 1] = [fmt(p["cof_by_rule"][r]) if "cof_by_rule" in p else row[at] for r in rules]
    doc.table(head, rows)
    failed = [p for p in points if "error" in p]
    if failed:
        doc.heading("Failed solves", 4)
        doc.table(("variant", "F_N [mN]", "error"),
                  [(fmt(p.get("params")), fmt(p["normal_load"] * 1e3) if p.get("normal_load") else "-",
                    p["error"]) for p in failed])


def _study_section(doc, path, data, seen_scenes, pyvista_ok, steps=()):
    """One study: its heading (marked when its step failed), the scene's changes (once per
    distinct scene), its tables, its images, the command that reproduces it."""
    kind = data["kind"]
    doc.heading(f"{TITLES.get(kind, kind)}: {doc.rel(path.parent)}")
    for st in steps:
        doc.para(f"FAILED: step {st['name']} exited with {st['returncode']} in this run; "
                 + ("these results are from an earlier run." if st["stale"] else
                    "what it wrote before failing follows."))
    scene = data.get("scene")
    if isinstance(scene, dict):
        key = json.dumps(scene, sort_keys=True)
        if key not in seen_scenes:
            seen_scenes[key] = scene
            _scene_section(doc, scene)
    for table in TABLES:
        table(doc, data)
    _images(doc, path, data, pyvista_ok)
    if data.get("command"):
        doc.heading("Reproduce", 4)
        doc.code([data["command"]])


def _mesh_table(doc, data):
    if data["kind"] != "mesh":
        return
    doc.table(("nodes", "cells", "bumps", "symmetry", "min quality", "median quality",
               "smallest edge [m]", "largest edge [m]", "time [s]"),
              [[fmt(data.get(k)) for k in ("nodes", "cells", "bumps_meshed", "symmetry",
                                           "quality_min", "quality_median", "size_min",
                                           "size_max", "time")]])
    doc.table(("rule", "value"), [(k, fmt(v)) for k, v in data.get("rules", {}).items()])


def _f_trans_table(doc, data):
    ft = data.get("f_trans")
    if isinstance(ft, dict) or not ft or data["kind"] == "design":
        return                               # compare: in the verdict
    doc.heading("Transition load F_trans", 3)
    doc.table(("variant", "F_trans [mN]", "bracket [mN]"),
              [(fmt(r.get("params")), fmt(r["value"] * 1e3) if r.get("value") else "none in range",
                " - ".join(fmt(b * 1e3) for b in r.get("bracket") or []) or "-") for r in ft])


def _compare_tables(doc, data):
    if data["kind"] != "compare":
        return
    from .verdict import compare_rows, verdict_table
    doc.heading("Side by side", 3)
    doc.table(*compare_rows(data))
    doc.para("The reductions' N and P_max: slider over the bump at the origin, where the "
             "continuum's stands (what the checks compare); their COF and contact radius a: "
             "over the lattice period.")
    if data.get("friction"):
        _friction_table(doc, data["friction"])
    doc.heading("Every check", 3)
    doc.table(*verdict_table(data["verdicts"]))
    _calibration(doc, data)


def _calibration(doc, data):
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


def _convergence_table(doc, data):
    if not data.get("convergence"):
        return
    slid = any(computed(p, "cof") for p in data.get("points", []))
    doc.heading("Convergence", 3)
    doc.table(("quantity", "values (coarse to fine)", "observed order", "extrapolated",
               "GCI", "kind"),
              [(q, " ".join(fmt(x) for x in c["values"]), fmt(c["order"]),
                fmt(c["extrapolated"]), fmt(c["gci"]), c["kind"])
               for q, c in data["convergence"].items()
               if slid or q.split(" @")[0] not in ("cof", "friction_force")])


def _bump_forces_table(doc, data):
    if not data.get("bump_forces"):
        return
    doc.heading("Per-bump forces between levels", 3)
    doc.table(("F_N [N]", "levels", "bumps", "contacts", "max change / largest force", "RMS"),
              [(load, f"{st['levels'][0]} -> {st['levels'][1]}", st["bumps"],
                f"{st['contacts'][0]} -> {st['contacts'][1]}", fmt(st["max_change"]),
                fmt(st["rms_change"])) for load, steps in data["bump_forces"].items()
               for st in steps])


def _work_precision_table(doc, data):
    if not data.get("entries"):
        return
    doc.heading(f"Work and precision at F_N = {fmt(data.get('normal_load'))} N", 3)
    doc.table(("family", "setting", "time [s]", "errors", "largest", "reference"),
              [(e["family"], e["setting"], fmt(e["wall_time"]),
                fmt({k: v for k, v in e["errors"].items() if k != "worst"}),
                fmt(e["errors"]["worst"]), e["reference"]) for e in data["entries"]])


def _friction_only(doc, data):
    if data.get("friction") and data["kind"] != "compare":
        _friction_table(doc, data["friction"])


def _images(doc, path, data, pyvista_ok):
    """The study's PNGs (those the verdict showed left out), the figures the report draws
    itself (the FE's slide curves, the 3D view), the FE's field pictures."""
    from .verdict import VERDICT_FIGURES
    if data["kind"] == "fe":
        from .fe import plot_slide_curves
        plot_slide_curves(data, path.parent)
    if data["kind"] == "dem" and pyvista_ok:
        view = _pmax_view(path.parent, data)
        if view is not None:
            doc.image(view, "P_max of every contact at the largest load, 3D (pyvista)")
    skip = VERDICT_FIGURES if data["kind"] == "compare" else {}
    for png in sorted(path.parent.glob("*.png")):
        if png.name not in skip and png.name != "report_pmax_3d.png":
            doc.image(png, CAPTIONS.get(png.name, png.stem.replace("_", " ")))
    for p in data.get("points", []):
        for f in p.get("fields", []):
            if f.endswith(".png") and (path.parent / f).exists():
                doc.image(path.parent / f, f"deformed surface coloured by pressure, "
                                           f"F_N = {fmt(p.get('normal_load'))} N")


CAPTIONS = {
    "compare_maps.png": "per-bump force and peak pressure over the lattice: both reductions, the "
                        "continuum and their differences",
    "compare_forces.png": "per-bump force against distance from the contact centre",
    "compare_scaling.png": "bumps in contact and largest P_max against load, fitted slopes",
    "slide_curve.png": "the continuum's friction force against slide distance",
    "spring_force.png": "dynamic protocol: pulling-spring force against time",
    "cof_vs_load.png": "COF and friction force against load",
    "contacts_vs_load.png": "bumps in contact and P_max against load with the S and O limits",
    "pmax_map.png": "P_max of every contact at the largest load",
    "f_trans.png": "F_trans against the swept parameter, fitted power law",
}


def _design_section(doc, data):
    """superlub design: the map's ranges and exponents, the inverse design, the check."""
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


def target_text(inv):
    """An inverse design's targets as text: 'F_trans >= 1 N and COF <= 0.05 at 0.03 N'."""
    parts = ([f"F_trans >= {fmt(inv['f_trans_min'])} N"] if inv.get("f_trans_min") is not None else []) + (
        [f"COF <= {fmt(inv['cof_max'])} at {fmt(inv['cof_load'])} N"] if inv.get("cof_max") is not None else [])
    return " and ".join(parts)


def _transition_table(doc, data):
    """F_trans per slider position: both reductions' and the continuum's with its error bar."""
    if data["kind"] != "transition":
        return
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


def _rule_cells(rule):
    """A rule's COF and its band at P_max -/+ 1 %: two table cells."""
    return fmt(rule[0]), f"{fmt(rule[1])}..{fmt(rule[2])}"


def _friction_table(doc, rows):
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


TABLES = (_mesh_table, _points_table, _f_trans_table, _transition_table, _friction_only, _compare_tables,
          _convergence_table, _bump_forces_table, _work_precision_table)


def _pmax_view(directory, data):
    """report_pmax_3d.png of the largest load's contacts (continuum.report.views, own process)."""
    pts = [p for p in data.get("points", []) if p.get("arrays") and "error" not in p]
    if not pts:
        return None
    p = max(pts, key=lambda r: r["normal_load"])
    arrays = directory / p["arrays"]
    if not arrays.exists():
        return None
    out = directory / "report_pmax_3d.png"
    proc = subprocess.run([sys.executable, "-m", "continuum.report.views", "pmax", str(arrays), str(out),
                           f"F_N = {p['normal_load']:g} N"], capture_output=True, text=True)
    return out if proc.returncode == 0 and out.exists() else None


def build_report(root, title=None):
    """Write root/report.html and root/report.md (what they hold: the module docstring);
    returns their paths."""
    from .verdict import step_records, steps_section, verdict_section
    root = Path(root)
    found = find_results(root)
    steps = step_records(root, found)
    if not found and not steps:
        from dem_ref.errors import InputError
        raise InputError(f"{root}: no results.json or summary.json with a 'kind' below it; "
                         "run superlub dem / mesh / fe / compare / refine first")
    doc = Doc(root)
    failed = [st for st in steps if st["returncode"] != 0]
    for path, data in found:
        if data["kind"] == "compare":
            verdict_section(doc, path, data, _steps_of(failed, path))
    if failed and not any(d["kind"] == "compare" for _, d in found):
        doc.heading("Verdict")
        doc.para("No cross-check result: " + ", ".join(f"step {st['name']} FAILED" for st in failed) + ".")
    steps_section(doc, steps)
    seen, pyvista_ok = {}, _pyvista_ok()
    for path, data in found:
        _study_section(doc, path, data, seen, pyvista_ok, _steps_of(failed, path))
    _software(doc, found, root)
    _appendix(doc, list(seen.values()))
    page, md = doc.page(title or f"superlub report: {root.name}")
    atomic_write_text(root / "report.html", page)
    atomic_write_text(root / "report.md", md)
    return root / "report.html", root / "report.md"


def _steps_of(steps, path):
    """The steps whose --out directory is this study's."""
    return [st for st in steps if st.get("dir") == path.parent.resolve()]


def _pyvista_ok():
    try:
        import pyvista  # noqa: F401
    except ImportError:
        return False
    return True


def _software(doc, found, root):
    doc.heading("Software and machine")
    for key, header in (("versions", ("package", "version")), ("machine", ("machine", ""))):
        merged = {k: v for _, data in found for k, v in data.get(key, {}).items()}
        doc.table(header, sorted((k, fmt(v)) for k, v in merged.items()))
    doc.heading("Commands")
    doc.code([d["command"] for _, d in found if d.get("command")] + [f"superlub report {root}"])
