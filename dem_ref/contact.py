"""The contact constants of a scene: E_eff, R_eff, k_H, G_eff, f_crit, masses (docs/model.md section 2).

One place that turns the scene's sections into the numbers every solver uses.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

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


def contact_constants(pattern: Pattern, material: Material, slider: Slider, coating: Coating) -> ContactConstants:
    """Combine bump and slider properties into the constants of one microcontact."""
    e_eff = hertz.effective_modulus(material.youngs_modulus, material.poisson_ratio,
                                    slider.youngs_modulus, slider.poisson_ratio)
    r_eff = hertz.effective_radius(pattern.bump_radius, slider.radius)
    m_p = material.density * 4.0 / 3.0 * math.pi * pattern.bump_radius ** 3
    return ContactConstants(
        e_eff=e_eff, r_eff=r_eff, k_h=hertz.hertz_constant(e_eff, r_eff),
        g_eff=mindlin.effective_shear_modulus(material.youngs_modulus, material.poisson_ratio,
                                              slider.youngs_modulus, slider.poisson_ratio),
        r_sum=pattern.bump_radius + slider.radius,
        f_crit=hertz.critical_force(coating.p_crit, e_eff, r_eff),
        m_particle=m_p, m_eff=hertz.reduced_mass(m_p, slider.mass))
