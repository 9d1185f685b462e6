"""Bumps of their own radius (docs/model.md section 1, "Bumps of their own") in both
reductions: radii all the lattice's are the lattice bit for bit; a single bump of another
radius follows Hertz of its own R_eff (closed form, not dem_ref.hertz); a larger bump among
its ring-mates at the same apex height takes more load, the total kept."""
import math

import numpy as np
import pytest

from continuum.scene import from_dict, load
from dem_ref.dynamic import Dynamic
from dem_ref.errors import InputError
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
    for f in (1e-3, 3e-2):
        ra, rb = a.solve(f), b.solve(f)
        sa, sb = ra.summary(), rb.summary()
        assert {k: v for k, v in sa.items() if k != "wall_time"} == {k: v for k, v in sb.items() if k != "wall_time"}
        for k in ra.contacts:
            np.testing.assert_array_equal(ra.contacts[k], rb.contacts[k], err_msg=k)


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


def test_the_dynamic_protocol_refuses_radii_of_their_own(tmp_path):
    """The dynamic protocol has one particle radius: another radius on a line is a one-line
    InputError naming the file's line."""
    xy = _lattice(half=30e-6)
    radius = np.full(len(xy), R)
    radius[3] = 6e-6
    sc = _scene(tmp_path, xy, radius, tail='[dem]\nmode = "dynamic"\n', name="other")
    with pytest.raises(InputError, match=r"other.csv line 5: radius 6e-06 m differs from \[pattern\] bump_r") as err:
        Dynamic(sc)
    assert "\n" not in str(err.value)
