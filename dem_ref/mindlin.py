"""The modified Mindlin tangential contact with its displacement history (docs/model.md section 2).

F_t = -min(k_t a |xi|, mu f_N) t + F_damp,t,  k_t = 8 G_eff,
1/G_eff = (2 - nu1)/G1 + (2 - nu2)/G2; when the elastic force exceeds the Coulomb
limit, xi is rescaled so that k_t a |xi| equals it (LAMMPS' mindlin history rule).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .arrays import Floats


def shear_modulus(e: Floats, nu: Floats | float) -> Floats:
    """G [Pa] = E / (2 (1 + nu))."""
    return e / (2.0 * (1.0 + nu))


def effective_shear_modulus(e1: Floats, nu1: Floats | float, e2: Floats,
                            nu2: Floats | float) -> Floats:
    """G_eff [Pa]: 1/G_eff = (2 - nu1)/G1 + (2 - nu2)/G2."""
    return 1.0 / ((2.0 - nu1) / shear_modulus(e1, nu1) + (2.0 - nu2) / shear_modulus(e2, nu2))


def full_slip_distance(mu: Floats | float, f_n: Floats, a: Floats | float, g: Floats | float,
                       nu: Floats | float) -> Floats:
    """Cattaneo-Mindlin tangential displacement [m] at which a Hertz contact of radius a [m]
    under f_n [N] slides fully: 3 mu f_n (2 - nu) / (16 G a), G [Pa] the shear modulus of
    an elastic body on a rigid one (Johnson, Contact Mechanics, eq. 7.40 at Q = mu P)."""
    return 3.0 * mu * f_n * (2.0 - nu) / (16.0 * g * a)


def tangential_stiffness(g_eff: Floats | float, a: Floats) -> Floats:
    """k_t a [N/m] = 8 G_eff a, the Mindlin stiffness of a contact of radius a [m]."""
    return 8.0 * g_eff * a


@njit(cache=True)
def update_history(xi: np.ndarray, n: np.ndarray, v_t: np.ndarray, dt: float, kta: float, f_limit: float,
                   out: np.ndarray) -> None:
    """Advance the tangential displacement xi (3-vector, in place); elastic force into ``out``.

    xi is first rotated into the tangent plane of the current normal n (keeping its
    length), then incremented by the relative tangential velocity v_t times dt. If
    k_t a |xi| exceeds f_limit = mu f_N, xi is rescaled onto the limit. ``out``
    receives the elastic tangential force -k_t a xi [N] on the body whose relative
    velocity is v_t.
    """
    norm0 = math.sqrt(xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2])
    xn = xi[0] * n[0] + xi[1] * n[1] + xi[2] * n[2]
    for k in range(3):
        xi[k] -= xn * n[k]
    norm1 = math.sqrt(xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2])
    if norm1 > 0.0:
        for k in range(3):
            xi[k] *= norm0 / norm1
    for k in range(3):
        xi[k] += v_t[k] * dt
    mag = kta * math.sqrt(xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2])
    if mag > f_limit and mag > 0.0:
        scale = f_limit / mag
        for k in range(3):
            xi[k] *= scale
    for k in range(3):
        out[k] = -kta * xi[k]


tangential_stiffness_jit = njit(cache=True)(tangential_stiffness)
