"""Inverse design: the designs that reach a target F_trans, and the one closest to a reference.

The scene's [design] section (continuum.scene.design_section) gives the target
F_trans >= f_trans_min, the free keys with their bounds; the scene's own values are the
reference design x_ref and fix everything else (P_crit, E, ...). In u_k = ln(x_k / x_ref,k)
(relative changes, unit-free) the problem is

    minimise |u|^2   subject to   g(u) = ln(F_trans(u) / f_trans_min) >= 0,  u within the bounds,

with F_trans the reduction's (its search, dem_ref.transition). Steps: (1) the feasible
designs: F_trans on a grid of ``grid`` log-spaced values per free key (tasks of the
engine); (2) SLSQP (scipy.optimize) from the feasible grid design nearest the reference;
(3) if the result is short of the target by the search's noise, a step along grad g
onto the feasible side.

The search tolerance. F_trans(u) is the lower end of a bracket [lo, lo (1 + RTOL)] that
holds the true transition load, so g is known to within ln(1 + RTOL) ~ RTOL = 1e-4, and it
jumps by up to that much as u moves (the search's path changes). So the gradient is
taken by forward differences of step FD_STEP = 0.02 in u (a 2 % change; the error this
leaves in a local exponent d ln F / d ln x, typically 3 to 6, is RTOL / FD_STEP = 0.005);
an optimiser step below RTOL / |grad g| (~2e-5 in u) cannot be resolved, which is where
SLSQP stops (ftol); and the design found lies on the target contour to within RTOL in
F_trans, RTOL / |grad g| in u. Tightening RTOL tightens all three at a few more
solves per search (docs/design.md).
"""
from __future__ import annotations

import itertools
import math
import time

import numpy as np

from continuum.results import DEM_SOURCES, code_version
from continuum.studies.distributed import Engine
from dem_ref.errors import InputError
from dem_ref.transition import RTOL

from .study import CELL_SOURCES, design_cell, model_name

FD_STEP = 0.02        # forward-difference step in u = ln(x / x_ref)
MAX_NUDGES = 6


def reference(scene, keys=None):
    """The reference design: the scene's value of each free key, or of ``keys`` (SI)."""
    return {k: getattr(getattr(scene, k.split(".")[0]), k.split(".")[1]) for k in keys or scene.design["free"]}


class Evaluator:
    """F_trans of designs u (dicts of SI values), each cached in out_dir; counts solves."""

    def __init__(self, scene, model, out_dir):
        self.scene, self.model, self.out_dir = scene, model, str(out_dir)
        self.versions = (code_version(DEM_SOURCES), code_version(CELL_SOURCES))
        self.calls = 0
        self.memo = {}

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


def effective(ft):
    """A usable F_trans [N] for the constraint: the value; the superlubric lower end when the
    search stopped (beyond the solver's range or cap); half the first load when that fails."""
    if ft.get("value") is not None:
        return ft["value"]
    lo, hi = (ft.get("bracket") or [None, None])[:2]
    if lo is not None:
        return lo
    return 0.5 * hi if hi else 1e-12


def inverse_design(scene, out_dir, model="tethered", engine=None, progress=True):
    """Run the inverse design of ``scene``'s [design] section; returns its dict (module doc)."""
    spec = scene.design
    if not spec.get("free"):
        raise InputError("[design.free]: no free keys; e.g. \"pattern.bump_radius\" = [\"3 um\", \"10 um\"]")
    model = model_name(model)
    engine = engine or Engine()
    keys = list(spec["free"])
    target = spec["f_trans_min"]
    ref = reference(scene)
    lo = np.array([math.log(spec["free"][k][0] / ref[k]) for k in keys])
    hi = np.array([math.log(spec["free"][k][1] / ref[k]) for k in keys])
    ev = Evaluator(scene.replace({}), model, out_dir)
    t0 = time.perf_counter()

    def params_of(u):
        return {k: float(ref[k] * math.exp(v)) for k, v in zip(keys, u)}

    def g(u):
        return math.log(effective(ev.record(params_of(u))[0]) / target)

    # (1) the feasible designs on the grid, as engine tasks
    n = spec.get("grid", 9 if len(keys) <= 2 else 5)
    grid = [np.array(u) for u in itertools.product(*(np.linspace(a, b, n) for a, b in zip(lo, hi)))]
    recs = engine.map(design_cell, [ev.task(params_of(u)) for u in grid], label="inverse")
    for u, (_pts, ft, cell) in zip(grid, recs):
        ev.memo[tuple(sorted(params_of(u).items()))] = (ft, cell)
    feasible = [u for u, (_p, ft, _c) in zip(grid, recs) if effective(ft) >= target]
    base = dict(kind="inverse", model=model, free=keys, bounds={k: list(spec["free"][k]) for k in keys},
                f_trans_min=target, reference=ref, reference_f_trans=ev.record(ref)[0].get("value"),
                grid=[dict(params_of(u), f_trans=ft.get("value"), n_at_f_trans=cell.get("n_at_f_trans"),
                           in_range=cell["in_range"] and "note" not in ft)
                      for u, (_p, ft, cell) in zip(grid, recs)], grid_points=n,
                feasible=[params_of(u) for u in feasible], rtol=RTOL, fd_step=FD_STEP)
    if g(np.zeros(len(keys))) >= 0:
        return _finish(base, ev, np.zeros(len(keys)), params_of, t0, "the reference design is feasible")
    if not feasible:
        best = max(grid, key=g)
        base.update(design=None, note=f"no design within the bounds reaches F_trans >= {target:g} N; "
                                      f"the largest on the grid is {math.exp(g(best)) * target:.4g} N "
                                      f"at {params_of(best)}", evaluations=ev.calls,
                    wall_time=time.perf_counter() - t0)
        return base
    u = _slsqp(g, min(feasible, key=lambda u: float(u @ u)), lo, hi, progress)
    u, nudges = _nudge(g, u, lo, hi)
    how = f"SLSQP from the nearest feasible grid design, {nudges} feasibility step(s)"
    return _finish(base, ev, u, params_of, t0, how)


def _grad(g, u, hi):
    """Forward differences of step FD_STEP (backward where the upper bound is closer)."""
    g0 = g(u)
    out = np.zeros(len(u))
    for k in range(len(u)):
        h = FD_STEP if u[k] + FD_STEP <= hi[k] else -FD_STEP
        out[k] = (g(u + h * np.eye(len(u))[k]) - g0) / h
    return out


def _slsqp(g, start, lo, hi, progress):
    from scipy.optimize import minimize
    res = minimize(lambda u: float(u @ u), start, jac=lambda u: 2.0 * u, method="SLSQP",
                   bounds=list(zip(lo, hi)),
                   constraints=[dict(type="ineq", fun=g, jac=lambda u: _grad(g, u, hi))],
                   options=dict(ftol=1e-10, maxiter=60))
    if progress:
        import sys
        print(f"      inverse design: SLSQP {res.message.strip()} after {res.nit} iterations",
              file=sys.stderr, flush=True)
    return np.clip(res.x, lo, hi)


def _nudge(g, u, lo, hi):
    """Steps along grad g until g(u) >= 0 (the bisection's noise can leave g at -RTOL)."""
    for k in range(MAX_NUDGES):
        gu = g(u)
        if gu >= 0:
            return u, k
        d = _grad(g, u, hi)
        u = np.clip(u + (-gu + RTOL) * d / float(d @ d), lo, hi)
    return u, MAX_NUDGES


def _finish(base, ev, u, params_of, t0, how):
    design = params_of(u)
    ft, cell = ev.record(design)
    base.update(design=design, design_f_trans=ft, design_cell=cell, method=how,
                distance=float(math.sqrt(float(u @ u))),
                relative_change={k: float(math.exp(v) - 1.0) for k, v in zip(base["free"], u)},
                feasible_design=effective(ft) >= base["f_trans_min"], evaluations=ev.calls,
                wall_time=time.perf_counter() - t0)
    return base
