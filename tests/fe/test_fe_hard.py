"""The issue's hard cases: each converges to a checked answer or ends in a one-line
ConvergenceError naming the fix, with its iterations recorded (docs/model.md section 4).

Single apex: at 1 uN only the central bump of the paper's lattice touches (its Hertz
approach a^2 / R = 0.33 nm stays below the slider's rise of p^2 / (2 R_s) = 0.9 nm over
the first ring), so its microcontact is a Hertz contact of the bump (radius R, in series
with the 5 mm slider: R_eff = R R_s / (R + R_s)) on the FE's E* = E' / (1 - nu^2):
    a = (3 F R_eff / (4 E*))^(1/3) = 41 nm,  p0 = 3 F / (2 pi a^2) = 0.28 GPa.
P2 with 4 elements across a (apex_size 0.25): peak pressure within
3 % (the flat Hertz test measured -0.5 % at 5 elements), the bump's force = F_N.
"""
import math

import numpy as np
import pytest
from fe_cases import load_mesh, run
from scipy.integrate import trapezoid

from continuum.fe.newton import ConvergenceError

F1 = 1e-6
# coarse P1 variant (2 elements per microcontact radius): for checks that hold at any resolution
COARSE_P1 = dict(continuum=dict(element_order=1), mesh=dict(apex_size=0.5, far_size=0.3, growth=0.5))


def apex_scene(continuum=None, coating=None, load=F1, pattern=None, mesh=None):
    from continuum.scene import from_dict
    return from_dict({"load": {"normal_load": [load]}, "continuum": dict(continuum or {}),
                      "coating": dict(coating or {}), "pattern": dict(pattern or {}),
                      "mesh": dict(mesh or {})}, name="fe-hard")


def solve(scene, out_dir, force=F1):
    from continuum.studies.fe import resolve_slide
    scene = resolve_slide(scene)
    return run(scene, *load_mesh(scene, out_dir), force)


def bump_hertz(model, force):
    """(a, p0) of the central bump's Hertz contact with the slider at ``force``."""
    r, rs = model.scene.pattern.bump_radius, model.scene.slider.radius
    r_eff = r * rs / (r + rs)
    a = (3 * force * r_eff / (4 * model.e_star)) ** (1 / 3)
    return a, 3 * force / (2 * math.pi * a * a)


@pytest.mark.slow
def test_single_apex_is_hertz_of_its_own_force(tmp_path):
    """The moment estimate of the apex's peak pressure (its own field's force and second
    moments, no Hertz force law) against Hertz of its own force: 1 % (the estimator's error
    on the flat Hertz block is -0.07 % at 4 elements per radius, the default apex size here).
    Measured before the estimator: nodal P_max -0.08 %, 45k DOFs, 69 s."""
    model, state, _ = solve(apex_scene(dict(sliding="no"), mesh=dict(apex_size=0.25, growth=0.3)),
                            tmp_path)
    b = state["bumps"]
    touching = b["force"] > 0
    assert list(b["ids"][touching]) == [0]
    assert float(np.sum(b["images"] * b["force"])) == pytest.approx(state["normal_force"], rel=1e-9)
    a, p0 = bump_hertz(model, state["normal_force"])
    print("pmax_moment / p0 - 1", b["pmax_moment"][0] / p0 - 1, "nodal", b["pmax_nodal"][0] / p0 - 1,
          "a", b["contact_radius"][0] / a - 1, "newton", model.counters)
    assert b["pmax_moment"][0] / p0 - 1 == pytest.approx(0.0, abs=0.01)


@pytest.mark.slow
def test_single_apex_sliding_at_mu_high(tmp_path):
    """mu = mu_high = 0.5 everywhere: full sliding at F_t = 0.5 F_N (1e-3 relative), coarse
    P1 (on P2 with 4 elements per radius, 90k DOFs, it takes over 8 minutes)."""
    sc = apex_scene(COARSE_P1["continuum"], coating=dict(mu_low=0.5, mu_high=0.5),
                    mesh=COARSE_P1["mesh"])
    model, state, _ = solve(sc, tmp_path)
    cof = (state["friction_force"] - state["friction_force_normal_part"]) / state["normal_force"]
    print("cof", cof, model.counters)
    assert state["slip_fraction"] > 0.999
    assert cof == pytest.approx(0.5, rel=1e-3)


def _one_line_or_result(call):
    """Run ``call``; a ConvergenceError must be one line naming the keys to change."""
    try:
        return call(), None
    except ConvergenceError as exc:
        msg = str(exc)
        assert "\n" not in msg and "allowed fixes" in msg
        return None, msg


@pytest.mark.slow
def test_penalty_1e4_times_the_default_converges_or_says_so(tmp_path):
    """kappa0 = 1e6 against the default 100 on the same coarse P1 mesh (2 elements per
    microcontact radius): either a one-line ConvergenceError after step cutting or F_N
    reached and the bump's P_max within 5 % of the default penalty's (the penalty error
    is O(h / (a kappa0)): 1.4 % at kappa0 = 10, docs/continuum.md). On P2 with 4
    elements per radius (45k DOFs) this case ran over 10 minutes without ending."""
    coarse = dict(apex_size=0.5, far_size=0.3, growth=0.5)
    results = []
    for k, kappa in enumerate([100.0, 1e6]):
        sc = apex_scene(dict(sliding="no", penalty=kappa, element_order=1), mesh=coarse)
        out, err = _one_line_or_result(lambda: solve(sc, tmp_path / f"k{k}"))
        print(f"penalty {kappa:g}:", err or out[0].counters)
        results.append(out)
    assert results[0] is not None, "the default penalty must converge"
    if results[1] is not None:
        assert results[1][1]["normal_force"] == pytest.approx(F1, rel=1e-4)
        p_def, p_hard = (r[1]["bumps"]["pmax"][0] for r in results)
        assert p_hard == pytest.approx(p_def, rel=0.05)



def smoothed_switch_share(tc, w):
    """Share of a Hertz load carried above p_crit under the tanh step (friction.py):
    S = int_0^1 3 t^2 (1 + tanh((t - tc) / w)) / 2 dt, t = p / p0, tc = p_crit / p0,
    w = smoothing p_crit / p0 (p dA / F = 3 t^2 dt for p = p0 sqrt(1 - r^2 / a^2))."""
    t = np.linspace(0.0, 1.0, 400001)
    return float(trapezoid(3 * t * t * 0.5 * (1 + np.tanh((t - tc) / w)), t))


# the FE's peak pressure is within this of Hertz (P2, 5 elements across a: -0.3 to -0.5 %,
# docs/continuum.md); at p_crit = p0 the share above p_crit moves by ~1.5 x that
P0_ERROR = 0.01


@pytest.mark.slow
def test_p_crit_at_the_peak_pressure(tmp_path):
    """Flat Hertz (P2, 5 elements across a, half model), pointwise mu on the projected
    pressure, p_crit = the Hertz p0: the switch sits on the contact's centre, where the
    lagged mu fixed point oscillates (Aitken relaxation, model.py). Either a one-line
    ConvergenceError, or full sliding with mu_low <= COF <= mu_high and COF within the
    analytic smoothed-switch integral for a peak pressure p0 (1 +- P0_ERROR): the sharp
    step gives mu_low here (no load above p0); the tanh step of width w = 0.02 p_crit adds
    (mu_high - mu_low) 3 w ln2 / 2 = +0.0102 (COF 0.0200). Measured: COF 0.01681 (band
    0.0146 to 0.0286), 17 solves, 9 mu re-solves, 86 s (with the load-weighted settling
    test; 0.01687 and 19 re-solves on the largest nodal move); at 2.5 elements across a
    (before Aitken) 0.01664."""
    from fe_cases import hertz_reference, hertz_scene, solve_flat
    f, mu1, mu2, smoothing = 1e-3, 0.01, 0.5, 0.02
    _a, p0, _d = hertz_reference(hertz_scene(), f)
    sc = hertz_scene(dict(smoothing=smoothing, mu_pressure="projected"),
                     coating=dict(mu_low=mu1, mu_high=mu2, p_crit=p0, friction_rule="pointwise"))
    out, err = _one_line_or_result(lambda: solve_flat(tmp_path / "m", sc, f, n_a=5, width=300))
    if err is not None:
        print("p_crit = p0:", err)
        return
    model, state, _ = out
    cof = (state["friction_force"] - state["friction_force_normal_part"]) / state["normal_force"]
    band = sorted(mu1 + (mu2 - mu1) * smoothed_switch_share(1 / (1 + e), smoothing / (1 + e))
                  for e in (-P0_ERROR, P0_ERROR))
    ref = mu1 + (mu2 - mu1) * smoothed_switch_share(1.0, smoothing)
    print("p_crit = p0: cof", cof, "ref", ref, "band", band, model.counters)
    assert state["slip_fraction"] > 0.999
    assert mu1 <= cof <= mu2
    assert band[0] <= cof <= band[1]


SCATTER = 0.25e-6    # 5 % of R = 5 um
SCATTER_SEED = 1     # dz of the centre -240 nm, its six neighbours +26 to +236 nm
NEIGHBOURS = np.array([[0, 0], [1, 0], [-1, 0], [0, 1], [0, -1], [1, -1], [-1, 1]])


@pytest.mark.slow
def test_height_scatter_centre_open_and_contacts_match_the_reduction(tmp_path):
    """Height scatter 5 % of R, seed 1, 0.1 mN, coarse P1 (2 elements per microcontact
    radius, block 20 a_c, bumps meshed within 1.2 a_c: the scatter forbids the mirror
    cuts, so this is the full model; P2 or the default 1.5 a_c doubles the DOFs). The
    central bump sits 240 nm below the lattice's mean and below all six neighbours, far
    more than a bump's Hertz approach (~3 nm at 0.1 mN), so it must carry no force; the
    FE's set of bumps in contact must equal the tethered reduction's (dem_ref quasistatic,
    the scene's K_z), which depends on the heights, not on K_z, when they differ by tens
    of nm. Measured: 19.3k nodes, 58k DOFs, 43 bumps meshed; both models touch bumps 7
    and 47 (FE 75.8 / 24.2 uN, reduction 69.4 / 30.6 uN: the per-bump split is not
    asserted, it depends on K_z); 17 solves, 87 Newton / 2101 linear iterations, about
    3 min."""
    from fe_cases import COARSE

    from dem_ref.lattice import height_offsets
    from dem_ref.quasistatic import QuasiStatic
    load = 1e-4
    dz = height_offsets(NEIGHBOURS, SCATTER, SCATTER_SEED)
    assert dz[0] < dz[1:].min(), "the seed must put the central bump below its neighbours"
    sc = apex_scene(dict(element_order=1, sliding="no"), load=load,
                    pattern=dict(height_scatter=SCATTER, seed=SCATTER_SEED),
                    mesh=dict(COARSE, safety_factor=1.2))
    model, state, _ = solve(sc, tmp_path, force=load)
    b = state["bumps"]
    touching = b["force"] > 0
    fe_set = sorted(b["ids"][touching].tolist())
    dem = QuasiStatic(sc).solve_at(load, 0.0, 0.0)
    dem_set = sorted(dem["ids"][dem["force"] > 0].tolist())
    print("scatter: FE", fe_set, b["force"][touching], "reduction", dem_set, dem["force"],
          "dofs", model.dofs(), model.counters)
    assert model.post.symmetry == "none"
    assert state["normal_force"] == pytest.approx(load, rel=1e-4)
    assert float(np.sum(b["images"] * b["force"])) == pytest.approx(state["normal_force"], rel=1e-9)
    assert 0 in b["ids"].tolist() and b["force"][b["ids"] == 0][0] == 0.0
    assert 0 not in dem_set
    assert fe_set == dem_set
