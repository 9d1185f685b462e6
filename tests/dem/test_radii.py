"""Bumps of their own radius (docs/model.md section 1, "Bumps of their own") in both
reductions: radii all the lattice's are the lattice bit for bit; a single bump of another
radius follows Hertz of its own R_eff (closed form, not dem_ref.hertz); a larger bump among
its ring-mates at the same apex height takes more load, the total kept."""
import math

import numpy as np
import pytest
from same_results import assert_same_points

from continuum.scene import from_dict, load
from dem_ref.halfspace import HalfSpace
from dem_ref.lattice import Bumps, lattice_sites
from dem_ref.quasistatic import QuasiStatic

P, R, R_S = 3e-6, 5e-6, 5e-3
E_STAR = 100e9 / (2.0 * (1.0 - 0.3 ** 2))      # E_eff of the defaults: two bodies of E = 100 GPa, nu = 0.3
HALF = 120e-6        # the files cover |x|, |y| <= 120 um: every region the solvers generate here
FRICTIONLESS = "[coating]\nmu_low = 0.0\nmu_high = 0.0\n"


def _scene(tmp_path, xy, radius, dz=None, tail="", name="radii"):
    """A lattice = "sites" scene listing ``xy`` [m] with radii ``radius`` [m] (and dz [m])."""
    cols = "x [um], y [um], radius [um]" + (", dz [nm]" if dz is not None else "")
    rows = [f"{x * 1e6:.6f}, {y * 1e6:.6f}, {r * 1e6:.9g}" + (f", {z * 1e9:.9g}" if dz is not None else "")
            for (x, y), r, z in zip(xy, radius, dz if dz is not None else radius)]
    (tmp_path / f"{name}.csv").write_text("\n".join([cols] + rows) + "\n")
    (tmp_path / f"{name}.toml").write_text(f'[pattern]\nlattice = "sites"\nsites = "{name}.csv"\n{tail}')
    return load(tmp_path / f"{name}.toml")


def _lattice(half=HALF):
    return lattice_sites(P, 0.0, "hex", -half, half, -half, half)[1]


@pytest.mark.parametrize("cls", [QuasiStatic, HalfSpace])
def test_radii_all_the_lattices_give_the_lattice_bit_for_bit(tmp_path, cls):
    """A radius column of 5 um on every line (= [pattern] bump_radius): every summary number
    and contact array of both loads equal to lattice = "hex"'s, bitwise."""
    xy = _lattice()
    sites = _scene(tmp_path, xy, np.full(len(xy), R), tail="[dem]\nqs_positions = 2\n")
    assert np.all(Bumps(sites.pattern, -5e-6, 5e-6, -5e-6, 5e-6).radius == R)
    a, b = cls(from_dict({"dem": {"qs_positions": 2}})), cls(sites)
    assert_same_points(a, b, (1e-3, 3e-2))


@pytest.mark.parametrize("cls", [QuasiStatic, HalfSpace])
@pytest.mark.parametrize("radius", [3e-6, 8e-6])
def test_a_single_bump_is_hertz_of_its_own_radius(tmp_path, cls, radius):
    """One bump of radius 3 (8) um at the origin, its apex at the plane of R = 5 um bumps,
    frictionless, 1 mN: its local overlap is Hertz's of its own R_eff = R_k R_s / (R_k + R_s),
    delta = (3 F / (4 E* sqrt(R_eff)))^(2/3), and the slider's approach from the apex plane
    is delta plus the bump's other compliance F / K_z (tethered) or c_b F (half-space): both
    closed forms, to 1e-8 (the solvers' load and overlap tolerances, 1e-10, with margin)."""
    f = 1e-3
    sc = _scene(tmp_path, np.zeros((1, 2)), [radius], tail=FRICTIONLESS)
    solver = cls(sc)
    st = solver.solve_at(f, 0.0)
    assert len(st["force"]) == 1 and st["bump_radius"][0] == radius
    r_eff = radius * R_S / (radius + R_S)
    delta = (3.0 * f / (4.0 * E_STAR * math.sqrt(r_eff))) ** (2.0 / 3.0)
    other = f / sc.tethers.k_z if cls is QuasiStatic else solver.c_body * f
    approach = R + R_S - st["z"]            # the apex plane (dz = 0) at R + R_s below the slider's centre
    assert approach == pytest.approx(delta + other, rel=1e-8)
    assert st["pmax"][0] == pytest.approx((6.0 * f * E_STAR ** 2 / (math.pi ** 3 * r_eff ** 2)) ** (1 / 3), rel=1e-8)
    if cls is HalfSpace:
        assert st["overlap"][0] == pytest.approx(delta, rel=1e-8)


@pytest.mark.parametrize("cls", [QuasiStatic, HalfSpace])
@pytest.mark.parametrize("f_n", [1e-3, 3e-2])
def test_a_larger_bump_takes_more_load_than_its_ring_mates(tmp_path, cls, f_n):
    """The hex lattice with the first-ring bump at (p, 0) of radius 7 um, every apex at the same
    height (dz = 0), frictionless, slider over the centre: that bump carries more than each of
    its five ring-mates (a flatter cap at the same interference is stiffer: k_H ~ sqrt(R_eff));
    the mates mirrored in y carry equal loads (1e-9: symmetry, the solvers' tolerance); the
    vertical load is F_N (1e-9); every other bump carries less than on the plain lattice (the
    large one takes load from all of them)."""
    xy = _lattice()
    big = np.nonzero(np.hypot(xy[:, 0] - P, xy[:, 1]) < 1e-12)[0]
    radius = np.full(len(xy), R)
    radius[big] = 7e-6
    st = cls(_scene(tmp_path, xy, radius, tail=FRICTIONLESS)).solve_at(f_n, 0.0)
    ref = cls(from_dict({"coating": {"mu_low": 0.0, "mu_high": 0.0}})).solve_at(f_n, 0.0)
    assert -np.sum(st["force"] * st["direction"][:, 2]) == pytest.approx(f_n, rel=1e-9)
    force = {tuple(np.round(s / P, 6)): v for s, v in zip(st["site"], st["force"])}
    ring = {k: v for k, v in force.items() if abs(math.hypot(k[0], k[1]) - 1.0) < 1e-6}
    assert len(ring) == 6
    f_big = ring.pop((1.0, 0.0))
    assert f_big > max(ring.values())
    h = round(math.sqrt(3) / 2, 6)
    for x in (0.5, -0.5):
        assert ring[(x, h)] == pytest.approx(ring[(x, -h)], rel=1e-9)
    before = {tuple(np.round(s / P, 6)): v for s, v in zip(ref["site"], ref["force"])}
    assert f_big > before[(1.0, 0.0)]
    assert all(v < before[k] for k, v in force.items() if k != (1.0, 0.0))


GRADED = {"radius_grading": {"to": "8 um", "over": "20 um"}, "height_grading": {"to": "-50 nm", "over": "20 um"}}


def test_a_graded_lattices_bumps_follow_the_grading():
    """radius_grading {to = 8 um, over = 20 um} and height_grading {to = -50 nm, over = 20 um}
    on hex and square: every bump's radius is 5 um + 3 um min(rho / 20 um, 1) and its apex
    offset -50 nm min(rho / 20 um, 1), rho its site's distance from the slider's axis
    (written out here; rounding only)."""
    for lattice in ("hex", "square"):
        sc = from_dict({"pattern": dict(GRADED, lattice=lattice)})
        b = Bumps(sc.pattern, -40e-6, 40e-6, -40e-6, 40e-6)
        t = np.minimum(np.hypot(b.xy[:, 0], b.xy[:, 1]) / 20e-6, 1.0)
        np.testing.assert_allclose(b.radius, 5e-6 + 3e-6 * t, rtol=1e-15)
        np.testing.assert_allclose(b.dz, -50e-9 * t, rtol=1e-15, atol=1e-30)
        assert b.radius.min() == 5e-6 and b.radius.max() == pytest.approx(8e-6, rel=1e-15)


@pytest.mark.parametrize("cls", [QuasiStatic, HalfSpace])
@pytest.mark.parametrize("lattice", ["hex", "square"])
def test_a_grading_to_the_lattices_own_values_is_the_plain_lattice_bit_for_bit(cls, lattice):
    """radius_grading to bump_radius and height_grading to 0 (over 20 um): the same per-bump
    radius and dz as no grading, hence every summary number and contact array of both loads
    equal, bitwise (one code path: the gradings are the per-bump radius and dz)."""
    plain = from_dict({"pattern": {"lattice": lattice}, "dem": {"qs_positions": 2}})
    graded = from_dict({"pattern": {"lattice": lattice, "radius_grading": {"to": "5 um", "over": "20 um"},
                                    "height_grading": {"to": "0 nm", "over": "20 um"}},
                        "dem": {"qs_positions": 2}})
    a, b = cls(plain), cls(graded)
    assert_same_points(a, b, (1e-3, 3e-2))


@pytest.mark.parametrize("cls", [QuasiStatic, HalfSpace])
def test_larger_central_bumps_raise_f_trans(cls):
    """bump_radius 8 um graded to 5 um at 20 um from the axis (the central bumps larger than
    the plain 5 um lattice's, the outer ones the same): F_trans rises, in both reductions (a
    larger bump's peak pressure at a given interference is lower: f ~ sqrt(R_eff), P_max ~
    (f / R_eff^2)^(1/3); docs/model.md section 2); the bumps farther out than 20 um all 5 um."""
    from dem_ref.transition import transition_load
    plain = from_dict({})
    big = from_dict({"pattern": {"bump_radius": "8 um", "radius_grading": {"to": "5 um", "over": "20 um"}}})
    f_plain = transition_load(cls(plain), 1e-3)["value"]
    f_big = transition_load(cls(big), 1e-3)["value"]
    print(f"{cls.MODEL}: F_trans {f_plain:.4g} N plain, {f_big:.4g} N with 8 um central bumps")
    assert f_big > 1.05 * f_plain


@pytest.mark.parametrize("table, needle", [
    ({"to": "8 um"}, r"\[pattern\] radius_grading = keys to: expected a table of to, over"),
    ({"to": "8 um", "over": "-1 um"}, r"\[pattern\] radius_grading.over = '-1 um': out of range"),
    ({"to": "8 kg", "over": "1 um"}, r"\[pattern\] radius_grading.to = '8 kg': wrong dimension"),
    ({"to": "1 um", "over": "1 um"}, r"\[pattern\] radius_grading.to = 1e-06 m: below half the pitch"),
    ("8 um", r"\[pattern\] radius_grading = '8 um': expected a table of to, over"),
])
def test_a_bad_grading_is_a_one_line_error_naming_the_key(table, needle):
    """A missing key, a value out of range, a wrong unit, a radius below p/2, no table: one
    SceneError line naming the key and what it allows."""
    from continuum.scene import SceneError
    with pytest.raises(SceneError, match=needle) as err:
        from_dict({"pattern": {"radius_grading": table}})
    assert "\n" not in str(err.value) and "allowed" in str(err.value)
    with pytest.raises(SceneError, match=r"height_grading with lattice = 'flat': a grading needs a lattice"):
        from_dict({"pattern": {"lattice": "flat", "height_grading": {"to": "1 nm", "over": "1 um"}}})
