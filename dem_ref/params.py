"""The model's parameters as frozen dataclasses, in SI units, defaulting to the paper's values.

Each field carries its unit and allowed range in ``metadata``; the scene reader
(continuum/scene/) validates a TOML file against exactly these fields, so the
schema lives here once. Defaults: docs/model.md section 1.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields


def param(default, unit=None, lo=None, hi=None, lo_open=True, hi_open=True,
          choices=None, kind=float, doc="", auto=False):
    """A dataclass field with its SI unit (None: dimensionless) and allowed range.

    ``auto``: the field also takes the string "auto", a value the solver derives from
    other fields (its doc says how).
    """
    meta = dict(unit=unit, lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open,
                choices=choices, kind=kind, doc=doc, auto=auto)
    return field(default=tuple(default) if isinstance(default, (list, tuple)) else default, metadata=meta)


@dataclass(frozen=True)
class Pattern:
    lattice: str = param("hex", choices=("hex", "flat"), kind=str,
                         doc="hexagonal lattice of bumps, or a flat surface")
    pitch: float = param(3e-6, "m", lo=0, doc="nearest-neighbour distance p")
    bump_radius: float = param(5e-6, "m", lo=0, doc="bump (particle) radius R")
    height_scatter: float = param(0.0, "m", lo=0, lo_open=False,
                                  doc="Dz: each bump shifted by uniform dz in [-Dz, Dz]")
    seed: int = param(0, lo=0, lo_open=False, kind=int, doc="seed of the height scatter")
    orientation: float = param(0.0, "rad", doc="angle of a lattice vector to the sliding direction x")


@dataclass(frozen=True)
class Material:
    youngs_modulus: float = param(100e9, "Pa", lo=0, doc="E of bumps / substrate")
    poisson_ratio: float = param(0.3, lo=-1, hi=0.5, doc="nu of bumps / substrate")
    density: float = param(2200.0, "kg/m^3", lo=0, doc="particle density")


@dataclass(frozen=True)
class Tethers:
    k_xy: float = param(1.27e4, "N/m", lo=0, doc="lateral tether stiffness K_x = K_y")
    k_z: float = param(1.1e5, "N/m", lo=0, doc="normal tether stiffness K_z")
    model: str = param("independent", choices=("independent", "halfspace"), kind=str,
                       doc="quasi-static reduction: bumps on independent tethers, or coupled "
                           "through the elastic half-space (dem_ref.halfspace; K_x, K_z unused)")
    body_compliance: float = param("auto", "m/N", lo=0, lo_open=False, auto=True,
                                   doc="halfspace: extra normal compliance of a bump's cap beyond "
                                       "the half-space Hertz contact; 'auto' = h / (pi b^2 E), "
                                       "b = p/2 (dem_ref.influence.cap_compliance)")


@dataclass(frozen=True)
class Slider:
    radius: float = param(5e-3, "m", lo=0, doc="slider radius R_s")
    youngs_modulus: float = param(100e9, "Pa", lo=0, doc="E_s")
    poisson_ratio: float = param(0.3, lo=-1, hi=0.5, doc="nu_s")
    mass: float = param(9.2e-14, "kg", lo=0, doc="slider mass (the paper's 9.2e-11 g)")


@dataclass(frozen=True)
class Coating:
    mu_low: float = param(0.01, lo=0, lo_open=False, doc="mu1, below P_crit")
    mu_high: float = param(0.5, lo=0, lo_open=False, doc="mu2, at or above P_crit")
    p_crit: float = param(2e9, "Pa", lo=0, doc="critical pressure of the coating")
    friction_rule: str = param("pointwise", choices=("pointwise", "per_bump"), kind=str,
                               doc="where the coating fails: 'pointwise', where the local pressure "
                                   "exceeds p_crit (a Hertz contact's load share "
                                   "1 - (p_crit/P_max)^3 slides at mu_high); 'per_bump', the whole "
                                   "microcontact once its P_max reaches p_crit (the paper's rule)")


@dataclass(frozen=True)
class Load:
    normal_load: tuple = param((1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3, 1.0), "N", lo=0,
                               doc="the load sweep F_N")


@dataclass(frozen=True)
class Dem:
    mode: str = param("quasistatic", choices=("quasistatic", "dynamic"), kind=str,
                      doc="fast equilibrium solver or the paper's time integration")
    timestep: float = param(1e-11, "s", lo=0, doc="dynamic time step (paper: 1e-5 us)")
    damping_time: float = param(1e-6, "s", lo=0, doc="tau of the global viscous damping")
    equilibration_time: float = param(20e-6, "s", lo=0, lo_open=False, doc="normal loading phase")
    sliding_time: float = param(100e-6, "s", lo=0, doc="sliding phase")
    sliding_velocity: float = param(1.0, "m/s", lo=0, doc="velocity of the pulled support")
    pulling_stiffness: float = param(1e6, "N/m", lo=0,
                                     doc="spring between support and slider (choice)")
    normal_damping: float = param(1e9, "1/(m*s)", lo=0, lo_open=False,
                                  doc="eta_n0 of the viscoelastic normal damping (1e-3 /(us um))")
    tangential_damping: float = param(1e8, "1/(m*s)", lo=0, lo_open=False,
                                      doc="eta_t0 of the tangential damping (1e-4 /(us um))")
    qs_positions: int = param(8, lo=1, lo_open=False, kind=int,
                              doc="quasi-static: slider positions per lattice period")
    start: str = param("contact", choices=("contact", "equilibrium"), kind=str,
                       doc="dynamic: start with the slider touching, or at the quasi-static state")
    sample_every: float = param(1e-8, "s", lo=0, doc="dynamic: sampling interval of contact statistics")
    timestep_rule: str = param("fixed", choices=("fixed", "stability"), kind=str,
                               doc="dynamic: 'fixed' uses timestep; 'stability' a fraction of 2/omega_max")
    stability_fraction: float = param(0.1, lo=0, hi=1, hi_open=False,
                                      doc="dynamic: dt = fraction * 2/omega_max with timestep_rule = 'stability'")
    integrate: str = param("near", choices=("near", "all"), kind=str,
                           doc="dynamic: integrate only particles near the slider, or all of them")


DEM_SECTIONS = {"pattern": Pattern, "material": Material, "tethers": Tethers,
                "slider": Slider, "coating": Coating, "load": Load, "dem": Dem}


def spec(cls, name):
    """The metadata (unit, range, ...) of field ``name`` of dataclass ``cls``."""
    for f in fields(cls):
        if f.name == name:
            return f.metadata
    raise KeyError(name)


def hex_period(pattern: Pattern) -> float:
    """Lattice period along x [m]: p when a lattice vector lies along x, sqrt(3) p at 30 deg."""
    ang = math.degrees(pattern.orientation) % 60.0
    if math.isclose(ang, 0.0, abs_tol=1e-9) or math.isclose(ang, 60.0, abs_tol=1e-9):
        return pattern.pitch
    if math.isclose(ang, 30.0, abs_tol=1e-9):
        return math.sqrt(3.0) * pattern.pitch
    return None
