"""What a reduction's load point needs, estimated from the scene and the load before anything
is built, and the range of loads a model holds in (docs/scenes.md, "Ranges and budgets").

Physical range, every model: the macroscopic contact radius a_c at F_N stays below
MAX_CONTACT_FRACTION = 0.1 of the slider radius R_s. The Hertz laws and the half-space coupling
take the slider as the paraboloid r^2 / (2 R_s); at r = 0.1 R_s the sphere's sag departs from
it by (r / R_s)^2 / 4 = 0.25 % (and the slope is 0.1 rad), and near a_c ~ R_s the slider is
buried. a_c = sqrt(2 R_s (w0 + Dz)) (docs/model.md section 3; bumps a height scatter Dz lifts touch
further out), w0 the series model's approach (tethered: springs and Hertz in series); for the
half-space reduction w0 is the overlap limit's (no tethers) and a_c at least the Hertz radius
of the slider on a flat, (3 F_N R_s / (4 E_eff))^(1/3), which its contact tends to.

Budget: the bumps one slider position solves for, the rectangle PeriodSolver.bumps generates
for the slider's path over a period, x in [-r, P + r], y in [-r, r], r = 1.25 (r_c + x) at the
first position x that needs it (r_c the candidate radius): n = n_A (P + 2 r + p)(2 r + p),
n_A the lattice's areal density (hex 2 / (sqrt(3) p^2), square 1 / p^2; listed sites: their
lattice's, or hex's off any lattice, sites.density_lattice), a row of sites along each edge
included (an upper bound, 1-8 % above the bumps generated). A point above [dem] max_bumps is refused.

Memory (point_bytes): BYTES_PER_BUMP per bump of the region (170 B tethered, 450 B half-space:
sites, warm starts, lattice FFT grids) plus BYTES_PER_STATE = 160 B per contact and slider
position (the states the period average keeps), pi a_c^2 n_A contacts; fitted to the peak
resident memory a solve adds in a fresh process at 1.3e5-1.5e6 bumps and 2-32 positions (the
fit within -10/+13 %). Time: about 20 us (tethered) and 80 us (half-space) per bump and load
point of 8 positions, measured on two shared cores.

The dynamic protocol integrates the particles of the band its slider sweeps
(Dynamic._particles) for (equilibration + sliding time) / dt steps: refused above [dem]
max_bumps particles or [dem] max_steps steps (its sampled trace is at most 32 B per step).

check_point raises BeyondRange (a one-line InputError naming the key and the largest load
allowed); load_limit is the largest load that passes, where the F_trans search stops.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

from .errors import BeyondRange
from .hertz import normal_force, radius_at_force
from .lattice import areal_density
from .sites import density_lattice

if TYPE_CHECKING:
    from .dynamic import Dynamic
    from .params import DemScene, Pattern
    from .period import PeriodSolver

MAX_CONTACT_FRACTION = 0.1          # largest a_c / R_s (module doc)
NAMES = {"tethered": "tethered", "halfspace": "half-space"}
BYTES_PER_BUMP = {"tethered": 170, "halfspace": 450}   # per bump of the region, module doc
BYTES_PER_STATE = 160               # per contact and slider position, module doc
BYTES_PER_PARTICLE = 250            # dynamic: rest sites, u, v, xi, forces, ids, flags
LOAD_RANGE = (1e-12, 1e6)           # N: [load] normal_load's range (dem_ref.params.Load)
REGION_GROWTH = 1.25                # PeriodSolver.bumps' margin on the disc radius


def contact_radius(solver: PeriodSolver, f_n: float) -> float:
    """The predicted macroscopic contact radius a_c [m] of ``solver`` (a PeriodSolver) at load
    f_n [N] (module doc): the tethered model's from its series approach, the half-space
    model's the larger of the overlap limit's and the smooth Hertz radius (it tends to Hertz's
    contact as the load spreads; the tethers' foundation is no elastic half-space)."""
    s, sc = solver.series, solver.scene
    r_s = sc.slider.radius
    w0 = float(s.overlap_w0(f_n))
    if solver.MODEL == "tethered":
        return math.sqrt(2.0 * r_s * (max(w0, s.approach(s.central_force(f_n))) + sc.pattern.height_scatter))
    a_hertz = float(radius_at_force(f_n, solver.c.e_eff, r_s))
    return max(a_hertz, math.sqrt(2.0 * r_s * (w0 + sc.pattern.height_scatter)))


def candidate_bumps(solver: PeriodSolver, f_n: float) -> float:
    """Bumps [-] of the region the solver generates for its candidate disc at f_n [N] over its
    slider positions (module doc; PeriodSolver.bumps' rule, the disc not grown)."""
    r_c = solver._candidate_radius(f_n)
    r = 0.0
    for x in solver.positions:
        if r_c + x > r:
            r = REGION_GROWTH * (r_c + x)
    return region_bumps(solver.scene.pattern, solver.period + 2.0 * r, 2.0 * r)


def point_bytes(solver: PeriodSolver, f_n: float) -> float:
    """The memory [B] a load point f_n [N] adds (module doc): its region's bumps and the
    contact states of its slider positions."""
    p = solver.scene.pattern
    contacts = areal_density(p.pitch, density_lattice(p)) * math.pi * contact_radius(solver, f_n) ** 2
    return (BYTES_PER_BUMP[solver.MODEL] * candidate_bumps(solver, f_n)
            + BYTES_PER_STATE * len(solver.positions) * contacts)


def region_bumps(pattern: Pattern, width: float, height: float) -> float:
    """Lattice sites [-] of the pattern in a width x height [m] rectangle, a row along each edge
    included: n_A (width + p)(height + p)."""
    p = pattern.pitch
    return areal_density(p, density_lattice(pattern)) * (width + p) * (height + p)


def check_point(solver: PeriodSolver, f_n: float) -> None:
    """Raise BeyondRange when load f_n [N] lies beyond ``solver``'s range: the slider buried
    (a_c > MAX_CONTACT_FRACTION R_s) or more candidate bumps than [dem] max_bumps."""
    why = _beyond(solver, f_n)
    if why is not None:
        clause, remedy = why
        raise BeyondRange(f"{clause}; allowed: F_N <= {load_limit(solver):.3g} N for this scene, {remedy}")


def check_bumps(solver: PeriodSolver, n: float, what: str) -> None:
    """Raise BeyondRange when ``n`` bumps (the region about to be generated, ``what``) exceed
    [dem] max_bumps: the guard of the allocation itself, behind check_point's estimate."""
    limit = solver.scene.dem.max_bumps
    if not n <= limit:
        raise BeyondRange(f"[dem] max_bumps = {limit}: {what} holds about {n:.3g} bumps (the "
                          f"{NAMES[solver.MODEL]} reduction); raise max_bumps or lower the load")


def _buried(solver: PeriodSolver, f_n):
    """(why load f_n [N] buries the slider, what else would admit it), or None."""
    a_c = contact_radius(solver, f_n)
    reach = MAX_CONTACT_FRACTION * solver.scene.slider.radius
    if not a_c <= reach:
        return (f"F_N = {f_n:g} N buries the slider: the predicted contact radius {a_c:.3g} m exceeds "
                f"{MAX_CONTACT_FRACTION:g} x [slider] radius = {reach:.3g} m, the small-contact limit of the "
                "Hertz laws", "or a larger slider radius")
    return None


def _beyond(solver: PeriodSolver, f_n):
    """(why load f_n [N] lies beyond the solver's range, what else would admit it), or None."""
    sc = solver.scene
    why = _buried(solver, f_n)
    if why is not None:
        return why
    n = candidate_bumps(solver, f_n)
    if not n <= sc.dem.max_bumps:
        return (f"[dem] max_bumps = {sc.dem.max_bumps}: F_N = {f_n:g} N needs about {n:.3g} candidate bumps "
                f"(the {NAMES[solver.MODEL]} reduction, ~{_gb(point_bytes(solver, f_n))})",
                "or raise max_bumps")
    return None


def load_limit(solver: PeriodSolver) -> float:
    """The largest load [N] in [load] normal_load's range that check_point lets ``solver``
    solve (bisection in ln F to 1e-6: both criteria grow with the load); kept on the solver.
    LOAD_RANGE[0] when even that is beyond."""
    cached = solver.__dict__.get("_load_limit")
    if cached is None:
        cached = solver._load_limit = _largest_load(lambda f: _beyond(solver, f) is None)
    return cached


def _largest_load(ok):
    """The largest load [N] in LOAD_RANGE with ok(load), for ok true below a load and false
    above it (bisection in ln F to 1e-6); LOAD_RANGE[0] when ok is false everywhere."""
    lo, hi = LOAD_RANGE
    if ok(hi):
        return hi
    if not ok(lo):
        return lo
    while hi / lo > 1.0 + 1e-6:
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo


def check_continuum(scene: DemScene, f_n: float) -> None:
    """Raise BeyondRange when load f_n [N] buries the slider in the continuum models: the
    half-space reduction's estimate (contact_radius; the continuum's contact is the coupled
    one), on a flat block the Hertz radius alone. Their own budgets are the mesh's and the
    grid's ([mesh] max_nodes, [bem] max_cells)."""
    if scene.pattern.lattice != "flat":
        from .halfspace import HalfSpace
        solver = HalfSpace(scene)
        why = _buried(solver, f_n)
        if why is not None:
            limit = _largest_load(lambda f: _buried(solver, f) is None)
            raise BeyondRange(f"{why[0]}; allowed: F_N <= {limit:.3g} N for this scene, {why[1]}")
        return None
    from .contact import contact_constants
    c = contact_constants(scene.pattern, scene.material, scene.slider, scene.coating)
    a = float(radius_at_force(f_n, c.e_eff, scene.slider.radius))
    reach = MAX_CONTACT_FRACTION * scene.slider.radius
    if not a <= reach:
        f_max = float(normal_force(reach ** 2 / scene.slider.radius, c.e_eff, scene.slider.radius))
        raise BeyondRange(f"F_N = {f_n:g} N buries the slider: its Hertz contact radius {a:.3g} m exceeds "
                          f"{MAX_CONTACT_FRACTION:g} x [slider] radius = {reach:.3g} m, the small-contact limit "
                          f"of the Hertz laws; allowed: F_N <= {f_max:.3g} N for this scene")


def check_dynamic(dynamic: Dynamic, f_n: float, dt: float | None = None, reach: float | None = None) -> None:
    """Raise BeyondRange when the dynamic protocol at f_n [N] with time step dt [s] (None: the
    scene's fixed one; unknown under timestep_rule = 'stability' until the start state) and
    particle reach [m] (None: 1.3 a_c + 3 p from the estimate a_c) needs more particles than
    [dem] max_bumps or more steps than [dem] max_steps."""
    sc, d = dynamic.scene, dynamic.scene.dem
    p = sc.pattern.pitch
    check_point(dynamic.qs, f_n)
    if reach is None:
        reach = 1.3 * contact_radius(dynamic.qs, f_n) + 3.0 * p
    slide = d.sliding_velocity * d.sliding_time
    n = region_bumps(sc.pattern, slide + 2.0 * reach + 4.0 * p, 2.0 * reach)
    if not n <= d.max_bumps:
        raise BeyondRange(f"[dem] max_bumps = {d.max_bumps}: the dynamic run at F_N = {f_n:g} N sweeps about "
                          f"{n:.3g} particles ({slide:.3g} m of sliding, ~{_gb(n * BYTES_PER_PARTICLE)}); "
                          "raise max_bumps, or lower sliding_time, sliding_velocity or the load")
    if dt is None and d.timestep_rule == "stability":
        return
    dt = d.timestep if dt is None else dt
    steps = (d.equilibration_time + d.sliding_time) / dt
    if not steps <= d.max_steps:
        raise BeyondRange(f"[dem] max_steps = {d.max_steps}: the dynamic run at F_N = {f_n:g} N takes "
                          f"{steps:.3g} steps of {dt:.3g} s; raise max_steps, or lower equilibration_time "
                          "and sliding_time, or raise the time step")


def _gb(n_bytes):
    return f"{n_bytes / 1e9:.2g} GB" if n_bytes >= 1e8 else f"{n_bytes / 1e6:.2g} MB"
