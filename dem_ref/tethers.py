"""Tether springs and the global viscous damping of every body (docs/model.md section 2).

Both work on floats or arrays, component by component, and compile under numba.
"""
from __future__ import annotations

from numba import njit

from .arrays import Floats


def tether_force(u: Floats, k: Floats | float) -> Floats:
    """F [N] = -K u: a tether of stiffness k [N/m] displaced by u [m] from its site."""
    return -k * u


def viscous_force(mass: Floats | float, velocity: Floats, tau: Floats | float) -> Floats:
    """Global viscous damping F [N] = -(m / tau) v, tau [s]."""
    return -(mass / tau) * velocity


tether_force_jit = njit(cache=True)(tether_force)
viscous_force_jit = njit(cache=True)(viscous_force)
