"""Per-bump results of a BEM pressure field (docs/model.md section 7, "Per bump").

Each loaded cell belongs to the cap it lies on, or on the flat to its nearest lattice site.
Per bump k, with cell area A = h^2, pressures p_j [Pa] and cell centres x_j relative to its
site: force f_k = A sum p_j [N], contact area A_k = A #{p_j > 0} and radius sqrt(A_k / pi),
the peak pressures: ``pmax`` Hertz of the bump's force (the FE's choice,
continuum/fe/postprocess.py: it converges with the force), ``pmax_cell`` the largest cell
pressure and ``pmax_moment`` from the field's moments (dem_ref.hertz.peak_pressure_from_moments:
an elliptical Hertz field with the same force and second moments about its centroid), the
moments those of the piecewise-constant field, sum_j p_j A ((x_j - x_c)^2 + h^2 / 12). slip_fraction 0 (frictionless),
images 1 (full model).
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from dem_ref import hertz


def assign(owner, xy_cells, sites):
    """Bump index of each loaded cell: its cap (owner >= 0) or its nearest site."""
    out = owner.astype(np.int64)
    flat = out < 0
    if flat.any() and len(sites):
        out[flat] = cKDTree(sites).query(xy_cells[flat])[1]
    return out


def moments(k, p, dx, dy, h, n):
    """(force, sxx, syy, sxy) per bump of the piecewise-constant pressure p on square cells of
    side h (cell centre offsets dx, dy, bump index k): the cells' own second moment h^2/12
    is included, so that a bump of one or two cells keeps a positive determinant."""
    area = h * h

    def s(w):
        return np.bincount(k, weights=w, minlength=n) * area
    f = s(p)
    safe = np.where(f > 0, f, 1.0)
    mx, my = s(p * dx) / safe, s(p * dy) / safe
    own = f * h * h / 12.0
    sxx = s(p * dx * dx) - f * mx * mx + own
    syy = s(p * dy * dy) - f * my * my + own
    sxy = s(p * dx * dy) - f * mx * my
    return f, sxx, syy, sxy


def per_bump(pressure, grid, surface, hertz_constants):
    """Arrays ids, x, y, force, pmax, pmax_moment, pmax_cell, contact_radius, slip_fraction,
    images; ``hertz_constants`` = (E* [Pa], R_eff [m]) of an apex contact (R_eff a number or
    one per cap: caps of their own radius)."""
    caps = surface.caps
    x, y = grid.axes()
    i, j = np.nonzero(pressure > 0.0)
    p = pressure[i, j]
    n = len(caps)
    k = assign(surface.owner[i, j], np.column_stack([x[i], y[j]]), caps.xy)
    dx, dy = x[i] - caps.xy[k, 0], y[j] - caps.xy[k, 1]
    area = grid.h * grid.h
    f, sxx, syy, sxy = moments(k, p, dx, dy, grid.h, n)
    pmax_cell = np.zeros(n)
    np.maximum.at(pmax_cell, k, p)
    cells = np.bincount(k, minlength=n)
    e_star, r_eff = hertz_constants
    return dict(ids=caps.ids, x=caps.xy[:, 0].copy(), y=caps.xy[:, 1].copy(), force=f,
                pmax=np.asarray(hertz.peak_pressure(f, e_star, r_eff)),
                pmax_moment=np.asarray(hertz.peak_pressure_from_moments(f, sxx, syy, sxy)),
                pmax_cell=pmax_cell, contact_radius=np.sqrt(cells * area / np.pi),
                slip_fraction=np.zeros(n), images=np.ones(n))


def whole(pressure, grid):
    """The same quantities for the whole field as one contact about the slider's axis (flat),
    and the radius from the moments, a = sqrt(5 (sxx + syy) / (2 f)) (Hertz: sxx = f a^2 / 5)."""
    x, y = grid.axes()
    i, j = np.nonzero(pressure > 0.0)
    p = pressure[i, j]
    k = np.zeros(len(p), dtype=np.int64)
    area = grid.h * grid.h
    f, sxx, syy, sxy = moments(k, p, x[i] - grid.centre[0], y[j] - grid.centre[1], grid.h, 1)
    return dict(force=float(f[0]), pmax=float(hertz.peak_pressure_from_moments(f, sxx, syy, sxy)[0]),
                pmax_cell=float(p.max()) if len(p) else 0.0,
                contact_radius=float(np.sqrt(len(p) * area / np.pi)),
                contact_radius_moments=float(np.sqrt(2.5 * (sxx[0] + syy[0]) / f[0])) if len(p) else 0.0)
