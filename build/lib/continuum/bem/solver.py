"""Frictionless normal contact under load control: the constrained conjugate gradient of
Polonsky & Keer (Wear 231, 1999, 206-219), the approach as the Lagrange multiplier.

Find cell pressures p >= 0 [Pa] with total force A sum p = W [N] (A = h^2 the cell area)
and an approach d [m] such that the gap g = g0 + K p - d satisfies g >= 0, p g = 0
(influence.Influence is K, surface.Surface's gap0 is g0). Each iteration, on the contact
set I = {p > 0}:

    g = K p + g0,  g <- g - mean_I(g)          (the mean is the approach d)
    t = g + delta (G / G_old) t on I, 0 off I   G = sum_I g^2
    r = K t,  r <- r - mean_I(r),  tau = sum_I g t / sum_I r t
    p <- max(p - tau t, 0);  where p = 0 and g < 0 (penetration): p <- -tau g, delta = 0
    p <- p W / (A sum p)

stopping when sum |p - p_previous| / sum p < tolerance (PK's criterion). Two products with
K per iteration. Progress (iteration, residual, elapsed, an estimate of the time left from
the recent rate) goes to ``progress`` every PROGRESS_EVERY seconds.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from dem_ref.errors import InputError

PROGRESS_EVERY = 5.0     # s between progress lines


class NotConverged(InputError):
    """The CG did not reach its tolerance within max_iterations; the message names the keys
    to change (a one-line error, exit 2, as the FE's ConvergenceError)."""


@dataclass
class Solution:
    pressure: np.ndarray     # (n, n) [Pa]
    displacement: np.ndarray  # (n, n) [m], K p
    approach: float          # d [m]
    iterations: int
    residual: float          # last sum |dp| / sum p
    gap_residual: float      # max |g| on the contact set / d
    penetration: float       # max(-g) off the contact set / d
    history: list            # residual per iteration


def solve(op, gap0, load, area, p_start, tolerance, max_iterations, progress=None):
    """Polonsky-Keer on influence ``op`` (module docstring); returns a Solution."""
    p = np.maximum(np.asarray(p_start, float), 0.0)
    if not p.any():
        p = np.where(gap0 <= gap0.min(), 1.0, 0.0)
    p *= load / (area * p.sum())
    t = np.zeros_like(p)
    g_old, delta, history = 1.0, 0.0, []
    t0 = last = time.perf_counter()
    for it in range(1, max_iterations + 1):
        g = op.apply(p)
        g += gap0
        on = p > 0.0
        g -= g[on].mean()
        g_on = g[on]
        big_g = float(np.dot(g_on, g_on))
        t[on] = g_on + (delta * big_g / g_old) * t[on]
        t[~on] = 0.0
        g_old = big_g
        r = op.apply(t)
        t_on = t[on]
        r_on = r[on] - r[on].mean()
        denom = float(np.dot(r_on, t_on))
        tau = float(np.dot(g_on, t_on)) / denom if denom != 0.0 else 0.0
        p_old = p.copy()
        p[on] -= tau * t_on
        np.maximum(p, 0.0, out=p)
        over = (p == 0.0) & (g < 0.0)
        delta = 0.0 if over.any() else 1.0
        p[over] -= tau * g[over]
        p *= load / (area * p.sum())
        res = float(np.abs(p - p_old).sum() / p.sum())
        history.append(res)
        now = time.perf_counter()
        if progress and now - last >= PROGRESS_EVERY:
            progress(f"bem: CG iteration {it}, residual {res:.2e} (tolerance {tolerance:.0e}), "
                     f"{np.count_nonzero(p)} cells in contact, {now - t0:.0f} s, "
                     f"{_estimate(history, tolerance, (now - t0) / it)}")
            last = now
        if res < tolerance:
            break
    else:
        raise NotConverged(f"BEM contact: CG did not converge in {max_iterations} iterations "
                           f"(residual {res:.3g} > tolerance {tolerance:g}); raise [bem] "
                           "max_iterations or tolerance")
    return _final(op, gap0, p, it, res, history)


def _final(op, gap0, p, it, res, history):
    """Solution with the approach and the complementarity residuals of the final p."""
    u = op.apply(p)
    g = u + gap0
    on = p > 0.0
    d = float(g[on].mean())
    g -= d
    scale = abs(d) if d else 1.0
    gap_res = float(np.abs(g[on]).max()) / scale
    pen = float(max(-g[~on].min(), 0.0)) / scale if (~on).any() else 0.0
    return Solution(p, u, d, it, res, gap_res, pen, history)


def _estimate(history, tolerance, per_iteration):
    """'about N s left' from the geometric rate of the last residuals."""
    k = min(len(history) - 1, 50)
    if k < 5 or history[-1] <= 0:
        return "estimate pending"
    rate = math.log(history[-1] / history[-1 - k]) / k
    if rate >= 0:
        return "no decrease yet"
    left = math.log(tolerance / history[-1]) / rate
    return f"about {max(left, 0) * per_iteration:.0f} s left"
