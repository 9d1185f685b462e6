"""The bump lattices: sites, ids, and the seeded height scatter (docs/model.md section 1).

Sites are r = i a1 + j a2 with a1 = p (1, 0) and, by [pattern] lattice, a2 = p (1/2, sqrt(3)/2)
("hex", the triangular lattice: six neighbours at p) or a2 = p (0, 1) ("square": four at p),
rotated by the pattern's orientation (LATTICES). A site's id and its height offset dz depend
only on (i, j) and the seed, never on which region was generated, so the DEM and the mesher
(meshes/) agree bump by bump.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numba import njit
from numba.extending import register_jitable

from .arrays import Floats
from .errors import InputError
from .grading import graded_offsets, graded_radius

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from .params import Pattern

_M64 = np.uint64(0xFFFFFFFFFFFFFFFF)


@dataclass(frozen=True)
class Lattice:
    """One Bravais lattice of pitch 1: a2 = (a2x, a2y) (a1 = (1, 0)); ``norm`` the integer
    quadratic form of |i a1 + j a2|^2 = n0 i^2 + n1 i j + n2 j^2; ``mirror`` [deg] the angle
    between its mirror lines (an orientation that is a multiple of it puts one along x);
    ``periods`` {orientation modulo 2 x mirror [deg]: the shortest lattice vector along x,
    in pitches}, the orientations that have a period along x; ``neighbours`` how many nearest
    neighbours a site has (at distance p, every 360 / neighbours deg from a1)."""
    name: str
    a2x: float
    a2y: float
    norm: tuple[int, int, int]
    mirror: float
    periods: dict[float, float]
    neighbours: int


LATTICES = {
    "hex": Lattice("hex", 0.5, math.sqrt(3.0) / 2.0, (1, 1, 1), 30.0, {0.0: 1.0, 30.0: math.sqrt(3.0)}, 6),
    "square": Lattice("square", 0.0, 1.0, (1, 0, 1), 45.0, {0.0: 1.0, 45.0: math.sqrt(2.0)}, 4),
}


def lattice_of(name: str) -> Lattice:
    """The Lattice of [pattern] lattice = ``name``; InputError for a surface without sites."""
    if name not in LATTICES:
        raise InputError(f"[pattern] lattice = {name!r} has no lattice of bumps; this model needs "
                         f"one of {', '.join(repr(k) for k in LATTICES)}")
    return LATTICES[name]


def period_x(pitch: float, orientation: float, lattice: str) -> float | None:
    """The period along x [m] of ``lattice`` at pitch p [m] and orientation [rad]: its shortest
    vector along x (hex: p at 0 deg, sqrt(3) p at 30 deg, modulo 60; square: p at 0, sqrt(2) p
    at 45 deg, modulo 90); None at any other orientation (no period along x)."""
    lat = lattice_of(lattice)
    ang = math.degrees(orientation) % (2.0 * lat.mirror)
    for at, length in lat.periods.items():
        if math.isclose(ang, at, abs_tol=1e-9) or math.isclose(ang, at + 2.0 * lat.mirror, abs_tol=1e-9):
            return pitch if length == 1.0 else length * pitch
    return None


def neighbour_vectors(pitch: float, orientation: float, lattice: str) -> np.ndarray:
    """(k, 2) [m]: the nearest-neighbour vectors of ``lattice`` (six on hex, four on square) at
    pitch p [m], rotated by the orientation [rad]."""
    k = lattice_of(lattice).neighbours
    ang = orientation + np.arange(k) * math.pi / (k / 2)
    return pitch * np.column_stack([np.cos(ang), np.sin(ang)])


def _zigzag(k):
    """Map signed integers to unsigned: 0, -1, 1, -2, ... -> 0, 1, 2, 3, ..."""
    k = np.asarray(k, dtype=np.int64)
    return np.where(k >= 0, 2 * k, -2 * k - 1).astype(np.uint64)


def site_ids(ij: np.ndarray) -> np.ndarray:
    """Integer id of each site (i, j): Szudzik pairing of the zigzagged indices."""
    a, b = _zigzag(ij[:, 0]).astype(np.int64), _zigzag(ij[:, 1]).astype(np.int64)
    return np.where(a >= b, a * a + a + b, a + b * b)


def id_index(ids: np.ndarray, query: ArrayLike) -> np.ndarray:
    """Index in ``ids`` of each id in ``query``, -1 where it is not there."""
    order = np.argsort(ids)
    k = np.clip(np.searchsorted(ids, query, sorter=order), 0, len(order) - 1)
    return np.where(ids[order[k]] == query, order[k], -1)


def neighbour_index(ij: np.ndarray, step: Sequence[int] | np.ndarray) -> np.ndarray:
    """Index in ``ij`` (n, 2) of each site's neighbour at ij + step, -1 where it is not there:
    id_index(site_ids(ij), site_ids(ij + step)) through sorted integer keys i span + j
    (no sort when the sites come i-major, as lattice_sites gives them)."""
    di, dj = int(step[0]), int(step[1])
    j_lo = int(ij[:, 1].min()) - abs(dj)
    span = int(ij[:, 1].max()) + abs(dj) - j_lo + 1
    key = ij[:, 0] * span + (ij[:, 1] - j_lo)
    query = key + (di * span + dj)
    order = None if np.all(key[1:] > key[:-1]) else np.argsort(key)
    ordered = key if order is None else key[order]
    k = np.minimum(np.searchsorted(ordered, query), len(key) - 1)
    return np.where(ordered[k] == query, k if order is None else order[k], -1)


def _splitmix64(x):
    with np.errstate(over="ignore"):
        x = (x + np.uint64(0x9E3779B97F4A7C15)) & _M64
        x = ((x ^ (x >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)) & _M64
        x = ((x ^ (x >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)) & _M64
        return x ^ (x >> np.uint64(31))


def height_offsets(ij: np.ndarray, height_scatter: float, seed: int) -> np.ndarray:
    """dz [m] of each site: uniform in [-Dz, Dz], a pure function of (seed, i, j)."""
    if height_scatter == 0.0:
        return np.zeros(len(ij))
    with np.errstate(over="ignore"):
        key = _splitmix64(np.uint64(seed) * np.uint64(0x632BE59BD9B4E019))
        x = _splitmix64(key ^ _zigzag(ij[:, 0]))
        x = _splitmix64(x ^ (_zigzag(ij[:, 1]) * np.uint64(0xD1B54A32D192ED03) & _M64))
    u = (x >> np.uint64(11)).astype(np.float64) * 2.0 ** -53
    return height_scatter * (2.0 * u - 1.0)


@register_jitable
def offset_xy(i: Floats, j: Floats, pitch: float, c: float, s: float, a2x: float,
              a2y: float) -> tuple[Floats, Floats]:
    """(x, y) [m] of the lattice offset i a1 + j a2, a1 = p (1, 0), a2 = p (a2x, a2y) (Lattice),
    rotated by the angle of cosine c and sine s; numbers or arrays, and inside numba passes."""
    lx = pitch * (i + a2x * j)
    ly = pitch * a2y * j
    return c * lx - s * ly, s * lx + c * ly


def lattice_offsets(ij: np.ndarray, pitch: float, orientation: float, lattice: str) -> np.ndarray:
    """Positions (n, 2) [m] of lattice offsets (i, j): i a1 + j a2 of ``lattice``, rotated by the
    orientation."""
    lat = lattice_of(lattice)
    return np.stack(offset_xy(ij[..., 0], ij[..., 1], pitch, math.cos(orientation), math.sin(orientation),
                              lat.a2x, lat.a2y), axis=-1)


def row_step(pitch: float, orientation: float, length: float, lattice: str) -> np.ndarray | None:
    """Lattice offset (i, j) of the vector (length, 0) [m], or None when it is no lattice vector."""
    lat = lattice_of(lattice)
    c, s = math.cos(orientation), math.sin(orientation)
    j = -s * length / (pitch * lat.a2y)
    i = c * length / pitch - lat.a2x * j
    ij = np.array([round(i), round(j)])
    xy = lattice_offsets(ij, pitch, orientation, lattice)
    return ij if math.isclose(xy[0], length, rel_tol=1e-9) and abs(xy[1]) <= 1e-9 * length else None


def lattice_sites(pitch: float, orientation: float, lattice: str, xmin: float, xmax: float, ymin: float,
                  ymax: float) -> tuple[np.ndarray, np.ndarray]:
    """Lattice indices (n, 2) and positions (n, 2) [m] of all sites of ``lattice`` (LATTICES) in
    the rectangle, i-major."""
    lat = lattice_of(lattice)
    c, s = math.cos(orientation), math.sin(orientation)
    corners = np.array([[xmin, ymin], [xmax, ymin], [xmin, ymax], [xmax, ymax]])
    # lattice coordinates of the corners bound the (i, j) range: j = y' / a2y, i = x' - a2x j
    rot = corners @ np.array([[c, -s], [s, c]])  # rotate back by -orientation
    jf = rot[:, 1] / (pitch * lat.a2y)
    j0, j1 = int(math.floor(jf.min())) - 1, int(math.ceil(jf.max())) + 1
    i_all = rot[:, 0] / pitch
    i0 = int(math.floor(i_all.min() - lat.a2x * j1 - lat.a2x * abs(j0))) - 1
    i1 = int(math.ceil(i_all.max() + lat.a2x * abs(j0) + lat.a2x * abs(j1))) + 1
    return _box_sites(pitch, c, s, lat.a2x, lat.a2y, i0, i1, j0, j1, xmin, xmax, ymin, ymax)


@njit(cache=True)
def _box_sites(pitch, c, s, a2x, a2y, i0, i1, j0, j1, xmin, xmax, ymin, ymax):
    """lattice_sites over the index box [i0, i1] x [j0, j1], i-major: offset_xy site by site, in
    one compiled pass."""
    n = (i1 - i0 + 1) * (j1 - j0 + 1)
    ij, xy = np.empty((n, 2), np.int64), np.empty((n, 2))
    k = 0
    for i in range(i0, i1 + 1):
        for j in range(j0, j1 + 1):
            x, y = offset_xy(i, j, pitch, c, s, a2x, a2y)
            if x >= xmin and x <= xmax and y >= ymin and y <= ymax:
                ij[k, 0], ij[k, 1], xy[k, 0], xy[k, 1] = i, j, x, y
                k += 1
    return ij[:k].copy(), xy[:k].copy()


def areal_density(pitch: float, lattice: str) -> float:
    """n_A [1/m^2] = 1 / (a2y p^2), bumps per unit area (hex 2 / (sqrt(3) p^2), square 1 / p^2)."""
    return 1.0 / (lattice_of(lattice).a2y * pitch * pitch)


def pitch_at_density(density: float, lattice: str) -> float:
    """p [m] = 1 / sqrt(a2y n_A): the pitch of ``lattice`` with n_A [1/m^2] bumps per unit area
    (the inverse of areal_density)."""
    return 1.0 / math.sqrt(lattice_of(lattice).a2y * density)


class Bumps:
    """The bumps of a region: lattice indices, ids, site positions, apex height offsets dz [m]
    and apex radii [m] (of the pattern's lattice with its gradings, grading.py, or of its
    listed sites: sites.site_bumps).

    dz is the apex's offset from the plane of the apexes of undisplaced bumps, whatever a
    bump's radius (docs/model.md section 1, "Bumps of their own"): a bump of radius R_k has
    its sphere's centre at dz_k + R - R_k (centre_heights), R = [pattern] bump_radius."""

    def __init__(self, pattern: Pattern, xmin: float, xmax: float, ymin: float, ymax: float) -> None:
        if pattern.lattice == "sites":          # the listed bumps (dem_ref/sites.py imports this module)
            from .sites import site_bumps
            self.ij, self.xy, self.ids, self.dz, self.radius = site_bumps(pattern, xmin, xmax, ymin, ymax)
            return
        self.ij, self.xy = lattice_sites(pattern.pitch, pattern.orientation, pattern.lattice,
                                           xmin, xmax, ymin, ymax)
        self.ids = site_ids(self.ij)
        self.dz = height_offsets(self.ij, pattern.height_scatter, pattern.seed)
        self.radius = graded_radius(pattern, self.xy)            # bump_radius without a grading
        if pattern.height_grading is not None:
            self.dz = self.dz + graded_offsets(pattern, self.xy)

    def centre_heights(self, bump_radius: float) -> np.ndarray:
        """z [m] of each bump's sphere centre, dz + (R - R_k), R = ``bump_radius`` (the
        nominal radius: its bumps' centres sit at dz, bit for bit)."""
        return self.dz + (bump_radius - self.radius)

    def __len__(self) -> int:
        return len(self.ids)


def sag(rho: Floats, radius: float) -> Floats:
    """R - sqrt(R^2 - rho^2) [m]: how far a sphere of radius R [m] has left its tangent plane
    at horizontal distance rho [m] from the point of contact, in the cancellation-free form
    rho^2 / (R + sqrt(R^2 - rho^2)) (rho > R counts as on the equator's plane: rho^2 / R).
    Floats or numpy arrays: the slider's and a cap's height profile (docs/model.md section 4)."""
    rho2 = np.asarray(rho, float) ** 2
    return rho2 / (radius + np.sqrt(np.maximum(radius * radius - rho2, 0.0)))


def cap_height(bump_radius: float, base_radius: float) -> float:
    """h [m] = R - sqrt(R^2 - b^2) of a spherical cap of apex radius R and base radius b
    (b is capped at R: a hemisphere when the caps are sparser than 2 R): sag(b, R)."""
    return float(sag(min(base_radius, bump_radius), bump_radius))
