"""Design maps: F_trans and the COF over the two-key [sweep] grid of a scene (docs/design.md).

Every cell is one scene variant run exactly as ``superlub dem`` runs it
(continuum.studies.dem.run_variant: the scene's loads, then the F_trans search, one solver,
the same cache keys), so the map's ``points`` and ``f_trans`` entries are those of
``superlub dem`` on the same scene. Per cell it adds (``cells``): the number of contacts
and the largest P_max at F_trans (from the F_trans search's last solve), and the
reduction's range indicators at F_trans in closed form: the largest microcontact is the
one at P_crit, with Hertz radius a_c = pi P_crit R_eff / (2 E_eff), so

    microcontact_ratio = a_c / (p/2),
    cap_approach_ratio = (a_c^2 / R_eff + c_b f_crit) / h,   h = R - sqrt(R^2 - p^2/4),

c_b the cap compliance of the half-space model (0 for the others). A cell is in range when
microcontact_ratio <= MAX_MICROCONTACT (half-space: a < p/2.4) or < 1 (the others: the
contacts stay apart) and cap_approach_ratio < 1 (the slider does not reach the valleys).
``--model series`` maps the series model (dem_ref.analytic.SeriesReduction), F_trans only.
"""
from __future__ import annotations

import dataclasses
import math
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from continuum.results import (
    DEM_SOURCES,
    PointCache,
    code_version,
    keep_finished,
    key_of,
    machine,
    versions,
    write_json,
)
from continuum.studies.dem import _quasistatic, count_failed, run_variant
from continuum.studies.distributed import Engine, numba_threads, study_threads
from dem_ref import hertz
from dem_ref.analytic import SeriesReduction
from dem_ref.coating import RULES
from dem_ref.contact import contact_constants
from dem_ref.errors import BeyondRange, InputError
from dem_ref.halfspace import MAX_MICROCONTACT
from dem_ref.influence import body_compliance
from dem_ref.lattice import cap_height
from dem_ref.params import Tethers, choice_names
from dem_ref.transition import transition_load

from .region import load_region, validated

if TYPE_CHECKING:
    from continuum.scene import Scene

MODELS = dict(choice_names(Tethers, "model"), series="series")
CELL_SOURCES = DEM_SOURCES + ("continuum/studies/design/study.py",)
WRITE_EVERY = 5.0     # s between the progress rewrites of results.json


def model_name(model):
    """'tethered', 'halfspace' or 'series' for a --model value ('independent': the scene's old
    name of 'tethered')."""
    if model not in MODELS:
        raise InputError(f"--model {model!r}: allowed: tethered, halfspace, series")
    return MODELS[model]


def grid_keys(scene):
    """The two swept keys of a design map, or a one-line InputError."""
    keys = list(scene.sweep)
    if len(keys) != 2:
        raise InputError(f"[sweep]: a design map needs exactly two keys, the scene has {len(keys)}"
                         + (f" ({', '.join(keys)})" if keys else "")
                         + '; e.g. "pattern.bump_radius" = {from = "3 um", to = "10 um", count = 40}')
    return keys


def run_design(scene: Scene, out_dir: str | Path, model: str = "tethered", engine: Engine | None = None,
               progress: bool = True) -> dict:
    """The design map of ``scene``; writes out_dir/results.json and returns it (module doc)."""
    out_dir = Path(out_dir)
    model = model_name(model)
    engine = engine or Engine()
    keys = grid_keys(scene)
    variants = scene.variants()
    loads = list(scene.load.normal_load) if model != "series" else []
    dem_version, cell_version = code_version(DEM_SOURCES), code_version(CELL_SOURCES)
    region = load_region(model, scene.design.get("validated"))
    scene_dict = scene.to_dict()
    scene_dict["tethers"]["model"] = model if model != "series" else scene.tethers.model
    results = {"kind": "design", "model": model, "mode": "quasistatic", "scene": scene_dict,
               "keys": keys, "values": [list(scene.sweep[k]) for k in keys],
               "loads": loads, "points": [], "f_trans": [], "cells": [], "region": region,
               "operating_point": operating_point(keys), "versions": versions(),
               "machine": machine(), "engine": engine.describe(),
               "command": f"superlub design {scene.source or scene.name} --model {model}"}
    slots: list[tuple[list[dict], dict, dict] | None] = [None] * len(variants)     # design_cell's
    t0 = time.perf_counter()
    last = [-math.inf]

    def assemble():
        done = [s for s in slots if s is not None]
        results["points"] = [p for pts, _f, _c in done for p in pts]
        results["f_trans"] = [f for _p, f, _c in done]
        results["cells"] = [c for _p, _f, c in done]
        results.update(count_failed(results["points"] + results["f_trans"]))

    def write(i, res):
        # the cache holds every finished cell; results.json in between is a progress view,
        # rewritten at most every WRITE_EVERY s (each rewrite is the whole map: a 40 x 40
        # map rewritten per cell spent most of its time in JSON)
        slots[i] = res
        if time.perf_counter() - last[0] >= WRITE_EVERY:
            assemble()
            write_json(out_dir / "results.json", results)
            last[0] = time.perf_counter()

    tasks = [(params, variant, str(out_dir), model, dem_version, cell_version)
             for params, variant in variants]
    def save():             # Ctrl-C: every finished cell into results.json
        assemble()
        write_json(out_dir / "results.json", results)
    with keep_finished(results, out_dir / "results.json", save):
        if engine.distributed:
            engine.map(design_cell, tasks, on_result=write, label="design",
                       points=[len(loads) + 1] * len(tasks))
        else:
            with numba_threads(study_threads(len(tasks))):
                for i, task in enumerate(tasks):
                    cell = design_cell(*task)
                    write(i, cell)
                    if progress:
                        _say(i, len(tasks), cell[1])
    assemble()
    results["maps"] = maps(results, region)
    results["exponents"] = exponents(results, scene)
    results["wall_time"] = time.perf_counter() - t0
    write_json(out_dir / "results.json", results)
    return results


def _text(x):
    """A map key's value as text: a number %g, a choice ("hex") as it is."""
    return x if isinstance(x, str) else f"{x:g}"


def numeric(values) -> bool:
    """Whether a map axis is numbers (a choice such as pattern.lattice is not: no exponent,
    no contours across it)."""
    return not any(isinstance(v, str) for v in values)


def _say(i, total, ft):
    v = ft.get("value")
    print(f"[{i + 1}/{total}] " + " ".join(f"{k.split('.')[-1]}={_text(x)}" for k, x in ft["params"].items())
          + (f": FAILED {ft['error']}" if "error" in ft else
             f": F_trans = {'none in range' if v is None else f'{v:.4g} N'}"), file=sys.stderr, flush=True)


def design_cell(params, variant, out_dir, model, dem_version, cell_version, with_points=True):
    """One map cell: (point records, F_trans record, cell record), cached in out_dir.
    ``with_points=False`` (the inverse design's evaluations): no load points, and F_trans
    from a fresh solver (cached under its own key)."""
    if model == "series":
        points, ft = [], series_f_trans(params, variant, out_dir, dem_version)
    else:
        variant = variant.replace({"dem.mode": "quasistatic", "tethers.model": model})
        points, ft = (run_variant(params, variant, out_dir, "quasistatic", model, dem_version) if with_points
                      else ([], fresh_f_trans(params, variant, out_dir, dem_version)))
    cache = PointCache(out_dir)
    key = key_of("design-cell", variant.to_dict(), model, ft.get("value"), cell_version)
    cell = cache.get(key)
    if cell is None:
        cell = dict(params=params, **range_indicators(variant, model), **at_f_trans(variant, model, ft))
        if "error" not in cell:
            cell = cache.put(key, cell)
    return points, ft, cell


def fresh_f_trans(params, variant, out_dir, version):
    """F_trans of a variant by a fresh quasi-static solver (cached)."""
    cache = PointCache(out_dir)
    variant.design = {}
    f_min = min(variant.load.normal_load)
    key = key_of("f_trans-fresh", variant.to_dict(), f_min, version)
    rec = cache.get(key)
    if rec is None:
        try:
            rec = cache.put(key, dict(params=params, **transition_load(_quasistatic(variant), f_min)))
        except (RuntimeError, BeyondRange) as exc:
            rec = dict(params=params, value=None, error=f"the F_trans search: {exc}")
    return rec


def series_f_trans(params, variant, out_dir, version):
    """F_trans of the series model by the reductions' bisection (cached)."""
    cache = PointCache(out_dir)
    key = key_of("f_trans-series", variant.to_dict(), min(variant.load.normal_load), version)
    rec = cache.get(key)
    if rec is None:
        rec = cache.put(key, dict(params=params, **transition_load(SeriesReduction(variant),
                                                                    min(variant.load.normal_load))))
    return rec


def range_indicators(scene, model):
    """The range indicators at F_trans in closed form (module doc)."""
    p = scene.pattern
    c = contact_constants(p, scene.material, scene.slider, scene.coating)
    a_c = math.pi * scene.coating.p_crit * c.r_eff / (2.0 * c.e_eff)
    c_b = body_compliance(scene) if model == "halfspace" else 0.0
    h = cap_height(p.bump_radius, 0.5 * p.pitch)
    micro = a_c / (0.5 * p.pitch)
    cap = (a_c * a_c / c.r_eff + c_b * c.f_crit) / h
    limit = MAX_MICROCONTACT if model == "halfspace" else 1.0
    return dict(microcontact_ratio=micro, cap_approach_ratio=cap,
                in_range=bool(micro <= limit and cap < 1.0))


def at_f_trans(scene, model, ft):
    """Contacts and largest P_max at the F_trans load: the search's own last solve (its
    ``at_value``), else a fresh solve; closed form for series."""
    f = ft.get("value")
    if f is None:
        return dict(n_at_f_trans=None, pmax_at_f_trans=None)
    if ft.get("at_value"):
        return dict(n_at_f_trans=ft["at_value"]["n_contacts"], pmax_at_f_trans=ft["at_value"]["pmax_max"])
    if model == "series":
        s = SeriesReduction(scene).series
        return dict(n_at_f_trans=float(s.n_contacts(f)), pmax_at_f_trans=float(s.pmax(f)))
    try:
        res = _quasistatic(scene).solve(f)
    except (RuntimeError, BeyondRange) as exc:
        return dict(n_at_f_trans=None, pmax_at_f_trans=None, error=f"solve at F_trans {f:g} N: {exc}")
    return dict(n_at_f_trans=res.n_contacts, pmax_at_f_trans=res.pmax_max)


def operating_point(keys):
    """The paper's value of each map key (the dataclass defaults, docs/model.md section 1); a
    grading's end radius (pattern.radius_grading.to) the paper's bump_radius (its ungraded
    pattern), any other key of a table None (the paper has no such value)."""
    from continuum.scene import SECTIONS
    out = {}
    for k in keys:
        sec, name, *part = k.split(".")
        if part:
            name, part = ("bump_radius", []) if (name, part[0]) == ("radius_grading", "to") else (name, part)
        out[k] = None if part else next(f.default for f in dataclasses.fields(SECTIONS[sec]) if f.name == name)
    return out


def _grid(results, get):
    """The map [i over keys[0]][j over keys[1]] of get(F_trans record, cell record, cell index)."""
    n1, n2 = (len(v) for v in results["values"])
    arr = [[None] * n2 for _ in range(n1)]
    for idx, (ft, cell) in enumerate(zip(results["f_trans"], results["cells"])):
        arr[idx // n2][idx % n2] = get(ft, cell, idx)
    return arr


def maps(results, region):
    """The map arrays ([i over keys[0]][j over keys[1]], None where undefined). A cell is in
    range when its closed-form indicators are (range_indicators), its F_trans search ended
    without a note (none beyond the model's range or past a solver failure) and none of its
    load points was refused as beyond the range (BeyondRange)."""
    per_load = len(results["loads"])

    def in_range(ft, c, i):
        pts = results["points"][i * per_load:(i + 1) * per_load]
        return c["in_range"] and "note" not in ft and not any(p.get("out_of_range") for p in pts)
    return {
        "f_trans": _grid(results, lambda ft, c, i: ft.get("value")),
        "n_at_f_trans": _grid(results, lambda ft, c, i: c.get("n_at_f_trans")),
        "pmax_at_f_trans": _grid(results, lambda ft, c, i: c.get("pmax_at_f_trans")),
        "microcontact_ratio": _grid(results, lambda ft, c, i: c["microcontact_ratio"]),
        "cap_approach_ratio": _grid(results, lambda ft, c, i: c["cap_approach_ratio"]),
        "in_range": _grid(results, in_range),
        "validated": _grid(results, lambda ft, c, i: validated(region, ft.get("value"), c.get("n_at_f_trans"),
                                                               in_range(ft, c, i))),
        "cof": {f"{f:g}": _grid(results, lambda ft, c, i, k=k: results["points"][i * per_load + k].get("cof"))
                for k, f in enumerate(results["loads"])},
        "cof_by_rule": {rule: {f"{f:g}": _grid(results, lambda ft, c, i, k=k, r=rule: _rule_cof(
            results["points"][i * per_load + k], r)) for k, f in enumerate(results["loads"])} for rule in RULES},
    }


def _rule_cof(point, rule):
    """A map point's COF under ``rule`` (None where it failed)."""
    return (point.get("cof_by_rule") or {}).get(rule)


def closed_form_exponents(key, scene):
    """(S, O) exponents of F_trans in ``key`` from docs/model.md section 3, at the scene's values,
    or None: F_S = pi n_A R_s f_c^2 / K_z, F_O = (4 pi/5) n_A R_s f_c^(5/3) k_H^(-2/3),
    f_c = pi^3 R_eff^2 P_crit^3 / (6 E_eff^2), k_H = (4/3) E_eff sqrt(R_eff), n_A ∝ p^-2."""
    c = contact_constants(scene.pattern, scene.material, scene.slider, scene.coating)
    r, r_s = scene.pattern.bump_radius, scene.slider.radius
    if key == "coating.p_crit":
        return 6.0, 5.0
    if key == "pattern.bump_radius":            # through R_eff = R R_s / (R + R_s)
        g = r_s / (r + r_s)
        return 4.0 * g, 3.0 * g
    if key == "slider.radius":                  # the R_s prefactor and R_eff
        g = r / (r + r_s)
        return 1.0 + 4.0 * g, 1.0 + 3.0 * g
    if key == "pattern.pitch":
        return -2.0, -2.0
    if key == "pattern.areal_density":
        return 1.0, 1.0
    if key == "tethers.k_z":
        return -1.0, 0.0
    if key in ("material.youngs_modulus", "slider.youngs_modulus"):
        body = scene.material if key.startswith("material") else scene.slider
        e, nu = body.youngs_modulus, body.poisson_ratio
        g = c.e_eff / hertz.plane_strain_modulus(e, nu)      # d ln E_eff / d ln E
        return -4.0 * g, -4.0 * g
    return None


def exponents(results, scene):
    """Exponents of F_trans along each map axis, beside the S and O closed forms at the
    operating point: ``fit``, the median over the lines of the other key of the least-squares
    slope of ln F_trans against ln x (lines with >= 3 cells with an F_trans); ``median`` and
    ``at_operating_point``, the local slope d ln F_trans / d ln x (differences on the grid,
    _slopes) over all cells and at the cell nearest the operating point."""
    f = np.array([[np.nan if v is None else v for v in row] for row in results["maps"]["f_trans"]],
                 dtype=float)
    logf = np.log(f)
    op = results["operating_point"]
    known = all(op[k] is not None for k in results["keys"])
    near = tuple(_nearest(v, op[k]) if known else 0 for k, v in zip(results["keys"], results["values"]))
    out = {}
    for axis, key in enumerate(results["keys"]):
        if not numeric(results["values"][axis]) or len(results["values"][axis]) < 2:
            continue
        x = np.log(np.asarray(results["values"][axis], dtype=float))
        slope = _slopes(logf, x, axis)
        fits = _line_fits(logf, x, axis)
        cf = closed_form_exponents(key, scene.replace({key: op[key]})) if known else None
        out[key] = dict(fit=_finite_median(fits), median=_finite_median(slope),
                        at_operating_point=_num(slope[near]) if known else None,
                        operating_cell=[results["values"][a][i] for a, i in enumerate(near)] if known else None,
                        spring_limit=None if cf is None else cf[0],
                        overlap_limit=None if cf is None else cf[1])
    return out


def _nearest(values, value):
    """The index of the map value nearest ``value`` (a choice: the one equal to it, else 0)."""
    if not numeric(values):
        return list(values).index(value) if value in values else 0
    return int(np.argmin(np.abs(np.asarray(values) - value)))


def _slopes(logf, x, axis):
    """d ln F / d ln x at every cell along ``axis``: centred differences where both
    neighbours have an F_trans, one-sided where one has, NaN where neither has."""
    f = np.moveaxis(logf, axis, 0)
    out = np.full(f.shape, np.nan)
    for i in range(len(x)):
        lo, hi = max(i - 1, 0), min(i + 1, len(x) - 1)
        for a, b in ((lo, hi), (i, hi), (lo, i)):
            if a == b:
                continue
            d = (f[b] - f[a]) / (x[b] - x[a])
            fill = np.isnan(out[i]) & np.isfinite(d)
            out[i][fill] = d[fill]
    return np.moveaxis(out, 0, axis)


def _line_fits(logf, x, axis):
    """The least-squares slope of ln F against ln x along ``axis``, one per line of the
    other key with at least three cells with an F_trans (NaN otherwise)."""
    f = np.moveaxis(logf, axis, 0)
    return np.array([np.polyfit(x[ok], f[ok, j], 1)[0] if ok.sum() >= 3 else np.nan
                     for j, ok in enumerate(np.isfinite(f).T)])


def _finite_median(a):
    a = a[np.isfinite(a)]
    return float(np.median(a)) if a.size else None


def _num(v):
    return float(v) if np.isfinite(v) else None
