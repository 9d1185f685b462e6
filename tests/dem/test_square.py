"""The square lattice ([pattern] lattice = "square", docs/model.md section 1) in both reductions,
against references written here: the lattice enumerated in numpy, the rigid-overlap contact
solved by scipy's root finder, the S and O closed forms of docs/model.md section 3 with
n_A = 1/p^2, dense Boussinesq sums, the square's mirror and 90-degree symmetries.
"""
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from continuum.scene import SceneError, from_dict
from dem_ref.halfspace import HalfSpace
from dem_ref.lattice import neighbour_vectors, period_x
from dem_ref.quasistatic import QuasiStatic
from dem_ref.transition import transition_load

E, NU, R, R_S, P = 100e9, 0.3, 5e-6, 5e-3, 3e-6     # the paper's defaults (docs/model.md section 1)
E_EFF = 1.0 / (2.0 * (1.0 - NU * NU) / E)          # identical bumps and slider
R_EFF = R * R_S / (R + R_S)
K_H = 4.0 / 3.0 * E_EFF * math.sqrt(R_EFF)
N_A = 1.0 / P ** 2                                 # square: one bump per p^2


def _square(**sections):
    sections.setdefault("pattern", {})["lattice"] = "square"
    return from_dict(sections, name="square")


def _stiff(orientation="0 deg"):
    """Tethers of 1e12 N/m (a force of 1e-4 N moves a bump by 1e-16 m, 1e-8 of its overlap) and
    mu = 0: every contact is the rigid interference of its undeformed bump (the overlap limit)."""
    return _square(pattern={"lattice": "square", "orientation": orientation},
                   tethers={"k_z": "1e12 N/m", "k_xy": "1e12 N/m"}, coating={"mu_low": 0.0, "mu_high": 0.0})


def _rigid_overlap(f_n, x, theta):
    """The overlap limit enumerated here: sites i p (cos t, sin t) + j p (-sin t, cos t), bumps
    centred on them, the slider's centre (x, 0, Z) with Z the root of sum_i f_i n_z,i = F_N,
    f_i = k_H delta_i^1.5, delta_i = R + R_s - |c_i - C|. Returns ({site in nm: force}, Z)."""
    k = np.arange(-40, 41)
    i, j = (a.ravel() for a in np.meshgrid(k, k, indexing="ij"))
    c, s = math.cos(theta), math.sin(theta)
    sx, sy = P * (i * c - j * s), P * (i * s + j * c)
    rho = np.hypot(sx - x, sy)

    def forces(z):
        d = np.sqrt(rho ** 2 + z * z)
        delta = np.maximum(R + R_S - d, 0.0)
        return K_H * delta ** 1.5, z / d

    def load(z):
        f, nz = forces(z)
        return float(np.sum(f * nz)) - f_n

    z = brentq(load, R + R_S - 1e-6, R + R_S, xtol=1e-22, rtol=1e-15)
    f, _ = forces(z)
    on = f > 0
    return {(round(a * 1e9), round(b * 1e9)): v for a, b, v in zip(sx[on], sy[on], f[on])}, z


@pytest.mark.parametrize("x, deg", [(0.0, 0.0), (1.5e-6, 0.0), (0.7e-6, 45.0), (0.4e-6, 17.0)])
def test_overlap_limit_contacts_and_forces_are_the_enumerated_rigid_overlaps(x, deg):
    """The tethered reduction with stiff tethers on the square lattice: the same bumps in
    contact and the same overlaps (f / k_H)^(2/3) as the enumeration, to 3e-15 m (the
    solver brackets its slider height to 1e-15 m; the tethers give 1e-16 m) and 1e-8 of each."""
    f_n = 0.03
    st = QuasiStatic(_stiff(f"{deg} deg")).solve_at(f_n, x)
    ref, z = _rigid_overlap(f_n, x, math.radians(deg))
    got = {(round(a * 1e9), round(b * 1e9)): v for (a, b), v in zip(st["site"], st["force"])}
    assert len(ref) > 60 and set(got) == set(ref)
    overlap = [(got[k] / K_H) ** (2 / 3) for k in ref]
    np.testing.assert_allclose(overlap, (np.array(list(ref.values())) / K_H) ** (2 / 3), rtol=1e-8, atol=3e-15)
    assert st["z"] == pytest.approx(z, abs=3e-15)


def test_overlap_and_spring_limits_follow_the_closed_forms_with_one_bump_per_p2():
    """docs/model.md section 3 with n_A = 1/p^2 (written here). O (stiff tethers):
    N = 2 pi n_A R_s w0, F_N = (4 pi/5) n_A k_H R_s w0^(5/2), f_max = k_H w0^(3/2); S (K = 10 N/m,
    stiff material's overlap below 0.3 % of the spring's): f_max = sqrt(F_N K_z / (pi n_A R_s)),
    N = 2 sqrt(pi n_A R_s F_N / K_z). 5 %: the lattice's discreteness at >= 60 contacts, as on hex."""
    loads = np.geomspace(1e-2, 1.0, 3)
    qs = QuasiStatic(_stiff())
    res = [qs.solve(f) for f in loads]
    w0 = (loads / (0.8 * math.pi * N_A * K_H * R_S)) ** 0.4
    np.testing.assert_allclose([r.n_contacts for r in res], 2 * math.pi * N_A * R_S * w0, rtol=0.05)
    f_max = np.array([r.contacts["force"].max() for r in res])
    np.testing.assert_allclose(f_max, K_H * w0 ** 1.5, rtol=0.05)
    k_z, loads = 10.0, np.geomspace(1e-4, 1e-2, 3)
    qs = QuasiStatic(_square(tethers={"k_z": "10 N/m", "k_xy": "10 N/m"}))
    res = [qs.solve(f) for f in loads]
    np.testing.assert_allclose([r.n_contacts for r in res], 2 * np.sqrt(math.pi * N_A * R_S * loads / k_z),
                               rtol=0.05)
    np.testing.assert_allclose([r.contacts["force"].max() for r in res],
                               np.sqrt(loads * k_z / (math.pi * N_A * R_S)), rtol=0.05)


def test_tethered_transition_load_is_the_series_model_with_one_bump_per_p2():
    """F_trans of the tethered reduction at the paper's defaults against the series model
    (docs/model.md section 3) written here, F = 2 pi n_A R_s [f_c^2 / (2 K_z) + (2/5) k_H^(-2/3)
    f_c^(5/3)] at f_c = pi^3 R_eff^2 P_crit^3 / (6 E_eff^2), n_A = 1/p^2: within 1 % (the lattice's
    discreteness; measured +0.37 % at 2 GPa, +0.07 % at 4 GPa), so 13 % below hex at equal
    pitch, sqrt(3)/2 of its density."""
    k_z = 1.1e5
    for p_crit in (2e9, 4e9):
        f_c = math.pi ** 3 * R_EFF ** 2 * p_crit ** 3 / (6 * E_EFF ** 2)
        series = 2 * math.pi * N_A * R_S * (f_c ** 2 / (2 * k_z) + 0.4 * K_H ** (-2 / 3) * f_c ** (5 / 3))
        got = transition_load(QuasiStatic(_square(coating={"p_crit": p_crit})), 1e-4)["value"]
        assert got == pytest.approx(series, rel=0.01)


def test_uncoupled_halfspace_is_the_tethered_model_on_square():
    """No coupling, c_b = 1/K, isotropic tethers, mu = 0: both reductions solve one problem
    on the square lattice (the limit where they must agree; 1e-7: both solvers' tolerances)."""
    sc = _square(tethers={"k_xy": "1e5 N/m", "k_z": "1e5 N/m", "body_compliance": "1e-5 m/N"},
                 coating={"mu_low": 0.0, "mu_high": 0.0})
    hs = HalfSpace(sc, coupling=False).solve_at(0.05, 0.4e-6)
    qs = QuasiStatic(sc).solve_at(0.05, 0.4e-6)
    a, b = np.argsort(hs["ids"]), np.argsort(qs["ids"])
    assert len(a) > 30
    np.testing.assert_array_equal(hs["ids"][a], qs["ids"][b])
    np.testing.assert_allclose(hs["force"][a], qs["force"][b], rtol=1e-7)
    assert hs["z"] == pytest.approx(qs["z"], abs=1e-15)


def test_halfspace_complementarity_by_dense_boussinesq_sums_on_square():
    """Every candidate bump of the coupled square lattice: separation h = delta + c_b f +
    sum_j f_j / (pi E_eff r_ij) - delta0 (summed densely here from the site positions) is zero
    where loaded and non-negative elsewhere (1e-8 of the approach: float noise of delta0)."""
    hs = HalfSpace(_square(pattern={"lattice": "square", "orientation": "10 deg"}))
    x = 0.3e-6
    st = hs.solve_at(0.05, x)
    b = hs.bumps(st["radius"])
    sel = np.nonzero((b.xy[:, 0] - x) ** 2 + b.xy[:, 1] ** 2 < st["radius"] ** 2)[0]
    xy = b.xy[sel]
    f = np.zeros(len(sel))
    pos = {i: k for k, i in enumerate(b.ids[sel])}
    f[[pos[i] for i in st["ids"]]] = st["force"]
    r = np.hypot(xy[:, None, 0] - xy[None, :, 0], xy[:, None, 1] - xy[None, :, 1])
    np.fill_diagonal(r, np.inf)
    u = (f[None, :] / (math.pi * E_EFF * r)).sum(axis=1) + hs.c_body * f
    d = np.column_stack([xy[:, 0] - x, xy[:, 1], b.dz[sel] - st["z"]])
    delta0 = R + R_S - np.linalg.norm(d, axis=1)
    h = (f / K_H) ** (2 / 3) + u - delta0
    approach, loaded = delta0.max(), f > 0
    assert loaded.sum() > 50
    assert np.max(np.abs(h[loaded])) <= 1e-8 * approach
    assert np.min(h[~loaded]) >= -1e-8 * approach


@pytest.mark.parametrize("cls", [QuasiStatic, HalfSpace])
def test_square_symmetries(cls):
    """mu = 0 (friction along x would break the rotation), slider over a site: the force map is
    invariant under the square's 90-degree rotation and its mirror y -> -y (1e-8: the solvers'
    tolerances); off the axis, a translation by the lattice vectors p (1, 0) and p (0, 1)
    leaves the forces unchanged."""
    solver = cls(_square(coating={"mu_low": 0.0, "mu_high": 0.0}))
    st = solver.solve_at(0.3, 0.0)
    force = {(round(a * 1e9), round(b * 1e9)): f for (a, b), f in zip(st["site"], st["force"])}
    for (a, b), f in list(force.items()):
        for image in ((-b, a), (a, -b)):
            assert force[image] == pytest.approx(f, rel=1e-8)
    base = solver.solve_at(0.03, 0.7e-6, 0.4e-6)
    for dx, dy in ((P, 0.0), (0.0, P)):
        moved = solver.solve_at(0.03, 0.7e-6 + dx, 0.4e-6 + dy)
        np.testing.assert_allclose(np.sort(moved["force"]), np.sort(base["force"]), rtol=1e-8)


def test_halfspace_transition_load_depends_on_the_areal_density_not_the_lattice():
    """The coupled reduction spreads the load as a smooth contact does, so at equal areal
    density (square pitch p sqrt(sqrt(3)/2)) the square and hex lattices share F_trans; what
    differs is the discreteness near the deciding bump (measured 0.1 % at 2 GPa, 0.05 % at
    4 GPa; tolerance 1 %). At equal pitch the square's is lower (its density is sqrt(3)/2 of hex's)."""
    p_sq = P * math.sqrt(math.sqrt(3.0) / 2.0)
    for p_crit in ("2 GPa", "4 GPa"):
        hexa = transition_load(HalfSpace(from_dict({"coating": {"p_crit": p_crit}})), 1e-4)["value"]
        same = transition_load(HalfSpace(_square(pattern={"lattice": "square", "pitch": p_sq},
                                                 coating={"p_crit": p_crit})), 1e-4)["value"]
        sparse = transition_load(HalfSpace(_square(coating={"p_crit": p_crit})), 1e-4)["value"]
        assert same == pytest.approx(hexa, rel=0.01)
        assert sparse < 0.9 * hexa


def test_square_lattice_geometry():
    """Periods along x (p at 0 and 90 deg, sqrt(2) p at 45, none at 30), the four nearest
    neighbours at distance p, and the reductions' slider positions over one period."""
    def pattern(deg):
        return _square(pattern={"lattice": "square", "orientation": f"{deg} deg"}).pattern

    def _period(p):
        return period_x(p.pitch, p.orientation, p.lattice)

    assert _period(pattern(0)) == P and _period(pattern(90)) == P
    assert _period(pattern(45)) == pytest.approx(math.sqrt(2) * P, rel=1e-15)
    assert _period(pattern(-45)) == pytest.approx(math.sqrt(2) * P, rel=1e-15)
    assert _period(pattern(30)) is None
    nb = neighbour_vectors(P, 0.0, "square")
    np.testing.assert_allclose(nb, [[P, 0], [0, P], [-P, 0], [0, -P]], atol=1e-12 * P)
    qs = QuasiStatic(_square(pattern={"lattice": "square", "orientation": "45 deg"}))
    assert qs.period == pytest.approx(math.sqrt(2) * P) and len(qs.positions) == 8


def test_scene_reader_refuses_square_caps_sparser_than_the_cap_model():
    """The cap model (caps of base radius p/2 on spheres of radius R) holds for p <= 2 R on
    either lattice: a one-line SceneError naming pitch."""
    with pytest.raises(SceneError, match=r"\[pattern\] pitch = .*allowed: p <= 2 R"):
        _square(pattern={"lattice": "square", "pitch": "11 um"})
    assert _square(pattern={"lattice": "square", "pitch": "10 um"}).pattern.lattice == "square"
