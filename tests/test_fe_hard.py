"""The issue's hard cases: each converges to a checked answer or ends in a one-line
ConvergenceError naming the fix, with its iterations recorded (MODEL.md section 4).

Single apex: at 1 uN only the central bump of the paper's lattice touches (its Hertz
approach a^2 / R = 0.33 nm stays below the slider's rise of p^2 / (2 R_s) = 0.9 nm over
the first ring), so its microcontact is a Hertz contact of the bump (radius R, in series
with the 5 mm slider: R_eff = R R_s / (R + R_s)) on the FE's E* = E' / (1 - nu^2):
    a = (3 F R_eff / (4 E*))^(1/3) = 41 nm,  p0 = 3 F / (2 pi a^2) = 0.28 GPa.
P2 with the mesher's default 4 elements across a (apex_size 0.25): peak pressure within
3 % (the flat Hertz test measured -0.5 % at 5 elements), the bump's force = F_N.
"""
import math

import numpy as np
import pytest

from continuum.fe.newton import ConvergenceError
from fe_cases import load_mesh, run

F1 = 1e-6


def apex_scene(continuum=None, coating=None, load=F1, pattern=None, mesh=None):
    from continuum.scene import from_dict
    return from_dict({"load": {"normal_load": [load]}, "continuum": dict(continuum or {}),
                      "coating": dict(coating or {}), "pattern": dict(pattern or {}),
                      "mesh": dict(mesh or {})}, name="fe-hard")


def solve(scene, out_dir, force=F1):
    from continuum.fe_study import resolve_slide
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
    """Measured: P_max -0.02 % from Hertz, 45k DOFs, 39 Newton iterations (2 min shared)."""
    model, state, _ = solve(apex_scene(dict(sliding="no")), tmp_path)
    b = state["bumps"]
    touching = b["force"] > 0
    assert list(b["ids"][touching]) == [0]
    assert float(np.sum(b["images"] * b["force"])) == pytest.approx(state["normal_force"], rel=1e-9)
    a, p0 = bump_hertz(model, state["normal_force"])
    print("pmax / p0 - 1", b["pmax"][0] / p0 - 1, "a", b["contact_radius"][0] / a - 1,
          "newton", model.counters)
    assert b["pmax"][0] / p0 - 1 == pytest.approx(0.0, abs=0.03)


@pytest.mark.slow
def test_single_apex_sliding_at_mu_high(tmp_path):
    """mu = mu_high = 0.5 everywhere: full sliding at F_t = 0.5 F_N (1e-3 relative)."""
    model, state, _ = solve(apex_scene(coating=dict(mu_low=0.5, mu_high=0.5)), tmp_path)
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
    """kappa0 = 1e6: the penalty error falls to ~1e-6 (docs/continuum.md: O(1 / kappa0)),
    so a converged answer must equal the default's within its 0.2 % penalty error."""
    sc = apex_scene(dict(sliding="no", penalty=1e6))
    out, err = _one_line_or_result(lambda: solve(sc, tmp_path))
    print("penalty 1e6:", err or out[0].counters)
    if out is not None:
        model, state, _ = out
        assert state["normal_force"] == pytest.approx(F1, rel=1e-4)
        a, p0 = bump_hertz(model, state["normal_force"])
        assert state["bumps"]["pmax"][0] / p0 - 1 == pytest.approx(0.0, abs=0.03)


@pytest.mark.slow
def test_p_crit_at_the_peak_pressure_slides_at_nearly_mu_low(tmp_path):
    """p_crit = the bump's Hertz p0, pointwise rule: only the centre can switch (p within
    two step widths, 0.04 p_crit, of p0: r < 0.28 a, 11.5 % of the load, there at most
    half switched), so mu_low <= COF <= mu_low + 0.115 (mu_high - mu_low)."""
    probe = apex_scene(dict(sliding="no"))
    mu1, mu2 = 0.01, 0.5
    from continuum.fe.model import substrate_modulus
    e_sub, _ = substrate_modulus(probe)
    r, rs, nu = probe.pattern.bump_radius, probe.slider.radius, probe.material.poisson_ratio
    a = (3 * F1 * (r * rs / (r + rs)) / (4 * e_sub / (1 - nu * nu))) ** (1 / 3)
    p0 = 3 * F1 / (2 * math.pi * a * a)
    sc = apex_scene(coating=dict(mu_low=mu1, mu_high=mu2, p_crit=p0))
    model, state, _ = solve(sc, tmp_path)
    cof = (state["friction_force"] - state["friction_force_normal_part"]) / state["normal_force"]
    print("cof", cof, "pmax/p0", state["pmax_max"] / p0, model.counters)
    assert state["slip_fraction"] > 0.999
    assert mu1 <= cof <= mu1 + 0.115 * (mu2 - mu1)


@pytest.mark.slow
def test_height_scatter_with_the_central_bump_open(tmp_path):
    """Dz = 5 % of R = 0.25 um, seed 1: the central bump sits 240 nm low, its six
    neighbours 26 to 236 nm high, so at 0.3 mN the centre stays open; full model (the
    scatter breaks the mirrors), P1 on a coarse mesh. The caps carry F_N (conservation)."""
    sc = apex_scene(dict(sliding="no", element_order=1), load=3e-4,
                    pattern=dict(height_scatter="0.25 um", seed=1),
                    mesh=dict(apex_size=0.5, block_width=20.0, block_depth=20.0, far_size=0.3,
                              growth=0.5))
    model, state, _ = solve(sc, tmp_path, force=3e-4)
    b = state["bumps"]
    print("touching", b["ids"][b["force"] > 0], model.counters)
    assert model.post.symmetry == "none"
    assert b["force"][list(b["ids"]).index(0)] == 0.0
    assert (b["force"] > 0).sum() >= 2
    assert float(np.sum(b["images"] * b["force"])) == pytest.approx(state["normal_force"], rel=1e-9)
    assert state["normal_force"] == pytest.approx(3e-4, rel=1e-4)
