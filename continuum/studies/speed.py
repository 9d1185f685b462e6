"""Speed against error: work-precision data and the log-log diagram (error against wall time).

Each entry is one solve of a family of settings (the reduction's slider positions per
period, its dynamic time step, the continuum's mesh level or penalty), with its wall
time and its relative error in each quantity against the family's reference: analytic
where one exists, else the most expensive setting or a Richardson-extrapolated value
(continuum.studies.convergence), named in the entry. Saved as work_precision.json (kind
"work_precision", read by superlub report) and work_precision.png.
"""
from __future__ import annotations

import math
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from continuum.results import machine, versions, write_json

if TYPE_CHECKING:
    from continuum.scene import Scene

QUANTITIES = ("cof", "n_contacts", "pmax_mean", "pmax_max", "approach", "contact_radius")
QS_POSITIONS = (1, 2, 4, 8, 16)
QS_REFERENCE = 64
DYN_FRACTIONS = (0.4, 0.2, 0.1)


def rel_error(value, reference):
    if reference is None or value is None or not math.isfinite(reference) or reference == 0:
        return math.nan
    return abs(value - reference) / abs(reference)


def entry(family, setting, wall, values, reference, ref_name):
    """One point of the diagram: errors of ``values`` against ``reference`` per quantity."""
    keys = [q for q in QUANTITIES if q in values and q in reference]
    errors = {q: rel_error(values[q], reference[q]) for q in keys}
    finite = [e for e in errors.values() if math.isfinite(e)]
    errors["worst"] = max(finite) if finite else math.nan
    return dict(family=family, setting=setting, wall_time=wall, reference=ref_name,
                values={q: values[q] for q in keys}, errors=errors)


def _timed(solver, f_n):
    t = time.perf_counter()
    res = solver.solve(f_n)
    return time.perf_counter() - t, res.summary()


def reduction_entries(scene: Scene, f_n: float, dynamic: bool = False,
                      progress: Callable[[str], object] | None = None) -> list[dict]:
    """The reductions' families at load f_n: slider positions (both models), dynamic dt."""
    from dem_ref.halfspace import HalfSpace
    from dem_ref.quasistatic import QuasiStatic
    say = progress or (lambda m: None)
    out = []
    for model, cls in (("tethered", QuasiStatic), ("half-space", HalfSpace)):
        ref_scene = scene.replace({"dem.qs_positions": QS_REFERENCE})
        cls(ref_scene).solve(f_n)                       # compile and warm up
        _, ref = _timed(cls(ref_scene), f_n)
        for m in QS_POSITIONS:
            wall, vals = _timed(cls(scene.replace({"dem.qs_positions": m})), f_n)
            out.append(entry(f"{model}: slider positions", f"{m} per period", wall, vals, ref,
                             f"{QS_REFERENCE} positions"))
            say(f"{model} {m} positions: {wall * 1e3:.1f} ms, largest error "
                f"{out[-1]['errors']['worst']:.2e}")
        if model == "tethered":
            qs_ref = ref
    if dynamic:
        from dem_ref.dynamic import Dynamic
        for frac in DYN_FRACTIONS:
            sc = scene.replace({"dem.timestep_rule": "stability", "dem.stability_fraction": frac,
                                "dem.start": "equilibrium", "dem.equilibration_time": 2e-6})
            wall, vals = _timed(Dynamic(sc), f_n)
            out.append(entry("tethered: dynamic", f"dt = {frac:g} x 2/omega_max", wall, vals,
                             qs_ref, f"quasi-static, {QS_REFERENCE} positions"))
            say(f"dynamic fraction {frac:g}: {wall:.1f} s, largest error {out[-1]['errors']['worst']:.2e}")
    return out


def write(entries: list[dict], out_dir: str | Path, scene: Scene, f_n: float | None, command: str) -> dict:
    """work_precision.json + work_precision.png in ``out_dir``; returns the results dict."""
    out_dir = Path(out_dir)
    res = dict(kind="work_precision", scene=scene.to_dict(), normal_load=f_n, entries=entries,
               versions=versions(), machine=machine(), command=command)
    write_json(out_dir / "work_precision.json", res)
    from continuum.report.speed import plot
    plot(entries, out_dir / "work_precision.png")
    return res
