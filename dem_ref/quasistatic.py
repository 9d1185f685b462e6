"""Quasi-static tethered-particle solver (docs/model.md section 2, "Quasi-static limit").

For a slider position (X, Y) the slider height Z is found such that the vertical
contact forces add up to F_N (normal-load control). Every particle is in full 3D
equilibrium between its tethers (K_x, K_y, K_z) and its contact force
f (n + mu t): the Hertz force f = k_H delta^1.5 along the centre line n, plus the
full-sliding Coulomb force mu(P_max) f along t, the tangent-plane direction of the
slider's motion (+x). The contact's own geometry closes the loop: delta follows from
the displaced particle centre. Friction and contact statistics are averaged over
``dem.qs_positions`` slider positions along one lattice period.

Tolerances: each particle's overlap is solved to 1e-12 relative (safeguarded Newton
on s = sqrt(delta), so delta to ~2e-12), the direction n to 1e-10 (its effect on f is
~1e-12), the load balance to 1e-10 F_N (1e-8 where the evaluation noise or a contact
at P_crit stops it; each point records its largest residual as load_residual). These
are 1e6 below the model's own scatter (a fraction of a per cent from the lattice).
"""
from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field, fields

import numpy as np
from numba import njit, prange

from .analytic import series_model
from .coating import pointwise_mu, switched_jit
from .contact import contact_constants
from .errors import InputError
from .hertz import peak_pressure
from .lattice import Bumps
from .params import hex_period
from .transition import BELOW_ONE

LOAD_TOL = 1e-10       # relative residual of sum f_z = F_N
S_TOL = 1e-12          # relative step in s = sqrt(delta) that ends a particle's Newton
N_TOL = 1e-10          # change of the contact normal that ends the direction iteration
NOISE_TOL = 1e-8       # relative residual accepted once Z is bracketed to 1e-15: the
                       # particle tolerances above leave ~1e-10 of noise in sum f_z
MAX_Z_ITER = 200
MU_TOL = 1e-12         # pointwise rule: change of a contact's mu that ends its fixed point
                       # (its force then moves by ~1e-14 relative through the tilt)
MAX_MU_ITER = 50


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
def _particle(d0x, d0y, d0z, kx, ky, kz, r_sum, k_h, mu, res, warm):
    """Equilibrium of one particle whose rest centre sits at d0 from the slider centre.

    Writes res = [f, mx, my, mz, ux, uy, uz, nx, ny, nz, df/dZ]: Hertz force f [N],
    force direction m = n + mu t (force on the particle is f m), displacement u [m],
    contact normal n (slider -> particle) and the derivative of f with respect to the
    slider height Z. ``warm`` = [s, nx, ny, nz] of an earlier solve (s <= 0: none) is
    the starting point and receives the new one. Returns False when it does not touch.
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
    f = 0.0
    dphi = 1.0
    mx = my = mz = qx = qy = qz = 0.0
    for _outer in range(8):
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
        if ex * ex + ey * ey + ez * ez < N_TOL * N_TOL:
            break
    res[0] = f
    res[1], res[2], res[3] = mx, my, mz
    res[4], res[5], res[6] = f * qx, f * qy, f * qz
    res[7], res[8], res[9] = nx, ny, nz
    res[10] = 3.0 * k_h * s * s / dphi * (d0z / l0)
    warm[0], warm[1], warm[2], warm[3] = s, nx, ny, nz
    return True


@njit(cache=True)
def _pointwise_particle(d0x, d0y, d0z, kx, ky, kz, r_sum, k_h, mu_low, mu_high, f_crit, res, warm):
    """_particle under the pointwise rule: mu = mu_low + (mu_high - mu_low) [1 - f_crit/f]_+
    (coating.pointwise_mu of P_max / P_crit = (f / f_crit)^(1/3)) of the
    contact's own force f, by fixed point from the warm start's force (|d mu / d ln f| <=
    mu_high - mu_low, and f moves with mu only through the tilt of its direction, so each
    pass gains about two digits) until mu moves by at most MU_TOL. Returns (touches, mu)."""
    s = warm[0]
    mu = pointwise_mu(s * (k_h / f_crit) ** (1.0 / 3.0), mu_low, mu_high) if s > 0.0 else mu_low
    for _it in range(MAX_MU_ITER):
        if not _particle(d0x, d0y, d0z, kx, ky, kz, r_sum, k_h, mu, res, warm):
            return False, mu
        mu_new = pointwise_mu((res[0] / f_crit) ** (1.0 / 3.0), mu_low, mu_high)
        if abs(mu_new - mu) <= MU_TOL:
            break
        mu = mu_new
    return True, mu


@njit(cache=True, parallel=True)
def _load(px, py, pz, X, Y, Z, kx, ky, kz, r_sum, k_h, mu_low, mu_high, f_crit, pointwise, out, mu_out,
          sw, warm):
    """Total vertical contact force on the slider at height Z and its derivative dG/dZ.

    Per-bump rule: a contact's coefficient is mu_high when its own force reaches f_crit:
    solved with the coefficient of its previous state, then once more with the other one
    if that contradicts; a contact that contradicts both ways sits at P_crit and counts as
    switched (mu_high). Pointwise rule (``pointwise``): _pointwise_particle, switched where
    f >= f_crit.
    """
    g = 0.0
    dg = 0.0
    for i in prange(px.shape[0]):
        res = out[i]
        if pointwise:
            touches, mu = _pointwise_particle(px[i] - X, py[i] - Y, pz[i] - Z, kx, ky, kz, r_sum, k_h,
                                              mu_low, mu_high, f_crit, res, warm[i])
            if not touches:
                res[:] = 0.0
                mu_out[i] = 0.0
                sw[i] = False
                continue
            sw[i] = switched_jit(res[0], f_crit)
            mu_out[i] = mu
            g -= res[0] * res[3]
            dg -= res[10] * res[3]
            continue
        hi = sw[i]
        if not _particle(px[i] - X, py[i] - Y, pz[i] - Z, kx, ky, kz, r_sum, k_h,
                         mu_high if hi else mu_low, res, warm[i]):
            res[:] = 0.0
            mu_out[i] = 0.0
            sw[i] = False
            continue
        if switched_jit(res[0], f_crit) != hi:
            hi = not hi
            _particle(px[i] - X, py[i] - Y, pz[i] - Z, kx, ky, kz, r_sum, k_h,
                      mu_high if hi else mu_low, res, warm[i])
            if switched_jit(res[0], f_crit) != hi and not hi:
                hi = True
                _particle(px[i] - X, py[i] - Y, pz[i] - Z, kx, ky, kz, r_sum, k_h,
                          mu_high, res, warm[i])
        sw[i] = hi
        mu_out[i] = mu_high if hi else mu_low
        g -= res[0] * res[3]
        dg -= res[10] * res[3]
    return g, dg


@njit(cache=True)
def solve_position(px, py, pz, X, Y, f_n, z_guess, kx, ky, kz, r_sum, k_h,
                   mu_low, mu_high, f_crit, pointwise, out, mu_out, sw, warm):
    """Slider height Z [m] at which the contacts carry f_n [N]: safeguarded Newton on Z.

    Converged: residual below LOAD_TOL f_n, or Z bracketed to 1e-15 with a residual
    below NOISE_TOL f_n plus the largest jump a mu switch can cause.

    Returns (Z, iterations, converged, residual / f_n). ``out`` (n, 11) receives each particle's
    state as in _particle, ``mu_out`` its friction coefficient (``pointwise``: the pointwise
    rule, else per bump), ``sw`` whether its pressure reached P_crit; ``sw`` and ``warm``
    (n, 4) also carry a starting guess in.
    """
    z_hi = np.max(pz) + r_sum          # above this nothing touches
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


@dataclass
class ContactState(Mapping):
    """The equilibrium at one slider position (solve_at of both reductions): slider height
    z [m], solver iterations and relative load residual, the candidate disc's radius [m];
    per contact (n,): ids, rest site (x, y) [m], height offset dz [m], normal force [N],
    force direction m = n + mu t, displacement [m] (3,), centre line n, mu, switched, P_max
    [Pa]; the half-space solver adds the local Hertz overlap [m] and its separation
    residual [m]. Read as attributes or, like the dict it replaces, by key."""
    z: float
    iterations: int
    residual: float
    ids: np.ndarray
    site: np.ndarray
    dz: np.ndarray
    force: np.ndarray
    direction: np.ndarray
    displacement: np.ndarray
    normal: np.ndarray
    mu: np.ndarray
    switched: np.ndarray
    pmax: np.ndarray
    radius: float | None = None
    overlap: np.ndarray | None = None
    separation_residual: float | None = None

    def __getitem__(self, key):
        if key not in self.__dataclass_fields__ or getattr(self, key) is None:
            raise KeyError(key)
        return getattr(self, key)

    def __iter__(self):
        return iter(self._keys())

    def __len__(self):
        return len(self._keys())

    def _keys(self):
        return [f.name for f in fields(self) if getattr(self, f.name) is not None]


@dataclass
class PointResult:
    """One load point: statistics over the slider positions, per-contact arrays of position 0."""
    normal_load: float
    n_contacts: float
    contact_radius: float
    pmax_mean: float
    pmax_std: float
    pmax_max: float
    friction_force: float
    cof: float
    friction_force_x: float
    approach: float
    switched: bool
    wall_time: float
    iterations: int
    contacts: dict = field(default_factory=dict, repr=False)
    extra: dict = field(default_factory=dict)

    def summary(self):
        """The per-point keys of results.json (docs/model.md section 2, "Outputs"), SI: every field but the arrays."""
        scalars = {f.name: getattr(self, f.name) for f in fields(self) if f.name not in ("contacts", "extra")}
        return dict(scalars, **self.extra)


class PeriodSolver:
    """What every quasi-static reduction of a scene shares: contact constants, the slider
    positions along one lattice period, the bump region, and the period average.

    A subclass provides ``solve_at(f_n, x, y, z_guess, radius)`` returning the dict of
    per-contact arrays described in QuasiStatic.solve_at, and ``_new_bumps(old)`` for its
    per-bump warm-start state.
    """

    def __init__(self, scene):
        if scene.pattern.lattice != "hex":
            raise InputError("pattern.lattice = 'flat' has no bumps; the bump reductions "
                             "need lattice = 'hex'")
        self.scene = scene
        self.c = contact_constants(scene.pattern, scene.material, scene.slider, scene.coating)
        self.pointwise = scene.coating.friction_rule == "pointwise"
        self.series = series_model(scene.pattern, scene.tethers, scene.slider, self.c)
        period = hex_period(scene.pattern)
        self.period = period if period is not None else scene.pattern.pitch
        m = scene.dem.qs_positions
        self.positions = np.arange(m) * self.period / m
        self._bumps = None
        self._radius = 0.0

    def bumps(self, radius):
        """Bumps covering the slider's path over one period with a margin ``radius`` [m]."""
        if self._bumps is None or radius > self._radius:
            r = self._radius = radius * 1.25
            old = self._bumps
            self._bumps = Bumps(self.scene.pattern, -r, self.period + r, -r, r)
            self._pz = self._bumps.dz.copy()
            self._new_bumps(old)
        return self._bumps

    def _new_bumps(self, old):
        """Allocate per-bump warm-start state for a new self._bumps (``old``: the previous Bumps or None)."""

    def _in_disc(self, f_n, x, y, radius, solve):
        """Run ``solve(bumps, sel) -> (Z, result)`` on the bumps ``sel`` of the candidate disc
        around (x, y), enlarged until it provably holds every contact (``_disc_short``).
        Returns (bumps, sel, radius, result)."""
        if not f_n > 0:
            raise InputError(f"load.normal_load = {f_n!r} N: must be > 0")
        radius = radius or self._candidate_radius(f_n)
        for _attempt in range(20):
            b = self.bumps(radius + abs(x))
            sel = np.nonzero((b.xy[:, 0] - x) ** 2 + (b.xy[:, 1] - y) ** 2 < radius ** 2)[0]
            z, res = solve(b, sel)
            grow = self._disc_short(radius, z, res, x, y)
            if grow is None:
                break
            radius = max(grow, 1.25 * radius)
        return b, sel, radius, res

    def _disc_short(self, radius, z, res, x, y):
        """None when no bump outside the disc of ``radius`` [m] can touch at slider height z
        [m]: none has a rigid overlap (outside, tethers only push bumps away); else a larger
        radius to try."""
        return None if self.c.r_sum ** 2 < radius ** 2 + (z - np.max(self._pz)) ** 2 else 1.5 * radius

    def solve(self, f_n: float) -> PointResult:
        """One load point: solve every slider position along the period and average."""
        t0 = time.perf_counter()
        z_guess, radius, states = None, None, []
        for x in self.positions:
            st = self.solve_at(f_n, x, 0.0, z_guess, radius)
            z_guess, radius = st["z"], st["radius"]
            states.append(st)
        return period_average(f_n, states, self.positions, self.c.r_sum, t0,
                              dict(friction_rule=self.scene.coating.friction_rule))

    def peak_ratio(self, f_n: float) -> float:
        """The largest P_max / P_crit at load f_n [N] over solve()'s slider positions, in its
        order, stopping at the first position with a switched contact (the F_trans search's
        test; the period average is not needed). At least 1 when a contact switched (then
        a lower bound of the largest ratio), below 1 otherwise, so that
        ``peak_ratio(f) < 1`` is exactly ``superlubric(f)``. A superlubric load also sets
        ``last_superlubric`` = (f_n, the contacts averaged over the positions, the largest
        P_max [Pa]): solve(f_n)'s n_contacts and pmax_max, without the second solve."""
        z_guess = radius = None
        worst, p_crit, counts = 0.0, self.scene.coating.p_crit, []
        for x in self.positions:
            st = self.solve_at(f_n, x, 0.0, z_guess, radius)
            z_guess, radius = st["z"], st["radius"]
            self._check_range(f_n, st)
            counts.append(len(st["pmax"]))
            if len(st["pmax"]):
                worst = max(worst, float(np.max(st["pmax"])) / p_crit)
            if st["switched"].any():
                return max(worst, 1.0)
        self.last_superlubric = (f_n, float(np.mean(counts)), worst * p_crit)
        return min(worst, BELOW_ONE)

    def superlubric(self, f_n: float) -> bool:
        """True when no contact reaches P_crit at any slider position along the period."""
        return self.peak_ratio(f_n) < 1.0

    def _check_range(self, f_n, state):
        """Raise a RuntimeError when the state at f_n [N] lies outside the model's range (none here)."""


def period_average(f_n, states, positions, r_sum, t0, extra=None):
    """The PointResult of the solve_at states at ``positions`` (started at time t0)."""
    n = np.array([len(s["force"]) for s in states], dtype=float)
    pm = np.concatenate([s["pmax"] for s in states])
    sums = np.array([_position_sums(s["mu"], s["force"], s["normal"], s["direction"], s["site"],
                                    s["displacement"], x) for s, x in zip(states, positions)])
    diss, fx, rad = sums.T
    s0 = states[0]
    z_top = np.max(s0["dz"]) + r_sum if len(s0["dz"]) else np.nan
    friction = float(np.mean(diss))
    contacts = {k: s0[k] for k in ("ids", "site", "dz", "force", "direction", "displacement",
                                   "normal", "mu", "pmax")}
    contacts["slider"] = np.array([positions[0], 0.0, s0["z"]])
    return PointResult(
        normal_load=float(f_n), n_contacts=float(n.mean()), contact_radius=float(np.mean(rad)),
        pmax_mean=float(pm.mean()), pmax_std=float(pm.std()), pmax_max=float(pm.max()),
        friction_force=friction, cof=friction / f_n, friction_force_x=float(np.mean(fx)),
        approach=float(z_top - s0["z"]), switched=bool(any(s["switched"].any() for s in states)),
        wall_time=time.perf_counter() - t0, iterations=int(sum(s["iterations"] for s in states)),
        contacts=contacts, extra=dict(load_residual=float(max(abs(s["residual"]) for s in states)),
                                      **(extra or {})))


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
            if guess[0] is None:
                guess[0] = np.max(pz) + self.c.r_sum - self.series.approach(self.series.central_force(f_n))
            out = np.zeros((len(sel), 11))
            mu = np.zeros(len(sel))
            sw = self._sw[sel]
            warm = self._warm[sel]
            z, its, ok, resid = solve_position(px, py, pz, x, y, f_n, guess[0], t.k_xy, t.k_xy, t.k_z,
                                               self.c.r_sum, self.c.k_h, sc.coating.mu_low,
                                               sc.coating.mu_high, self.c.f_crit, self.pointwise,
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
                    pmax=peak_pressure(o[:, 0], self.c.e_eff, self.c.r_eff))


@njit(cache=True)
def _position_sums(mu, force, normal, direction, site, displacement, x):
    """One position's sums for period_average: the friction force sum_i mu_i f_i t_x,i [N]
    (t_x = sqrt(1 - n_x^2), the x component of the unit tangent along +x), the x force
    sum_i f_i m_x,i [N], and the contact radius max_i |r_i + u_i - (x, 0)| [m] (0 without
    contacts)."""
    diss = fx = rad = 0.0
    for k in range(force.size):
        diss += mu[k] * force[k] * math.sqrt(max(1.0 - normal[k, 0] * normal[k, 0], 0.0))
        fx += force[k] * direction[k, 0]
        rad = max(rad, math.hypot(site[k, 0] + displacement[k, 0] - x, site[k, 1] + displacement[k, 1]))
    return diss, fx, rad
