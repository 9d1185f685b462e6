"""Newton that does not give up: PETSc SNES newtonls + backtracking line search, Krylov +
GAMG with the rigid-body near-nullspace, and adaptive increments that cut on failure and
grow on success.

A plain Newton on a penalty contact cycles between active sets once the contact is
resolved by many elements (the issue's prototype); the backtracking line search on the
residual norm, small first increments and warm starts end the cycling. A solve that
still fails after ``max_cuts`` halvings raises ConvergenceError naming the stage and the
scene keys to change: never a silent wrong answer.
"""
import itertools

import numpy as np

from petsc4py import PETSc

from dem_ref.errors import InputError

from . import compat

_PREFIX = itertools.count()


USER_PREFIX = "superlub_"


def user_options(opts, prefix):
    """Copy the user's PETSc options of the fixed prefix USER_PREFIX onto this solver's own
    ``prefix`` (each solver has a unique one), after the defaults, so that they win: e.g.
    ``PETSC_OPTIONS="-superlub_snes_monitor -superlub_ksp_monitor" superlub fe SCENE``
    (docs/continuum.md). Returns the keys copied."""
    copied = []
    for key, value in opts.getAll().items():
        if key.startswith(USER_PREFIX):
            name = key[len(USER_PREFIX):]
            opts[prefix + name] = "" if value is None else value
            copied.append(name)
    return copied


class ConvergenceError(InputError):
    """A solve that failed after step cutting; the message names the fix (scene keys)."""


def rigid_body_modes(V):
    """The six rigid-body modes of the vector space V as a PETSc NullSpace (for GAMG)."""
    x = V.tabulate_dof_coordinates()
    n_local = V.dofmap.index_map.size_local
    bs = V.dofmap.index_map_bs
    vecs = [compat.petsc_vector(V) for _ in range(6)]
    arrays = [np.zeros((n_local, bs)) for _ in range(6)]
    for k in range(3):
        arrays[k][:, k] = 1.0
    c = x[:n_local]
    arrays[3][:, 0], arrays[3][:, 1] = -c[:, 1], c[:, 0]
    arrays[4][:, 0], arrays[4][:, 2] = c[:, 2], -c[:, 0]
    arrays[5][:, 2], arrays[5][:, 1] = c[:, 1], -c[:, 2]
    for vec, arr in zip(vecs, arrays):
        with vec.localForm() as loc:
            loc.array[:n_local * bs] = arr.ravel()
            loc.array[n_local * bs:] = 0.0
    from dolfinx import la
    la.orthonormalize(vecs)
    return PETSc.NullSpace().create(vectors=vecs, comm=V.mesh.comm)


class Snes:
    """SNES on a compat.nonlinear_problem; ``solve()`` returns a SolveStats."""

    # GAMG is rebuilt at each solve's first Newton iteration, and when a Krylov solve
    # failed or took more than GROWTH x (the iterations right after the rebuild) + SLACK
    REBUILD_GROWTH, REBUILD_SLACK = 1.5, 5

    def __init__(self, problem, u, *, rtol, atol, max_it, linear_solver, ksp_rtol, nullspace,
                 monitor=None):
        """``monitor(iteration, residual norm)``: called at every Newton iteration (progress)."""
        self.problem, self.u = problem, u
        self._fresh, self._fresh_its = False, 0
        self._jacobian = False          # A and P hold a Jacobian (linear_solve)
        self._adaptive = linear_solver != "lu"   # a stale LU factor would be a wrong Newton
        comm = u.function_space.mesh.comm
        self.b = compat.create_vector(problem.L)
        self.A = compat.create_matrix(problem.a)
        self.P = compat.create_matrix(problem.a)
        if nullspace is not None:
            self.A.setNearNullSpace(nullspace)
            self.P.setNearNullSpace(nullspace)
        self.snes = PETSc.SNES().create(comm)
        p = f"fe{next(_PREFIX)}_"
        self.snes.setOptionsPrefix(p)
        opts = PETSc.Options()
        options = dict(snes_type="newtonls", snes_linesearch_type="bt", snes_linesearch_order=3,
                       snes_max_it=max_it, snes_rtol=rtol, snes_atol=atol, snes_stol=0.0,
                       snes_max_linear_solve_fail=max_it)
        if linear_solver == "lu":
            options.update(ksp_type="preonly", pc_type="lu", pc_factor_mat_solver_type="mumps")
        else:
            # GMRES also for the symmetric normal problem: with a stiff penalty the
            # Chebyshev-smoothed GAMG can turn indefinite (CG: DIVERGED_INDEFINITE_PC)
            options.update(ksp_type="gmres", ksp_gmres_restart=100, ksp_rtol=ksp_rtol, ksp_max_it=400,
                           pc_type="gamg", pc_gamg_type="agg", pc_gamg_agg_nsmooths=1,
                           # threshold 0 (drop only zeros): GAMG setup 18 s against 35 s at 0.01 on a
                           # 452k-DOF P2 patterned Jacobian, for 30 against 28 GMRES iterations
                           pc_gamg_threshold=0.0, mg_levels_ksp_type="chebyshev", mg_levels_pc_type="jacobi",
                           mg_levels_ksp_chebyshev_esteig_steps=20)
        for key, value in options.items():
            opts[p + key] = value
        user_options(opts, p)
        self.snes.setFunction(self._F, self.b)
        self.snes.setJacobian(self._J, self.A, self.P)
        self.snes.setFromOptions()
        if monitor is not None:
            self.snes.setMonitor(lambda _snes, it, rnorm: monitor(it, rnorm))
        self.x = compat.petsc_vec_of(u).copy()

    def set_atol(self, atol):
        rtol, _atol, stol, max_it = self.snes.getTolerances()
        self.snes.setTolerances(rtol=rtol, atol=atol, stol=stol, max_it=max_it)

    def _sync(self, x):
        x.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        x.copy(compat.petsc_vec_of(self.u))
        self.u.x.scatter_forward()

    def _F(self, _snes, x, b):
        self._sync(x)
        self.problem.F(x, b)

    def _J(self, snes, x, A, P):
        """Assemble the Jacobian A, and into the preconditioning matrix P too (a GAMG
        rebuild) as the comment above REBUILD_GROWTH says. Otherwise P and its GAMG hierarchy
        stay (PETSc skips the setup while P is unchanged): within a solve the contact changes
        few rows, and a rebuild (Galerkin products, 4.4 s on a 243k-DOF P2 patterned
        Jacobian) costs about 15 Krylov iterations."""
        self._sync(x)
        self.problem.J(x, A)
        ksp = snes.getKSP()
        its = ksp.getIterationNumber()
        if self._fresh:
            self._fresh_its, self._fresh = its, False
        if (not self._adaptive or snes.getIterationNumber() == 0 or ksp.getConvergedReason() < 0
                or its > self.REBUILD_GROWTH * self._fresh_its + self.REBUILD_SLACK):
            self.problem.J(x, P)
            self._fresh = True

    def residual(self):
        """A copy of the residual vector at the current u (boundary rows zero)."""
        x = compat.petsc_vec_of(self.u)
        b = self.b.duplicate()
        self.problem.F(x, b)
        return b

    def linear_solve(self, rhs):
        """w with J w = rhs, J the last Newton Jacobian (and its preconditioner; assembled at
        the current u before this solver's first solve); None if the Krylov solve fails."""
        ksp = self.snes.getKSP()
        if not self._jacobian:
            self._J(self.snes, compat.petsc_vec_of(self.u), self.A, self.P)
            ksp.setOperators(self.A, self.P)
            self._jacobian = True
        w = rhs.duplicate()
        ksp.solve(rhs, w)
        return w if ksp.getConvergedReason() > 0 else None

    def solve(self):
        """Newton from the current u; u holds the result (also when it failed)."""
        compat.petsc_vec_of(self.u).copy(self.x)
        self.snes.solve(None, self.x)
        self._jacobian = self._jacobian or self.snes.getIterationNumber() > 0
        self._sync(self.x)
        reason = self.snes.getConvergedReason()
        return SolveStats(reason > 0, self.snes.getIterationNumber(),
                          self.snes.getLinearSolveIterations(), int(reason))

    def destroy(self):
        for obj in (self.snes, self.A, self.P, self.b, self.x):
            obj.destroy()


class SolveStats:
    """Outcome of one Newton solve: converged, newton and linear iterations, SNES reason."""

    def __init__(self, converged, newton, linear, reason):
        self.converged, self.newton, self.linear, self.reason = converged, newton, linear, reason


class Stepper:
    """Adaptive increments of a load parameter: cut by 2 on failure, grow by 1.5 after easy steps.

    ``apply(value)`` sets the load, ``solve()`` returns SolveStats, ``save()`` and
    ``restore()`` keep/reset the last converged state. Each accepted step is recorded
    (value, newton, linear iterations, cuts so far) and, when ``progress`` (a
    continuum.fe.progress.Progress) is set, reported with each cut.
    """

    GROW, EASY = 1.5, 8

    def __init__(self, apply, solve, save, restore, max_cuts, what):
        self.apply, self.solve, self.save, self.restore = apply, solve, save, restore
        self.max_cuts, self.what = max_cuts, what
        self.steps, self.total_cuts = [], 0
        self.progress = None

    def march(self, start, end, n_steps):
        """Go from ``start`` (converged) to ``end``, first increment (end - start) / n_steps.

        Raises ConvergenceError after ``max_cuts`` consecutive halvings."""
        value, step = start, (end - start) / n_steps
        direction, tol = np.sign(end - start), 1e-9 * abs(end - start)
        cuts = 0
        while direction * (end - value) > tol:
            target = value + step
            if direction * (end - target) < tol:
                target = end
            self.apply(target)
            stats = self.solve()
            if not stats.converged:
                self.restore()
                self.apply(value)
                cuts += 1
                self.total_cuts += 1
                if cuts > self.max_cuts:
                    raise ConvergenceError(
                        f"{self.what}: Newton did not converge at {target:.6g} after {cuts - 1} "
                        f"step cuts (last SNES reason {stats.reason}); allowed fixes: [continuum] "
                        "max_step_cuts, load_steps/slide_steps, penalty, snes_max_it")
                if self.progress is not None:
                    self.progress.cut(self.what, target, stats.reason)
                step *= 0.5
                continue
            self.save()
            self.steps.append(dict(value=target, newton=stats.newton, linear=stats.linear, cuts=cuts))
            if self.progress is not None:
                self.progress.increment(self.what, target, start, end, stats.newton)
            value, cuts = target, 0
            if stats.newton <= self.EASY:
                step *= self.GROW
        return value
