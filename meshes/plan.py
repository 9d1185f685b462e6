"""What a scene's mesh contains, decided before Gmsh runs (docs/meshes.md states each rule).

plan(scene, level) applies, in order: the contact zone (meshes.zone), the symmetry
cut, the cap geometry and its overlap check, the far-field block size, the graded
size field and the node-count budget. Every number lands in Plan.rules, which the
mesh's JSON summary reports, and every violation raises MeshError (one line, naming
the [mesh] or [pattern] key to change).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from dem_ref.errors import InputError

from .sizes import SizeField, estimate_nodes
from .zone import cap_height, predict

PLATEAU = 1.2        # the finest size is held over 1.2 x the predicted contact radius
MIN_CAP = 1e-3       # caps lower than this fraction of the nominal height are left out


class MeshError(InputError):
    """A scene whose mesh cannot or should not be built."""


@dataclass
class Caps:
    """The meshed bumps: apex radius R, per bump its site, dz, cap height and base radius [m]."""
    radius: float
    nominal_base: float
    nominal_height: float
    ids: np.ndarray
    ij: np.ndarray
    xy: np.ndarray
    dz: np.ndarray
    height: np.ndarray       # h0 + dz: apex above z = 0
    base: np.ndarray         # sqrt(R^2 - (R - h)^2)
    fraction: np.ndarray     # share of the cap inside the model (1, 1/2, 1/4)
    force: np.ndarray        # predicted contact force [N]
    a_micro: np.ndarray      # predicted microcontact radius used for the size [m]
    submerged: list = field(default_factory=list)

    def __len__(self):
        return len(self.ids)


@dataclass
class Plan:
    level: int
    symmetry: str            # "quarter" | "half" | "none"
    box_lo: tuple            # block corners [m]
    box_hi: tuple
    caps: Caps
    sizes: SizeField
    estimated_nodes: float
    rules: dict


def symmetry(scene, slide):
    """('quarter'|'half'|'none', reason): the cut the scene allows (docs/meshes.md)."""
    if scene.mesh.symmetry == "none":
        return "none", "[mesh] symmetry = 'none'"
    p = scene.pattern
    if p.lattice == "hex":
        if p.height_scatter > 0.0:
            return "none", "height scatter breaks the mirror symmetries"
        ang = math.degrees(p.orientation) % 30.0
        if not (math.isclose(ang, 0.0, abs_tol=1e-9) or math.isclose(ang, 30.0, abs_tol=1e-9)):
            return "none", "the lattice orientation is not a multiple of 30 deg"
    if slide > 0.0:
        return "half", "sliding along x: mirror y -> -y"
    return "quarter", "normal loading over a lattice site: mirrors x -> -x and y -> -y"


def _caps(scene, zone, sym):
    """Cap geometry of the zone's bumps, with the overlap and submersion checks."""
    p = scene.pattern
    r, pitch, dz_max = p.bump_radius, p.pitch, p.height_scatter
    h_touch = cap_height(r, min(pitch / 2.0, r))
    b0 = scene.mesh.cap_base_radius
    if b0 == 0.0:
        h0 = h_touch - dz_max
        if h0 <= 0.0:
            raise MeshError(f"[pattern] height_scatter = {dz_max:g} m: not below the height "
                            f"{h_touch:g} m of caps whose bases touch (p/2); lower it, or raise "
                            "pitch / bump_radius")
        b0 = math.sqrt(r * r - (r - h0) ** 2)
    else:
        if b0 >= r:
            raise MeshError(f"[mesh] cap_base_radius = {b0:g} m: not below bump_radius = {r:g} m")
        h0 = cap_height(r, b0)
    b_top = math.sqrt(max(r * r - (r - min(h0 + dz_max, r)) ** 2, 0.0))
    if b_top > pitch / 2.0 * (1.0 + 1e-9):
        b_ok = math.sqrt(r * r - (r - (h_touch - dz_max)) ** 2) if h_touch > dz_max else 0.0
        raise MeshError(f"[mesh] cap_base_radius = {b0:g} m: caps up to dz = {dz_max:g} m would "
                        f"overlap their neighbours (base radius {b_top:g} m > p/2 = {pitch / 2:g} m); "
                        f"allowed: cap_base_radius <= {b_ok:g} m (0 picks it)")
    height = h0 + zone.dz
    keep = height > MIN_CAP * h0
    base = np.sqrt(np.maximum(r * r - (r - height) ** 2, 0.0))
    lo_x = 0.0 if sym == "quarter" else -np.inf
    lo_y = 0.0 if sym in ("quarter", "half") else -np.inf
    inside = (zone.xy[:, 0] + base > lo_x + 1e-12 * r) & (zone.xy[:, 1] + base > lo_y + 1e-12 * r)
    sel = keep & inside
    frac = np.ones(len(zone.ids))
    if sym == "quarter":
        frac *= np.where(np.isclose(zone.xy[:, 0], 0.0, atol=1e-9 * pitch), 0.5, 1.0)
    if sym in ("quarter", "half"):
        frac *= np.where(np.isclose(zone.xy[:, 1], 0.0, atol=1e-9 * pitch), 0.5, 1.0)
    submerged = [int(k) for k in zone.ids[inside & ~keep]]
    return Caps(r, b0, h0, zone.ids[sel], zone.ij[sel], zone.xy[sel], zone.dz[sel], height[sel],
                base[sel], frac[sel], zone.force[sel], zone.a_micro[sel], submerged)


def plan(scene, level=None):
    """The Plan of ``scene``'s mesh at refinement ``level`` (default: [mesh] refinement)."""
    m = scene.mesh
    level = m.refinement if level is None else int(level)
    if level < 0:
        raise MeshError(f"--level {level}: must be >= 0")
    zone = predict(scene)
    sym, why = symmetry(scene, zone.slide)
    flat = scene.pattern.lattice == "flat"
    caps = _caps(scene, zone, sym) if not flat else None
    a_c = zone.contact_radius
    half_w = m.block_width * a_c + zone.slide
    depth = m.block_depth * a_c
    top = float(caps.height.max()) if caps is not None and len(caps) else 0.0
    if depth <= 2.0 * top:
        raise MeshError(f"[mesh] block_depth = {m.block_depth:g} contact radii = {depth:g} m: "
                        f"not thicker than twice the caps ({top:g} m); raise block_depth")
    need = zone.zone_radius + zone.slide + (scene.pattern.pitch if not flat else 0.0)
    if half_w < need:
        raise MeshError(f"[mesh] block_width = {m.block_width:g} contact radii: the block "
                        f"half-width {half_w:g} m does not hold the contact zone ({need:g} m); "
                        f"raise block_width to >= {need / a_c:.3g}")
    lo = (0.0 if sym == "quarter" else -half_w, 0.0 if sym != "none" else -half_w, -depth)
    hi = (half_w, half_w, 0.0)
    h_far = m.far_size * depth
    if flat:
        sizes = SizeField([[0.0, 0.0, 0.0]], [m.flat_size * a_c], [PLATEAU * a_c], m.growth,
                          h_far, level, length=zone.slide)
        pts = sizes.p
    else:
        if len(caps) == 0:
            raise MeshError("the contact zone holds no cap above the surface; raise "
                            "[mesh] safety_factor or lower [pattern] height_scatter")
        pts = np.column_stack([caps.xy, caps.height])
        sizes = SizeField(pts, m.apex_size * caps.a_micro, PLATEAU * caps.a_micro, m.growth,
                          h_far, level)
    est = estimate_nodes(sizes, lo, hi)
    rules = dict(
        load=zone.load, contact_radius=a_c, safety_factor=m.safety_factor,
        zone_radius=zone.zone_radius, slide_distance=zone.slide, symmetry=sym,
        symmetry_reason=why, block_half_width=half_w, block_depth=depth,
        block_width_factor=m.block_width, block_depth_factor=m.block_depth,
        finest_size=sizes.finest, far_size=sizes.scale * h_far, growth=m.growth,
        plateau_factor=PLATEAU, apex_size_factor=m.apex_size if not flat else m.flat_size,
        level=level, size_scale=sizes.scale, estimated_nodes=est, max_nodes=m.max_nodes)
    if caps is not None:
        rules.update(cap_radius=caps.radius, cap_base_radius=caps.nominal_base,
                     cap_height=caps.nominal_height, bumps_in_zone=len(zone.ids),
                     bumps_meshed=len(caps), bumps_submerged=len(caps.submerged))
    if est > m.max_nodes:
        raise MeshError(f"the mesh at level {level} is estimated at {est:.3g} nodes, above "
                        f"[mesh] max_nodes = {m.max_nodes}; raise max_nodes, lower the level, "
                        "or lower safety_factor / the largest load")
    return Plan(level, sym, lo, hi, caps, sizes, est, rules)
