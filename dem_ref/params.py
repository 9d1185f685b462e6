"""The model's parameters as frozen dataclasses, in SI units, defaulting to the paper's values.

Each field carries its unit and allowed range in ``metadata``; the scene reader
(continuum/scene/) validates a TOML file against exactly these fields, so the
schema lives here once. Defaults: docs/model.md section 1.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any, Protocol

from .grading import Grading
from .sites import SiteTable

MAX_BUMPS = 250_000       # [dem] max_bumps' default (dem_ref.sizing, docs/scenes.md)
MAX_STEPS = 20_000_000     # [dem] max_steps' default
MAX_DENSE = 4_000          # [dem] max_dense's default: a dense 4000^2 matrix is 128 MB


def param(default: Any, unit: str | None = None, lo: float | None = None, hi: float | None = None,
          lo_open: bool = True, hi_open: bool = True, choices: tuple | None = None, kind: type = float,
          doc: str = "", auto: bool = False, aliases: dict[str, str] | None = None, budget: bool = False,
          parts: dict[str, dict[str, Any]] | None = None) -> Any:
    """A dataclass field with its SI unit (None: dimensionless) and allowed range (typed
    Any, as dataclasses.field is: it stands for the field's default in the class body).

    ``auto``: the field also takes the string "auto", a value the solver derives from
    other fields (its doc says how). ``aliases``: {old name: choice} of a choice field,
    accepted and replaced by the choice when a scene is read. ``budget``: a size limit
    (bumps, cells, nodes) rather than physics; property tests draw it up to its default.
    ``parts``: a table's keys (a Grading's ``to`` and ``over``), each with its own unit and
    range (_part).
    """
    meta = dict(unit=unit, lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open,
                choices=choices, kind=kind, doc=doc, auto=auto, aliases=aliases or {}, budget=budget,
                parts=parts or {})
    return field(default=tuple(default) if isinstance(default, (list, tuple)) else default, metadata=meta)


def closed(lo: float, hi: float) -> dict[str, Any]:
    """The range keywords of param() for lo <= value <= hi."""
    return dict(lo=lo, hi=hi, lo_open=False, hi_open=False)


def _part(unit: str, lo: float, hi: float) -> dict[str, Any]:
    """The metadata of one key of a table-valued field (param's ``parts``): its unit and its
    closed range lo <= value <= hi."""
    return dict(unit=unit, choices=None, kind=float, doc="", auto=False, aliases={}, budget=False, parts={},
                **closed(lo, hi))


# The ranges below are where the models' physics holds and their arithmetic stays finite
# (docs/scenes.md, "Ranges"): lengths from 10 nm (continuum elasticity) to 1 cm, moduli from
# 1 MPa to 10 TPa, loads from 1 pN to 1 MN; a value beyond one is refused by the scene reader.
@dataclass(frozen=True)
class Pattern:
    lattice: str = param("hex", choices=("hex", "square", "sites", "flat"), kind=str,
                         doc="hexagonal (triangular) or square lattice of bumps at nearest-neighbour "
                             "distance p, bumps listed one by one ('sites': [pattern] sites), or a flat "
                             "surface")
    pitch: float = param(3e-6, "m", **closed(1e-8, 1e-2), doc="nearest-neighbour distance p")
    areal_density: float | None = param(
        None, "1/m^2", **closed(1e4, 1e16),
        doc="hex or square lattice, instead of pitch: bumps per unit area n_A; the pitch is then the "
            "lattice's at that density, p = 1 / sqrt(a2y n_A) (a [sweep] of lattice compares hex and "
            "square at equal density); docs/model.md section 1")
    bump_radius: float = param(5e-6, "m", **closed(1e-8, 1e-2), doc="bump (particle) radius R")
    height_scatter: float = param(0.0, "m", **closed(0.0, 1e-2),
                                  doc="Dz: each bump shifted by uniform dz in [-Dz, Dz]")
    seed: int = param(0, **closed(0, 2 ** 63 - 1), kind=int, doc="seed of the height scatter")
    orientation: float = param(0.0, "rad", **closed(-2 * math.pi, 2 * math.pi),
                               doc="angle of a lattice vector to the sliding direction x")
    sites: SiteTable | None = param(None, kind=SiteTable,
                                    doc="lattice = 'sites': a CSV file of the bumps, relative to the scene "
                                        "file, one a line under a header with units, e.g. 'x [um], y [um], "
                                        "radius [um], dz [nm]' (radius and dz optional; sites at least "
                                        "pitch apart); docs/model.md section 1")
    radius_grading: Grading | None = param(
        None, "m", kind=Grading, parts=dict(to=_part("m", 1e-8, 1e-2), over=_part("m", 1e-8, 1e-2)),
        doc="hex or square lattice: a table {to = R_o, over = L}: each bump's radius from bump_radius at the "
            "slider's axis linearly to R_o (>= p/2) at distance L, R_o beyond; docs/model.md section 1")
    height_grading: Grading | None = param(
        None, "m", kind=Grading, parts=dict(to=_part("m", -1e-2, 1e-2), over=_part("m", 1e-8, 1e-2)),
        doc="hex or square lattice: a table {to = dz_o, over = L}: each bump's apex offset from 0 at the "
            "slider's axis linearly to dz_o at distance L, dz_o beyond (added to the height scatter)")


@dataclass(frozen=True)
class Material:
    youngs_modulus: float = param(100e9, "Pa", **closed(1e6, 1e13), doc="E of bumps / substrate")
    poisson_ratio: float = param(0.3, lo=-1, hi=0.5, doc="nu of bumps / substrate")
    density: float = param(2200.0, "kg/m^3", **closed(1.0, 1e5), doc="particle density")


@dataclass(frozen=True)
class Tethers:
    k_xy: float = param(1.27e4, "N/m", **closed(1e-2, 1e12), doc="lateral tether stiffness K_x = K_y")
    k_z: float = param(1.1e5, "N/m", **closed(1e-2, 1e12), doc="normal tether stiffness K_z")
    model: str = param("tethered", choices=("tethered", "halfspace"), kind=str,
                       aliases={"independent": "tethered"},
                       doc="quasi-static reduction: bumps on independent tethers, or coupled "
                           "through the elastic half-space (dem_ref.halfspace; K_x, K_z unused)")
    body_compliance: float | str = param("auto", "m/N", **closed(0.0, 1e3), auto=True,
                                   doc="halfspace: extra normal compliance of a bump's cap beyond "
                                       "the half-space Hertz contact; 'auto' = h / (pi b^2 E), "
                                       "b = p/2 (dem_ref.influence.cap_compliance)")


@dataclass(frozen=True)
class Slider:
    radius: float = param(5e-3, "m", **closed(1e-7, 10.0), doc="slider radius R_s")
    youngs_modulus: float = param(100e9, "Pa", **closed(1e6, 1e13), doc="E_s")
    poisson_ratio: float = param(0.3, lo=-1, hi=0.5, doc="nu_s")
    mass: float = param(9.2e-14, "kg", **closed(1e-20, 1e3), doc="slider mass (the paper's 9.2e-11 g)")


@dataclass(frozen=True)
class Coating:
    mu_low: float = param(0.01, **closed(0.0, 10.0), doc="mu1, below P_crit")
    mu_high: float = param(0.5, **closed(0.0, 10.0), doc="mu2, at or above P_crit")
    p_crit: float = param(2e9, "Pa", **closed(1e6, 1e12), doc="critical pressure of the coating")
    friction_rule: str = param("pointwise", choices=("pointwise", "per_bump"), kind=str,
                               doc="where the coating fails: 'pointwise', where the local pressure "
                                   "exceeds p_crit (a Hertz contact's load share "
                                   "1 - (p_crit/P_max)^3 slides at mu_high); 'per_bump', the whole "
                                   "microcontact once its P_max reaches p_crit (the paper's rule)")


@dataclass(frozen=True)
class Load:
    normal_load: tuple = param((1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3, 1.0), "N", **closed(1e-12, 1e6),
                               doc="the load sweep F_N")


@dataclass(frozen=True)
class Dem:
    mode: str = param("quasistatic", choices=("quasistatic", "dynamic"), kind=str,
                      doc="fast equilibrium solver or the paper's time integration")
    timestep: float = param(1e-11, "s", **closed(1e-18, 1e-3), doc="dynamic time step (paper: 1e-5 us)")
    damping_time: float = param(1e-6, "s", **closed(1e-15, 1e3), doc="tau of the global viscous damping")
    equilibration_time: float = param(20e-6, "s", **closed(0.0, 1.0), doc="normal loading phase")
    sliding_time: float = param(100e-6, "s", lo=0, hi=1.0, hi_open=False, doc="sliding phase")
    sliding_velocity: float = param(1.0, "m/s", **closed(1e-9, 1e3), doc="velocity of the pulled support")
    pulling_stiffness: float = param(1e6, "N/m", **closed(1e-3, 1e12),
                                     doc="spring between support and slider (choice)")
    normal_damping: float = param(1e9, "1/(m*s)", **closed(0.0, 1e18),
                                  doc="eta_n0 of the viscoelastic normal damping (1e-3 /(us um))")
    tangential_damping: float = param(1e8, "1/(m*s)", **closed(0.0, 1e18),
                                      doc="eta_t0 of the tangential damping (1e-4 /(us um))")
    qs_positions: int = param(8, **closed(1, 64), kind=int,
                              doc="quasi-static: slider positions per lattice period")
    start: str = param("contact", choices=("contact", "equilibrium"), kind=str,
                       doc="dynamic: start with the slider touching, or at the quasi-static state")
    sample_every: float = param(1e-8, "s", **closed(1e-18, 1.0),
                                doc="dynamic: sampling interval of contact statistics")
    timestep_rule: str = param("fixed", choices=("fixed", "stability"), kind=str,
                               doc="dynamic: 'fixed' uses timestep; 'stability' a fraction of 2/omega_max")
    stability_fraction: float = param(0.1, lo=0, hi=1, hi_open=False,
                                      doc="dynamic: dt = fraction * 2/omega_max with timestep_rule = 'stability'")
    integrate: str = param("near", choices=("near", "all"), kind=str,
                           doc="dynamic: integrate only particles near the slider, or all of them")
    max_bumps: int = param(MAX_BUMPS, **closed(1, 10 ** 9), kind=int, budget=True,
                           doc="budget: refuse a load point whose candidate bumps (the bumps one "
                               "slider position solves for; dynamic: the particles) are estimated "
                               "above this many (dem_ref.sizing)")
    max_steps: int = param(MAX_STEPS, **closed(1, 10 ** 12), kind=int, budget=True,
                           doc="budget: refuse a dynamic run of more time steps than this "
                               "(dem_ref.sizing)")
    max_dense: int = param(MAX_DENSE, **closed(1, 10 ** 6), kind=int, budget=True,
                           doc="budget: lattice = 'sites' off any lattice, the half-space reduction's "
                               "dense coupling: refuse more candidate bumps than this (8 n^2 bytes "
                               "per matrix; dem_ref.influence.DenseInfluence)")


DEM_SECTIONS = {"pattern": Pattern, "material": Material, "tethers": Tethers,
                "slider": Slider, "coating": Coating, "load": Load, "dem": Dem}


class DemScene(Protocol):
    """The sections of a scene that dem_ref reads, each by its section name (DEM_SECTIONS):
    continuum.scene.Scene provides them; so does any object with these attributes."""

    @property
    def pattern(self) -> Pattern: ...
    @property
    def material(self) -> Material: ...
    @property
    def tethers(self) -> Tethers: ...
    @property
    def slider(self) -> Slider: ...
    @property
    def coating(self) -> Coating: ...
    @property
    def load(self) -> Load: ...
    @property
    def dem(self) -> Dem: ...


def spec(cls: type, name: str) -> Any:
    """The metadata (unit, range, ...) of field ``name`` of dataclass ``cls``."""
    for f in fields(cls):
        if f.name == name:
            return f.metadata
    raise KeyError(name)


def choice_names(cls: type, name: str) -> dict:
    """{every name a scene may give the choice field ``name`` of ``cls``: the choice it stands
    for}: each choice by itself, each old name (``aliases``) by its new one."""
    meta = spec(cls, name)
    return {**{c: c for c in meta["choices"]}, **meta["aliases"]}
