"""The half-space solver's compiled loops and its CG against independent references.

References: dense direct sums and a dense KKT solve of the bordered Newton system (numpy
linear algebra), the contact-frame and switch rules written out in numpy, scipy.fft's
public functions for the pruned lattice transform.
"""
import math

import numpy as np
import pytest

from dem_ref import hs_loops, influence
from dem_ref.coating import switched
from dem_ref.hertz import normal_force, normal_stiffness
from dem_ref.hs_linear import grid_cg, newton_step
from dem_ref.influence import LatticeInfluence, cerruti_coefficient
from dem_ref.lattice import id_index, lattice_offsets, lattice_sites, neighbour_index, site_ids


def _sites(radius=24e-6, pitch=3e-6, orientation=0.3):
    ij, xy = lattice_sites(pitch, orientation, "hex", -radius, radius, -radius, radius)
    keep = np.hypot(*xy.T) < radius
    return ij[keep], xy[keep]


def _influence(lattice="hex"):
    return LatticeInfluence(3e-6, 0.3, lattice, 5.5e10, 3e-7, beta_c=cerruti_coefficient(2e11, 0.3, 1e11, 0.25))


def _dense(inf, ij):
    return inf.kernel(ij[:, None, 0] - ij[None, :, 0], ij[:, None, 1] - ij[None, :, 1])


def test_public_scipy_fallback_gives_the_same_products(monkeypatch):
    """Without scipy's pocketfft module the pruned transform runs on scipy.fft's public
    functions: the same dense sums (to rounding, 1e-12)."""
    ij, _xy = _sites()
    inf = _influence()
    f = np.random.default_rng(3).uniform(0, 1e-3, len(ij))
    k, c = _dense(inf, ij)
    monkeypatch.setattr(influence, "_pocketfft", None)
    g = inf.grid(ij)
    np.testing.assert_allclose(g.apply(f), k @ f, rtol=1e-12, atol=1e-12 * np.max(k @ f))
    np.testing.assert_allclose(g.apply_cerruti(f), c @ f, rtol=1e-10, atol=1e-12 * np.max(np.abs(c @ f)))


@pytest.mark.parametrize("fallback", [False, True])
def test_transform_pair_gives_both_products_of_one_load(monkeypatch, fallback):
    """The pointwise rule's paired product (displacements and curvature from one forward
    transform, influence.LatticeGrid.transform_pair) equals the dense sums of both kernels
    (curvature_kernel off the diagonal) to rounding (1e-12), with and without pocketfft."""
    ij, xy = _sites()
    inf = _influence()
    if fallback:
        monkeypatch.setattr(influence, "_pocketfft", None)
    f = np.random.default_rng(5).uniform(0, 1e-3, len(ij))
    k, _c = _dense(inf, ij)
    r = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))
    q = np.where(r > 0, influence.curvature_kernel(np.where(r > 0, r, 1.0), inf.e_eff), 0.0)
    g = inf.grid(ij)
    g.sites[g.flat] = f
    u, kappa = g.transform_pair(g.k_hat, g.q_hat)
    np.testing.assert_allclose(u[g.flat], k @ f, rtol=1e-12, atol=1e-12 * np.max(k @ f))
    np.testing.assert_allclose(kappa, q @ f, rtol=1e-10, atol=1e-12 * np.max(np.abs(q @ f)))


@pytest.mark.parametrize("radius, centre, shape", [(47e-6, (0.0, 0.0), (64, 64)),
                                                   (60e-6, (10e-6, -5e-6), (80, 80))])
def test_disc_rule_pads_less_and_stays_the_linear_convolution(radius, centre, shape):
    """A disc of sites pads to (m, m) with periods m p > 4 rho, not to twice its index box
    (72 x 72 and 96 x 90 here): the products still equal the dense sums (a period too short
    would fold a far site's load onto a near one, an error of the kernel's order, 1e-2)."""
    ij, xy = lattice_sites(3e-6, 0.3, "hex", -100e-6, 100e-6, -100e-6, 100e-6)
    ij = ij[np.hypot(xy[:, 0] - centre[0], xy[:, 1] - centre[1]) < radius]
    inf = _influence()
    g = inf.grid(ij)
    assert g.shape == shape
    f = np.random.default_rng(11).uniform(0, 1e-3, len(ij))
    k, c = _dense(inf, ij)
    np.testing.assert_allclose(g.apply(f), k @ f, rtol=1e-12, atol=1e-12 * np.max(k @ f))
    np.testing.assert_allclose(g.apply_cerruti(f), c @ f, rtol=1e-10, atol=1e-12 * np.max(np.abs(c @ f)))


def test_square_disc_rule_is_the_linear_convolution():
    """On the square lattice the disc rule's shortest offsets come from i^2 + j^2. A disc's
    index box there is no wider than the disc (the box rule pads as little, so _grid keeps
    it): the disc rule's grid is built here directly, (m, m) with m p > 4 rho, and both
    grids' products equal the dense sums (a wrong shortest-offset form would fold far loads
    onto near sites, errors of the kernel's order, 1e-2)."""
    import scipy.fft as sfft
    ij, xy = lattice_sites(3e-6, 0.3, "square", -100e-6, 100e-6, -100e-6, 100e-6)
    inside = np.hypot(xy[:, 0] - 10e-6, xy[:, 1] + 5e-6) < 60e-6
    ij, xy = ij[inside], xy[inside]
    inf = _influence("square")
    rho = np.hypot(*(xy - xy.mean(axis=0)).T).max() / 3e-6
    m = sfft.next_fast_len(int(4 * rho) + 1, True)
    i, j = ij[:, 0] - ij[:, 0].min(), ij[:, 1] - ij[:, 1].min()
    disc = influence.LatticeGrid(i, j, *inf._spectra(m, m, True))
    f = np.random.default_rng(15).uniform(0, 1e-3, len(ij))
    k, c = _dense(inf, ij)
    for g in (disc, inf.grid(ij)):
        np.testing.assert_allclose(g.apply(f), k @ f, rtol=1e-12, atol=1e-12 * np.max(k @ f))
        np.testing.assert_allclose(g.apply_cerruti(f), c @ f, rtol=1e-10, atol=1e-12 * np.max(np.abs(c @ f)))


def test_a_row_of_sites_keeps_the_box_rule():
    """Sites along one lattice row: their bounding disc is wider than their index box, so
    the box rule pads (2 n - 1 along the row) and the products equal the dense sums."""
    ij = np.column_stack([np.arange(40), np.zeros(40, int)])
    inf = _influence()
    g = inf.grid(ij)
    assert g.shape[0] == 80 and g.shape[1] == 1
    f = np.random.default_rng(12).uniform(0, 1e-3, len(ij))
    k, _c = _dense(inf, ij)
    np.testing.assert_allclose(g.apply(f), k @ f, rtol=1e-12, atol=1e-12 * np.max(k @ f))


def _bordered(m, seed):
    """A Newton system on m sites of a disc: S from Hertz overlaps, w ~ 1, a load error."""
    ij, _xy = _sites()
    ij = ij[:m]
    rng = np.random.default_rng(seed)
    delta = rng.uniform(1e-8, 6e-8, len(ij))      # a 1 N contact's overlaps
    s = np.sqrt(normal_stiffness(delta, 5.5e10, 2.5e-6))
    w = rng.uniform(0.98, 1.0, len(ij))
    return ij, delta, s, w


def test_grid_cg_solves_the_bordered_system_of_a_dense_kkt_solve():
    """min 1/2 y.A y - b.y subject to c.y = e, A = I + S K S: the CG's y and multiplier equal
    the dense KKT solution [A -c; c^T 0] (y, lam) = (b, e) to the CG tolerance (its error is
    bounded by the condition number, ~10, times the relative residual 1e-10)."""
    inf = _influence()
    ij, _delta, s, w = _bordered(200, 4)
    k, _c = _dense(inf, ij)
    a = np.eye(len(ij)) + s[:, None] * k * s[None, :]
    rng = np.random.default_rng(5)
    b, c, e = rng.normal(size=len(ij)), s * w, 0.3
    kkt = np.block([[a, -c[:, None]], [c[None, :], np.zeros((1, 1))]])
    ref = np.linalg.solve(kkt, np.append(b, e))
    y, lam, its, ru = grid_cg(inf.grid(ij), s, b, 1e-10, c, e)
    np.testing.assert_allclose(y, ref[:-1], rtol=0, atol=1e-8 * np.max(np.abs(ref[:-1])))
    assert lam == pytest.approx(ref[-1], rel=1e-8)
    assert abs(c @ y - e) <= 1e-9 * np.linalg.norm(c) * np.linalg.norm(y)   # on the load row, to rounding
    np.testing.assert_allclose(ru, b - a @ y, atol=1e-8 * np.max(np.abs(b)))     # the recurrence's residual
    # the same projected CG written out on the dense matrix: the same iteration count
    assert 0 < its == _dense_projected_cg(a, b, c, e, 1e-10)


def _dense_projected_cg(a, b, c, e, tol):
    """Iterations of projected CG (Polonsky & Keer) on the dense SPD a from the minimum-norm
    point of c.y = e to |projected residual| <= tol |b|."""
    y = c * (e / (c @ c))
    r = b - a @ y
    r -= c * (c @ r) / (c @ c)
    p, rr = r.copy(), r @ r
    for it in range(len(b)):
        if rr <= tol * tol * (b @ b):
            return it
        ap = a @ p
        alpha = rr / (p @ ap)
        y += alpha * p
        r -= alpha * ap
        r -= c * (c @ r) / (c @ c)
        rr, rr_old = r @ r, rr
        p = r + (rr / rr_old) * p
    return len(b)


def test_newton_step_from_the_load_row_start_equals_the_minimum_norm_start():
    """The step started from y = beta f / S (its product from the known K f) and the one
    started from the minimum-norm point solve the same system: equal to the CG tolerance,
    and both equal the dense solve x = (I + K F')^-1 (r0 + w dZ) with the load row."""
    inf = _influence()
    ij, delta, s, w = _bordered(300, 6)
    k, _c = _dense(inf, ij)
    f = normal_force(delta, 5.5e10, 2.5e-6)
    r0 = np.random.default_rng(7).normal(scale=1e-12, size=len(ij))
    err = 1e-4 * f.sum()
    g = inf.grid(ij)
    dz1, x1, _ = newton_step(g, s, r0, w, err, 1e-11, f=f, kf=k @ f)
    dz2, x2, _ = newton_step(g, s, r0, w, err, 1e-11)
    np.testing.assert_allclose(x1, x2, rtol=0, atol=1e-8 * np.max(np.abs(x2)))
    assert dz1 == pytest.approx(dz2, rel=1e-8)
    # the dense reference: (I + K F') x = r0 + w dZ, (F' w) . x = err
    fp = s * s
    kkt = np.block([[np.eye(len(ij)) + k * fp[None, :], -w[:, None]], [(fp * w)[None, :], np.zeros((1, 1))]])
    ref = np.linalg.solve(kkt, np.append(r0, err))
    np.testing.assert_allclose(x1, ref[:-1], rtol=0, atol=1e-7 * np.max(np.abs(ref[:-1])))
    assert dz1 == pytest.approx(ref[-1], rel=1e-7)


def test_contact_vectors_are_the_unit_centre_line_and_its_x_tangent():
    """n = d/|d|, t = (e_x - n_x n)/|e_x - n_x n| (unit, normal to n, in the plane of n and
    e_x, t_x > 0), direction n + mu t, written out in numpy."""
    rng = np.random.default_rng(8)
    dx, dy = rng.uniform(-5e-5, 5e-5, 50), rng.uniform(-5e-5, 5e-5, 50)
    pz_rel = -rng.uniform(0, 1e-7, 50)
    r_sum, zeta = 5e-3 + rng.uniform(3e-6, 8e-6, 50), 3e-7      # each bump its own R_k + R_s
    idx = np.arange(0, 50, 3)
    mu = rng.uniform(0, 0.5, len(idx))
    n, t, direction = hs_loops.contact_vectors(dx, dy, pz_rel, r_sum, zeta, idx, mu)
    d = np.column_stack([dx, dy, pz_rel + zeta - r_sum])[idx]
    n_ref = d / np.linalg.norm(d, axis=1)[:, None]
    t_ref = np.array([1.0, 0.0, 0.0]) - n_ref[:, :1] * n_ref
    t_ref /= np.linalg.norm(t_ref, axis=1)[:, None]
    np.testing.assert_allclose(n, n_ref, rtol=1e-14, atol=1e-16)
    np.testing.assert_allclose(t, t_ref, rtol=1e-12, atol=1e-16)
    np.testing.assert_allclose(np.einsum("ij,ij->i", n, t), 0.0, atol=1e-15)
    np.testing.assert_allclose(direction, n_ref + mu[:, None] * t_ref, rtol=1e-12, atol=1e-16)
    # the frame's z components and rigid interference (the iterations' cheaper pass)
    nz, tz, delta0, top = hs_loops.frame(pz_rel[idx], dx[idx] ** 2 + dy[idx] ** 2, dx[idx], r_sum[idx], zeta)
    assert top == delta0.max()
    np.testing.assert_allclose(nz, n_ref[:, 2], rtol=1e-14)
    np.testing.assert_allclose(tz, t_ref[:, 2], rtol=1e-10, atol=1e-22)
    np.testing.assert_allclose(delta0, r_sum[idx] - np.linalg.norm(d, axis=1), rtol=1e-6, atol=1e-18)


def test_switch_update_follows_the_coating_law_with_flip_pinning():
    """Each contact's state from coating.switched at f_crit when loaded; a flip counted
    unless pinned; pinned at three flips, then mu_high while loaded; the numpy rule
    written out, over random force sequences."""
    rng = np.random.default_rng(9)
    n = 40
    f_crit = rng.uniform(0.8e-3, 1.2e-3, n)         # each bump its own f_crit (its own radius)
    hi, flips, pinned = np.zeros(n, bool), np.zeros(n, np.int64), np.zeros(n, bool)
    hi_r, flips_r, pinned_r = hi.copy(), flips.copy(), pinned.copy()
    for _ in range(12):
        f = np.where(rng.random(n) < 0.2, 0.0, rng.uniform(0.5e-3, 1.5e-3, n))
        changed = hs_loops.update_switches(f, f_crit, hi, flips, pinned, 3)
        want = switched(f, f_crit) & (f > 0.0)
        flip = (want != hi_r) & ~pinned_r
        flips_r += flip
        pinned_r |= flips_r >= 3
        new = np.where(pinned_r, f > 0.0, np.where(flip, want, hi_r))
        assert changed == np.count_nonzero(new != hi_r)
        hi_r = new
        np.testing.assert_array_equal(hi, hi_r)
        np.testing.assert_array_equal(pinned, pinned_r)
    assert pinned.any()


def test_share_update_is_the_pointwise_law_of_the_curved_peak():
    """Each contact's pointwise mu from its force and the curvature under it equals
    coating.pointwise_mu of P_max' / P_crit = (f / f_crit)^(1/3) (1 + kappa R_eff)^(2/3) (the
    curved radius 1/R' = 1/R_eff + kappa at the same force, written out; 1e-13: the kernel
    takes no roots), mu_low below f_crit and at f = 0, hi the Hertz switch of the force; the
    count is of coefficients that moved."""
    from dem_ref.coating import pointwise_mu
    rng = np.random.default_rng(4)
    n, levels = 60, (0.01, 0.5)
    r_eff = rng.uniform(3e-6, 8e-6, n)               # each bump its own radius
    f_crit = 1e-3 * (r_eff / 5e-6) ** 2              # and its f_crit ~ R_eff^2
    f = np.where(rng.random(n) < 0.2, 0.0, rng.uniform(0.2e-3, 5e-3, n))
    kappa = rng.uniform(-2e3, 2e3, n)
    mu_old = pointwise_mu(np.cbrt(f / f_crit) * (1.0 + kappa * r_eff) ** (2.0 / 3.0), *levels)
    mu_old[:10] += 1e-3
    mu, hi = np.empty(n), np.empty(n, dtype=bool)
    changed = hs_loops.update_shares(f, kappa, f_crit, r_eff, *levels, mu_old, mu, hi, 1e-12)
    want = pointwise_mu(np.cbrt(f / f_crit) * (1.0 + kappa * r_eff) ** (2.0 / 3.0), *levels)
    np.testing.assert_allclose(mu, want, rtol=1e-13)
    assert np.all(mu[f == 0.0] == levels[0]) and changed == 10
    np.testing.assert_array_equal(hi, switched(f, f_crit) & (f > 0.0))


def test_start_overlaps_take_the_highest_order_with_all_samples():
    """max(delta0 - U, 0), U through the newest samples that exist: quadratic
    3 u1 - 3 u2 + u3, linear 2 u1 - u2, constant u1; 0 for a bump new to the disc; read
    at the candidates ``sel`` of arrays over all bumps."""
    delta0 = np.full(5, 10.0)
    u1 = np.array([1.0, 1.0, 1.0, np.nan, 1.0, 99.0])
    u2 = np.array([2.0, 2.0, np.nan, 2.0, 2.0, 99.0])
    u3 = np.array([4.0, np.nan, 4.0, 4.0, 4.0, 99.0])
    sel = np.arange(5)
    out, known = hs_loops.start_overlaps(delta0, sel, u1, u2, u3, 2)
    np.testing.assert_array_equal(out, [10.0 - 1.0, 10.0 - 0.0, 10.0 - 1.0, 0.0, 10.0 - 1.0])
    assert known
    np.testing.assert_array_equal(hs_loops.start_overlaps(delta0, sel, u1, u2, u3, 1)[0][:2], [10.0, 10.0])
    np.testing.assert_array_equal(hs_loops.start_overlaps(delta0, sel, u1, u2, u3, 0)[0][:2], [9.0, 9.0])
    out, known = hs_loops.start_overlaps(np.array([0.5, 3.0]), np.array([5, 3]), u1, u2, u3, 0)
    np.testing.assert_array_equal(out, [0.0, 0.0])
    assert known
    assert not hs_loops.start_overlaps(delta0[:1], np.array([3]), u1, u2, u3, 2)[1]


def test_active_system_splits_the_candidates_as_numpy_does():
    rng = np.random.default_rng(10)
    n = 60
    delta = np.where(rng.random(n) < 0.3, 0.0, rng.uniform(0, 1e-8, n))
    h = rng.normal(scale=1e-8, size=n)
    u, f, nz = rng.random(n), rng.random(n), -rng.uniform(0.99, 1.0, n)
    idx, s, hp, w, fa, kf, off_loaded, on_loaded = hs_loops.active_system(delta, h, u, f, nz, 5.5e10,
                                                                                  np.full(n, 2.5e-6))
    ref = np.flatnonzero(h < delta)
    np.testing.assert_array_equal(idx, ref)
    np.testing.assert_allclose(s, np.sqrt(normal_stiffness(delta[ref], 5.5e10, 2.5e-6)), rtol=1e-14)
    np.testing.assert_array_equal(hp, h[ref])
    np.testing.assert_array_equal(w, -nz[ref])
    np.testing.assert_array_equal(fa, f[ref])
    np.testing.assert_array_equal(kf, u[ref])
    off = np.ones(n, bool)
    off[ref] = False
    assert off_loaded == bool(np.any(delta[off] > 0)) and on_loaded == bool(np.any(delta[ref] > 0))
    step = hs_loops.full_step(delta, idx, np.full(len(idx), 7.0))
    np.testing.assert_array_equal(step[ref], 7.0)
    np.testing.assert_array_equal(step[off], -delta[off])


def test_disc_bound_finds_the_farthest_radius_where_a_bump_may_touch():
    """farthest_touch against the bound written out on the same radii: the highest bump 400 nm
    into the slider's sphere (R_sum 5 mm) interferes out to 63 um; the elastic bound of a 1 N
    contact clears it beyond ~55 um."""
    r_sum = 5e-3
    radius, dz = 50e-6, r_sum - 4e-7
    rho_end = math.sqrt(r_sum ** 2 - dz ** 2)
    load, rho_f, rho_c, pi_e, cer = 1.0, 20e-6, 45e-6, math.pi * 5.5e10, 1e-12
    rho = np.linspace(radius, rho_end, 256)
    delta0 = (r_sum ** 2 - rho ** 2 - dz ** 2) / (r_sum + np.sqrt(rho ** 2 + dz ** 2))
    bad = delta0 >= load / (pi_e * (rho + rho_f)) - cer * load / (rho - rho_c)
    got = hs_loops.farthest_touch(radius, rho_end, dz, r_sum, load, rho_f, rho_c, pi_e, cer, 256)
    assert bad.any() and not bad.all()
    assert got == pytest.approx(rho[bad].max(), rel=1e-12)
    assert hs_loops.farthest_touch(radius, rho_end, dz, r_sum, 1e3, rho_f, rho_c, pi_e, 0.0, 256) == -1.0


@pytest.mark.parametrize("lattice, a2", [("hex", (0.5, math.sqrt(3.0) / 2.0)), ("square", (0.0, 1.0))])
def test_lattice_sites_are_every_lattice_site_in_the_rectangle_i_major(lattice, a2):
    """The compiled enumeration against the lattice written out in numpy on a wide index
    box: the same sites in the same (i-major) order, positions equal to lattice_offsets,
    which are i a1 + j a2 rotated (a1 = p (1, 0), a2 = p a2 as docs/model.md section 1 states)."""
    rng = np.random.default_rng(13)
    for _ in range(20):
        p, th = rng.uniform(1e-6, 5e-6), rng.uniform(-1.0, 1.0)
        x0, y0 = rng.uniform(-1e-4, 0.0, 2)
        x1, y1 = x0 + rng.uniform(0, 2e-4), y0 + rng.uniform(0, 2e-4)
        ij, xy = lattice_sites(p, th, lattice, x0, x1, y0, y1)
        n = int(4e-4 / p) + 2
        ii, jj = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1), indexing="ij")
        ref = np.column_stack([ii.ravel(), jj.ravel()])
        pos = lattice_offsets(ref, p, th, lattice)
        rot = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
        by_hand = p * (ref[:, :1] * np.array([1.0, 0.0]) + ref[:, 1:] * np.array(a2)) @ rot.T
        np.testing.assert_allclose(pos, by_hand, rtol=0, atol=1e-12 * p * n)
        inside = (pos[:, 0] >= x0) & (pos[:, 0] <= x1) & (pos[:, 1] >= y0) & (pos[:, 1] <= y1)
        np.testing.assert_array_equal(ij, ref[inside])
        np.testing.assert_array_equal(xy, pos[inside])


def test_neighbour_index_equals_the_id_lookup():
    """neighbour_index against id_index on the sites' ids, sites in lattice_sites' order and shuffled."""
    ij, _xy = lattice_sites(3e-6, 0.0, "hex", -75e-6, 78e-6, -75e-6, 75e-6)
    perm = np.random.default_rng(14).permutation(len(ij))
    for sites in (ij, ij[perm]):
        for step in ([1, 0], [-1, 0], [3, -2], [0, 5]):
            ref = id_index(site_ids(sites), site_ids(sites + np.array(step)))
            np.testing.assert_array_equal(neighbour_index(sites, np.array(step)), ref)
