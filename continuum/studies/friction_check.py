"""The reduction's friction assumption against the continuum (issue 11, item 3).

The tethered and half-space reductions switch a whole microcontact to mu_high once its
peak pressure reaches P_crit (the per-bump rule, docs/model.md section 2). The continuum can
instead switch on the local pressure (the pointwise rule): only the part of a contact
above P_crit, for a Hertz contact the load share 1 - (P_crit / P_max)^3, slides at
mu_high. For every continuum point this module sets side by side (full sliding):

- the continuum's COF (F_t / F_N of the slide, per its [continuum] friction_rule), when
  the point slid (a frictionless normal point, FE or BEM, gives the rules' values only:
  full sliding does not change the contact forces beyond the normal-tangential coupling);
- what the two rules give on the continuum's own bump forces and peak pressures
  (dem_ref.coating.cof_per_bump, cof_pointwise_hertz): the per-bump value must equal the
  per-bump continuum's COF (its own rule), the pointwise one the pointwise continuum's
  (exact for Hertz contacts without normal-tangential coupling);
- both reductions' COF with the slider at the continuum's position (their per-bump rule on
  their own contacts) and over the lattice period;
- the sensitivity of each COF to the peak pressures: the COF with every P_max scaled by
  1 -/+ DELTA, and the bumps within DELTA of P_crit (the knife edge: a whole ring that
  switches on a 1 % change).
"""
from __future__ import annotations

import math

import numpy as np

from dem_ref.coating import cof_per_bump, cof_pointwise_hertz, switched

DELTA = 0.01      # the P_max error the sensitivity is reported for (1 %)
RULES = {"per_bump": cof_per_bump, "pointwise": cof_pointwise_hertz}


def rule_cofs(force, pmax, coating, delta=DELTA):
    """{rule: (COF, COF at P_max (1 - delta), COF at P_max (1 + delta))} of a contact set."""
    c = coating
    return {name: tuple(fn(force, pmax * k, c.mu_low, c.mu_high, c.p_crit)
                        for k in (1.0, 1.0 - delta, 1.0 + delta)) for name, fn in RULES.items()}


def knife_edge(pmax, p_crit, delta=DELTA):
    """Number of contacts whose P_max lies within delta of p_crit, and the smallest margin
    |P_max / p_crit - 1| [-] over all contacts."""
    p = np.asarray(pmax, dtype=float)
    margin = np.abs(p / p_crit - 1.0)
    return int(np.sum(margin <= delta)), float(margin.min()) if len(p) else math.nan


def continuum_contacts(arrays):
    """(forces, peak pressures) of the full model from a continuum point's per-bump arrays:
    each bump repeated by its images (its copies under the model's mirror planes)."""
    f, p = np.asarray(arrays["force"]), np.asarray(arrays["pmax"])
    n = np.rint(np.asarray(arrays.get("images", np.ones(len(f))))).astype(int)
    on = f > 0
    return np.repeat(f[on], n[on]), np.repeat(p[on], n[on])


def reduction_row(solver, load, x):
    """A reduction's COF (per-bump rule) at slider x and over the period, its contacts at x."""
    st = solver.solve_at(load, x, 0.0)
    c = solver.scene.coating
    return dict(cof_at_position=cof_per_bump(st["force"], st["pmax"], c.mu_low, c.mu_high, c.p_crit),
                cof_period=float(solver.solve(load).cof),
                rules=rule_cofs(st["force"], st["pmax"], c),
                switched=int(np.sum(switched(st["pmax"], c.p_crit))), contacts=int(len(st["force"])))


def friction_rows(scene, points, arrays, reductions):
    """One row per sliding continuum point (module docstring); ``arrays`` per point,
    ``reductions`` {name: solver} (QuasiStatic, HalfSpace)."""
    rows = []
    for p, arr in zip(points, arrays):
        if "error" in p or not arr:
            continue
        f, pm = continuum_contacts(arr)
        load = p.get("target_load", p["normal_load"])
        rule = (p.get("params") or {}).get("continuum.friction_rule", scene.continuum.friction_rule)
        x = (p.get("params") or {}).get("continuum.slider_x", scene.continuum.slider_x)
        n_edge, margin = knife_edge(pm, scene.coating.p_crit)
        slid = p.get("method", "fe") == "fe" and p.get("slide_distance", 0.0) > 0
        rows.append(dict(load=load, rule=rule if slid else None, cof=p["cof"] if slid else None,
                         method=p.get("method", "fe"), slip_fraction=p.get("slip_fraction") if slid else None,
                         rules=rule_cofs(f, pm, scene.coating),
                         switched=int(np.sum(switched(pm, scene.coating.p_crit))),
                         contacts=int(len(f)), knife_edge=n_edge, margin=margin,
                         reductions={name: reduction_row(s, load, x) for name, s in reductions.items()}))
    return rows
