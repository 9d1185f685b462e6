"""One FE load point: frictionless normal loading, then sliding (docs/model.md section 4).

Normal phase: the slider approach d is ramped (Stepper) to an estimate (``approach_estimate``:
the half-space reduction's for a patterned mesh, Hertz's for a flat block), then, under
``control = 'force'``, corrected by Newton on d with the tangent du/dd as predictor
(``_balance``; log-secant d <- d (F_target / F)^(1/m) where no tangent is available) until
|F_N / F_target - 1| <= load_tolerance. Sliding phase: the slip reference u_ref is the normal state, eps =
slip_regularisation * d, and the slider travels X = 0 -> slide_distance along x (with
0: three Cattaneo-Mindlin full-slip distances 3 mu F (2 - nu) / (16 G a), the largest of
the macroscopic contact and the bumps'); then F_N is restored to its target by the same
iteration at fixed X, friction on. A lagged mu (the per-bump rule, or the
pointwise rule on the projected pressure) is a fixed point per increment: solve,
recompute every bump's peak pressure (or project the pressure), reset mu, until no
bump's mu moves by more than MU_TOL (mu_high - mu_low) (per-bump rule), or until the
load-weighted mean of the nodal moves, sum_i |d mu_i| p_i w_i / sum_i p_i w_i over the
contact nodes (w_i = int phi_i dA), is below the same MU_TOL (mu_high - mu_low) (pointwise
rule). The latter bounds the change the update could make in the COF; the former
criterion, on the largest nodal move, never settles where a few nodes sit at p_crit and
cycle while the COF has settled.
"""
import math

import numpy as np

from continuum.bem.moduli import moduli
from dem_ref import hertz
from dem_ref.coating import friction_coefficient
from dem_ref.coating import mu_pointwise_values as friction_mu
from dem_ref.mindlin import full_slip_distance, shear_modulus

from . import compat
from .assembly import BlockJacobian
from .newton import ConvergenceError, Snes, Stepper, rigid_body_modes
from .postprocess import PostProcess
from .problem import ContactProblem
from .progress import Progress
from .start import hertz_discs, start_rhs

MAX_LOAD_ITERATIONS = 25
# the start's approach puts the penalty force on the start field within this of the target
START_FORCE_TOL = 0.02
# a lagged mu has settled when no bump's mu (per-bump rule) or the load-weighted mean of the
# nodal mu (pointwise rule) moved by more than this share of mu_high - mu_low
MU_TOL = 1e-3


def substrate_modulus(scene):
    """(E' [Pa], label): the substrate's modulus under [continuum] modulus (the BEM's rule,
    continuum.bem.moduli: 'substrate' the material's E, 'composite' E_eff (1 - nu^2))."""
    return moduli(scene)[1], scene.continuum.modulus


class FeModel:
    """The continuum model of ``scene`` on a mesh (dolfinx mesh, facet tags, mesher summary).

    ``progress`` (continuum.fe.progress.Progress or None): the increments and Newton
    iterations as progress lines (None: a Progress of rank -1, which prints nothing).
    ``on_state(model, stage)``: called at every accepted increment (normal loading and its
    load corrections, each sliding increment after its lagged-mu fixed point, the final
    load balance of the slide): the field series."""

    def __init__(self, scene, mesh, facet_tags, summary, progress=None, on_state=None):
        self.scene, self.cont, self.summary = scene, scene.continuum, summary
        self.progress, self.on_state, self._stage = progress or Progress(rank=-1), on_state, "normal loading"
        self.e_sub, self.modulus = substrate_modulus(scene)
        nu = scene.material.poisson_ratio
        self.e_star = hertz.plane_strain_modulus(self.e_sub, nu)
        bumps = summary.get("bumps") or []
        z_top = max([b["apex_z"] for b in bumps], default=0.0)
        self.pb = ContactProblem(mesh, facet_tags, youngs=self.e_sub, poisson=nu,
                                 order=self.cont.element_order, penalty=self.cont.penalty,
                                 slider_radius=scene.slider.radius, z_top=z_top,
                                 coating=scene.coating, friction_rule=scene.coating.friction_rule,
                                 smoothing=self.cont.smoothing, mu_pressure=self.cont.mu_pressure,
                                 slider_x=self.cont.slider_x)
        r_eff = hertz.effective_radius(np.array([b.get("apex_radius", scene.pattern.bump_radius) for b in bumps]),
                                       scene.slider.radius)             # each cap's own radius
        self.post = PostProcess(self.pb, summary["symmetry"], bumps, mirror_x=self.cont.slider_x,
                                hertz_constants=(self.e_star, r_eff))
        self.nullspace = rigid_body_modes(self.pb.V)
        self._snes, self._block, self._discs_state = {}, None, False
        self._released_rebuilds = 0
        self.counters = dict(newton=0, linear=0, solves=0, failed_solves=0)
        self._saved = self.pb.u.x.array.copy()

    # --- solver plumbing ------------------------------------------------------------
    def snes(self, phase):
        if phase not in self._snes:
            pb, c = self.pb, self.cont
            normal = phase == "normal"
            res, jac = ((pb.residual_normal, pb.jacobian_normal) if normal
                        else (pb.residual_slide, pb.jacobian_slide))
            problem = compat.nonlinear_problem(res, pb.u, pb.bcs, jac, {})
            jacobian = None
            if c.jacobian == "block":
                contact = pb.contact_jacobian_normal if normal else pb.contact_jacobian_slide
                jacobian = self.block(problem.a).phase(contact)
            self._snes[phase] = Snes(problem, pb.u, rtol=c.snes_rtol, atol=1.0, max_it=c.snes_max_it,
                                     linear_solver=c.linear_solver, ksp_rtol=c.ksp_rtol, nullspace=self.nullspace,
                                     monitor=lambda it, r: self.progress.newton(self._stage, it, r * self.post.factor),
                                     jacobian=jacobian, pc_reuse=c.pc_reuse, ksp_forcing=c.ksp_forcing,
                                     line_search=c.normal_line_search if normal else "bt")
        return self._snes[phase]

    def _solve(self, phase):
        snes = self.snes(phase)
        snes.set_atol(self.cont.snes_atol * self._force_scale / self.post.factor)
        kappa = self.cont.penalty
        stats = None
        for k in range(self.cont.penalty_continuation, -1, -1):
            self.pb.kappa0.value = kappa / 10.0 ** k
            stats = snes.solve()
            self._count(stats)
            if not stats.converged:     # a failed continuation stage fails the increment
                break
        self.pb.kappa0.value = kappa
        return stats

    def _count(self, stats):
        self.counters["newton"] += stats.newton
        self.counters["linear"] += stats.linear
        self.counters["solves"] += 1
        self.counters["failed_solves"] += 0 if stats.converged else 1

    def _save(self, replace=False):
        """Keep u as the last converged state; ``replace``: a re-solve at the same load
        value (lagged mu), which replaces the predictor's last point instead of adding one."""
        self._saved[:] = self.pb.u.x.array
        keep = self._history[:-1] if replace else self._history
        self._history = (keep + [(self._value, self._saved.copy())])[-2:]
        if not replace and not self._stage.startswith("sliding"):
            self._emit()

    def _emit(self):
        """An accepted increment: hand the state to ``on_state`` (the field series)."""
        if self.on_state is not None:
            self.on_state(self, self._stage)

    def _restore(self):
        self.pb.u.x.array[:] = self._saved

    def _stepper(self, constant, phase, what, tangent=False):
        """A Stepper on ``constant`` (the approach or the offset) with a secant predictor, or
        with ``tangent`` the tangent u += (du/dc) dc (``_derivative``; the secant where its
        Krylov solve fails)."""
        self._history = [(float(constant.value), self.pb.u.x.array.copy())]

        def apply(value):
            old = float(constant.value)
            w = self._derivative(phase, constant) if tangent and value != old else None
            constant.value = value
            self._value = value
            if w is not None:
                compat.petsc_vec_of(self.pb.u).axpy(value - old, w)
                self.pb.u.x.scatter_forward()
                w.destroy()
                return
            (v0, u0), (v1, u1) = ([self._history[0]] * 2 + self._history)[-2:]
            if v1 != v0 and value != v1:
                self.pb.u.x.array[:] = u1 + (u1 - u0) * ((value - v1) / (v1 - v0))
        stepper = Stepper(apply, lambda: self._solve(phase), self._save, self._restore,
                          self.cont.max_step_cuts, what)
        stepper.progress = self.progress
        return stepper

    # --- phases ---------------------------------------------------------------------
    def normal(self, target):
        """Frictionless normal loading to F_N = target [N] (or the [continuum] indentation)."""
        c = self.cont
        self._force_scale = target
        st = self._stepper(self.pb.slider.approach, "normal", "normal loading")
        self.steppers = {"normal": st}
        d = c.indentation if c.control == "indentation" else self.approach_estimate(target)
        self._stage = "normal loading"
        self.progress.plan("normal loading", c.load_steps)
        if c.control == "force":
            self.progress.plan("load balance", 2)
        if c.sliding == "yes":
            self.progress.plan("sliding", c.slide_steps)
            if c.control == "force":
                self.progress.plan("sliding: load balance", 1)
        if not self._start_solve(d, target):
            st.march(0.0, d, c.load_steps)
        self.load_iterations = 0
        if c.control == "force":
            self._stage = "load balance"
            self._balance(target, st, "normal")
        return self.post.evaluate()

    def _start_solve(self, d, target):
        """The first normal solve at approach d from the displacement of the reduction's
        Hertz pressures (start.py) under [continuum] normal_start = "hertz" and force
        control; False (u back to 0) if it is off, has no discs or Newton fails from there,
        and the stepper ramps the approach instead."""
        if self.cont.normal_start != "hertz" or self.cont.control != "force" or self._discs_state is False:
            return False
        discs = hertz_discs(self.scene, self._discs_state, self.e_star, self.cont.slider_x, target)
        snes = self.snes("normal")
        b = start_rhs(self.pb, discs)
        w = snes.block_solve(self.block().K, b)
        b.destroy()
        if w is None:
            return False
        w.copy(compat.petsc_vec_of(self.pb.u))
        self.pb.u.x.scatter_forward()
        w.destroy()
        d = self._touching_approach(d, target)
        self._value = d
        stats = self._solve("normal")
        if not stats.converged:
            self.pb.u.x.array[:] = 0.0
            self.pb.slider.approach.value = 0.0
            return False
        self._save()
        st = self.steppers["normal"]
        st.steps.append(dict(value=d, newton=stats.newton, linear=stats.linear, cuts=0, start="hertz"))
        self.progress.increment("normal loading", d, 0.0, d, stats.newton)
        return True

    def _touching_approach(self, d, target):
        """The approach [m] near d at which the penalty force on the current (start) field is
        the target within START_FORCE_TOL: the slider set onto the discs' deformed surface,
        which the reduction's approach misses by a fraction of a per cent on the P2 pattern
        (0.37 mN at its 1 mN estimate, 1.08 mN 0.5 % deeper; a coarse P1 flat block: 20 %),
        and the penalty resolves sub-angstrom. The bracket [d, d s] (or [d / s, d] when d is
        too deep) is moved outward, s = 1.05 squared each time, at most 6 times, until it holds
        the target, then bisected; u is kept; sets the approach (d itself when none holds it)."""
        approach = self.pb.slider.approach

        def force(value):
            approach.value = value
            return self.post.normal_force()

        f, s = force(d), 1.05
        if abs(f / target - 1.0) <= START_FORCE_TOL:
            return d
        d0 = d
        lo, hi = (d, d * s) if f < target else (d / s, d)
        for _ in range(6):
            if (force(hi) >= target) and (force(lo) <= target):
                break
            s *= s
            lo, hi = (hi, hi * s) if f < target else (lo / s, lo)
        else:                           # none within a factor 1.05^63 ~ 22 of d0: Newton from d0
            approach.value = d0
            return d0
        for _ in range(40):
            d = 0.5 * (lo + hi)
            f = force(d)
            if abs(f / target - 1.0) <= START_FORCE_TOL:
                break
            lo, hi = (d, hi) if f < target else (lo, d)
        return d

    def block(self, full_form=None):
        """The block stiffness K of this mesh (assembly.BlockJacobian), assembled on first
        use into the pattern of ``full_form`` (a compiled Jacobian; None: the normal one's)."""
        if self._block is None:
            pb = self.pb
            if full_form is None:
                full_form = compat.nonlinear_problem(pb.residual_normal, pb.u, pb.bcs, pb.jacobian_normal, {}).a
            self._block = BlockJacobian(pb.block_stiffness, full_form, pb.bcs)
        return self._block

    @property
    def pc_rebuilds(self):
        """Multigrid (or LU) preconditioner builds over this point's solvers."""
        return self._released_rebuilds + sum(s.rebuilds for s in self._snes.values())

    def release(self, phase):
        """Free the solver of ``phase`` (its Jacobian, preconditioning matrix and multigrid
        hierarchy; its builds stay counted): sliding does not need the normal one. A later
        solve of the phase makes a new one."""
        s = self._snes.pop(phase, None)
        if s is not None:
            self._released_rebuilds += s.rebuilds
            s.destroy()

    def _derivative(self, phase, constant):
        """w = du/dc at the current converged state for the slider constant c (approach or
        offset): J w = -dR/dc, one Krylov solve with the last Newton Jacobian and
        preconditioner (assembled here if the phase has not solved yet), dR/dc by a forward
        difference of the residual (cheap) with step 1e-6 of the approach. None when the
        Krylov solve fails."""
        snes = self.snes(phase)
        c = float(constant.value)
        h = 1e-6 * float(self.pb.slider.approach.value)
        r0 = snes.residual()
        constant.value = c + h
        r1 = snes.residual()
        constant.value = c
        r1.axpy(-1.0, r0)
        r1.scale(-1.0 / h)
        w = snes.linear_solve(r1)
        r0.destroy()
        r1.destroy()
        return w

    def _tangent(self, phase):
        """(w, dF_N/dd) at the current converged state: w = du/dd (``_derivative``), dF_N/dd a
        forward difference of F_N along (w, 1). None when the Krylov solve fails."""
        pb = self.pb
        d = float(pb.slider.approach.value)
        h = 1e-6 * d
        w = self._derivative(phase, pb.slider.approach)
        if w is None:
            return None
        f0 = self.post.normal_force()
        u = compat.petsc_vec_of(pb.u)
        u.axpy(h, w)
        pb.u.x.scatter_forward()
        pb.slider.approach.value = d + h
        f1 = self.post.normal_force()
        u.axpy(-h, w)
        pb.u.x.scatter_forward()
        pb.slider.approach.value = d
        return w, (f1 - f0) / h

    def approach_estimate(self, target):
        """The slider's approach [m] from z_top at F_N = target [N]: the half-space
        reduction's (dem_ref.halfspace, docs/model.md section 6: the bumps on the same E_eff, coupled through
        the substrate) for patterned meshes, Hertz's d = a^2 / R_s on E* for a flat block;
        the Hertz estimate of a patterned contact is far too stiff (F_N = 0.13 mN at the
        1 mN estimate on the paper's lattice). The load balance corrects either."""
        flat = hertz.overlap(target, self.e_star, self.scene.slider.radius)
        bumps = self.summary.get("bumps") or []
        # the reduction's state for the start's discs (start.py): None on a flat block,
        # False where the reduction gave no contact
        self._discs_state = None if not bumps else False
        if not bumps:
            return flat
        from dem_ref.halfspace import HalfSpace
        try:
            st = HalfSpace(self.scene).solve_at(target, self.cont.slider_x, 0.0)
        except (RuntimeError, ValueError):
            return flat
        if not len(st["force"]):
            return flat
        self._discs_state = st
        r_sum = self.scene.pattern.bump_radius + self.scene.slider.radius
        return float(max(b["dz"] for b in bumps) + r_sum - st["z"])

    def _balance(self, target, stepper, phase):
        """Newton on the approach until F_N = target within load_tolerance: d += (F_target -
        F_N) / (dF_N/dd) with the tangent predictor u += w dd (``_tangent``), so each
        correction's Newton starts next to its solution; a failed correction falls back to
        the stepper (step cutting) and a failed tangent to the log-secant
        d (F_target / F_N)^(1/m), m the measured local exponent (1.5 for Hertz)."""
        d = float(self.pb.slider.approach.value)
        f = self.post.normal_force()
        m, prev = 1.5, None
        for it in range(MAX_LOAD_ITERATIONS):
            if f > 0 and abs(f / target - 1.0) <= self.cont.load_tolerance:
                self.load_iterations += it
                return
            tangent = self._tangent(phase) if f > 0 else None
            if f <= 0:
                d_new = 2.0 * d if d > 0 else hertz.overlap(target, self.e_star, self.scene.slider.radius)
            elif tangent is not None and tangent[1] > 0:
                d_new = d + min(max((target - f) / tangent[1], -0.5 * d), d)
            else:
                if prev is not None and prev[1] > 0 and prev[0] != d:
                    m = min(3.0, max(1.0, math.log(f / prev[1]) / math.log(d / prev[0])))
                d_new = d * (target / f) ** (1.0 / m)
            prev = (d, f)
            if not self._tangent_step(tangent, d, d_new, phase):
                stepper.march(d, d_new, 1)
            d = d_new
            f = self.post.normal_force()
            self.progress.balance(self._stage, f, target)
        raise ConvergenceError(f"{phase}: normal load {target:g} N not reached within "
                               f"{MAX_LOAD_ITERATIONS} approach corrections (F_N = {f:g} N); "
                               "allowed fixes: [continuum] load_tolerance, penalty")

    def _tangent_step(self, tangent, d, d_new, phase):
        """Solve at approach d_new from the tangent prediction; False (state restored) if
        there is no tangent or Newton fails."""
        if tangent is None:
            return False
        w = tangent[0]
        self.pb.slider.approach.value = d_new
        compat.petsc_vec_of(self.pb.u).axpy(d_new - d, w)
        self.pb.u.x.scatter_forward()
        w.destroy()
        if not self._solve(phase).converged:
            self._restore()
            self.pb.slider.approach.value = d
            return False
        self._value = d_new
        self._save()
        return True

    def slide(self, target, normal_state):
        """Slide along x until full sliding; returns the final evaluation and the curve."""
        c, pb = self.cont, self.pb
        self.release("normal")
        pb.u_ref.x.array[:] = pb.u.x.array
        pb.eps_slip.value = c.slip_regularisation * float(pb.slider.approach.value)
        distance = c.slide_distance or self._slip_distance(normal_state)
        curve = []
        # the tangent predictor: the first increment's Newton from the stuck state's tangent
        # took 7 iterations on the 1 mN pattern against 21 from the normal state (docs/continuum.md)
        stepper = self.steppers["slide"] = self._stepper(self.pb.slider.offset, "slide", "sliding", tangent=True)
        stepper.progress = None         # one line per increment, after its mu fixed point
        self._stage = "sliding"
        if pb.lagged_mu:
            self._aitken = None
            self._update_mu(normal_state)
        x, n_steps = 0.0, c.slide_steps
        for _extension in range(4):
            start = x
            for k in range(1, n_steps + 1):
                x_next = start + distance * k / n_steps
                newton = self.counters["newton"]
                stepper.march(x, x_next, 1)
                x = x_next
                if pb.lagged_mu:
                    self._mu_fixed_point("slide")
                ev = self.post.evaluate()
                curve.append(dict(offset=x, friction_force=ev["friction_force"],
                                  normal_force=ev["normal_force"], slip_fraction=ev["slip_fraction"]))
                self._emit()
                self.progress.increment("sliding", x, 0.0, distance, self.counters["newton"] - newton)
            if curve[-1]["slip_fraction"] >= 0.999:
                break
            n_steps = max(1, n_steps // 2)
            self.progress.plan("sliding", n_steps)
            self.progress.say(f"sliding: slip fraction {curve[-1]['slip_fraction']:.4f} < 0.999, "
                              f"{n_steps} more increments")
        if c.control == "force":
            balance = self._stepper(pb.slider.approach, "slide", "sliding: load balance")
            self.steppers["slide_balance"] = balance
            self._stage = "sliding: load balance"
            self._balance(target, balance, "slide")
            if pb.lagged_mu:
                self._mu_fixed_point("slide")
            self._emit()
        return self.post.evaluate(), curve, distance

    def _slip_distance(self, state):
        """Three Cattaneo-Mindlin full-slip distances [m] (module docstring)."""
        co, nu = self.scene.coating, self.scene.material.poisson_ratio
        g = shear_modulus(self.e_sub, nu)
        mu = max(co.mu_low, co.mu_high)
        pairs = [(state["normal_force"], state["contact_radius_area"])]
        if "bumps" in state:
            b = state["bumps"]
            pairs += [(f, a) for f, a in zip(b["force"], b["contact_radius"]) if f > 0]
        return 3.0 * max(full_slip_distance(mu, f, a, g, nu) for f, a in pairs if a > 0)

    def _update_mu(self, state):
        """Set the lagged mu: the DG0 mu_cell from the per-bump rule, or the P1 projected
        pressure of the pointwise rule; returns True when it has not settled (module doc)."""
        co = self.scene.coating
        tol = MU_TOL * abs(co.mu_high - co.mu_low)
        if self.pb.p_mu is not None:
            return self._update_projected(co, tol)
        pmax = state["bumps"]["pmax"] if "bumps" in state else np.array([state["pmax_max"]])
        mu_b = friction_coefficient(pmax, co.mu_low, co.mu_high, co.p_crit)
        arr = self.pb.mu_cell.x.array
        old = arr.copy()
        if "bumps" in state:
            cb = self.post.cell_bump
            sel = cb >= 0
            arr[:len(cb)][sel] = mu_b[cb[sel]]
        else:
            arr[:] = mu_b[0]
        self.pb.mu_cell.x.scatter_forward()
        return self.pb.mesh.comm.allreduce(bool(np.any(np.abs(old - arr) > tol)))

    def _update_projected(self, co, tol):
        """p_mu <- p_mu + omega (P p - p_mu), P p the projected pressure, omega by Aitken's
        (Irons-Tuck) rule from the last two residuals of this increment's fixed point
        (omega = 1 first, kept in [0.1, 1]): near p_crit the plain iteration oscillates
        (Hertz, p_crit = p0, 5 elements across a: |d mu| shrank only ~0.85x per re-solve).
        Settled when the mean of |mu(P p) - mu(p_mu)| weighted by P p and the nodes' areas
        is below tol (module doc); the largest such mean at settling is kept in
        counters["mu_change"] (a bound on the COF's change by the next update)."""
        arr, dofs, comm = self.pb.p_mu.x.array, self.post.mu_dofs, self.pb.mesh.comm
        old = arr.copy()
        self.post.project_pressure()
        res = arr - old
        mu = [friction_mu(v[dofs], co.mu_low, co.mu_high, co.p_crit, self.cont.smoothing)
              for v in (old, arr)]
        pw = arr[dofs] * self.post.mu_weights
        moved = (comm.allreduce(float(np.dot(np.abs(mu[1] - mu[0]), pw)))
                 / max(comm.allreduce(float(np.sum(pw))), np.finfo(float).tiny))
        omega, prev = 1.0, self._aitken
        if prev is not None:
            dr = res[dofs] - prev[0][dofs]
            num = comm.allreduce(float(np.dot(prev[0][dofs], dr)))
            den = comm.allreduce(float(np.dot(dr, dr)))
            omega = min(1.0, max(0.1, -prev[1] * num / den)) if den > 0 else prev[1]
        arr[:] = old + omega * res
        self.pb.p_mu.x.scatter_forward()
        self._aitken = (res, omega)
        if moved <= tol:
            self.counters["mu_change"] = max(moved, self.counters.get("mu_change", 0.0))
        return moved > tol

    def _mu_fixed_point(self, phase):
        """Re-solve at fixed load until the lagged mu settles (module docstring)."""
        self._aitken = None
        for it in range(self.cont.per_bump_iterations):
            if not self._update_mu(self.post.evaluate()):
                self.counters["mu_iterations"] = self.counters.get("mu_iterations", 0) + it
                return
            if not self._solve(phase).converged:
                raise ConvergenceError(f"{phase}: Newton failed after a lagged mu update; allowed "
                                       "fixes: [continuum] slide_steps, snes_max_it")
            self._save(replace=True)
        raise ConvergenceError(f"{phase}: the lagged mu did not settle in "
                               f"{self.cont.per_bump_iterations} fixed-point iterations (mu "
                               "cycles across p_crit); allowed fixes: [continuum] "
                               "per_bump_iterations, smoothing, mu_pressure, [coating] friction_rule")

    def dofs(self):
        V = self.pb.V
        return V.dofmap.index_map.size_global * V.dofmap.index_map_bs

    def destroy(self):
        for s in self._snes.values():
            s.destroy()
        if self._block is not None:
            self._block.destroy()
