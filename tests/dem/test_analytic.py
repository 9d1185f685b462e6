"""Closed forms of docs/model.md section 3 against direct numerical integration of the contact."""
import math

import numpy as np
import pytest
from scipy.integrate import trapezoid

from dem_ref.analytic import SeriesModel
from dem_ref.hertz import critical_force

N_A, RS, KH, E_EFF, R_EFF = 1.28e11, 5e-3, 1.64e8, 5.49e10, 4.995e-6


def _integrated_load(model, w0, n=20001):
    """F_N = sum over the contact of f(w(r)) n_A 2 pi r dr, with f from w = f/K_z + (f/k_H)^(2/3)."""
    r = np.linspace(0, math.sqrt(2 * RS * w0), n)
    w = np.maximum(w0 - r ** 2 / (2 * RS), 0.0)
    f = np.empty_like(w)
    for i, wi in enumerate(w):           # invert the series compliance by bisection
        lo, hi = 0.0, min(model.k_z * wi, model.k_h * max(wi, 0) ** 1.5) + 1e-30
        for _ in range(100):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if model.approach(mid) < wi else (lo, mid)
        f[i] = 0.5 * (lo + hi)
    return trapezoid(f * N_A * 2 * math.pi * r, r)


@pytest.mark.parametrize("k_z", [1e3, 1.1e5, 1e8])
def test_series_closed_form_equals_integral(k_z):
    m = SeriesModel(N_A, RS, k_z, KH, E_EFF, R_EFF)
    f_max = 2e-4
    assert m.load(f_max) == pytest.approx(_integrated_load(m, m.approach(f_max)), rel=1e-4)
    f_n = m.load(f_max)
    assert m.central_force(f_n) == pytest.approx(f_max, rel=1e-12)


def test_limits_are_the_series_model_at_extreme_stiffness():
    soft = SeriesModel(N_A, RS, 1e-2, KH, E_EFF, R_EFF)
    stiff = SeriesModel(N_A, RS, 1e14, KH, E_EFF, R_EFF)
    f = np.array([1e-3, 1e-1])
    np.testing.assert_allclose(soft.n_contacts(f), soft.spring_n_contacts(f), rtol=1e-3)
    np.testing.assert_allclose(stiff.n_contacts(f), stiff.overlap_n_contacts(f), rtol=1e-3)
    p = 2e9
    assert soft.transition_load(p) == pytest.approx(soft.spring_transition(p), rel=1e-3)
    assert stiff.transition_load(p) == pytest.approx(stiff.overlap_transition(p), rel=1e-3)
    # series F_trans is the sum of the two limits' (docs/model.md section 3)
    mid = SeriesModel(N_A, RS, 1.1e5, KH, E_EFF, R_EFF)
    assert mid.transition_load(p) == pytest.approx(mid.spring_transition(p) + mid.overlap_transition(p), rel=1e-12)


def test_transition_scaling_exponents():
    """F_trans ∝ P_crit^6 (S) and P_crit^5 (O), at fixed R."""
    soft = SeriesModel(N_A, RS, 1e2, KH, E_EFF, R_EFF)
    stiff = SeriesModel(N_A, RS, 1e14, KH, E_EFF, R_EFF)
    for m, expo in ((soft, 6), (stiff, 5)):
        ratio = m.transition_load(4e9) / m.transition_load(2e9)
        assert math.log2(ratio) == pytest.approx(expo, abs=0.01)
    assert critical_force(2e9, E_EFF, R_EFF) > 0
