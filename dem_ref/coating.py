"""The coating's pressure-switched friction coefficient (docs/model.md section 2)."""
import numpy as np
from numba import njit


def switched(p_max, p_crit):
    """The coating's switch (docs/model.md section 2): True where P_max >= P_crit [Pa], so the
    contact carries mu_high; reversible (no memory). Arrays or scalars. Any quantity that
    grows monotonically with P_max may stand for it with its own threshold (a bump force
    against f_crit, the force at which the Hertz P_max reaches P_crit)."""
    return np.asarray(p_max) >= p_crit


@njit(cache=True)
def switched_jit(p_max, p_crit):
    """Scalar twin of switched for the numba kernels."""
    return p_max >= p_crit


def friction_coefficient(p_max, mu_low, mu_high, p_crit):
    """mu(P_max) = mu_high where switched(P_max, P_crit), else mu_low."""
    return np.where(switched(p_max, p_crit), mu_high, mu_low)


def mu_pointwise_values(p, mu_low, mu_high, p_crit, smoothing):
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


@njit(cache=True)
def friction_coefficient_jit(p_max, mu_low, mu_high, p_crit):
    """Scalar twin of friction_coefficient for the numba kernels."""
    return mu_high if switched_jit(p_max, p_crit) else mu_low


def cof_per_bump(force, p_max, mu_low, mu_high, p_crit):
    """Macroscopic COF in full sliding under the per-bump rule (docs/model.md section 2):
    sum_i mu(P_max,i) f_i / sum_i f_i, each microcontact switched whole on its peak pressure."""
    f = np.asarray(force, dtype=float)
    return float(np.sum(friction_coefficient(np.asarray(p_max), mu_low, mu_high, p_crit) * f) / np.sum(f))


def cof_pointwise_hertz(force, p_max, mu_low, mu_high, p_crit):
    """Macroscopic COF in full sliding when mu switches on the local pressure of Hertz
    microcontacts (docs/model.md section 2, "Pointwise"): the load of contact i carried where
    p > P_crit, over r < r_c with 1 - r_c^2/a^2 = (P_crit/P_max,i)^2, is
    f_i (1 - (P_crit/P_max,i)^3) for P_max,i > P_crit, so
        COF = mu_low + (mu_high - mu_low) sum_i f_i [1 - (P_crit/P_max,i)^3]_+ / sum_i f_i."""
    f = np.asarray(force, dtype=float)
    p = np.asarray(p_max, dtype=float)
    share = np.where(p > p_crit, 1.0 - (p_crit / np.where(p > 0, p, 1.0)) ** 3, 0.0)
    return float(mu_low + (mu_high - mu_low) * np.sum(f * share) / np.sum(f))
