"""Half-space influence coefficients of square cells (normal pressure: Boussinesq; tangential
traction: Cerruti) and their product by zero-padded FFT.

Composite Boussinesq (docs/model.md section 7; Johnson, Contact Mechanics, 3.2): a pressure
p(x') [Pa] on the surface moves the two bodies apart by

    u(x) = 1 / (pi E_eff) int p(x') / |x - x'| dA'            [m],

1/E_eff = (1 - nu_1^2)/E_1 + (1 - nu_2^2)/E_2. With p constant on square cells of side h
and u collocated at the cell centres, u_i = sum_j K(i - j) p_j, where (Love 1929)

    K(s, t) = D(s, t) / (pi E_eff),   D = H(s+, t+) - H(s-, t+) - H(s+, t-) + H(s-, t-),
    H(s, t) = s asinh(t / |s|) + t asinh(s / |t|)              (0 where s or t = 0),

s+- = s h +- h/2, t+- = t h +- h/2 the cell's corners relative to the collocation point
(H is an antiderivative of 1/sqrt(s^2 + t^2) in s and t; the terms of s or t alone that
ln(t + r) would add cancel in the double difference). At a cell's own centre
D = 4 h ln(1 + sqrt 2).

Tangential traction q(x') [Pa] along +x on the half-space (Cerruti; sliding.py) moves its
surface into the body (opening the gap; -u_z in the FE's z-up frame) by

    u_q(x) = beta / (pi E*) int q(x') (x - x') / |x - x'|^2 dA',

beta = (1 - 2 nu) / (2 (1 - nu)) for a rigid slider on the half-space (E', nu), E* =
E' / (1 - nu^2): the surface sinks ahead of the traction and rises behind it. Per cell:
C(s, t) = beta / (pi E*) times the double difference of
G(s, t) = t ln(s^2 + t^2) / 2 - t + s atan(t / s) over the corners (d^2 G / ds dt =
s / (s^2 + t^2)), odd in s, 0 at the cell's own centre.

The product is a linear (non-periodic) convolution: the kernel on offsets -(n-1)..n-1 is
wrapped into a grid of at least 2n - 1 per axis, where the circular convolution of the
zero-padded pressure equals the linear one (DC-FFT: Liu, Wang & Liu, Wear 243, 2000).
The row transforms skip the padding rows that are zero on input and unread on output.
"""
from __future__ import annotations

import math

import numpy as np
import scipy.fft as sfft

WORKERS = -1          # scipy.fft threads: all cores


def corner_antiderivative(s, t):
    """H(s, t) [m] = s asinh(t/|s|) + t asinh(s/|t|), 0 terms where s or t vanish."""
    s, t = np.broadcast_arrays(np.asarray(s, float), np.asarray(t, float))
    abs_s, abs_t = np.abs(s), np.abs(t)
    one = np.where(abs_s > 0, s * np.arcsinh(t / np.where(abs_s > 0, abs_s, 1.0)), 0.0)
    two = np.where(abs_t > 0, t * np.arcsinh(s / np.where(abs_t > 0, abs_t, 1.0)), 0.0)
    return one + two


def love_kernel(n1, n2, h, e_eff):
    """K [m/Pa] on offsets (0..n1-1, 0..n2-1) (even in both): displacement at a cell centre
    (i h, j h) away from a cell of side h [m] under unit pressure."""
    c1 = (np.arange(n1 + 1) - 0.5) * h
    c2 = (np.arange(n2 + 1) - 0.5) * h
    hh = corner_antiderivative(c1[:, None], c2[None, :])
    d = hh[1:, 1:] - hh[:-1, 1:] - hh[1:, :-1] + hh[:-1, :-1]
    return d / (math.pi * e_eff)


def cerruti_antiderivative(s, t):
    """G(s, t) [m] = t ln(s^2 + t^2) / 2 - t + s atan(t / s): d^2 G / ds dt = s / (s^2 + t^2)
    (0 terms where s or t vanish, their limits)."""
    s, t = np.broadcast_arrays(np.asarray(s, float), np.asarray(t, float))
    r2 = s * s + t * t
    log = np.where(t != 0, 0.5 * t * np.log(np.where(r2 > 0, r2, 1.0)), 0.0)
    atan = np.where(s != 0, s * np.arctan(t / np.where(s != 0, s, 1.0)), 0.0)
    return log - t + atan


def cerruti_kernel(n1, n2, h, e_star, beta):
    """C [m/Pa] on offsets (0..n1-1, 0..n2-1) (odd in the first, even in the second): the
    normal displacement (positive into the body, opening the gap) at a cell centre (i h, j h)
    from a cell of side h [m] under unit tangential traction along +x,
        beta / (pi E*) int int s / (s^2 + t^2) ds dt,   s = x - x', t = y - y',
    the double difference of cerruti_antiderivative over the cell's corners (Cerruti;
    beta the Dundurs constant of a rigid slider, sliding.py)."""
    c1 = (np.arange(n1 + 1) - 0.5) * h
    c2 = (np.arange(n2 + 1) - 0.5) * h
    gg = cerruti_antiderivative(c1[:, None], c2[None, :])
    d = gg[1:, 1:] - gg[:-1, 1:] - gg[1:, :-1] + gg[:-1, :-1]
    return beta * d / (math.pi * e_star)


class Convolution:
    """u = K * p on an (n1, n2) grid: the linear convolution with a kernel given on the
    offsets (0..n1-1, 0..n2-1), extended to negative offsets evenly in both axes, or oddly
    in the first (``odd_x``), by the zero-padded FFT (module docstring)."""

    def __init__(self, quad, odd_x=False):
        self.n1, self.n2 = quad.shape
        self.m1 = sfft.next_fast_len(2 * self.n1 - 1, True)
        self.m2 = sfft.next_fast_len(2 * self.n2 - 1, True)
        full = np.zeros((self.m1, self.m2))
        i = np.r_[np.arange(self.n1), -np.arange(1, self.n1)]
        j = np.r_[np.arange(self.n2), -np.arange(1, self.n2)]
        sign = np.sign(i) if odd_x else np.ones(len(i))
        full[np.ix_(i % self.m1, j % self.m2)] = (sign[:, None] * quad[np.abs(i)][:, np.abs(j)])
        self.k_hat = sfft.rfft2(full, workers=WORKERS)
        self.products = 0

    def apply(self, p):
        """Displacements [m] at every cell centre for cell loads p (n1, n2) [Pa]."""
        self.products += 1
        a = sfft.rfft(p, n=self.m2, axis=1, workers=WORKERS)        # n1 rows only
        a = sfft.fft(a, n=self.m1, axis=0, workers=WORKERS)
        a *= self.k_hat
        a = sfft.ifft(a, axis=0, workers=WORKERS, overwrite_x=True)[:self.n1]
        return sfft.irfft(a, n=self.m2, axis=1, workers=WORKERS)[:, :self.n2]


class Influence(Convolution):
    """u = K * p on an (n1, n2) grid of square cells of side h [m], composite modulus e_eff [Pa]."""

    def __init__(self, n1, n2, h, e_eff):
        self.h, self.e_eff = float(h), float(e_eff)
        super().__init__(love_kernel(int(n1), int(n2), self.h, self.e_eff))


class CerrutiInfluence(Convolution):
    """u_q = C * q: the normal displacement [m] (opening the gap) at every cell centre of an
    (n1, n2) grid of cells of side h [m] under cell tractions q [Pa] along +x on the
    half-space (E* [Pa], Dundurs beta; cerruti_kernel)."""

    def __init__(self, n1, n2, h, e_star, beta):
        self.h, self.e_star, self.beta = float(h), float(e_star), float(beta)
        super().__init__(cerruti_kernel(int(n1), int(n2), self.h, self.e_star, self.beta),
                         odd_x=True)


class WithCapCompliance:
    """K' p = K p + c_b A sum_{j on cap k} p_j on every cell of cap k: each cap adds the
    compliance c_b [m/N] of an elastic body standing proud of the half-space, in series
    with it, under its own force (dem_ref.influence.cap_compliance; docs/bem.md). K' is
    symmetric positive definite like K, so the constrained CG applies unchanged."""

    def __init__(self, op, owner, area, compliance):
        self.op, self.area, self.c_b = op, float(area), float(compliance)
        self.on_cap = owner >= 0
        self.owner = owner[self.on_cap]
        self.n_caps = int(owner.max()) + 1 if self.on_cap.any() else 0

    def __getattr__(self, name):
        return getattr(self.op, name)

    def apply(self, p):
        u = self.op.apply(p)
        force = np.bincount(self.owner, weights=p[self.on_cap], minlength=self.n_caps) * self.area
        u[self.on_cap] += self.c_b * force[self.owner]
        return u
