"""Elastic coupling of the bumps through the two bodies, and its product as a lattice FFT.

docs/halfspace.md states every choice; docs/model.md section 6 is the physics (elastic bodies
instead of independent springs). Both bodies are elastic half-spaces (small slopes:
the slider's tilt over the contact, a/R_s < 0.02, is neglected here), so a point load on
one bump moves the two surfaces apart at another bump, a distance r away:

- normal load f (Boussinesq, both bodies):      f / (pi E_eff r)
  with 1/E_eff = (1 - nu_b^2)/E_b + (1 - nu_s^2)/E_s (hertz.effective_modulus);
- tangential load q along +x on the substrate, -q on the slider (Cerruti, both bodies):
  beta_c q dx / r^2,  beta_c = [(1 - 2 nu_b)(1 + nu_b)/E_b - (1 - 2 nu_s)(1 + nu_s)/E_s] / (2 pi),
  dx the x-offset from the loaded bump; beta_c = 0 for identical materials (Dundurs beta = 0).
  Cerruti's u_z = (1 - 2 nu)(1 + nu) q x / (2 pi E r^2) (z into the body; Johnson, Contact
  Mechanics eq. 2.19c at z = 0): each surface sinks ahead of the traction it carries and
  rises behind it. Betti's reciprocity with Boussinesq's surface points drawn towards a
  normal load, u_r = -(1 - 2 nu)(1 + nu) P / (2 pi E r), gives the same sign, and so does
  the FE: its pressure centre moves backwards under the substrate's traction (docs/bem.md,
  "Full sliding"). The substrate's sinking ahead opens the gap there, the slider's rising
  behind its own traction (-q) closes it.

A bump's own load is not a point load at its own site: its Hertz overlap (hertz.py, exact
for a smooth half-space, displacement relative to infinity) already holds the whole
displacement its own load causes there. What a cap standing proud of the substrate adds
is the self term ``body_compliance`` [m/N] (default cap_compliance below).

The influence of a lattice offset (i, j) is the same at every site, so the displacements
of all bumps, u_i = sum_j K(ij_i - ij_j) f_j, are a linear convolution on the (i, j) index
grid: zero-padded (to 2n - 1 per axis of the sites' index box, or for a disc of sites to
periods just over four times its radius, LatticeInfluence._grid) and done by real FFTs,
cost ~ M log M on the M padded cells (LatticeGrid.transform).
"""
from __future__ import annotations

import math
import threading
from collections import OrderedDict
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.fft as sfft
from numba import njit

from .arrays import Floats
from .hertz import effective_modulus
from .lattice import cap_height, lattice_of, lattice_offsets, offset_xy

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from .lattice import Bumps
    from .params import DemScene, Material, Pattern

try:        # scipy's own pocketfft kernels: the public functions spend as long again on argument handling per call
    from scipy.fft._pocketfft import pypocketfft as _pocketfft
except ImportError:         # a scipy without that module: its public functions, same numbers
    _pocketfft = None


def rfft2(x: np.ndarray) -> np.ndarray:
    """Real FFT over the last two axes (scipy.fft.rfft2)."""
    return sfft.rfft2(x) if _pocketfft is None else _pocketfft.r2c(x, (-2, -1), True, 0, None, 1)


def boussinesq(r: Floats, e_eff: float) -> Floats:
    """Relative normal displacement [m/N] of two half-spaces a distance r [m] from a unit normal point load."""
    return 1.0 / (math.pi * e_eff * r)


def curvature_kernel(r: Floats, e_eff: float) -> Floats:
    """The curvature [1/(m N)] a unit normal point load a distance r [m] away gives the gap
    between the two bodies: half the surface Laplacian of boussinesq, (1/2) lap(1 / (pi
    E_eff r)) = 1 / (2 pi E_eff r^3). Summed over the neighbours' loads it is the kappa of
    a microcontact's effective radius, 1/R' = 1/R_eff + kappa (hertz.curved_force_factor)."""
    return 1.0 / (2.0 * math.pi * e_eff * r ** 3)


def cerruti_coefficient(e_b: float, nu_b: float, e_s: float, nu_s: float) -> float:
    """beta_c [1/Pa]: relative normal displacement per tangential load q [N] is beta_c q dx / r^2.

    beta_c = [(1 - 2 nu_b)(1 + nu_b)/E_b - (1 - 2 nu_s)(1 + nu_s)/E_s] / (2 pi) [1/Pa];
    the substrate (b) carries +q along x, the slider (s) -q (module doc: the gap opens
    ahead of the substrate's traction, closes ahead of the slider's).
    """
    return ((1 - 2 * nu_b) * (1 + nu_b) / e_b - (1 - 2 * nu_s) * (1 + nu_s) / e_s) / (2 * math.pi)


def dundurs_beta(e_b: float, nu_b: float, e_s: float, nu_s: float) -> float:
    """Dundurs' beta [-] of a substrate (b) under a slider (s), the normal-tangential
    coupling of the two bodies: beta = pi E_eff beta_c (cerruti_coefficient), E_eff the
    composite modulus (hertz.effective_modulus), so that a tangential traction q on the
    substrate opens the gap by beta / (pi E_eff) int q (x - x') / |x - x'|^2 dA'. 0 for
    identical bodies (full sliding leaves the frictionless pressure unchanged),
    dundurs_beta_rigid(nu_b) for a rigid slider."""
    e_eff = effective_modulus(e_b, nu_b, e_s, nu_s)
    return math.pi * e_eff * cerruti_coefficient(e_b, nu_b, e_s, nu_s)


def dundurs_beta_rigid(nu: float) -> float:
    """Dundurs' beta [-] of a rigid body on an elastic one of Poisson's ratio nu,
    beta = (1 - 2 nu) / (2 (1 - nu)) (0.29 at nu = 0.3, 0 at 0.5): the continuum BEM's
    normal-tangential coupling (continuum/bem/sliding.py), u = beta / (pi E*) int q (x - x') / |x - x'|^2 dA',
    E* = E / (1 - nu^2), gap opening ahead of the traction q that the elastic body carries."""
    return (1.0 - 2.0 * nu) / (2.0 * (1.0 - nu))


def cap_compliance(pattern: Pattern, material: Material) -> float:
    """Closed-form self compliance of a bump's cap [m/N]: h / (pi b^2 E_b), b = p/2
    (docs/model.md section 6).

    The cap as a column of its base area carrying the bump's load: the order of the
    compliance the cap adds to the half-space Hertz contact at its apex. It holds while
    the Hertz contact stays inside the cap (a < b) and the cap is low (h < b); with the
    paper's values (R = 5 um, p = 3 um) it is 3.2e-7 m/N, about 1 % of the Hertz
    compliance delta/f of a bump at 1 mN. A single-bump continuum calibration replaces it
    (scene key tethers.body_compliance).
    """
    b = min(0.5 * pattern.pitch, pattern.bump_radius)
    return cap_height(pattern.bump_radius, b) / (math.pi * b * b * material.youngs_modulus)


def body_compliance(scene: DemScene) -> float:
    """The scene's tethers.body_compliance [m/N], with 'auto' resolved to cap_compliance."""
    c = scene.tethers.body_compliance
    return cap_compliance(scene.pattern, scene.material) if c == "auto" else float(c)


# Kernel spectra by kernel parameters, then by index-box shape: the solvers of a sweep's scenes
# that share pitch, orientation, moduli and self compliance share them. The last few parameter
# sets are kept (a design map over a modulus makes a new set per cell). A study's tasks may run
# on threads: the lookup, the move to the end and the eviction happen under one lock.
_SPECTRA: OrderedDict[tuple, dict[tuple, Any]] = OrderedDict()
_SPECTRA_KEEP = 8
_SPECTRA_LOCK = threading.Lock()


class LatticeInfluence:
    """The influence kernels of one scene on lattice offsets, and grids that apply them."""

    def __init__(self, pitch: float, orientation: float, lattice: str, e_eff: float, self_compliance: float,
                 beta_c: float = 0.0, coupling: bool = True) -> None:
        self.pitch, self.orientation, self.lattice = pitch, orientation, lattice
        self._lat = lattice_of(lattice)
        self.e_eff, self.c_self, self.beta_c = e_eff, self_compliance, beta_c
        self.coupling = coupling      # False: only the self term (independent bumps)
        key = (pitch, orientation, lattice, e_eff, self_compliance, beta_c, coupling)
        with _SPECTRA_LOCK:
            self._cache = _SPECTRA.setdefault(key, {})
            _SPECTRA.move_to_end(key)
            while len(_SPECTRA) > _SPECTRA_KEEP:
                _SPECTRA.popitem(last=False)

    def kernel(self, di: ArrayLike, dj: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """(K, C): normal kernel [m/N] and Cerruti kernel [m/N per unit tangential load] at offsets."""
        ij = np.stack(np.broadcast_arrays(di, dj), axis=-1)
        xy = lattice_offsets(ij, self.pitch, self.orientation, self.lattice)
        r = np.hypot(xy[..., 0], xy[..., 1])
        zero = r == 0.0
        rr = np.where(zero, 1.0, r)
        k = np.where(zero, self.c_self, boussinesq(rr, self.e_eff) if self.coupling else 0.0)
        c = np.where(zero, 0.0, self.beta_c * xy[..., 0] / (rr * rr) if self.coupling else 0.0)
        return k, c

    def curvature(self, di: ArrayLike, dj: ArrayLike) -> np.ndarray:
        """The curvature kernel [1/(m N)] at offsets (curvature_kernel; 0 at the site itself
        and without the coupling)."""
        ij = np.stack(np.broadcast_arrays(di, dj), axis=-1)
        r = np.hypot(*np.moveaxis(lattice_offsets(ij, self.pitch, self.orientation, self.lattice), -1, 0))
        zero = r == 0.0
        return np.where(zero, 0.0, curvature_kernel(np.where(zero, 1.0, r), self.e_eff) if self.coupling else 0.0)

    def _spectra(self, mi, mj, shortest):
        """Kernel spectra on the (mi, mj) grid (over mi mj, the inverse transform's
        normalisation): each cell holds the kernels at one offset of its class modulo
        (mi, mj), the shortest one (``shortest``, the disc rule of _grid) or the one in
        [-(m // 2), m - 1 - m // 2] per axis (the box rule)."""
        key = (mi, mj, shortest)
        if key not in self._cache:
            a, b = np.arange(mi), np.arange(mj)
            a, b = np.meshgrid(np.where(a <= mi // 2, a, a - mi), np.where(b <= mj // 2, b, b - mj), indexing="ij")
            if shortest:            # |i a1 + j a2|^2 / p^2 = n0 i^2 + n1 i j + n2 j^2, exact in integers
                n0, n1, n2 = self._lat.norm
                best, length = (a, b), n0 * a * a + n1 * a * b + n2 * b * b
                for k in (-1, 0, 1):
                    for m in (-1, 0, 1):
                        ak, bm = a + k * mi, b + m * mj
                        lk = n0 * ak * ak + n1 * ak * bm + n2 * bm * bm
                        shorter = lk < length
                        best = (np.where(shorter, ak, best[0]), np.where(shorter, bm, best[1]))
                        length = np.minimum(lk, length)
                a, b = best
            pk, pc = self.kernel(a, b)
            pq = self.curvature(a, b)
            norm = 1.0 / (mi * mj)
            self._cache[key] = ((mi, mj), rfft2(pk) * norm, rfft2(pc) * norm if self.beta_c else None,
                                rfft2(pq) * norm)
        return self._cache[key]

    def grid(self, ij: np.ndarray) -> LatticeGrid:
        """A LatticeGrid for the sites with lattice indices ``ij`` (n, 2)."""
        return self._grid(ij[:, 0], ij[:, 1])

    def grid_for(self, bumps: Bumps, sel: np.ndarray) -> LatticeGrid:
        """The grid of the bumps ``sel`` of ``bumps`` (lattice.Bumps): grid(bumps.ij[sel])."""
        return self.grid(bumps.ij[sel])

    def subgrid(self, grid: LatticeGrid, idx: np.ndarray) -> LatticeGrid:
        """The LatticeGrid of the sites ``idx`` of ``grid`` (on their own, smaller index box)."""
        return self._grid(grid.i[idx], grid.j[idx])

    def _grid(self, i, j):
        """The grid of the sites (i, j): zero-padded to (2 n_i - 1, 2 n_j - 1) of their (n_i, n_j)
        index box (the box rule), or, when smaller, to an (m, m) grid whose periods m p all
        exceed 4 rho, rho the sites' largest distance from their centroid (the disc rule: every
        offset between two sites is then the shortest of its class, so the circular
        convolution is the linear one; a disc's index box is 2.31 rho wide on hex, 2 rho on
        square, its padded box 4.62 rho or 4 rho)."""
        i0, j0, ni, nj, rho = index_box(i, j, self._lat.a2x, self._lat.a2y)
        i, j = i - i0, j - j0
        mi, mj = sfft.next_fast_len(2 * ni - 1, True), sfft.next_fast_len(2 * nj - 1, True)
        m = sfft.next_fast_len(max(ni, nj, int(4.0 * rho) + 1), True)
        shape, kh, ch, qh = self._spectra(m, m, True) if m * m < mi * mj else self._spectra(mi, mj, False)
        return LatticeGrid(i, j, shape, kh, ch, qh)


@njit(cache=True)
def index_box(i: np.ndarray, j: np.ndarray, a2x: float, a2y: float) -> tuple[int, int, int, int, float]:
    """(i0, j0, n_i, n_j) of the index box of the sites (i, j), and their largest distance from
    their centroid in pitches (lattice.offset_xy at p = 1, unrotated: distances do not turn;
    a2 = (a2x, a2y) the lattice's second vector, lattice.Lattice)."""
    n = i.size
    i0, j0, i1, j1 = i[0], j[0], i[0], j[0]
    cx = cy = 0.0
    for k in range(n):
        i0, i1, j0, j1 = min(i0, i[k]), max(i1, i[k]), min(j0, j[k]), max(j1, j[k])
        x, y = offset_xy(i[k], j[k], 1.0, 1.0, 0.0, a2x, a2y)
        cx += x
        cy += y
    cx, cy = cx / n, cy / n
    r2 = 0.0
    for k in range(n):
        x, y = offset_xy(i[k], j[k], 1.0, 1.0, 0.0, a2x, a2y)
        r2 = max(r2, (x - cx) ** 2 + (y - cy) ** 2)
    return i0, j0, i1 - i0 + 1, j1 - j0 + 1, np.sqrt(r2)


class LatticeGrid:
    """u_i = sum_j K(ij_i - ij_j) f_j for one set of sites, by zero-padded real FFTs; i, j
    the sites' lattice indices from the corner of their (n_i, n_j) box, ``shape`` the padded
    grid (m_i, m_j), ``k_hat``/``c_hat`` the kernels' spectra on it over m_i m_j.

    The values enter at ``flat`` = i m_j + j of the (n_i, m_j) rows ``buf`` (zero but at the
    sites, which every product overwrites; ``sites`` is buf raveled), and ``transform`` returns the
    product on those rows, raveled, to be read at ``flat`` again (``apply``; the half-space
    solver's compiled loops read and write them directly, hs_loops.py)."""

    def __init__(self, i: np.ndarray, j: np.ndarray, shape: tuple[int, int], k_hat: np.ndarray,
                 c_hat: np.ndarray | None, q_hat: np.ndarray | None = None) -> None:
        self.i, self.j, self.shape, self.k_hat, self.c_hat, self.q_hat = i, j, shape, k_hat, c_hat, q_hat
        self.flat = i * shape[1] + j
        n = int(i.max()) + 1
        self.buf = np.zeros((n, shape[1]))
        self.sites = self.buf.reshape(-1)
        self._hat = np.zeros((shape[0], shape[1] // 2 + 1), dtype=complex)     # rows from n on stay zero
        self._full = np.empty_like(self._hat)
        self._out = np.empty((n, shape[1]))
        self.product = self._out.reshape(-1)
        self._pair: tuple[np.ndarray, np.ndarray] | None = None    # transform_pair's arrays

    def transform(self, spec: np.ndarray) -> np.ndarray:
        """The convolution of the values in ``buf`` with the kernel of spectrum ``spec`` (over
        m_i m_j), raveled like ``sites``: this grid's ``product`` array, overwritten by the
        next transform. As rfft2/irfft2 of the padded grid, but the row transforms of the
        zero rows, and the inverse row transforms of the rows not wanted, are skipped (~1.3x
        faster), into arrays allocated once."""
        full = self._forward()
        full *= spec
        self._inverse(full, self._out)
        return self.product

    def transform_pair(self, spec: np.ndarray, spec2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """transform(spec) of the values in ``buf`` (raveled like ``sites``, overwritten by the
        next transform_pair) and the product with ``spec2`` read at ``flat`` (a new array), from
        one forward transform and two inverses: the second kernel at a fraction of a second
        transform's cost."""
        if self._pair is None:
            self._pair = (np.empty((2,) + self._hat.shape, dtype=complex), np.empty((2,) + self._out.shape))
        full2, out2 = self._pair
        full = self._forward()
        for q, s in enumerate((spec, spec2)):      # contiguous planes: faster than one batched call
            np.multiply(full, s, out=full2[q])
            self._inverse(full2[q], out2[q])
        return out2[0].reshape(-1), out2[1].reshape(-1)[self.flat]

    def _forward(self):
        """The spectrum of ``buf`` on the padded grid, into ``_full`` (the row transforms of
        the zero rows skipped)."""
        n, hat = len(self.buf), self._hat
        if _pocketfft is None:
            hat[:n] = sfft.rfft(self.buf, axis=1)
            self._full[:] = sfft.fft(hat, axis=0)
        else:
            _pocketfft.r2c(self.buf, (1,), True, 0, hat[:n], 1)
            _pocketfft.c2c(hat, (0,), True, 0, self._full, 1)
        return self._full

    def _inverse(self, full, out):
        """The inverse of the spectrum ``full`` (overwritten) on the first n rows only, into ``out``."""
        n = len(self.buf)
        if _pocketfft is None:
            full[:] = sfft.ifft(full, axis=0, norm="forward")
            out[:] = sfft.irfft(full[:n], n=self.shape[1], axis=1, norm="forward")
        else:
            _pocketfft.c2c(full, (0,), False, 0, full, 1)
            _pocketfft.c2r(full[:n], (1,), self.shape[1], False, 0, out, 1)

    def _conv(self, vals, spec):
        self.sites[self.flat] = vals
        return self.transform(spec)[self.flat]

    def apply(self, f: np.ndarray) -> np.ndarray:
        """Normal-load displacements [m] at the sites (n,) of loads f (n,) [N] there."""
        return self._conv(f, self.k_hat)

    def apply_curvature(self, f: np.ndarray) -> np.ndarray:
        """The curvature [1/m] (n,) the loads f (n,) [N] of the other sites give the substrate
        under each site (curvature_kernel)."""
        return self._conv(f, self.q_hat)

    def apply_cerruti(self, q: np.ndarray) -> np.ndarray:
        """Normal displacements [m] (n,) from tangential loads q (n,) [N] along +x on the substrate."""
        return np.zeros(len(self.flat)) if self.c_hat is None else self._conv(q, self.c_hat)


class DenseInfluence:
    """The influence kernels between bumps off any lattice (lattice = "sites", dem_ref/sites.py):
    the same normal, Cerruti and curvature kernels as LatticeInfluence, summed densely on the
    candidate bumps' positions (DenseGrid), at most ``max_sites`` of them ([dem] max_dense:
    each matrix is 8 n^2 bytes; more is refused with BeyondRange)."""

    def __init__(self, e_eff: float, self_compliance: float, beta_c: float = 0.0, coupling: bool = True,
                 max_sites: int = 4000) -> None:
        self.e_eff, self.c_self, self.beta_c, self.coupling = e_eff, self_compliance, beta_c, coupling
        self.max_sites = max_sites

    def grid_for(self, bumps: Bumps, sel: np.ndarray) -> DenseGrid:
        """The DenseGrid of the bumps ``sel`` of ``bumps`` (lattice.Bumps), from their sites."""
        n = len(sel)
        if n > self.max_sites:
            from .errors import BeyondRange
            raise BeyondRange(f"[dem] max_dense = {self.max_sites}: the half-space reduction's dense coupling "
                              f"of sites off any lattice needs {n} candidate bumps here "
                              f"(~{8 * n * n / 1e6:.3g} MB per matrix); raise max_dense or lower the load")
        d = bumps.xy[sel, None, :] - bumps.xy[None, sel, :]
        r = np.hypot(d[..., 0], d[..., 1])
        off = r > 0.0
        rr = np.where(off, r, 1.0)
        k = np.where(off, boussinesq(rr, self.e_eff) if self.coupling else 0.0, 0.0)
        k[np.diag_indices(n)] = self.c_self
        c = np.where(off, self.beta_c * d[..., 0] / (rr * rr), 0.0) if self.beta_c and self.coupling else None
        q = np.where(off, curvature_kernel(rr, self.e_eff), 0.0) if self.coupling else np.zeros((n, n))
        return DenseGrid(k, c, q)

    def subgrid(self, grid: DenseGrid, idx: np.ndarray) -> DenseGrid:
        """The DenseGrid of the sites ``idx`` of ``grid``."""
        sub = np.ix_(idx, idx)
        return DenseGrid(grid.k_hat[sub], None if grid.c_hat is None else grid.c_hat[sub], grid.q_hat[sub])


class DenseGrid:
    """u = K f for one set of bumps by a dense matrix product: LatticeGrid's interface (the
    values at ``flat`` of ``sites``, ``transform(spec)`` the product by the matrix ``spec``:
    ``k_hat``, ``c_hat`` or ``q_hat``, here the matrices themselves)."""

    def __init__(self, k: np.ndarray, c: np.ndarray | None, q: np.ndarray) -> None:
        self.k_hat, self.c_hat, self.q_hat = k, c, q
        n = len(k)
        self.flat = np.arange(n)
        self.sites = np.zeros(n)
        self.product = np.zeros(n)

    def transform(self, spec: np.ndarray) -> np.ndarray:
        """spec @ sites, into this grid's ``product`` (overwritten by the next transform)."""
        return np.dot(spec, self.sites, out=self.product)

    def transform_pair(self, spec: np.ndarray, spec2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(transform(spec), spec2 @ sites as a new array): LatticeGrid.transform_pair."""
        return self.transform(spec), spec2 @ self.sites

    def _conv(self, vals, spec):
        self.sites[:] = vals
        return self.transform(spec).copy()

    def apply(self, f: np.ndarray) -> np.ndarray:
        """Normal-load displacements [m] (n,) of loads f (n,) [N] at the bumps."""
        return self._conv(f, self.k_hat)

    def apply_curvature(self, f: np.ndarray) -> np.ndarray:
        """The curvature [1/m] (n,) the loads f (n,) [N] of the other bumps give the substrate under each."""
        return self._conv(f, self.q_hat)

    def apply_cerruti(self, q: np.ndarray) -> np.ndarray:
        """Normal displacements [m] (n,) from tangential loads q (n,) [N] along +x on the substrate."""
        return np.zeros(len(self.flat)) if self.c_hat is None else self._conv(q, self.c_hat)
