"""The FE's UFL friction law and the reductions' numpy law are one rule (docs/model.md sections
2 and 4): on the same pressures, including P_crit itself and its float neighbours, the
UFL expression (continuum.fe.friction.mu_pointwise, sharp and smoothed) interpolated at
P1 nodes equals dem_ref.coating's values to round-off."""
import numpy as np
import pytest

from dem_ref.coating import friction_coefficient, friction_coefficient_jit, mu_pointwise_values

P_CRIT, MU_LOW, MU_HIGH = 2e9, 0.004, 0.3


def pressures():
    """Pressures [Pa] either side of P_crit, P_crit itself and its neighbouring floats."""
    return np.concatenate([np.linspace(0.0, 4e9, 41),
                           [np.nextafter(P_CRIT, 0.0), P_CRIT, np.nextafter(P_CRIT, 1e10)]])


def ufl_mu_at(p, smoothing):
    """mu_pointwise(p) interpolated into P1 on an interval mesh whose nodal p values are ``p``."""
    from dolfinx import fem, mesh
    from mpi4py import MPI

    from continuum.fe import compat
    from continuum.fe.friction import mu_pointwise
    msh = mesh.create_interval(MPI.COMM_SELF, len(p) - 1, [0.0, 1.0])
    V = compat.scalar_space(msh, "Lagrange", 1)
    x = V.tabulate_dof_coordinates()[:, 0]
    order = np.argsort(np.argsort(x))        # node i at x = i / (n - 1) carries p[i]
    ph = fem.Function(V)
    ph.x.array[:] = p[order]
    mu = fem.Function(V)
    compat.interpolate_expression(mu, mu_pointwise(ph, MU_LOW, MU_HIGH, P_CRIT, smoothing))
    return mu.x.array[np.argsort(order)]


@pytest.mark.parametrize("smoothing", [0.0, 0.05])
def test_fe_rule_equals_the_reductions_rule(smoothing):
    p = pressures()
    ours = mu_pointwise_values(p, MU_LOW, MU_HIGH, P_CRIT, smoothing)
    np.testing.assert_allclose(ufl_mu_at(p, smoothing), ours, rtol=1e-12, atol=1e-15)


def test_sharp_rule_is_the_per_bump_switch():
    """The sharp pointwise rule, the per-bump law and its numba twin switch at the same
    pressure: mu_low below P_crit, mu_high from P_crit on (docs/model.md section 2)."""
    p = pressures()
    per_bump = friction_coefficient(p, MU_LOW, MU_HIGH, P_CRIT)
    assert np.array_equal(per_bump, mu_pointwise_values(p, MU_LOW, MU_HIGH, P_CRIT, 0.0))
    assert np.array_equal(per_bump, [friction_coefficient_jit(v, MU_LOW, MU_HIGH, P_CRIT) for v in p])
    assert per_bump[-3] == MU_LOW and per_bump[-2] == MU_HIGH and per_bump[-1] == MU_HIGH
