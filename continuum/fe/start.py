"""The normal loading's start: the displacement of Hertz pressures where a reduction puts the load.

docs/model.md section 4. Penalty Newton from u = 0 at the full approach begins with every point of
the rigid overlap in contact; each iteration then releases about one rim of quadrature
points (a residual ratio of ~0.6 per iteration on the paper's pattern at 1 mN: 13 Newton
iterations for the first solve at 126k DOFs). The start instead puts the load where the
half-space reduction puts it (``hertz_discs``: its per-bump forces f_k at the slider's
position, dem_ref.halfspace.HalfSpace.solve_at, each as Hertz's pressure
    p_k(r) = 3 f_k / (2 pi a_k^2) sqrt(1 - r^2 / a_k^2),  a_k = (3 f_k R_eff / (4 E*))^(1/3)
(Hertz, docs/model.md section 2; dem_ref.hertz.profile_peak, radius_at_force)
about the cap's point nearest the slider's axis; a flat block: the slider's Hertz pressure
about its axis) and solves the linear block for it,
    K u0 = -int p e_z . v ds   (the block stiffness alone, one Krylov solve):
inside each patch the surface of u0 is close to the slider's (Hertz's pressure makes a
sphere conform), so Newton starts with the contact set and the field near the solution.
"""
from __future__ import annotations

import numpy as np

import dolfinx.fem.petsc
import ufl
from dolfinx import fem
from petsc4py import PETSc

from dem_ref import hertz

from . import compat


class Discs:
    """Hertz pressure discs: centres (n, 2) [m], forces (n,) [N], radii (n,) [m]."""

    def __init__(self, centres, forces, radii):
        keep = np.asarray(forces) > 0.0
        self.centres = np.asarray(centres, float).reshape(-1, 2)[keep]
        self.forces, self.radii = np.asarray(forces, float)[keep], np.asarray(radii, float)[keep]

    def pressure(self, x, y):
        """The summed pressure [Pa] at points (x, y) [m] (arrays of one shape)."""
        p = np.zeros(np.shape(x))
        for (cx, cy), f, a in zip(self.centres, self.forces, self.radii):
            r2 = ((x - cx) ** 2 + (y - cy) ** 2) / (a * a)
            p += hertz.profile_peak(f, a) * np.sqrt(np.maximum(1.0 - r2, 0.0))
        return p


def hertz_discs(scene, state, e_star, slider_x, target):
    """The discs of the module docstring: ``state`` the half-space reduction's solve_at at
    the target load [N] and the slider's position x = slider_x [m] (None: a flat block, the
    slider's Hertz contact under the target on E* [Pa])."""
    r_s = scene.slider.radius
    if state is None:
        return Discs([(slider_x, 0.0)], [target], [hertz.radius_at_force(target, e_star, r_s)])
    r_b = np.asarray(state["bump_radius"], float)      # each bump's own apex radius
    sites, forces = np.asarray(state["site"], float).reshape(-1, 2), np.asarray(state["force"], float)
    # the contact point of two spheres lies on the line of their centres, R_b / (R_b + R_s)
    # of the way from the bump's axis to the slider's
    axis = np.array([slider_x, 0.0])
    centres = sites + (axis - sites) * (r_b / (r_b + r_s))[:, None]
    radii = hertz.radius_at_force(forces, e_star, hertz.effective_radius(r_b, r_s))
    return Discs(centres, forces, radii)


def start_rhs(pb, discs):
    """The load vector -int p e_z . v ds_c [N] of the discs' pressure p (interpolated into
    the scalar Lagrange space of the displacement's order), zero in the Dirichlet rows."""
    p = fem.Function(compat.scalar_space(pb.mesh, "Lagrange", pb.order))
    p.interpolate(lambda x: discs.pressure(x[0], x[1]))
    p.x.scatter_forward()
    v = ufl.TestFunction(pb.V)
    b = dolfinx.fem.petsc.assemble_vector(fem.form(-p * v[2] * pb.ds_c))
    b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
    dolfinx.fem.petsc.set_bc(b, pb.bcs)
    return b
