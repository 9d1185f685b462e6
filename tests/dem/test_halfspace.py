"""The half-space reduction against closed forms, the tethered limit, smooth Hertz, symmetry.

References are independent of the solver: dense direct sums of the kernels, scipy's
root finder on the two-bump equations, the tethered solver, Hertz's smooth contact.
"""
import math

import numpy as np
import pytest
from scipy.optimize import fsolve

from dem_ref.errors import InputError
from dem_ref.halfspace import H_TOL, HalfSpace
from dem_ref.hertz import overlap
from dem_ref.influence import LatticeInfluence, cerruti_coefficient
from dem_ref.lattice import areal_density, lattice_offsets, lattice_sites, row_step
from dem_ref.quasistatic import QuasiStatic


def _slope(x, y):
    return np.polyfit(np.log(x), np.log(y), 1)[0]


def _dense(inf, ij):
    """Dense (K, C) influence matrices of the sites ij from the kernel at every pair offset."""
    return inf.kernel(ij[:, None, 0] - ij[None, :, 0], ij[:, None, 1] - ij[None, :, 1])


@pytest.mark.parametrize("lattice", ["hex", "square"])
def test_fft_convolution_equals_the_dense_sum(lattice):
    ij, xy = lattice_sites(3e-6, 0.3, lattice, -40e-6, 40e-6, -30e-6, 30e-6)
    keep = np.hypot(*xy.T) < 30e-6
    ij = ij[keep]
    inf = LatticeInfluence(3e-6, 0.3, lattice, 5.5e10, 3e-7, beta_c=cerruti_coefficient(2e11, 0.3, 1e11, 0.25))
    f = np.random.default_rng(1).uniform(0, 1e-3, len(ij))
    k, c = _dense(inf, ij)
    g = inf.grid(ij)
    np.testing.assert_allclose(g.apply(f), k @ f, rtol=1e-12, atol=1e-12 * np.max(k @ f))
    q = 0.5 * f
    np.testing.assert_allclose(g.apply_cerruti(q), c @ q, rtol=1e-10, atol=1e-12 * np.max(np.abs(c @ q)))
    # the curvature the other sites' loads give the substrate: sum_j f_j / (2 pi E r_ij^3)
    xy_k = lattice_offsets(ij, 3e-6, 0.3, lattice)
    r_ij = np.hypot(xy_k[:, None, 0] - xy_k[None, :, 0], xy_k[:, None, 1] - xy_k[None, :, 1])
    np.fill_diagonal(r_ij, np.inf)
    kappa = np.sum(f[None, :] / r_ij ** 3, axis=1) / (2 * math.pi * 5.5e10)
    np.testing.assert_allclose(g.apply_curvature(f), kappa, rtol=1e-11)
    # the kernel is Boussinesq's 1/(pi E r) off the diagonal, the self compliance on it
    r = np.hypot(*(lattice_offsets(np.array([[1, 0], [2, -1]]), 3e-6, 0.3, lattice)).T)
    np.testing.assert_allclose(inf.kernel(np.array([1, 2]), np.array([0, -1]))[0], 1 / (math.pi * 5.5e10 * r))
    assert inf.kernel(0, 0)[0] == 3e-7


def test_kernel_spectra_are_shared_only_between_equal_kernels():
    """Solvers of one kernel share its spectra (the cache); a kernel differing in any one
    parameter gets its own, and its products are its own dense sums (a stale shared
    spectrum would give the first kernel's numbers)."""
    ij, xy = lattice_sites(3e-6, 0.0, "hex", -20e-6, 20e-6, -15e-6, 15e-6)
    ij = ij[np.hypot(*xy.T) < 15e-6]
    f = np.random.default_rng(2).uniform(0, 1e-3, len(ij))
    base = dict(pitch=3e-6, orientation=0.0, lattice="hex", e_eff=5.5e10, self_compliance=3e-7, beta_c=1e-12)
    a, b = LatticeInfluence(**base), LatticeInfluence(**base)
    a.grid(ij).apply(f)
    assert b._cache is a._cache and b._cache
    for key, value in (("e_eff", 1.1e11), ("self_compliance", 6e-7), ("pitch", 4e-6), ("beta_c", 0.0),
                       ("lattice", "square")):
        other = LatticeInfluence(**dict(base, **{key: value}))
        assert other._cache is not a._cache, key
        k, c = _dense(other, ij)
        g = other.grid(ij)
        np.testing.assert_allclose(g.apply(f), k @ f, rtol=1e-12, atol=1e-12 * np.max(k @ f), err_msg=key)
        cf = c @ f
        np.testing.assert_allclose(g.apply_cerruti(f), cf, rtol=1e-10, atol=1e-12 * np.max(np.abs(cf)), err_msg=key)


def _two_bumps(scene_factory, **over):
    """A 20 um lattice of 10 um bumps (hemispheres: the cap model's sparsest, p = 2 R) under the
    5 mm slider at x = p/2 + shift: two bumps touch."""
    sec = {"pattern": {"pitch": "20 um", "bump_radius": "10 um"}, "tethers": {"model": "halfspace"},
           "coating": {"mu_low": 0.0, "mu_high": 0.0}}
    for k, v in over.items():
        sec.setdefault(k, {}).update(v)
    return HalfSpace(scene_factory(**sec))


def _two_bump_reference(hs, f_n, x, mu):
    """Solve the 2 x 2 complementarity with both bumps touching (scipy.fsolve), closed form."""
    c, p = hs.c, hs.scene.pattern.pitch
    xs = np.array([0.0, p]) - x
    g = 1.0 / (math.pi * c.e_eff * p)
    cer = hs.beta_c * mu / p              # (x_1 - x_2)/r^2 = -1/p at bump 1, +1/p at bump 2

    def eqs(u):
        f1, f2, z = u[0] * 1e-3, u[1] * 1e-3, u[2] * 1e-8
        l0 = np.sqrt(xs ** 2 + (c.r_sum - z) ** 2)
        d0 = (z * (2 * c.r_sum - z) - xs ** 2) / (c.r_sum + l0)   # = R + R_s - l0, in digits
        nx, nz = xs / l0, -(c.r_sum - z) / l0
        v = -nz - mu * nx                 # -m_z: the friction mu t tilts by t_z = n_x
        h1 = overlap(f1, c.e_eff, c.r_eff) + hs.c_body * f1 + g * f2 - cer * f2 - d0[0]
        h2 = overlap(f2, c.e_eff, c.r_eff) + hs.c_body * f2 + g * f1 + cer * f1 - d0[1]
        return [h1 / 1e-8, h2 / 1e-8, (v[0] * f1 + v[1] * f2 - f_n) / f_n]
    sol = fsolve(eqs, [f_n / 2e-3, f_n / 2e-3, 1.0], xtol=1e-10)
    return sol[0] * 1e-3, sol[1] * 1e-3, sol[2] * 1e-8


@pytest.mark.parametrize("shift", [0.0, 0.7e-6])
def test_two_bumps_are_two_hertz_contacts_plus_boussinesq(scene_factory, shift):
    f_n = 2e-4
    hs = _two_bumps(scene_factory)
    x = 10e-6 + shift
    st = hs.solve_at(f_n, x)
    assert len(st["force"]) == 2
    order = np.argsort(st["site"][:, 0])
    f1, f2, zeta = _two_bump_reference(hs, f_n, x, 0.0)
    np.testing.assert_allclose(st["force"][order], [f1, f2], rtol=1e-8)
    z_ref = hs.c.r_sum + np.max(st["dz"])
    assert z_ref - st["z"] == pytest.approx(zeta, rel=1e-8)
    # the coupling term is resolved: without it the approach is smaller by f/(pi E_eff r)
    free = HalfSpace(hs.scene, coupling=False).solve_at(f_n, x)
    if shift == 0.0:
        f = st["force"][0]
        assert st["force"][1] == pytest.approx(f, rel=1e-10)
        d_app = (z_ref - st["z"]) - (z_ref - free["z"])
        g = f / (math.pi * hs.c.e_eff * hs.scene.pattern.pitch)
        assert d_app == pytest.approx(g, rel=1e-4)   # the forces' tilt differs by (p/2R_s)^2


def test_two_bumps_cerruti_term_for_dissimilar_materials(scene_factory):
    """E_b = 200 GPa on a 100 GPa slider, mu = 0.5: the tangential loads shift load forward
    (the softer slider rises behind its traction, closing the gap ahead)."""
    f_n = 2e-4
    hs = _two_bumps(scene_factory, material={"youngs_modulus": "200 GPa"},
                    coating={"mu_low": 0.5, "mu_high": 0.5})
    assert hs.beta_c < 0
    st = hs.solve_at(f_n, 10e-6)
    order = np.argsort(st["site"][:, 0])
    f1, f2, _ = _two_bump_reference(hs, f_n, 10e-6, 0.5)
    np.testing.assert_allclose(st["force"][order], [f1, f2], rtol=1e-8)
    # the bump ahead carries more: by 5e-4 here, of which the friction tilt alone gives 1e-5
    no_cerruti = HalfSpace(hs.scene, cerruti=False).solve_at(f_n, 10e-6)["force"][order]
    assert st["force"][order][1] / st["force"][order][0] - 1 > 4e-4
    assert abs(no_cerruti[0] / no_cerruti[1] - 1) < 5e-5
    assert cerruti_coefficient(1e11, 0.3, 1e11, 0.3) == 0.0


def test_uncoupled_limit_is_the_tethered_model(scene_factory):
    """No coupling, c_b = 1/K, isotropic tethers, mu = 0: both reductions solve one problem."""
    common = {"tethers": {"k_xy": "1e5 N/m", "k_z": "1e5 N/m", "body_compliance": "1e-5 m/N"},
              "coating": {"mu_low": 0.0, "mu_high": 0.0}}
    sc = scene_factory(**common)
    hs = HalfSpace(sc, coupling=False).solve_at(0.05, 0.4e-6)
    qs = QuasiStatic(sc).solve_at(0.05, 0.4e-6)
    a, b = np.argsort(hs["ids"]), np.argsort(qs["ids"])
    np.testing.assert_array_equal(hs["ids"][a], qs["ids"][b])
    np.testing.assert_allclose(hs["force"][a], qs["force"][b], rtol=1e-7)
    assert hs["z"] == pytest.approx(qs["z"], abs=1e-15)


def test_complementarity_holds_by_an_independent_dense_check(scene_factory):
    """Every candidate bump: no penetration, no tension, zero separation where loaded."""
    hs = HalfSpace(scene_factory(tethers={"model": "halfspace"}, pattern={"height_scatter": "20 nm"}))
    x = 0.3e-6
    st = hs.solve_at(0.05, x)
    b = hs.bumps(st["radius"])
    sel = np.nonzero((b.xy[:, 0] - x) ** 2 + b.xy[:, 1] ** 2 < st["radius"] ** 2)[0]
    f = np.zeros(len(sel))
    pos = {i: k for k, i in enumerate(b.ids[sel])}
    f[[pos[i] for i in st["ids"]]] = st["force"]
    k, _ = _dense(hs.influence, b.ij[sel])
    c = hs.c
    d = np.column_stack([b.xy[sel, 0] - x, b.xy[sel, 1], b.dz[sel] - st["z"]])
    delta0 = c.r_sum - np.linalg.norm(d, axis=1)
    h = overlap(f, c.e_eff, c.r_eff) + k @ f - delta0
    approach = delta0.max()
    loaded = f > 0
    assert loaded.sum() > 50
    assert np.max(np.abs(h[loaded])) <= 1e-8 * approach     # 1e-18 m: float noise of delta0
    assert np.min(h[~loaded]) >= -1e-8 * approach
    assert st["separation_residual"] <= H_TOL * approach


def test_load_is_conserved_and_symmetric_scenes_give_symmetric_maps(scene_factory):
    hs = HalfSpace(scene_factory(tethers={"model": "halfspace"}))
    st = hs.solve_at(0.3, 0.0)                     # slider over a site: six-fold symmetric
    fz = -np.sum(st["force"] * st["direction"][:, 2])
    assert fz == pytest.approx(0.3, rel=1e-10)
    assert hs.solve(0.3).extra["load_residual"] <= 1e-10
    force = {tuple(np.round(s * 1e9).astype(int)): f for s, f in zip(st["site"], st["force"])}
    rot = np.array([[0.5, -math.sqrt(3) / 2], [math.sqrt(3) / 2, 0.5]])
    for s, f in zip(st["site"], st["force"]):
        for t in (rot @ s, np.array([s[0], -s[1]])):
            assert force[tuple(np.round(t * 1e9).astype(int))] == pytest.approx(f, rel=1e-8)


def test_dense_pattern_approaches_smooth_hertz(scene_factory):
    """Under the 5 mm sphere the coupled lattice tends to Hertz's smooth contact at high load,
    the closer the stiffer and shorter the bumps (R = 5 -> 20 um); N ∝ F^(2/3) is approached
    from the independent-bump exponent (~0.4) at low load."""
    low, high = np.array([1e-3, 2e-3, 5e-3, 1e-2]), np.array([1.0, 3.0])
    errs = {}
    for r in ("5 um", "20 um"):
        sc = scene_factory(pattern={"bump_radius": r}, tethers={"model": "halfspace"},
                           dem={"qs_positions": 4})
        hs = HalfSpace(sc)
        res = [hs.solve(f) for f in high]
        n = np.array([p.n_contacts for p in res])
        a_h = (3 * high * sc.slider.radius / (4 * hs.c.e_eff)) ** (1 / 3)
        a_n = np.sqrt(n / (math.pi * areal_density(sc.pattern.pitch, "hex")))
        p0 = 3 * high[-1] / (2 * math.pi * a_h[-1] ** 2)
        cell = math.sqrt(3) / 2 * sc.pattern.pitch ** 2
        errs[r] = (a_n[-1] / a_h[-1] - 1, 1 - res[-1].contacts["force"].max() / (p0 * cell))
        if r == "5 um":
            n_low = [hs.solve(f).n_contacts for f in low]
            n_teth = [QuasiStatic(sc).solve(f).n_contacts for f in low]
            assert _slope(low, n_low) == pytest.approx(_slope(low, n_teth), abs=0.05)
            assert _slope(high, n) == pytest.approx(2 / 3, abs=0.08)
            assert _slope(high, n) > _slope(low, n_low) + 0.1
    # at 3 N, R = 20 um: contact radius within 7 %, central bump force within 2 % of Hertz's
    # p0 times the cell area; both errors smaller than with R = 5 um
    assert 0 < errs["20 um"][0] < 0.07 and abs(errs["20 um"][1]) < 0.02
    assert errs["20 um"][0] < errs["5 um"][0] and abs(errs["20 um"][1]) < abs(errs["5 um"][1])


def test_constant_mu_gives_cof_mu(scene_factory):
    hs = HalfSpace(scene_factory(tethers={"model": "halfspace"}, coating={"mu_low": 0.2, "mu_high": 0.2}))
    for f in (1e-3, 0.1):
        r = hs.solve(f)
        assert r.cof == pytest.approx(0.2, rel=1e-3)
        assert r.friction_force_x / f == pytest.approx(0.2, rel=1e-3)


def test_switch_is_reversible_and_coupling_lowers_peak_pressure(scene_factory):
    sc = scene_factory(tethers={"model": "halfspace"})
    hs = HalfSpace(sc)
    low, high, again = hs.solve(5e-3), hs.solve(0.1), hs.solve(5e-3)
    assert not low.switched and high.switched and not again.switched
    assert again.cof == pytest.approx(low.cof, rel=1e-9)
    # the substrate spreads the load: at 1 N more bumps and a lower peak than the tethers
    h1, q1 = hs.solve(1.0), QuasiStatic(sc).solve(1.0)
    assert h1.n_contacts > 1.3 * q1.n_contacts and h1.pmax_max < 0.9 * q1.pmax_max


def test_dynamic_refuses_the_halfspace_model(scene_factory):
    from dem_ref.dynamic import Dynamic
    with pytest.raises(InputError, match="tethers.model"):
        Dynamic(scene_factory(tethers={"model": "halfspace"}, dem={"mode": "dynamic"}))


def test_translation_by_lattice_vectors_off_the_axis(scene_factory):
    hs = HalfSpace(scene_factory(tethers={"model": "halfspace"}))
    p = hs.scene.pattern.pitch
    base = hs.solve_at(0.03, 0.7e-6, 0.4e-6)
    for dx, dy in [(p, 0.0), (0.5 * p, np.sqrt(3) / 2 * p)]:
        moved = hs.solve_at(0.03, 0.7e-6 + dx, 0.4e-6 + dy)
        assert moved["z"] == pytest.approx(base["z"], abs=1e-15)
        np.testing.assert_allclose(np.sort(moved["force"]), np.sort(base["force"]), rtol=1e-8)
    mirror = hs.solve_at(0.03, 0.7e-6, -0.4e-6)
    np.testing.assert_allclose(np.sort(mirror["force"]), np.sort(base["force"]), rtol=1e-8)


def _paper_variant(name, **params):
    from continuum.scene import load
    for p, v in load(f"scenes/paper/{name}.toml").variants():
        if all(p.get(k) == val for k, val in params.items()):
            return v.replace({"tethers.model": "halfspace"})
    raise AssertionError(f"no variant {params} in {name}")


def _assert_equilibrium(hs, f_n, st, slider_xy):
    """Load balance, no tension, and complementarity by an independent dense sum over the
    candidate bumps with a rigid overlap (the others cannot touch: u >= 0 without Cerruti's
    term, all are checked with it)."""
    assert -np.sum(st["force"] * st["direction"][:, 2]) == pytest.approx(f_n, rel=1e-9)
    assert np.all(st["force"] > 0)
    b = hs.bumps(st["radius"])
    x, y = slider_xy
    c = hs.c
    d = np.column_stack([b.xy[:, 0] - x, b.xy[:, 1] - y, b.dz - st["z"]])
    delta0 = c.r_sum - np.linalg.norm(d, axis=1)
    inside = (b.xy[:, 0] - x) ** 2 + (b.xy[:, 1] - y) ** 2 < st["radius"] ** 2
    rows = np.nonzero(inside & ((delta0 > 0) | (hs.beta_c != 0)))[0]
    pos = {i: k for k, i in enumerate(b.ids)}
    cols = np.array([pos[i] for i in st["ids"]])
    f = np.zeros(len(b.ids))
    mu = np.zeros(len(b.ids))
    f[cols], mu[cols] = st["force"], st["mu"]
    ij = b.ij
    k, cer = hs.influence.kernel(ij[rows, None, 0] - ij[None, cols, 0], ij[rows, None, 1] - ij[None, cols, 1])
    h = overlap(f[rows], c.e_eff, c.r_eff) + k @ f[cols] + cer @ (mu[cols] * f[cols]) - delta0[rows]
    loaded = f[rows] > 0
    assert loaded.sum() == len(cols)
    approach = delta0.max()
    assert np.max(np.abs(h[loaded])) <= 1e-8 * approach
    assert np.all(h[~loaded] >= -1e-8 * approach)


def test_height_scatter_point_that_cycled_converges(scene_factory):
    """Dz = 250 nm, seed 2, 1 mN (scenes/paper/height_scatter.toml): the smooth starting profile
    left every penetrating bump unloaded, a step the bordered Newton matrix cannot take."""
    hs = HalfSpace(_paper_variant("height_scatter", **{"pattern.height_scatter": 2.5e-7, "pattern.seed": 2}))
    st = hs.solve_at(1e-3, 0.0)
    assert st["iterations"] < 30
    _assert_equilibrium(hs, 1e-3, st, (0.0, 0.0))


def test_cerruti_point_at_p_crit_converges_with_consistent_mu(scene_factory):
    """E = 200 GPa on 100 GPa (Cerruti term on), 0.5 N, second slider position: contacts at
    P_crit flipped mu every iteration. Converged with the Cerruti term in the Newton step, each
    contact's mu consistent with its own pressure unless it sits at P_crit both ways."""
    hs = HalfSpace(_paper_variant("youngs_modulus", **{"material.youngs_modulus": 2e11}))
    assert hs.beta_c < 0
    x = hs.positions[1]
    st = hs.solve_at(0.5, x)
    assert st["iterations"] < 40
    # the Cerruti term is in the Newton step: quadratic convergence (lagged, each step would
    # leave its share, ~5 % of the coupling, of the error)
    res = [h[0] for h in hs.history]
    assert any(b < 1e-3 * a for a, b in zip(res, res[1:]) if a < 1e-4)
    _assert_equilibrium(hs, 0.5, st, (x, 0.0))
    f_crit = hs.c.f_crit
    wrong = (st["force"] >= f_crit) != st["switched"]
    assert np.all(st["force"][wrong] < f_crit)        # only contacts pinned at mu_high ...
    assert np.all(np.abs(st["force"][wrong] / f_crit - 1) < 2e-2)   # ... and those at P_crit


@pytest.mark.parametrize("lattice, deg, length", [("hex", 0.0, 1.0), ("hex", 30.0, math.sqrt(3.0)), ("hex", 60.0, 1.0),
                                                   ("hex", 17.0, 1.0), ("square", 0.0, 1.0),
                                                   ("square", 45.0, math.sqrt(2.0)), ("square", 90.0, 1.0),
                                                   ("square", 30.0, 1.0)])
def test_row_step_is_the_lattice_vector_along_x(lattice, deg, length):
    p = 3e-6
    ij = row_step(p, math.radians(deg), length * p, lattice)
    if deg in (17.0, 30.0) and length == 1.0:     # no lattice vector of that length along x there
        assert ij is None
        return
    np.testing.assert_allclose(lattice_offsets(ij, p, math.radians(deg), lattice), [length * p, 0.0],
                               atol=1e-12 * p)


def test_translated_displacements_are_exact_for_a_parabola(scene_factory):
    """_translated moves U with the slider by the parabola along each lattice row: exact for
    a field quadratic in x (any y dependence), the first two bumps of a row keep their U."""
    hs = HalfSpace(scene_factory(tethers={"model": "halfspace"}))
    b = hs.bumps(20e-6)
    x, y = b.xy[:, 0], b.xy[:, 1]

    def field(x):
        return 1e-8 + 2e-4 * x - 30.0 * x * x + 1e-3 * y * y

    hs._disp = field(x)
    step = hs.positions[1] - hs.positions[0]
    (u2, _z2), (u1, _z1) = hs._translated(0.0)
    inner = (x > x.min() + 1.01 * hs.period) & (x < x.max() - 1.01 * hs.period)
    np.testing.assert_allclose(u1[inner], field(x + step)[inner], rtol=0, atol=1e-12 * 1e-8)
    np.testing.assert_allclose(u2[inner], field(x + 2 * step)[inner], rtol=0, atol=1e-12 * 1e-8)


def test_warm_started_positions_equal_cold_solves_in_two_newton_steps(scene_factory):
    """Every slider position after a load's first starts from the translated and extrapolated
    displacements and converges in two Newton steps (three evaluations); each equals the same
    position solved from the smooth starting profile (an independent start) to the solver's
    tolerance."""
    hs = HalfSpace(scene_factory(tethers={"model": "halfspace"}))
    states = []
    solve_at = hs.solve_at

    def record(*args):
        states.append(solve_at(*args))
        return states[-1]

    hs.solve_at = record
    hs.solve(0.1)
    assert [st["iterations"] for st in states[1:]] == [3] * (len(states) - 1)
    for x, warm in zip(hs.positions[1:], states[1:]):
        cold = HalfSpace(hs.scene).solve_at(0.1, x)
        np.testing.assert_array_equal(cold["ids"], warm["ids"])
        np.testing.assert_allclose(warm["force"], cold["force"], rtol=1e-7)
        assert warm["z"] == pytest.approx(cold["z"], abs=1e-6 * float(np.max(warm["overlap"])))
