"""The cell grid of one BEM load point: cell size, domain and the budget (docs/bem.md).

Cell size h = a_max / (cells_per_radius 2^L), a_max the largest microcontact radius that
meshes.zone.predict expects at this load (both reductions, slider over the origin; flat
scene: the Hertz radius of the slider on the plane). The grid is square, centred on the
slider's axis (slider_x, 0) with a cell centre on it, half-width W = domain a_c (+ one
pitch for a patterned scene, so that the outermost touching caps lie whole inside it),
a_c the predicted macroscopic contact radius. A grid of more than [bem] max_cells cells
is refused with one line naming the keys to change.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dem_ref.errors import InputError
from meshes.zone import predict


class BudgetError(InputError):
    """A grid larger than the scene's [bem] max_cells."""


@dataclass
class Grid:
    """Square grid of n x n cells of side h [m]; cell (i, j) is centred at x0 + (i, j) h."""
    h: float
    half: int                 # cells on each side of the central one: n = 2 half + 1
    centre: tuple             # (x, y) [m] of the central cell: the slider's axis
    level: int
    contact_radius: float     # a_c [m] predicted
    a_micro: float            # largest predicted microcontact radius [m]
    zone: object              # meshes.zone.Zone of the load

    @property
    def n(self):
        return 2 * self.half + 1

    @property
    def cells(self):
        return self.n * self.n

    @property
    def half_width(self):
        return (self.half + 0.5) * self.h

    def axes(self):
        """Cell-centre coordinates (x (n,), y (n,)) [m]."""
        k = (np.arange(self.n) - self.half) * self.h
        return self.centre[0] + k, self.centre[1] + k


def at_load(scene, f_n):
    """The scene with one load, ``f_n`` [N] (the zone prediction is made at its largest)."""
    return scene.replace({"load.normal_load": (float(f_n),)})


def plan_grid(scene, f_n, level, domain=None):
    """The Grid of ``scene`` at load f_n [N] and level L; ``domain`` overrides [bem] domain."""
    b = scene.bem
    zone = predict(at_load(scene, f_n))
    flat = scene.pattern.lattice == "flat"
    a_c = zone.contact_radius
    a_max = a_c if flat else float(np.max(zone.a_micro))
    h = a_max / (b.cells_per_radius * 2.0 ** level)
    width = (b.domain if domain is None else domain) * a_c + (0.0 if flat else scene.pattern.pitch)
    half = int(math.ceil(width / h - 0.5))
    grid = Grid(h, half, (scene.continuum.slider_x, 0.0), level, a_c, a_max, zone)
    if grid.cells > b.max_cells:
        raise BudgetError(f"[bem] max_cells = {b.max_cells}: the grid at level {level} has "
                          f"{grid.n} x {grid.n} = {grid.cells:.3g} cells (h = {h:.3g} m, half-width "
                          f"{grid.half_width:.3g} m); raise max_cells, lower the level, "
                          "cells_per_radius or domain")
    return grid
