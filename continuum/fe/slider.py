"""The rigid analytic slider: a sphere of radius R_s over the z axis (docs/model.md section 4).

Its lowest point sits at (x0 + X, 0, z_top - d): x0 its start ([continuum] slider_x), X
the sliding offset along x, d the normal approach (indentation) measured from z_top, the highest point of the undeformed
surface. Lower surface height at horizontal distance rho from its axis, in the
cancellation-free form
    z_s(rho) = z_top - d + rho^2 / (R_s + sqrt(R_s^2 - rho^2)).
Penetration of a surface point at current position y = x + u (positive inside):
    g = y_z - z_s(rho(y)),
so the penalty pressure p = kappa <g>_+ acts along N = grad_y g = (-dz_s/dx, -dz_s/dy, 1).
"""
import ufl
from dolfinx import fem
from petsc4py import PETSc


class SphereSlider:
    """UFL expressions of the slider's gap and normal; ``approach``/``offset`` are Constants [m],
    ``x0`` [m] the axis' start."""

    def __init__(self, mesh, radius, z_top, x0=0.0):
        self.radius = float(radius)
        self.z_top, self.x0 = float(z_top), float(x0)
        self.approach = fem.Constant(mesh, PETSc.ScalarType(0.0))
        self.offset = fem.Constant(mesh, PETSc.ScalarType(0.0))

    def _root(self, y):
        r = self.radius
        rho2 = (y[0] - self.x0 - self.offset) ** 2 + y[1] ** 2
        return rho2, ufl.sqrt(ufl.max_value(r * r - rho2, (1e-3 * r) ** 2))

    def penetration(self, y):
        """g [m] of the point at current position y (UFL vector)."""
        rho2, root = self._root(y)
        z_s = self.z_top - self.approach + rho2 / (self.radius + root)
        return y[2] - z_s

    def gradient(self, y):
        """N = dg/dy = (-dz_s/dx, -dz_s/dy, 1): the pressure's direction on the slider."""
        _rho2, root = self._root(y)
        return ufl.as_vector((-(y[0] - self.x0 - self.offset) / root, -y[1] / root, 1.0))

    def normal(self, y):
        """Unit normal N / |N| of the slider surface at y (pointing up, +z)."""
        n = self.gradient(y)
        return n / ufl.sqrt(ufl.dot(n, n))
