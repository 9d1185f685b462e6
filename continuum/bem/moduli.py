"""The moduli and the cap compliance of a BEM point (docs/bem.md, "Half-space", "Elastic caps").

The rule for [continuum] modulus, the FE's too (continuum/fe/model.substrate_modulus reads
it here, where it needs no dolfinx): 'composite' (default) puts both bodies' compliance into the
half-space, E* = E_eff with 1/E_eff = (1 - nu_b^2)/E_b + (1 - nu_s^2)/E_s, so the caps'
own modulus is E' = E_eff (1 - nu_b^2); 'substrate' keeps the material's E' = E under a
rigid slider, E* = E / (1 - nu^2).
"""
from __future__ import annotations

from dataclasses import replace

from dem_ref.contact import contact_constants
from dem_ref.hertz import modulus_from_plane_strain, plane_strain_modulus
from dem_ref.influence import cap_compliance as column_compliance


def moduli(scene):
    """(E* [Pa] of the half-space, E' [Pa] of the caps) under [continuum] modulus."""
    m = scene.material
    if scene.continuum.modulus == "substrate":
        return plane_strain_modulus(m.youngs_modulus, m.poisson_ratio), m.youngs_modulus
    c = contact_constants(scene.pattern, m, scene.slider, scene.coating)
    return c.e_eff, modulus_from_plane_strain(c.e_eff, m.poisson_ratio)


def cap_compliance(scene):
    """[bem] cap_compliance [m/N]; 'auto': the column h / (pi b^2 E'), b = p/2, of
    dem_ref.influence.cap_compliance with the caps' modulus E'."""
    value = scene.bem.cap_compliance
    if value != "auto":
        return float(value)
    return column_compliance(scene.pattern, replace(scene.material, youngs_modulus=moduli(scene)[1]))
