"""The linear algebra of one Newton step of the half-space reduction (dem_ref/halfspace.py).

On the active set A (the bumps in contact) the Newton step x [m] on the local Hertz
overlaps solves, with the approach increment dZ [m] bordered by the load row,

    x + (K + C M) F' x = r0 + w dZ,        (S w) . y = err   (y = S x),

F' = S^2 = df/ddelta = 2 E_eff a [N/m] (hertz.normal_stiffness), K [m/N] the Boussinesq
lattice kernel (symmetric positive definite), C [m/N] the Cerruti kernel (beta_c dx/r^2,
antisymmetric, zero for identical materials), M = diag(mu) the friction coefficients,
w = -n_z [-] the approach's share of each rigid interference, err [N] the load residual.
With y = S x it becomes the symmetric positive definite system (I + S K S) y = S r0 +
dZ S w - S C M S y; the Cerruti part is moved to the right-hand side and iterated
(defect correction, ``newton_step``), each pass a conjugate-gradient solve projected on
the load row (Polonsky & Keer). Products with K and C are lattice FFT convolutions
(influence.LatticeGrid), cost ~ M log M per product; the vector work of each CG
iteration is one compiled pass (hs_loops.py).
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .hs_loops import cg_start, cg_update, load_row_start, newton_x, residual, scatter_scaled

if TYPE_CHECKING:
    from .influence import LatticeGrid

MAX_CG = 500
MAX_DEFECT = 40       # Cerruti defect-correction passes of one Newton step


class NotPositiveDefinite(RuntimeError):
    """The Newton matrix lost positive definiteness: the point-load coupling is out of range."""


def grid_cg(grid: LatticeGrid, s: np.ndarray, b: np.ndarray, tol: float, c: np.ndarray | None = None,
            e: float = 0.0, y0: np.ndarray | None = None, res0: np.ndarray | None = None,
            maxit: int = MAX_CG) -> tuple[np.ndarray, float, int, np.ndarray]:
    """min 1/2 y.op(y) - b.y subject to c.y = e (c None: unconstrained), op(y) = y + s K(s y)
    with K the lattice convolution of ``grid`` (influence.LatticeGrid), SPD.

    Conjugate gradients in the null space of c (Polonsky & Keer's load constraint),
    started from y0 (projected on c.y = e; res0: b - op(y0) if known, y0 then on c.y = e
    already) or from the minimum-norm feasible point; stops at |projected residual| <=
    tol |b|. Returns (y, lam, iterations, b - op(y)) with op(y) = b + lam c (lam = 0
    without c); the last by the recurrence, no product. Each iteration is one product
    (grid.transform) and one compiled pass (hs_loops.cg_update).
    """
    flat, sites = grid.flat, grid.sites
    cc = float(c.dot(c)) if c is not None else 0.0
    if c is None or not cc > 0.0:
        c = np.zeros_like(b)
    if y0 is None:
        y = c * (e / cc) if cc > 0.0 else np.zeros_like(b)
    elif res0 is not None:
        y = y0.copy()
    else:
        y = y0 + c * ((e - float(c.dot(y0))) / cc) if cc > 0.0 else y0.copy()
    if res0 is not None:                         # the unprojected residual
        ru = res0
    elif cc > 0.0 or y0 is not None:
        scatter_scaled(s, y, flat, sites)
        ru = residual(grid.transform(grid.k_hat), flat, s, y, b)
    else:
        ru = b.copy()
    r, p, rr, bb = cg_start(s, ru, c, cc, b, flat, sites)
    stop = tol * tol * bb
    product, spec = grid.transform, grid.k_hat
    it = 0
    for it in range(maxit):
        if rr <= stop:
            break
        rr, pap = cg_update(product(spec), flat, s, p, y, ru, r, c, cc, rr, sites)
        if pap <= 0.0:
            raise NotPositiveDefinite(
                "half-space Newton matrix not positive definite: the microcontacts are too "
                "large for the point-load coupling (a > p/2.4, docs/halfspace.md)")
    lam = -float(c.dot(ru)) / cc if cc > 0.0 else 0.0
    return y, lam, it, ru


def newton_step(grid: LatticeGrid, s: np.ndarray, r0: np.ndarray, w: np.ndarray | None, err: float, tol: float,
                mu: np.ndarray | None = None, f: np.ndarray | None = None,
                kf: np.ndarray | None = None) -> tuple[float, np.ndarray, int]:
    """The bordered Newton step of the module doc on one active set.

    grid: influence.LatticeGrid of the active bumps; s [sqrt(N/m)] = sqrt(F'); r0 [m];
    w [-] (None: dZ = 0, no load row); err [N]; tol: relative CG tolerance, also the
    relative change of y that ends the Cerruti defect correction; mu: friction
    coefficients for the Cerruti term (None or a grid without Cerruti: none); f [N], kf
    [m]: the active bumps' forces and their product K f on ``grid``, if both known: the CG
    then starts on the load row from y = beta f / S (S y = beta f, so op(y) needs no
    product) instead of the minimum-norm point (hs_loops.load_row_start). Returns (dZ [m],
    x [m], CG iterations). Raises NotPositiveDefinite, or RuntimeError when the defect
    correction does not contract (Cerruti term too large).
    """
    y0 = res0 = None
    c: np.ndarray | None
    if w is not None and f is not None and kf is not None:
        c, b0, y0, res0, started = load_row_start(s, r0, w, f, kf, err)
        if not started:
            y0 = res0 = None
    else:
        c, b0 = (None if w is None else s * w), s * r0
    y, dz, its, ru = grid_cg(grid, s, b0, tol, c, err, y0, res0)
    cerruti = mu is not None and grid.c_hat is not None
    if cerruti:
        prev = np.inf
        for _k in range(MAX_DEFECT):
            b = b0 - s * grid.apply_cerruti(mu * s * y)
            y_new, dz, n, _ru = grid_cg(grid, s, b, tol, c, err, y0=y)
            its += n
            change = float(np.linalg.norm(y_new - y))
            y = y_new
            if change <= tol * max(float(np.linalg.norm(y)), 1e-300):
                break
            if change >= prev:
                raise RuntimeError("half-space Cerruti defect correction does not contract "
                                   f"(change {change:.3g} after {prev:.3g})")
            prev = change
        else:
            raise RuntimeError(f"half-space Cerruti defect correction did not reach {tol:.1e} "
                               f"in {MAX_DEFECT} passes")
    if not cerruti:         # op(y) = y + s K(s y) = b0 - ru: K(s y) without its product
        x, ok = newton_x(r0, np.zeros_like(r0) if w is None else w, dz, b0, ru, y, s)
        if ok:
            return dz, x, its
    sy = s * y
    u = grid.apply(sy)
    if cerruti:
        u = u + grid.apply_cerruti(mu * sy)
    return dz, r0 + (0.0 if w is None else dz * w) - u, its
