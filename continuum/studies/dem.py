"""A scene through the tethered-particle reduction: every sweep combination and load, F_trans.

Each finished point is cached on disk (continuum.results.PointCache), results.json is
rewritten atomically after each, so an interrupted sweep resumes where it stopped.
A solve that fails (RuntimeError: a non-convergence) does not end the study: the point or
F_trans search is recorded with ``error`` naming the variant and the load, its numbers
left out, and results.json counts them under ``failed`` (never cached, so it is retried).
Before the first solve every variant's loads are checked against its model's range and
budget (check_study, dem_ref.sizing): one beyond them ends the study with its one-line
InputError. A design map runs its cells without that check: a point refused there
(BeyondRange) is recorded with ``error`` and ``out_of_range``, counted under
``out_of_range``, not ``failed``.
The variants are the tasks of a continuum.studies.distributed.Engine (serial by default): each
runs its loads and then its F_trans search with one solver, as the serial loop does.
"""
from __future__ import annotations

import dataclasses
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from continuum.results import (
    DEM_SOURCES,
    PointCache,
    code_version,
    failure,
    format_params,
    keep_finished,
    key_of,
    machine,
    versions,
    write_json,
)
from dem_ref.dynamic import Dynamic
from dem_ref.errors import BeyondRange
from dem_ref.halfspace import HalfSpace
from dem_ref.params import Tethers, choice_names
from dem_ref.period import PeriodSolver
from dem_ref.quasistatic import QuasiStatic
from dem_ref.sizing import check_dynamic, check_point
from dem_ref.transition import transition_load
from meshes.build import stderr_progress

from .distributed import Engine, numba_threads, study_threads
from .progress import StudyClock

if TYPE_CHECKING:
    from continuum.scene import Scene


def _solver(scene, mode, progress):
    """The solver of a scene variant: dynamic, or the quasi-static reduction of tethers.model."""
    if mode == "dynamic":
        return Dynamic(scene, progress=stderr_progress if progress else None)
    return _quasistatic(scene)


def _quasistatic(scene):
    return HalfSpace(scene) if scene.tethers.model == "halfspace" else QuasiStatic(scene)


def run_dem(scene: Scene, out_dir: str | Path, mode: str | None = None, progress: bool = True,
            model: str | None = None, engine: Engine | None = None) -> dict:
    """Run ``scene`` and write out_dir/results.json; returns the results dict.

    ``mode`` overrides dem.mode, ``model`` tethers.model ("tethered" or "halfspace");
    ``engine`` (continuum.studies.distributed.Engine) runs the variants, serially by default.
    """
    out_dir = Path(out_dir)
    engine = engine or Engine()
    mode = mode or scene.dem.mode
    model = choice_names(Tethers, "model").get(model, model) if model else scene.tethers.model
    version = code_version(DEM_SOURCES)
    variants = scene.variants()
    check_study(variants, mode, model)
    scene_dict = scene.to_dict()
    scene_dict["tethers"]["model"] = model      # the --model override, as run
    results = {"kind": "dem", "mode": mode, "scene": scene_dict, "points": [],
               "f_trans": [], "versions": versions(), "machine": machine(),
               "model": model, "engine": engine.describe(),
               "command": f"superlub dem {scene.source or scene.name} --mode {mode} --model {model}"}
    loads = scene.load.normal_load
    total = len(variants) * len(loads)
    t_start = time.perf_counter()
    slots: list[tuple[list[dict], dict | None] | None] = [None] * len(variants)

    def write(i, res):
        slots[i] = res
        done = [s for s in slots if s is not None]
        results["points"] = [p for pts, _f in done for p in pts]
        results["f_trans"] = [f for _p, f in done if f is not None]
        results.update(count_failed(results["points"] + results["f_trans"]))
        write_json(out_dir / "results.json", results)

    def save():             # Ctrl-C: the points the unfinished variants (Dask tasks) cached too
        for i, (_params, variant) in enumerate(variants):
            if slots[i] is None:
                slots[i] = (cached_points(out_dir, variant, mode, model, version), None)
        write(0, slots[0])

    serial_lines = progress and not engine.distributed
    tasks = [(params, variant, str(out_dir), mode, model, version, serial_lines, (i * len(loads), total))
             for i, (params, variant) in enumerate(variants)]
    with keep_finished(results, out_dir / "results.json", save):
        if engine.distributed:
            engine.map(run_variant, tasks, label="dem", points=[len(loads)] * len(tasks),
                       on_result=lambda i, r: (write(i, r), _say_f_trans(r[1]) if progress else None))
        else:
            clock = StudyClock(total)
            with numba_threads(study_threads(len(tasks))):
                for i, task in enumerate(tasks):    # serial: results.json after every point, as before
                    slots[i] = ([], None)
                    write(i, run_variant(*task, on_record=lambda pts, ft, i=i: write(i, (pts, ft)), clock=clock))
    results["wall_time"] = time.perf_counter() - t_start
    write_json(out_dir / "results.json", results)
    return results


def check_study(variants, mode, model):
    """Every variant's loads against its reduction's range and budget (dem_ref.sizing), before
    any solve: raises the first BeyondRange, prefixed with the variant."""
    for params, variant in variants:
        solver = _solver(variant.replace({"dem.mode": mode, "tethers.model": model}), mode, False)
        for f_n in variant.load.normal_load:
            try:
                check_dynamic(solver, f_n) if mode == "dynamic" else check_point(solver, f_n)
            except BeyondRange as exc:
                raise BeyondRange(f"{format_params(params) + ': ' if params else ''}{exc}") from None


def run_variant(params: dict[str, Any], variant: Scene, out_dir: str | Path, mode: str, model: str, version: str,
                progress: bool = False, counter: tuple[int, int] = (0, 0),
                on_record: Callable[..., object] | None = None,
                clock: StudyClock | None = None, f_trans: bool = True) -> tuple[list[dict], dict | None]:
    """One variant's load points and F_trans search with one solver, cached in out_dir.

    Returns (point records, F_trans record; None with ``f_trans=False``); ``on_record(points,
    f_trans)`` is called after each record (the serial study rewrites results.json there). ``counter`` =
    (points before this variant, points in the study), for the progress lines, ``clock``
    the study's StudyClock for their estimate of the time left.
    """
    cache = PointCache(out_dir)
    loads = variant.load.normal_load
    clock = clock or StudyClock(counter[1] or len(loads))
    variant = variant.replace({"dem.mode": mode, "tethers.model": model})
    solver = _solver(variant, mode, progress)
    other = OtherRule(variant, mode, progress)
    vdict = variant.to_dict()
    points = []
    for n, f_n in enumerate(loads):
        key = key_of("point", vdict, f_n, version)      # cached_points' key
        rec = cache.get(key)
        reused = rec is not None
        if rec is None:
            try:
                res = solver.solve(f_n)
                rules = by_rule(res, variant.coating.friction_rule, other)
            except BeyondRange as exc:
                rec = failure(params, f"F_N = {f_n:g} N", exc, normal_load=f_n, out_of_range=True)
            except RuntimeError as exc:
                rec = failure(params, f"F_N = {f_n:g} N", exc, normal_load=f_n)
            else:
                rec = cache.put(key, dict(params=params, **res.summary(), **rules), res.contacts)
        points.append(rec)
        clock.done(None if reused or "error" in rec else rec["wall_time"])
        if on_record is not None:
            on_record(points, None)
        if progress:
            print(f"[{counter[0] + n + 1}/{counter[1]}] " + (f"FAILED {rec['error']}" if "error" in rec else
                  f"{format_params(params)} F_N={f_n:g} N: "
                  f"N={rec['n_contacts']:.1f} Pmax={rec['pmax_max'] / 1e9:.2f} GPa "
                  f"COF={rec['cof']:.4f}{_other_cof(rec)} ({_cost(rec, reused)}); {clock.line()}"),
                  file=sys.stderr, flush=True)
    if not f_trans:
        return points, None
    key = key_of("f_trans", dataclasses.asdict(variant.pattern), vdict, min(loads), version)
    rec = cache.get(key)
    if rec is None:
        qs = solver if isinstance(solver, PeriodSolver) else _quasistatic(variant)
        try:
            rec = cache.put(key, dict(params=params, **transition_load(qs, min(loads))))
        except (RuntimeError, BeyondRange) as exc:
            rec = failure(params, "the F_trans search", exc, value=None)
    if on_record is not None:
        on_record(points, rec)
    if progress:
        _say_f_trans(rec)
    return points, rec


def other_rule(rule: str) -> str:
    """The friction rule a scene did not choose ([coating] friction_rule)."""
    return "per_bump" if rule == "pointwise" else "pointwise"


class OtherRule:
    """The same solver of a variant under the other friction rule, built at its first use."""

    def __init__(self, variant, mode, progress):
        self.variant = variant.replace({"coating.friction_rule": other_rule(variant.coating.friction_rule)})
        self.mode, self.progress, self._solver = mode, progress, None

    def solve(self, f_n):
        if self._solver is None:
            self._solver = _solver(self.variant, self.mode, self.progress)
        return self._solver.solve(f_n)


def by_rule(res, rule, other):
    """A point's COF and friction force [N] under both friction rules (docs/dem.md, "Friction
    rules"): ``cof_by_rule`` and ``friction_force_by_rule``, {rule: value}. The scene's rule
    is ``res``; the other is ``other.solve`` at the same load when a contact reached P_crit
    (``res.switched``), else the same numbers (every contact at mu_low under both rules)."""
    alt = other.solve(res.normal_load) if res.switched else res
    names = (rule, other_rule(rule))
    return dict(cof_by_rule=dict(zip(names, (res.cof, alt.cof))),
                friction_force_by_rule=dict(zip(names, (res.friction_force, alt.friction_force))))


def cached_points(out_dir, variant, mode, model, version):
    """The point records of ``variant`` that run_variant cached in out_dir, in load order."""
    cache, vdict = PointCache(out_dir), variant.replace({"dem.mode": mode, "tethers.model": model}).to_dict()
    found = (cache.get(key_of("point", vdict, f_n, version)) for f_n in variant.load.normal_load)
    return [r for r in found if r is not None]


def count_failed(records):
    """{"failed": records with an error, "out_of_range": those refused as beyond the range}
    (a refused point is not a failed one)."""
    refused = sum(bool(r.get("out_of_range")) for r in records)
    return {"failed": sum("error" in r for r in records) - refused, "out_of_range": refused}


def _say_f_trans(rec):
    v = rec["value"]
    print(f"      {format_params(rec['params']) or 'F_trans'}: " + (
          f"FAILED {rec['error']}" if "error" in rec else
          f"F_trans = {'none in range' if v is None else f'{v:.4g} N'}"),
          file=sys.stderr, flush=True)


def _other_cof(rec):
    """' (per_bump 0.2208)': the COF under the rule the scene did not choose, where it differs."""
    rule = rec.get("friction_rule")
    alt = (rec.get("cof_by_rule") or {}).get(other_rule(rule)) if rule else None
    return f" ({other_rule(rule)} {alt:.4f})" if alt is not None and alt != rec["cof"] else ""


def _cost(rec, reused):
    return "cached" if reused else f"{rec['wall_time']:.2f} s"
