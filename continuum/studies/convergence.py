"""Refinement analysis: observed order, Richardson extrapolation, grid convergence index.

For a quantity f_1, f_2, f_3 on three meshes refined by a constant ratio r (f_1 the
finest; here r = 2, the mesher halves every size per level), with f = f_0 + C h^p
(Roache 1994; Celik et al., J. Fluids Eng. 130, 078001, 2008):

    p     = ln((f_3 - f_2) / (f_2 - f_1)) / ln r                     observed order
    f_ext = f_1 + (f_1 - f_2) / (r^p - 1)                          Richardson extrapolation
    GCI   = F_s |(f_2 - f_1) / f_1| / (r^p - 1),  F_s = 1.25       fine-grid convergence index

Convergence is monotone when (f_3 - f_2) and (f_2 - f_1) share their sign; otherwise it
is oscillatory and no order is defined (the spread of the three values is reported
as the uncertainty instead). fit_slope fits log|e| against log h by least squares.
"""
from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

SAFETY = 1.25        # F_s for three-grid studies (Roache)


@dataclass
class Convergence:
    """The refinement verdict for one quantity over the three finest levels."""
    values: list            # every level, coarse to fine
    order: float            # observed p (nan when not monotone)
    extrapolated: float     # Richardson f_ext (the finest value when not monotone)
    gci: float              # relative uncertainty of the finest value
    kind: str               # "monotone" | "oscillatory" | "converged" | "too few levels"


def observed_order(f_coarse: float, f_mid: float, f_fine: float, ratio: float = 2.0) -> float:
    """p from three values on meshes refined by ``ratio`` (nan unless monotone)."""
    e32, e21 = f_coarse - f_mid, f_mid - f_fine
    if e21 == 0.0 or e32 == 0.0 or (e32 > 0) != (e21 > 0):
        return math.nan
    return math.log(e32 / e21) / math.log(ratio)


def richardson(f_mid: float, f_fine: float, order: float, ratio: float = 2.0) -> float:
    """f_ext = f_1 + (f_1 - f_2) / (r^p - 1)."""
    return f_fine + (f_fine - f_mid) / (ratio ** order - 1.0)


def gci(f_mid: float, f_fine: float, order: float, ratio: float = 2.0, safety: float = SAFETY) -> float:
    """Fine-grid convergence index (relative): F_s |(f_2 - f_1)/f_1| / (r^p - 1)."""
    return safety * abs((f_mid - f_fine) / f_fine) / (ratio ** order - 1.0)


def analyse(values: Iterable[float], ratio: float = 2.0, rtol: float = 1e-12) -> Convergence:
    """Convergence of ``values`` (coarse to fine) from its three finest levels."""
    v = [float(x) for x in values]
    if len(v) < 3:
        return Convergence(v, math.nan, v[-1] if v else math.nan, math.nan, "too few levels")
    f3, f2, f1 = v[-3:]
    scale = max(abs(f1), abs(f2), abs(f3), 1e-300)
    if abs(f2 - f1) <= rtol * scale and abs(f3 - f2) <= rtol * scale:
        return Convergence(v, math.nan, f1, 0.0, "converged")
    p = observed_order(f3, f2, f1, ratio)
    if math.isnan(p):
        spread = (max(f1, f2, f3) - min(f1, f2, f3)) / abs(f1) if f1 else math.inf
        return Convergence(v, p, f1, SAFETY * spread, "oscillatory")
    return Convergence(v, p, richardson(f2, f1, p, ratio), gci(f2, f1, p, ratio), "monotone")


def fit_slope(h: ArrayLike, err: ArrayLike) -> float:
    """Least-squares slope of log|err| against log h (the convergence order)."""
    h, err = np.asarray(h, float), np.abs(np.asarray(err, float))
    keep = err > 0
    return float(np.polyfit(np.log(h[keep]), np.log(err[keep]), 1)[0]) if keep.sum() >= 2 else math.nan
