"""The tables every load-point study shows (superlub dem, fe, refine): its load points, under
both friction rules where the points have them, its failed solves, and a reduction sweep's
F_trans per variant."""
from __future__ import annotations

from .doc import Doc, computed, fmt

POINT_COLUMNS = (("params", "variant", None), ("normal_load", "F_N [mN]", 1e3),
                 ("n_contacts", "N", 1.0), ("pmax_max", "P_max [GPa]", 1e-9),
                 ("pmax_mean", "mean P_max [GPa]", 1e-9), ("cof", "COF", 1.0),
                 ("contact_radius", "a [um]", 1e6), ("dofs", "DOFs", 1.0),
                 ("newton_iterations", "Newton its", 1.0), ("wall_time", "time [s]", 1.0))


def _rule_columns(points):
    """The friction rules of the points' ``cof_by_rule``, the points' own rule first ([] without)."""
    by = next((p for p in points if "cof_by_rule" in p), None)
    if by is None:
        return []
    return sorted(by["cof_by_rule"], key=lambda r: r != by.get("friction_rule"))


def points_table(doc: Doc, data: dict) -> None:
    """"Load points": only the columns some point computed, the COF once per friction rule;
    then "Failed solves" with each failed point's error (nothing without points)."""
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


def f_trans_table(doc: Doc, data: dict) -> None:
    """"Transition load F_trans" per variant of a reduction sweep's ``f_trans`` list
    (nothing without one)."""
    ft = data.get("f_trans")
    if isinstance(ft, dict) or not ft:
        return
    doc.heading("Transition load F_trans", 3)
    doc.table(("variant", "F_trans [mN]", "bracket [mN]"),
              [(fmt(r.get("params")), fmt(r["value"] * 1e3) if r.get("value") else "none in range",
                " - ".join(fmt(b * 1e3) for b in r.get("bracket") or []) or "-") for r in ft])
