"""The apex of every microcontact near P_crit resolved: a fine local solve inside the global
frictionless field (docs/bem.md, "Friction from the normal field").

Under the pointwise rule the friction above mu_low of a contact just above P_crit is
carried by the cap r < r_c = a sqrt(1 - (P_crit/P_max)^2) around its apex (at 17 mN and
P_crit 2 GPa a quarter of its radius a), which a grid of the whole macroscopic contact
spans by a few cells. With beta = 0 the frictionless field is the sliding one
(friction.py), so each such bump's pressure is solved again on a fine patch around it:
the same contact problem,

    K_f p + g0 + u_ext - d >= 0,  p >= 0,  complementarity,  h_f^2 sum p = f_k,

at the bump's global force f_k (load control: Polonsky-Keer, solver.solve), g0 the
undeformed gap of its cap under the slider, u_ext the displacement that the rest of the
global field causes there: the global displacement minus the bump's own (its cells'
Love-kernel product on a box around it; the cap's uniform compliance term only shifts d),
interpolated by bicubic splines (smooth on the patch: its sources lie a pitch away).
Its friction is then the pointwise rule's on the patch field (friction.pointwise_friction:
the sharp step on its bilinear interpolant).

With beta != 0 (coupled sliding, coupling.py) the patch solves the coupled problem
itself: the gap adds the Cerruti displacement of the rest of the global traction (the
global C q less the bump's own cells', splined as u_ext) and of the patch's own traction
q_f = mu(p_f) p_f, the fixed point of coupling.full_sliding on the patch; mu(p) is then
the smoothed step of [continuum] smoothing (the fixed point needs a width), in the
solve and in the patch's friction integral alike.

mu(p) is the coating's sharp step (friction.py) at beta = 0. Refined are the bumps whose local
pressure could reach it: the Hertz P_max of their force or their largest cell pressure
above P_crit (1 - MARGIN); the others keep their cells' integral (mu_low there). Each
refinement is one patch resolution, ``cells`` per Hertz radius of the bump
(radius_at_force); the point record takes two (point.py), a reference study three, to
read the observed order and the GCI (continuum.studies.friction_reference).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
from scipy.interpolate import RectBivariateSpline

from dem_ref import hertz

from .bumps import assign
from .coupling import full_sliding
from .friction import mu_rule, pointwise_friction
from .influence import CerrutiInfluence, Influence
from .solver import solve
from .surface import sag

MARGIN = 0.05        # refine bumps within 5 % of P_crit from below (the Hertz estimate's error)
PATCH = 1.3          # patch half-width / the bump's Hertz radius
GROW = 1.3           # patch growth when the contact reaches its edge ring
MAX_GROW = 4
PATCH_COUPLING_TOL = 1e-5   # the patch's traction fixed point, as the grid's (point.COUPLING_TOL; its CG stops at 1e-8)


@dataclass
class Coupled:
    """The coupled sliding state a patch sits in: the global traction q [Pa] on the grid,
    its Cerruti operator (influence.CerrutiInfluence: beta, E*), its displacement C q [m]
    and the smoothing of mu (relative to p_crit)."""
    traction: np.ndarray
    cerruti: CerrutiInfluence
    displacement: np.ndarray
    smoothing: float


def hot_bumps(scene, p, grid, surf, e_star, smoothing=0.0):
    """(bump of each loaded cell, cell indices i, j, bump forces [N], the bumps to refine):
    those whose peak could come within MARGIN of P_crit, widened by three step widths
    (``smoothing`` p_crit: the smoothed mu is 0.25 % of its rise there)."""
    co = scene.coating
    x, y = grid.axes()
    i, j = np.nonzero(p > 0.0)
    k = assign(surf.owner[i, j], np.column_stack([x[i], y[j]]), surf.caps.xy)
    n = len(surf.caps.xy)
    f = np.bincount(k, weights=p[i, j], minlength=n) * grid.h ** 2
    cell_max = np.zeros(n)
    np.maximum.at(cell_max, k, p[i, j])
    r_eff = hertz.effective_radius(surf.caps.apex_radius, scene.slider.radius)      # each cap's own
    peak = np.maximum(hertz.peak_pressure(f, e_star, r_eff), cell_max)
    hot = np.nonzero((f > 0) & (peak > co.p_crit * (1.0 - MARGIN - 3.0 * smoothing)))[0]
    return k, i, j, f, hot


def refined_friction(scene, grid, surf, sol, e_star, cells, tolerance=1e-8, max_iterations=5000,
                     coupled=None):
    """The pointwise friction force [N] of the frictionless field ``sol`` (solver.Solution) on
    ``grid``, or of the coupled sliding state ``coupled`` (Coupled; sol its pressure), with every
    bump near P_crit re-solved on a patch of ``cells`` cells per Hertz radius (module
    docstring); returns dict(friction_force, refined (bump indices), patch (per refined bump:
    force [N], fine friction [N], coarse friction [N], cells, patch grow))."""
    co = scene.coating
    w = coupled.smoothing if coupled else 0.0
    p = sol.pressure
    k, i, j, f, hot = hot_bumps(scene, p, grid, surf, e_star, w)
    total = pointwise_friction(p, grid.h, co, w)
    coarse = np.zeros(len(f))
    for b in hot:           # the bump's own cells on a box one cell wider (the interpolant's reach)
        ib, jb = i[k == b], j[k == b]
        own = np.zeros((ib.max() - ib.min() + 3, jb.max() - jb.min() + 3))
        own[ib - ib.min() + 1, jb - jb.min() + 1] = p[ib, jb]
        coarse[b] = pointwise_friction(own, grid.h, co, w)
    patches = []
    for b in hot:
        fine, n_f, grown = _patch_friction(scene, grid, surf, sol, e_star, k, i, j, b, f[b], cells,
                                           tolerance, max_iterations, coupled)
        total += fine - coarse[b]
        patches.append(dict(bump=int(b), force=float(f[b]), fine=fine, coarse=float(coarse[b]), cells=n_f,
                            grown=grown))
    return dict(friction_force=total, refined=[int(b) for b in hot], patches=patches)


def _patch_friction(scene, grid, surf, sol, e_star, k, i, j, b, force, cells, tolerance, max_iterations,
                    coupled=None):
    """(the pointwise friction [N] on bump b's fine patch, its cells per side, patch growths)."""
    r_eff = hertz.effective_radius(float(surf.caps.apex_radius[b]), scene.slider.radius)
    a = float(hertz.radius_at_force(force, e_star, r_eff))
    x, y = grid.axes()
    mine = k == b
    w = sol.pressure[i[mine], j[mine]]
    xc, yc = float(np.sum(x[i[mine]] * w) / w.sum()), float(np.sum(y[j[mine]] * w) / w.sum())
    half_w = PATCH * a
    smoothing = coupled.smoothing if coupled else 0.0
    for grown in range(MAX_GROW + 1):
        u_ext = _external_displacement(grid, sol, e_star, i[mine], j[mine], xc, yc, half_w, coupled)
        h_f = a / cells
        half = int(math.ceil(half_w / h_f))
        xf = xc + (np.arange(2 * half + 1) - half) * h_f
        yf = yc + (np.arange(2 * half + 1) - half) * h_f
        gap = _cap_gap(scene, grid, surf, b, xf, yf) + u_ext(xf, yf)
        rho = np.hypot(xf[:, None] - xc, yf[None, :] - yc)
        start = np.sqrt(np.maximum(1.0 - (rho / a) ** 2, 0.0))
        op = Influence(len(xf), len(yf), h_f, e_star)
        if coupled is None:
            fine = solve(op, gap, force, h_f * h_f, start, tolerance, max_iterations)
        else:
            cerruti = CerrutiInfluence(len(xf), len(yf), h_f, e_star, coupled.cerruti.beta)
            fine = full_sliding(op, cerruti, gap, force, h_f * h_f, mu_rule(scene, None, None, smoothing),
                                start, SimpleNamespace(tolerance=tolerance, max_iterations=max_iterations),
                                PATCH_COUPLING_TOL)[0]
        q = fine.pressure
        if not (q[0].any() or q[-1].any() or q[:, 0].any() or q[:, -1].any()):
            return pointwise_friction(q, h_f, scene.coating, smoothing), len(xf), grown
        half_w *= GROW
    raise RuntimeError(f"apex patch of bump {b}: the contact still reaches the patch edge at "
                       f"{half_w / a:.2g} Hertz radii")


def _external_displacement(grid, sol, e_star, ib, jb, xc, yc, half_w, coupled=None):
    """u_ext(x, y) [m]: the global displacement less the bump's own cells' (bicubic spline on
    a box of global cells covering the patch and the bump); coupled, plus the global traction's
    Cerruti displacement less the bump's own cells' (module docstring)."""
    h, n = grid.h, grid.n
    x, y = grid.axes()
    pad = int(math.ceil(half_w / h)) + 4
    i0 = max(min(int(ib.min()), int(round((xc - x[0]) / h)) - pad), 0)
    i1 = min(max(int(ib.max()), int(round((xc - x[0]) / h)) + pad) + 1, n)
    j0 = max(min(int(jb.min()), int(round((yc - y[0]) / h)) - pad), 0)
    j1 = min(max(int(jb.max()), int(round((yc - y[0]) / h)) + pad) + 1, n)
    own = np.zeros((i1 - i0, j1 - j0))
    own[ib - i0, jb - j0] = sol.pressure[ib, jb]
    u = sol.displacement[i0:i1, j0:j1] - Influence(i1 - i0, j1 - j0, h, e_star).apply(own)
    if coupled is not None:
        c = coupled.cerruti
        own[ib - i0, jb - j0] = coupled.traction[ib, jb]
        u = u + (coupled.displacement[i0:i1, j0:j1]
                 - CerrutiInfluence(i1 - i0, j1 - j0, h, c.e_star, c.beta).apply(own))
    spline = RectBivariateSpline(x[i0:i1], y[j0:j1], u, kx=3, ky=3)
    return lambda xf, yf: spline(xf, yf)


def _cap_gap(scene, grid, surf, b, xf, yf):
    """The undeformed gap g0 [m] (surface.build_surface's) on the fine points over cap b."""
    caps = surf.caps
    cx, cy = caps.xy[b]
    r = np.hypot(xf[:, None] - cx, yf[None, :] - cy)
    z = np.where(r < caps.base[b], caps.height[b] - sag(np.minimum(r, caps.base[b]), caps.apex_radius[b]), 0.0)
    rho = np.hypot(xf[:, None] - grid.centre[0], yf[None, :] - grid.centre[1])
    return surf.z_top + sag(rho, scene.slider.radius) - z
