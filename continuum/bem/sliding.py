"""Full sliding of a rigid slider over the elastic half-space, with the normal-tangential
coupling (docs/bem.md, "Full sliding with the normal-tangential coupling").

The FE's configuration (continuum/fe): a rigid slider on a substrate (E', nu), E' under
[continuum] modulus (moduli.py; E* = E' / (1 - nu^2) is the half-space modulus of
influence.Influence), in full sliding along +x.

Traction. The slider moves along +x over the substrate; the substrate's surface slips
along -x relative to it, and Coulomb's traction opposes that slip, so the slider drags the
surface forward: q = +mu(p) p along +x [Pa]. The FE's law is the same,
t_T = -mu p s / sqrt(|s|^2 + eps^2) on the substrate with s = u - u_ref - X e_x
(continuum/fe/problem.py, friction.py), s ~ -X e_x for the slider's travel X > 0.

Coupling (Cerruti). A tangential point force Q along +x at x' moves the surface at x into
the body by (1 - 2 nu)(1 + nu) Q (x - x') / (2 pi E' |x - x'|^2) (Landau & Lifshitz,
Theory of Elasticity, section 8, the Green's tensor at z = 0; the same by Betti's
reciprocity from Boussinesq's inward surface displacement
u_r = -(1 - 2 nu)(1 + nu) P / (2 pi E' r) under a normal force P). In the FE's z-up frame
u_z = -(1 - 2 nu)(1 + nu) / (2 pi E') int q(x') (x - x') / |x - x'|^2 dA'. So the gap opens by

    u_q(x) = beta / (pi E*) int q(x') (x - x') / |x - x'|^2 dA',  beta = (1 - 2 nu) / (2 (1 - nu))

(influence.CerrutiInfluence; beta the Dundurs constant of a rigid body on (E', nu),
dem_ref.influence.dundurs_beta_rigid, 0.29 at nu = 0.3, 0 at nu = 0.5). Ahead of the
traction the surface sinks, behind it rises: the pressure moves backwards, against the
sliding (its centre x_c < 0; the FE's is the same to 1.7 %, tests/bem/test_bem_sliding.py).
dem_ref.influence.cerruti_coefficient (the half-space reduction's term for dissimilar
materials) has the same sign (docs/bem.md).

The coupled problem is a fixed point (load control, A sum p = F_N, solver.solve):

    p_0 = frictionless;  q_k = mu(p_k) p_k;  p_{k+1} = solve(g0 + C q_k)

with Anderson mixing on q, until sum |mu(p) p - q| / sum |q| < tolerance. mu(p) ([coating] friction_rule):
'pointwise', the FE's smoothed step dem_ref.coating.mu_pointwise_values with
[continuum] smoothing (w = smoothing p_crit; 0: the sharp step) on the cell pressure, so
that the reference is the FE's model; 'per_bump', mu(P_max) (dem_ref.coating) of each
contact's peak pressure, constant over it (flat scene: the moment estimate of the whole
field, bumps.whole; patterned: Hertz of each bump's force, bumps.per_bump, as the FE's).
The tangential displacements the pressure causes do not enter: in full sliding q is set
by p alone.
"""
from __future__ import annotations

import time

import numpy as np

from dem_ref import hertz
from dem_ref.errors import InputError
from dem_ref.influence import dundurs_beta_rigid
from meshes.build import stderr_progress

from .bumps import whole
from .friction import mu_rule
from .grid import plan_grid
from .influence import CerrutiInfluence
from .moduli import moduli
from .point import _band, _touches_edge, operator
from .solver import solve
from .start import start_pressure
from .surface import build_surface


class CouplingNotSettled(InputError):
    """The p -> q -> p fixed point did not settle (a one-line error, as the CG's)."""


def full_sliding(op, cerruti, gap0, load, area, mu_of, p_start, bem, tolerance=1e-5,
                 max_iterations=100, progress=None):
    """(Solution, traction q [Pa], history) of the fixed point q = mu(p(q)) p(q) (module
    docstring), accelerated by Anderson mixing (anderson_step); ``bem`` the scene's [bem]
    (the CG's tolerance and iterations). Stops when the traction residual
    sum |mu(p) p - q| / sum |q| < tolerance (q = 0: after one solve); beta = 0: after the
    frictionless solve (nothing couples back). ``tolerance`` must not be below the CG's (each
    re-solve moves p by up to that much, so the residual cannot settle below it)."""
    if tolerance < bem.tolerance:
        raise InputError(f"BEM sliding: the coupling tolerance {tolerance:g} is below the CG's "
                         f"[bem] tolerance {bem.tolerance:g}, which bounds how far each re-solve "
                         "settles; raise it or lower [bem] tolerance")
    sol = solve(op, gap0, load, area, p_start, bem.tolerance, bem.max_iterations)
    q = mu_of(sol.pressure) * sol.pressure
    if getattr(cerruti, "beta", None) == 0.0:
        return sol, q, [0.0]          # no coupling: the frictionless pressure is the state
    memory, history = [], []
    for it in range(1, max_iterations + 1):
        sol = solve(op, gap0 + cerruti.apply(q), load, area, sol.pressure, bem.tolerance,
                    bem.max_iterations)
        r = mu_of(sol.pressure) * sol.pressure - q
        size = float(np.abs(q).sum())
        res = float(np.abs(r).sum()) / size if size > 0 else 0.0
        history.append(res)
        if progress:
            progress(f"bem sliding: coupling iteration {it}, traction residual {res:.2e}")
        if res < tolerance:
            return sol, q + r, history
        q = anderson_step(q, r, memory)
    raise CouplingNotSettled(f"BEM sliding: the normal-tangential coupling did not settle in "
                             f"{max_iterations} iterations (traction residual {res:.3g} > "
                             f"{tolerance:g}); raise max_iterations or the tolerance, or (per-bump "
                             f"rule) move p_crit off the peak pressure: within the coupling's "
                             f"shift of P_max the switch has no fixed point")


ANDERSON_DEPTH = 6      # residuals kept
ANDERSON_MIXING = 0.3   # damping of the residual step


def anderson_step(x, r, memory, depth=ANDERSON_DEPTH, mixing=ANDERSON_MIXING):
    """Next iterate of x = G(x) from x and r = G(x) - x (Anderson 1965, type II, damped):
    gamma = argmin |r - dR gamma|, x <- x + b r - (dX + b dR) gamma over the last ``depth``
    differences dX, dR; ``memory`` (a list, updated) holds the previous (x, r)."""
    if memory:
        xs, rs = memory[-1]
        memory[-1] = (x - xs, r - rs)
    memory.append((x.copy(), r.copy()))
    del memory[:-depth - 1]
    diffs = memory[:-1]
    step = x + mixing * r
    if not diffs:
        return step
    d_x = np.stack([d[0].ravel() for d in diffs], axis=1)
    d_r = np.stack([d[1].ravel() for d in diffs], axis=1)
    gamma = np.linalg.lstsq(d_r, r.ravel(), rcond=None)[0]
    return step - ((d_x + mixing * d_r) @ gamma).reshape(x.shape)


def summary(scene, grid, sol, q, f_n, e_star):
    """Global results of a sliding state (SI): F_N, F_t = A sum q, COF, the load shares above
    p_crit (sharp; effective (F_t / F_N - mu_low) / (mu_high - mu_low)), the pressure centre
    x_c [m] from the slider's axis and the pressure's x force on the slider F_N x_c / R_s
    (the FE's friction_force_normal_part), peak pressures, contact radius, approach."""
    area, co = grid.h ** 2, scene.coating
    p = sol.pressure
    f = float(p.sum() * area)
    ft = float(q.sum() * area)
    x, _y = grid.axes()
    x_c = float((p.sum(axis=1) * (x - grid.centre[0])).sum() * area / f)
    w = whole(p, grid)
    dmu = co.mu_high - co.mu_low
    return dict(normal_load=f, friction_force=ft, cof=ft / f, target_load=f_n,
                share_above=float(p[p > co.p_crit].sum() * area / f),
                share_effective=(ft / f - co.mu_low) / dmu if dmu else float("nan"),
                pressure_centre=x_c, normal_part=f * x_c / scene.slider.radius,
                pmax_cell=w["pmax_cell"], pmax_moment=w["pmax"],
                contact_radius_moments=w["contact_radius_moments"], approach=sol.approach,
                e_star=e_star, cell_size=grid.h, cells_per_radius=grid.a_micro / grid.h,
                grid=grid.n, hertz_reference=dict(
                    contact_radius=float(hertz.radius_at_force(f_n, e_star, scene.slider.radius)),
                    peak_pressure=float(hertz.peak_pressure(f_n, e_star, scene.slider.radius))))


def solve_sliding(scene, f_n, level, coupling=True, tolerance=1e-5, progress=False, beta=None):
    """(record, pressure [Pa], traction [Pa]) of full sliding at load f_n [N], grid level
    ``level``; ``coupling`` False: beta = 0 (the frictionless pressure, mu(p) on it);
    ``beta`` overrides the Dundurs constant of the scene's Poisson ratio (tests). The record
    has ``edge_contact`` (a loaded cell in the grid's edge band, point.py's guard, which is
    not re-planned here)."""
    t0 = time.perf_counter()
    say = stderr_progress if progress else None
    e_star = moduli(scene)[0]
    if beta is None:
        beta = dundurs_beta_rigid(scene.material.poisson_ratio) if coupling else 0.0
    grid = plan_grid(scene, f_n, level)
    surf = build_surface(scene, grid)
    op = operator(scene, grid, surf, e_star)
    cerruti = CerrutiInfluence(grid.n, grid.n, grid.h, e_star, beta)
    sol, q, history = full_sliding(op, cerruti, surf.gap0, f_n, grid.h ** 2,
                                   mu_rule(scene, grid, surf),
                                   start_pressure(scene, grid, f_n, e_star), scene.bem,
                                   tolerance, progress=say)
    rec = summary(scene, grid, sol, q, f_n, e_star)
    rec.update(beta=beta, coupling_iterations=len(history), coupling_history=history,
               edge_contact=_touches_edge(sol.pressure, grid, _band(scene, grid)),
               products=op.products + cerruti.products, friction_rule=scene.coating.friction_rule,
               wall_time=time.perf_counter() - t0)
    return rec, sol.pressure, q
