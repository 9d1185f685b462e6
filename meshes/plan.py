"""What a scene's mesh contains, decided before Gmsh runs (docs/meshes.md states each rule).

plan(scene, level) applies, in order: the contact zone (meshes.zone), the symmetry
cut, the cap geometry and its overlap check, the far-field block size, the graded
size field and the node-count budget. Every number lands in Plan.rules, which the
mesh's JSON summary reports, and every violation raises MeshError (one line, naming
the [mesh] or [pattern] key to change).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np
from scipy.spatial import cKDTree

from dem_ref.errors import InputError
from dem_ref.lattice import cap_height, lattice_of, period_x

from .sizes import SizeField, estimate_nodes
from .zone import predict

if TYPE_CHECKING:
    from dem_ref.params import Pattern

    from .params import MeshScene

PLATEAU = 1.2        # the finest size is held over 1.2 x the predicted contact radius
WALL_GAP = 0.1       # with height scatter or graded bumps (uneven), pedestals and wells keep 10% of p/2 apart
WALL_SIZE = 3.0      # elements along a pedestal / well wall: 3x its height
SMALL_DZ = 0.2      # |dz| up to 0.2 h0: the sphere is cut at z = 0 (no pedestal or well)
# [mesh] contact_refinement: within CONTACT_REACH microcontact radii of a touching cap's apex
# the sizes are those of level L + c (the contact and the stress under it: the largest shear
# sits 0.48 a deep); refining the caps predicted open beside them too cost 30 % (c = 1) to
# 55 % (c = 2) more nodes on the 1 mN sliding pattern, where the FE touches none of them
CONTACT_REACH = 2.0


class MeshError(InputError):
    """A scene whose mesh cannot or should not be built."""


@dataclass
class Caps:
    """The meshed bumps: the nominal apex radius R ([pattern] bump_radius), base radius and
    height; per bump its site, dz, apex radius, cap height and base radius [m]."""
    radius: float
    nominal_base: float
    nominal_height: float
    ids: np.ndarray
    ij: np.ndarray
    xy: np.ndarray
    dz: np.ndarray
    height: np.ndarray       # h0 + dz: apex height over z = 0
    base: np.ndarray         # base radius of each cap
    base_z: np.ndarray       # height of its base: 0, or on a pedestal / in a well
    fraction: np.ndarray     # share of the cap inside the model (1, 1/2, 1/4)
    force: np.ndarray        # predicted contact force [N]
    a_micro: np.ndarray      # predicted microcontact radius used for the size [m]
    touching: np.ndarray     # predicted in contact (zone.touching)
    apex_radius: np.ndarray  # each cap's sphere radius R_k [m]

    def __len__(self) -> int:
        return len(self.ids)


@dataclass
class Plan:
    level: int
    symmetry: str            # "quarter" | "half" | "none"
    box_lo: tuple            # block corners [m]
    box_hi: tuple
    caps: Caps | None        # None on a flat block
    sizes: SizeField
    estimated_nodes: float
    rules: dict


def symmetry(scene: MeshScene, slide: float, start: float = 0.0) -> tuple[str, str]:
    """('quarter'|'half'|'none', reason): the cut the scene allows (docs/meshes.md).

    The lines y = 0 and x = start (the slider's axis) are mirrors of the lattice when its
    orientation is a multiple of the angle between its mirror lines (Lattice.mirror: 30 deg on
    hex, 45 deg on square) and start a multiple of half its period along x (period_x: hex p at
    0 deg, sqrt(3) p at 30 deg; square p at 0, sqrt(2) p at 45 deg): over a site (0) or midway
    between two (p/2)."""
    if scene.mesh.symmetry == "none":
        return "none", "[mesh] symmetry = 'none'"
    p = scene.pattern
    mirror_x = True
    if p.lattice == "sites":
        return "none", "listed sites: no mirror symmetry is assumed"
    if p.lattice != "flat":
        if p.height_scatter > 0.0:
            return "none", "height scatter breaks the mirror symmetries"
        mirror = lattice_of(p.lattice).mirror
        ang = math.degrees(p.orientation) % mirror
        if not (math.isclose(ang, 0.0, abs_tol=1e-9) or math.isclose(ang, mirror, abs_tol=1e-9)):
            return "none", f"the lattice orientation is not a multiple of {mirror:g} deg"
        period = cast(float, period_x(p.pitch, p.orientation, p.lattice))    # a multiple of the mirror angle has one
        k = start / (0.5 * period)
        mirror_x = math.isclose(k, round(k), abs_tol=1e-9)
    if slide > 0.0:
        return "half", "sliding along x: mirror y -> -y"
    if not mirror_x:
        return "half", f"slider at x = {start:g} m, not a mirror of the lattice: mirror y -> -y"
    return "quarter", ("normal loading, slider axis on a mirror of the lattice: "
                       "mirrors x -> 2 x_s - x and y -> -y")


def _caps(scene, zone, sym):
    """Cap geometry of the zone's bumps (docs/meshes.md, "Geometry"), with the overlap check.

    Cap k has its own apex radius R_k (zone.radius; [pattern] bump_radius R by default) and
    its apex at z = h0 + dz_k, h0 = R - sqrt(R^2 - b0^2) the nominal cap's height (dz is the
    apex offset in every model); its own height h_k = R_k - sqrt(R_k^2 - b_k^2) over its base
    b_k = min(b0, R_k) (dem_ref.lattice.cap_height). Its base then sits at s_k = dz_k +
    (h0 - h_k): for |s_k| <= SMALL_DZ h_k the sphere is cut at z = 0 (base radius slightly
    off b_k); beyond, a cap of base b_k whose base sits at z = s_k, on a cylindrical pedestal
    (s_k > 0) or in a well (s_k < 0), so that no wall is thinner than SMALL_DZ h_k (thin walls
    force slivers) and no cap grows into its neighbours (_check_overlaps).
    """
    p = scene.pattern
    r, pitch, scatter = p.bump_radius, p.pitch, uneven(p)
    b_max = pitch / 2.0 * (1.0 - WALL_GAP if scatter else 1.0)
    b0 = scene.mesh.cap_base_radius or min(b_max, r)
    if b0 > b_max * (1.0 + 1e-9) or b0 >= r:
        why = (f"pedestals and wells of scattered or graded bumps need a {WALL_GAP:g} gap: "
               if scatter else "")
        raise MeshError(f"[mesh] cap_base_radius = {b0:g} m: caps would overlap their neighbours "
                        f"({why}allowed: cap_base_radius <= {min(b_max, r):g} m; 0 picks it)")
    h0 = cap_height(r, b0)
    lo_x = zone.start if sym == "quarter" else -np.inf
    lo_y = 0.0 if sym in ("quarter", "half") else -np.inf
    sel = (zone.xy[:, 0] + b0 > lo_x + 1e-6 * b0) & (zone.xy[:, 1] + b0 > lo_y + 1e-6 * b0)
    frac = np.ones(len(zone.ids))
    if sym == "quarter":
        frac *= np.where(np.isclose(zone.xy[:, 0], zone.start, atol=1e-9 * pitch), 0.5, 1.0)
    if sym in ("quarter", "half"):
        frac *= np.where(np.isclose(zone.xy[:, 1], 0.0, atol=1e-9 * pitch), 0.5, 1.0)
    dz = zone.dz[sel]
    rk = np.full(len(dz), r) if zone.radius is None else zone.radius[sel]
    bk = np.minimum(b0, rk)
    hk = np.array([cap_height(float(a), float(b)) for a, b in zip(rk, bk)]).reshape(-1)
    shift = dz + (h0 - hk)                  # the base's height; dz itself on the nominal caps
    cut = np.abs(shift) <= SMALL_DZ * hk
    base_z = np.where(cut, 0.0, shift)
    base = np.where(cut, np.sqrt(np.maximum(rk * rk - (rk - h0 - dz) ** 2, 0.0)), bk)
    _check_overlaps(p, zone.xy[sel], base, b0)
    touching = zone.touching if zone.touching is not None else zone.force > 0.0
    return Caps(r, b0, h0, zone.ids[sel], zone.ij[sel], zone.xy[sel], dz, h0 + dz, base,
                base_z, frac[sel], zone.force[sel], zone.a_micro[sel], touching[sel], rk)


def uneven(pattern: Pattern) -> bool:
    """Whether some bump's apex may stand off its own cap's height (height scatter, a sites
    file's dz or radius other than 0 or bump_radius, a grading to another value): then the
    automatic base radius leaves WALL_GAP between neighbours, so that a cap cut at z = 0
    stays inside p/2 (_caps). One answer per scene: the mesher and the boundary elements
    build the same caps."""
    if pattern.height_scatter > 0.0:
        return True
    rg, hg = getattr(pattern, "radius_grading", None), getattr(pattern, "height_grading", None)
    if (rg is not None and rg.to != pattern.bump_radius) or (hg is not None and hg.to != 0.0):
        return True
    table = pattern.sites if pattern.lattice == "sites" else None
    if table is None:
        return False
    return any(v != 0.0 for v in table.dz) or any(v != pattern.bump_radius for v in table.radius)


def _check_overlaps(pattern, xy, base, b0):
    """MeshError naming the bump (and its line of a sites file) whose cap reaches into a
    neighbour's: base radii b_i + b_j above their sites' distance (1e-9), or on a lattice a
    base above p/2 (what a cap raised or lowered by dz, or of another radius, cut at z = 0
    grows to)."""
    pitch = pattern.pitch
    over = set(np.nonzero(base > pitch / 2.0 * (1.0 + 1e-9))[0].tolist()) if pattern.lattice != "sites" else set()
    if len(xy) > 1:
        pairs = cKDTree(xy).query_pairs(2.0 * float(base.max()), output_type="ndarray")
        if len(pairs):
            d = np.hypot(*(xy[pairs[:, 0]] - xy[pairs[:, 1]]).T)
            over.update(pairs[base[pairs[:, 0]] + base[pairs[:, 1]] > d * (1.0 + 1e-9)].ravel().tolist())
    if not over:
        return
    k = max(over, key=lambda i: base[i])
    raise MeshError(f"{_bump_name(pattern, xy[k])}: its cap (base radius {base[k]:g} m, after its radius and "
                    f"dz) would overlap its neighbours; allowed: bases within p/2 = {pitch / 2:g} m and apart "
                    f"(lower [mesh] cap_base_radius = {b0:g} m, or that bump's radius or dz)")


def _bump_name(pattern, site):
    """'the bump at (x, y) um', with its line of the sites file for lattice = "sites"."""
    where = f"the bump at ({site[0] * 1e6:.4g}, {site[1] * 1e6:.4g}) um"
    if pattern.lattice == "sites" and pattern.sites is not None:
        table = pattern.sites
        k = int(np.argmin(np.hypot(*(table.xy() - site).T)))
        return f"{Path(table.source).name or 'sites'} line {table.lines[k]}: {where}"
    return where


def contact_refined(caps: Caps, levels: int) -> dict[str, np.ndarray] | None:
    """SizeField ``refine`` of [mesh] contact_refinement = ``levels``: scale 2^-levels out to
    CONTACT_REACH a_k at the touching caps, 1 elsewhere; None at 0 levels. Every contact gets
    the same refinement relative to its own radius, so none draws load from the others as
    one refined apex did (docs/validation.md)."""
    if not levels or not len(caps) or not caps.touching.any():
        return None
    return dict(scale=np.where(caps.touching, 2.0 ** -int(levels), 1.0),
                radius=np.where(caps.touching, CONTACT_REACH * caps.a_micro, 0.0))


def _top_surface(caps):
    """z(x, y) [m] of the block's top: the caps' spheres where they stand above z = 0
    (their pedestals and wells as the cut sphere), 0 elsewhere."""
    tree = cKDTree(caps.xy)

    def z(x, y):
        q = np.column_stack([x, y])
        d, k = tree.query(q)
        r = caps.apex_radius[k]
        dz = np.maximum(0.0, r * r - d * d)
        top = caps.height[k] - (r - np.sqrt(dz))
        return np.where(d < caps.base[k], np.maximum(top, 0.0), 0.0)
    return z


def plan(scene: MeshScene, level: int | None = None) -> Plan:
    """The Plan of ``scene``'s mesh at refinement ``level`` (default: [mesh] refinement)."""
    m = scene.mesh
    level = m.refinement if level is None else int(level)
    if level < 0:
        raise MeshError(f"--level {level}: must be >= 0")
    zone = predict(scene)
    sym, why = symmetry(scene, zone.slide, zone.start)
    flat = scene.pattern.lattice == "flat"
    caps = _caps(scene, zone, sym) if not flat else None
    a_c = zone.contact_radius
    half_w = m.block_width * a_c + zone.slide
    depth = m.block_depth * a_c
    relief = float(np.ptp(np.r_[0.0, caps.height, caps.dz])) if caps is not None and len(caps) else 0.0
    if depth <= 2.0 * relief:
        raise MeshError(f"[mesh] block_depth = {m.block_depth:g} contact radii = {depth:g} m: "
                        f"not thicker than twice the caps ({relief:g} m); raise block_depth")
    need = zone.zone_radius + zone.slide + (scene.pattern.pitch if not flat else 0.0)
    if half_w < need:
        raise MeshError(f"[mesh] block_width = {m.block_width:g} contact radii: the block "
                        f"half-width {half_w:g} m does not hold the contact zone ({need:g} m); "
                        f"raise block_width to >= {need / a_c:.3g}")
    x0 = zone.start
    lo = (x0 if sym == "quarter" else x0 - half_w, 0.0 if sym != "none" else -half_w, -depth)
    hi = (x0 + half_w, half_w, 0.0)
    h_far = m.far_size * depth
    refine: dict[str, Any] | None
    if caps is None:                 # flat
        refine = dict(scale=2.0 ** -m.contact_refinement, radius=CONTACT_REACH * a_c) if m.contact_refinement else None
        sizes = SizeField([[x0, 0.0, 0.0]], [m.flat_size * a_c], [PLATEAU * a_c], m.growth,
                          h_far, level, length=zone.slide, refine=refine)
    else:
        pts = np.column_stack([caps.xy, caps.height])
        wall = caps.base_z != 0.0
        rings = dict(radius=caps.base, z0=np.minimum(caps.base_z, 0.0),
                     z1=np.maximum(caps.base_z, 0.0),
                     h=np.where(wall, WALL_SIZE * np.abs(caps.base_z), np.inf))
        refine = contact_refined(caps, m.contact_refinement)
        sizes = SizeField(pts, m.apex_size * caps.a_micro, PLATEAU * caps.a_micro, m.growth,
                          h_far, level, rings=rings, refine=refine)
    est = estimate_nodes(sizes, lo, hi, surface=_top_surface(caps) if caps is not None and len(caps) else None)
    rules = dict(
        load=zone.load, contact_radius=a_c, zone_models=zone.models or {},
        safety_factor=m.safety_factor,
        zone_radius=zone.zone_radius, slide_distance=zone.slide, slider_x=x0, symmetry=sym,
        symmetry_reason=why, block_half_width=half_w, block_depth=depth,
        block_width_factor=m.block_width, block_depth_factor=m.block_depth,
        finest_size=sizes.finest, far_size=sizes.scale * h_far, growth=m.growth,
        plateau_factor=PLATEAU, apex_size_factor=m.apex_size if not flat else m.flat_size,
        level=level, size_scale=sizes.scale, estimated_nodes=est, max_nodes=m.max_nodes,
        contact_refinement=m.contact_refinement)
    if caps is not None:
        rules.update(cap_radius=caps.radius, cap_base_radius=caps.nominal_base,
                     cap_height=caps.nominal_height, bumps_in_zone=len(zone.ids),
                     bumps_meshed=len(caps), bumps_contact_refined=int((sizes.s < 1.0).sum()))
    if est > m.max_nodes:
        raise MeshError(f"the mesh at level {level} is estimated at {est:.3g} nodes, above "
                        f"[mesh] max_nodes = {m.max_nodes}; raise max_nodes, lower the level, "
                        "or lower safety_factor / the largest load")
    return Plan(level, sym, lo, hi, caps, sizes, est, rules)
