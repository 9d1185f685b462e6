"""The tether stiffness K_z calibrated against the continuum (superlub compare).

Two independent calibrations and one diagnostic (docs/model.md section 2: the tethered
reduction's bump compliance w = f / K_z + (f / k_H)^(2/3)):

- single-bump K_z: a continuum study at loads where only the central apex touches
  (single_bump_scene), w solved for K_z at each load, the median (single_bump_kz);
- fitted K_z: the K_z that minimises the tethered reduction's per-bump force mismatch to
  the continuum's, sum (f_dem - f_fe)^2 / sum f_fe^2 over the continuum's loads, by
  scipy's bounded scalar minimiser (Brent's method) in log K_z (fit_kz);
- the neighbours' share of each continuum bump's substrate deflection,
  (w_i - delta_H(f_i) - f_i / K_single) / (w_i - delta_H(f_i)), w_i the rigid slider's
  interference at bump i: what the independent tethers leave out (neighbour_share).
"""
from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.optimize import minimize_scalar

from dem_ref import hertz
from dem_ref.lattice import sag
from dem_ref.quasistatic import QuasiStatic

from .matching import matched_forces

if TYPE_CHECKING:
    from continuum.scene import Scene
    from dem_ref.contact import ContactConstants

# fit_kz: log K_z to this absolute tolerance (a relative 1e-6 in K_z)
FIT_XATOL = 1e-6


def single_bump_kz(points: Sequence[Mapping[str, Any]], c: ContactConstants) -> float:
    """K_z [N/m] from single-bump FE points: f / (w - delta_H(f)), median over loads."""
    subs = [(p["normal_load"], p["approach"] - hertz.overlap(p["normal_load"], c.e_eff, c.r_eff)) for p in points]
    ks = [f / sub for f, sub in subs if f > 0 and sub > 0]
    return float(np.median(ks)) if ks else math.nan


def kz_cost(scene: Scene, fe_points: Sequence[Mapping[str, Any]], fe_arrays: Sequence[Mapping[str, Any]],
            k_z: float) -> float:
    """sum (f_dem - f_fe)^2 / sum f_fe^2 [-] of the tethered reduction at tether stiffness
    ``k_z`` [N/m] over the continuum points that kept per-bump arrays (nan without any)."""
    qs = QuasiStatic(scene.replace({"tethers.k_z": k_z}))
    num = den = 0.0
    for p, fa in zip(fe_points, fe_arrays):
        if not fa:
            continue
        st = qs.solve_at(p["normal_load"], 0.0, 0.0)
        _, _, f_dem, f_fe = matched_forces(dict(ids=st["ids"], force=st["force"]), fa)
        num += float(np.sum((f_dem - f_fe) ** 2))
        den += float(np.sum(f_fe ** 2))
    return num / den if den else math.nan


def fit_kz(scene: Scene, fe_points: Sequence[Mapping[str, Any]], fe_arrays: Sequence[Mapping[str, Any]],
           lo: float = 1e3, hi: float = 1e8) -> tuple[float, float]:
    """(K_z [N/m], its cost kz_cost) minimising the tethered reduction's per-bump force
    mismatch to the continuum's over lo <= K_z <= hi, by scipy.optimize.minimize_scalar
    (method "bounded") in log K_z to FIT_XATOL."""
    fit = minimize_scalar(lambda log_k: kz_cost(scene, fe_points, fe_arrays, math.exp(log_k)),
                          bounds=(math.log(lo), math.log(hi)), method="bounded",
                          options=dict(xatol=FIT_XATOL))
    return math.exp(float(fit.x)), float(fit.fun)


def neighbour_share(scene: Scene, fe_rec: Mapping[str, Any], fe_arr: Mapping[str, Any], k_single: float,
                    c: ContactConstants) -> tuple[float, float]:
    """Median and max over FE bumps of the neighbours' share of the substrate deflection."""
    if not fe_arr or not math.isfinite(k_single):
        return math.nan, math.nan
    f = np.asarray(fe_arr["force"])
    touching = f > 0
    if not touching.any():
        return math.nan, math.nan
    r_s = scene.slider.radius
    r = np.hypot(fe_arr["x"], fe_arr["y"])
    dz = np.asarray(fe_arr.get("dz", np.zeros(len(f))))
    w = fe_rec["approach"] - sag(r, r_s) - (float(np.max(dz)) - dz)
    sub = w - hertz.overlap(f, c.e_eff, c.r_eff)
    share = (sub - f / k_single) / np.where(sub > 0, sub, np.nan)
    share = share[touching & (sub > 0)]
    if not len(share):
        return math.nan, math.nan
    return float(np.median(share)), float(np.max(share))


def single_bump_scene(scene: Scene) -> Scene:
    """The scene at loads where only the central apex touches, frictionless normal loading.

    The first ring of bumps (distance p) meets the slider once the centre's approach
    exceeds the slider's sag there, R_s - sqrt(R_s^2 - p^2); the loads are 0.1, 0.2 and
    0.4 of the Hertz force at that approach (the tethers only make it later).
    """
    from dem_ref.contact import contact_constants
    c = contact_constants(scene.pattern, scene.material, scene.slider, scene.coating)
    r_s, p = scene.slider.radius, scene.pattern.pitch
    gap = sag(p, r_s) - 2.0 * scene.pattern.height_scatter
    if gap <= 0:
        raise ValueError("height scatter too large for a single-bump study")
    f1 = float(hertz.normal_force(gap, c.e_eff, c.r_eff))
    return scene.replace({"load.normal_load": (0.1 * f1, 0.2 * f1, 0.4 * f1),
                          "continuum.sliding": "no"})


def single_bump_plan(scene: Scene) -> tuple[Scene | None, str]:
    """(the single-bump continuum scene or None, a note) of the K_z calibration. Under
    ``[continuum] method = "bem"`` it is skipped: at the single-apex loads the boundary
    elements' cells (8 per microcontact radius, a few nm) make a ~2500^2 grid, minutes per
    point, and on a half-space Hertz already holds the substrate's share, so their
    single-bump K_z would be the cap's compliance alone, not the FE block's. The fit of
    the tethered reduction's per-bump forces to the continuum's (k_z_fit) still runs.
    Also None when the height scatter leaves no load at which only the central apex touches."""
    if scene.continuum.method == "bem":
        return None, ("no single-bump K_z: the scene's continuum is the boundary elements "
                      "(a half-space: no block compliance to calibrate; the fitted K_z still runs)")
    try:
        single = single_bump_scene(scene)
    except ValueError as exc:
        return None, f"no single-bump K_z: {exc}"
    return single.replace({"continuum.method": "fe"}), "single-bump K_z from the FE (fe_single)"
