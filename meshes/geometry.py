"""The block and its caps in Gmsh's OpenCASCADE kernel, with the physical tags of meshes.tags.

A cap is the part above z = 0 of the sphere of radius R centred at (x_k, y_k, h_k - R),
h_k = h0 + dz_k its apex height (MODEL.md section 4). The caps are fused with the block
and the result intersected with the model's box (the symmetry cut), then every surface
is classified from its bounding box: bottom, symmetry planes, sides, flat top, or the
cap of the nearest bump site.

Gmsh works in micrometres (UNIT): OpenCASCADE's absolute tolerance (1e-7 model units)
would swallow sub-micrometre caps in metres. Sizes and coordinates cross this module's
boundary in SI; the written .msh is scaled back to metres (Mesh.ScalingFactor).
"""
from __future__ import annotations

import math

import gmsh
import numpy as np
from scipy.spatial import cKDTree

from . import tags

UNIT = 1e-6      # m per Gmsh model unit


def build(plan):
    """Create the OCC geometry of ``plan`` in the current Gmsh model and tag it."""
    occ = gmsh.model.occ
    lo, hi = np.array(plan.box_lo) / UNIT, np.array(plan.box_hi) / UNIT
    caps = plan.caps
    top = float(caps.height.max()) / UNIT if caps is not None and len(caps) else 0.0
    full = occ.addBox(*lo, *(hi - lo))
    if caps is not None and len(caps):
        solids = []
        r = caps.radius / UNIT
        for (x, y), h in zip(caps.xy / UNIT, caps.height / UNIT):
            zc = h - r
            lat0 = math.asin(min(1.0, -zc / r))
            solids.append((3, occ.addSphere(x, y, zc, r, -1, lat0, math.pi / 2)))
        result, _ = occ.fuse([(3, full)], solids)
        if plan.symmetry != "none":
            box = occ.addBox(lo[0], lo[1], lo[2], hi[0] - lo[0], hi[1] - lo[1], 2.0 * top - lo[2])
            result, _ = occ.intersect(result, [(3, box)])
        volumes = [t for d, t in result if d == 3]
    else:
        volumes = [full]
    occ.synchronize()
    _tag(plan, volumes, lo, hi)


def size_callback(sizes):
    """Gmsh's size callback (model units) for the SI size field ``sizes``."""
    return lambda dim, tag, x, y, z: sizes.at(x * UNIT, y * UNIT, z * UNIT) / UNIT


def _tag(plan, volumes, lo, hi):
    """Physical groups: facets by position (meshes.tags), the volume as tags.VOLUME."""
    scale = float(np.max(hi - lo))
    eps = 1e-7 * scale
    caps = plan.caps
    tree = cKDTree(caps.xy / UNIT) if caps is not None and len(caps) else None
    groups = {}
    for _, s in gmsh.model.getEntities(2):
        x0, y0, z0, x1, y1, z1 = gmsh.model.getBoundingBox(2, s)

        def on(a0, a1, v):
            return abs(a0 - v) < eps and abs(a1 - v) < eps
        if plan.symmetry == "quarter" and on(x0, x1, 0.0):
            t = tags.SYM_X
        elif plan.symmetry != "none" and on(y0, y1, 0.0):
            t = tags.SYM_Y
        elif on(x0, x1, lo[0]) or on(x0, x1, hi[0]) or on(y0, y1, lo[1]) or on(y0, y1, hi[1]):
            t = tags.SIDES
        elif on(z0, z1, lo[2]):
            t = tags.BOTTOM
        elif on(z0, z1, 0.0):
            t = tags.TOP_FLAT
        elif tree is not None:
            cx, cy, _ = gmsh.model.occ.getCenterOfMass(2, s)
            t = tags.bump_tag(caps.ids[tree.query([cx, cy])[1]])
        else:
            raise RuntimeError(f"surface {s} matches no tag")
        groups.setdefault(t, []).append(s)
    for t, surfaces in sorted(groups.items()):
        gmsh.model.addPhysicalGroup(2, surfaces, t)
        name = tags.NAMES.get(t) or f"bump_{tags.bump_id(t)}"
        gmsh.model.setPhysicalName(2, t, name)
    gmsh.model.addPhysicalGroup(3, volumes, tags.VOLUME)
    gmsh.model.setPhysicalName(3, tags.VOLUME, "volume")
    return groups
