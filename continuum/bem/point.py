"""One BEM load point: grid, gap, Polonsky-Keer solve, contact-zone guard, the FE's record.

solve_point(scene, f_n, level) returns (record, per-bump arrays) with the per-point keys of
continuum/fe_study.point_record (normal_load, n_contacts, contact_radius, pmax_mean,
pmax_std, pmax_max, approach, switched, wall_time, iterations, dofs, cells, level, ...)
and ``method = "bem"``; ``cof_field`` the full-sliding COF on the frictionless field under the
scene's friction rule (friction.py), which is the point's ``cof`` (and friction_force)
where the scene's bodies do not couple (beta = 0), NaN otherwise; ``coupling`` says which.
pmax_* are Hertz of each bump's force, as the FE's (bumps.py); pmax_moment_max and
pmax_shape_ratio (moment estimate / Hertz of the most loaded bump) check it, the largest
cell pressure is ``pmax_cell_max``; a flat scene's pmax_max is the moment estimate. The
approach d is measured from the highest apex, as the FE's.

Sliding ([continuum] sliding, moduli.bem_coupling): where the pair couples (beta != 0, or
'yes': a rigid slider on the block, the FE's problem) the point then slides: the coupled
fixed point (coupling.full_sliding) from the frictionless field on the same grid, its
friction under the scene's rule with the [continuum] smoothing of mu (the fixed point
needs a width) and, pointwise, the apexes near P_crit re-solved coupled (apex.py). The
normal keys (forces, P_max, approach) stay the frictionless field's, as the FE's.

Start: the half-space reduction's per-bump forces at the slider's position as Hertz
pressure discs (dem_ref.halfspace; a flat scene: the Hertz pressure), scaled to F_N.
Guard: the contact must stay inside the grid, no loaded cell within one pitch (flat:
a tenth of the half-width) of its edge; otherwise the domain grows by GROW and the point
is solved again (``domain_replans``).
"""
from __future__ import annotations

import math
import time

import numpy as np

from dem_ref import hertz
from dem_ref.coating import switched
from meshes.build import stderr_progress

from .apex import Coupled, refined_friction
from .bumps import per_bump, whole
from .coupling import full_sliding
from .friction import field_cof, mu_rule, pointwise_friction
from .grid import plan_grid
from .influence import CerrutiInfluence, Influence, WithCapCompliance
from .moduli import bem_coupling, cap_compliance, moduli, normal_field_coupling, scene_beta
from .solver import solve
from .start import start_pressure
from .surface import build_surface

GROW = 1.5           # domain factor per replan
MAX_REPLANS = 3
COUPLING_TOL = 1e-4  # coupled sliding: traction residual sum |mu(p) p - q| / sum |q|, about the COF's relative
                     # error; the CG's error amplified by the steep smoothed step floors it near 1e-4 at
                     # 16 cells per radius (the pattern at 1 mN, P_crit 1.1 GPa)


def operator(scene, grid, surf, e_star):
    """The influence operator of the point: Love's K, plus the caps' compliance if any."""
    op = Influence(grid.n, grid.n, grid.h, e_star)
    c_b = cap_compliance(scene) if surf.caps is not None else 0.0
    return WithCapCompliance(op, surf.owner, grid.h ** 2, c_b) if c_b > 0 else op


def _band(scene, grid):
    """Width [m] of the edge band the contact must not reach: one pitch (flat: W / 10)."""
    return 0.1 * grid.half_width if scene.pattern.lattice == "flat" else scene.pattern.pitch


def _touches_edge(pressure, grid, band):
    """True when a cell within ``band`` [m] of the grid's edge carries pressure."""
    k = max(int(math.ceil(band / grid.h)), 1)
    return any(bool((s > 0).any()) for s in (pressure[:k], pressure[-k:], pressure[:, :k], pressure[:, -k:]))


def solve_point(scene, f_n, level, progress=True):
    """(record, arrays) of one load point f_n [N] at refinement level ``level``."""
    t0 = time.perf_counter()
    say = stderr_progress if progress else None
    e_star = moduli(scene)[0]
    flat = scene.pattern.lattice == "flat"
    domain, replans = scene.bem.domain, 0
    while True:
        grid = plan_grid(scene, f_n, level, domain)
        surf = build_surface(scene, grid)
        op = operator(scene, grid, surf, e_star)
        if say:
            say(f"bem: {grid.n} x {grid.n} cells of {grid.h * 1e9:.1f} nm (padded "
                f"{op.m1} x {op.m2}), half-width {grid.half_width * 1e6:.2f} um, "
                f"{0 if flat else len(surf.caps)} caps")
        sol = solve(op, surf.gap0, f_n, grid.h ** 2, start_pressure(scene, grid, f_n, e_star),
                    scene.bem.tolerance, scene.bem.max_iterations, say)
        if not _touches_edge(sol.pressure, grid, _band(scene, grid)) or replans >= MAX_REPLANS:
            break
        replans += 1
        domain *= GROW
        if say:
            say(f"bem: contact reaches the grid's edge band; domain x{GROW:g} -> {domain:.3g}")
    rec, arrays = record(scene, grid, surf, sol, op, e_star, f_n)
    coupled, slid = None, sol
    beta = bem_coupling(scene)[0]
    if beta is not None:
        coupled, slid, extra = _slide(scene, grid, surf, sol, op, e_star, f_n, say)
        rec.update(extra)
    rec.update(_apex(scene, grid, surf, slid, e_star, rec, say, coupled))
    rec.update(domain_replans=replans, domain=domain,
               edge_contact=_touches_edge(sol.pressure, grid, _band(scene, grid)),
               wall_time=time.perf_counter() - t0)
    return rec, arrays


def _slide(scene, grid, surf, sol, op, e_star, f_n, say):
    """(Coupled state, its Solution, record keys) of full sliding with the normal-tangential
    coupling of moduli.bem_coupling, from the frictionless solution ``sol`` (module docstring):
    cof and friction_force (the rule on the coupled field; pointwise: the smoothed step on its
    interpolant, friction.pointwise_friction), the coupling solved, its iterations and the
    pressure centre x_c [m] from the slider's axis (negative: moved back, against the sliding)."""
    beta, text, is_scene = bem_coupling(scene)
    smoothing = scene.continuum.smoothing if scene.coating.friction_rule == "pointwise" else 0.0
    cerruti = CerrutiInfluence(grid.n, grid.n, grid.h, e_star, beta)
    if say:
        say(f"bem: full sliding, coupled (beta = {beta:.3g})")
    slid, q, history = full_sliding(op, cerruti, surf.gap0, f_n, grid.h ** 2, mu_rule(scene, grid, surf),
                                    sol.pressure, scene.bem, max(COUPLING_TOL, scene.bem.tolerance),
                                    progress=say)
    area, p = grid.h ** 2, slid.pressure
    f = float(p.sum() * area)
    pointwise = scene.coating.friction_rule == "pointwise"
    ft = pointwise_friction(p, grid.h, scene.coating, smoothing) if pointwise else float(q.sum() * area)
    x = grid.axes()[0]
    if pointwise:
        text += f"; pointwise step {smoothing:g} p_crit wide (the coupled COF depends on it: docs/bem.md)"
    out = dict(cof=ft / f, friction_force=ft, coupling=text, coupling_is_scene=is_scene, beta_solved=beta,
               coupling_iterations=len(history), smoothing=smoothing,
               pressure_centre=float((p.sum(axis=1) * (x - grid.centre[0])).sum() * area / f))
    return Coupled(q, cerruti, cerruti.apply(q), smoothing), slid, out


def _apex(scene, grid, surf, sol, e_star, rec, say, coupled=None):
    """The pointwise COF with the apexes near P_crit resolved (apex.py) at [bem] apex_cells
    x 2^L cells per radius (level L: refined with the grid, so that ``superlub refine`` reads
    the COF's convergence in both) and half as many (``cof_apex``, ``cof_apex_half``, their
    change the error indicator ``apex_change``); it is the point's cof where the field's is
    the scene's (beta = 0) or where ``coupled`` (apex.Coupled) is the sliding state ``sol``
    is in. Nothing for the per-bump rule (P_max from each force) or a flat block."""
    cells = scene.bem.apex_cells * 2 ** grid.level
    if scene.coating.friction_rule != "pointwise" or surf.caps is None or cells <= 0:
        return {}
    f = rec["normal_load"]
    if say:
        say(f"bem: resolving the apexes near P_crit at {cells // 2} and {cells} cells per radius")
    half, full = (refined_friction(scene, grid, surf, sol, e_star, n, coupled=coupled)
                  for n in (max(cells // 2, 1), cells))
    out = dict(cof_apex=full["friction_force"] / f, cof_apex_half=half["friction_force"] / f,
               apex_refined=len(full["refined"]), apex_cells=cells)
    out["apex_change"] = abs(out["cof_apex"] / out["cof_apex_half"] - 1.0)
    if math.isfinite(rec["cof"]):
        out.update(cof=out["cof_apex"], friction_force=full["friction_force"])
    return out


def _contacts(scene, sol, grid, surf):
    """(per-bump arrays, peak pressures of the touching bumps, macroscopic radius, count,
    largest cell pressure, extra keys): per bump (patterned), or the whole field (flat)."""
    if surf.caps is None:
        w = whole(sol.pressure, grid)
        return ({}, np.array([w["pmax"]]), w["contact_radius"], float(w["force"] > 0),
                w["pmax_cell"], dict(contact_radius_moments=w["contact_radius_moments"]))
    e_star = moduli(scene)[0]
    r_eff = hertz.effective_radius(surf.caps.apex_radius, scene.slider.radius)      # each cap's own
    arrays = per_bump(sol.pressure, grid, surf, (e_star, r_eff))
    on = arrays["force"] > 0
    r = np.hypot(arrays["x"][on] - grid.centre[0], arrays["y"][on] - grid.centre[1])
    top = int(np.argmax(arrays["force"]))
    extra = dict(pmax_moment_max=float(arrays["pmax_moment"][on].max()) if on.any() else 0.0,
                 pmax_shape_ratio=float(arrays["pmax_moment"][top] / arrays["pmax"][top])
                 if on.any() else None)
    return (arrays, arrays["pmax"][on], float(r.max()) if on.any() else 0.0, float(on.sum()),
            float(arrays["pmax_cell"].max()), extra)


def record(scene, grid, surf, sol, op, e_star, f_n):
    """The FE's per-point keys (module docstring) and the per-bump arrays."""
    area = grid.h ** 2
    arrays, pm, radius, n_contacts, pmax_cell, extra = _contacts(scene, sol, grid, surf)
    pmax_max = float(pm.max()) if len(pm) else 0.0
    in_contact = int(np.count_nonzero(sol.pressure))
    f_total = float(sol.pressure.sum() * area)
    cof_field = field_cof(scene, grid, surf, sol.pressure)
    exact, coupling = normal_field_coupling(scene)
    rec = dict(
        method="bem", normal_load=f_total, n_contacts=n_contacts,
        contact_radius=radius, pmax_mean=float(pm.mean()) if len(pm) else 0.0,
        pmax_std=float(pm.std()) if len(pm) else 0.0, pmax_max=pmax_max, pmax_cell_max=pmax_cell,
        friction_force=cof_field * f_total if exact else math.nan, cof=cof_field if exact else math.nan,
        cof_field=cof_field, friction_rule=scene.coating.friction_rule, beta_scene=scene_beta(scene),
        coupling=coupling, coupling_is_scene=exact, beta_solved=0.0, approach=sol.approach, z_top=surf.z_top,
        switched=bool(switched(pmax_max, scene.coating.p_crit)), iterations=sol.iterations,
        cg_residual=sol.residual, gap_residual=sol.gap_residual, penetration=sol.penetration,
        target_load=f_n, modulus=scene.continuum.modulus, e_star=e_star, dofs=grid.cells,
        cells=grid.cells, cells_in_contact=in_contact, contact_area=in_contact * area,
        cell_size=grid.h, cells_per_radius=grid.a_micro / grid.h, grid=[grid.n, grid.n],
        padded_grid=[op.m1, op.m2], half_width=grid.half_width, level=grid.level,
        symmetry="none", products=op.products, cap_compliance=getattr(op, "c_b", 0.0),
        slider_x=grid.centre[0], predicted_contact_radius=grid.contact_radius,
        predicted_microcontact_radius=grid.a_micro, slip_fraction=0.0,
        hertz_reference=hertz.reference(f_n, e_star, scene.slider.radius), **extra)
    return rec, arrays
