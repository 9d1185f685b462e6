"""The normal-tangential coupling of full sliding as a fixed point on the traction
(docs/bem.md, "Full sliding with the normal-tangential coupling"; sliding.py has the physics).

    p_0 = frictionless;  q_k = mu(p_k) p_k;  p_{k+1} = solve(g0 + C q_k)

with Anderson mixing on q, until sum |mu(p) p - q| / sum |q| < tolerance; C the Cerruti
influence (influence.CerrutiInfluence) of the pair's Dundurs beta. Used by a whole grid
(sliding.py, point.py) and by an apex patch (apex.py).
"""
from __future__ import annotations

import numpy as np

from dem_ref.errors import InputError

from .solver import solve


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
