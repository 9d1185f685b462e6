"""Quasi-static tethered-particle solver (docs/model.md section 2, "Quasi-static limit").

For a slider position (X, Y) the slider height Z is found such that the vertical
contact forces add up to F_N (normal-load control). Every particle is in full 3D
equilibrium between its tethers (K_x, K_y, K_z) and its contact force
f (n + mu t): the Hertz force f = k_H delta^1.5 along the centre line n, plus the
full-sliding Coulomb force mu(P_max) f along t, the tangent-plane direction of the
slider's motion (+x). The contact's own geometry closes the loop: delta follows from
the displaced particle centre. Friction and contact statistics are averaged over
``dem.qs_positions`` slider positions along one lattice period (period.py's
PeriodSolver, shared with the half-space reduction). This module holds the tethered
solver: its compiled per-particle and load-balance kernels and QuasiStatic.

Tolerances: each particle's overlap is solved to 1e-12 relative (safeguarded Newton
on s = sqrt(delta), so delta to ~2e-12), the direction n to 1e-10 (its effect on f is
~1e-12), the load balance to 1e-10 F_N (1e-8 where the evaluation noise or a contact
at P_crit stops it; each point records its largest residual as load_residual). These
are 1e6 below the model's own scatter (a fraction of a per cent from the lattice).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .coating import pointwise_mu_of_force, switched_jit
from .hertz import peak_pressure
from .period import ContactState, PeriodSolver

LOAD_TOL = 1e-10       # relative residual of sum f_z = F_N
S_TOL = 1e-12          # relative step in s = sqrt(delta) that ends a particle's Newton
N_TOL = 1e-10          # change of the contact normal that ends the direction iteration
NOISE_TOL = 1e-8       # relative residual accepted once Z is bracketed to 1e-15: the
                       # particle tolerances above leave ~1e-10 of noise in sum f_z
MAX_Z_ITER = 200
MU_TOL = 1e-9          # pointwise rule: change of a contact's mu that ends its fixed point (its
                       # vertical force then moves by ~f t_z 1e-9 < 1e-11 f, t_z < 0.01 the tilt)
MAX_OUTER = 40         # direction (and pointwise mu) iterations of one particle


@njit(cache=True)
def _overlap_root(s, d0x, d0y, d0z, qx, qy, qz, l0, delta0, dq, qq, k_h):
    """s = sqrt(delta) [sqrt(m)] of one particle along a fixed force direction: the root of
    phi(s) = s^2 - delta0 + (2 f d0.q + f^2 q.q) / (|d0 + f q| + |d0|), f = k_H s^3 (the
    overlap left once the tethers, compliance q [m/N], have given way), by safeguarded
    Newton in [0, sqrt(delta0)] from s (s <= 0: the uncoupled estimate). Returns (s, dphi/ds)."""
    s_lo, s_hi = 0.0, math.sqrt(delta0)
    if s <= 0.0 or s >= s_hi:
        s = min(s_hi, (delta0 * l0 / (k_h * dq)) ** (1.0 / 3.0))
    dphi = 1.0
    for _it in range(200):
        f = k_h * s * s * s
        cx, cy, cz = d0x + f * qx, d0y + f * qy, d0z + f * qz
        lf = math.sqrt(cx * cx + cy * cy + cz * cz)
        phi = s * s - delta0 + (2.0 * f * dq + f * f * qq) / (lf + l0)
        if phi > 0.0:
            s_hi = s
        else:
            s_lo = s
        dphi = 2.0 * s + (dq + f * qq) / lf * 3.0 * k_h * s * s
        s_new = s - phi / dphi
        if s_new <= s_lo or s_new >= s_hi:
            s_new = 0.5 * (s_lo + s_hi)
        if abs(s_new - s) <= S_TOL * s_new or s_hi - s_lo <= S_TOL * s_hi:
            return s_new, dphi
        s = s_new
    return s, dphi


@njit(cache=True)
def _particle(d0x, d0y, d0z, kx, ky, kz, r_sum, k_h, mu, res, warm, pointwise=False, mu_low=0.0,
              mu_high=0.0, f_crit=1.0):
    """Equilibrium of one particle whose rest centre sits at d0 from the slider centre.

    Writes res = [f, mx, my, mz, ux, uy, uz, nx, ny, nz, df/dZ, mu]: Hertz force f [N],
    force direction m = n + mu t (force on the particle is f m), displacement u [m],
    contact normal n (slider -> particle), the derivative of f with respect to the
    slider height Z and the coefficient mu it carries. ``warm`` = [s, nx, ny, nz] of an
    earlier solve (s <= 0: none) is the starting point and receives the new one.
    ``pointwise``: mu is the pointwise rule's of its own force, coating.pointwise_mu_of_force
    (P_max / P_crit = (f / f_crit)^(1/3)), updated with the direction in the same loop
    (from the warm start's force; mu moves f only through the tilt of its direction, so
    each pass gains about two digits) until it moves by at most MU_TOL. Returns False
    when it does not touch.
    """
    l0 = math.sqrt(d0x * d0x + d0y * d0y + d0z * d0z)
    delta0 = r_sum - l0
    if delta0 <= 0.0:
        warm[0] = 0.0
        return False
    s = warm[0]
    if s > 0.0:
        nx, ny, nz = warm[1], warm[2], warm[3]
    else:
        nx, ny, nz = d0x / l0, d0y / l0, d0z / l0
    if pointwise:
        mu = pointwise_mu_of_force(k_h * s * s * s, f_crit, mu_low, mu_high) if s > 0.0 else mu_low
    mu_last = g_last = 0.0          # the previous mu and its fixed-point residual (secant)
    f = 0.0
    dphi = 1.0
    mx = my = mz = qx = qy = qz = 0.0
    for _outer in range(MAX_OUTER):
        tx, ty, tz = 1.0 - nx * nx, -nx * ny, -nx * nz
        tn = math.sqrt(tx * tx + ty * ty + tz * tz)
        tx, ty, tz = tx / tn, ty / tn, tz / tn
        mx, my, mz = nx + mu * tx, ny + mu * ty, nz + mu * tz
        qx, qy, qz = mx / kx, my / ky, mz / kz
        dq = d0x * qx + d0y * qy + d0z * qz
        qq = qx * qx + qy * qy + qz * qz
        s, dphi = _overlap_root(s, d0x, d0y, d0z, qx, qy, qz, l0, delta0, dq, qq, k_h)
        f = k_h * s * s * s
        cx, cy, cz = d0x + f * qx, d0y + f * qy, d0z + f * qz
        lc = math.sqrt(cx * cx + cy * cy + cz * cz)
        ex, ey, ez = cx / lc - nx, cy / lc - ny, cz / lc - nz
        nx, ny, nz = cx / lc, cy / lc, cz / lc
        settled = ex * ex + ey * ey + ez * ez < N_TOL * N_TOL
        if pointwise:
            g = pointwise_mu_of_force(f, f_crit, mu_low, mu_high) - mu
            settled = settled and abs(g) <= MU_TOL
        if settled:
            break
        if pointwise:           # secant on g(mu) = mu(f(mu)) - mu, the fixed point where it stalls
            step = g
            if _outer > 0 and g != g_last:
                step = -g * (mu - mu_last) / (g - g_last)
            mu_last, g_last = mu, g
            mu = min(max(mu + step, mu_low), mu_high)
    res[0] = f
    res[1], res[2], res[3] = mx, my, mz
    res[4], res[5], res[6] = f * qx, f * qy, f * qz
    res[7], res[8], res[9] = nx, ny, nz
    res[10] = 3.0 * k_h * s * s / dphi * (d0z / l0)
    res[11] = mu
    warm[0], warm[1], warm[2], warm[3] = s, nx, ny, nz
    return True


@njit(cache=True, parallel=True)
def _load(px, py, pz, X, Y, Z, kx, ky, kz, r_sum, k_h, mu_low, mu_high, f_crit, pointwise, out, mu_out,
          sw, warm):
    """Total vertical contact force on the slider at height Z and its derivative dG/dZ
    (r_sum, k_h, f_crit: each bump's R_k + R_s [m], k_H [N/m^1.5] and f_crit [N]).

    Per-bump rule: a contact's coefficient is mu_high when its own force reaches f_crit:
    solved with the coefficient of its previous state, then once more with the other one
    if that contradicts; a contact that contradicts both ways sits at P_crit and counts as
    switched (mu_high). Pointwise rule (``pointwise``): each particle's mu settled on its
    own force inside _particle, switched where f >= f_crit.
    """
    g = 0.0
    dg = 0.0
    for i in prange(px.shape[0]):
        res = out[i]
        if pointwise:
            if not _particle(px[i] - X, py[i] - Y, pz[i] - Z, kx, ky, kz, r_sum[i], k_h[i], mu_low, res, warm[i],
                             True, mu_low, mu_high, f_crit[i]):
                res[:] = 0.0
                mu_out[i] = 0.0
                sw[i] = False
                continue
            sw[i] = switched_jit(res[0], f_crit[i])
            mu_out[i] = res[11]
            g -= res[0] * res[3]
            dg -= res[10] * res[3]
            continue
        hi = sw[i]
        if not _particle(px[i] - X, py[i] - Y, pz[i] - Z, kx, ky, kz, r_sum[i], k_h[i],
                         mu_high if hi else mu_low, res, warm[i]):
            res[:] = 0.0
            mu_out[i] = 0.0
            sw[i] = False
            continue
        if switched_jit(res[0], f_crit[i]) != hi:
            hi = not hi
            _particle(px[i] - X, py[i] - Y, pz[i] - Z, kx, ky, kz, r_sum[i], k_h[i],
                      mu_high if hi else mu_low, res, warm[i])
            if switched_jit(res[0], f_crit[i]) != hi and not hi:
                hi = True
                _particle(px[i] - X, py[i] - Y, pz[i] - Z, kx, ky, kz, r_sum[i], k_h[i],
                          mu_high, res, warm[i])
        sw[i] = hi
        mu_out[i] = mu_high if hi else mu_low
        g -= res[0] * res[3]
        dg -= res[10] * res[3]
    return g, dg


@njit(cache=True)
def solve_position(px: np.ndarray, py: np.ndarray, pz: np.ndarray, X: float, Y: float, f_n: float,
                   z_guess: float, kx: float, ky: float, kz: float, r_sum: np.ndarray, k_h: np.ndarray,
                   mu_low: float, mu_high: float, f_crit: np.ndarray, pointwise: bool, out: np.ndarray,
                   mu_out: np.ndarray, sw: np.ndarray, warm: np.ndarray) -> tuple[float, int, bool, float]:
    """Slider height Z [m] at which the contacts carry f_n [N]: safeguarded Newton on Z.
    (``out`` has _particle's 12 columns; r_sum, k_h, f_crit per bump, as in _load.)

    Converged: residual below LOAD_TOL f_n, or Z bracketed to 1e-15 with a residual
    below NOISE_TOL f_n plus the largest jump a mu switch can cause.

    Returns (Z, iterations, converged, residual / f_n). ``out`` (n, 11) receives each particle's
    state as in _particle, ``mu_out`` its friction coefficient (``pointwise``: the pointwise
    rule, else per bump), ``sw`` whether its pressure reached P_crit; ``sw`` and ``warm``
    (n, 4) also carry a starting guess in.
    """
    z_hi = np.max(pz + r_sum)          # above this nothing touches
    z_lo = -1e300
    z = min(z_guess, z_hi)
    for it in range(MAX_Z_ITER):
        g, dg = _load(px, py, pz, X, Y, z, kx, ky, kz, r_sum, k_h, mu_low, mu_high, f_crit, pointwise,
                      out, mu_out, sw, warm)
        r = g - f_n
        if abs(r) <= LOAD_TOL * f_n:
            return z, it + 1, True, r / f_n
        if r < 0.0:
            z_hi = z
        else:
            z_lo = z
        if dg == 0.0:
            z_new = z - 2.0 * (z_hi - z) - 1e-9 if r < 0.0 else 0.5 * (z + z_hi)
        else:
            z_new = z - r / dg
        if z_new >= z_hi or z_new <= z_lo:
            if z_lo > -1e300:
                z_new = 0.5 * (z_lo + z_hi)
            else:
                z_new = z_hi - 2.0 * (z_hi - z) - 1e-9
        if z_lo > -1e300 and z_hi - z_lo <= 1e-15 * abs(z_hi):
            # the bracket closed on a jump of G: a contact sits exactly at P_crit and its
            # mu switch turns its force by at most (mu_high - mu_low) of its magnitude
            jump = abs(mu_high - mu_low) * np.max(out[:, 0])
            return z, it + 1, abs(r) <= NOISE_TOL * f_n + jump, r / f_n
        z = z_new
    return z, MAX_Z_ITER, False, r / f_n


class QuasiStatic(PeriodSolver):
    """The quasi-static tethered solver of one scene (its pattern, material, tethers, slider, coating, dem)."""

    # --- geometry ------------------------------------------------------------------
    def _candidate_radius(self, f_n):
        """Horizontal radius around the slider axis beyond which no bump can touch (estimate)."""
        s = self.series
        w0 = max(s.approach(s.central_force(f_n)), s.overlap_w0(f_n))
        dz = self.scene.pattern.height_scatter
        return math.sqrt(2.0 * self.scene.slider.radius * (1.5 * w0 + 2.0 * dz)) + 2.0 * self.scene.pattern.pitch

    def _new_bumps(self, old):
        n = len(self._bumps)
        self._sw = np.zeros(n, dtype=np.bool_)     # warm start of each bump
        self._warm = np.zeros((n, 4))

    # --- solves --------------------------------------------------------------------
    def solve_at(self, f_n: float, x: float, y: float = 0.0, z_guess: float | None = None,
                 radius: float | None = None) -> ContactState:
        """Equilibrium at slider position (x, y) under load f_n; returns a dict of arrays."""
        sc = self.scene
        t = sc.tethers
        guess = [z_guess]

        def solve(b, sel):
            px, py, pz = b.xy[sel, 0], b.xy[sel, 1], self._pz[sel]
            k = self._kb.take(sel)
            if guess[0] is None:
                guess[0] = np.max(pz + k.r_sum) - self.series.approach(self.series.central_force(f_n))
            out = np.zeros((len(sel), 12))
            mu = np.zeros(len(sel))
            sw = self._sw[sel]
            warm = self._warm[sel]
            z, its, ok, resid = solve_position(px, py, pz, x, y, f_n, guess[0], t.k_xy, t.k_xy, t.k_z,
                                               k.r_sum, k.k_h, sc.coating.mu_low,
                                               sc.coating.mu_high, k.f_crit, self.pointwise,
                                               out, mu, sw, warm)
            self._sw[sel], self._warm[sel] = sw, warm
            if not ok:
                raise RuntimeError(f"quasi-static load balance did not converge at F_N = {f_n} N")
            return z, (z, its, resid, out, mu, sw)

        b, sel, radius, (z, its, resid, out, mu, sw) = self._in_disc(f_n, x, y, radius, solve)
        touch = out[:, 0] > 0.0
        idx = sel[touch]
        o = out[touch]
        return ContactState(z=z, iterations=its, residual=resid, radius=radius, ids=b.ids[idx], site=b.xy[idx],
                    dz=b.dz[idx], force=o[:, 0], direction=o[:, 1:4], displacement=o[:, 4:7],
                    normal=o[:, 7:10], mu=mu[touch], switched=sw[touch],
                    pmax=peak_pressure(o[:, 0], self.c.e_eff, self._kb.r_eff[idx]), bump_radius=b.radius[idx])
