"""Hertz normal contact between two spheres (docs/model.md section 2), SI units.

Every function works on floats and on numpy arrays, and compiles under numba
(the dynamic and quasi-static kernels call the jitted twins at the bottom; the
half-space solver's loops call the ``register_jitable`` ones directly, hs_loops.py).
"""
from __future__ import annotations

import math
from typing import overload

import numpy as np
from numba import njit
from numba.extending import register_jitable
from numpy.typing import ArrayLike

from .arrays import Floats


def plane_strain_modulus(e: Floats, nu: Floats | float) -> Floats:
    """E* [Pa] = E / (1 - nu^2) of an elastic half-space (a rigid body pressed on it sees E*)."""
    return e / (1.0 - nu * nu)


def modulus_from_plane_strain(e_star: Floats, nu: Floats | float) -> Floats:
    """E [Pa] = E* (1 - nu^2): the Young's modulus whose half-space has E* (inverse of
    plane_strain_modulus)."""
    return e_star * (1.0 - nu * nu)


def effective_modulus(e1: Floats, nu1: Floats | float, e2: Floats | float, nu2: Floats | float) -> Floats:
    """E_eff [Pa]: 1/E_eff = (1 - nu1^2)/E1 + (1 - nu2^2)/E2."""
    return 1.0 / ((1.0 - nu1 * nu1) / e1 + (1.0 - nu2 * nu2) / e2)


def effective_radius(r1: Floats, r2: Floats | float) -> Floats:
    """R_eff [m] = R1 R2 / (R1 + R2)."""
    return r1 * r2 / (r1 + r2)


@register_jitable
def contact_radius(delta: Floats, r_eff: Floats | float) -> Floats:
    """a [m] = sqrt(R_eff delta) for overlap delta [m] (0 without overlap)."""
    return np.sqrt(r_eff * np.maximum(delta, 0.0))


def hertz_constant(e_eff: float, r_eff: float) -> float:
    """k_H [N/m^1.5] = (4/3) E_eff sqrt(R_eff), so that f_N = k_H delta^1.5."""
    return 4.0 / 3.0 * e_eff * math.sqrt(r_eff)


@register_jitable
def normal_force(delta: Floats, e_eff: Floats | float, r_eff: Floats | float) -> Floats:
    """f_N [N] = (4/3) E_eff sqrt(R_eff) delta^(3/2)."""
    d = np.maximum(delta, 0.0)
    return 4.0 / 3.0 * e_eff * np.sqrt(r_eff) * d * np.sqrt(d)


@register_jitable
def normal_stiffness(delta: Floats, e_eff: Floats | float, r_eff: Floats | float) -> Floats:
    """d f_N / d delta [N/m] = 2 E_eff a."""
    return 2.0 * e_eff * contact_radius(delta, r_eff)


def overlap(force: Floats, e_eff: Floats | float, r_eff: Floats | float) -> Floats:
    """delta [m] at which the Hertz force equals ``force`` [N] (inverse of normal_force)."""
    return (3.0 * np.maximum(force, 0.0) / (4.0 * e_eff * np.sqrt(r_eff))) ** (2.0 / 3.0)


def radius_at_force(force: Floats, e_eff: Floats | float, r_eff: Floats | float) -> Floats:
    """a [m] = (3 f R_eff / (4 E_eff))^(1/3): the Hertz contact radius under force f [N]."""
    return (3.0 * np.maximum(force, 0.0) * r_eff / (4.0 * e_eff)) ** (1.0 / 3.0)


def profile_peak(force: Floats, radius: Floats | float) -> Floats:
    """p0 [Pa] = 3 f / (2 pi a^2): the peak of the Hertz profile p0 sqrt(1 - r^2/a^2) that
    carries force f [N] over the disc of radius a [m] (peak_pressure with a the Hertz radius)."""
    return 3.0 * force / (2.0 * math.pi * radius * radius)


@register_jitable
def peak_pressure(force: Floats, e_eff: Floats | float, r_eff: Floats | float) -> Floats:
    """P_max [Pa] = 3 f/(2 pi a^2) = (6 f E_eff^2 / (pi^3 R_eff^2))^(1/3)."""
    return (6.0 * np.maximum(force, 0.0) * e_eff * e_eff / (math.pi ** 3 * r_eff * r_eff)) ** (1.0 / 3.0)


@register_jitable
def curved_force_factor(kappa: Floats, r_eff: Floats | float) -> Floats:
    """(P_max' / P_max)^3 [-] of a Hertz contact whose gap carries an extra isotropic curvature
    kappa [1/m] (the substrate's under a microcontact, from its neighbours' loads:
    influence.curvature_kernel): the effective radius 1/R' = 1/R_eff + kappa, and at a given
    force P_max^3 ~ f / R^2, so the factor is (1 + kappa R_eff)^2: the contact peaks like a
    Hertz contact of radius R_eff under that factor times its force (no fractional power:
    the half-space solver's per-iteration form, hs_loops.update_shares)."""
    x = 1.0 + kappa * r_eff
    return x * x


def reference(force: float, e_star: float, radius: float) -> dict[str, float]:
    """Hertz of a sphere of ``radius`` [m] on a flat of E* [Pa] under ``force`` [N]: contact
    radius [m], peak pressure [Pa], approach [m] (the continuum records' hertz_reference)."""
    return dict(contact_radius=float(radius_at_force(force, e_star, radius)),
                peak_pressure=float(peak_pressure(force, e_star, radius)),
                approach=float(overlap(force, e_star, radius)))


@overload
def peak_pressure_from_moments(force: float, sxx: float, syy: float, sxy: float) -> float: ...
@overload
def peak_pressure_from_moments(force: np.ndarray, sxx: ArrayLike, syy: ArrayLike, sxy: ArrayLike) -> np.ndarray: ...
@overload
def peak_pressure_from_moments(force: ArrayLike, sxx: ArrayLike, syy: ArrayLike,
                               sxy: ArrayLike) -> float | np.ndarray: ...
def peak_pressure_from_moments(force: ArrayLike, sxx: ArrayLike, syy: ArrayLike,
                               sxy: ArrayLike) -> float | np.ndarray:
    """P_max [Pa] of a Hertz (elliptical) pressure distribution from its moments.

    force = int p dA [N]; sxx, syy, sxy = int p (x - x_c)^2 dA, int p (y - y_c)^2 dA,
    int p (x - x_c)(y - y_c) dA [N m^2], about the centroid x_c = int p x dA / force.
    For p = p0 sqrt(1 - x^2/a^2 - y^2/b^2): sxx = force a^2 / 5, syy = force b^2 / 5 on the
    principal axes, so a b = 5 sqrt(sxx syy - sxy^2) / force and
        p0 = 3 force / (2 pi a b) = 3 force^2 / (10 pi sqrt(sxx syy - sxy^2)).
    Only the shape is assumed, not the Hertz force-radius law: a field's integrals give its
    peak pressure (docs/continuum.md, "Peak pressure estimator"). 0 where force <= 0.
    Takes anything numpy reads as floats (numbers, arrays, lists); a float from scalars.
    """
    f = np.asarray(force, dtype=float)
    det = np.asarray(sxx, dtype=float) * np.asarray(syy, dtype=float) - np.asarray(sxy, dtype=float) ** 2
    ok = (f > 0) & (det > 0)
    out = np.where(ok, 3.0 * f * f / (10.0 * math.pi * np.sqrt(np.where(ok, det, 1.0))), 0.0)
    return out if out.ndim else float(out)


def critical_force(p_crit: Floats, e_eff: Floats | float, r_eff: Floats | float) -> Floats:
    """f_crit [N] = pi^3 R_eff^2 P_crit^3 / (6 E_eff^2): the force at which P_max = P_crit."""
    return math.pi ** 3 * r_eff * r_eff * p_crit ** 3 / (6.0 * e_eff * e_eff)


def damping_coefficient(eta0: Floats | float, a: Floats, m_eff: Floats | float) -> Floats:
    """Viscoelastic damping coefficient [kg/s] = eta0 a m_eff (LAMMPS granular form)."""
    return eta0 * a * m_eff


def reduced_mass(m1: Floats, m2: Floats | float) -> Floats:
    """m_eff [kg] = m1 m2 / (m1 + m2)."""
    return m1 * m2 / (m1 + m2)


normal_force_jit = njit(cache=True)(normal_force)
peak_pressure_jit = njit(cache=True)(peak_pressure)
contact_radius_jit = njit(cache=True)(contact_radius)
damping_coefficient_jit = njit(cache=True)(damping_coefficient)
