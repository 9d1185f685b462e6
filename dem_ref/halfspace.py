"""Quasi-static reduction with the bumps coupled through the elastic half-space (docs/halfspace.md).

Same lattice, caps, Hertz microcontacts and friction law as the tethered reduction
(quasistatic.py, docs/model.md section 2); the independent tethers are replaced by the two
elastic bodies (docs/model.md section 6, influence.py). For bump i with local Hertz overlap
delta_i >= 0 and force f_i = k_H delta_i^1.5 (hertz.normal_force), the separation left
at its apex is

    h_i = delta_i + c_b f_i + sum_j!=i f_j / (pi E_eff r_ij)
                  + beta_c sum_j!=i mu_j f_j dx_ij / r_ij^2 - delta0_i(Z),

delta0_i(Z) = R + R_s - |c_i - C| the rigid interference of the undeformed bodies (the
tethered model's overlap before its springs give way), c_b the cap's self compliance
(tethers.body_compliance). Complementarity on every candidate bump:
delta_i >= 0, h_i >= 0, delta_i h_i = 0; normal-load control: sum_i f_i (-m_z,i) = F_N
with m = n + mu t as in the tethered model (n the centre line of the undeformed bodies,
t the tangent of +x, mu(P_max) per contact).

Solver: semismooth Newton (primal-dual active set) on min(delta, h) = 0, the load a
bordered equation for the slider height Z. A Newton step on the active set A solves
J x = rhs, J = I + (K + C M) diag(df/ddelta), through the symmetric system
(I + S K S) y = S rhs - S C M S y, S^2 = df/ddelta = 2 E_eff a (hertz.normal_stiffness),
by conjugate gradients projected on the load row, the Cerruti part C M (zero for
identical materials) by defect correction to the same tolerance (hs_linear.py); every
product with K or C is a lattice FFT convolution (influence.LatticeGrid). Globalisation:
backtracking on the natural residual max(|min(delta, h)| / approach, |load| / F_N) with a
non-monotone escape; when every penetrating bump is unloaded (df/ddelta = 0, no load row)
the uncoupled step delta = -h. Friction states: Switches. Tolerances: |h_i| on A and the
penetration -h_i off A below H_TOL times the approach, the load to LOAD_TOL F_N; a point
that does not reach them raises RuntimeError naming the load and slider position.
Warm starts (_start_overlaps): delta = max(delta0 - U, 0) with the rigid interference
delta0 of the new position and U = delta0 - delta + h, the elastic displacement, taken
from the three positions before by quadratic extrapolation (equal steps); at a load's
first position two more are made by translating its U with the slider (_translated), so
every later position starts ~1e-4 of the approach from its solution and converges in two
Newton steps. A new load starts from a smooth profile (_initial_overlaps). The candidate
disc is checked by an elastic bound (_disc_short).

This module holds one concept, the half-space reduction's solver (its friction states
Switches and PointwiseShares, its candidate-disc frame Disc, the Newton iteration); its
linear algebra is hs_linear.py, its compiled per-bump loops hs_loops.py.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from .coating import switched
from .errors import OutOfRange
from .hertz import contact_radius, effective_radius, overlap, plane_strain_modulus, profile_peak, radius_at_force
from .hs_linear import newton_step
from .hs_loops import (
    active_system,
    contact_vectors,
    converged_state,
    extrapolate,
    farthest_touch,
    forces,
    frame,
    full_step,
    gaps,
    lift,
    load_moments,
    start_overlaps,
    stepped,
    update_shares,
    update_switches,
)
from .influence import DenseInfluence, LatticeInfluence, body_compliance, cerruti_coefficient
from .lattice import cap_height, id_index, lattice_of, neighbour_index, row_step
from .period import ContactState, PeriodSolver, PointResult
from .sites import density_lattice

if TYPE_CHECKING:
    from .contact import BumpConstants
    from .params import Coating, DemScene

H_TOL = 1e-10        # separation residual / rigid approach
LOAD_TOL = 1e-10     # relative load residual
MAX_NEWTON = 100
MAX_FLIPS = 3        # mu flips of one contact before it is fixed at mu_high
MU_TOL = 1e-15       # pointwise rule: change of a contact's mu counted as a change (round-off)
MAX_MICROCONTACT = 1 / 1.2   # largest Hertz radius / (p/2) of the coupling's range (a < p/2.4)


class Trial(NamedTuple):
    """One iterate of the complementarity solve: its merit (natural residual, nan when not
    evaluated), overlaps delta [m], approach zeta [m] from the top bump just touching, the
    z components nz, tz of the contact normals and tangents (Disc.vectors), the rigid
    interference delta0 [m] and its largest value delta0_max [m], and at delta the forces f
    [N], separations h [m], normal-load displacements u [m] and natural residual
    res = max |min(delta, h)| [m] (_separation), and under the pointwise rule the curvature
    kappa [1/m] the other contacts' loads give the substrate under each (None otherwise)."""
    merit: float
    delta: np.ndarray
    zeta: float
    nz: np.ndarray
    tz: np.ndarray
    delta0: np.ndarray
    delta0_max: float
    f: np.ndarray
    h: np.ndarray
    u: np.ndarray
    res: float
    kappa: np.ndarray | None = None


class ActiveSet(NamedTuple):
    """hs_loops.active_system of an iterate: the active set's indices among the candidates,
    and on it S [sqrt(N/m)], the separations h [m], the load shares w = -n_z, the forces f
    [N] and displacements u [m]; whether a bump off it is still loaded, whether any on it is."""
    idx: np.ndarray
    s: np.ndarray
    h: np.ndarray
    w: np.ndarray
    f: np.ndarray
    u: np.ndarray
    off_loaded: bool
    on_loaded: bool


class Disc:
    """The candidate bumps' fixed geometry in one solve: apex height offsets dz [m], each
    bump's R_k + R_s [m] and R_eff [m] (``r_sum``, ``r_eff``, from its BumpConstants) and
    offsets (dx, dy) [m] from the slider axis. The
    approach zeta is measured from Z_ref = max dz + R + R_s (``r_ref``, R = [pattern]
    bump_radius: the slider's centre with the top apex just touching), so that the rigid
    interference delta0 = R_k + R_s - |d| keeps its digits (|d| ~ 5 mm, delta0 ~ 10 nm)."""

    def __init__(self, r_ref: float, bumps: BumpConstants, pz: np.ndarray, dx: np.ndarray, dy: np.ndarray) -> None:
        self.r_sum, self.r_eff = bumps.r_sum, bumps.r_eff
        top = float(pz.max())
        self.z_ref = top + r_ref
        self.pz_rel = pz - top
        self.dx, self.dy = dx, dy
        self.rho2 = dx ** 2 + dy ** 2
        self._last: tuple[float | None, Any] = (None, None)     # (zeta, frame) of the last call

    def frame(self, zeta: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """(n_z, t_z, delta0 [m], max delta0 [m]) at approach zeta [m]: the z components of the contact frame's
        n and t (vectors), t_z = -n_x n_z / sqrt(1 - n_x^2), and the rigid interference (hs_loops.frame;
        the last zeta's kept: the warm start and the first trial ask for the same)."""
        if self._last[0] != zeta:
            self._last = (zeta, frame(self.pz_rel, self.rho2, self.dx, self.r_sum, zeta))
        return self._last[1]

    def vectors(self, zeta: float, idx: np.ndarray,
                mu: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The contact frames (n, t) (m, 3) of the bumps ``idx`` at approach zeta [m], and their
        force directions n + mu t (hs_loops.contact_vectors): the unit centre line n = d/|d|
        (slider -> bump) and the tangent t of +x in its plane, t = (e_x - n_x n) / sqrt(1 - n_x^2)."""
        return contact_vectors(self.dx, self.dy, self.pz_rel, self.r_sum, zeta, idx, mu)


class Switches:
    """The friction state of the candidate bumps of one solve under the per-bump rule
    (docs/model.md section 2): ``hi`` whether each carries mu_high, ``mu`` the coefficients.

    A contact carries mu_high when its force reaches f_crit (P_max >= P_crit), reversibly.
    Through the coupling (the load tilt mu t_z, the Cerruti term) a contact at P_crit can
    contradict both states and flip between Newton iterations; after MAX_FLIPS flips it is
    pinned at mu_high, the tethered solver's rule for a contact at P_crit. A pin is
    confirmed at convergence: a pinned contact below f_crit is released to mu_low once;
    only if it flips back is it left at mu_high (it then sits at P_crit both ways).
    An iteration that flipped a contact is not the last (``discrete``).
    """
    discrete = True

    def __init__(self, hi: np.ndarray, mu: np.ndarray | None, coating: Coating, f_crit: np.ndarray) -> None:
        self.hi, self.f_crit = hi, f_crit
        self._levels = (coating.mu_low, coating.mu_high)
        self.mu = self._mu()
        self.flips = np.zeros(len(hi), dtype=int)
        self.pinned = np.zeros(len(hi), dtype=np.bool_)
        self.released = np.zeros(len(hi), dtype=np.bool_)

    def _mu(self):
        return np.where(self.hi, self._levels[1], self._levels[0])

    def update(self, f: np.ndarray, kappa: np.ndarray | None) -> int:
        """Set each contact's state from its force f [N] (in place, hs_loops.update_switches;
        ``kappa`` unused: PointwiseShares' interface); returns how many states changed."""
        changed = update_switches(f, self.f_crit, self.hi, self.flips, self.pinned, MAX_FLIPS)
        if changed:
            self.mu = self._mu()
        return changed

    def release_unconfirmed(self, f: np.ndarray) -> bool:
        """Release the pinned contacts below f_crit that were never released; True if any."""
        if not self.pinned.any():
            return False
        sus = self.pinned & (f > 0.0) & ~switched(f, self.f_crit) & ~self.released
        if sus.any():
            self.hi = self.hi & ~sus
            self.pinned &= ~sus
            self.flips[sus] = MAX_FLIPS - 1
            self.released |= sus
            self.mu = self._mu()
        return bool(sus.any())


class PointwiseShares:
    """The friction state of the candidate bumps of one solve under the pointwise rule:
    each contact's mu = coating.pointwise_mu of its own pressure peak, (P_max' / P_crit)^3 =
    (f / f_crit) c (c = hertz.curved_force_factor of the curvature kappa the neighbours' loads
    give the substrate under it, Trial.kappa; 1 without the coupling), continuous in f,
    lagged by one Newton iteration (a fixed point
    that converges with the Newton iteration: mu moves with f only through the load tilt
    and the Cerruti term); ``hi`` where the Hertz P_max >= P_crit (the switch and F_trans
    keep the Hertz P_max of each force, as the continuum's). The interface of Switches; not
    ``discrete``: an iterate whose residuals, taken with the mu of its own forces, meet
    the tolerances is converged, however much mu moved."""
    discrete = False

    def __init__(self, hi: np.ndarray, mu: np.ndarray, coating: Coating, f_crit: np.ndarray,
                 r_eff: np.ndarray) -> None:
        self.hi, self.mu, self.f_crit, self.r_eff = hi, mu, f_crit, r_eff
        self._levels = (coating.mu_low, coating.mu_high)

    def update(self, f: np.ndarray, kappa: np.ndarray) -> int:
        """Each contact's mu from its force f [N] and the curvature kappa [1/m] under it
        (hs_loops.update_shares); returns how many moved by more than MU_TOL."""
        mu, hi = np.empty_like(self.mu), np.empty(len(f), dtype=np.bool_)
        changed = update_shares(f, kappa, self.f_crit, self.r_eff, *self._levels, self.mu, mu, hi, MU_TOL)
        self.mu, self.hi = mu, hi
        return changed

    def release_unconfirmed(self, f: np.ndarray) -> bool:
        """Nothing is pinned under the pointwise rule: False."""
        return False


class HalfSpace(PeriodSolver):
    """The coupled quasi-static solver of one scene; the interface of quasistatic.QuasiStatic.

    ``coupling=False`` keeps only the self term: independent bumps with compliance c_b
    (with isotropic tethers and mu = 0 this is the tethered model with K = 1/c_b; tests).
    ``cerruti=False`` drops the tangential-load term (to measure it; docs/halfspace.md).
    """

    MODEL = "halfspace"

    def __init__(self, scene: DemScene, coupling: bool = True, cerruti: bool = True) -> None:
        super().__init__(scene)
        m, s = scene.material, scene.slider
        self.c_body = body_compliance(scene)
        self.beta_c = cerruti_coefficient(m.youngs_modulus, m.poisson_ratio,
                                          s.youngs_modulus, s.poisson_ratio) if cerruti else 0.0
        p = scene.pattern
        self.influence: LatticeInfluence | DenseInfluence
        if self.lattice is None:            # listed sites off any lattice: dense coupling
            self.influence = DenseInfluence(self.c.e_eff, self.c_body, self.beta_c, coupling, scene.dem.max_dense)
        else:
            self.influence = LatticeInfluence(p.pitch, p.orientation, self.lattice, self.c.e_eff, self.c_body,
                                              self.beta_c, coupling)
        self.cap_height = cap_height(p.bump_radius, 0.5 * p.pitch)
        self._row_step = None if self.lattice is None else row_step(p.pitch, p.orientation, self.period,
                                                                    self.lattice)
        self._estimate: tuple[float | None, Any] = (None, None)     # (f_n, approach) of the last call
        self._sub = (None, None)            # ((candidate grid, active set), its LatticeGrid) of the last step
        self._curving = scene.coating.friction_rule == "pointwise"     # PointwiseShares; trials carry kappa

    # --- geometry ------------------------------------------------------------------
    def approach_estimate(self, f_n: float) -> float:
        """Rigid approach [m] at load f_n: the larger of the uncoupled overlap limit and the
        smooth Hertz approach a^2/R_s plus the central bump's own overlap (an estimate; the
        last load's kept)."""
        if self._estimate[0] != f_n:
            self._estimate = (f_n, self._approach_estimate(f_n))
        return self._estimate[1]

    def _approach_estimate(self, f_n):
        c, rs = self.c, self.scene.slider.radius
        a = float(radius_at_force(f_n, c.e_eff, rs))
        p = self.scene.pattern          # the central bump's share: the smooth peak over one unit cell, a2y p^2
        f_c = profile_peak(f_n, a) * lattice_of(density_lattice(p)).a2y * p.pitch ** 2
        smooth = a * a / rs + overlap(f_c, c.e_eff, c.r_eff) + self.c_body * f_c
        return max(float(self.series.overlap_w0(f_n)), smooth)

    def _candidate_radius(self, f_n):
        """Starting disc radius [m]: 1.3 times the larger of the smooth Hertz and the uncoupled
        contact radius, widened for the height scatter Dz (a bump Dz higher touches out to
        sqrt(2 R_s (w0 + Dz))), plus two pitches; _disc_short enlarges it where needed."""
        c, rs = self.c, self.scene.slider.radius
        a = max(float(radius_at_force(f_n, c.e_eff, rs)),
                math.sqrt(2.0 * rs * float(self.series.overlap_w0(f_n))))
        dz = self.scene.pattern.height_scatter
        return math.sqrt(1.7 * a * a + 4.0 * rs * dz) + 2.0 * self.scene.pattern.pitch

    def _disc_short(self, radius, z, st, x, y):
        """None when no bump outside the disc of ``radius`` [m] can touch; else a larger radius.

        A bump at distance rho >= radius from the slider axis separates by
        h = u - delta0 with u >= F/(pi E_eff (rho + rho_f)) - |beta_c| mu_high F/(rho - rho_c)
        (F the contact load, rho_f its force-weighted mean distance: Jensen on 1/r_ij,
        r_ij <= rho + rho_j; rho_c the farthest contact), and delta0 <= the rigid
        interference of the highest bump at rho. Checked on 256 radii out to where that
        interference ends; it touches nowhere if h > 0 on all of them.
        """
        c, p = self.c, self.scene.pattern.pitch
        r_sum, top = self._reach_bound()           # the bump that reaches farthest
        dzt = top - z
        if r_sum ** 2 <= radius ** 2 + dzt ** 2:
            return None
        rho_end = math.sqrt(r_sum ** 2 - dzt ** 2)
        f = st["force"]
        if not len(f):
            return 1.5 * radius
        fs, rho_f, rho_c = load_moments(st["site"], f, x, y)
        if rho_c >= radius:
            return 1.5 * radius
        rho = farthest_touch(radius, rho_end, dzt, r_sum, fs, rho_f, rho_c, math.pi * c.e_eff,
                             abs(self.beta_c) * self.scene.coating.mu_high, 256)
        return rho + 2.0 * p if rho >= 0.0 else None

    def _new_bumps(self, old):
        n = len(self._bumps)
        delta, hi, mu = np.zeros(n), np.zeros(n, dtype=np.bool_), np.full(n, self.scene.coating.mu_low)
        if old is not None:                        # keep the warm start of the bumps kept
            k = id_index(old.ids, self._bumps.ids)
            same = k >= 0
            delta[same], hi[same], mu[same] = self._delta[k[same]], self._hi[k[same]], self._mu[k[same]]
        self._delta = delta                        # warm start: local Hertz overlaps
        self._disp = np.full(n, np.nan)            # U = delta0 - delta + h at the last position
        self._hi = hi                              # warm start: P_max >= P_crit
        self._mu = mu                              # warm start: mu
        self._past = []                            # (U, z) of the positions before it
        # each bump's neighbours at -P and +P along x on its lattice row (_translated), -1: none
        self._row_nb = None if self._row_step is None else [
            neighbour_index(self._bumps.ij, sign * self._row_step) for sign in (-1, 1)]

    def _translated(self, z):
        """[(U, z)] at the slider positions two steps and one step before the last one solved,
        U moved with the slider (the field translates with it): U_i = U(r_i + t P e_x), t = k step / P, P
        the lattice period along x, by the parabola through U at r_i - P e_x, r_i, r_i + P e_x
        on the lattice row; [] where no lattice vector lies along x. A bump without both
        neighbours keeps its U."""
        if self._row_nb is None or len(self.positions) < 2:
            return []
        u = self._disp
        lo, hi = self._row_nb
        u_lo, u_hi = u[np.maximum(lo, 0)], u[np.maximum(hi, 0)]
        ok = (lo >= 0) & (hi >= 0)
        past = []
        for k in (2, 1):
            t = k * (self.positions[1] - self.positions[0]) / self.period
            moved = u + 0.5 * t * (u_hi - u_lo) + 0.5 * t * t * (u_hi - 2.0 * u + u_lo)
            past.append((np.where(ok & ~np.isnan(moved), moved, u), z))
        return past

    def _initial_overlaps(self, f_n, dx, dy, r_eff):
        """Starting overlaps: F_N spread over a Hertz-like pressure profile of radius
        sqrt(R_s d), the Hertz contact radius of the approach estimate d (approach_estimate;
        at least p); the smooth Hertz radius alone is ~10 % short of the patterned contact's
        (``r_eff``: the candidates' R_eff [m])."""
        a = max(math.sqrt(self.scene.slider.radius * self.approach_estimate(f_n)), self.scene.pattern.pitch)
        prof = np.sqrt(np.maximum(1.0 - (dx * dx + dy * dy) / (a * a), 0.0))
        return overlap(f_n * prof / prof.sum(), self.c.e_eff, r_eff) if prof.any() else np.zeros(len(dx))

    # --- solves --------------------------------------------------------------------
    def solve_at(self, f_n: float, x: float, y: float = 0.0, z_guess: float | None = None,
                 radius: float | None = None) -> ContactState:
        """Equilibrium at slider position (x, y) under load f_n; the dict of QuasiStatic.solve_at.

        ``displacement`` is the substrate's normal displacement at each site (its share of
        the coupled and self terms; no tangential displacement is computed), ``overlap`` the
        local Hertz overlap delta_i, ``separation_residual`` max |h_i| on the contacts [m].
        """
        guess = [z_guess]

        def solve(b, sel):
            if guess[0] is None:        # a new load: start from the smooth profile
                guess[0] = np.max(b.dz[sel]) + self.c.r_sum - self.approach_estimate(f_n)
                self._delta[sel] = self._initial_overlaps(f_n, b.xy[sel, 0] - x, b.xy[sel, 1] - y, self._kb.r_eff[sel])
            st = self._complementarity(f_n, x, y, guess[0], b, sel)
            guess[0] = st["z"]
            return st["z"], st

        if z_guess is None:
            self._past = []
            if self._bumps is not None:
                self._disp[:] = np.nan
        elif self._past:
            zs = [z_guess] + [z for _v, z in self._past[::-1]]       # newest first
            newest, before, oldest = (zs + zs[:2])[:3]
            guess[0] = extrapolate(newest, before, oldest, len(zs))
        bumps = self._bumps
        prev = (self._disp.copy(), z_guess) if z_guess is not None else None
        _b, _sel, radius, st = self._in_disc(f_n, x, y, radius, solve)
        if prev is not None and self._bumps is bumps:
            self._past = (self._past + [prev])[-2:]
        else:                       # a new load or bump set: the position before by translation
            self._past = self._translated(st.z)
        st.radius = radius
        return st

    def _complementarity(self, f_n, x, y, z, b, sel):
        """Semismooth Newton on min(delta, h) = 0 with the bordered load equation (module doc)."""
        grid = self.influence.grid_for(b, sel)
        k = self._kb.take(sel)
        disc = Disc(self.c.r_sum, k, b.dz[sel], b.xy[sel, 0] - x, b.xy[sel, 1] - y)
        state = (self._hi[sel].copy(), self._mu[sel].copy(), self.scene.coating, k.f_crit)
        if self._curving:
            sw = PointwiseShares(*state, k.r_eff)
        else:
            sw = Switches(*state)
        estimate = self.approach_estimate(f_n)
        cur = self._trial(grid, disc, self._start_overlaps(f_n, x, y, b, sel, disc, disc.z_ref - z),
                          disc.z_ref - z, sw.mu)
        self.history = []
        it, stalls = 0, 0
        for it in range(1, MAX_NEWTON + 1):
            scale = max(cur.delta0_max, 1e-30)
            flipped = sw.update(cur.f, cur.kappa)
            if flipped and self.beta_c:              # the Cerruti load follows mu
                cur = self._trial(grid, disc, cur.delta, cur.zeta, sw.mu, cur)
            res_h = cur.res
            err = f_n - self._lift(cur, sw.mu)
            system = ActiveSet(*active_system(cur.delta, cur.h, cur.u, cur.f, cur.nz, self.c.e_eff, k.r_eff))
            idx = system.idx
            self.history.append((res_h / scale, err / f_n, int(flipped), len(idx)))
            if res_h <= H_TOL * scale and abs(err) <= LOAD_TOL * f_n and not (flipped and sw.discrete):
                if not sw.release_unconfirmed(cur.f):
                    break
                cur = self._trial(grid, disc, cur.delta, cur.zeta, sw.mu, cur)
                continue
            if len(idx) == 0:                        # nothing touches: move the slider down
                zeta = cur.zeta + max(-cur.delta0_max, 0.0) + 0.5 * estimate
                cur = self._trial(grid, disc, cur.delta, zeta, sw.mu)
                continue
            if not system.on_loaded:
                # every penetrating bump is unloaded: the Newton matrix has no load row
                # (df/ddelta = 0); take the uncoupled step, each closes its own penetration
                delta = cur.delta.copy()
                delta[idx] = -cur.h[idx]
                cur = self._trial(grid, disc, delta, cur.zeta, sw.mu, cur)
                continue
            step, dz_ = self._newton_direction(grid, cur, system, sw.mu, err, res_h, scale, estimate)
            best, full, ok = self._line_search(grid, disc, cur, step, dz_, err, scale, f_n, sw.mu)
            stalls = 0 if ok else stalls + 1
            # two stalls in a row: take the full Newton step (non-monotone escape)
            cur = full if stalls >= 2 else best
            if stalls >= 2:
                stalls = 0
        else:
            raise RuntimeError(f"half-space complementarity did not converge at F_N = {f_n:g} N, "
                               f"slider at x = {x:.4g} m (separation residual {res_h:.3g} m, "
                               f"load residual {err / f_n:.3g})")
        if system.off_loaded:                           # report the separated ones as separated
            delta = np.zeros_like(cur.delta)
            delta[idx] = cur.delta[idx]
            cur = self._trial(grid, disc, delta, cur.zeta, sw.mu, cur)
        return self._state(b, sel, disc, cur, sw.hi, sw.mu, it, err / f_n, res_h)

    def _start_overlaps(self, f_n, x, y, b, sel, disc, zeta):
        """The overlaps [m] a solve starts from: max(delta0 - U, 0), delta0 the rigid
        interference at this position and approach zeta, U the elastic displacement of the
        positions before, extrapolated by a polynomial through the last three (equal steps;
        U = delta0 - delta + h is smooth across the contact edge, where delta and h are not);
        at a new load the smooth profile (_initial_overlaps)."""
        u = [self._disp] + [v for v, _z in self._past[::-1]]      # newest first
        delta, known = start_overlaps(disc.frame(zeta)[2], sel, *(u + [u[0], u[0]])[:3], len(u) - 1)
        if not known:               # nothing to extrapolate from: the overlaps kept
            delta = self._delta[sel].copy()
        if not delta.any():
            delta = self._initial_overlaps(f_n, b.xy[sel, 0] - x, b.xy[sel, 1] - y, self._kb.r_eff[sel])
        return delta

    def _trial(self, grid, disc, delta, zeta, mu, same_zeta=None):
        """The iterate at overlaps delta [m] and approach zeta [m] with the contacts' friction
        coefficients mu; ``same_zeta``: an iterate at this zeta whose frame and rigid
        interference are reused (a geometry not recomputed)."""
        if same_zeta is None:
            nz, tz, delta0, top = disc.frame(zeta)
        else:
            nz, tz, delta0, top = same_zeta.nz, same_zeta.tz, same_zeta.delta0, same_zeta.delta0_max
        f, h, u, res, kappa = self._separation(grid, disc, delta, delta0, mu)
        return Trial(math.nan, delta, zeta, nz, tz, delta0, top, f, h, u, res, kappa)

    def _lift(self, cur, mu):
        """Vertical force [N] on the slider: sum_i f_i (-m_z,i), m = n + mu t."""
        return lift(cur.nz, cur.tz, cur.f, mu)

    def _newton_direction(self, grid, cur, system, mu, err, res_h, scale, estimate):
        """Semismooth Newton direction (step in delta [m], dz in zeta [m]): off the active set
        the overlap goes to zero, on it the Newton step from that projected state (its
        separations hp from the active bumps' own loads, a product on their grid), the load
        bordered; a step of zeta outside [-scale/2, max(scale, 1e-3 x estimate)] (estimate:
        approach_estimate [m]) is clamped and the overlaps re-solved at that fixed zeta.
        ``system``: the iterate's ActiveSet."""
        idx, s, hp, w, fa, kf, off_loaded, _on = system
        ga = self._subgrid(grid, idx)
        mu_a = mu[idx] if self.beta_c else None
        if off_loaded:
            kf = ga.apply(fa)
            hp = cur.delta[idx] + kf - cur.delta0[idx]
            if self.beta_c:
                hp += ga.apply_cerruti(mu_a * fa)
        # CG tolerance: Eisenstat-Walker's sqrt of the residual, but no finer than the
        # final tolerance needs (a step's linear error is eta times the residual)
        eta = min(1e-2, max(0.1 * math.sqrt(res_h / scale), 0.1 * H_TOL * scale / max(res_h, 1e-300)))
        dz_, x_a, _ = newton_step(ga, s, -hp, w, err, eta, mu_a, fa, kf)
        lo, up = -0.5 * scale, max(scale, 1e-3 * estimate)
        if not lo <= dz_ <= up:                # safeguard: a bounded step at fixed Z
            dz_ = min(max(dz_, lo), up)
            x_a = newton_step(ga, s, -hp + dz_ * w, None, 0.0, eta, mu_a)[1]
        return full_step(cur.delta, idx, x_a), dz_

    def _subgrid(self, grid, idx):
        """The active set's own, smaller grid (the last Newton step's when the set is the same)."""
        last, ga = self._sub
        if last is None or last[0] is not grid or not np.array_equal(last[1], idx):
            ga = self.influence.subgrid(grid, idx)
            self._sub = ((grid, idx), ga)
        return ga

    def _line_search(self, grid, disc, cur, step, dz_, err, scale, f_n, mu):
        """Backtracking on the natural residual max(|min(delta, h)| / approach, |load| / F_N):
        the first step that lowers it, else the lowest of the trials; returns (best, full
        step, whether it decreased). ``mu``: the coefficients the load is taken with."""
        m0 = max(cur.res / scale, abs(err) / f_n)
        alpha, best, full = 1.0, None, None
        for _ls in range(6):
            tr = self._trial(grid, disc, stepped(cur.delta, step, alpha), cur.zeta + alpha * dz_, mu)
            tr = tr._replace(merit=max(tr.res / scale, abs(f_n - self._lift(tr, mu)) / f_n))
            full = full or tr
            if best is None or tr.merit < best.merit:
                best = tr
            if tr.merit <= (1.0 - 1e-4 * alpha) * m0:
                return best, full, True
            alpha *= 0.5
        return best, full, False

    def _state(self, b, sel, disc, cur, hi, mu, iterations, load_residual, res_h):
        """Store the converged overlaps and switches; the contact state dict of solve_at
        (hs_loops.converged_state)."""
        c, m = self.c, self.scene.material
        sub = c.e_eff / plane_strain_modulus(m.youngs_modulus, m.poisson_ratio)
        touch, f, mu, hi, disp, pmax, overlap = converged_state(
            sel, cur.delta, cur.delta0, cur.h, cur.u, cur.f, hi, mu, self.c_body, sub, c.e_eff, self._kb.r_eff[sel],
            self._delta, self._hi, self._mu, self._disp)
        n, _t, direction = disc.vectors(cur.zeta, touch, mu)
        idx = sel[touch]
        return ContactState(z=disc.z_ref - cur.zeta, iterations=iterations, residual=load_residual, ids=b.ids[idx],
                    site=b.xy[idx], dz=b.dz[idx], force=f, direction=direction, displacement=disp,
                    normal=n, mu=mu, switched=hi, pmax=pmax, overlap=overlap,
                    separation_residual=res_h, bump_radius=b.radius[idx])

    def _separation(self, grid, disc, delta, delta0, mu):
        """Forces f [N], separations h [m], the normal-load displacements u [m] (the
        Boussinesq and self terms, without Cerruti's) at the candidate bumps for overlaps
        delta, the natural residual max |min(delta, h)| [m] (hs_loops.forces, gaps), and under the
        pointwise rule the curvature [1/m] under each bump from the same forward transform
        (LatticeGrid.transform_pair; None under the per-bump rule)."""
        f = forces(delta, self.c.e_eff, disc.r_eff, grid.flat, grid.sites)
        kappa = None
        if self._curving:
            product, kappa = grid.transform_pair(grid.k_hat, grid.q_hat)
        else:
            product = grid.transform(grid.k_hat)
        u, h, res = gaps(product, grid.flat, delta, delta0)
        if self.beta_c:
            h += grid.apply_cerruti(mu * f)
            res = float(np.max(np.abs(np.minimum(delta, h))))
        return f, h, u, res, kappa

    def solve(self, f_n: float) -> PointResult:
        res = super().solve(f_n)
        res.extra.update(self._ranges(res))
        return res

    def _check_range(self, f_n, state):
        """Raise OutOfRange (a RuntimeError: the F_trans search reports "superlubric up to"
        the last load in range) when the largest microcontact radius exceeds
        MAX_MICROCONTACT x p/2, where the point-load coupling no longer holds (module doc,
        docs/halfspace.md)."""
        if not len(state["force"]):
            return
        r_eff = effective_radius(state["bump_radius"], self.scene.slider.radius)
        ratio = float(contact_radius(state["overlap"], r_eff).max()) / (0.5 * self.scene.pattern.pitch)
        if ratio > MAX_MICROCONTACT:
            raise OutOfRange(f"F_N = {f_n:g} N is beyond the point-load coupling's range: "
                             f"microcontact radius {ratio:.2f} x p/2 > {MAX_MICROCONTACT:.2f}")

    def _ranges(self, res):
        """Where the model holds: microcontact radius against p/2, local approach against the cap height."""
        ct = res.contacts
        if not len(ct["force"]):
            return dict(model="halfspace", body_compliance=self.c_body)
        radius = self._bumps.radius[id_index(self._bumps.ids, ct["ids"])]
        r_eff = effective_radius(radius, self.scene.slider.radius)
        a = contact_radius(overlap(ct["force"], self.c.e_eff, r_eff), r_eff)
        local = overlap(ct["force"], self.c.e_eff, r_eff) + self.c_body * ct["force"]
        height = self.cap_height if np.all(radius == self.scene.pattern.bump_radius) else \
            np.array([cap_height(r, 0.5 * self.scene.pattern.pitch) for r in radius])
        return dict(model="halfspace", body_compliance=self.c_body,
                    microcontact_ratio=float(a.max() / (0.5 * self.scene.pattern.pitch)),
                    cap_approach_ratio=float(np.max(local / height)))
