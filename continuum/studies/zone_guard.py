"""The contact-zone guard: a continuum solve counts only if its contact stayed inside the mesh.

The mesher carries only the bumps within r_zone = safety_factor * a_c of the slider's path
(meshes.zone: a_c from the reductions' prediction). A bump the mesh left out cannot touch,
so a solve whose contact reaches the zone's edge may be missing contacts, and a comparison
of counts would agree by construction. After each solve (issue 11, item 1):

- edge bumps: meshed bumps with a nearest lattice neighbour outside the zone (its site farther than
  r_zone from the path). None of them may carry a contact force above EDGE_SHARE F_N;
- the flat top (meshes.tags.TOP_FLAT) may carry contact only farther than one pitch inside
  the zone's edge (flat_contact_reach < r_zone - p).

Otherwise the zone is re-planned larger (``replanned_safety``: the contact's reach plus two
pitches, at least REPLAN_GROWTH x the old factor) and the point solved again, at most
MAX_REPLANS times; the point records ``zone_replans`` and the guard's numbers.
"""
from __future__ import annotations

import numpy as np

from dem_ref.lattice import neighbour_vectors
from dem_ref.sites import lattice_name
from meshes.zone import distance_to_path

EDGE_SHARE = 1e-8     # a bump carrying less than this share of F_N counts as open
REPLAN_GROWTH = 1.25  # a re-planned safety factor grows at least by this factor
MAX_REPLANS = 3


def edge_mask(summary, pattern):
    """Boolean mask over summary['bumps']: the meshed bumps with a neighbour outside the zone."""
    rules, bumps = summary["rules"], summary.get("bumps") or []
    if not bumps:
        return np.zeros(0, dtype=bool)
    xy = np.array([[b["x"], b["y"]] for b in bumps])
    lattice = lattice_name(pattern) or "hex"       # listed sites off any lattice: hex's six directions
    nb = (xy[:, None, :] + neighbour_vectors(pattern.pitch, pattern.orientation, lattice)[None]).reshape(-1, 2)
    d = distance_to_path(nb, rules["slide_distance"], rules.get("slider_x", 0.0))
    return (d > rules["zone_radius"] * (1.0 + 1e-9)).reshape(len(bumps), -1).any(axis=1)


def check(summary, state, pattern):
    """The guard's verdict on a solved state (postprocess.evaluate's dict): a dict with ``ok``
    and its numbers (SI): the largest edge-bump force, the edge bumps touching, the flat
    contact's force and reach, and the reach of the contact (farthest touching site)."""
    rules, b = summary["rules"], state["bumps"]
    f_n = state["normal_force"]
    edge = edge_mask(summary, pattern)
    touching = b["force"] > EDGE_SHARE * f_n
    xy = np.column_stack([b["x"], b["y"]])
    d = distance_to_path(xy, rules["slide_distance"], rules.get("slider_x", 0.0))
    reach = float(np.max(d[touching], initial=0.0))
    flat_reach = float(state.get("flat_contact_reach", 0.0))
    flat_edge = (state.get("flat_force", 0.0) > EDGE_SHARE * f_n
                 and flat_reach >= rules["zone_radius"] - pattern.pitch)
    edge_touch = edge & touching
    return dict(ok=bool(not edge_touch.any() and not flat_edge),
                edge_bumps=int(edge.sum()), edge_touching=[int(k) for k in b["ids"][edge_touch]],
                edge_force_max=float(np.max(b["force"][edge], initial=0.0)),
                flat_force=float(state.get("flat_force", 0.0)), flat_contact_reach=flat_reach,
                contact_reach=max(reach, flat_reach), zone_radius=float(rules["zone_radius"]),
                safety_factor=float(rules["safety_factor"]))


def replanned_safety(summary, guard, pattern):
    """The larger [mesh] safety_factor after a failed guard: the zone must hold the contact's
    reach plus two pitches, and grow by at least REPLAN_GROWTH."""
    rules = summary["rules"]
    need = (guard["contact_reach"] + 2.0 * pattern.pitch) / rules["contact_radius"]
    return max(REPLAN_GROWTH * rules["safety_factor"], need)
