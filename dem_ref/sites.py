"""Bumps listed one by one: [pattern] lattice = "sites" (docs/model.md section 1, "Bumps of
their own").

A SiteTable holds each bump's site (x, y) [m], its height offset dz [m] and optionally its
apex radius [m], as the scene reader (continuum/scene/sites.py) read them from a CSV file,
with the line each came from (for one-line errors). What the reductions make of it:

- on a lattice: when every site lies within SNAP pitches of a site of the hex lattice at
  [pattern] pitch and orientation (tried first), or of the square one, the bumps are that
  lattice's sites, snapped to it (positions, ids and order exactly the lattice's), the
  lattice's other sites vacancies. Both reductions, the half-space one's lattice FFT and
  warm starts included, run as on the full lattice, so a table of every site of the hex
  lattice gives the hex results bit for bit;
- off any lattice: the sites as listed, ids their row numbers; the tethered reduction needs
  no lattice, the half-space one couples them through dense matrices (influence.DenseInfluence,
  at most [dem] max_dense candidate bumps).

The slider positions span the snapped lattice's period along x, one pitch off a lattice.
Nothing lies outside the table: there the surface is flat.
"""
from __future__ import annotations

import functools
import hashlib
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .errors import InputError
from .lattice import LATTICES, height_offsets, lattice_of, lattice_offsets, site_ids

if TYPE_CHECKING:
    from .params import Pattern

SNAP = 1e-5          # largest distance [pitches] of a site from the lattice site it is snapped to


@dataclass(frozen=True, eq=False)
class SiteTable:
    """The bumps of lattice = "sites" (module doc), SI: per bump x, y, dz [m] and, when the file
    gives them, radius [m] (empty: [pattern] bump_radius); ``lines`` the file line of each
    bump, ``source`` the file. Equal and hashed by content (``digest``)."""
    x: tuple[float, ...]
    y: tuple[float, ...]
    dz: tuple[float, ...]
    radius: tuple[float, ...]
    lines: tuple[int, ...]
    source: str = ""

    @functools.cached_property
    def digest(self) -> str:
        """sha256 of the sites, offsets and radii (not of the file's name or line numbers)."""
        h = hashlib.sha256()
        for col in (self.x, self.y, self.dz, self.radius):
            h.update(np.asarray(col, dtype=float).tobytes())
            h.update(b"|")
        return h.hexdigest()

    def __eq__(self, other: object) -> bool:
        return isinstance(other, SiteTable) and other.digest == self.digest

    def __hash__(self) -> int:
        return hash(self.digest)

    def __len__(self) -> int:
        return len(self.x)

    def xy(self) -> np.ndarray:
        """Sites (n, 2) [m]."""
        return np.column_stack([np.asarray(self.x, float), np.asarray(self.y, float)])


def table_of(pattern: Pattern) -> SiteTable:
    """The pattern's SiteTable; InputError when lattice = "sites" comes without one."""
    if not isinstance(pattern.sites, SiteTable):
        raise InputError('[pattern] lattice = "sites" needs [pattern] sites = "FILE.csv" (the bumps, '
                         'one a line: x [um], y [um], optional radius [um], dz [nm])')
    return pattern.sites


def lattice_name(pattern: Pattern) -> str | None:
    """The lattice the reductions run on: the pattern's own ("hex", "square"); for "sites" the
    lattice its sites snap to (module doc), None off any lattice. InputError on a flat surface."""
    if pattern.lattice != "sites":
        lattice_of(pattern.lattice)             # InputError on a flat surface: no bumps
        return pattern.lattice
    snapped = _snapped(table_of(pattern), pattern.pitch, pattern.orientation)
    return None if snapped is None else snapped[0]


def density_lattice(pattern: Pattern) -> str:
    """The lattice whose areal density n_A stands for the pattern's in the closed forms and the
    sizing estimates: its own, the one its sites snap to (vacancies make it an upper bound),
    or off any lattice hex's, the densest packing of sites at least p apart."""
    name = lattice_name(pattern)
    return "hex" if name is None else name


@functools.lru_cache(maxsize=16)
def _snapped(table: SiteTable, pitch: float, orientation: float) -> tuple[str, np.ndarray, np.ndarray] | None:
    """(lattice, ij (n, 2), order) of the first lattice all sites snap to (module doc), the
    rows in the lattice's i-major order; None when none does."""
    xy = table.xy()
    c, s = math.cos(orientation), math.sin(orientation)
    rot = xy @ np.array([[c, -s], [s, c]])           # rotated back by -orientation
    for name, lat in LATTICES.items():
        j = np.rint(rot[:, 1] / (pitch * lat.a2y))
        i = np.rint(rot[:, 0] / pitch - lat.a2x * j)
        ij = np.column_stack([i, j]).astype(np.int64)
        off = np.hypot(*(xy - lattice_offsets(ij, pitch, orientation, name)).T)
        if len(ij) and np.max(off) <= SNAP * pitch:
            order = np.lexsort((ij[:, 1], ij[:, 0]))
            return name, ij[order], order
    return None


def site_bumps(pattern: Pattern, xmin: float, xmax: float, ymin: float,
               ymax: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(ij (n, 2), xy (n, 2) [m], ids (n,), dz (n,) [m], radius (n,) [m]) of the table's bumps
    in the rectangle (module doc): snapped to their lattice, i-major, ids the lattice's, or off
    any lattice as listed, ij = (row, 0) and ids the rows. dz = the table's plus the seeded
    scatter; radius the table's, [pattern] bump_radius where it gives none."""
    table = table_of(pattern)
    snapped = _snapped(table, pattern.pitch, pattern.orientation)
    dz_rows = np.asarray(table.dz, float) if table.dz else np.zeros(len(table))
    r_rows = np.asarray(table.radius, float) if table.radius else np.full(len(table), pattern.bump_radius)
    if snapped is None:
        rows = np.arange(len(table))
        ij, xy, ids = np.column_stack([rows, np.zeros_like(rows)]), table.xy(), rows
    else:
        name, ij, order = snapped
        xy, ids = lattice_offsets(ij, pattern.pitch, pattern.orientation, name), site_ids(ij)
        dz_rows, r_rows = dz_rows[order], r_rows[order]
    inside = (xy[:, 0] >= xmin) & (xy[:, 0] <= xmax) & (xy[:, 1] >= ymin) & (xy[:, 1] <= ymax)
    ij, xy, ids = ij[inside], xy[inside], ids[inside]
    return ij, xy, ids, dz_rows[inside] + height_offsets(ij, pattern.height_scatter, pattern.seed), r_rows[inside]
