"""Physical tags of every mesh this package writes (the contract with continuum/).

Coordinates [m]: the block fills z in [-depth, 0] under the flat top face z = 0; caps
protrude above it, bump k's apex at z = h + dz_k over its lattice site. The slider's
axis starts at (x_s, 0), x_s = [continuum] slider_x (0: over the lattice site (i, j) =
(0, 0) at the origin). A quarter model keeps x >= x_s, y >= 0; a half model keeps y >= 0.

Facet tags (dimension 2):
    BOTTOM     the bottom face z = -depth (clamped by the FE model)
    SYM_X      the symmetry plane x = x_s (normal x; u_x = 0)
    SYM_Y      the symmetry plane y = 0 (normal y; u_y = 0)
    SIDES      the lateral far faces
    TOP_FLAT   the flat part of the top surface (z = 0, outside every cap)
    BUMP0 + k  the cap surface of the bump with DEM particle id k (dem_ref.lattice.site_ids)
Cell tag (dimension 3): VOLUME.
"""
from __future__ import annotations

from collections.abc import Iterable

BOTTOM = 1
SYM_X = 2
SYM_Y = 3
SIDES = 4
TOP_FLAT = 10
BUMP0 = 1000
VOLUME = 1

NAMES = {BOTTOM: "bottom", SYM_X: "symmetry_x", SYM_Y: "symmetry_y", SIDES: "sides",
         TOP_FLAT: "top_flat"}


def bump_tag(bump_id: int) -> int:
    """Facet tag of the cap surface of the bump with DEM id ``bump_id``."""
    return BUMP0 + int(bump_id)


def bump_id(tag: int) -> int | None:
    """Inverse of bump_tag: the DEM id of a cap facet tag, None for other tags."""
    return int(tag) - BUMP0 if tag >= BUMP0 else None


def contact_tags(tags: Iterable[int]) -> list[int]:
    """The facet tags that can touch the slider: the flat top and every cap."""
    return [t for t in tags if t == TOP_FLAT or t >= BUMP0]
