"""The UFL model: linear elasticity + penalty normal contact + regularised Coulomb friction.

docs/model.md section 4. Unknown: the substrate displacement u [m] (Lagrange P1 or P2). With
sigma = lambda tr(eps) I + 2 G eps (E', nu) the residual is
    R(u; v) = int sigma(u) : eps(v) dx + int kappa <g>_+ N . v ds - int t_T . v ds,
the penalty part being the derivative of int kappa <g>_+^2 / 2 ds (slider.py: g, N),
kappa = kappa0 E' / h, h the adjacent cell's diameter. t_T (friction.py) uses the slip
s = u - u_ref - X e_x, u_ref the state at the end of the (frictionless) normal loading,
X the slider's travel. mu in t_T is either a UFL function of kappa <g>_+ (pointwise rule,
mu_pressure = "quadrature") or a lagged field the driver sets between solves: the DG0
``mu_cell`` (per-bump rule) or mu_pointwise of the P1 ``p_mu`` (pointwise rule,
mu_pressure = "projected"); ``lagged_mu`` says which. Boundary conditions (meshes/tags.py): BOTTOM clamped, SYM_X
u_x = 0, SYM_Y u_y = 0, SIDES and the top free outside the contact.
"""
import numpy as np

import ufl
from dolfinx import fem
from petsc4py import PETSc

from dem_ref.mindlin import shear_modulus
from meshes import tags

from . import compat, friction
from .slider import SphereSlider


class ContactProblem:
    """Spaces, boundary conditions and forms of one mesh; no solving (newton.py does that)."""

    def __init__(self, mesh, facet_tags, *, youngs, poisson, order, penalty, slider_radius,
                 z_top, coating, friction_rule, smoothing, mu_pressure="projected", slider_x=0.0):
        self.mesh, self.facet_tags = mesh, facet_tags
        self.youngs, self.poisson, self.order = float(youngs), float(poisson), int(order)
        fdim = mesh.topology.dim - 1
        mesh.topology.create_connectivity(fdim, mesh.topology.dim)
        self.V = compat.vector_space(mesh, order)
        self.u = fem.Function(self.V, name="displacement")
        self.u_ref = fem.Function(self.V)
        self.slider = SphereSlider(mesh, slider_radius, z_top, slider_x)
        self.bcs = self._bcs(fdim)
        present = set(mesh.comm.allreduce(np.unique(facet_tags.values).tolist()))     # every rank's tags
        self.contact_tags = sorted(tags.contact_tags(present))
        facets = np.concatenate([compat.tagged(facet_tags, t) for t in self.contact_tags]
                                or [np.zeros(0, np.int32)])
        self.contact_facets = np.unique(facets)
        self.contact_mt = compat.meshtags(mesh, fdim, self.contact_facets,
                                          np.ones(len(self.contact_facets), np.int32))
        q = 2 * order + 2
        self.ds_c = ufl.Measure("ds", domain=mesh, subdomain_data=self.contact_mt,
                                metadata={"quadrature_degree": q})(1)
        self.h = fem.Function(compat.scalar_space(mesh, "DG", 0))
        compat.interpolate_expression(self.h, ufl.CellDiameter(mesh))
        self.kappa0 = fem.Constant(mesh, PETSc.ScalarType(penalty))
        self.kappa = self.kappa0 * self.youngs / self.h
        self.eps_slip = fem.Constant(mesh, PETSc.ScalarType(1.0))
        self.mu_cell = fem.Function(compat.scalar_space(mesh, "DG", 0), name="mu")
        self.mu_cell.x.array[:] = coating.mu_low
        self.coating, self.friction_rule, self.smoothing = coating, friction_rule, smoothing
        # the recovered pressure [Pa] mu(p) switches on (set by PostProcess.project_pressure)
        self.p_mu = None
        if (friction_rule == "pointwise" and mu_pressure == "projected"
                and coating.mu_low != coating.mu_high):
            self.p_mu = fem.Function(compat.scalar_space(mesh, "Lagrange", 1), name="mu_pressure")
        self._build_forms()

    # --- boundary conditions --------------------------------------------------------
    def _bcs(self, fdim):
        V, ft = self.V, self.facet_tags
        bcs = [compat.zero_bc(V, None, fem.locate_dofs_topological(V, fdim, compat.tagged(ft, tags.BOTTOM)))]
        for tag, comp in ((tags.SYM_X, 0), (tags.SYM_Y, 1)):
            facets = compat.tagged(ft, tag)
            if self.mesh.comm.allreduce(len(facets)) > 0:
                bcs.append(compat.zero_bc(V, comp, fem.locate_dofs_topological(V.sub(comp), fdim, facets)))
        return bcs

    # --- forms ----------------------------------------------------------------------
    def sigma(self, w):
        e, nu = self.youngs, self.poisson
        lam, g = e * nu / ((1 + nu) * (1 - 2 * nu)), shear_modulus(e, nu)
        eps = ufl.sym(ufl.grad(w))
        return lam * ufl.tr(eps) * ufl.Identity(3) + 2 * g * eps

    def _build_forms(self):
        u, v, du = self.u, ufl.TestFunction(self.V), ufl.TrialFunction(self.V)
        y = ufl.SpatialCoordinate(self.mesh) + u
        g = self.slider.penetration(y)
        gp = ufl.conditional(ufl.gt(g, 0.0), g, 0.0)
        self.pressure = self.kappa * gp
        self.gap = g
        energy = 0.5 * self.kappa * gp * gp * self.ds_c
        elastic = ufl.inner(self.sigma(u), ufl.sym(ufl.grad(v))) * ufl.dx
        contact_normal = ufl.derivative(energy, u, v)
        f_normal = elastic + contact_normal
        n = self.slider.normal(y)
        s = u - self.u_ref - ufl.as_vector((self.slider.offset, 0.0, 0.0))
        self.slip = friction.tangential_slip(s, n)
        c = self.coating
        self.lagged_mu = c.mu_low != c.mu_high and (self.friction_rule == "per_bump"
                                                    or self.p_mu is not None)
        if c.mu_low == c.mu_high:
            self.mu = c.mu_low
        elif self.friction_rule == "pointwise":
            p_mu = self.pressure if self.p_mu is None else self.p_mu
            self.mu = friction.mu_pointwise(p_mu, c.mu_low, c.mu_high, c.p_crit, self.smoothing)
        else:
            self.mu = self.mu_cell
        self.traction_t = friction.coulomb_traction(self.mu, self.pressure, self.slip, self.eps_slip)
        friction_part = ufl.dot(self.traction_t, v) * self.ds_c
        f_slide = f_normal - friction_part
        # traction on the slider [Pa]: the pressure along N, minus the friction on the substrate
        self.slider_traction_normal = self.pressure * self.slider.gradient(y)
        self.slider_traction = self.slider_traction_normal - self.traction_t
        self.residual_normal, self.residual_slide = f_normal, f_slide
        self.jacobian_normal = ufl.derivative(f_normal, u, du)
        self.jacobian_slide = ufl.derivative(f_slide, u, du)
        # the same Jacobians split (assembly.py): the block's stiffness K, linear in u, and
        # the contact (and friction) terms on the contact surface
        self.block_stiffness = ufl.derivative(elastic, u, du)
        self.contact_jacobian_normal = ufl.derivative(contact_normal, u, du)
        self.contact_jacobian_slide = ufl.derivative(contact_normal - friction_part, u, du)
