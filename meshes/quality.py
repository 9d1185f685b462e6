"""Tetrahedron quality and edge lengths, measured from node coordinates alone.

Quality is the mean-ratio measure q = 12 (3 |V|)^(2/3) / sum of the six squared edge
lengths: 1 for the regular tetrahedron, tending to 0 as a tetrahedron degenerates.
A tetrahedron is inverted when its signed volume (Gmsh's node order) is not positive.
"""
from __future__ import annotations

import numpy as np

_EDGES = ((0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3))


def signed_volumes(x: np.ndarray, tets: np.ndarray) -> np.ndarray:
    """V [m^3] of each tetrahedron (n, 4) of nodes x (m, 3), positive when well ordered."""
    a, b, c, d = (x[tets[:, i]] for i in range(4))
    return np.einsum("ij,ij->i", b - a, np.cross(c - a, d - a)) / 6.0


def edge_lengths(x: np.ndarray, tets: np.ndarray) -> np.ndarray:
    """(n, 6) edge lengths [m]."""
    return np.stack([np.linalg.norm(x[tets[:, i]] - x[tets[:, j]], axis=1) for i, j in _EDGES], 1)


def mean_ratio(x: np.ndarray, tets: np.ndarray) -> np.ndarray:
    """q in [0, 1] of each tetrahedron (sign of the volume ignored)."""
    vol = np.abs(signed_volumes(x, tets))
    l2 = np.sum(edge_lengths(x, tets) ** 2, axis=1)
    return 12.0 * (3.0 * vol) ** (2.0 / 3.0) / l2
