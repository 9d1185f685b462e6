"""superlub refine: a scene's continuum solution over mesh levels, with its convergence.

Each level L (every element size halved per level, meshes/) is one ``superlub fe`` run,
cached under DIR/level-L, so an interrupted study resumes and a repeated one costs
nothing. For each load and quantity of interest the three finest levels give the
observed order, the Richardson-extrapolated value and the grid convergence index
(continuum.studies.convergence). For a flat scene the Hertz solution is the reference as well.
Writes DIR/results.json (kind "refine"), refine.png (log-log error against DOFs with
fitted slopes) and work_precision.json / .png (error against wall time over the levels).
"""
from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from continuum.results import machine, versions, write_json
from dem_ref.errors import InputError

from .convergence import analyse, fit_slope
from .speed import entry
from .speed import write as write_work_precision

if TYPE_CHECKING:
    from continuum.scene import Scene

    from .distributed import Engine

QUANTITIES = ("approach", "pmax_max", "contact_radius", "n_contacts", "cof")
HERTZ = {"approach": "approach", "pmax_max": "peak_pressure", "contact_radius": "contact_radius"}


def parse_levels(text):
    """'0..2' or '0,1,2' -> [0, 1, 2]."""
    try:
        if ".." in text:
            a, b = text.split("..")
            levels = list(range(int(a), int(b) + 1))
        else:
            levels = [int(v) for v in text.split(",")]
    except ValueError:
        levels = []
    if len(levels) < 1 or min(levels) < 0:
        raise InputError(f"--levels {text!r}: expected e.g. '0..2' or '0,1,2' (levels >= 0)")
    return levels


def parse_penalties(text):
    """'10,1000' -> [10.0, 1000.0]; '' -> []. Each value must be > 0."""
    if not text.strip():
        return []
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        values = []
    if not values or min(values) <= 0:
        raise InputError(f"--penalties {text!r}: expected positive kappa0 values, e.g. '10,1000'")
    return values


def _by_load(results):
    return {p.get("target_load", p["normal_load"]): p for p in results["points"] if "error" not in p}


def analyse_levels(levels: Sequence[int], per_level: Mapping[int, dict], flat: bool) -> tuple[list[float], dict]:
    """Convergence per load and quantity from {level: results dict}."""
    loads = sorted(set.intersection(*(set(_by_load(per_level[lv])) for lv in levels)))
    table = {}
    for f in loads:
        pts = [_by_load(per_level[lv])[f] for lv in levels]
        for q in QUANTITIES:
            vals = [p.get(q) for p in pts]
            if any(v is None or not math.isfinite(v) for v in vals):
                continue
            c = asdict(analyse(vals))
            c["dofs"] = [p.get("dofs") for p in pts]
            c["wall_time"] = [p.get("wall_time") for p in pts]
            if flat and q in HERTZ:
                ref = pts[-1]["hertz_reference"][HERTZ[q]]
                c["hertz"] = ref
                c["hertz_error"] = [abs(v - ref) / abs(ref) for v in vals]
                c["hertz_order"] = fit_slope([2.0 ** -lv for lv in levels], [v - ref for v in vals])
            table[f"{q} @ {f:g} N"] = c
    return loads, table


def bump_forces(level_dirs, levels, per_level, loads):
    """Per-bump force convergence of a patterned scene, per load.

    For each pair of consecutive levels, the change of every meshed bump's force (matched by
    bump id, zero where a bump is open) relative to the largest bump force of the finer
    level: its maximum and its RMS over the bumps in contact at either level, and the most
    loaded bump's change relative to its own force (top_change). With the
    order p of the finest three levels' total force, the error of the finest level is about
    change / (2^p - 1); with two levels the change itself bounds the coarser one's error."""
    out = {}
    for f in loads:
        forces = []
        for lv in levels:
            rec = _by_load(per_level[lv])[f]
            if "arrays" not in rec:
                return {}
            with np.load(Path(level_dirs[lv]) / rec["arrays"]) as z:
                forces.append(dict(zip(z["ids"].tolist(), z["force"].tolist())))
        steps = []
        for (la, fa), (lb, fb) in zip(zip(levels, forces), zip(levels[1:], forces[1:])):
            ids = sorted(set(fa) | set(fb))
            a = np.array([fa.get(i, 0.0) for i in ids])
            b = np.array([fb.get(i, 0.0) for i in ids])
            touching = (a > 0) | (b > 0)
            rel = np.abs(b - a)[touching] / b.max()
            top = int(np.argmax(b))
            steps.append(dict(levels=[la, lb], bumps=int(touching.sum()),
                              max_change=float(rel.max()), rms_change=float(np.sqrt(np.mean(rel ** 2))),
                              top_change=float(abs(b[top] / a[top] - 1.0)) if a[top] > 0 else math.nan,
                              contacts=[int((a > 0).sum()), int((b > 0).sum())]))
        out[f"{f:g}"] = steps
    return out


def _references(convergence):
    """(quantity, load key, reference, its name) of the work-precision quantities: Hertz
    for a flat scene, else the levels' Richardson extrapolation; unusable ones skipped."""
    for key, c in convergence.items():
        q, load = key.split(" @ ")
        if q not in ("pmax_max", "approach"):
            continue
        ref = c.get("hertz", c["extrapolated"])
        if ref is None or not math.isfinite(ref):
            continue
        yield q, load, ref, "Hertz" if "hertz" in c else "Richardson extrapolation"


def work_precision(levels, convergence):
    """Continuum entries: each level's error against Hertz (flat) or the extrapolation."""
    out = []
    for q, load, ref, name in _references(convergence):
        c = convergence[f"{q} @ {load}"]
        for lv, v, t in zip(levels, c["values"], c["wall_time"]):
            out.append(entry(f"continuum: mesh level ({q}, {load})", f"level {lv}", t,
                             {q: v}, {q: ref}, name))
    return out


def penalty_entries(scene, out_dir, level, penalties, convergence, progress, own=None):
    """Continuum entries over penalty values kappa0 at one level: errors of pmax_max and
    the approach against the references of ``work_precision``. Each value's run is cached
    in DIR/penalty-<kappa0>."""
    from .fe import run_fe
    out = []
    runs = [(scene.continuum.penalty, own)] if own else []
    runs += [(k, None) for k in penalties if k != scene.continuum.penalty]
    for kappa, res in sorted(runs, key=lambda r: r[0]):
        if res is None:
            res = run_fe(scene.replace({"continuum.penalty": float(kappa)}), out_dir / f"penalty-{kappa:g}",
                         level=level, progress=progress, fields=False)
        by_load = _by_load(res)
        for q, load, ref, name in _references(convergence):
            p = by_load.get(float(load.split()[0]))
            if p is not None:
                out.append(entry(f"continuum: penalty kappa0 ({q}, {load}, level {level})",
                                 f"kappa0 {kappa:g}", p["wall_time"], {q: p[q]}, {q: ref}, name))
    return out


def run_refine(scene: Scene, out_dir: str | Path, levels: list[int], progress: bool = True,
               penalties: tuple[float, ...] = (), engine: Engine | None = None,
               contact: bool = False) -> dict:
    """Run ``scene`` at every level (cached) and write the refinement study; ``penalties``
    adds work-precision entries over those kappa0 values at the finest level (the scene's
    own penalty is the level family's point there). ``engine``
    (continuum.studies.distributed.Engine) runs the levels, each a ``superlub fe`` run, as tasks.
    ``contact``: the levels are [mesh] contact_refinement c at the scene's own [mesh]
    refinement (sizes halved per level where the contact is, meshes/plan.py), cached under
    DIR/contact-c."""
    from .distributed import Engine
    from .fe import run_fe
    if scene.sweep:
        raise InputError(f"superlub refine: the scene sweeps {', '.join(scene.sweep)}; a refinement "
                         "study follows one variant: set each key in its section, one scene per value")
    out_dir = Path(out_dir)
    engine = engine or Engine()
    dirs = {lv: out_dir / (f"contact-{lv}" if contact else f"level-{lv}") for lv in levels}
    if contact:
        tasks = [(scene.replace({"mesh.contact_refinement": lv}), dirs[lv], scene.mesh.refinement,
                  progress and engine.task_lines, False) for lv in levels]
    else:
        tasks = [(scene, dirs[lv], lv, progress and engine.task_lines, False) for lv in levels]
    per_level = dict(zip(levels, engine.map(run_fe, tasks, label="refine",
                                            points=[len(scene.variants()) * len(scene.load.normal_load)]
                                            * len(levels))))
    flat = scene.pattern.lattice == "flat"
    loads, conv = analyse_levels(levels, per_level, flat)
    bumps = {} if flat or len(levels) < 2 else bump_forces(dirs, levels, per_level, loads)
    res = dict(kind="refine", scene=scene.to_dict(), levels=levels, loads=loads,
               convergence=conv, bump_forces=bumps, contact_refinement=contact,
               points=[dict(p, level=lv) for lv in levels for p in per_level[lv]["points"]],
               versions=versions(), machine=machine(),
               command=f"superlub refine {scene.source or scene.name} "
                       + ("--contact " if contact else "") + "--levels "
                       + ",".join(str(lv) for lv in levels)
                       + (" --penalties " + ",".join(f"{k:g}" for k in penalties) if penalties else ""))
    write_json(out_dir / "results.json", res)
    from continuum.report.refine import plot
    plot(levels, conv, out_dir / "refine.png")
    wp = work_precision(levels, conv)
    if penalties:
        wp += penalty_entries(scene, out_dir, max(levels), penalties, conv, progress,
                              own=per_level[max(levels)])
    if wp:
        write_work_precision(wp, out_dir, scene, loads[0] if loads else None, res["command"])
    return res
