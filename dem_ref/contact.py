"""The contact constants of a scene: E_eff, R_eff, k_H, G_eff, f_crit, masses (docs/model.md section 2).

One place that turns the scene's sections into the numbers every solver uses; BumpConstants
the radius-dependent ones per bump (bumps of their own radius, docs/model.md section 1).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from . import hertz, mindlin

if TYPE_CHECKING:
    from .params import Coating, Material, Pattern, Slider


@dataclass(frozen=True)
class ContactConstants:
    e_eff: float      # Pa
    r_eff: float      # m
    k_h: float        # N/m^1.5, f = k_H delta^1.5
    g_eff: float      # Pa
    r_sum: float      # m, R + R_s
    f_crit: float     # N, Hertz force at P_crit
    m_particle: float  # kg
    m_eff: float      # kg, reduced mass particle-slider


@dataclass(frozen=True)
class BumpConstants:
    """The radius-dependent constants of ContactConstants, one per bump (n,): R_eff [m],
    k_H [N/m^1.5], R + R_s [m], f_crit [N] of each bump's own apex radius R_k."""
    r_eff: np.ndarray
    k_h: np.ndarray
    r_sum: np.ndarray
    f_crit: np.ndarray

    def take(self, idx: np.ndarray) -> BumpConstants:
        """The constants of the bumps ``idx``."""
        return BumpConstants(self.r_eff[idx], self.k_h[idx], self.r_sum[idx], self.f_crit[idx])


def _radius_constants(radius: float, slider: Slider, e_eff: float, p_crit: float) -> tuple[float, float, float, float]:
    """(R_eff, k_H, R + R_s, f_crit) of a bump of apex radius ``radius`` [m] (docs/model.md section 2)."""
    r_eff = hertz.effective_radius(radius, slider.radius)
    return r_eff, hertz.hertz_constant(e_eff, r_eff), radius + slider.radius, hertz.critical_force(p_crit, e_eff, r_eff)


def contact_constants(pattern: Pattern, material: Material, slider: Slider, coating: Coating) -> ContactConstants:
    """Combine bump and slider properties into the constants of one microcontact (of [pattern] bump_radius)."""
    e_eff = hertz.effective_modulus(material.youngs_modulus, material.poisson_ratio,
                                    slider.youngs_modulus, slider.poisson_ratio)
    r_eff, k_h, r_sum, f_crit = _radius_constants(pattern.bump_radius, slider, e_eff, coating.p_crit)
    m_p = material.density * 4.0 / 3.0 * math.pi * pattern.bump_radius ** 3
    return ContactConstants(
        e_eff=e_eff, r_eff=r_eff, k_h=k_h,
        g_eff=mindlin.effective_shear_modulus(material.youngs_modulus, material.poisson_ratio,
                                              slider.youngs_modulus, slider.poisson_ratio),
        r_sum=r_sum, f_crit=f_crit, m_particle=m_p, m_eff=hertz.reduced_mass(m_p, slider.mass))


def bump_constants(radius: np.ndarray, slider: Slider, c: ContactConstants, coating: Coating) -> BumpConstants:
    """BumpConstants of bumps of apex radii ``radius`` (n,) [m]: each distinct radius through
    the same laws as contact_constants, so a bump of [pattern] bump_radius gets c's numbers bit
    for bit (``c``: the scene's ContactConstants, for E_eff)."""
    values, inverse = np.unique(np.asarray(radius, float), return_inverse=True)
    table = np.array([_radius_constants(float(r), slider, c.e_eff, coating.p_crit) for r in values]).reshape(-1, 4)
    cols = table[inverse.reshape(-1)].T
    return BumpConstants(*(np.ascontiguousarray(col) for col in cols))
