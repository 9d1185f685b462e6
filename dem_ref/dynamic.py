"""The paper's dynamic protocol (docs/model.md section 2, "Protocol (dynamic)").

The slider (translations x and z; y held, no rotations) is pressed with F_N for
``equilibration_time``, then a support pulls it along x at ``sliding_velocity`` through a
spring of stiffness ``pulling_stiffness``; friction = the mean spring force over the
sliding phase. Particles: Hertz normal force with viscoelastic damping, the modified
Mindlin tangential force with its history, mu(P_max) per contact at every step,
tethers, global viscous damping. Velocity Verlet. Each bump has its own apex radius R_k
(docs/model.md section 1, "Radii of their own"): its R_eff, R_k + R_s and f_crit; the
particles keep the nominal mass (it sets the protocol's time scale, not the quasi-static
state the protocol converges to).

Cheaper settings, each checked in tests/dem/test_dynamic.py against the plain protocol:
- ``integrate = "near"``: only particles whose site lies within the reach of the slider
  (plus a margin) are integrated; the others are at rest (ahead) or can no longer be
  touched (behind). The lattice itself only covers the band the slider sweeps.
- ``timestep_rule = "stability"``: dt = stability_fraction * 2 / omega_max, with
  omega_max the fastest mode estimated from the quasi-static contact stiffnesses
  (slider on all its contacts, normal and tangential; a particle on its tethers and
  contact). Velocity Verlet is stable for omega dt < 2.
- ``start = "equilibrium"``: particles and slider start at the quasi-static state, so
  the equilibration phase may be short.
"""
from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numba import njit

from . import hertz
from .coating import contact_mu, friction_coefficient_jit, pointwise_mu_of_force, switched
from .contact import bump_constants
from .errors import InputError
from .hertz import contact_radius_jit, damping_coefficient_jit, normal_force_jit, peak_pressure_jit
from .lattice import Bumps
from .mindlin import tangential_stiffness, tangential_stiffness_jit, update_history
from .period import PointResult
from .quasistatic import QuasiStatic
from .sizing import check_dynamic
from .tethers import tether_force_jit, viscous_force_jit

if TYPE_CHECKING:
    from .params import DemScene

# accumulator slots
A_SPRING, A_NSTEP, A_SAMPLES, A_NC, A_PSUM, A_PSQ, A_PMAX, A_RAD, A_LEAK = range(9)
# parameter slots (prm) and the per-bump columns (kb: each bump's own radius, contact.BumpConstants)
(P_E, P_G, P_MP, P_MEFF, P_TAU, P_KX, P_KZ, P_ETAN, P_ETAT, P_MULO, P_MUHI, P_PCRIT, P_REACH, P_PITCH,
 P_POINTWISE) = range(15)
K_RSUM, K_REFF, K_FCRIT = range(3)


@njit(cache=True)
def _forces(i0, i1, sx, sy, sz, kb, u, v, xi, touching, fp, slider, vslider, y_s, prm, dt, stats):
    """Contact, tether and damping forces on particles [i0, i1) and the contact force on the slider.

    sz: each sphere's centre height [m] (lattice.Bumps.centre_heights); kb[i] = [R_k + R_s,
    R_eff, f_crit] of particle i's own apex radius R_k (K_* slots; f_crit [N] the Hertz force
    at P_crit); prm the P_* slots (pointwise 1: the pointwise rule's mu from the force,
    coating.pointwise_mu_of_force; else per bump, coating.friction_coefficient_jit). stats
    receives [contacts, sum P_max, sum P_max^2, max P_max, radius, leak]. Returns the contact
    force on the slider (fx, fz).
    """
    e_eff, g_eff, m_p, m_eff, tau = prm[P_E], prm[P_G], prm[P_MP], prm[P_MEFF], prm[P_TAU]
    kx, kz, eta_n0, eta_t0 = prm[P_KX], prm[P_KZ], prm[P_ETAN], prm[P_ETAT]
    mu_lo, mu_hi, p_crit, reach = prm[P_MULO], prm[P_MUHI], prm[P_PCRIT], prm[P_REACH]
    pointwise = prm[P_POINTWISE] > 0.5
    n = np.empty(3)
    vt = np.empty(3)
    ft = np.empty(3)
    fsx = 0.0
    fsz = 0.0
    for k in range(6):
        stats[k] = 0.0
    for i in range(i0, i1):
        fp[i, 0] = tether_force_jit(u[i, 0], kx) + viscous_force_jit(m_p, v[i, 0], tau)
        fp[i, 1] = tether_force_jit(u[i, 1], kx) + viscous_force_jit(m_p, v[i, 1], tau)
        fp[i, 2] = tether_force_jit(u[i, 2], kz) + viscous_force_jit(m_p, v[i, 2], tau)
        dx = sx[i] + u[i, 0] - slider[0]
        dy = sy[i] + u[i, 1] - y_s
        dz = sz[i] + u[i, 2] - slider[1]
        ll = math.sqrt(dx * dx + dy * dy + dz * dz)
        r_eff = kb[i, K_REFF]
        delta = kb[i, K_RSUM] - ll
        if delta <= 0.0:
            touching[i] = False
            xi[i, 0] = xi[i, 1] = xi[i, 2] = 0.0
            continue
        if not touching[i]:
            touching[i] = True
            xi[i, 0] = xi[i, 1] = xi[i, 2] = 0.0
        n[0], n[1], n[2] = dx / ll, dy / ll, dz / ll
        a = contact_radius_jit(delta, r_eff)
        f_n = normal_force_jit(delta, e_eff, r_eff)
        rvx, rvy, rvz = v[i, 0] - vslider[0], v[i, 1], v[i, 2] - vslider[1]
        vn = rvx * n[0] + rvy * n[1] + rvz * n[2]
        vt[0], vt[1], vt[2] = rvx - vn * n[0], rvy - vn * n[1], rvz - vn * n[2]
        fnd = f_n - damping_coefficient_jit(eta_n0, a, m_eff) * vn
        p = peak_pressure_jit(f_n, e_eff, r_eff)
        if pointwise:
            mu = pointwise_mu_of_force(f_n, kb[i, K_FCRIT], mu_lo, mu_hi)
        else:
            mu = friction_coefficient_jit(p, mu_lo, mu_hi, p_crit)
        update_history(xi[i], n, vt, dt, tangential_stiffness_jit(g_eff, a), mu * f_n, ft)
        eta_t = damping_coefficient_jit(eta_t0, a, m_eff)
        cx = fnd * n[0] + ft[0] - eta_t * vt[0]
        cy = fnd * n[1] + ft[1] - eta_t * vt[1]
        cz = fnd * n[2] + ft[2] - eta_t * vt[2]
        fp[i, 0] += cx
        fp[i, 1] += cy
        fp[i, 2] += cz
        fsx -= cx
        fsz -= cz
        stats[0] += 1.0
        stats[1] += p
        stats[2] += p * p
        stats[3] = max(stats[3], p)
        stats[4] = max(stats[4], math.sqrt(dx * dx + dy * dy))
        if abs(sx[i] - slider[0]) > reach:
            stats[5] += 1.0
    return fsx, fsz


@njit(cache=True)
def _advance(i0, i1, sx, x, half_width):
    """Move the window [i0, i1) of x-sorted sites forward to cover x +- half_width."""
    n_all = sx.shape[0]
    while i1 < n_all and sx[i1] < x + half_width:
        i1 += 1
    while i0 < i1 and sx[i0] < x - half_width:
        i0 += 1
    return i0, i1


@njit(cache=True)
def _slider_force(fsx, fsz, t, t_eq, v_pull, k_pull, f_load, m_s, tau, slider, vslider, fs):
    """Total force on the slider into fs = [x, z]: contacts, pulling spring, load, damping.

    The support stands still until t_eq, then moves at v_pull. Returns the spring force.
    """
    x_sup = v_pull * (t - t_eq) if t > t_eq else 0.0
    spring = k_pull * (x_sup - slider[0])
    fs[0] = fsx + spring + viscous_force_jit(m_s, vslider[0], tau)
    fs[1] = fsz - f_load + viscous_force_jit(m_s, vslider[1], tau)
    return spring


@njit(cache=True)
def run_steps(n_steps: int, t: float, dt: float, t_eq: float, v_pull: float, k_pull: float, f_load: float,
              m_s: float, sample_steps: int, step0: int, sx: np.ndarray, sy: np.ndarray, sz: np.ndarray,
              kb: np.ndarray, u: np.ndarray, v: np.ndarray, xi: np.ndarray, touching: np.ndarray, fp: np.ndarray,
              slider: np.ndarray, vslider: np.ndarray, y_s: float, prm: np.ndarray, near: bool,
              acc: np.ndarray, trace: np.ndarray, window: np.ndarray) -> float:
    """Advance the system n_steps of velocity Verlet from time t; returns the new time.

    slider = [X, Z], vslider = [VX, VZ]; acc accumulates the sliding phase (see A_*),
    trace[k] = [t, spring force, Z, contacts] at every sample; window = [i0, i1] of the
    integrated particles (x-sorted), advanced with the slider when near is True.
    """
    stats = np.zeros(6)
    reach, tau, m_p, pitch = prm[P_REACH], prm[P_TAU], prm[P_MP], prm[P_PITCH]
    fs = np.empty(2)
    i0, i1 = window[0], window[1]
    if near:
        i0, i1 = _advance(i0, i1, sx, slider[0], reach + 2.0 * pitch)
    fsx, fsz = _forces(i0, i1, sx, sy, sz, kb, u, v, xi, touching, fp, slider, vslider, y_s, prm, dt, stats)
    _slider_force(fsx, fsz, t, t_eq, v_pull, k_pull, f_load, m_s, tau, slider, vslider, fs)
    h = 0.5 * dt / m_p
    for step in range(n_steps):
        for i in range(i0, i1):
            for k in range(3):
                v[i, k] += h * fp[i, k]
                u[i, k] += dt * v[i, k]
        for k in range(2):
            vslider[k] += 0.5 * dt * fs[k] / m_s
            slider[k] += dt * vslider[k]
        t += dt
        if near:
            i0, i1 = _advance(i0, i1, sx, slider[0], reach + 2.0 * pitch)
        fsx, fsz = _forces(i0, i1, sx, sy, sz, kb, u, v, xi, touching, fp, slider, vslider, y_s, prm, dt, stats)
        spring = _slider_force(fsx, fsz, t, t_eq, v_pull, k_pull, f_load, m_s, tau, slider, vslider, fs)
        for i in range(i0, i1):
            for k in range(3):
                v[i, k] += h * fp[i, k]
        for k in range(2):
            vslider[k] += 0.5 * dt * fs[k] / m_s
        acc[A_LEAK] += stats[5]
        if t > t_eq:
            acc[A_SPRING] += spring
            acc[A_NSTEP] += 1.0
            if (step0 + step) % sample_steps == 0:
                acc[A_SAMPLES] += 1.0
                acc[A_NC] += stats[0]
                acc[A_PSUM] += stats[1]
                acc[A_PSQ] += stats[2]
                acc[A_PMAX] = max(acc[A_PMAX], stats[3])
                acc[A_RAD] += stats[4]
        if (step0 + step) % sample_steps == 0:
            k = int((step0 + step) // sample_steps)
            if k < trace.shape[0]:
                trace[k, 0] = t
                trace[k, 1] = spring
                trace[k, 2] = slider[1]
                trace[k, 3] = stats[0]
    window[0], window[1] = i0, i1
    return t


@dataclass
class Particles:
    """The bumps of a dynamic run, x-sorted: rest sites (sx, sy) [m], apex offsets dz [m] and
    sphere centre heights sz [m] (lattice.Bumps.centre_heights), each bump's kb = [R_k + R_s,
    R_eff, f_crit] (K_* columns, of its own radius), ids, tether displacements u [m],
    velocities v [m/s], Mindlin histories xi [m], contact flags, forces fp [N]; the slider's
    (x, z) [m] and the reach [m] beyond which a contact counts as a leak."""
    sx: np.ndarray
    sy: np.ndarray
    dz: np.ndarray
    sz: np.ndarray
    kb: np.ndarray
    ids: np.ndarray
    u: np.ndarray
    v: np.ndarray
    xi: np.ndarray
    touching: np.ndarray
    fp: np.ndarray
    slider: np.ndarray
    reach: float


class Dynamic:
    """The dynamic protocol for one scene; ``solve(f_n)`` returns a period.PointResult."""

    def __init__(self, scene: DemScene, progress: Callable[[str], object] | None = None) -> None:
        if scene.tethers.model != "tethered":
            raise InputError(f"tethers.model = {scene.tethers.model!r} with dem.mode = 'dynamic': the "
                             "dynamic protocol has independent tethers only; use mode = 'quasistatic' "
                             "or model = 'tethered'")
        self.scene = scene
        self.qs = QuasiStatic(scene)     # refuses a flat lattice; gives the start state and reach
        self.c = self.qs.c
        self.progress = progress

    def timestep(self, qs_state: Mapping[str, Any]) -> float:
        """The scene's dt, or stability_fraction * 2 / omega_max from the quasi-static state."""
        d = self.scene.dem
        return d.timestep if d.timestep_rule == "fixed" else d.stability_fraction * 2.0 / self.omega_max(qs_state)

    def omega_max(self, st: Mapping[str, Any]) -> float:
        """Fastest mode [rad/s]: slider on all contacts (normal, tangential) or one particle."""
        c, sc = self.c, self.scene
        r_eff = hertz.effective_radius(st["bump_radius"], sc.slider.radius)
        delta = hertz.overlap(st["force"], c.e_eff, r_eff)
        a = hertz.contact_radius(delta, r_eff)
        k_n = hertz.normal_stiffness(delta, c.e_eff, r_eff)
        k_t = tangential_stiffness(c.g_eff, a)
        w_slider_z = math.sqrt(np.sum(k_n) / sc.slider.mass)
        w_slider_x = math.sqrt((np.sum(k_t) + sc.dem.pulling_stiffness) / sc.slider.mass)
        k_part = max(sc.tethers.k_z, sc.tethers.k_xy) + max(k_n.max(initial=0.0), k_t.max(initial=0.0))
        w_part = math.sqrt(k_part / c.m_eff)
        return max(w_slider_z, w_slider_x, w_part)

    def solve(self, f_n: float) -> PointResult:
        """The paper's protocol at normal load f_n [N] (module doc): the PointResult of the
        quasi-static solver, averaged over the sliding phase."""
        t0 = time.perf_counter()
        check_dynamic(self, f_n)                # before anything is built (dem_ref.sizing)
        st = self.qs.solve_at(f_n, 0.0)
        dt = self.timestep(st)
        check_dynamic(self, f_n, dt, self._reach(st))
        ps = self._particles(st)
        acc, trace, n_steps = self._integrate(f_n, dt, ps)
        return self._result(f_n, dt, ps, acc, trace, n_steps, t0)

    def _reach(self, st):
        """The quasi-static contact radius of state ``st`` with margin [m]: 1.3 a + 3 p (a contact
        beyond it is counted as a leak)."""
        return 1.3 * np.max(np.hypot(st["site"][:, 0], st["site"][:, 1])) + 3.0 * self.scene.pattern.pitch

    def _particles(self, st):
        """The bumps along the slider's path, x-sorted, at rest: displaced to the
        quasi-static state ``st`` with the slider at its height ([dem] start "equilibrium"),
        or undisplaced with the slider just touching the highest ("contact")."""
        sc, c = self.scene, self.c
        reach = self._reach(st)
        slide = sc.dem.sliding_velocity * sc.dem.sliding_time
        bumps = Bumps(sc.pattern, -reach - 2 * sc.pattern.pitch, slide + reach + 2 * sc.pattern.pitch,
                      -reach, reach)
        order = np.argsort(bumps.xy[:, 0], kind="stable")
        n = len(order)
        own = bump_constants(bumps.radius[order], sc.slider, c, sc.coating)
        ps = Particles(sx=bumps.xy[order, 0].copy(), sy=bumps.xy[order, 1].copy(), dz=bumps.dz[order].copy(),
                       sz=bumps.centre_heights(sc.pattern.bump_radius)[order],
                       kb=np.ascontiguousarray(np.column_stack([own.r_sum, own.r_eff, own.f_crit])),
                       ids=bumps.ids[order], u=np.zeros((n, 3)), v=np.zeros((n, 3)), xi=np.zeros((n, 3)),
                       touching=np.zeros(n, dtype=np.bool_), fp=np.zeros((n, 3)), slider=np.array([0.0, 0.0]),
                       reach=reach)
        if sc.dem.start == "equilibrium":
            pos = {int(k): j for j, k in enumerate(ps.ids)}
            for k, disp in zip(st["ids"], st["displacement"]):
                ps.u[pos[int(k)]] = disp
            ps.slider[1] = st["z"]
        else:
            near_axis = ps.sx ** 2 + ps.sy ** 2 < reach ** 2
            r_sum = ps.kb[near_axis, K_RSUM]
            ps.slider[1] = np.max(np.sqrt(np.maximum(r_sum ** 2 - ps.sx[near_axis] ** 2
                                                     - ps.sy[near_axis] ** 2, 0.0)) + ps.sz[near_axis])
        return ps

    def _integrate(self, f_n, dt, ps):
        """Velocity Verlet over equilibration and sliding (run_steps in chunks, progress every
        5 s); returns the accumulators, the sampled trace and the number of steps."""
        sc, d, c = self.scene, self.scene.dem, self.c
        prm = np.array([c.e_eff, c.g_eff, c.m_particle, c.m_eff, d.damping_time,
                        sc.tethers.k_xy, sc.tethers.k_z, d.normal_damping, d.tangential_damping,
                        sc.coating.mu_low, sc.coating.mu_high, sc.coating.p_crit, ps.reach, sc.pattern.pitch,
                        float(sc.coating.friction_rule == "pointwise")])
        n_steps = int(math.ceil((d.equilibration_time + d.sliding_time) / dt))
        sample_steps = max(1, int(round(d.sample_every / dt)))
        trace = np.full((n_steps // sample_steps + 2, 4), np.nan)
        acc = np.zeros(9)
        near = d.integrate == "near"
        window = np.array([0, len(ps.sx)]) if not near else np.array([0, 0])
        vslider = np.zeros(2)
        t, done, chunk, last = 0.0, 0, 200_000, time.perf_counter()
        while done < n_steps:
            m = min(chunk, n_steps - done)
            t = run_steps(m, t, dt, d.equilibration_time, d.sliding_velocity, d.pulling_stiffness,
                          f_n, sc.slider.mass, sample_steps, done, ps.sx, ps.sy, ps.sz, ps.kb, ps.u, ps.v, ps.xi,
                          ps.touching, ps.fp, ps.slider, vslider, 0.0, prm, near, acc, trace, window)
            done += m
            if not np.isfinite(ps.slider).all():
                raise RuntimeError(f"dynamic run diverged at t = {t:.3g} s (dt = {dt:.3g} s); "
                                   "use a smaller [dem] timestep or stability_fraction")
            if self.progress and time.perf_counter() - last > 5.0:
                last = time.perf_counter()
                self.progress(f"dynamic F_N={f_n:g} N: {100 * done / n_steps:.0f}% of {n_steps} steps")
        return acc, trace, n_steps

    def _result(self, f_n, dt, ps, acc, trace, n_steps, t0):
        """The PointResult: sliding-phase averages of the accumulators, the final contacts."""
        ns = max(acc[A_SAMPLES], 1.0)
        pmean = acc[A_PSUM] / max(acc[A_NC], 1.0)
        pstd = math.sqrt(max(acc[A_PSQ] / max(acc[A_NC], 1.0) - pmean ** 2, 0.0))
        friction = acc[A_SPRING] / max(acc[A_NSTEP], 1.0)
        sel = ps.touching
        contacts = dict(ids=ps.ids[sel], site=np.column_stack([ps.sx[sel], ps.sy[sel]]), dz=ps.dz[sel],
                        displacement=ps.u[sel], trace=trace[np.isfinite(trace[:, 0])],
                        slider=np.array([ps.slider[0], 0.0, ps.slider[1]]))
        contacts.update(self._contact_state(ps.sx[sel], ps.sy[sel], ps.sz[sel], ps.kb[sel], ps.u[sel], ps.slider))
        return PointResult(
            normal_load=float(f_n), n_contacts=float(acc[A_NC] / ns), contact_radius=float(acc[A_RAD] / ns),
            pmax_mean=float(pmean), pmax_std=float(pstd), pmax_max=float(acc[A_PMAX]),
            friction_force=float(friction), cof=float(friction / f_n),
            friction_force_x=float(friction), approach=float("nan"),
            switched=bool(switched(acc[A_PMAX], self.scene.coating.p_crit)),
            wall_time=time.perf_counter() - t0, iterations=int(n_steps), contacts=contacts,
            extra=dict(timestep=dt, steps=int(n_steps), particles=len(ps.sx), leaks=int(acc[A_LEAK]),
                       friction_rule=self.scene.coating.friction_rule))

    def _contact_state(self, sx, sy, sz, kb, u, slider):
        """Normal force, P_max and mu of the final contacts (the per-contact arrays), each of
        its own radius (kb)."""
        c, co = self.c, self.scene.coating
        d = np.column_stack([sx + u[:, 0] - slider[0], sy + u[:, 1], sz + u[:, 2] - slider[1]])
        dist = np.linalg.norm(d, axis=1)
        f = hertz.normal_force(kb[:, K_RSUM] - dist, c.e_eff, kb[:, K_REFF])
        p = hertz.peak_pressure(f, c.e_eff, kb[:, K_REFF])
        return dict(force=f, pmax=p, mu=contact_mu(p, co),
                    normal=d / dist[:, None])
