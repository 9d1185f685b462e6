"""Listed bumps ([pattern] lattice = "sites", dem_ref/sites.py) in both reductions: a file of
every site of a lattice is that lattice bit for bit; a vacancy hands its load to the others
and the total stays; sites off any lattice (the half-space reduction's dense coupling)
against the lattice solved at the shifted slider position (per-bump radii: test_radii.py)."""
import json

import numpy as np
import pytest
from same_results import assert_same_points

from continuum.scene import from_dict, load
from dem_ref.errors import BeyondRange
from dem_ref.halfspace import HalfSpace
from dem_ref.lattice import Bumps, lattice_sites
from dem_ref.quasistatic import QuasiStatic
from dem_ref.transition import transition_load

P = 3e-6
HALF = 120e-6        # the files cover |x|, |y| <= 120 um: every region the solvers generate here


def _scene(tmp_path, xy, name="sites", tail="", columns="x [um], y [um]", rows=None, digits=6):
    """A scene of lattice = "sites" whose file lists ``xy`` [m] in um to 1e-6 um (``digits``;
    the precision of a lab's CSV: the reductions snap it to the lattice), or the given ``rows``;
    ``tail``: more TOML (other sections)."""
    lines = rows if rows is not None else [f"{x * 1e6:.{digits}f}, {y * 1e6:.{digits}f}" for x, y in xy]
    (tmp_path / f"{name}.csv").write_text("\n".join([columns] + lines) + "\n")
    (tmp_path / f"{name}.toml").write_text(f'[pattern]\nlattice = "sites"\nsites = "{name}.csv"\n{tail}')
    return load(tmp_path / f"{name}.toml")


def _lattice(lattice="hex", half=HALF):
    return lattice_sites(P, 0.0, lattice, -half, half, -half, half)[1]


@pytest.mark.parametrize("cls", [QuasiStatic, HalfSpace])
@pytest.mark.parametrize("lattice", ["hex", "square"])
def test_a_file_of_every_lattice_site_gives_the_lattice_bit_for_bit(tmp_path, cls, lattice):
    """Both reductions on a file listing every site of the hex (square) lattice within 120 um:
    the same point results (every summary number, every contact array) and F_trans, bitwise,
    as lattice = "hex" ("square"): the sites are snapped to the lattice, in its order."""
    ref = from_dict({"pattern": {"lattice": lattice}})
    sites = _scene(tmp_path, _lattice(lattice), tail='[dem]\nqs_positions = 4\n')
    ref = ref.replace({"dem.qs_positions": 4})
    a, b = cls(ref), cls(sites)
    assert b.lattice == lattice and b.period == a.period
    assert_same_points(a, b, (1e-3, 3e-2))
    assert transition_load(cls(ref), 1e-4)["value"] == transition_load(cls(sites), 1e-4)["value"]


@pytest.mark.parametrize("cls", [QuasiStatic, HalfSpace])
@pytest.mark.parametrize("f_n", [1e-3, 3e-2])
def test_a_vacancy_at_the_centre_moves_its_load_to_the_others_and_keeps_the_total(tmp_path, cls, f_n):
    """The hex lattice without its centre bump, slider over the gap, mu = 0 (friction along x
    would tilt the forces off the six-fold symmetry): the vertical load is F_N (1e-9, the
    solvers' load tolerance), every bump carries more than on the full lattice, their gains add
    up to the missing bump's force (1e-4: the contact normals' tilt over the contact,
    (a / R_s)^2 < 1e-4), the six nearest neighbours gain most and equally (1e-9)."""
    xy = _lattice()
    frictionless = "[coating]\nmu_low = 0.0\nmu_high = 0.0\n"
    full = cls(from_dict({"coating": {"mu_low": 0.0, "mu_high": 0.0}})).solve_at(f_n, 0.0)
    st = cls(_scene(tmp_path, xy[np.hypot(*xy.T) > 1e-9], tail=frictionless)).solve_at(f_n, 0.0)
    assert -np.sum(st["force"] * st["direction"][:, 2]) == pytest.approx(f_n, rel=1e-9)
    before = dict(zip(full["ids"].tolist(), full["force"]))
    after = dict(zip(st["ids"].tolist(), st["force"]))
    centre = before.pop(0)
    assert 0 not in after and set(before) <= set(after)
    gain = {k: after[k] - before.get(k, 0.0) for k in after}
    assert min(gain.values()) > 0
    assert sum(gain.values()) == pytest.approx(centre, rel=1e-4)
    r = {k: float(np.hypot(*s)) for k, s in zip(st["ids"].tolist(), st["site"])}
    ring = [k for k in after if abs(r[k] - P) < 1e-12]
    assert len(ring) == 6
    g = np.array([gain[k] for k in ring])
    assert g.min() > max(gain[k] for k in after if r[k] > 1.5 * P)
    assert np.ptp(g) / g.mean() < 1e-9


@pytest.mark.parametrize("cls", [QuasiStatic, HalfSpace])
def test_sites_off_any_lattice_are_the_lattice_under_a_shifted_slider(tmp_path, cls):
    """The hex lattice shifted by (0.9, 0.3) um is on no lattice through the origin: the
    reductions take the sites as listed (the half-space one with its dense coupling,
    influence.DenseInfluence). Slider at the origin = the lattice with the slider at
    (-0.9, -0.3) um: the same forces to 1e-8 of the largest (the solvers' tolerances; dense
    sums against lattice FFTs; sites written to 1e-15 m, whose sag moves an overlap by 1e-8
    of it)."""
    shift = np.array([0.9e-6, 0.3e-6])
    sc = _scene(tmp_path, _lattice(half=80e-6) + shift, digits=9)
    solver = cls(sc)
    assert solver.lattice is None and solver.period == P
    for f in (1e-3, 3e-2):
        got = np.sort(solver.solve_at(f, 0.0)["force"])
        ref = np.sort(cls(from_dict({})).solve_at(f, -shift[0], -shift[1])["force"])
        assert len(got) == len(ref) > 20
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-8 * ref.max())


def test_dense_coupling_refuses_beyond_its_budget(tmp_path):
    """More candidate bumps than [dem] max_dense: a one-line BeyondRange naming the key."""
    shift = np.array([0.9e-6, 0.3e-6])
    sc = _scene(tmp_path, _lattice(half=80e-6) + shift, tail="[dem]\nmax_dense = 50\n")
    with pytest.raises(BeyondRange, match=r"\[dem\] max_dense = 50: .* raise max_dense") as err:
        HalfSpace(sc).solve_at(3e-2, 0.0)
    assert "\n" not in str(err.value)


def test_the_dz_column_lowers_its_bump(tmp_path):
    """dz [nm] per site: the bumps' rest heights are the file's (id 0, the centre, 20 nm low),
    and the centre bump, the most loaded on the plain lattice, carries less than 0.9 of that."""
    xy = _lattice(half=30e-6)
    rows = [f"{x * 1e6:.6f}, {y * 1e6:.6f}, {-20.0 if abs(x) + abs(y) < 1e-9 else 0.0}" for x, y in xy]
    sc = _scene(tmp_path, None, columns="x [um], y [um], dz [nm]", rows=rows)
    b = Bumps(sc.pattern, -10e-6, 10e-6, -10e-6, 10e-6)
    np.testing.assert_allclose(b.dz, np.where(b.ids == 0, -20e-9, 0.0), rtol=1e-12, atol=0)
    for cls in (QuasiStatic, HalfSpace):
        st, ref = cls(sc).solve_at(1e-3, 0.0), cls(from_dict({})).solve_at(1e-3, 0.0)
        centre = dict(zip(st["ids"].tolist(), st["force"])).get(0, 0.0)
        assert centre < 0.9 * dict(zip(ref["ids"].tolist(), ref["force"]))[0] == 0.9 * ref["force"].max()


def test_a_sites_scene_round_trips_through_its_dict_and_keys_on_its_content(tmp_path):
    """Scene.to_dict writes the sites inline (SI, JSON-serialisable, as in results.json) and
    from_dict reads them back to an equal table; another dz gives another table."""
    sc = _scene(tmp_path, _lattice(half=20e-6))
    d = sc.to_dict()
    text = json.dumps(d)
    again = from_dict({k: v for k, v in json.loads(text).items() if k not in ("sweep", "name")})
    assert again.pattern.sites == sc.pattern.sites and again.pattern == sc.pattern
    assert len(d["pattern"]["sites"]["x"]) == len(sc.pattern.sites)
    changed = dict(d["pattern"]["sites"], dz=[1e-9] * len(sc.pattern.sites))
    assert from_dict({"pattern": {"lattice": "sites", "sites": changed}}).pattern.sites != sc.pattern.sites
