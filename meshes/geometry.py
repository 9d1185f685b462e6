"""The block and its caps in Gmsh's OpenCASCADE kernel, with the physical tags of meshes.tags.

A cap is the part above its base plane z = base_z of the sphere of radius R centred at
(x_k, y_k, h_k - R), h_k = h0 + dz_k its apex height (docs/model.md section 4; meshes.plan
decides base_z: 0, or dz_k on a pedestal / in a well). Wells are cut from the block,
caps and pedestals fused with it, the result intersected with the model's box (the
symmetry cut); every surface is then classified from its bounding box and type:
bottom, symmetry planes, sides, a sphere (the cap of the nearest site), or the top.

Gmsh works in micrometres (UNIT): OpenCASCADE's absolute tolerance (1e-7 model units)
would swallow sub-micrometre caps in metres. Sizes and coordinates cross this module's
boundary in SI; the written .msh is scaled back to metres (Mesh.ScalingFactor).
"""
from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
from scipy.spatial import cKDTree

import gmsh

from . import tags

if TYPE_CHECKING:
    from .plan import Plan
    from .sizes import SizeField

UNIT = 1e-6      # m per Gmsh model unit


def build(plan: Plan) -> None:
    """Create the OCC geometry of ``plan`` in the current Gmsh model and tag it."""
    occ = gmsh.model.occ
    lo, hi = np.array(plan.box_lo) / UNIT, np.array(plan.box_hi) / UNIT
    caps = plan.caps
    top = float(caps.height.max()) / UNIT if caps is not None and len(caps) else 0.0
    block = [(3, occ.addBox(*lo, *(hi - lo)))]
    if caps is not None and len(caps):
        h0 = caps.nominal_height / UNIT
        parts, wells = [], []
        for (x, y), h, z0, b, r in zip(caps.xy / UNIT, caps.height / UNIT, caps.base_z / UNIT,
                                       caps.base / UNIT, caps.apex_radius / UNIT):
            zc = h - r
            lat0 = math.asin(max(-1.0, min(1.0, (z0 - zc) / r)))
            parts.append((3, occ.addSphere(x, y, zc, r, -1, lat0, math.pi / 2)))
            if z0 > 0.0:
                parts.append((3, occ.addCylinder(x, y, 0.0, 0.0, 0.0, z0, b)))
            elif z0 < 0.0:
                wells.append((3, occ.addCylinder(x, y, z0, 0.0, 0.0, max(h0, h) - z0, b)))
        if wells:
            block, _ = occ.cut(block, wells)
        block, _ = occ.fuse(block, parts)
        if plan.symmetry != "none":
            box = occ.addBox(lo[0], lo[1], lo[2], hi[0] - lo[0], hi[1] - lo[1], 2.0 * top - lo[2])
            block, _ = occ.intersect(block, [(3, box)])
    volumes = [t for d, t in block if d == 3]
    occ.synchronize()
    _tag(plan, volumes, lo, hi)


def size_callback(sizes: SizeField) -> Callable[[int, int, float, float, float], float]:
    """Gmsh's size callback (model units) for the SI size field ``sizes``."""
    return lambda dim, tag, x, y, z: sizes.at(x * UNIT, y * UNIT, z * UNIT) / UNIT


def _tag(plan, volumes, lo, hi):
    """Physical groups: facets by position (meshes.tags), the volume as tags.VOLUME."""
    eps = 1e-7 * float(np.max(hi - lo))
    caps = plan.caps
    tree = cKDTree(caps.xy / UNIT) if caps is not None and len(caps) else None
    groups = {}
    for _, s in gmsh.model.getEntities(2):
        x0, y0, z0, x1, y1, z1 = gmsh.model.getBoundingBox(2, s)

        def on(a0, a1, v):
            return abs(a0 - v) < eps and abs(a1 - v) < eps
        if plan.symmetry == "quarter" and on(x0, x1, lo[0]):
            t = tags.SYM_X
        elif plan.symmetry != "none" and on(y0, y1, 0.0):
            t = tags.SYM_Y
        elif on(x0, x1, lo[0]) or on(x0, x1, hi[0]) or on(y0, y1, lo[1]) or on(y0, y1, hi[1]):
            t = tags.SIDES
        elif on(z0, z1, lo[2]):
            t = tags.BOTTOM
        elif tree is not None and gmsh.model.getType(2, s) == "Sphere":
            cx, cy, _ = gmsh.model.occ.getCenterOfMass(2, s)
            t = tags.bump_tag(caps.ids[tree.query([cx, cy])[1]])
        else:
            t = tags.TOP_FLAT           # the flat face, and pedestal / well walls
        groups.setdefault(t, []).append(s)
    for t, surfaces in sorted(groups.items()):
        gmsh.model.addPhysicalGroup(2, surfaces, t)
        gmsh.model.setPhysicalName(2, t, tags.NAMES.get(t) or f"bump_{tags.bump_id(t)}")
    gmsh.model.addPhysicalGroup(3, volumes, tags.VOLUME)
    gmsh.model.setPhysicalName(3, tags.VOLUME, "volume")
