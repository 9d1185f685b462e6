"""The predicted contact zone: which bumps a mesh must carry and how large their contacts get.

Rule (docs/meshes.md, "Contact zone"): both quasi-static reductions at the scene's
largest load with the slider's axis at (x_s, 0), x_s = [continuum] slider_x (0: over the
lattice site at the origin), the tethered one (dem_ref.quasistatic) and the one coupled
through the half-space (dem_ref.halfspace, which spreads the contact as the continuum
does), give the macroscopic contact radius a_c (the farthest site either touches) and each
bump's force f_k (the larger of the two), hence its Hertz microcontact radius
a_k = (3 f_k R_eff / (4 E_eff))^(1/3). Bumps are meshed within r_zone = safety_factor * a_c
of the slider's path (the segment from x_s to x_s + slide distance along x); a bump in the
zone that the reduction leaves open gets the floor radius A_FLOOR * a_max so that it is
resolved if the continuum closes it (continuum.studies.zone_guard checks after the solve that the
contact stayed inside). A flat scene
(lattice = "flat") has no bumps: its zone is the Hertz contact of the slider on the
block, a = (3 F R_s / (4 E_eff))^(1/3) (docs/model.md section 4).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from dem_ref import hertz
from dem_ref.contact import contact_constants
from dem_ref.errors import InputError
from dem_ref.lattice import Bumps
from dem_ref.quasistatic import QuasiStatic

if TYPE_CHECKING:
    from .params import MeshScene

A_FLOOR = 0.25      # open bumps in the zone: microcontact radius floor over the largest a_k


@dataclass
class Zone:
    """Contact zone of a scene (SI). Arrays are per candidate bump, all inside r_zone."""
    load: float             # N, the largest load of the scene
    contact_radius: float   # m, a_c: macroscopic (patterned) or Hertz (flat) contact radius
    zone_radius: float      # m, safety_factor * a_c
    slide: float            # m, sliding distance along +x (0: normal loading)
    start: float            # m, x of the slider's axis at the start of its path
    ij: np.ndarray          # (n, 2) lattice indices
    ids: np.ndarray         # (n,) DEM particle ids
    xy: np.ndarray          # (n, 2) m, site positions
    dz: np.ndarray          # (n,) m, height offsets (the DEM's)
    force: np.ndarray       # (n,) N, predicted contact force (0: open)
    a_micro: np.ndarray     # (n,) m, microcontact radius used for the mesh size
    models: dict[str, Any] | None = None     # each reduction's a_c [m] (or its failure)
    touching: np.ndarray | None = None  # (n,) bool: predicted in contact (or passed by the slider's path)
    radius: np.ndarray | None = None    # (n,) m, each bump's apex radius (None: [pattern] bump_radius)


def slide_distance(scene: MeshScene) -> float:
    """Sliding distance [m] of the scene's continuum run (0 when it has none)."""
    return float(getattr(getattr(scene, "continuum", None), "slide_distance", 0.0) or 0.0)


def slider_start(scene: MeshScene) -> float:
    """x [m] of the slider's axis at the start ([continuum] slider_x; 0: over the origin)."""
    return float(getattr(getattr(scene, "continuum", None), "slider_x", 0.0) or 0.0)


def distance_to_path(xy: np.ndarray, slide: float, start: float = 0.0) -> np.ndarray:
    """Distance [m] of points (n, 2) to the slider's path, the segment (start, 0)-(start + slide, 0)."""
    x = np.clip(xy[:, 0], start, start + slide)
    return np.hypot(xy[:, 0] - x, xy[:, 1])


def predict(scene: MeshScene) -> Zone:
    """The Zone of ``scene`` at its largest load."""
    f_max = max(scene.load.normal_load)
    safety = scene.mesh.safety_factor
    slide, x0 = slide_distance(scene), slider_start(scene)
    if scene.pattern.lattice == "flat":
        a = hertz_radius(scene, f_max)
        empty = np.zeros(0)
        return Zone(f_max, a, safety * a, slide, x0, np.zeros((0, 2), dtype=np.int64),
                    np.zeros(0, dtype=np.int64), np.zeros((0, 2)), empty, empty, empty)
    st, c, models = _predictions(scene, f_max, x0)
    r = np.hypot(st["site"][:, 0] - x0, st["site"][:, 1])
    a_c = max(float(r.max()), 0.5 * scene.pattern.pitch)
    r_zone = safety * a_c
    reach = r_zone + slide
    bumps = Bumps(scene.pattern, x0 - reach, x0 + reach, -reach, reach)
    inside = distance_to_path(bumps.xy, slide, x0) <= r_zone
    ij, ids, xy, dz, radius = bumps.ij[inside], bumps.ids[inside], bumps.xy[inside], bumps.dz[inside], \
        bumps.radius[inside]
    force = np.zeros(len(ids))
    pos = {int(k): n for n, k in enumerate(ids)}
    for k, f in zip(st["ids"], st["force"]):
        if int(k) in pos:
            force[pos[int(k)]] = max(force[pos[int(k)]], f)
    a_k = hertz.radius_at_force(force, c.e_eff, hertz.effective_radius(radius, scene.slider.radius))
    if slide > 0.0:
        a_k = _along_path(a_k, xy, st, c, slide, x0, scene.slider.radius)
    touching = a_k > 0.0
    a_k = np.maximum(a_k, A_FLOOR * a_k.max())
    return Zone(f_max, a_c, r_zone, slide, x0, ij, ids, xy, dz, force, a_k, models, touching, radius)


def _predictions(scene, f_max, x0=0.0):
    """Contacts of both reductions at f_max, slider axis at (x0, 0), concatenated.

    Returns (contacts {ids, site, force}, contact constants, {model: a_c or error}); a
    reduction that fails is recorded and skipped, both failing is an error.
    """
    from dem_ref.halfspace import HalfSpace
    parts, models, c = [], {}, None
    for name, cls in (("tethered", QuasiStatic), ("halfspace", HalfSpace)):
        try:
            solver = cls(scene)
            st = solver.solve_at(f_max, x0, 0.0)
        except (RuntimeError, InputError) as exc:
            models[name] = f"failed: {exc}"
            continue
        c = solver.c
        if len(st["force"]):
            parts.append(st)
            models[name] = float(np.hypot(st["site"][:, 0] - x0, st["site"][:, 1]).max())
    if not parts:
        raise InputError(f"no reduction predicts a contact at F_N = {f_max:g} N ({models}); "
                         "the mesh's contact zone is unknown")
    return {k: np.concatenate([p[k] for p in parts]) for k in ("ids", "site", "force", "bump_radius")}, c, models


def _along_path(a_k, xy, st, c, slide, x0, r_s):
    """Sliding: a bump meets the contact of its distance to the path, not to the origin.

    The predicted radius at distance d is taken from the static solution's largest
    contact within d +- p/2 of the axis (a monotone envelope of a(r)); r_s: the slider's
    radius [m], for each contact's R_eff.
    """
    r_site = np.hypot(st["site"][:, 0] - x0, st["site"][:, 1])
    a_site = hertz.radius_at_force(st["force"], c.e_eff, hertz.effective_radius(st["bump_radius"], r_s))
    d = distance_to_path(xy, slide, x0)
    order = np.argsort(r_site)
    env = np.maximum.accumulate(a_site[order][::-1])[::-1]   # largest a at radius >= r
    idx = np.searchsorted(r_site[order], d, side="left")
    out = np.where(idx < len(env), env[np.minimum(idx, len(env) - 1)], 0.0)
    return np.maximum(a_k, out)


def hertz_radius(scene: MeshScene, load: float) -> float:
    """Hertz contact radius [m] of the slider on a flat block at ``load`` [N]."""
    c = contact_constants(scene.pattern, scene.material, scene.slider, scene.coating)
    return float(hertz.radius_at_force(load, c.e_eff, scene.slider.radius))
