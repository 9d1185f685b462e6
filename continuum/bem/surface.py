"""The undeformed gap between the slider and the patterned surface on the BEM grid.

Surface heights (docs/model.md section 4; the caps exactly as meshes.plan._caps builds them for
the mesher): bump k is the sphere of its own apex radius R_k with its apex at z = h0 + dz_k
over its site, inside its base radius b_k (meshes/plan.py: the sphere cut at z = 0, or a cap
of base b_k on a pedestal / in a well); z = 0 elsewhere. Slider (as
continuum/fe/slider.py): z_s(rho) = z_top - d + rho^2 / (R_s + sqrt(R_s^2 - rho^2)), rho the
distance from its axis (slider_x, 0), z_top the highest apex, d the approach. The
separation at a cell centre before deformation is

    g0 = z_top + sag(rho, R_s) - z_surface,      sag(rho, R) = rho^2 / (R + sqrt(R^2 - rho^2)),

so that the gap under load is g = g0 + u - d >= 0 (u the composite half-space displacement,
influence.py). Heights are sampled at the cell centres (collocation).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dem_ref.lattice import Bumps, sag
from meshes.plan import _caps
from meshes.zone import Zone


@dataclass
class Surface:
    """Gap g0 (n, n) [m], the bump of each cell (-1 on the flat) and the caps (meshes.plan.Caps)."""
    gap0: np.ndarray
    owner: np.ndarray
    caps: object
    z_top: float


def domain_caps(scene, grid):
    """meshes.plan.Caps of every bump whose cap can reach into the grid (full model)."""
    reach = grid.half_width + scene.pattern.pitch
    (x0, y0) = grid.centre
    b = Bumps(scene.pattern, x0 - reach, x0 + reach, y0 - reach, y0 + reach)
    empty = np.zeros(len(b.ids))
    zone = Zone(grid.zone.load, grid.contact_radius, reach, 0.0, x0, b.ij, b.ids, b.xy, b.dz,
                empty, empty + grid.a_micro, radius=b.radius)
    return _caps(scene, zone, "none")


def build_surface(scene, grid):
    """The Surface of ``scene`` on ``grid`` (grid.Grid)."""
    x, y = grid.axes()
    n, h = grid.n, grid.h
    z = np.zeros((n, n))
    owner = np.full((n, n), -1, dtype=np.int32)
    caps = None
    z_top = 0.0
    if scene.pattern.lattice != "flat":
        caps = domain_caps(scene, grid)
        for k, ((cx, cy), apex, base, r) in enumerate(zip(caps.xy, caps.height, caps.base, caps.apex_radius)):
            i0, i1 = _index_range(cx, base, x[0], h, n)
            j0, j1 = _index_range(cy, base, y[0], h, n)
            if i0 >= i1 or j0 >= j1:
                continue
            rr = np.hypot(x[i0:i1, None] - cx, y[None, j0:j1] - cy)
            on = rr < base
            z[i0:i1, j0:j1][on] = apex - sag(rr[on], r)
            owner[i0:i1, j0:j1][on] = k
        z_top = float(caps.height.max())
    rho = np.hypot(x[:, None] - grid.centre[0], y[None, :] - grid.centre[1])
    return Surface(z_top + sag(rho, scene.slider.radius) - z, owner, caps, z_top)


def _index_range(c, base, first, h, n):
    """Cell indices [i0, i1) whose centres lie within base of c along one axis."""
    i0 = max(int(np.floor((c - base - first) / h)), 0)
    i1 = min(int(np.ceil((c + base - first) / h)) + 1, n)
    return i0, i1
