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
from dem_ref.influence import dundurs_beta, dundurs_beta_rigid

BETA_ZERO = 1e-9      # |beta| below this: the bodies do not couple (identical E and nu)
BETA_MATCH = 0.01     # |beta_scene - beta_FE| below this: the FE's rigid slider is the scene's
                      # (the pointwise COF moves ~0.6 % per 0.01 of beta on the pattern at 1 mN;
                      # a slider 100 x the block's modulus, the scene's largest ratio, is 0.0057 off)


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


def scene_beta(scene):
    """Dundurs' beta [-] of the scene's two bodies (substrate [material], [slider]):
    dem_ref.influence.dundurs_beta; 0 for the paper's identical bodies."""
    m, s = scene.material, scene.slider
    return dundurs_beta(m.youngs_modulus, m.poisson_ratio, s.youngs_modulus, s.poisson_ratio)


def fe_beta(scene):
    """The beta [-] the FE's sliding solves: a rigid slider on the block of Poisson's ratio
    nu (dem_ref.influence.dundurs_beta_rigid; 0.29 at nu = 0.3), whichever [continuum] modulus."""
    return dundurs_beta_rigid(scene.material.poisson_ratio)


def normal_field_coupling(scene):
    """(COF from a frictionless field is the scene's, what was solved): True with beta = 0,
    where full sliding keeps the frictionless pressure (continuum/bem/friction.py)."""
    beta = scene_beta(scene)
    if abs(beta) < BETA_ZERO:
        return True, "beta = 0 (identical bodies): full sliding keeps the frictionless pressure"
    return False, (f"frictionless normal field only: the scene's beta = {beta:.3g} couples the traction "
                   "into the pressure (cof_field is exact at beta = 0 only)")


def fe_slides(scene):
    """Whether the FE slides the scene ([continuum] sliding): 'yes', 'no', or 'auto' = where
    its sliding solves the scene's coupling, |beta_scene - beta_FE| < BETA_MATCH (a slider far
    stiffer than the block); elsewhere the COF comes from the normal field (beta = 0)."""
    c = scene.continuum.sliding
    return c == "yes" or (c == "auto" and abs(scene_beta(scene) - fe_beta(scene)) < BETA_MATCH)


def fe_coupling(scene, slid):
    """(beta solved [-], what was solved, whether that is the scene's coupling) of an FE point."""
    beta, solved = scene_beta(scene), fe_beta(scene)
    if slid:
        match = abs(beta - solved) < BETA_MATCH
        return solved, (f"FE sliding: a rigid slider on the block (beta = {solved:.3g})"
                        + ("" if match else f"; the scene's bodies have beta = {beta:.3g}")), match
    exact, text = normal_field_coupling(scene)
    return 0.0, text, exact

