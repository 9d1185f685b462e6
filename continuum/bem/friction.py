"""The continuum's friction from a pressure field under the scene's friction rule
(docs/bem.md, "Friction from the normal field").

With Dundurs' beta = 0 (two bodies of the same E and nu, the paper's slider and bumps;
dem_ref.influence.dundurs_beta) a tangential traction does not change the normal pressure,
so full sliding keeps the frictionless pressure p and the friction force is

    F_t = int mu(p) p dA,    COF = F_t / F_N,

exactly: the friction of a converged frictionless normal state (BEM or FE) is the scene's
full-sliding friction. mu(p) under [coating] friction_rule: 'pointwise', the coating's own
sharp step on the local (cell) pressure (dem_ref.coating.mu_pointwise_values with no
width: [continuum] smoothing regularises only the FE's sliding Newton, and at 17 mN,
P_crit 2 GPa its default 0.02 raises this COF by 6 %); 'per_bump',
dem_ref.coating.friction_coefficient of each contact's peak pressure (Hertz of its force),
constant over it (a flat scene: the moment estimate of the whole field). The apexes of
the contacts near P_crit are resolved by apex.py. For beta != 0 the pressure moves with
the traction: continuum/bem/sliding.py.
"""
from __future__ import annotations

import numpy as np

from dem_ref import hertz
from dem_ref.coating import friction_coefficient, mu_pointwise_values

from .bumps import assign, per_bump, whole
from .moduli import moduli


def mu_rule(scene, grid, surf, smoothing=None):
    """mu(p) [-] of a cell pressure field p [Pa] under [coating] friction_rule (module
    docstring); the pointwise step ``smoothing`` wide (default: [continuum] smoothing, the
    FE's model, as the coupled sliding reference uses it)."""
    c, co = scene.continuum, scene.coating
    width = c.smoothing if smoothing is None else smoothing
    if co.friction_rule == "pointwise":
        return lambda p: mu_pointwise_values(p, co.mu_low, co.mu_high, co.p_crit, width)
    if surf.caps is None:
        return lambda p: np.full(p.shape, float(friction_coefficient(
            whole(p, grid)["pmax"], co.mu_low, co.mu_high, co.p_crit)))
    e_star = moduli(scene)[0]
    r_eff = hertz.effective_radius(surf.caps.apex_radius, scene.slider.radius)      # each cap's own

    def per_bump_mu(p):
        pmax = per_bump(p, grid, surf, (e_star, r_eff))["pmax"]
        mu = np.full(p.shape, co.mu_low)
        x, y = grid.axes()
        i, j = np.nonzero(p > 0.0)
        k = assign(surf.owner[i, j], np.column_stack([x[i], y[j]]), surf.caps.xy)
        mu[i, j] = friction_coefficient(pmax[k], co.mu_low, co.mu_high, co.p_crit)
        return mu
    return per_bump_mu


SUB = 8      # sub-samples per cell and axis of the bilinear field (load_above)


def load_above(p, h, p_crit, sub=SUB):
    """int p [p > p_crit] dA [N] of the bilinear interpolant of the cell-centred field p [Pa]
    on cells of side h [m], sampled at sub x sub points per cell: the sharp step on the cell
    values themselves makes a staircase of the contour r = r_c whose error changes sign from
    one grid to the next; on the interpolant it converges smoothly, O(h^2). Only the box of
    cells next to one above p_crit is sampled (the interpolant exceeds p_crit nowhere else)."""
    i, j = np.nonzero(p > p_crit)
    if not len(i):
        return 0.0
    i0, i1 = max(int(i.min()) - 1, 0), min(int(i.max()) + 2, p.shape[0])
    j0, j1 = max(int(j.min()) - 1, 0), min(int(j.max()) + 2, p.shape[1])
    box = _upsampled(_upsampled(p[i0:i1, j0:j1], sub, 0), sub, 1)
    return float(np.sum(box[box > p_crit]) * (h / sub) ** 2)


def _upsampled(a, sub, axis):
    """Linear interpolation of ``a`` (values at cell centres) to ``sub`` points per cell along
    ``axis``, constant beyond the outer centres."""
    n = a.shape[axis]
    t = np.clip((np.arange(n * sub) + 0.5) / sub - 0.5, 0.0, n - 1.0)
    k = np.minimum(np.floor(t).astype(int), n - 2) if n > 1 else np.zeros(len(t), int)
    w = t - k if n > 1 else np.zeros(len(t))
    lo, hi = np.take(a, k, axis=axis), np.take(a, np.minimum(k + 1, n - 1), axis=axis)
    shape = [1, 1]
    shape[axis] = len(t)
    return lo + w.reshape(shape) * (hi - lo)


def pointwise_friction(p, h, coating, smoothing=0.0):
    """F_t [N] of the pointwise rule on the cell field p [Pa] (cells of side h [m]): the
    sharp step (smoothing 0), mu_low F_N + (mu_high - mu_low) load_above(p); or the smoothed
    step dem_ref.coating.mu_pointwise_values of width w = smoothing p_crit (the FE's model,
    docs/model.md section 4) by the cell sum h^2 sum mu(p) p, the traction the coupled fixed
    point applies (coupling.py): a smooth integrand, for which the midpoint rule converges
    at O(h^2) with a smaller constant than the interpolant, which flattens the peak (flat
    Hertz at 32 cells per radius, rigid slider: the coupled F_t 3.505 % below the smoothed
    Hertz integral by the cell sum, converged -3.496 %; 3.67 % by the interpolant)."""
    total = float(p.sum()) * h * h
    if smoothing > 0.0:
        mu = mu_pointwise_values(p, coating.mu_low, coating.mu_high, coating.p_crit, smoothing)
        return float((mu * p).sum()) * h * h
    return coating.mu_low * total + (coating.mu_high - coating.mu_low) * load_above(p, h, coating.p_crit)


def field_cof(scene, grid, surf, pressure):
    """COF [-] of full sliding on the pressure field [Pa] with beta = 0 (module docstring):
    pointwise, the sharp step on the field's bilinear interpolant (pointwise_friction); per
    bump, sum mu(P_max,i) f_i / F_N."""
    total = float(pressure.sum())
    if total <= 0:
        return float("nan")
    if scene.coating.friction_rule == "pointwise":
        return pointwise_friction(pressure, grid.h, scene.coating) / (total * grid.h ** 2)
    mu = mu_rule(scene, grid, surf)(pressure)
    return float((mu * pressure).sum() / total)
