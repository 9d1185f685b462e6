"""Friction laws of the continuum model (docs/model.md section 4), as UFL expressions.

- mu(p), pointwise rule: a smoothed step from mu_low to mu_high centred on p_crit,
      mu(p) = mu_low + (mu_high - mu_low) (1 + tanh((p - p_crit) / w)) / 2,
  w = smoothing * p_crit. The step is odd about p_crit, so the friction integral of a
  Hertz contact differs from the sharp step's only at O(w^2). Its numpy twin (the
  driver's lagged field, the BEM's sliding) is dem_ref.coating.mu_pointwise_values.
  The pressure it switches on ([continuum] mu_pressure): "projected" (default), the
  L2 projection of kappa <g>_+ onto the P1 trace of the contact surface, lagged (set
  between Newton solves by a fixed point per increment, model.py); "quadrature", the
  penalty pressure kappa <g>_+ at the quadrature points, which oscillates from facet to
  facet and over-states the load carried above p_crit (docs/continuum.md, Friction).
- mu per bump (the DEM's rule, dem_ref.coating.friction_coefficient on the bump's peak
  pressure) enters as a piecewise-constant Function set by the driver.
- Regularised Coulomb traction on the substrate, s the slip relative to the slider
  projected on the tangent plane:
      t_T = -mu(p) p s / sqrt(|s|^2 + eps^2)   [Pa],
  so |t_T| -> mu p for |s| >> eps and a tangential stiffness mu p / eps while |s| << eps.
"""
import ufl


def mu_pointwise(p, mu_low, mu_high, p_crit, smoothing):
    """Smoothed mu(p) (dimensionless) of the local pressure p [Pa]; smoothing 0: sharp step."""
    if smoothing <= 0.0:
        return ufl.conditional(ufl.lt(p, p_crit), mu_low, mu_high)
    w = smoothing * p_crit
    return mu_low + (mu_high - mu_low) * 0.5 * (1.0 + ufl.tanh((p - p_crit) / w))


def tangential_slip(s, n):
    """The part of the relative displacement s [m] in the plane normal to n."""
    return s - ufl.dot(s, n) * n


def coulomb_traction(mu, p, s_t, eps):
    """Regularised Coulomb traction [Pa] on the substrate for tangential slip s_t [m]."""
    return -mu * p * s_t / ufl.sqrt(ufl.dot(s_t, s_t) + eps * eps)
