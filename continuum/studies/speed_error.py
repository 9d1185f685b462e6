"""Speed against error of every model a compare study ran (superlub compare, its report).

Per load, one entry per model: the tethered and half-space reductions, the compare's
continuum at its method and level, and the other continuum method of ``--cross-check``
where it solved that load. Each entry's cost is the wall time of its load point [s] as
recorded when it was solved (a cached point keeps the time of its solve; a reduction's point
is its average over the lattice period, docs/model.md section 3), and its error the
difference to the compare's continuum in the two quantities compare already checks: the
largest P_max (relative) and the per-bump forces (RMS over the largest continuum force,
continuum.studies.matching). The compare's continuum is the reference; its own error is its
refinement error where its point carries one (a boundary-element point's ``apex_change``:
the COF's change when the apex cells are halved, continuum/bem/point.py), else None
("reference").
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from continuum.results import MODEL_NAMES

from .cross_check import describe


def _difference(verdicts: Sequence[Mapping[str, Any]], model: str, quantity: str, load: float) -> float | None:
    for v in verdicts:
        if v["model"] == model and v["quantity"] == quantity and v["load"] == load:
            return v["difference"]
    return None


def own_error(point: Mapping[str, Any]) -> dict | None:
    """The continuum point's refinement error {quantity, value, how}, or None (module
    docstring)."""
    if point.get("apex_change") is not None:
        return dict(quantity="cof", value=point["apex_change"],
                    how="COF change with the apex cells halved (apex_change)")
    return None


def speed_error(rows: Sequence[Mapping[str, Any]], verdicts: Sequence[Mapping[str, Any]],
                scene: Mapping[str, Any], cross: Mapping[str, Any] | None = None) -> list[dict]:
    """The entries [{load, model, label, wall_time, pmax_error, force_error, own_error}] of
    the per-load ``rows`` of compare (each {normal_load, tethered, halfspace, fe}: the point
    records) and its ``verdicts``; ``cross`` the cross-check entry (continuum.studies.cross_check)."""
    cross = cross or {}
    by_load = {a["load"]: a for a in cross.get("loads", [])}
    out = []
    for r in rows:
        load, cont = r["normal_load"], r["fe"]
        for m in ("tethered", "halfspace"):
            if r.get(m):
                out.append(dict(load=load, model=m, label=MODEL_NAMES[m], wall_time=r[m].get("wall_time"),
                                pmax_error=_difference(verdicts, m, "pmax_max", load),
                                force_error=_difference(verdicts, m, "forces", load), own_error=None))
        out.append(dict(load=load, model="continuum", label=f"continuum: {describe(cont, scene)}",
                        wall_time=cont.get("wall_time"), pmax_error=None, force_error=None,
                        own_error=own_error(cont)))
        a = by_load.get(load)
        if a is not None:
            out.append(dict(load=load, model="cross_check", label=f"continuum: {cross['other_method']}",
                            wall_time=a["wall_time_other"], pmax_error=a["pmax_max_difference"],
                            force_error=a["force_rms"], own_error=None))
    return out
