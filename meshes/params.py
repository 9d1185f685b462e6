"""The ``[mesh]`` scene section: what the mesher resolves and how finely (docs/meshes.md).

Every rule of "model only what the scene needs" has its number here, so a scene
states it and the JSON summary of each mesh reports it.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

from dem_ref.params import DemScene, closed, param


@dataclass(frozen=True)
class Mesh:
    refinement: int = param(0, lo=0, lo_open=False, hi=6, hi_open=False, kind=int,
                            doc="level L: every element size is halved per level")
    contact_refinement: int = param(0, lo=0, lo_open=False, hi=4, hi_open=False, kind=int,
                                    doc="levels c added where the contact is: the element size is "
                                        "halved c more times within 2 microcontact radii of the apex "
                                        "of each cap in predicted contact, graded into level L's "
                                        "sizes beyond")
    safety_factor: float = param(1.5, **closed(1.0, 100.0),
                                 doc="bumps are meshed within this factor times the predicted "
                                     "macroscopic contact radius (plus the sliding distance)")
    symmetry: str = param("auto", choices=("auto", "none"), kind=str,
                          doc="'auto': a quarter model for normal loading, a half for sliding "
                              "along x, where the pattern allows; 'none': the full block")
    cap_base_radius: float = param(0.0, "m", **closed(0.0, 1e-2),
                                   doc="base radius b of a cap with dz = 0; 0: the largest that "
                                       "keeps every meshed cap inside p/2 (p/2 without scatter)")
    block_width: float = param(300.0, lo=0, hi=1e5, hi_open=False, doc="block half-width over the contact radius "
                                                 "(far-field force error ~ +0.2 %, docs/meshes.md)")
    block_depth: float = param(300.0, lo=0, hi=1e5, hi_open=False, doc="block depth over the contact radius")
    apex_size: float = param(0.5, lo=0, hi=100.0, hi_open=False, doc="element size at an apex over that bump's "
                                            "predicted microcontact radius, at level 0 (the "
                                            "validation's: per-bump forces within 0.7 % of "
                                            "level 1, docs/validation.md)")
    flat_size: float = param(0.1, lo=0, hi=100.0, hi_open=False, doc="flat block: element size at the centre over "
                                            "the Hertz contact radius, at level 0")
    growth: float = param(0.5, lo=0, hi=2, doc="size growth per unit distance away from "
                                               "the finest sizes (P2 grades well at 0.5)")
    far_size: float = param(0.1, lo=0, hi=1, hi_open=False,
                            doc="largest element size over the block depth, at level 0")
    max_nodes: int = param(50_000, lo=0, hi=10 ** 10, hi_open=False, kind=int, budget=True,
                           doc="budget: refuse a mesh estimated above this many nodes (the FE at P2 needs "
                               "~0.12 MB per node: 5e4 nodes ~ 6 GB)")


class MeshScene(DemScene, Protocol):
    """A scene as the mesher reads it: dem_ref's sections, [mesh], its name and its resolved
    dict (continuum.scene.Scene; its [continuum] section, where it has one, is read with
    getattr: slide_distance, slider_x)."""

    @property
    def name(self) -> str: ...
    @property
    def mesh(self) -> Mesh: ...
    def to_dict(self) -> dict[str, Any]: ...
