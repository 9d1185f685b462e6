"""Graded patterns: [pattern] radius_grading and height_grading (docs/model.md section 1,
"Graded patterns").

A grading varies a bump's apex radius R_k, or adds to its apex offset dz_k, linearly with the
distance rho of its site from the slider's axis (the z axis through the origin), from the
value at the axis to ``to`` at rho = ``over``, constant beyond:

    R_k = R + (to - R) min(rho / over, 1)        (radius_grading; R = bump_radius)
    dz_k += to min(rho / over, 1)                (height_grading)

on the hex and square lattices: the per-bump radius and dz every model takes (lattice.Bumps),
so a grading to R (or to 0) is the plain lattice bit for bit.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .params import Pattern


@dataclass(frozen=True)
class Grading:
    """A linear grading (module doc): the value ``to`` [m] reached at distance ``over`` [m]
    from the slider's axis."""
    to: float
    over: float

    def share(self, xy: np.ndarray) -> np.ndarray:
        """min(rho / over, 1) [-] of sites xy (n, 2) [m]."""
        return np.minimum(np.hypot(xy[:, 0], xy[:, 1]) / self.over, 1.0)


def graded_radius(pattern: Pattern, xy: np.ndarray) -> np.ndarray:
    """R_k [m] of the lattice sites xy (n, 2) [m]: bump_radius, or radius_grading's (module doc)."""
    r = pattern.bump_radius
    g = pattern.radius_grading
    return np.full(len(xy), r) if g is None else r + (g.to - r) * g.share(xy)


def graded_offsets(pattern: Pattern, xy: np.ndarray) -> np.ndarray:
    """The apex offsets [m] height_grading adds at the sites xy (n, 2) [m] (0 without one)."""
    g = pattern.height_grading
    return np.zeros(len(xy)) if g is None else g.to * g.share(xy)
