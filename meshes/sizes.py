"""The element-size field of a mesh and the node count it implies (docs/meshes.md, "Sizes").

Each source k (a bump apex, or the flat block's centre and the slider's path) has a
finest size h_k held over a plateau of radius rho_k (its predicted contact), growing
linearly with slope g beyond it; the far field is capped at h_far; every size is
scaled by 2^-L at refinement level L:

    h(x) = 2^-L min( h_far, min_k h_k(d_k(x)) ),
    h_k(d) = s_k [h_k + g max(0, min(d, r_k) - rho_k)] + g max(0, d - r_k),

with d_k the distance to source k's segment (from its point along +x by its length).
s_k = 1 (r_k = rho_k) is the plain graded source; a contact-refined source (s_k = 2^-c,
[mesh] contact_refinement c) is level L + c out to r_k and grows with slope g beyond, so
that it meets the level-L field of its neighbours graded.
The node count of a tetrahedral mesh following h is estimated from int dV / h^3 and
int dA / h^2 over the top face (estimate_nodes) before any meshing: the budget check.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial import cKDTree

NEAREST = 8          # sources looked at per point (the nearest ones set the minimum)
NODES_PER_H3 = 0.78  # nodes per h^3 of volume (Gmsh Delaunay; fitted, docs/meshes.md)
NODES_PER_H2 = 3.17  # extra nodes per h^2 of the top surface (fitted, docs/meshes.md)


class SizeField:
    """h(x) [m] for points x (m, 3) [m]; exact minimum over all sources on both paths.

    A source may carry a ring (a pedestal's or well's wall: radius b about the source's
    vertical axis, from z0 to z1) of size h_r, adding h_r + g d_ring(x) to the minimum,
    so that elements next to a wall are no larger than the wall is high.
    """

    def __init__(self, points: ArrayLike, h: ArrayLike, rho: ArrayLike, growth: float, h_far: float, level: int,
                 length: float = 0.0, rings: Mapping[str, ArrayLike] | None = None,
                 refine: Mapping[str, ArrayLike] | None = None) -> None:
        """``refine``: dict(scale=s_k (<= 1), radius=r_k [m] (>= rho_k)) of each source (module
        doc); None: s_k = 1."""
        self.p = np.atleast_2d(np.asarray(points, dtype=float))
        self.h = np.asarray(h, dtype=float)
        self.rho = np.asarray(rho, dtype=float)
        refine = refine or {}
        self.s = np.broadcast_to(np.asarray(refine.get("scale", 1.0), dtype=float), self.h.shape).copy()
        self.r = np.maximum(np.broadcast_to(np.asarray(refine.get("radius", 0.0), dtype=float),
                                            self.h.shape), self.rho)
        self.g, self.h_far, self.length = float(growth), float(h_far), float(length)
        self.scale = 2.0 ** -int(level)
        n = len(self.p)
        r = rings or {}
        self.rb = np.asarray(r.get("radius", np.zeros(n)), dtype=float)
        self.rz0 = np.asarray(r.get("z0", np.zeros(n)), dtype=float)
        self.rz1 = np.asarray(r.get("z1", np.zeros(n)), dtype=float)
        self.rh = np.asarray(r.get("h", np.full(n, np.inf)), dtype=float)
        self.tree = cKDTree(self.p) if n > NEAREST else None
        # h_k(d) >= s_k (h_k + g (d - rho_k)) >= min(s h) - g max(rho) + g min(s) d
        self._floor = float((self.s * self.h).min()) - self.g * float(self.rho.max())
        self._slope = self.g * float(self.s.min())
        reach = np.hypot(self.rb, np.maximum(np.abs(self.rz0 - self.p[:, 2]),
                                             np.abs(self.rz1 - self.p[:, 2])))
        self._reach = float(np.where(np.isfinite(self.rh), reach, 0.0).max())
        self._rfloor = float(self.rh.min())
        self._grid, self._cell = self._bins()
        self._bound = float(self._beyond(self._cell)) if self._cell else math.inf
        # all sources within _span of _centre: far beyond it the field is h_far
        self._centre = self.p.mean(axis=0)
        self._span = float(np.max(np.linalg.norm(self.p - self._centre, axis=1))) + self.length

    def _beyond(self, dist):
        """Lower bound of any source whose apex lies at least ``dist`` [m] away."""
        if np.ndim(dist) == 0:
            return min(self._floor + self._slope * dist,
                       self._rfloor + self.g * max(0.0, dist - self._reach))
        return np.minimum(self._floor + self._slope * dist,
                          self._rfloor + self.g * np.maximum(0.0, dist - self._reach))

    def _one(self, src, x):
        """Unscaled, uncapped sizes of sources ``src`` (m, k) at points x (m, 3)."""
        sp = self.p[src]
        sx = np.clip(x[:, None, 0], sp[..., 0], sp[..., 0] + self.length)
        dx, dy = x[:, None, 0] - sx, x[:, None, 1] - sp[..., 1]
        d = np.sqrt(dx ** 2 + dy ** 2 + (x[:, None, 2] - sp[..., 2]) ** 2)
        r = self.r[src]
        h = (self.s[src] * (self.h[src] + self.g * np.maximum(0.0, np.minimum(d, r) - self.rho[src]))
             + self.g * np.maximum(0.0, d - r))
        zc = np.clip(x[:, None, 2], self.rz0[src], self.rz1[src])
        ring = np.sqrt((np.hypot(dx, dy) - self.rb[src]) ** 2 + (x[:, None, 2] - zc) ** 2)
        return np.minimum(h, self.rh[src] + self.g * ring).min(axis=1)

    def __call__(self, x: ArrayLike) -> np.ndarray:
        x = np.atleast_2d(np.asarray(x, dtype=float))
        if self.tree is None:
            best = self._one(np.broadcast_to(np.arange(len(self.p)), (len(x), len(self.p))), x)
        else:
            dist, idx = self.tree.query(x, k=NEAREST + 1)
            best = self._one(idx[:, :NEAREST], x)
            # a source beyond the k nearest is at least dist[:, k] away: exact unless it could win
            for n in np.nonzero(best > self._beyond(dist[:, NEAREST]))[0]:
                best[n] = self._one(np.arange(len(self.p))[None, :], x[n:n + 1])[0]
        return self.scale * np.minimum(self.h_far, best)

    def _bins(self):
        """For the scalar path (Gmsh's callback): per grid cell in (x, y), the sources of
        its 3 x 3 block of cells, so that one lookup gives every candidate."""
        if self.tree is None:
            return None, None
        d, _ = self.tree.query(self.p, k=2)
        cell = 2.0 * float(np.median(d[:, 1]))
        own = {}
        for n, (px, py, pz) in enumerate(self.p):
            own.setdefault((int(px // cell), int(py // cell)), []).append(
                (px, py, pz, self.h[n], self.rho[n], self.rb[n], self.rz0[n], self.rz1[n],
                 self.rh[n], self.s[n], self.r[n]))
        block = {}
        for (i, j), items in own.items():
            for di in (-1, 0, 1):
                for dj in (-1, 0, 1):
                    block.setdefault((i + di, j + dj), []).extend(items)
        return {k: tuple(v) for k, v in block.items()}, cell

    def at(self, x: float, y: float, z: float) -> float:
        """Scalar h at one point (for Gmsh's size callback), equal to self([[x, y, z]])."""
        c = self._centre
        far = math.sqrt((x - c[0]) ** 2 + (y - c[1]) ** 2 + (z - c[2]) ** 2) - self._span
        if far > 0.0 and self._beyond(far) >= self.h_far:
            return self.scale * self.h_far
        if self._grid is not None:
            best, g = math.inf, self.g
            for px, py, pz, h, rho, rb, z0, z1, rh, s, r in self._grid.get(
                    (int(x // self._cell), int(y // self._cell)), ()):
                dxy = math.hypot(x - px, y - py)
                d = math.hypot(dxy, z - pz)
                v = s * (h + g * (min(d, r) - rho)) + g * (d - r) if d > r else (
                    s * (h + g * (d - rho)) if d > rho else s * h)
                if v < best:
                    best = v
                if rh < best:
                    zc = z0 if z < z0 else (z1 if z > z1 else z)
                    v = rh + g * math.hypot(dxy - rb, z - zc)
                    if v < best:
                        best = v
            # sources outside the 3 x 3 block lie at least one cell away
            if best <= self._bound or self._bound >= self.h_far:
                return self.scale * (best if best < self.h_far else self.h_far)
        return float(self(np.array([[x, y, z]]))[0])

    @property
    def finest(self) -> float:
        return self.scale * float(min((self.s * self.h).min(), self.h_far))


def size_integral(field: Callable[[np.ndarray], np.ndarray], lo: ArrayLike, hi: ArrayLike,
                  max_cells: int = 4_000_000) -> float:
    """int dV / h^d over the box lo..hi [m], d its number of non-flat axes (3: volume,
    2: a face such as the top z = 0), by adaptive quadtree/octree quadrature.

    A cell is split while its edge exceeds twice the size at its centre, so the
    quadrature follows the size field where it varies; cost ~ nodes / 20 cells.
    """
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    ext = hi - lo
    axes = ext > 0.0
    dim = int(axes.sum())
    n0 = np.where(axes, np.maximum(1, np.round(ext / ext[axes].min())), 1).astype(int)
    grid = np.stack(np.meshgrid(*[(np.arange(n) + 0.5) / n for n in n0], indexing="ij"), -1)
    centres = lo + grid.reshape(-1, 3) * ext
    half = np.tile(ext / n0 / 2.0, (len(centres), 1))
    signs = [(-1, 1) if a else (0,) for a in axes]
    offs = np.array([[i, j, k] for i in signs[0] for j in signs[1] for k in signs[2]], float)

    def measure(hh):
        return np.prod(np.where(axes, 2.0 * hh, 1.0), axis=1)
    total = 0.0
    while len(centres):
        h = field(centres)
        split = 2.0 * half.max(axis=1) > 2.0 * h
        total += float(np.sum(measure(half[~split]) / h[~split] ** dim))
        centres, half = centres[split], half[split]
        if len(offs) * len(centres) > max_cells:    # far beyond any budget: stop refining
            total += float(np.sum(measure(half) / field(centres) ** dim))
            break
        centres = (centres[:, None, :] + offs[None] * half[:, None, :] / 2.0).reshape(-1, 3)
        half = np.repeat(half / 2.0, len(offs), axis=0)
    return total


def estimate_nodes(field: Callable[[np.ndarray], np.ndarray], lo: Sequence[float] | np.ndarray,
                   hi: Sequence[float] | np.ndarray,
                   surface: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None) -> float:
    """Nodes of a Gmsh mesh of the block lo..hi following ``field``, before meshing:

        N ~ NODES_PER_H3 int_V dV / h^3 + NODES_PER_H2 int_top dA / h^2,

    the surface term counting the finer, denser surface meshes of the top face and
    caps (coefficients fitted to meshes built here, docs/meshes.md), h taken on the top
    surface z = surface(x, y) [m] (the caps; None: z = 0), where a contact-refined apex's
    fine sizes are.
    """
    top_lo = np.array([lo[0], lo[1], 0.0])
    top_hi = np.array([hi[0], hi[1], 0.0])
    on_top = field
    if surface is not None:
        def on_top(x):
            return field(np.column_stack([x[:, 0], x[:, 1], surface(x[:, 0], x[:, 1])]))
    return (NODES_PER_H3 * size_integral(field, lo, hi)
            + NODES_PER_H2 * size_integral(on_top, top_lo, top_hi))
