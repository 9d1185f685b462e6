"""The quasi-static solver against the S and O closed forms, symmetry and conservation."""
import numpy as np
import pytest

from dem_ref.hertz import peak_pressure
from dem_ref.quasistatic import QuasiStatic


def _slope(x, y):
    return np.polyfit(np.log(x), np.log(y), 1)[0]


def _sweep(scene, loads):
    qs = QuasiStatic(scene)
    rs = [qs.solve(f) for f in loads]
    return qs, np.array([r.n_contacts for r in rs]), np.array([r.pmax_max for r in rs]), rs


def test_spring_limit_soft_tethers(scene_factory):
    """K_z = 10 N/m: overlap compliance < 0.3% of the spring's; N ∝ F^1/2, P_max ∝ F^1/6."""
    loads = np.geomspace(1e-4, 1e-2, 5)
    sc = scene_factory(tethers={"k_z": "10 N/m", "k_xy": "10 N/m"})
    qs, n, p, _ = _sweep(sc, loads)
    assert _slope(loads, n) == pytest.approx(0.5, abs=0.03)
    assert _slope(loads, p) == pytest.approx(1 / 6, abs=0.03)
    s = qs.series
    np.testing.assert_allclose(n, s.spring_n_contacts(loads), rtol=0.05)
    np.testing.assert_allclose(p, peak_pressure(s.spring_fmax(loads), s.e_eff, s.r_eff), rtol=0.05)


def test_overlap_limit_stiff_tethers(scene_factory):
    """K_z = 1e12 N/m: N ∝ F^2/5, P_max ∝ F^1/5; loads with >= 60 contacts (discreteness)."""
    loads = np.geomspace(1e-2, 1.0, 5)
    sc = scene_factory(tethers={"k_z": "1e12 N/m", "k_xy": "1e12 N/m"})
    qs, n, p, _ = _sweep(sc, loads)
    assert _slope(loads, n) == pytest.approx(0.4, abs=0.03)
    assert _slope(loads, p) == pytest.approx(0.2, abs=0.03)
    s = qs.series
    np.testing.assert_allclose(n, s.overlap_n_contacts(loads), rtol=0.05)
    np.testing.assert_allclose(p, peak_pressure(s.overlap_fmax(loads), s.e_eff, s.r_eff), rtol=0.05)


def test_paper_defaults_follow_the_series_model(scene_factory):
    """Between the limits: the discrete solution and the integrated series model agree."""
    loads = np.array([1e-2, 0.1, 1.0])
    qs, n, p, _ = _sweep(scene_factory(), loads)
    np.testing.assert_allclose(n, qs.series.n_contacts(loads), rtol=0.03)
    np.testing.assert_allclose(p, qs.series.pmax(loads), rtol=0.01)


def test_load_balance_and_force_equilibrium(scene_factory):
    qs = QuasiStatic(scene_factory())
    st = qs.solve_at(0.05, 0.4e-6)
    fz = -np.sum(st["force"] * st["direction"][:, 2])
    assert fz == pytest.approx(0.05, rel=1e-9)
    assert qs.solve(0.05).extra["load_residual"] <= 1e-8
    # each particle: tether force balances its contact force, component by component
    k = np.array([qs.scene.tethers.k_xy, qs.scene.tethers.k_xy, qs.scene.tethers.k_z])
    np.testing.assert_allclose(st["displacement"] * k, st["force"][:, None] * st["direction"],
                               rtol=1e-9, atol=1e-18)


def test_translation_by_lattice_vectors_and_mirror_y(scene_factory):
    qs = QuasiStatic(scene_factory())
    p = qs.scene.pattern.pitch
    base = qs.solve_at(0.03, 0.7e-6, 0.4e-6)
    for dx, dy in [(p, 0.0), (0.5 * p, np.sqrt(3) / 2 * p), (-2 * p, 0.0)]:
        moved = qs.solve_at(0.03, 0.7e-6 + dx, 0.4e-6 + dy)
        assert moved["z"] == pytest.approx(base["z"], abs=1e-15)
        np.testing.assert_allclose(np.sort(moved["force"]), np.sort(base["force"]), rtol=1e-8)
    mirror = qs.solve_at(0.03, 0.7e-6, -0.4e-6)
    np.testing.assert_allclose(np.sort(mirror["force"]), np.sort(base["force"]), rtol=1e-8)
    def fy(s):
        return np.sum(s["force"] * s["direction"][:, 1])

    assert fy(mirror) == pytest.approx(-fy(base), rel=1e-6, abs=1e-15)


def test_constant_mu_gives_cof_mu(scene_factory):
    sc = scene_factory(coating={"mu_low": 0.2, "mu_high": 0.2})
    qs = QuasiStatic(sc)
    for f in (1e-3, 0.1, 1.0):
        r = qs.solve(f)
        assert r.cof == pytest.approx(0.2, rel=1e-3)
        # the total x-force, tilts included, averages to the same over a period
        assert r.friction_force_x / f == pytest.approx(0.2, rel=1e-3)


def test_switch_is_reversible_on_unloading(scene_factory):
    """Warm starts carry each contact's coefficient; unloading must restore mu_low."""
    qs = QuasiStatic(scene_factory())
    low = qs.solve(5e-3)
    high = qs.solve(0.1)
    again = qs.solve(5e-3)
    assert not low.switched and high.switched and not again.switched
    assert again.cof == pytest.approx(low.cof, rel=1e-9)
    assert np.all(again.contacts["mu"] == 0.01)


def test_period_average_converges_with_positions(scene_factory):
    coarse = QuasiStatic(scene_factory(dem={"qs_positions": 8})).solve(0.03)
    fine = QuasiStatic(scene_factory(dem={"qs_positions": 32})).solve(0.03)
    assert coarse.cof == pytest.approx(fine.cof, rel=0.005)
    assert coarse.n_contacts == pytest.approx(fine.n_contacts, rel=0.01)
