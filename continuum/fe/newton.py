"""Newton that does not give up: PETSc SNES newtonls + backtracking line search, Krylov +
GAMG with the rigid-body near-nullspace, and adaptive increments that cut on failure and
grow on success.

A plain Newton on a penalty contact cycles between active sets once the contact is
resolved by many elements (the issue's prototype); the backtracking line search on the
residual norm, small first increments and warm starts end the cycling. A solve that
still fails after ``max_cuts`` halvings raises ConvergenceError naming the stage and the
scene keys to change: never a silent wrong answer.
"""
import numpy as np

from petsc4py import PETSc

from dem_ref.errors import InputError

from . import compat

USER_PREFIX = "superlub_"
# one options prefix per distinct set of solver options: PETSc 3.18's options database
# holds at most 512 entries for the whole process, which a prefix per solver filled after
# ~25 solvers (a test session; a study of many points)
_PREFIXES = {}


def options_prefix(options):
    """The options prefix of the solver options ``options`` and the user's USER_PREFIX
    options of the moment (shared by equal sets of both)."""
    user = {k: v for k, v in PETSc.Options().getAll().items() if k.startswith(USER_PREFIX)}
    key = tuple(sorted((k, str(v)) for k, v in list(options.items()) + list(user.items())))
    return _PREFIXES.setdefault(key, f"fe{len(_PREFIXES)}_")


def user_options(opts, prefix):
    """Copy the user's PETSc options of the fixed prefix USER_PREFIX onto this solver's own
    ``prefix`` (options_prefix: one per distinct option set), after the defaults, so that they win: e.g.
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


def linear_options(linear_solver, ksp_rtol):
    """PETSc options of the Newton step's linear solve ([continuum] linear_solver)."""
    if linear_solver == "lu":
        return dict(ksp_type="preonly", pc_type="lu", pc_factor_mat_solver_type="mumps")
    # GMRES also for the symmetric normal problem: with a stiff penalty the
    # Chebyshev-smoothed GAMG can turn indefinite (CG: DIVERGED_INDEFINITE_PC)
    # right preconditioning: GMRES then stops on the true residual |b - A x|, not the
    # preconditioned one, which a hierarchy kept from another matrix (pc_reuse) can make
    # small while |b - A x| is not (a flat 1 mN point's tangent: 1e-4 preconditioned,
    # 0.17 true on the block's hierarchy, a load balance 22x too stiff)
    options = dict(ksp_type="gmres", ksp_gmres_restart=100, ksp_rtol=ksp_rtol, ksp_max_it=Snes.KSP_MAX_IT,
                   ksp_pc_side="right")
    if linear_solver == "hypre":
        # BoomerAMG with HMIS coarsening and extended+i interpolation (the 3-D setting
        # hypre recommends): its setup is ~10x cheaper than GAMG's on the P2 Jacobians
        options.update(pc_type="hypre", pc_hypre_type="boomeramg", pc_hypre_boomeramg_coarsen_type="HMIS",
                       pc_hypre_boomeramg_interp_type="ext+i", pc_hypre_boomeramg_strong_threshold=0.5,
                       pc_hypre_boomeramg_agg_nl=1)
        return options
    options.update(pc_type="gamg", pc_gamg_type="agg", pc_gamg_agg_nsmooths=1,
                   # threshold 0 (drop only zeros): GAMG setup 18 s against 35 s at 0.01 on a
                   # 452k-DOF P2 patterned Jacobian, for 30 against 28 GMRES iterations
                   pc_gamg_threshold=0.0, mg_levels_ksp_type="chebyshev", mg_levels_pc_type="jacobi",
                   mg_levels_ksp_chebyshev_esteig_steps=20)
    return options


class FormJacobian:
    """The Jacobian as the problem's whole form, assembled at every call."""

    def __init__(self, problem, u):
        self.problem, self.u = problem, u

    def matrix(self):
        return compat.create_matrix(self.problem.a)

    def assemble(self, A):
        self.problem.J(compat.petsc_vec_of(self.u), A)


class Snes:
    """SNES on a compat.nonlinear_problem; ``solve()`` returns a SolveStats."""

    # the multigrid hierarchy is rebuilt when a Krylov solve failed or took more than
    # GROWTH x (the iterations right after the last rebuild) + SLACK, and (pc_reuse =
    # "solve") at each solve's first Newton iteration
    REBUILD_GROWTH, REBUILD_SLACK = 1.5, 5
    KSP_MAX_IT = 400

    def __init__(self, problem, u, *, rtol, atol, max_it, linear_solver, ksp_rtol, nullspace,
                 monitor=None, jacobian=None, pc_reuse="solve", ksp_forcing="fixed", line_search="bt"):
        """``monitor(iteration, residual norm)``: called at every Newton iteration (progress);
        ``jacobian``: matrix() and assemble(A) of the Jacobian at the current u (assembly.py's
        block stiffness plus contact terms; None: FormJacobian, the problem's whole form);
        ``pc_reuse``: "solve" (a new hierarchy at each solve's first iteration) or "adaptive"
        (kept across solves while the Krylov iterations stay low); ``ksp_forcing``: "fixed"
        (ksp_rtol) or "eisenstat_walker" (the Krylov tolerance tied to the Newton residual's
        decrease, PETSc's -snes_ksp_ew, at most 0.9; the tangent solves keep ksp_rtol).
        ``line_search``: "bt" (backtracking on the residual norm) or "cp" (PETSc's critical
        point search: the step along the Newton direction where F . dx = 0, the minimum of
        the energy along it where F is an energy's gradient, as in frictionless contact)."""
        self.problem, self.u = problem, u
        self.jacobian = jacobian or FormJacobian(problem, u)
        self.rebuilds, self.pc_reuse, self.ksp_rtol = 0, pc_reuse, ksp_rtol
        self._fresh, self._fresh_its = False, None
        self._jacobian = False          # A and P hold a Jacobian (linear_solve)
        self._adaptive = linear_solver != "lu"   # a stale LU factor would be a wrong Newton
        comm = u.function_space.mesh.comm
        self.b = compat.create_vector(problem.L)
        self.A, self.P = self.jacobian.matrix(), self.jacobian.matrix()
        if nullspace is not None:
            self.A.setNearNullSpace(nullspace)
            self.P.setNearNullSpace(nullspace)
        self.snes = PETSc.SNES().create(comm)
        opts = PETSc.Options()
        options = dict(snes_type="newtonls", snes_linesearch_type=line_search, snes_linesearch_order=3,
                       snes_max_it=max_it, snes_rtol=rtol, snes_atol=atol, snes_stol=0.0,
                       snes_max_linear_solve_fail=max_it)
        if line_search == "cp":
            # its stop at |F . dx| < atol |dx| (default 1e-15) is in SI: here forces of uN
            # times displacements of nm are below it, and it ended a solve at iteration 0
            # as converged (a 10 uN flat point)
            options.update(snes_linesearch_atol=0.0)
        options.update(linear_options(linear_solver, ksp_rtol))
        if ksp_forcing == "eisenstat_walker" and linear_solver != "lu":
            options.update(snes_ksp_ew=True, snes_ksp_ew_rtolmax=0.9)
        p = options_prefix(options)
        self.snes.setOptionsPrefix(p)
        for key, value in options.items():
            opts[p + key] = value
        user_options(opts, p)
        self.snes.setFunction(self._F, self.b)
        self._retry = None
        if pc_reuse == "adaptive" and self._adaptive:
            self.snes.setJacobian(self._J, self.A, self.A)
            self.snes.setFromOptions()
            self._retry = RetryingKsp(self, comm, p)
        else:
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
        """Assemble the Jacobian A, and copy it into the preconditioning matrix P (a
        multigrid rebuild) as the comment above REBUILD_GROWTH says. Otherwise P and its
        hierarchy stay (PETSc skips the setup while P is unchanged): within a solve the
        contact changes few rows, and a GAMG rebuild (Galerkin products, 4.4 s on a 243k-DOF
        P2 patterned Jacobian) costs about 15 Krylov iterations. ``rebuilds`` counts them."""
        self._sync(x)
        self.jacobian.assemble(A)
        if self._retry is not None:     # the preconditioner is the linear solve's (RetryingKsp)
            return
        ksp = snes.getKSP()
        its = ksp.getIterationNumber()
        if self._fresh:
            self._fresh_its, self._fresh = its, False
        first = snes.getIterationNumber() == 0
        if (not self._adaptive or self._fresh_its is None or first or ksp.getConvergedReason() < 0
                or its > self.REBUILD_GROWTH * self._fresh_its + self.REBUILD_SLACK):
            if P.assembled:
                A.copy(P, structure=PETSc.Mat.Structure.SAME_NONZERO_PATTERN)
            else:                       # a new matrix without its pattern: MatCopy needs one
                self.jacobian.assemble(P)
            self._fresh = True
            self.rebuilds += 1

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
            ksp.setOperators(self.A, self.A if self._retry is not None else self.P)
            self._jacobian = True
        w = rhs.duplicate()
        if self._adaptive:     # the Newton solves' forcing or cap may have left other tolerances
            ksp.setTolerances(rtol=self.ksp_rtol, max_it=self.KSP_MAX_IT)
        ksp.solve(rhs, w)
        return w if ksp.getConvergedReason() > 0 else None

    def block_solve(self, K, rhs):
        """w with K w = rhs (K: the block stiffness, assembly.py) by this solver's Krylov
        method, preconditioned on K itself (the next Newton iteration builds its own); None
        if the Krylov solve fails."""
        ksp = self.snes.getKSP()
        ksp.setOperators(K, K)
        ksp.setTolerances(rtol=self.ksp_rtol, max_it=self.KSP_MAX_IT)
        w = rhs.duplicate()
        if self._retry is None:
            self.rebuilds += 1
            self._fresh_its = None      # the next Jacobian rebuilds the preconditioner on P
        else:
            self._retry.invalidate()    # a new hierarchy on K, kept while it serves
        ksp.solve(rhs, w)
        self._jacobian = False      # the operators are no Jacobian now (linear_solve)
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
        if self._retry is not None:
            self._retry.inner.destroy()


class RetryingKsp:
    """The linear solve of a Newton step under pc_reuse = "adaptive": a PETSc KSP of type
    python around the Krylov method and its multigrid (``inner``, the solver's options).
    The hierarchy built on an earlier matrix is tried first, its GMRES stopped at GROWTH x
    (the iterations right after that rebuild) + SLACK; if that does not converge, the
    hierarchy is rebuilt on the current matrix (copied into the solver's P) and the solve
    repeated from zero. So a kept hierarchy costs at most that many wasted iterations and
    Newton always gets the converged step: stopping the kept solve and letting Newton take
    its partial step instead cost the 242k-DOF 1 mN point 4 Newton iterations (11 against
    7); never stopping it, one Krylov solve of 390 iterations. ``owner.rebuilds`` counts
    the hierarchies built."""

    def __init__(self, owner, comm, prefix):
        self.owner, self.fresh_its = owner, None
        self.inner = PETSc.KSP().create(comm)
        self.inner.setOptionsPrefix(prefix)
        self.inner.setFromOptions()
        outer = owner.snes.getKSP()
        outer.setType("python")
        outer.setPythonContext(self)
        outer.getPC().setType("none")

    def invalidate(self):
        """Build a new hierarchy at the next solve."""
        self.fresh_its = None

    def _rebuild(self, op):
        o = self.owner
        if o.P.assembled:
            op.copy(o.P, structure=PETSc.Mat.Structure.SAME_NONZERO_PATTERN)
        else:                           # a new matrix without its pattern: MatCopy needs one
            o.jacobian.assemble(o.P)
        o.rebuilds += 1

    def solve(self, ksp, b, x):
        op = ksp.getOperators()[0]
        rtol = ksp.getTolerances()[0]
        inner, its = self.inner, 0
        inner.setOperators(op, self.owner.P)
        if self.fresh_its is not None:
            limit = int(self.owner.REBUILD_GROWTH * self.fresh_its + self.owner.REBUILD_SLACK)
            inner.setTolerances(rtol=rtol, max_it=max(limit, 1))
            inner.solve(b, x)
            its = inner.getIterationNumber()
            if inner.getConvergedReason() > 0:
                ksp.setIterationNumber(its)
                ksp.setConvergedReason(inner.getConvergedReason())
                return
        self._rebuild(op)
        inner.setTolerances(rtol=rtol, max_it=self.owner.KSP_MAX_IT)
        inner.solve(b, x)
        self.fresh_its = inner.getIterationNumber()
        ksp.setIterationNumber(its + self.fresh_its)
        ksp.setConvergedReason(inner.getConvergedReason())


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
