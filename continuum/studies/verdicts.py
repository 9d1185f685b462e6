"""The checks of superlub compare and their verdict: is a reduction the continuum's equal here?

A check is one row: the reduction it judges (``model``, "tethered" or "halfspace"), the bare
``quantity`` ("n_contacts", "pmax_max", "cof", "forces", "F_trans", "exponent of ..."), the
load [N] (None for the exponents and F_trans), both values, their difference (relative
unless stated) against the tolerance of TOLERANCES (with its reason), pass or fail.
From the rows: the load range in which each reduction holds (holding_range: the longest
unbroken run of loads where all its checks pass) and the summary a report opens with
(verdict_summary), its one sentence of reading included.

The reading sentence is produced here, not in continuum/report/: it is part of the
results.json that compare writes (``summary.reading``), read by the API and the command
line without the report layer, so it is data of the result; report/verdict.py only lays it
out.
"""
from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from continuum.results import CHECK_NAMES, MODEL_NAMES

# relative tolerances of the verdicts, and why
TOLERANCES = {
    "n_contacts": (0.05, "bumps in contact: 5 %, and at least one bump"),
    "pmax_max": (0.03, "F_trans ~ P_max^(1/s), s ~ 0.12-0.17: 3 % in P_max is 18-25 % in F_trans"),
    "cof": (0.03, "COF under the scene's friction rule, slider over the continuum's position: 3 %, "
                  "the accuracy a design above F_trans is judged by (below it every model gives mu1)"),
    "forces": (0.02, "per-bump forces: RMS difference within 2 % of the largest continuum force "
                     "(the continuum's own level 0 -> 1 change is 0.4 % RMS)"),
    "f_trans": (0.25, "3 % in P_max at the switch (the P_max tolerance) over the slope s ~ 0.12-0.17"),
    "exponent": (0.05, "fitted exponents: absolute 0.05 (the S and O limits differ by 0.1)"),
}
REDUCTIONS = ("tethered", "halfspace")


def verdict(quantity: str, reduction: float | None, continuum: float | None, tol_key: str | None = None,
            load: float | None = None, absolute: bool = False, floor: float = 0.0,
            model: str = "tethered") -> dict:
    """One verdict row of reduction ``model``: difference (relative unless ``absolute``)
    against its tolerance; ``floor`` an absolute slack (in the quantity's unit)."""
    tol, why = TOLERANCES[tol_key or quantity]
    row = dict(quantity=quantity, model=model, load=load, reduction=reduction, continuum=continuum)
    if reduction is None or continuum is None or not all(
            math.isfinite(v) for v in (reduction, continuum)):
        return dict(row, difference=None, tolerance=tol, passed=False, why=why + " (value missing)")
    if absolute:
        diff = abs(reduction - continuum)
    else:
        diff = abs(reduction - continuum) / max(abs(continuum), 1e-300)
        tol = max(tol, floor / max(abs(continuum), 1e-300))
    return dict(row, difference=diff, tolerance=tol, passed=bool(diff <= tol), why=why)


def f_trans_verdict(reduction: float | None, continuum: float | None, note: str, loads: Sequence[float],
                    model: str = "tethered") -> dict:
    """F_trans check; when the continuum's lies outside its loads, agree on the side."""
    row = verdict("F_trans", reduction, continuum, tol_key="f_trans", model=model)
    if continuum is not None or not loads:
        return row
    above = note.startswith("above")
    passed = (reduction is None or reduction > max(loads)) if above else (
        reduction is not None and reduction < min(loads))
    return dict(row, continuum=note, passed=bool(passed), why=TOLERANCES["f_trans"][1]
                + f"; the continuum's F_trans is {note}: the reduction's must be too")


def holding_range(holds: Iterable[tuple[float, bool]]) -> list[float] | None:
    """[lowest, highest] load [N] of the longest unbroken run of passing loads in
    ``holds`` [(load, passed)] (the lowest such run on a tie), or None when none passes: a
    reduction that fails at 10 mN and passes again at 30 mN holds up to 5 mN, not to 30."""
    best: list[float] | None = None
    run: list[float] = []
    for f, ok in sorted(holds) + [(math.inf, False)]:
        if ok:
            run.append(f)
            continue
        if run and (best is None or len(run) > len(best)):
            best = run
        run = []
    return [best[0], best[-1]] if best else None


def verdict_summary(res: Mapping[str, Any]) -> dict:
    """The verdict a report opens with: per reduction the load range [N] where it holds, its
    checks grouped by quantity (tolerance, loads passed, worst difference and where), its
    F_trans beside the continuum's, and one sentence of reading (``reading``)."""
    loads = res["holds"]["loads"]
    out: dict[str, Any] = dict(loads=loads, reductions={}, f_trans=res["f_trans"])
    for m, key in (("tethered", "holds"), ("halfspace", "holds_halfspace")):
        mine = [v for v in res["verdicts"] if v["model"] == m]
        passed, rng = res[key]["passed"], res[key]["range"]
        first = min((f for f, ok in zip(loads, passed) if not ok and (rng is None or f > rng[1])), default=None)
        out["reductions"][m] = dict(range=rng, fails_from=first, loads_passed=sum(passed), checks=_grouped(mine),
                                    failed_at=[v["quantity"] for v in mine  # failing at first
                                               if first is not None and v["load"] == first and not v["passed"]])
    out["reading"] = reading(out)
    return out


def _grouped(verdicts):
    """Verdicts grouped by quantity: tolerance, passed / of, the worst difference and its load."""
    groups = {}
    for v in verdicts:
        groups.setdefault(v["quantity"], []).append(v)
    out = []
    for q, vs in groups.items():
        worst = max((v for v in vs if v["difference"] is not None),
                    key=lambda v: v["difference"] / max(v["tolerance"], 1e-300), default=None)
        out.append(dict(quantity=q, tolerance=vs[0]["tolerance"], why=vs[0]["why"],
                        passed=sum(v["passed"] for v in vs), of=len(vs),
                        worst=worst["difference"] if worst else None,
                        worst_load=worst["load"] if worst else None))
    return out


def _mn(f):
    return f"{f * 1e3:.3g} mN"


def reading(summary: Mapping[str, Any]) -> str:
    """One sentence: where each reduction holds over the loads checked, and how its F_trans
    stands to the continuum's (inside its error bar or how far off)."""
    loads = summary["loads"]
    parts = []
    for m, r in summary["reductions"].items():
        if r["range"] is None:
            parts.append(f"the {MODEL_NAMES[m]} reduction holds at none of them")
        elif r["loads_passed"] == len(loads):
            parts.append(f"the {MODEL_NAMES[m]} reduction holds at every one")
        else:
            fail = (f" and fails at {_mn(r['fails_from'])} ("
                    + ", ".join(CHECK_NAMES.get(q, q) for q in r["failed_at"]) + ")"
                    if r["fails_from"] is not None else "")
            parts.append(f"the {MODEL_NAMES[m]} reduction holds from {_mn(r['range'][0])} to "
                         f"{_mn(r['range'][1])}{fail}")
    text = f"Over {_mn(loads[0])} to {_mn(loads[-1])}, " + " and ".join(parts)
    ft = summary["f_trans"]
    if ft["fe"] is None:
        return text + f"; the continuum's F_trans lies {ft['fe_note']}, beyond the loads run."
    err = ft.get("fe_error")
    text += f"; the continuum's F_trans is {_mn(ft['fe'])}" + (f" +- {err:.1%}" if err else " (no error bar)")
    rel = []
    for m in ("halfspace", "tethered"):
        v = ft.get(m)
        if v is None:
            rel.append(f"the {MODEL_NAMES[m]} reduction finds none")
            continue
        d = v / ft["fe"] - 1.0
        inside = err is not None and abs(d) <= err
        where = f"inside its error bar ({d:+.1%})" if inside else f"{abs(d):.1%} {'low' if d < 0 else 'high'}"
        rel.append(f"the {MODEL_NAMES[m]} reduction's {_mn(v)} is {where}")
    return text + ": " + ", ".join(rel) + "."
