"""Inverse design: the designs that reach the targets, and the one closest to a reference.

The scene's [design] section (continuum.scene.design_section) gives the targets,
F_trans >= f_trans_min and/or COF <= cof_max at the load cof_load (under the scene's
friction rule), and the free keys with their bounds; the scene's own values are the
reference design x_ref and fix everything else (P_crit, E, ...). In u_k = ln(x_k / x_ref,k)
(relative changes, unit-free) the problem is

    minimise |u|^2   subject to   g_F(u) = ln(F_trans(u) / f_trans_min) >= 0,
                                  g_mu(u) = ln(cof_max / COF(u, cof_load)) >= 0,  u within the bounds,

with F_trans the reduction's (its search, dem_ref.transition) and COF its period-averaged
full-sliding COF (a load point of ``superlub dem``). Steps: (1) the feasible designs: both
on a grid of ``grid`` log-spaced values per free key (tasks of the engine); (2) SLSQP
(scipy.optimize) from the feasible grid design nearest the reference; (3) if the result is
short of a target by its noise, steps along that target's gradient onto the feasible side.

The search tolerance. F_trans(u) is the lower end of a bracket [lo, lo (1 + RTOL)] that
holds the true transition load, so g_F is known to within ln(1 + RTOL) ~ RTOL = 1e-4, and it
jumps by up to that much as u moves (the search's path changes). So the gradient is
taken by forward differences of step FD_STEP = 0.02 in u (a 2 % change; the error this
leaves in a local exponent d ln F / d ln x, typically 3 to 6, is RTOL / FD_STEP = 0.005);
an optimiser step below RTOL / |grad g| (~2e-5 in u) cannot be resolved, which is where
SLSQP stops (ftol); and the design found lies on the target contour to within RTOL in
F_trans, RTOL / |grad g| in u. Tightening RTOL tightens all three at a few more
solves per search (docs/design.md). The COF under the pointwise rule is smooth in u (to
the solver's 1e-10); under the per-bump rule it jumps by a whole ring's share as u moves,
so a COF target there is met only to the size of those steps.
"""
from __future__ import annotations

import itertools
import math
import time
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from continuum.results import DEM_SOURCES, code_version
from continuum.scene.schema import key_value
from continuum.studies.dem import run_variant
from continuum.studies.distributed import Engine
from dem_ref.errors import InputError
from dem_ref.transition import RTOL

from .study import CELL_SOURCES, design_cell, model_name

if TYPE_CHECKING:
    from continuum.scene import Scene

FD_STEP = 0.02        # forward-difference step in u = ln(x / x_ref)
MAX_NUDGES = 6


def reference(scene, keys=None):
    """The reference design: the scene's value of each free key, or of ``keys`` (SI)."""
    return {k: key_value(scene.sections, k, "[design.free]") for k in keys or scene.design["free"]}


class Evaluator:
    """F_trans and COF of designs u (dicts of SI values), each cached in out_dir; counts solves."""

    def __init__(self, scene, model, out_dir):
        self.scene, self.model, self.out_dir = scene, model, str(out_dir)
        self.versions = (code_version(DEM_SOURCES), code_version(CELL_SOURCES))
        self.calls = 0
        self.memo = {}
        self.cof_memo = {}

    def task(self, params):
        variant = self.scene.replace(params)
        variant.design = {}
        return (params, variant, self.out_dir, self.model, *self.versions, False)

    def record(self, params):
        """(F_trans record, cell record) of one design."""
        key = tuple(sorted(params.items()))
        if key not in self.memo:
            self.calls += 1
            _p, ft, cell = design_cell(*self.task(params))
            self.memo[key] = (ft, cell)
        return self.memo[key]

    def cof_task(self, params, load):
        variant = self.scene.replace(dict(params, **{"load.normal_load": (load,)}))
        variant.design = {}
        return (params, variant, self.out_dir, "quasistatic", self.model, self.versions[0], False, (0, 0),
                None, None, False)

    def cof_record(self, params, load):
        """The load point of one design at ``load`` [N] (a ``superlub dem`` point record)."""
        key = tuple(sorted(params.items()))
        if key not in self.cof_memo:
            self.calls += 1
            self.cof_memo[key] = run_variant(*self.cof_task(params, load))[0][0]
        return self.cof_memo[key]


def effective(ft):
    """A usable F_trans [N] for the constraint: the value; the superlubric lower end when the
    search stopped (beyond the solver's range or cap); half the first load when that fails."""
    if ft.get("value") is not None:
        return ft["value"]
    lo, hi = (ft.get("bracket") or [None, None])[:2]
    if lo is not None:
        return lo
    return 0.5 * hi if hi else 1e-12


def effective_cof(rec):
    """A usable COF for the constraint: the point's; a failed point counts as mu_high-like
    infinity (infeasible)."""
    return rec["cof"] if "error" not in rec else math.inf


def targets(spec, ev, params_of):
    """The constraints of the [design] targets: [(name, g(u))], each feasible where g >= 0."""
    out = []
    if "f_trans_min" in spec:
        target = spec["f_trans_min"]
        out.append(("F_trans", lambda u: math.log(effective(ev.record(params_of(u))[0]) / target)))
    if "cof_max" in spec:
        cof_max, load = spec["cof_max"], spec["cof_load"]
        out.append(("COF", lambda u: math.log(cof_max / effective_cof(ev.cof_record(params_of(u), load)))))
    return out


def inverse_design(scene: Scene, out_dir: str | Path, model: str = "tethered", engine: Engine | None = None,
                   progress: bool = True) -> dict:
    """Run the inverse design of ``scene``'s [design] section; returns its dict (module doc).
    With free choice keys ([design] "choices", e.g. "pattern.lattice" = ["hex", "square"]) one
    inverse design per combination of choices, each in its own folder: the result is the
    feasible one closest to its reference (smallest |u|), with ``choice`` its choices and
    ``by_choice`` every combination's design, distance and F_trans."""
    choices = scene.design.get("choices")
    if not choices:
        return _inverse(scene, out_dir, model, engine, progress)
    runs = []
    for combo in itertools.product(*choices.values()):
        choice = dict(zip(choices, combo))
        variant = scene.replace(choice)
        variant.design = {k: v for k, v in scene.design.items() if k != "choices"}
        where = Path(out_dir) / "-".join(f"{k.split('.')[-1]}={c}" for k, c in choice.items())
        if progress:
            import sys
            print(f"      inverse design with {', '.join(f'{k} = {c}' for k, c in choice.items())}",
                  file=sys.stderr, flush=True)
        runs.append((choice, _inverse(variant, where, model, engine, progress)))
    found = [(c, r) for c, r in runs if r.get("design") is not None and r.get("feasible_design")]
    choice, best = min(found, key=lambda cr: cr[1]["distance"]) if found else runs[0]
    by_choice = [dict(choice=c, design=r.get("design"), distance=r.get("distance"),
                      feasible_design=r.get("feasible_design", False),
                      f_trans=(r.get("design_f_trans") or {}).get("value"), note=r.get("note"))
                 for c, r in runs]
    return dict(best, choice=choice if found else None, by_choice=by_choice,
                evaluations=sum(r["evaluations"] for _c, r in runs))


def _inverse(scene, out_dir, model, engine, progress):
    """One inverse design of ``scene``'s [design] section over its real-valued free keys."""
    spec = scene.design
    if not spec.get("free"):
        raise InputError("[design.free]: no free keys; e.g. \"pattern.bump_radius\" = [\"3 um\", \"10 um\"]")
    model = model_name(model)
    if "cof_max" in spec and model == "series":
        raise InputError("[design] cof_max: the series model has no COF (F_trans only); use --model "
                         "tethered or halfspace for a friction target")
    engine = engine or Engine()
    keys = list(spec["free"])
    ref = reference(scene)
    lo = np.array([math.log(spec["free"][k][0] / ref[k]) for k in keys])
    hi = np.array([math.log(spec["free"][k][1] / ref[k]) for k in keys])
    ev = Evaluator(scene.replace({}), model, out_dir)
    t0 = time.perf_counter()

    def params_of(u):
        return {k: float(ref[k] * math.exp(v)) for k, v in zip(keys, u)}

    cons = targets(spec, ev, params_of)

    def g(u):
        """The least-satisfied target's margin (>= 0: feasible)."""
        return min(fn(u) for _name, fn in cons)

    # (1) the feasible designs on the grid, as engine tasks
    n = spec.get("grid", 9 if len(keys) <= 2 else 5)
    grid = [np.array(u) for u in itertools.product(*(np.linspace(a, b, n) for a, b in zip(lo, hi)))]
    recs = engine.map(design_cell, [ev.task(params_of(u)) for u in grid], label="inverse")
    for u, (_pts, ft, cell) in zip(grid, recs):
        ev.memo[tuple(sorted(params_of(u).items()))] = (ft, cell)
    cofs = [None] * len(grid)
    if "cof_max" in spec:
        pts = engine.map(run_variant, [ev.cof_task(params_of(u), spec["cof_load"]) for u in grid],
                         label="inverse COF")
        cofs = [p[0][0] for p in pts]
        for u, rec in zip(grid, cofs):
            ev.cof_memo[tuple(sorted(params_of(u).items()))] = rec
    feasible = [u for u in grid if g(u) >= 0]
    base = dict(kind="inverse", model=model, free=keys, bounds={k: list(spec["free"][k]) for k in keys},
                f_trans_min=spec.get("f_trans_min"), cof_max=spec.get("cof_max"), cof_load=spec.get("cof_load"),
                friction_rule=scene.coating.friction_rule, targets=[name for name, _fn in cons],
                reference=ref, reference_f_trans=ev.record(ref)[0].get("value"),
                grid=[dict(params_of(u), f_trans=ft.get("value"), n_at_f_trans=cell.get("n_at_f_trans"),
                           in_range=cell["in_range"] and "note" not in ft,
                           cof=None if c is None else c.get("cof"))
                      for u, (_p, ft, cell), c in zip(grid, recs, cofs)], grid_points=n,
                feasible=[params_of(u) for u in feasible], rtol=RTOL, fd_step=FD_STEP)
    if "cof_max" in spec:
        base["reference_cof"] = ev.cof_record(ref, spec["cof_load"]).get("cof")
    if g(np.zeros(len(keys))) >= 0:
        return _finish(base, ev, np.zeros(len(keys)), params_of, t0, "the reference design is feasible", spec)
    if not feasible:
        best = max(grid, key=g)
        base.update(design=None, note=f"no design within the bounds meets {_said(spec)}; the closest on the "
                                      f"grid misses by {-g(best):.3g} in ln at {params_of(best)}",
                    evaluations=ev.calls, wall_time=time.perf_counter() - t0)
        return base
    u = _slsqp(cons, min(feasible, key=lambda u: float(u @ u)), lo, hi, progress)
    u, nudges = _nudge(cons, u, lo, hi)
    how = f"SLSQP from the nearest feasible grid design, {nudges} feasibility step(s)"
    return _finish(base, ev, u, params_of, t0, how, spec)


def _said(spec):
    """The targets as a user wrote them: 'F_trans >= 1 N and COF <= 0.05 at 0.03 N'."""
    parts = ([f"F_trans >= {spec['f_trans_min']:g} N"] if "f_trans_min" in spec else []) + (
        [f"COF <= {spec['cof_max']:g} at {spec['cof_load']:g} N"] if "cof_max" in spec else [])
    return " and ".join(parts)


def _grad(g, u, hi):
    """Forward differences of step FD_STEP (backward where the upper bound is closer)."""
    g0 = g(u)
    out = np.zeros(len(u))
    for k in range(len(u)):
        h = FD_STEP if u[k] + FD_STEP <= hi[k] else -FD_STEP
        out[k] = (g(u + h * np.eye(len(u))[k]) - g0) / h
    return out


def _slsqp(cons, start, lo, hi, progress):
    from scipy.optimize import minimize
    res = minimize(lambda u: float(u @ u), start, jac=lambda u: 2.0 * u, method="SLSQP",
                   bounds=list(zip(lo, hi)),
                   constraints=[dict(type="ineq", fun=fn, jac=lambda u, fn=fn: _grad(fn, u, hi))
                                for _name, fn in cons],
                   options=dict(ftol=1e-10, maxiter=60))
    if progress:
        import sys
        print(f"      inverse design: SLSQP {res.message.strip()} after {res.nit} iterations",
              file=sys.stderr, flush=True)
    return np.clip(res.x, lo, hi)


def _nudge(cons, u, lo, hi):
    """Steps along the gradient of the least-satisfied target until every g(u) >= 0 (the
    bisection's noise can leave g_F at -RTOL)."""
    for k in range(MAX_NUDGES):
        margins = [fn(u) for _name, fn in cons]
        worst = int(np.argmin(margins))
        if margins[worst] >= 0:
            return u, k
        d = _grad(cons[worst][1], u, hi)
        u = np.clip(u + (-margins[worst] + RTOL) * d / float(d @ d), lo, hi)
    return u, MAX_NUDGES


def _finish(base, ev, u, params_of, t0, how, spec):
    design = params_of(u)
    ft, cell = ev.record(design)
    feasible = all(fn(u) >= 0 for _name, fn in targets(spec, ev, params_of))
    base.update(design=design, design_f_trans=ft, design_cell=cell, method=how,
                distance=float(math.sqrt(float(u @ u))),
                relative_change={k: float(math.exp(v) - 1.0) for k, v in zip(base["free"], u)},
                feasible_design=feasible, evaluations=ev.calls,
                wall_time=time.perf_counter() - t0)
    if "cof_max" in spec:
        base["design_cof"] = ev.cof_record(design, spec["cof_load"]).get("cof")
    return base
