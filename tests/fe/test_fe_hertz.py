"""Normal contact of the continuum model against Hertz (docs/model.md section 4 cross-checks).

Rigid sphere (R_s = 5 mm) on a flat block of composite modulus, 1 mN, quarter model,
P2, graded flat blocks of the mesher (tests/fe_cases.py). Tolerances: the block's finite size adds
about +1.1 a / L to the force (measured: +0.92 % at L = 100 a, +0.34 % at 300 a), so the
blocks here are 1000 a wide and deep (+0.1 %); P2 with 5 elements across the contact
radius is then within 0.2 % in force (measured), leaving the 1 % of the issue for noise
in the grading. Peak pressure and the area-equivalent contact radius converge more
slowly (-0.5 % and -2.4 % measured at 5 elements across a), hence 3 %.
"""
import math

import numpy as np
import pytest
from fe_cases import hertz_reference, hertz_scene, solve_flat

F = 1e-3


def _indentation_scene(delta, **cont):
    return hertz_scene(dict(dict(control="indentation", indentation=delta, sliding="no"), **cont))


def test_hertz_force_pressure_radius_at_hertz_indentation(tmp_path):
    sc = hertz_scene()
    a, p0, delta = hertz_reference(sc, F)
    sc = _indentation_scene(delta)
    model, state, _ = solve_flat(tmp_path / "m", sc, F, n_a=5, width=1000)
    assert state["normal_force"] / F - 1 == pytest.approx(0.0, abs=0.01)
    assert state["pmax_max"] / p0 - 1 == pytest.approx(0.0, abs=0.03)
    assert state["contact_radius_area"] / a - 1 == pytest.approx(0.0, abs=0.03)


def test_load_control_reaches_the_load_and_hertz_approach(tmp_path):
    """Force control: F_N within load_tolerance (1e-4), approach within 1 % of a^2/R
    (0.67 of the force tolerance, F ~ delta^1.5)."""
    sc = hertz_scene(dict(sliding="no"))
    _a, _p0, delta = hertz_reference(sc, F)
    model, state, _ = solve_flat(tmp_path / "m", sc, F, n_a=2.5, width=1000)
    assert state["normal_force"] == pytest.approx(F, rel=1e-4)
    assert float(model.pb.slider.approach.value) == pytest.approx(delta, rel=0.01)


@pytest.mark.slow
def test_force_error_converges_at_first_order_or_better(tmp_path):
    """Three levels, element size halved: fitted order of |F/F_H - 1| >= 0.9. Block
    3000 a (finite-size floor ~0.04 %) so that the discretisation and penalty errors
    (both O(h) for kappa = kappa0 E / h) dominate."""
    sc = hertz_scene()
    _a, _p0, delta = hertz_reference(sc, F)
    sc = _indentation_scene(delta)
    n_as = [0.625, 1.25, 2.5]
    err = []
    for k, n_a in enumerate(n_as):
        _m, state, _ = solve_flat(tmp_path / f"m{k}", sc, F, n_a=n_a, width=3000)
        err.append(abs(state["normal_force"] / F - 1))
    order = -np.polyfit(np.log(n_as), np.log(err), 1)[0]
    print("force errors", err, "order", order)
    assert order >= 0.9


@pytest.mark.slow
def test_penalty_error_at_default_below_half_percent(tmp_path):
    """Error of the finite penalty: F(kappa0) - F(10 kappa0) extrapolated with the O(1/kappa0)
    law (x 10/9), on the coarsest mesh the Hertz tests use (it grows with h / a)."""
    sc0 = hertz_scene()
    _a, _p0, delta = hertz_reference(sc0, F)
    forces = []
    for k, kappa in enumerate([sc0.continuum.penalty, 10 * sc0.continuum.penalty]):
        _m, state, _ = solve_flat(tmp_path / f"p{k}", _indentation_scene(delta, penalty=kappa),
                                  F, n_a=2.5, width=1000)
        forces.append(state["normal_force"])
    err = (forces[1] - forces[0]) / forces[1] * 10 / 9
    print("penalty error", err)
    assert abs(err) < 0.005


@pytest.mark.slow
def test_doubling_the_default_block_changes_the_force_by_less_than_half_a_percent(tmp_path):
    """Far field (docs/meshes.md rule 3): the clamped bottom and the free sides add about
    +1.1 a / L to the force; at the [mesh] default block (L contact radii wide and deep)
    doubling both must move F by less than 0.5 %, the far field's share of the error
    budget (measured: 0.22 % at the default 300, 0.48 % at the former 100). P2, 2.5
    elements across a, at the Hertz indentation."""
    from meshes.params import Mesh
    sc = hertz_scene()
    _a, _p0, delta = hertz_reference(sc, F)
    sc = _indentation_scene(delta)
    width = Mesh().block_width
    assert Mesh().block_depth == width
    forces = []
    for k, w in enumerate([width, 2 * width]):
        _m, state, _ = solve_flat(tmp_path / f"w{k}", sc, F, n_a=2.5, width=w)
        forces.append(state["normal_force"])
    change = forces[0] / forces[1] - 1
    print("block", width, "forces", forces, "change on doubling", change)
    assert abs(change) < 0.005


def test_moment_peak_pressure_converges_at_second_order(tmp_path):
    """The moment estimator (dem_ref.hertz.peak_pressure_from_moments of the FE pressure)
    on the demo Hertz block at levels 0 and 1 (1 and 2 P2 elements per contact radius at
    the centre; every size halves): measured +6.41 % and +1.24 % against Hertz p0 (the nodal
    P_max: -13.4 % and -4.3 %); order log2(6.41 / 1.24) = 2.4. Asserted: order >= 1.8 and
    level 1 within 2 %, against Hertz (the block's far-field error, +0.2 % in force, is
    below both)."""
    from fe_cases import load_mesh, run

    from continuum.scene import load
    sc = load("scenes/demo/hertz.toml")
    _a, p0, _d = hertz_reference(sc, F)
    err = []
    for level in (0, 1):
        _m, state, _ = run(sc, *load_mesh(sc, tmp_path / f"l{level}", level=level), F)
        err.append(state["pmax_max"] / p0 - 1)
    print("moment P_max errors", err)
    assert err[0] > err[1] > 0
    assert math.log2(err[0] / err[1]) >= 1.8
    assert err[1] < 0.02
