"""Contact results of a solved state (docs/model.md section 4, "Per-bump results").

Global: the force on the slider F = int (p N - t_T) ds (slider.py, friction.py) times the
symmetry factor (4 quarter, 2 half), F_N its z and F_t its -x component (friction resists
the slider's motion along +x), the contact area A = int [g > 0] ds and its radius
sqrt(A / pi), the largest nodal pressure (pmax_nodal). Per bump (facet tags BUMP0 + id):
the same integrals over the cap, through one assembly against a DG0 test function (the
cells carrying a cap facet) scaled to the full bump by 1 / the mesher's ``fraction`` (the
cap's share inside the model; ``images`` = its copies in the full model), the equivalent
contact radius sqrt(A_i / pi) and the slipping fraction of its normal force: where
|s_T| > 10 eps, |t_T| > 0.995 mu p. Contact on the flat top: flat_force and its reach
(continuum.studies.zone_guard).

Peak pressure of a bump, three estimators (docs/continuum.md, "Peak pressure"):
- ``pmax``: Hertz of the bump's FE force, (6 f E*^2 / (pi^3 R_eff^2))^(1/3), E* the FE's,
  R_eff of the apex and the slider (dem_ref.hertz.peak_pressure). The chosen one: it
  converges as the force does, f^(1/3) (the paper's 1 mN scene, P2 levels 0 -> 1: forces
  0.7 %, pmax <= 0.25 %);
- ``pmax_moment``: the field's own, from the force and the second moments of the bump's
  z-traction about its centroid (dem_ref.hertz.peak_pressure_from_moments), no Hertz
  force law assumed; the check of the shape: at level 1 within 0.25 % of ``pmax`` on every
  bump in contact, at level 0 within 0.9 % (its level 0 -> 1 change up to 1.8 %);
- ``pmax_nodal``: the largest lumped nodal pressure over the cap (changes up to 8 %).
Moments odd in the coordinate normal to a mirror plane through a cut cap vanish in the
full bump; for a flat block the contact's moment estimate is the global pmax_max.

Recovered pressure for the pointwise mu(p) (problem.p_mu): the L2 projection of
p = kappa <g>_+ onto the P1 trace of the contact surface Gamma_c,
    find p_h in P1(Gamma_c): int p_h q ds = int p q ds  for all q,
a surface mass-matrix solve (CG + Jacobi; the matrix is fixed, the mesh does not move).
Measured on Hertz (P2, normal load): the load share carried where p_h > 0.7 p0 is
0.651 / 0.658 at 2.5 / 5 elements across a, against Hertz 1 - 0.7^3 = 0.657; the
quadrature-point pressure gives 0.724 / 0.670, the P2 projection 0.682 / 0.646, the
lumped P1 average 0.519 / 0.631 (docs/continuum.md, Friction).
"""
import numpy as np

import ufl
from dolfinx import fem
from dolfinx import mesh as dmesh
from mpi4py import MPI

from dem_ref import hertz
from dem_ref.coating import cof_per_bump, friction_coefficient
from meshes import tags

from . import compat, friction
from .newton import ConvergenceError

SLIP_FACTOR = 10.0


def symmetry_factor(symmetry):
    return {"quarter": 4.0, "half": 2.0, "none": 1.0}[symmetry]


class PostProcess:
    """Compiled functionals of a ContactProblem, evaluated on its current state."""

    def __init__(self, problem, symmetry, bumps=(), mirror_x=0.0, hertz_constants=None):
        self.pb, self.symmetry, self.mirror_x = problem, symmetry, float(mirror_x)
        self.hertz_constants = hertz_constants      # (E* [Pa], R_eff [m]) of an apex contact
        self.factor = symmetry_factor(symmetry)
        ds = problem.ds_c
        self.Q = compat.scalar_space(problem.mesh, "Lagrange", 1)
        self._owned = self.Q.dofmap.index_map.size_local
        t = problem.slider_traction
        t_n = problem.slider_traction_normal
        area = ufl.conditional(ufl.gt(problem.gap, 0.0), 1.0, 0.0)
        slipping = ufl.conditional(ufl.gt(ufl.dot(problem.slip, problem.slip),
                                          (SLIP_FACTOR * problem.eps_slip) ** 2), 1.0, 0.0)
        x = ufl.SpatialCoordinate(problem.mesh)
        dx, dy = x[0] - self.mirror_x, x[1]
        self._global = {k: fem.form(e * ds) for k, e in dict(
            fx=t[0], fz=t[2], fx_normal=t_n[0], area=area, fz_slip=slipping * t_n[2],
            mx=t_n[2] * dx, my=t_n[2] * dy, mxx=t_n[2] * dx * dx, myy=t_n[2] * dy * dy,
            mxy=t_n[2] * dx * dy).items()}
        self.p_nodal = fem.Function(self.Q, name="pressure")
        self.s_nodal = fem.Function(self.Q, name="slip")
        phi = ufl.TestFunction(self.Q)
        self._p_weighted = fem.form(problem.pressure * phi * ds)
        weight = self._assemble(fem.form(phi * ds))
        self._inv_weight = np.where(weight > 0, 1.0 / np.where(weight > 0, weight, 1.0), 0.0)
        self._slip_mag = ufl.sqrt(ufl.dot(problem.slip, problem.slip))
        fdim = problem.mesh.topology.dim - 1
        self.contact_dofs = fem.locate_dofs_topological(self.Q, fdim, problem.contact_facets)
        if problem.p_mu is not None:
            self._setup_projection(fdim)
        self.bumps = list(bumps)
        if self.bumps:
            self._setup_bumps(fdim, area, slipping)

    def _setup_projection(self, fdim):
        pb = self.pb
        P = pb.p_mu.function_space
        q, r = ufl.TestFunction(P), ufl.TrialFunction(P)
        dofs = fem.locate_dofs_topological(P, fdim, pb.contact_facets)
        n_all = P.dofmap.index_map.size_local + P.dofmap.index_map.num_ghosts
        off = np.setdiff1d(np.arange(n_all, dtype=np.int32), dofs)
        # dofs off Gamma_c: identity rows, zero right-hand side, so p_h = 0 there
        self._off_bc = fem.dirichletbc(compat.PETSc.ScalarType(0.0), off, P)
        self._mass = fem.petsc.assemble_matrix(fem.form(q * r * pb.ds_c), bcs=[self._off_bc],
                                               diagonal=1.0)
        self._mass.assemble()
        self._p_rhs = fem.form(pb.pressure * q * pb.ds_c)
        self._rhs = compat.create_vector(self._p_rhs)
        ksp = compat.PETSc.KSP().create(pb.mesh.comm)
        ksp.setOperators(self._mass)
        ksp.setType("cg")
        ksp.getPC().setType("jacobi")
        ksp.setTolerances(rtol=1e-12, atol=0.0, max_it=1000)
        self._ksp = ksp
        self.mu_dofs = dofs[dofs < P.dofmap.index_map.size_local]
        # the nodes' shares of the contact surface, int phi_i dA [m^2] (the lagged mu's
        # friction-weighted settling test, model.py)
        self.mu_weights = self._assemble(fem.form(q * pb.ds_c))[self.mu_dofs]

    def project_pressure(self):
        """Set problem.p_mu [Pa] to the L2 projection of kappa <g>_+ (module docstring)."""
        b = self._rhs
        with b.localForm() as loc:
            loc.set(0.0)
        fem.petsc.assemble_vector(b, self._p_rhs)
        b.ghostUpdate(addv=compat.PETSc.InsertMode.ADD, mode=compat.PETSc.ScatterMode.REVERSE)
        fem.petsc.set_bc(b, [self._off_bc])
        self._ksp.solve(b, compat.petsc_vec_of(self.pb.p_mu))
        if self._ksp.getConvergedReason() <= 0:
            raise ConvergenceError("pressure projection: CG on the surface mass matrix failed "
                                   f"(reason {self._ksp.getConvergedReason()}); allowed fixes: "
                                   "[continuum] mu_pressure = 'quadrature'")
        self.pb.p_mu.x.scatter_forward()

    def _setup_bumps(self, fdim, area, slipping):
        pb = self.pb
        W = compat.scalar_space(pb.mesh, "DG", 0)
        w = ufl.TestFunction(W)
        t = pb.slider_traction_normal
        conn = pb.mesh.topology.connectivity(fdim, fdim + 1)
        n_cells = W.dofmap.index_map.size_local
        self.cell_bump = np.full(n_cells + W.dofmap.index_map.num_ghosts, -1, dtype=np.int64)
        self.bump_dofs = []
        for k, b in enumerate(self.bumps):
            facets = compat.tagged(pb.facet_tags, tags.bump_tag(b["id"]))
            for f in facets:
                self.cell_bump[conn.links(f)[0]] = k
            self.bump_dofs.append(fem.locate_dofs_topological(self.Q, fdim, facets))
        # each cap cell's site: moments about it (no cancellation against |x| >> a)
        site = [fem.Function(W) for _ in range(2)]
        sel = self.cell_bump >= 0
        for c, key in enumerate(("x", "y")):
            site[c].x.array[sel] = [self.bumps[k][key] for k in self.cell_bump[sel]]
        x = ufl.SpatialCoordinate(pb.mesh)
        dx, dy = x[0] - site[0], x[1] - site[1]
        self._cellwise = {k: fem.form(e * w * pb.ds_c) for k, e in dict(
            fz=t[2], area=area, fz_slip=slipping * t[2], mx=t[2] * dx, my=t[2] * dy,
            mxx=t[2] * dx * dx, myy=t[2] * dy * dy, mxy=t[2] * dx * dy).items()}
        self._W, self._site = W, site
        # contact on the flat top (tags.TOP_FLAT), per cell: the zone guard's flat check
        ds_flat = ufl.Measure("ds", domain=pb.mesh, subdomain_data=pb.facet_tags,
                              metadata={"quadrature_degree": 2 * pb.order + 2})(tags.TOP_FLAT)
        self._flat_form = fem.form(t[2] * w * ds_flat)
        self._cell_xy = dmesh.compute_midpoints(pb.mesh, fdim + 1, np.arange(n_cells, dtype=np.int32))[:, :2]
        # the mesher's share of each cap inside the model (1, 1/2 or 1/4): full-bump values
        # are the model's cap integrals / fraction; the full model holds factor * fraction copies
        fraction = np.array([b.get("fraction", 1.0) for b in self.bumps])
        self.bump_factor = 1.0 / fraction
        self.bump_images = self.factor * fraction
        self.cell_bump = self.cell_bump[:n_cells]
        # mirror planes through a cut cap (x = slider_x of a quarter model, y = 0): the full
        # bump's moments odd in that coordinate vanish, the even ones scale with 1 / fraction
        xy = np.array([[b["x"], b["y"]] for b in self.bumps]).reshape(-1, 2)
        tol = 1e-9 * max(1e-12, float(np.abs(xy).max(initial=0.0)))
        self.cut_x = (self.symmetry == "quarter") & (np.abs(xy[:, 0] - self.mirror_x) <= tol)
        self.cut_y = (self.symmetry in ("quarter", "half")) & (np.abs(xy[:, 1]) <= tol)

    def _assemble(self, form):
        """Owned values of an assembled linear form (summed over ranks)."""
        vec = fem.petsc.assemble_vector(form)
        vec.ghostUpdate(addv=compat.PETSc.InsertMode.ADD, mode=compat.PETSc.ScatterMode.REVERSE)
        arr = vec.array_r.copy()
        vec.destroy()
        return arr

    def nodal_fields(self):
        """Nodal (P1) pressure as the lumped average int p phi_i ds / int phi_i ds, and |s_T|.

        Point values of p = kappa <g>_+ are no measure of the pressure: with a stiff
        penalty the nodes of a P1 facet under the curved slider sit just outside it
        (h^2 / 8 R_s > p / kappa) while its quadrature points penetrate."""
        n = self._owned
        self.p_nodal.x.array[:n] = self._assemble(self._p_weighted)[:n] * self._inv_weight[:n]
        self.p_nodal.x.scatter_forward()
        compat.interpolate_expression(self.s_nodal, self._slip_mag)

    def _max_over(self, dofs):
        dofs = dofs[dofs < self._owned]
        local = float(np.max(self.p_nodal.x.array[dofs])) if len(dofs) else 0.0
        return self.pb.mesh.comm.allreduce(local, op=MPI.MAX)

    def field_cof(self, state):
        """COF [-] of full sliding with beta = 0 on the current (frictionless) state ``state``
        (evaluate's dict) under the scene's friction rule (continuum/bem/friction.py on the
        FE's field): pointwise, int mu(p) t_z ds / int t_z ds with the coating's sharp step
        on the FE's recovered pressure (projected here first; the quadrature-point pressure
        under [continuum] mu_pressure = 'quadrature'); per bump, sum mu(P_max,i) f_i / sum f_i
        over the bumps (a flat block: mu of its P_max)."""
        pb, c = self.pb, self.pb.coating
        if pb.friction_rule == "per_bump" and c.mu_low != c.mu_high:
            bumps = state.get("bumps")
            if bumps is None:
                return float(friction_coefficient(state["pmax_max"], c.mu_low, c.mu_high, c.p_crit))
            f = bumps["force"] * bumps["images"]
            return cof_per_bump(f, bumps["pmax"], c.mu_low, c.mu_high, c.p_crit) if f.sum() > 0 else float("nan")
        if pb.p_mu is not None:
            self.project_pressure()
        if not hasattr(self, "_mu_fz"):
            p = pb.pressure if pb.p_mu is None else pb.p_mu
            mu = friction.mu_pointwise(p, c.mu_low, c.mu_high, c.p_crit, 0.0)
            self._mu_fz = fem.form(mu * pb.slider_traction_normal[2] * pb.ds_c)
        comm = pb.mesh.comm
        fz = compat.assemble_scalar(self._global["fz"], comm)
        return compat.assemble_scalar(self._mu_fz, comm) / fz if fz > 0 else float("nan")

    def normal_force(self):
        """F_N [N] alone (the z force on the slider, full model): one facet integral."""
        return self.factor * compat.assemble_scalar(self._global["fz"], self.pb.mesh.comm)

    def evaluate(self):
        """A dict of global results (SI) and, for patterned meshes, per-bump arrays."""
        comm = self.pb.mesh.comm
        self.nodal_fields()
        g = {k: compat.assemble_scalar(f, comm) for k, f in self._global.items()}
        f = self.factor
        f_n = f * g["fz"]
        area = f * g["area"]
        fx = 0.0 if self.symmetry == "quarter" else f   # x forces cancel across x = 0
        out = dict(normal_force=f_n, friction_force=-fx * g["fx"],
                   friction_force_normal_part=-fx * g["fx_normal"],
                   contact_area=area, contact_radius_area=float(np.sqrt(area / np.pi)),
                   pmax_nodal=self._max_over(self.contact_dofs),
                   slip_fraction=(g["fz_slip"] / g["fz"]) if g["fz"] > 0 else 0.0)
        if self.bumps:
            bumps = out["bumps"] = self._per_bump()
            touching = bumps["force"] > 0
            out["pmax_max"] = float(np.max(bumps["pmax"][touching], initial=0.0))
            out["pmax_moment_max"] = float(np.max(bumps["pmax_moment"][touching], initial=0.0))
            if touching.any():      # the shape check of the most loaded bump
                k = int(np.argmax(bumps["force"]))
                out["pmax_shape_ratio"] = float(bumps["pmax_moment"][k] / bumps["pmax"][k])
            out.update(self._flat_contact())
        else:   # one contact about (mirror_x, 0), cut by the model's mirror planes
            sums = {k: np.array([g[k]]) for k in ("fz", "mx", "my", "mxx", "myy", "mxy")}
            out["pmax_max"] = float(self._moments_to_pmax(
                sums, np.array([f]), np.array([self.symmetry == "quarter"]),
                np.array([self.symmetry != "none"]))[0])
        return out

    def _per_bump(self):
        comm = self.pb.mesh.comm
        sums = {}
        n = len(self.bumps)
        sel = self.cell_bump >= 0
        for k, form in self._cellwise.items():
            arr = self._assemble(form)[:len(self.cell_bump)]
            local = np.bincount(self.cell_bump[sel], weights=arr[sel], minlength=n)
            sums[k] = comm.allreduce(local, op=MPI.SUM)
        force = sums["fz"] * self.bump_factor
        area = sums["area"] * self.bump_factor
        pmax_nodal = np.array([self._max_over(d) for d in self.bump_dofs])
        slip = np.where(sums["fz"] > 0, sums["fz_slip"] / np.where(sums["fz"] > 0, sums["fz"], 1.0), 0.0)
        e_star, r_eff = self.hertz_constants
        return dict(ids=np.array([b["id"] for b in self.bumps]),
                    x=np.array([b["x"] for b in self.bumps]), y=np.array([b["y"] for b in self.bumps]),
                    force=force, pmax=hertz.peak_pressure(force, e_star, r_eff),
                    pmax_moment=self._moments_to_pmax(sums, self.bump_factor, self.cut_x, self.cut_y),
                    pmax_nodal=pmax_nodal,
                    contact_radius=np.sqrt(area / np.pi), slip_fraction=slip, images=self.bump_images)

    def _flat_contact(self):
        """flat_force [N] (full model) carried by the flat top, and flat_contact_reach [m]: the
        largest distance from the slider's path so far (x0 .. x0 + offset, y = 0) of a cell
        whose flat facets carry contact (0 when none does)."""
        comm = self.pb.mesh.comm
        arr = self._assemble(self._flat_form)[:len(self._cell_xy)]
        slider = self.pb.slider
        start = slider.x0
        end = start + float(slider.offset.value)
        xy = self._cell_xy[arr > 0.0]
        x = np.clip(xy[:, 0], min(start, end), max(start, end))
        reach = float(np.max(np.hypot(xy[:, 0] - x, xy[:, 1]), initial=0.0))
        return dict(flat_force=self.factor * comm.allreduce(float(arr.sum()), op=MPI.SUM),
                    flat_contact_reach=comm.allreduce(reach, op=MPI.MAX))

    @staticmethod
    def _moments_to_pmax(sums, k, cut_x, cut_y):
        """dem_ref.hertz.peak_pressure_from_moments of the full contacts' z-traction: model
        integrals times k (1 / the share inside the model); the moments odd in the coordinate
        normal to a mirror plane through a contact (cut_x, cut_y) vanish in the full model."""
        f = sums["fz"] * k
        mx = np.where(cut_x, 0.0, sums["mx"] * k)
        my = np.where(cut_y, 0.0, sums["my"] * k)
        mxy = np.where(cut_x | cut_y, 0.0, sums["mxy"] * k)
        safe = np.where(f > 0, f, 1.0)
        sxx = sums["mxx"] * k - mx * mx / safe
        syy = sums["myy"] * k - my * my / safe
        sxy = mxy - mx * my / safe
        return hertz.peak_pressure_from_moments(f, sxx, syy, sxy)
