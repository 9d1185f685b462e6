"""The coating's pressure-switched friction coefficient (docs/model.md section 2) under its two
rules ([coating] friction_rule, docs/dem.md "Friction rules").

- ``per_bump`` (the paper's): a whole microcontact slides at mu_high once its peak pressure
  reaches P_crit, mu = mu_high where P_max >= P_crit, else mu_low.
- ``pointwise`` (the default): the coating fails where the local pressure exceeds P_crit,
  so only that part of a contact slides at mu_high. A Hertz microcontact,
  p(r) = P_max sqrt(1 - r^2/a^2), carries the share

      s = [1 - (P_crit / P_max)^3]_+

  of its load f where p > P_crit (load_share_above), so its tangential force in full
  sliding is mu f with mu = mu_low + (mu_high - mu_low) s: continuous in the load, mu_low
  up to P_crit. The reductions apply it so, with the sharp step; the continuum applies
  mu(p) to its local pressure field (mu_pointwise_values, optionally smoothed).

Below P_crit (every contact superlubric) both rules give mu_low, so F_trans does not
depend on the rule.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, overload

import numpy as np
from numba import njit
from numba.extending import register_jitable
from numpy.typing import ArrayLike

from .arrays import Floats

if TYPE_CHECKING:
    from .params import Coating

RULES = ("pointwise", "per_bump")
DEFAULT_RULE = "pointwise"


@overload
def switched(p_max: np.ndarray, p_crit: float | np.ndarray) -> np.ndarray: ...
@overload
def switched(p_max: float, p_crit: float) -> np.bool_: ...
@overload
def switched(p_max: ArrayLike, p_crit: ArrayLike) -> np.ndarray | np.bool_: ...
def switched(p_max: ArrayLike, p_crit: ArrayLike) -> np.ndarray | np.bool_:
    """The coating's switch (docs/model.md section 2): True where P_max >= P_crit [Pa], so the
    contact carries mu_high; reversible (no memory). Arrays or scalars (a numpy bool for
    scalars). Any quantity that grows monotonically with P_max may stand for it with its own
    threshold (a bump force against f_crit, the force at which the Hertz P_max reaches P_crit)."""
    return np.asarray(p_max) >= p_crit


@njit(cache=True)
def switched_jit(p_max: float, p_crit: float) -> bool:
    """Scalar twin of switched for the numba kernels."""
    return p_max >= p_crit


def friction_coefficient(p_max: ArrayLike, mu_low: float, mu_high: float, p_crit: float) -> np.ndarray:
    """mu(P_max) = mu_high where switched(P_max, P_crit), else mu_low (an array, 0-d for a scalar)."""
    return np.where(switched(p_max, p_crit), mu_high, mu_low)


@njit(cache=True)
def friction_coefficient_jit(p_max: float, mu_low: float, mu_high: float, p_crit: float) -> float:
    """Scalar twin of friction_coefficient for the numba kernels."""
    return mu_high if switched_jit(p_max, p_crit) else mu_low


@register_jitable
def load_share_above(ratio: Floats) -> Floats:
    """The share [-] of a Hertz microcontact's load carried where its pressure exceeds
    P_crit, from ratio = P_max / P_crit: the pressure p = P_max sqrt(1 - r^2/a^2) exceeds
    P_crit inside r_c^2 = a^2 (1 - (P_crit/P_max)^2), which carries 1 - (P_crit/P_max)^3
    of the load,
        s = [1 - (P_crit / P_max)^3]_+ = [1 - f_crit / f]_+
    (f ~ P_max^3, so ratio = (f / f_crit)^(1/3) from forces). Scalars (also in numba) or arrays."""
    return 1.0 - 1.0 / np.maximum(ratio, 1.0) ** 3


@register_jitable
def pointwise_mu(ratio: Floats, mu_low: float, mu_high: float) -> Floats:
    """A Hertz microcontact's coefficient [-] in full sliding under the pointwise rule, from
    ratio = P_max / P_crit: mu = mu_low + (mu_high - mu_low) load_share_above(ratio)."""
    return mu_low + (mu_high - mu_low) * load_share_above(ratio)


def contact_mu(p_max: ArrayLike, coating: Coating, rule: str | None = None) -> np.ndarray:
    """Each contact's friction coefficient [-] in full sliding under ``rule`` (default:
    coating.friction_rule) from its peak pressure P_max [Pa]: per_bump, mu_high where
    P_max >= P_crit, else mu_low; pointwise, mu_low + (mu_high - mu_low) load_share_above."""
    rule = rule or coating.friction_rule
    p = np.asarray(p_max, dtype=float)
    if rule == "pointwise":
        return pointwise_mu(p / coating.p_crit, coating.mu_low, coating.mu_high)
    return friction_coefficient(p, coating.mu_low, coating.mu_high, coating.p_crit)


@register_jitable
def pointwise_mu_of_force(f: float, f_crit: float, mu_low: float, mu_high: float) -> float:
    """pointwise_mu of a Hertz microcontact from its force f [N] and the force f_crit [N] at
    which its P_max reaches P_crit, without the cube roots: load_share_above = 1 - f_crit / f
    (f ~ P_max^3). For the numba kernels' inner loops."""
    share = 1.0 - f_crit / f if f > f_crit else 0.0
    return mu_low + (mu_high - mu_low) * share


def mu_pointwise_values(p: ArrayLike, mu_low: float, mu_high: float, p_crit: float,
                        smoothing: float) -> np.ndarray:
    """mu(p) of the continuum's pointwise rule (docs/model.md section 4) on an array of local
    pressures p [Pa]: the smoothed step
        mu(p) = mu_low + (mu_high - mu_low) (1 + tanh((p - p_crit) / w)) / 2,  w = smoothing p_crit,
    the sharp step (mu_low below p_crit) for smoothing 0; the numpy twin of the FE's UFL
    continuum/fe/friction.mu_pointwise."""
    p = np.asarray(p, dtype=float)
    if smoothing <= 0.0:
        return friction_coefficient(p, mu_low, mu_high, p_crit)
    w = smoothing * p_crit
    return mu_low + (mu_high - mu_low) * 0.5 * (1.0 + np.tanh((p - p_crit) / w))


def cof_per_bump(force: ArrayLike, p_max: ArrayLike, mu_low: float, mu_high: float,
                 p_crit: float) -> float:
    """Macroscopic COF in full sliding under the per-bump rule (docs/model.md section 2):
    sum_i mu(P_max,i) f_i / sum_i f_i, each microcontact switched whole on its peak pressure."""
    f = np.asarray(force, dtype=float)
    return float(np.sum(friction_coefficient(np.asarray(p_max), mu_low, mu_high, p_crit) * f) / np.sum(f))


def cof_pointwise_hertz(force: ArrayLike, p_max: ArrayLike, mu_low: float, mu_high: float,
                        p_crit: float) -> float:
    """Macroscopic COF in full sliding when mu switches on the local pressure of Hertz
    microcontacts (the pointwise rule):
        COF = mu_low + (mu_high - mu_low) sum_i f_i load_share_above(P_max,i) / sum_i f_i."""
    f = np.asarray(force, dtype=float)
    share = load_share_above(np.asarray(p_max, dtype=float) / p_crit)
    return float(mu_low + (mu_high - mu_low) * np.sum(f * share) / np.sum(f))
