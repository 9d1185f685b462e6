"""The continuum F_trans search (continuum/studies/transition.py) on references it must reproduce.

- On an exact power law P_max = c F^s (the S and O limits are such laws, docs/model.md section 3)
  the log-log interpolation between any bracket is exact, and one secant step from two
  solves lands SEED_SPREAD past P_crit.
- The error bar of P_max: from a refine study (force convergence and Hertz-law check,
  in quadrature), else the bracket's own shape check.
- The reductions' F_trans with the slider fixed over a bump equals the period search of
  ``superlub dem`` (dem_ref.transition, the slider over a bump governs) to the bisection
  tolerances; between two bumps it is larger (the load is shared by two bumps).
"""
import math

import pytest

from continuum.studies.transition import (
    SEED_SPREAD,
    bracket,
    interpolate,
    next_load,
    pmax_error,
    reduction_transition_at,
)

C, S, PC = 2.0e9 / 0.0137 ** 0.17, 0.17, 2.0e9


def _pt(f):
    return dict(normal_load=f, pmax_max=C * f ** S)


def test_interpolation_is_exact_on_a_power_law():
    f_exact = (PC / C) ** (1 / S)
    lo, hi = bracket([_pt(f_exact * k) for k in (0.7, 0.95, 1.02, 1.4)], PC)
    assert lo["normal_load"] == pytest.approx(0.95 * f_exact)
    assert hi["normal_load"] == pytest.approx(1.02 * f_exact)
    f_t, s = interpolate(lo, hi, PC)
    assert f_t == pytest.approx(f_exact, rel=1e-12)
    assert s == pytest.approx(S, rel=1e-12)


def test_secant_step_overshoots_p_crit_by_the_seed_spread():
    f_exact = (PC / C) ** (1 / S)
    pts = [_pt(0.5 * f_exact), _pt(0.6 * f_exact)]
    assert next_load(pts, PC, slope=0.3) == pytest.approx(f_exact * (1 + SEED_SPREAD), rel=1e-12)
    pts = [_pt(1.5 * f_exact), _pt(1.6 * f_exact)]
    assert next_load(pts, PC, slope=0.1) == pytest.approx(f_exact * (1 - SEED_SPREAD), rel=1e-12)
    assert bracket(pts, PC)[0] is None


def test_pmax_error_from_a_refine_study_or_the_brackets_shape_check():
    lo = dict(_pt(0.01), pmax_shape_ratio=1.004)
    hi = dict(_pt(0.011), pmax_shape_ratio=0.997)
    err, parts = pmax_error(lo, hi)
    assert err == pytest.approx(0.004) and "force" not in parts
    err, parts = pmax_error(lo, hi, dict(force=0.0022, law=0.0025))
    assert err == pytest.approx(math.hypot(0.0022, 0.0025)) and parts["shape_at_bracket"] == pytest.approx(0.004)
    hi["pmax_cell_max"] = hi["pmax_max"] * 1.009       # the BEM's largest cell, 0.9 % above
    assert pmax_error(lo, hi)[0] == pytest.approx(0.009)


def test_reduction_transition_at_a_position_matches_the_period_search(scene_factory):
    from dem_ref.quasistatic import QuasiStatic
    from dem_ref.transition import transition_load
    sc = scene_factory(coating=dict(p_crit=2e9))
    qs = QuasiStatic(sc)
    period = transition_load(qs, 1e-5)["value"]
    over = reduction_transition_at(qs, 0.0, 2e9, period)
    between = reduction_transition_at(qs, 0.5 * sc.pattern.pitch, 2e9, period)
    assert over == pytest.approx(period, rel=2e-3)      # bisection tolerances 1e-4 and 1e-3
    assert between > over * (1 + 5e-3)
    assert math.isfinite(between)


def test_refine_errors_read_a_refine_study(tmp_path):
    """force = a third of the most loaded bump's change between levels; law = the largest
    |pmax_moment / pmax - 1| at the finest level over bumps with at least half the top force."""
    import numpy as np

    from continuum.results import write_json
    from continuum.studies.transition import refine_errors
    (tmp_path / "level-1" / "points").mkdir(parents=True)
    np.savez(tmp_path / "level-1" / "points" / "k.npz", force=np.array([10.0, 6.0, 1.0]),
             pmax=np.array([2.0, 1.7, 0.9]), pmax_moment=np.array([2.004, 1.7051, 0.8]))
    write_json(tmp_path / "results.json", dict(
        levels=[0, 1], points=[dict(level=1, arrays="points/k.npz")],
        bump_forces={"0.001": [dict(levels=[0, 1], max_change=0.007, top_change=0.0066)]}))
    e = refine_errors(tmp_path)
    assert e["force"] == pytest.approx(0.0022)
    assert e["law"] == pytest.approx(0.003)          # the 1 N bump (10 %) is left out


def test_law_errors_read_a_converged_field_at_the_bracket_per_position(tmp_path):
    """law_errors: per position, the largest |field / Hertz - 1| over the two bracket solves
    only (a solve outside the bracket is left out); pmax_error takes the nearest position's."""
    from continuum.results import write_json
    from continuum.studies.transition import law_errors
    pts = [dict(_pt(0.010), pmax_shape_ratio=1.0002, pmax_cell_max=1.99e9 * 1.0014),
           dict(_pt(0.011), pmax_shape_ratio=1.0001, pmax_cell_max=2.01e9 * 1.0009),
           dict(_pt(0.013), pmax_shape_ratio=1.05, pmax_cell_max=None)]
    for p, pm in zip(pts, (1.99e9, 2.01e9, 2.05e9)):
        p["pmax_max"] = pm
    write_json(tmp_path / "results.json", dict(positions=[
        dict(slider_x=0.0, bracket=[0.010, 0.011], points=pts),
        dict(slider_x=1.5e-6, error="no bracket", points=pts[:1])]))
    laws = law_errors(tmp_path)
    assert laws == [[0.0, pytest.approx(0.0014)]]
    lo, hi = dict(_pt(0.01), pmax_shape_ratio=1.03), dict(_pt(0.011), pmax_shape_ratio=1.03)
    err, parts = pmax_error(lo, hi, dict(force=0.0022, law_by_position=laws), x=1.4e-6)
    assert err == pytest.approx(math.hypot(0.0022, 0.0014)) and parts["law"] == pytest.approx(0.0014)
