"""The reductions' friction against the continuum's, under both friction rules (issue 24).

The coating fails where its pressure exceeds P_crit ([coating] friction_rule: 'pointwise',
the default, only the part of a contact above P_crit slides at mu_high, for a Hertz contact
the load share 1 - (P_crit / P_max)^3; 'per_bump', the paper's, a whole microcontact once
its P_max reaches P_crit). For every continuum point this module sets side by side:

- the continuum's COF for the scene's bodies under the scene's rule (continuum_cof: a
  slide that solved the scene's coupling, or the normal field's friction where the bodies
  do not couple, beta = 0, with its apexes resolved: continuum/bem/friction.py, apex.py),
  and what coupling that is;
- what the two rules give on the continuum's own bump forces and peak pressures
  (dem_ref.coating.cof_per_bump, cof_pointwise_hertz): the per-bump value is the
  per-bump continuum's COF at beta = 0, the pointwise one its Hertz estimate;
- both reductions' COF under both rules with the slider at the continuum's position (the
  load-weighted mu of their contacts, sum mu_i f_i / sum f_i, as the continuum's
  int mu p dA / F_N) and over the lattice period;
- the sensitivity of each COF to the peak pressures: the COF with every P_max scaled by
  1 -/+ DELTA, and the bumps within DELTA of P_crit (the knife edge: a whole ring that
  switches on a 1 % change under the per-bump rule).
"""
from __future__ import annotations

import math

import numpy as np

from continuum.bem.moduli import BETA_ZERO
from dem_ref.coating import cof_per_bump, cof_pointwise_hertz, switched

DELTA = 0.01      # the P_max error the sensitivity is reported for (1 %)
RULES = {"per_bump": cof_per_bump, "pointwise": cof_pointwise_hertz}


def continuum_cof(point):
    """The continuum point's full-sliding COF for the scene's own bodies, or None: its ``cof``
    where what it solved is the scene's coupling (``coupling_is_scene``: a slide of a rigid
    slider, or the normal field of identical bodies), else ``cof_field`` where the scene's
    bodies do not couple (beta = 0: an FE slide of a rigid slider over them is another
    problem, its normal state's field integral is theirs)."""
    def finite(v):
        return v is not None and math.isfinite(v)
    if point.get("coupling_is_scene") and finite(point.get("cof")):
        return float(point["cof"])
    if abs(point.get("beta_scene", math.nan)) < BETA_ZERO and finite(point.get("cof_field")):
        return float(point["cof_field"])
    return None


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


def reduction_row(solvers, load, x):
    """A reduction's COF under each rule ({rule: solver}) at slider x (its contacts' sum mu_i
    f_i / sum f_i) and over the period, and its contacts there (under the first rule)."""
    out = {}
    for rule, solver in solvers.items():
        st = solver.solve_at(load, x, 0.0)
        f = np.asarray(st["force"])
        out[rule] = dict(cof_at_position=float(np.sum(st["mu"] * f) / np.sum(f)),
                         cof_period=float(solver.solve(load).cof))
        if len(out) == 1:
            c = solver.scene.coating
            out.update(rules=rule_cofs(st["force"], st["pmax"], c),
                       switched=int(np.sum(switched(st["pmax"], c.p_crit))), contacts=int(len(f)))
    return out


def friction_rows(scene, points, arrays, reductions):
    """One row per continuum point (module docstring); ``arrays`` per point, ``reductions``
    {name: {rule: solver}} (QuasiStatic, HalfSpace), the scene's rule first."""
    rows = []
    for p, arr in zip(points, arrays):
        if "error" in p or not arr:
            continue
        f, pm = continuum_contacts(arr)
        load = p.get("target_load", p["normal_load"])
        x = (p.get("params") or {}).get("continuum.slider_x", scene.continuum.slider_x)
        n_edge, margin = knife_edge(pm, scene.coating.p_crit)
        rows.append(dict(load=load, rule=scene.coating.friction_rule, cof=continuum_cof(p),
                         coupling=p.get("coupling"), cof_error=p.get("apex_change"),
                         method=p.get("method", "fe"), slip_fraction=p.get("slip_fraction"),
                         rules=rule_cofs(f, pm, scene.coating),
                         switched=int(np.sum(switched(pm, scene.coating.p_crit))),
                         contacts=int(len(f)), knife_edge=n_edge, margin=margin,
                         reductions={name: reduction_row(s, load, x) for name, s in reductions.items()}))
    return rows
