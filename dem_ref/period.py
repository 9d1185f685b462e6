"""What both quasi-static reductions share (docs/model.md section 2, "Quasi-static limit"):
the equilibrium at one slider position (ContactState), a load point's statistics over the
lattice period (PointResult, period_average) and the solver frame (PeriodSolver: contact
constants, the slider positions along one period, the bump region, the candidate disc, the
F_trans test). The tethered solver (quasistatic.py) and the half-space one (halfspace.py)
subclass PeriodSolver.
"""
from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING, Any

import numpy as np
from numba import njit

from .analytic import series_model
from .contact import BumpConstants, bump_constants, contact_constants
from .errors import InputError
from .lattice import Bumps, period_x
from .sites import lattice_name
from .sizing import REGION_GROWTH, check_bumps, check_point, load_limit, region_bumps
from .transition import BELOW_ONE

if TYPE_CHECKING:
    from .params import DemScene


@dataclass
class ContactState(Mapping[str, Any]):
    """The equilibrium at one slider position (solve_at of both reductions): slider height
    z [m], solver iterations and relative load residual, the candidate disc's radius [m];
    per contact (n,): ids, rest site (x, y) [m], height offset dz [m], normal force [N],
    force direction m = n + mu t, displacement [m] (3,), centre line n, mu, switched, P_max
    [Pa], apex radius bump_radius [m]; the half-space solver adds the local Hertz overlap [m]
    and its separation residual [m]. Read as attributes or, like the dict it replaces, by key."""
    z: float
    iterations: int
    residual: float
    ids: np.ndarray
    site: np.ndarray
    dz: np.ndarray
    force: np.ndarray
    direction: np.ndarray
    displacement: np.ndarray
    normal: np.ndarray
    mu: np.ndarray
    switched: np.ndarray
    pmax: np.ndarray
    radius: float | None = None
    overlap: np.ndarray | None = None
    separation_residual: float | None = None
    bump_radius: np.ndarray | None = None

    def __getitem__(self, key: str) -> Any:
        if key not in self.__dataclass_fields__ or getattr(self, key) is None:
            raise KeyError(key)
        return getattr(self, key)

    def __iter__(self) -> Iterator[str]:
        return iter(self._keys())

    def __len__(self) -> int:
        return len(self._keys())

    def _keys(self) -> list[str]:
        return [f.name for f in fields(self) if getattr(self, f.name) is not None]


@dataclass
class PointResult:
    """One load point: statistics over the slider positions, per-contact arrays of position 0."""
    normal_load: float
    n_contacts: float
    contact_radius: float
    pmax_mean: float
    pmax_std: float
    pmax_max: float
    friction_force: float
    cof: float
    friction_force_x: float
    approach: float
    switched: bool
    wall_time: float
    iterations: int
    contacts: dict = field(default_factory=dict, repr=False)
    extra: dict = field(default_factory=dict)

    def summary(self) -> dict[str, Any]:
        """The per-point keys of results.json (docs/model.md section 2, "Outputs"), SI: every field but the arrays."""
        scalars = {f.name: getattr(self, f.name) for f in fields(self) if f.name not in ("contacts", "extra")}
        return dict(scalars, **self.extra)


class PeriodSolver:
    """What every quasi-static reduction of a scene shares: contact constants, the slider
    positions along one lattice period, the bump region, and the period average.

    A subclass provides ``solve_at(f_n, x, y, z_guess, radius)`` returning the dict of
    per-contact arrays described in QuasiStatic.solve_at, ``_new_bumps(old)`` for its
    per-bump warm-start state, and ``MODEL`` (its name: "tethered", "halfspace"). A load
    beyond the model's range or the scene's [dem] max_bumps is refused before any bump is
    generated (dem_ref.sizing, BeyondRange); ``load_limit()`` is the largest load it takes.
    """

    MODEL = "tethered"
    _load_limit: float                     # set by sizing.load_limit, its first call
    last_superlubric: tuple[float, float, float]    # set by peak_ratio

    def __init__(self, scene: DemScene) -> None:
        p = scene.pattern
        self.lattice = lattice_name(p)         # InputError on a flat surface; None: sites off any lattice
        self.scene = scene
        self.c = contact_constants(scene.pattern, scene.material, scene.slider, scene.coating)
        self.pointwise = scene.coating.friction_rule == "pointwise"
        self.series = series_model(scene.pattern, scene.tethers, scene.slider, self.c)
        period = None if self.lattice is None else period_x(p.pitch, p.orientation, self.lattice)
        self.period = period if period is not None else p.pitch
        m = scene.dem.qs_positions
        self.positions = np.arange(m) * self.period / m
        self._bumps: Bumps | None = None
        self._radius = 0.0
        self._pz = np.zeros(0)              # per bump of self._bumps: its sphere centre's height [m]
        self._kb: BumpConstants             # and its radius' constants (bump_constants)

    def bumps(self, radius: float) -> Bumps:
        """Bumps covering the slider's path over one period with a margin ``radius`` [m]
        (refused beyond [dem] max_bumps before they are generated: sizing.check_bumps)."""
        if self._bumps is None or radius > self._radius:
            r = radius * REGION_GROWTH
            check_bumps(self, region_bumps(self.scene.pattern, self.period + 2.0 * r, 2.0 * r),
                        f"the candidate region of radius {r:.3g} m")
            self._radius = r
            old = self._bumps
            self._bumps = Bumps(self.scene.pattern, -r, self.period + r, -r, r)
            self._pz = self._bumps.centre_heights(self.scene.pattern.bump_radius)
            self._kb = bump_constants(self._bumps.radius, self.scene.slider, self.c, self.scene.coating)
            self._new_bumps(old)
        return self._bumps

    def _new_bumps(self, old: Bumps | None) -> None:
        """Allocate per-bump warm-start state for a new self._bumps (``old``: the previous Bumps or None)."""

    def solve_at(self, f_n: float, x: float, y: float = 0.0, z_guess: float | None = None,
                 radius: float | None = None) -> ContactState:
        """The equilibrium at slider position (x, y) [m] under load f_n [N] (each subclass's)."""
        raise NotImplementedError

    def _candidate_radius(self, f_n: float) -> float:
        """The radius [m] of the first candidate disc at load f_n [N] (each subclass's)."""
        raise NotImplementedError

    def load_limit(self) -> float:
        """The largest load [N] this solver takes (dem_ref.sizing.load_limit)."""
        return load_limit(self)

    def _in_disc(self, f_n: float, x: float, y: float, radius: float | None,
                 solve: Callable[[Bumps, np.ndarray], tuple[float, Any]]) -> tuple[Bumps, np.ndarray, float, Any]:
        """Run ``solve(bumps, sel) -> (Z, result)`` on the bumps ``sel`` of the candidate disc
        around (x, y), enlarged until it provably holds every contact (``_disc_short``).
        Returns (bumps, sel, radius, result)."""
        if not f_n > 0:
            raise InputError(f"load.normal_load = {f_n!r} N: must be > 0")
        check_point(self, f_n)
        radius = radius or self._candidate_radius(f_n)
        for _attempt in range(20):
            b = self.bumps(radius + abs(x))
            sel = np.nonzero((b.xy[:, 0] - x) ** 2 + (b.xy[:, 1] - y) ** 2 < radius ** 2)[0]
            z, res = solve(b, sel)
            grow = self._disc_short(radius, z, res, x, y)
            if grow is None:
                break
            radius = max(grow, 1.25 * radius)
        return b, sel, radius, res

    def _reach_bound(self) -> tuple[float, float]:
        """(R_s + R_max [m], centre height [m] of a bump of the largest radius R_max whose apex
        is the highest): no bump reaches farther from the slider axis at any slider height
        than that one (R_s^2 - g^2 + 2 R_k (R_s - g), g the slider centre's height above
        the apex, grows with R_k and falls with g). With one radius, R + R_s and max pz."""
        assert self._bumps is not None, "bumps() first"
        radius = self._bumps.radius
        r_max = float(np.max(radius))
        return r_max + self.scene.slider.radius, float(np.max(self._pz + (radius - r_max)))

    def _disc_short(self, radius, z, res, x, y):
        """None when no bump outside the disc of ``radius`` [m] can touch at slider height z
        [m]: none has a rigid overlap (outside, tethers only push bumps away; _reach_bound);
        else a larger radius to try."""
        r_sum, top = self._reach_bound()
        return None if r_sum ** 2 < radius ** 2 + (z - top) ** 2 else 1.5 * radius

    def solve(self, f_n: float) -> PointResult:
        """One load point: solve every slider position along the period and average."""
        t0 = time.perf_counter()
        z_guess, radius, states = None, None, []
        for x in self.positions:
            st = self.solve_at(f_n, x, 0.0, z_guess, radius)
            z_guess, radius = st["z"], st["radius"]
            states.append(st)
        return period_average(f_n, states, self.positions, self.c.r_sum, t0,
                              dict(friction_rule=self.scene.coating.friction_rule))

    def peak_ratio(self, f_n: float) -> float:
        """The largest P_max / P_crit at load f_n [N] over solve()'s slider positions, in its
        order, stopping at the first position with a switched contact (the F_trans search's
        test; the period average is not needed). At least 1 when a contact switched (then
        a lower bound of the largest ratio), below 1 otherwise, so that
        ``peak_ratio(f) < 1`` is exactly ``superlubric(f)``. A superlubric load also sets
        ``last_superlubric`` = (f_n, the contacts averaged over the positions, the largest
        P_max [Pa]): solve(f_n)'s n_contacts and pmax_max, without the second solve."""
        z_guess = radius = None
        worst, p_crit, counts = 0.0, self.scene.coating.p_crit, []
        for x in self.positions:
            st = self.solve_at(f_n, x, 0.0, z_guess, radius)
            z_guess, radius = st["z"], st["radius"]
            self._check_range(f_n, st)
            counts.append(len(st["pmax"]))
            if len(st["pmax"]):
                worst = max(worst, float(np.max(st["pmax"])) / p_crit)
            if st["switched"].any():
                return max(worst, 1.0)
        self.last_superlubric = (f_n, float(np.mean(counts)), worst * p_crit)
        return min(worst, BELOW_ONE)

    def superlubric(self, f_n: float) -> bool:
        """True when no contact reaches P_crit at any slider position along the period."""
        return self.peak_ratio(f_n) < 1.0

    def _check_range(self, f_n, state):
        """Raise a RuntimeError when the state at f_n [N] lies outside the model's range (none here)."""


def period_average(f_n: float, states: Sequence[Mapping[str, Any]], positions: Sequence[float] | np.ndarray,
                   r_sum: float, t0: float, extra: dict[str, Any] | None = None) -> PointResult:
    """The PointResult of the solve_at states at ``positions`` (started at time t0; perf_counter [s])."""
    n = np.array([len(s["force"]) for s in states], dtype=float)
    pm = np.concatenate([s["pmax"] for s in states])
    sums = np.array([_position_sums(s["mu"], s["force"], s["normal"], s["direction"], s["site"],
                                    s["displacement"], x) for s, x in zip(states, positions)])
    diss, fx, rad = sums.T
    s0 = states[0]
    z_top = np.max(s0["dz"]) + r_sum if len(s0["dz"]) else np.nan
    friction = float(np.mean(diss))
    contacts = {k: s0[k] for k in ("ids", "site", "dz", "force", "direction", "displacement",
                                   "normal", "mu", "pmax")}
    contacts["slider"] = np.array([positions[0], 0.0, s0["z"]])
    return PointResult(
        normal_load=float(f_n), n_contacts=float(n.mean()), contact_radius=float(np.mean(rad)),
        pmax_mean=float(pm.mean()), pmax_std=float(pm.std()), pmax_max=float(pm.max()),
        friction_force=friction, cof=friction / f_n, friction_force_x=float(np.mean(fx)),
        approach=float(z_top - s0["z"]), switched=bool(any(s["switched"].any() for s in states)),
        wall_time=time.perf_counter() - t0, iterations=int(sum(s["iterations"] for s in states)),
        contacts=contacts, extra=dict(load_residual=float(max(abs(s["residual"]) for s in states)),
                                      **(extra or {})))


@njit(cache=True)
def _position_sums(mu, force, normal, direction, site, displacement, x):
    """One position's sums for period_average: the friction force sum_i mu_i f_i t_x,i [N]
    (t_x = sqrt(1 - n_x^2), the x component of the unit tangent along +x), the x force
    sum_i f_i m_x,i [N], and the contact radius max_i |r_i + u_i - (x, 0)| [m] (0 without
    contacts)."""
    diss = fx = rad = 0.0
    for k in range(force.size):
        diss += mu[k] * force[k] * math.sqrt(max(1.0 - normal[k, 0] * normal[k, 0], 0.0))
        fx += force[k] * direction[k, 0]
        rad = max(rad, math.hypot(site[k, 0] + displacement[k, 0] - x, site[k, 1] + displacement[k, 1]))
    return diss, fx, rad
