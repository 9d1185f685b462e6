"""The dynamic protocol against the quasi-static solver, and each cheaper setting against the plain one.

Protocol times are shortened here (the full 20 + 100 us runs are in the slow test and
bench/dem.py); the comparisons hold because the slider settles within a few us
(global damping tau = 1 us) and friction is averaged over several lattice periods.
"""
import pytest

from dem_ref.dynamic import Dynamic
from dem_ref.quasistatic import QuasiStatic

FAST = {"timestep_rule": "stability", "stability_fraction": 0.1, "start": "equilibrium",
        "equilibration_time": "2 us", "sliding_time": "12 us"}


def _dyn(scene_factory, f_n, p_crit="4 GPa", **dem):
    sc = scene_factory(coating={"p_crit": p_crit, "friction_rule": "pointwise"}, dem=dict(FAST, **dem))
    return Dynamic(sc).solve(f_n), sc


@pytest.mark.parametrize("p_crit", ["2 GPa", "4 GPa"])
@pytest.mark.parametrize("f_n", [0.01, 0.1])
def test_dynamic_matches_quasistatic(scene_factory, f_n, p_crit):
    """Under the pointwise rule. At 0.1 N and 2 GPa (9x F_trans, ~60 % of the contacts above
    P_crit) the COF is set by the contacts' mu: there it must agree within 1 % (measured
    0.07 %; the 12 us pull averages four lattice periods)."""
    dyn, sc = _dyn(scene_factory, f_n, p_crit)
    qs = QuasiStatic(sc).solve(f_n)
    assert dyn.extra["leaks"] == 0
    assert dyn.cof == pytest.approx(qs.cof, rel=0.01 if qs.switched else 0.03)
    assert dyn.n_contacts == pytest.approx(qs.n_contacts, rel=0.03)


def test_dynamic_takes_each_bumps_own_radius(tmp_path):
    """Bumps of their own radius (docs/model.md section 1): a sites file of the hex lattice
    with every other row of 6 um bumps among the 5 um ones (periodic along the slide, so one
    pitch of quasi-static positions is the period). The dynamic protocol under the pointwise
    rule at 0.1 N (9x F_trans) equals the quasi-static reduction on the same bumps within 1 %
    (as on the plain lattice above; measured 0.06 %), while the plain lattice's COF differs
    by more than that (measured +18 %: the radii matter here)."""
    import numpy as np

    from continuum.scene import from_dict, load
    from dem_ref.lattice import lattice_sites
    p, half = 3e-6, 120e-6
    ij, xy = lattice_sites(p, 0.0, "hex", -half, half, -half, half)[:2]
    radius = np.where(ij[:, 1] % 2 == 0, 5e-6, 6e-6)
    rows = [f"{x * 1e6:.6f}, {y * 1e6:.6f}, {r * 1e6:g}" for (x, y), r in zip(xy, radius)]
    (tmp_path / "rows.csv").write_text("\n".join(["x [um], y [um], radius [um]"] + rows) + "\n")
    coating = '[coating]\np_crit = "2 GPa"\nfriction_rule = "pointwise"\n'
    dem = "[dem]\n" + "\n".join(f"{k} = {v!r}".replace("'", '"') for k, v in FAST.items()) + "\n"
    (tmp_path / "rows.toml").write_text(f'[pattern]\nlattice = "sites"\nsites = "rows.csv"\n{coating}{dem}')
    sc = load(tmp_path / "rows.toml")
    dyn = Dynamic(sc).solve(0.1)
    qs = QuasiStatic(sc).solve(0.1)
    plain = QuasiStatic(from_dict({"coating": {"p_crit": "2 GPa", "friction_rule": "pointwise"}})).solve(0.1)
    assert dyn.extra["leaks"] == 0
    assert dyn.cof == pytest.approx(qs.cof, rel=0.01)
    assert dyn.n_contacts == pytest.approx(qs.n_contacts, rel=0.03)
    assert abs(plain.cof / qs.cof - 1) > 0.03


def test_near_window_equals_all_particles(scene_factory):
    near, _ = _dyn(scene_factory, 0.01, integrate="near", sliding_time="8 us")
    full, _ = _dyn(scene_factory, 0.01, integrate="all", sliding_time="8 us")
    assert near.cof == pytest.approx(full.cof, rel=0.02)
    assert near.n_contacts == pytest.approx(full.n_contacts, rel=0.02)


@pytest.mark.slow      # 17 s: an option's equivalence, kept out of the 10-minute default suite
def test_stability_timestep_equals_paper_timestep(scene_factory):
    """dt = 0.1 * 2/omega_max (~4e-11 s at 10 mN) against the paper's 1e-11 s."""
    big, _ = _dyn(scene_factory, 0.01, sliding_time="5 us")
    paper, _ = _dyn(scene_factory, 0.01, sliding_time="5 us", timestep_rule="fixed", timestep="1e-11 s")
    assert big.extra["timestep"] > 3 * paper.extra["timestep"]
    assert big.cof == pytest.approx(paper.cof, rel=0.02)
    assert big.n_contacts == pytest.approx(paper.n_contacts, rel=0.02)


@pytest.mark.slow      # 17 s: an option's equivalence, kept out of the 10-minute default suite
def test_equilibrium_start_equals_contact_start(scene_factory):
    """Starting at the quasi-static state with 2 us of equilibration against the paper's
    touching start with its 20 us."""
    warm, _ = _dyn(scene_factory, 0.01, sliding_time="5 us")
    cold, _ = _dyn(scene_factory, 0.01, sliding_time="5 us", start="contact", equilibration_time="20 us")
    assert warm.cof == pytest.approx(cold.cof, rel=0.02)
    assert warm.n_contacts == pytest.approx(cold.n_contacts, rel=0.02)


def _contact_force(prm, delta, c, xi, touching, v_slide, dt=1e-5):
    """One call of the dynamic protocol's force kernel on one bump under the slider at
    overlap delta [m], the slider moving along x at v_slide [m/s] for one step dt [s] (10 um
    at 1 m/s, far beyond the Mindlin slip distance: full slip): the bump's tangential
    contact force F_t,x [N] (tethers and damping zero) and its Hertz normal force [N]."""
    import numpy as np

    from dem_ref.dynamic import _forces
    one = np.zeros(1)
    fp, stats = np.zeros((1, 3)), np.zeros(6)
    slider = np.array([0.0, c.r_sum - delta])      # centre straight above the bump
    kb = np.array([[c.r_sum, c.r_eff, c.f_crit]])
    _forces(0, 1, one, one.copy(), one.copy(), kb, np.zeros((1, 3)), np.zeros((1, 3)), xi, touching,
            fp, slider, np.array([v_slide, 0.0]), 0.0, prm, dt, stats)
    return fp[0, 0], -fp[0, 2]


def test_the_kernels_mu_switches_on_loading_and_back_on_unloading(scene_factory):
    """The force kernel's own mu (not a recomputation): load one bump past P_crit while it
    slides (|F_t| = mu_high F_n, the Coulomb limit of a contact in full slip), unload it
    below P_crit keeping its tangential history (|F_t| = mu_low F_n: the switch has no
    memory, docs/model.md section 2), load it again (mu_high). The overlaps put the Hertz peak
    pressure at 1.2 and 0.8 P_crit, computed from P_max = (6 F E*^2 / pi^3 R*^2)^(1/3)."""
    import math

    import numpy as np

    from dem_ref.contact import contact_constants
    sc = scene_factory(coating={"p_crit": "2 GPa"})
    co = sc.coating
    c = contact_constants(sc.pattern, sc.material, sc.slider, co)
    prm = np.array([c.e_eff, c.g_eff, 1e-15, 1e-15, 1e-6, 0.0, 0.0, 0.0, 0.0,
                    co.mu_low, co.mu_high, co.p_crit, 1.0, sc.pattern.pitch, 0.0])     # per-bump rule

    def overlap_at(ratio):
        """delta [m] whose Hertz P_max is ratio * P_crit: a = pi R* P / (2 E*), delta = a^2 / R*."""
        a = math.pi * c.r_eff * ratio * co.p_crit / (2.0 * c.e_eff)
        return a * a / c.r_eff

    xi, touching = np.zeros((1, 3)), np.zeros(1, dtype=np.bool_)
    for ratio, v_slide, mu in ((1.2, 1.0, co.mu_high), (0.8, 0.0, co.mu_low), (1.2, 1.0, co.mu_high)):
        ft, fn = _contact_force(prm, overlap_at(ratio), c, xi, touching, v_slide)
        assert fn > 0 and touching[0]
        assert abs(ft) == pytest.approx(mu * fn, rel=1e-9), (ratio, ft / fn)


@pytest.mark.slow
def test_full_paper_protocol_equals_faster_setting(scene_factory):
    """The paper's dt = 1e-11 s over 20 + 100 us against the documented faster setting."""
    sc = scene_factory(coating={"p_crit": "4 GPa"})
    paper = Dynamic(sc).solve(0.01)
    fast, _ = _dyn(scene_factory, 0.01, sliding_time="100 us")
    assert fast.cof == pytest.approx(paper.cof, rel=0.02)
    assert fast.n_contacts == pytest.approx(paper.n_contacts, rel=0.02)
