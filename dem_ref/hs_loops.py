"""The half-space solver's loops over bumps, compiled (numba).

Each function is one pass over the candidate or active bumps of a solve (a few hundred to a
few thousand), where numpy would make several passes and as many calls; the lattice
convolutions between them stay scipy's FFTs (influence.LatticeGrid.transform). They compute
the lines of halfspace.py and hs_linear.py named in their docstrings, with the laws of
hertz.py and coating.py called inside, and write the FFT input rows of a LatticeGrid
(``sites`` at ``flat``) where the next product needs them. Units as in halfspace.py.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit
from numba.extending import register_jitable

from .coating import pointwise_mu_of_force, switched_jit
from .hertz import curved_force_factor, normal_force, normal_stiffness, peak_pressure


@njit(cache=True)
def frame(pz_rel: np.ndarray, rho2: np.ndarray, dx: np.ndarray, r_sum: np.ndarray,
          zeta: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """(n_z, t_z, delta0 [m], max delta0 [m]) of the candidate bumps at approach zeta [m] (halfspace.Disc.frame):
    e = dz - max dz + zeta (dz the apex offsets), d_z = e - R_sum (R_sum = R_k + R_s of each bump),
    r = sqrt(rho^2 + d_z^2), n_z = d_z / r, t_z = -n_x n_z / sqrt(1 - n_x^2),
    delta0 = (e (2 R_sum - e) - rho^2) / (R_sum + r)."""
    n = pz_rel.size
    nz, tz, delta0 = np.empty(n), np.empty(n), np.empty(n)
    top = -np.inf
    for k in range(n):
        e = pz_rel[k] + zeta
        d_z = e - r_sum[k]
        r = math.sqrt(rho2[k] + d_z * d_z)
        nx = dx[k] / r
        nz[k] = d_z / r
        tz[k] = -nx * nz[k] / math.sqrt(1.0 - nx * nx)
        delta0[k] = (e * (2.0 * r_sum[k] - e) - rho2[k]) / (r_sum[k] + r)
        top = max(top, delta0[k])
    return nz, tz, delta0, top


@register_jitable
def extrapolate(newest: float, before: float, oldest: float, samples: int) -> float:
    """The next of ``samples`` (1-3) equally spaced samples, newest first, by the polynomial
    through them: newest, 2 newest - before, 3 newest - 3 before + oldest (the unused
    arguments ignored)."""
    if samples >= 3:
        return 3.0 * newest - 3.0 * before + oldest
    if samples == 2:
        return 2.0 * newest - before
    return newest


@njit(cache=True)
def start_overlaps(delta0: np.ndarray, sel: np.ndarray, u1: np.ndarray, u2: np.ndarray, u3: np.ndarray,
                   n_past: int) -> tuple[np.ndarray, bool]:
    """A solve's starting overlaps max(delta0 - U, 0) [m] at the candidates ``sel``
    (halfspace._start_overlaps): U [m] extrapolated from the last position's u1 and the
    ``n_past`` (0-2) before it, u2 then u3 (newest first; arrays over all bumps, read at
    sel), by the polynomial through the newest samples that all exist (not NaN,
    extrapolate); 0 where u1 is NaN (a bump new to the disc). Also whether any
    candidate has a u1 (False: nothing to extrapolate from)."""
    out = np.empty(sel.size)
    known = False
    for k in range(sel.size):
        a, b, c = u1[sel[k]], u2[sel[k]], u3[sel[k]]
        if math.isnan(a):
            out[k] = 0.0
            continue
        known = True
        if n_past >= 2 and not (math.isnan(b) or math.isnan(c)):
            samples = 3
        elif n_past >= 1 and not math.isnan(b):
            samples = 2
        else:
            samples = 1
        out[k] = max(delta0[k] - extrapolate(a, b, c, samples), 0.0)
    return out, known


@njit(cache=True)
def load_moments(site: np.ndarray, f: np.ndarray, x: float, y: float) -> tuple[float, float, float]:
    """The contact load sum f [N], its force-weighted mean distance and the largest distance
    [m] of a contact from the slider axis at (x, y) (halfspace._disc_short)."""
    fs = fr = rc = 0.0
    for k in range(f.size):
        r = math.hypot(site[k, 0] - x, site[k, 1] - y)
        fs += f[k]
        fr += f[k] * r
        rc = max(rc, r)
    return fs, fr / fs, rc


@njit(cache=True)
def farthest_touch(radius: float, rho_end: float, dz_top: float, r_sum: float, load: float, rho_f: float,
                   rho_c: float, pi_e_eff: float, cerruti: float, n: int) -> float:
    """The largest of n radii rho from ``radius`` to ``rho_end`` [m] at which halfspace._disc_short's
    bound lets a bump touch, -1 if none: the highest bump's rigid interference there,
    (R_sum^2 - rho^2 - dz^2) / (R_sum + sqrt(rho^2 + dz^2)), reaching the least separation
    load / (pi E_eff (rho + rho_f)) - cerruti load / (rho - rho_c) [m] (dz_top [m]: that
    bump's height above the slider's lowest point; cerruti = |beta_c| mu_high [1/Pa])."""
    worst = -1.0
    for k in range(n):
        rho = radius + (rho_end - radius) * (k / (n - 1.0))
        delta0 = (r_sum * r_sum - rho * rho - dz_top * dz_top) / (r_sum + math.sqrt(rho * rho + dz_top * dz_top))
        u = load / (pi_e_eff * (rho + rho_f)) - cerruti * load / (rho - rho_c)
        if delta0 >= u:
            worst = rho
    return worst


@njit(cache=True)
def stepped(delta: np.ndarray, step: np.ndarray, alpha: float) -> np.ndarray:
    """max(delta + alpha step, 0) [m]: a line-search trial's overlaps."""
    out = np.empty(delta.size)
    for k in range(delta.size):
        out[k] = max(delta[k] + alpha * step[k], 0.0)
    return out


@njit(cache=True)
def forces(delta: np.ndarray, e_eff: float, r_eff: np.ndarray, flat: np.ndarray, sites: np.ndarray) -> np.ndarray:
    """Hertz forces f [N] of overlaps delta [m] (hertz.normal_force, R_eff per bump), also written at
    ``flat`` of ``sites``."""
    f = np.empty(delta.size)
    for k in range(delta.size):
        f[k] = normal_force(delta[k], e_eff, r_eff[k])
        sites[flat[k]] = f[k]
    return f


@njit(cache=True)
def gaps(full: np.ndarray, flat: np.ndarray, delta: np.ndarray,
         delta0: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """The displacements u = full[flat] [m] of a product, the separations h = delta + u - delta0
    [m] (halfspace._separation) and the natural residual max |min(delta, h)| [m]."""
    n = delta.size
    u, h = np.empty(n), np.empty(n)
    res = 0.0
    for k in range(n):
        u[k] = full[flat[k]]
        h[k] = delta[k] + u[k] - delta0[k]
        res = max(res, abs(min(delta[k], h[k])))
    return u, h, res


@njit(cache=True)
def lift(nz: np.ndarray, tz: np.ndarray, f: np.ndarray, mu: np.ndarray) -> float:
    """Vertical force [N] on the slider, sum_i f_i (-m_z,i), m = n + mu t."""
    acc = 0.0
    for k in range(f.size):
        acc += -(nz[k] + mu[k] * tz[k]) * f[k]
    return acc


@njit(cache=True)
def update_switches(f: np.ndarray, f_crit: np.ndarray, hi: np.ndarray, flips: np.ndarray, pinned: np.ndarray,
                    max_flips: int) -> int:
    """halfspace.Switches.update in place: each contact's state from its force f [N] (mu_high
    when coating.switched at its f_crit and loaded), a flip counted unless pinned, pinned at
    ``max_flips`` flips (then mu_high while loaded). Returns how many states changed."""
    changed = 0
    for k in range(f.size):
        want = switched_jit(f[k], f_crit[k]) and f[k] > 0.0
        flip = want != hi[k] and not pinned[k]
        if flip:
            flips[k] += 1
        if flips[k] >= max_flips:
            pinned[k] = True
        new = f[k] > 0.0 if pinned[k] else (want if flip else hi[k])
        if new != hi[k]:
            changed += 1
            hi[k] = new
    return changed


@njit(cache=True)
def update_shares(f: np.ndarray, kappa: np.ndarray, f_crit: np.ndarray, r_eff: np.ndarray, mu_low: float,
                  mu_high: float, mu_old: np.ndarray, mu: np.ndarray, hi: np.ndarray, tol: float) -> int:
    """halfspace.PointwiseShares.update into ``mu`` and ``hi``: each contact's coefficient
    coating.pointwise_mu_of_force of its force f [N] times hertz.curved_force_factor of the
    curvature kappa [1/m] under it (f ~ P_max^3: P_max' / P_crit = (f c / f_crit)^(1/3), c the
    factor; f_crit [N] and R_eff [m] each bump's); hi where the Hertz P_max of f reaches P_crit,
    loaded. Returns how many coefficients moved from ``mu_old`` by more than ``tol``."""
    changed = 0
    for k in range(f.size):
        mu[k] = pointwise_mu_of_force(f[k] * curved_force_factor(kappa[k], r_eff[k]), f_crit[k], mu_low, mu_high)
        if abs(mu[k] - mu_old[k]) > tol:
            changed += 1
        hi[k] = f[k] > 0.0 and switched_jit(f[k], f_crit[k])
    return changed


@njit(cache=True)
def scatter_scaled(s: np.ndarray, y: np.ndarray, flat: np.ndarray, sites: np.ndarray) -> None:
    """Write s y at ``flat`` of ``sites``: the input of the product K (s y)."""
    for k in range(y.size):
        sites[flat[k]] = s[k] * y[k]


@njit(cache=True)
def residual(full: np.ndarray, flat: np.ndarray, s: np.ndarray, y: np.ndarray, b: np.ndarray) -> np.ndarray:
    """b - op(y), op(y) = y + s K(s y) with K(s y) = full[flat] (hs_linear.newton_step's operator)."""
    out = np.empty(y.size)
    for k in range(y.size):
        out[k] = b[k] - (y[k] + s[k] * full[flat[k]])
    return out


@njit(cache=True)
def cg_update(full: np.ndarray, flat: np.ndarray, s: np.ndarray, p: np.ndarray, y: np.ndarray, ru: np.ndarray,
              r: np.ndarray, c: np.ndarray, cc: float, rr: float, sites: np.ndarray) -> tuple[float, float]:
    """One projected CG iteration (hs_linear.grid_cg) given K(s p) = full[flat]:
    ap = p + s K(s p), alpha = rr / p.ap, y += alpha p, ru -= alpha ap, r = ru - c (c.ru)/cc
    (r = ru when cc = 0), p = r + (r.r / rr) p, and s p of the new p written at ``flat`` of
    ``sites`` for the next product. Returns (r.r, p.ap); p.ap <= 0 (the operator not positive
    definite) returns at once, nothing updated."""
    n = p.size
    ap = np.empty(n)
    pap = 0.0
    for k in range(n):
        ap[k] = p[k] + s[k] * full[flat[k]]
        pap += p[k] * ap[k]
    if pap <= 0.0:
        return rr, pap
    alpha = rr / pap
    cru = 0.0
    for k in range(n):
        y[k] += alpha * p[k]
        ru[k] -= alpha * ap[k]
        cru += c[k] * ru[k]
    g = cru / cc if cc > 0.0 else 0.0
    rr_new = 0.0
    for k in range(n):
        r[k] = ru[k] - c[k] * g
        rr_new += r[k] * r[k]
    beta = rr_new / rr
    for k in range(n):
        p[k] = beta * p[k] + r[k]
        sites[flat[k]] = s[k] * p[k]
    return rr_new, pap


@njit(cache=True)
def active_system(delta: np.ndarray, h: np.ndarray, u: np.ndarray, f: np.ndarray, nz: np.ndarray, e_eff: float,
                  r_eff: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                         bool, bool]:
    """The active set A = {h < delta} of a Newton iteration and the data of its bordered step
    (halfspace._newton_direction): the indices of A, and on A S = sqrt(df/ddelta)
    [sqrt(N/m)] (hertz.normal_stiffness, R_eff per bump), the separations h [m], the load shares w = -n_z,
    the forces f [N] and displacements u [m]; whether a bump off A is still loaded (then h
    and u on A are not those of A's own loads), whether any bump on A is loaded."""
    m = 0
    for k in range(delta.size):
        if h[k] < delta[k]:
            m += 1
    idx = np.empty(m, np.int64)
    s, hp, w, fa, kf = np.empty(m), np.empty(m), np.empty(m), np.empty(m), np.empty(m)
    off_loaded = on_loaded = False
    j = 0
    for k in range(delta.size):
        if h[k] < delta[k]:
            idx[j] = k
            s[j] = math.sqrt(normal_stiffness(delta[k], e_eff, r_eff[k]))
            hp[j], w[j], fa[j], kf[j] = h[k], -nz[k], f[k], u[k]
            on_loaded = on_loaded or delta[k] > 0.0
            j += 1
        elif delta[k] > 0.0:
            off_loaded = True
    return idx, s, hp, w, fa, kf, off_loaded, on_loaded


@njit(cache=True)
def full_step(delta: np.ndarray, idx: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The step of every candidate's overlap [m]: x on the active set ``idx``, -delta off it."""
    step = -delta
    for j in range(idx.size):
        step[idx[j]] = x[j]
    return step


@njit(cache=True)
def load_row_start(s: np.ndarray, r0: np.ndarray, w: np.ndarray, f: np.ndarray, kf: np.ndarray,
                   err: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, bool]:
    """The bordered CG's right-hand side and start (hs_linear.newton_step): c = S w, b = S r0,
    and on the load row c.y = err the start y = beta f / S, beta = err / (w.f), with its
    residual b - op(y), op(y) = y + S beta K f from the known K f = kf; w.f <= 0: no start
    (False returned, y and the residual unset)."""
    m = s.size
    c, b = s * w, s * r0
    load = 0.0
    for k in range(m):
        load += w[k] * f[k]
    y, ru = np.zeros(m), np.empty(m)
    if not load > 0.0:
        return c, b, y, ru, False
    beta = err / load
    for k in range(m):
        y[k] = beta * f[k] / s[k] if s[k] > 0.0 else 0.0
        ru[k] = b[k] - (y[k] + s[k] * (beta * kf[k]))
    return c, b, y, ru, True


@njit(cache=True)
def cg_start(s: np.ndarray, ru: np.ndarray, c: np.ndarray, cc: float, b: np.ndarray, flat: np.ndarray,
             sites: np.ndarray) -> tuple[np.ndarray, np.ndarray, float, float]:
    """The CG's projected residual r = ru - c (c.ru)/cc (ru when cc = 0), first direction
    p = r with S p written at ``flat`` of ``sites``, r.r and b.b (hs_linear.grid_cg)."""
    m = ru.size
    g = 0.0
    if cc > 0.0:
        for k in range(m):
            g += c[k] * ru[k]
        g /= cc
    r, p = np.empty(m), np.empty(m)
    rr = bb = 0.0
    for k in range(m):
        r[k] = ru[k] - c[k] * g
        p[k] = r[k]
        sites[flat[k]] = s[k] * p[k]
        rr += r[k] * r[k]
        bb += b[k] * b[k]
    return r, p, rr, bb


@njit(cache=True)
def newton_x(r0: np.ndarray, w: np.ndarray, dz: float, b: np.ndarray, ru: np.ndarray, y: np.ndarray,
             s: np.ndarray) -> tuple[np.ndarray, bool]:
    """The Newton step x = r0 + w dz - K(S y) [m] with K(S y) = (b - ru - y) / S from the CG's
    recurrence (op(y) = b - ru, no product); False where some S = 0 (then it needs one)."""
    x = np.empty(r0.size)
    for k in range(r0.size):
        if not s[k] > 0.0:
            return x, False
        x[k] = r0[k] + dz * w[k] - (b[k] - ru[k] - y[k]) / s[k]
    return x, True


@njit(cache=True)
def contact_vectors(dx: np.ndarray, dy: np.ndarray, pz_rel: np.ndarray, r_sum: np.ndarray, zeta: float, idx: np.ndarray,
                    mu: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The unit centre lines n = d/|d| (slider -> bump), the tangents t = (e_x - n_x n) /
    sqrt(1 - n_x^2) of +x in their planes (m, 3), and the force directions n + mu t of the
    bumps ``idx`` at approach zeta [m], d = (dx, dy, dz - max dz + zeta - R_sum) (halfspace.Disc.vectors;
    dz the apex offsets, R_sum = R_k + R_s per bump)."""
    m = idx.size
    n, t, direction = np.empty((m, 3)), np.empty((m, 3)), np.empty((m, 3))
    for j in range(m):
        k = idx[j]
        d_z = pz_rel[k] + zeta - r_sum[k]
        r = math.sqrt(dx[k] * dx[k] + dy[k] * dy[k] + d_z * d_z)
        nx, ny, nz = dx[k] / r, dy[k] / r, d_z / r
        st = math.sqrt(1.0 - nx * nx)
        n[j, 0], n[j, 1], n[j, 2] = nx, ny, nz
        t[j, 0], t[j, 1], t[j, 2] = st, -nx * ny / st, -nx * nz / st
        for a in range(3):
            direction[j, a] = n[j, a] + mu[j] * t[j, a]
    return n, t, direction


@njit(cache=True)
def converged_state(sel: np.ndarray, delta: np.ndarray, delta0: np.ndarray, h: np.ndarray, u: np.ndarray,
                    f: np.ndarray, hi: np.ndarray, mu: np.ndarray, c_body: float, sub: float, e_eff: float,
                    r_eff: np.ndarray, store_delta: np.ndarray, store_hi: np.ndarray, store_mu: np.ndarray,
                    store_disp: np.ndarray) -> tuple[np.ndarray, ...]:
    """halfspace._state's arrays: the converged overlaps delta, switches hi, coefficients mu and elastic
    displacements U = delta0 - delta + h [m] of the candidates stored at ``sel`` of the
    ``store_*`` arrays; per touching bump (f > 0) its index among the candidates, force
    [N], mu, switch, displacement (0, 0, -(sub (u - c_b f) + c_b f)) [m] (sub: the
    substrate's share of the normal compliance, c_b [m/N] the cap's), P_max [Pa]
    (hertz.peak_pressure, R_eff per candidate) and overlap [m]."""
    m = 0
    for k in range(sel.size):
        store_delta[sel[k]], store_hi[sel[k]], store_mu[sel[k]] = delta[k], hi[k], mu[k]
        store_disp[sel[k]] = delta0[k] - delta[k] + h[k]
        if f[k] > 0.0:
            m += 1
    touch = np.empty(m, np.int64)
    ft, mut, pmax, ov = np.empty(m), np.empty(m), np.empty(m), np.empty(m)
    hit = np.empty(m, np.bool_)
    disp = np.zeros((m, 3))
    j = 0
    for k in range(sel.size):
        if f[k] > 0.0:
            touch[j], ft[j], mut[j], hit[j], ov[j] = k, f[k], mu[k], hi[k], delta[k]
            disp[j, 2] = -(sub * (u[k] - c_body * f[k]) + c_body * f[k])
            pmax[j] = peak_pressure(f[k], e_eff, r_eff[k])
            j += 1
    return touch, ft, mut, hit, disp, pmax, ov
