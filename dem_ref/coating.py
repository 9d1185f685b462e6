"""The coating's pressure-switched friction coefficient (MODEL.md section 2)."""
import numpy as np
from numba import njit


def friction_coefficient(p_max, mu_low, mu_high, p_crit):
    """mu(P_max) = mu_low if P_max < P_crit else mu_high; reversible (no memory)."""
    return np.where(p_max < p_crit, mu_low, mu_high)


@njit(cache=True)
def friction_coefficient_jit(p_max, mu_low, mu_high, p_crit):
    """Scalar twin of friction_coefficient for the numba kernels."""
    return mu_low if p_max < p_crit else mu_high
