"""The starting pressure of the constrained CG: Hertz discs where a reduction puts the load.

Patterned scene: the half-space reduction's per-bump forces f_k at the slider's position
(dem_ref.halfspace.HalfSpace.solve_at), each as the profile 3 f_k / (2 pi a^2) sqrt(1 - r^2/a^2)
about its site, a = SPREAD a_k with Hertz's a_k = (3 f_k R_eff / (4 E*))^(1/3) (at least one
cell); a flat scene, or a failed reduction: the slider's Hertz pressure about its axis. The
solver rescales it to F_N. SPREAD > 1 starts the contact set outside the final one: the
constrained CG drops cells many at a time, but adds penetrating cells a rim per iteration,
each a restart (measured at 1 N, 8 cells per radius: 160 iterations from the Hertz radii,
45 from 1.25 of them, 48 from 1.5).
"""
from __future__ import annotations

import numpy as np

from dem_ref import hertz

from .grid import at_load

SPREAD = 1.25        # starting disc radius over the Hertz radius of the predicted force


def hertz_discs(grid, centres, forces, e_star, r_eff):
    """Pressure profiles [Pa] of forces [N] at centres (m, 2) [m] on the grid, summed: Hertz's
    shape over SPREAD times Hertz's radius (R_eff [m]: one, or one per centre)."""
    x, y = grid.axes()
    p = np.zeros((grid.n, grid.n))
    for (cx, cy), f, r_eff in zip(centres, forces, np.broadcast_to(r_eff, len(forces))):
        a = SPREAD * max(float(hertz.radius_at_force(f, e_star, r_eff)), grid.h)
        i = np.nonzero(np.abs(x - cx) < a)[0]
        j = np.nonzero(np.abs(y - cy) < a)[0]
        if f <= 0.0 or not len(i) or not len(j):
            continue
        r2 = ((x[i, None] - cx) ** 2 + (y[None, j] - cy) ** 2) / (a * a)
        p0 = hertz.profile_peak(f, a)
        p[np.ix_(i, j)] += p0 * np.sqrt(np.maximum(1.0 - r2, 0.0))
    return p


def start_pressure(scene, grid, f_n, e_star):
    """The warm start [Pa] (module docstring)."""
    smooth = hertz_discs(grid, [grid.centre], [f_n], e_star, scene.slider.radius)
    if scene.pattern.lattice == "flat":
        return smooth
    from dem_ref.halfspace import HalfSpace
    try:
        st = HalfSpace(at_load(scene, f_n)).solve_at(f_n, grid.centre[0], grid.centre[1])
    except RuntimeError:
        return smooth
    r_eff = hertz.effective_radius(st["bump_radius"], scene.slider.radius)
    start = hertz_discs(grid, st["site"], st["force"], e_star, r_eff)
    return start if start.any() else smooth
