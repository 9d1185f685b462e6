"""The opening of a report: the verdict of each `superlub compare` result and the job's steps.

Where the compare ran --cross-check, first how its continuum agrees per bump with the other
continuum method (continuum.studies.cross_check: the dolfinx FE beside the boundary
elements), the sentence and its table, before the checks that use the continuum at every
load. For each reduction (tethered, half-space): the load range where every check passes, the
first load where one fails and which, its checks by quantity with their tolerances, and
F_trans of every model (the continuum's with its error bar, or where it lies when the loads
do not bracket it), then the reading sentence (continuum.studies.verdicts.reading) and the
two figures that show it: each model's error against load, COF and friction force
against load with F_trans marked.
"""
from __future__ import annotations

from pathlib import Path

from continuum.results import CHECK_NAMES, MODEL_NAMES, verdict_rows

VERDICT_FIGURES = {"compare_errors.png": "each reduction's difference to the continuum against "
                                         "load, tolerances dashed: where each holds",
                   "compare_friction.png": "COF and friction force against load for every model, "
                                           "F_trans dotted (the continuum's error bar shaded)"}


def _fmt(v, digits=4):
    return "-" if v is None else f"{v:.{digits}g}"


def _mn(f):
    return "-" if f is None else f"{f * 1e3:.4g} mN"


def _range(r):
    return "nowhere in the loads run" if r is None else f"{_mn(r[0])} to {_mn(r[1])}"


def verdict_section(doc, path, data, failed_steps=()):
    """The verdict of one compare result (module docstring)."""
    s = data.get("summary")
    doc.heading(f"Verdict: {data.get('scene', {}).get('name', '')} ({doc.rel(Path(path).parent)})")
    if s is None:
        doc.para("This compare result has no verdict summary (written by an older version): rerun "
                 "`superlub compare` on its scene (its solves are cached) for the verdict.")
        return
    for st in failed_steps:
        doc.para(f"FAILED: step {st['name']} exited with {st['returncode']}"
                 + (": this verdict is from an earlier run." if st["stale"] else "."))
    doc.para(s["reading"][0].upper() + s["reading"][1:])
    if data.get("cross_check"):
        cross_check_section(doc, data["cross_check"])
    doc.heading("Where each reduction holds", 3)
    doc.table(("reduction", "holds", "loads passing", "first failing load (what fails)"),
              [(MODEL_NAMES[m], _range(r["range"]), f"{r['loads_passed']} of {len(s['loads'])}",
                f"{_mn(r['fails_from'])} ({', '.join(CHECK_NAMES.get(q, q) for q in r['failed_at'])})"
                if r["fails_from"] is not None else "-") for m, r in s["reductions"].items()])
    doc.heading("The checks and their tolerances", 3)
    doc.table(("reduction", "check", "tolerance", "passed", "worst difference (at)", "why this tolerance"),
              [(MODEL_NAMES[m], CHECK_NAMES.get(c["quantity"], c["quantity"]), _share(c["quantity"], c["tolerance"]),
                f"{c['passed']} of {c['of']}", _worst(c), c["why"])
               for m, r in s["reductions"].items() for c in r["checks"]])
    _f_trans_table(doc, data)
    for name, caption in VERDICT_FIGURES.items():
        if (Path(path).parent / name).exists():
            doc.image(Path(path).parent / name, caption)


def _pct(v):
    return "-" if v is None else f"{v * 100:.3g} %"


def cross_check_section(doc, cross):
    """The continuum by two methods: the sentence, then per load the bumps in contact of
    each, the per-bump force and P_max differences (RMS and largest, of the largest), the
    largest P_max's difference, the wall times and the check."""
    doc.heading("The continuum by two methods, per bump", 3)
    doc.para(cross["sentence"])
    names = " / ".join((cross.get(k) or "-").split(" (")[0] for k in ("other_method", "method"))
    doc.table(("F_N", f"bumps in contact ({names})", "bumps compared", "force per bump: RMS",
               "force per bump: largest", "P_max per bump: RMS", "P_max per bump: largest", "largest P_max",
               f"time [s] ({names})", "check (force RMS)"),
              [(_mn(a["load"]), f"{a['n_contacts_other']:.0f} / {a['n_contacts']:.0f}", a["bumps_compared"],
                _pct(a["force_rms"]), _pct(a["force_max"]), _pct(a["pmax_rms"]), _pct(a["pmax_max"]),
                _pct(a["pmax_max_difference"]), f"{_fmt(a['wall_time_other'], 3)} / {_fmt(a['wall_time'], 3)}",
                f"{'pass' if a['passed'] else 'FAIL'} ({a['tolerance']:.0%})") for a in cross["loads"]])


def _share(quantity, v):
    """A difference or tolerance: absolute for the exponents, relative (in %) otherwise."""
    if v is None:
        return "-"
    return f"{v:.3g} (absolute)" if quantity.startswith("exponent") else f"{v * 100:.3g} %"


def _worst(c):
    """The worst difference and its load ("-" without one: its load is then None too)."""
    return _share(c["quantity"], c["worst"]) + (f" ({_mn(c['worst_load'])})" if c["worst_load"] is not None else "")


def _f_trans_table(doc, data):
    ft = data["f_trans"]
    p_crit = data.get("scene", {}).get("coating", {}).get("p_crit")
    doc.heading("Transition load F_trans" + (f" at P_crit = {p_crit / 1e9:g} GPa" if p_crit else ""), 3)
    rows = [(MODEL_NAMES[m], _mn(ft.get(m)) if ft.get(m) is not None else "none in range",
             "bisection to 1e-4 (relative)", "the reduction's own search over the lattice period")
            for m in ("tethered", "halfspace")]
    if ft.get("fe") is None:
        rows.append(("continuum", f"{ft.get('fe_note', '-')} (beyond the continuum's loads)", "-",
                     "no two continuum loads bracket P_crit"))
    else:
        parts = ft.get("fe_error_parts") or {}
        err = ft.get("fe_error")
        how = (f"log-log between {' and '.join(_mn(b) for b in ft.get('fe_bracket') or [])}; parts: P_max "
               f"{_fmt(parts.get('pmax'), 2)} over slope {_fmt(parts.get('slope'), 3)}, interpolation "
               f"{_fmt(parts.get('interpolation'), 2)}")
        rows.append(("continuum", _mn(ft["fe"]), f"+- {err:.1%} ({_mn(ft['fe'] * err)})" if err else
                     "unknown (no third load next to the bracket)", how))
    doc.table(("model", "F_trans", "error bar", "how"), rows)


def compare_rows(data):
    """(header, rows) of compare's side-by-side table: per load each model's bumps in
    contact, largest P_max, COF and contact radius, only the columns some row computed."""
    cols = [("n_contacts", "N", 1.0, "_origin"), ("pmax_max", "P_max [GPa]", 1e-9, "_origin"),
            ("cof", "COF", 1.0, ""), ("contact_radius", "a [um]", 1e6, "")]
    keys = [(f"{q}_{m}" + (origin if m != "fe" else ""), f"{title} {MODEL_NAMES[m]}", scale)
            for q, title, scale, origin in cols for m in ("tethered", "halfspace", "fe")]
    keys = [c for c in keys if any(r.get(c[0]) is not None for r in data["rows"])]
    header = ["F_N [mN]"] + [t for _, t, _ in keys]
    rows = [[_fmt(r["normal_load"] * 1e3)] + [_fmt(r[k] * s) if r.get(k) is not None else "-"
                                               for k, _, s in keys] for r in data["rows"]]
    return header, rows


# a check's values as shown: (scale, unit) by its quantity's first word
VALUE_UNITS = {"pmax_max": (1e-9, " GPa"), "F_trans": (1e3, " mN")}


def _value(quantity, v):
    if isinstance(v, str) or v is None:
        return v or "-"
    scale, unit = VALUE_UNITS.get(quantity.split(" ")[0], (1.0, ""))
    return _fmt(v * scale) + unit


def verdict_table(verdicts):
    """(header, rows) of every check: the reduction, the quantity, the load, both values, the
    difference, the tolerance (rows of an older results.json read by results.verdict_rows)."""
    return (("reduction", "check", "F_N [mN]", "reduction's value", "continuum", "difference", "tolerance",
             "verdict"),
            [(MODEL_NAMES[v["model"]], v["quantity"], _fmt(v["load"] * 1e3) if v.get("load") else "-",
              _value(v["quantity"], v.get("reduction")), _value(v["quantity"], v.get("continuum")),
              _share(v["quantity"], v.get("difference")), _share(v["quantity"], v.get("tolerance")),
              "pass" if v.get("passed") else "FAIL") for v in verdict_rows(verdicts)])


def step_records(root, found):
    """The job's steps (continuum.report.steps) with ``stale`` (True when a failed step's
    output directory holds a results.json older than the step's start) and ``dirs``."""
    from .steps import read
    out = []
    for st in read(root):
        st = dict(st, stale=False)
        if st.get("out"):
            d = Path(st["out"]).resolve()
            res = [f for f, _ in found if f.parent.resolve() == d]
            st["stale"] = bool(st["returncode"] and res and res[0].stat().st_mtime < st["started"])
            st["dir"] = d
        out.append(st)
    return out


def steps_section(doc, steps):
    """The steps of the job that made this directory, a failed one as FAILED with its log's end."""
    if not steps:
        return
    doc.heading("Steps of this run")
    doc.table(("step", "outcome", "time [s]", "command"),
              [(s["name"], "ok" if s["returncode"] == 0 else f"FAILED (exit {s['returncode']})",
                f"{s['seconds']:.0f}", s["command"]) for s in steps])
    for s in steps:
        if s["returncode"] != 0:
            log = Path(doc.root) / s["log"]
            tail = log.read_text(errors="replace").splitlines()[-15:] if log.exists() else ["(no log)"]
            doc.heading(f"Step {s['name']} FAILED: the end of its log ({s['log']})", 4)
            doc.code(tail)
