"""superlub transition: the continuum's F_trans from continuum solves that bracket it.

F_trans is the largest normal load at which every bump's peak pressure stays below P_crit
(docs/model.md section 2). Per slider position x_s (``[continuum] slider_x``: 0 over a bump,
p/2 between two bumps, by default both), the continuum's largest per-bump P_max
(the moment estimator, continuum/fe/postprocess.py) is found at loads that bracket
P_crit, and F_trans is interpolated in log P_max against log F_N between them:

1. seed: the half-space reduction's F_trans at that position (bisection in F_N with the
   slider fixed at x_s; dem_ref.transition.bisect_transition), solved at SEED_SPREAD
   below and above it, on one mesh planned for MESH_SPREAD above the seed (so that the
   bracket's two solves share their discretisation);
2. until one solve lies below P_crit and one above: a secant step in log-log from the two
   nearest solves, overshooting by SEED_SPREAD (at most MAX_SOLVES per position);
3. F_trans = F_lo (P_crit / P_lo)^(1 / s), s = ln(P_hi / P_lo) / ln(F_hi / F_lo);
4. error bar: the relative error of the deciding bump's P_max (the Hertz estimate of its
   FE force, continuum/fe/postprocess.py), carried to F_trans through the slope,
   dF / F = (dP / P) / s (s ~ 0.17: 1 % in P_max is ~6 % in F_trans). dP / P is the larger
   of (a) the shape check at the two bracket solves, |pmax_moment / pmax - 1| of the most
   loaded bump (the field's own moment estimate against the Hertz one), and (b) a third
   of that bump's force change between two mesh levels from a ``superlub refine`` result
   (``--refine DIR``: P ~ f^(1/3)), when given, with (c) the Hertz law's own error, from the
   refine study's finest level or (``--law DIR``) from a converged field at the bracket's
   loads (a boundary-element transition study at level 1), in quadrature with (b).

The governing position is the one with the smallest F_trans. Beside each: the tethered and
half-space reductions' F_trans at the same position and over the whole period (the
value ``superlub dem`` reports). Writes DIR/results.json (kind "transition") and
transition.png; every solve is a cached point (DIR/points), so an interrupted study resumes.
``reanalyse`` (``--reanalyse``) redoes steps 3-4 from the stored solves, solving nothing;
``continuum_f_trans`` applies steps 3-4 to the solves of any load sweep (superlub compare).
"""
from __future__ import annotations

import json
import math
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from continuum.results import machine, versions, write_json
from dem_ref.coating import switched
from dem_ref.halfspace import HalfSpace
from dem_ref.quasistatic import QuasiStatic
from dem_ref.transition import bisect_transition, transition_load

if TYPE_CHECKING:
    from continuum.scene import Scene

SEED_SPREAD = 0.03    # first solves at (1 -/+ 3 %) x the reduction's F_trans
MAX_SOLVES = 6        # continuum solves per position before giving up on a bracket
RTOL = 1e-3           # bisection tolerance of the reductions' F_trans at a position
SLOPE_RANGE = (0.5, 2.0)   # secant slopes allowed, relative to the reduction's
MESH_SPREAD = 0.10         # one mesh per position, planned at 1.1 x the seed


def _say(msg):
    print(msg, file=sys.stderr, flush=True)


def reduction_transition_at(solver, x, p_crit, f_ref, rtol=RTOL):
    """F_N [N] at which the largest P_max of ``solver`` (a QuasiStatic or HalfSpace) with
    the slider fixed at (x, 0) reaches p_crit; f_ref [N] seeds the bracket."""
    def ok(f):
        return not switched(float(np.max(solver.solve_at(f, x, 0.0)["pmax"], initial=0.0)), p_crit)
    lo, hi = 0.5 * f_ref, 2.0 * f_ref
    while not ok(lo):
        lo, hi = 0.5 * lo, lo
    while ok(hi):
        lo, hi = hi, 2.0 * hi
    lo, hi, _ = bisect_transition(ok, lo, hi, rtol)
    return math.sqrt(lo * hi)


def interpolate(below, above, p_crit):
    """(F_trans [N], slope s) between a solve below and one above p_crit, log-log."""
    s = math.log(above["pmax_max"] / below["pmax_max"]) / math.log(above["normal_load"] / below["normal_load"])
    return below["normal_load"] * (p_crit / below["pmax_max"]) ** (1.0 / s), s


def bracket(points, p_crit):
    """(largest solve below p_crit, smallest at or above), either None when missing."""
    above = [p for p in points if switched(p["pmax_max"], p_crit)]
    below = [p for p in points if not switched(p["pmax_max"], p_crit)]
    return (max(below, key=lambda p: p["normal_load"]) if below else None,
            min(above, key=lambda p: p["normal_load"]) if above else None)


def next_load(points, p_crit, slope):
    """The next load [N] to solve while the bracket is open: a log-log secant step from the
    two solves nearest P_crit, its slope kept within SLOPE_RANGE x the reduction's ``slope``
    (a secant across two nearby solves is noisy), overshooting by SEED_SPREAD."""
    pts = sorted(points, key=lambda p: abs(math.log(p["pmax_max"] / p_crit)))[:2]
    if len(pts) == 2 and pts[0]["normal_load"] != pts[1]["normal_load"]:
        a, b = pts
        s = math.log(b["pmax_max"] / a["pmax_max"]) / math.log(b["normal_load"] / a["normal_load"])
        slope = min(max(s, SLOPE_RANGE[0] * slope), SLOPE_RANGE[1] * slope)
    p = pts[0]
    f = p["normal_load"] * (p_crit / p["pmax_max"]) ** (1.0 / slope)
    return f * (1.0 - SEED_SPREAD if switched(p["pmax_max"], p_crit) else 1.0 + SEED_SPREAD)


def bracketed_f_trans(points: Sequence[Mapping[str, Any]], p_crit: float
                      ) -> tuple[float | None, str, tuple[Mapping, Mapping, float] | None]:
    """F_N [N] where max P_max reaches p_crit, log-log interpolated between the solved loads
    that bracket it (``bracket`` and ``interpolate``); failed points are left out.

    Returns (value, "interpolated", (below, above, slope)), or (None, note, None) with the
    note "above"/"below" the load range (or "no points").
    """
    pts = [p for p in points if "error" not in p]
    if not pts:
        return None, "no points", None
    lo, hi = bracket(pts, p_crit)
    if hi is None:
        return None, f"above {max(p['normal_load'] for p in pts):g} N", None
    if lo is None:
        return None, f"below {min(p['normal_load'] for p in pts):g} N", None
    value, s = interpolate(lo, hi, p_crit)
    return value, "interpolated", (lo, hi, s)


def continuum_f_trans(points: Sequence[Mapping[str, Any]], p_crit: float) -> dict:
    """The continuum's F_trans [N] from the solves of a load sweep (superlub compare's
    continuum points), with a relative error bar.

    Between the two loads that bracket P_crit, log P_max is interpolated linearly in log
    F_N (bracketed_f_trans). Error parts, in quadrature: the deciding bump's P_max error
    dP/P (the shape check of the bracket solves, pmax_error) over the bracket's slope s;
    and the interpolation's own error, the shift of the crossing when a quadratic in
    log-log through the bracket and its nearest third solve replaces the line (without a
    third solve the interpolation error is unknown: no error bar). Returns dict(value,
    note, error, range, bracket, parts)."""
    value, note, found = bracketed_f_trans(points, p_crit)
    if value is None or found is None:
        return dict(value=None, note=note)
    lo, hi, s = found
    pts = sorted((p for p in points if "error" not in p), key=lambda p: p["normal_load"])
    d_p, _parts = pmax_error(lo, hi)
    parts = dict(pmax=d_p, slope=s, from_pmax=d_p / s, interpolation=_quadratic_shift(pts, lo, hi, p_crit, value))
    out = dict(value=value, note=note, bracket=[lo["normal_load"], hi["normal_load"]], parts=parts)
    if parts["interpolation"] is not None:
        err = math.hypot(parts["from_pmax"], parts["interpolation"])
        out.update(error=err, range=[value * (1 - err), value * (1 + err)])
    return out


def _quadratic_shift(pts, lo, hi, p_crit, linear):
    """|F_quadratic / F_linear - 1| of the P_crit crossing (continuum_f_trans), None without
    a third solve next to the bracket."""
    i = pts.index(lo)
    third = [q for q in (pts[i - 1] if i > 0 else None, pts[i + 2] if i + 2 < len(pts) else None) if q]
    if not third:
        return None
    near = min(third, key=lambda q: abs(math.log(q["normal_load"] / linear)))
    x = np.log([p["normal_load"] for p in (lo, hi, near)])
    y = np.log([p["pmax_max"] for p in (lo, hi, near)])
    a, b, c0 = np.polyfit(x, y, 2)
    roots = np.roots([a, b, c0 - math.log(p_crit)])
    roots = [float(r.real) for r in roots if abs(r.imag) < 1e-12 and x[0] - 1e-12 <= r.real <= x[1] + 1e-12]
    if not roots:
        return None
    return abs(math.exp(roots[0]) / linear - 1.0)


def refine_errors(refine_dir):
    """The P_max error parts [-] a ``superlub refine`` study of the pattern gives (dict):
    ``force``, a third of the most loaded bump's force change between its two finest levels
    (P ~ f^(1/3)), and ``law``, the largest |pmax_moment / pmax - 1| at its finest level over
    the bumps carrying at least half the largest force (the field's own peak pressure against
    Hertz of the bump's force: how far the Hertz law holds once the field is resolved)."""
    refine_dir = Path(refine_dir)
    res = json.loads((refine_dir / "results.json").read_text())
    steps = [st for table in res.get("bump_forces", {}).values() for st in table]
    out = dict(force=max(st.get("top_change", st["max_change"]) for st in steps) / 3.0 if steps else None,
               law=None, source=str(refine_dir))
    finest = max(res["levels"])
    for p in res["points"]:
        if p.get("level") == finest and p.get("arrays"):
            with np.load(refine_dir / f"level-{finest}" / p["arrays"]) as a:
                if "pmax_moment" not in a:
                    continue
                big = a["force"] >= 0.5 * a["force"].max()
                law = float(np.max(np.abs(a["pmax_moment"][big] / a["pmax"][big] - 1.0)))
                out["law"] = max(out["law"] or 0.0, law)
    return out


def law_errors(transition_dir):
    """[[slider_x [m], law [-]], ...] from a finished ``superlub transition`` whose field
    estimates are converged (the boundary elements at level >= 1, docs/bem.md: moments and
    largest cell within 0.05 % of each other at 16 cells per radius): per position, the
    largest |field / pmax - 1| over its bracket solves (``_shape``: the moments and the
    largest cell against Hertz of the bump force). That is how far the Hertz law behind
    ``pmax`` holds at the loads that decide F_trans (it drifts with load: 0.14 % at 13 mN,
    0.9 % at 1 N), to stand in for the law part of ``refine_errors`` when the FE's own
    field is too coarse to say."""
    res = json.loads((Path(transition_dir) / "results.json").read_text())
    return [[r["slider_x"], max(_shape(p) for p in r["points"] if p["normal_load"] in r["bracket"])]
            for r in res["positions"] if "bracket" in r]


def _law_at(refine, x):
    """The refine study's law part, or the nearest position's of ``law_by_position``."""
    by_position = refine.get("law_by_position")
    return min(by_position, key=lambda xl: abs(xl[0] - x))[1] if by_position else refine.get("law")


def _shape(p):
    """|field / Hertz - 1| [-] of a solve: the moment estimate (pmax_shape_ratio) and, for
    the boundary elements, the largest cell pressure, whichever is further off."""
    out = abs(p.get("pmax_shape_ratio", 1.0) - 1.0)
    if p.get("pmax_cell_max"):
        out = max(out, abs(p["pmax_cell_max"] / p["pmax_max"] - 1.0))
    return out


def pmax_error(lo, hi, refine=None, x=0.0):
    """(dP / P [-], its parts) of the deciding bump's P_max at slider x [m] (module
    docstring, item 4): sqrt(force^2 + law^2) from a refine study (``refine_errors``, its
    law part possibly from a converged field at the bracket's loads, ``law_errors``) when
    given; without one, the bracket's own shape check |field / pmax - 1| (the moments and,
    for the boundary elements, the largest cell; at the bracket's level, so it also holds
    the field estimate's own discretisation error: conservative)."""
    shape = max(_shape(p) for p in (lo, hi))
    parts = dict(shape_at_bracket=shape)
    law = _law_at(refine, x) if refine else None
    if refine and refine.get("force") is not None and law is not None:
        parts.update(force=refine["force"], law=law)
        return math.hypot(refine["force"], law), parts
    return shape, parts


def summarise(res, p_crit, refine=None):
    """Complete one position's entry ``res`` (its ``points``) with the bracket, F_trans, its
    error bar and the moment estimate's F_trans; an ``error`` when P_crit is not bracketed.
    Also what ``superlub transition --reanalyse`` re-runs on stored points."""
    for k in ("error", "f_trans", "slope", "bracket", "pmax_bracket", "pmax_error",
              "pmax_error_parts", "f_trans_moment", "f_trans_cell", "f_trans_error", "f_trans_range"):
        res.pop(k, None)
    pts = res["points"]
    lo, hi = bracket(pts, p_crit)
    if lo is None or hi is None:
        res["error"] = (f"no bracket of P_crit in {len(pts)} solves (P_max "
                        f"{[round(p['pmax_max'] / 1e9, 4) for p in pts]} GPa)")
        return res
    f_t, s = interpolate(lo, hi, p_crit)
    err, parts = pmax_error(lo, hi, refine, res.get("slider_x", 0.0))
    res.update(f_trans=f_t, slope=s, bracket=[lo["normal_load"], hi["normal_load"]],
               pmax_bracket=[lo["pmax_max"], hi["pmax_max"]], pmax_error=err,
               pmax_error_parts=parts, f_trans_error=err / s,
               f_trans_range=[f_t * (1.0 - err / s), f_t * (1.0 + err / s)])
    for key, name in (("pmax_moment_max", "moment"), ("pmax_cell_max", "cell")):
        if all(p.get(key) for p in (lo, hi)):     # the field's own estimates, same bracket
            res[f"f_trans_{name}"] = interpolate(*[dict(p, pmax_max=p[key]) for p in (lo, hi)], p_crit)[0]
    return res


def governing(results):
    """The position with the smallest F_trans (the slider's path first switches there)."""
    ok = [r for r in results["positions"] if "f_trans" in r]
    if not ok:
        return None
    gov = min(ok, key=lambda r: r["f_trans"])
    return dict(slider_x=gov["slider_x"], f_trans=gov["f_trans"], f_trans_error=gov["f_trans_error"])


def reanalyse(scene: Scene, out_dir: str | Path, refine: dict | None = None) -> dict:
    """Re-summarise a finished study's positions from DIR/results.json's stored solves
    (``summarise`` with ``refine``, e.g. another refine study's errors), solving nothing:
    rewrites results.json and transition.png and returns the results. ``superlub
    transition --reanalyse`` runs it; no results.json is a one-line InputError."""
    from dem_ref.errors import InputError
    f = Path(out_dir) / "results.json"
    if not f.exists():
        raise InputError(f"--reanalyse: no {f}; run superlub transition without it first")
    res = json.loads(f.read_text())
    res["positions"] = [summarise(r, res["p_crit"], refine) for r in res["positions"]]
    res["governing"] = governing(res)
    res["refine"] = refine
    write_json(f, res)
    from continuum.report.transition import plot
    plot(scene, res, Path(out_dir) / "transition.png")
    return res


class TransitionStudy:
    """The F_trans search of one scene (module docstring) into ``out_dir``."""

    def __init__(self, scene: Scene, out_dir: str | Path, level: int | None = None,
                 positions: list[float] | None = None, refine: dict | None = None,
                 progress: bool = True, fields: bool = False):
        from mpi4py import MPI
        self.scene, self.out_dir, self.level = scene, Path(out_dir), level
        self.comm, self.progress, self.fields = MPI.COMM_WORLD, progress, fields
        self.p_crit = scene.coating.p_crit
        self.positions = list(positions) if positions is not None else [0.0, 0.5 * scene.pattern.pitch]
        self.refine = refine        # refine_errors of a refine study of the pattern, or None
        self._mesh_load: dict[float, float] = {}        # slider x -> the load its mesh is planned for
        self.base = scene.replace({"continuum.sliding": "no"})

    def solve(self, x, f):
        """The continuum point at slider x [m] and load f [N] (cached). Loads up to the
        position's mesh load share one mesh, planned for that load (the variant's largest):
        a remeshed bracket would add each mesh's own discretisation error to the slope."""
        from .fe import PointRunner, point_line
        mesh_load = self._mesh_load.get(x, f)
        loads = (f, mesh_load) if f < mesh_load else (f,)
        variant = self.base.replace({"continuum.slider_x": x, "load.normal_load": loads})
        runner = PointRunner(variant, self.out_dir, self.level, self.comm, self.progress,
                             self.fields, params={"slider_x": x})
        rec, reused = runner.point(f)
        if self.progress and self.comm.rank == 0:
            _say(f"  x_s={x * 1e6:.2f} um F_N={f * 1e3:.3f} mN: {point_line(rec, reused)}")
        return rec

    def reductions(self, x):
        """Both reductions' F_trans [N] at slider x and over the whole period."""
        out = {}
        for name, cls in (("tethered", QuasiStatic), ("halfspace", HalfSpace)):
            solver = cls(self.scene)
            period = transition_load(solver, 1e-5)
            ref = period["value"] or solver.series.transition_load(self.p_crit)
            out[name] = dict(at_position=reduction_transition_at(solver, x, self.p_crit, ref),
                             period=period["value"])
        return out

    def position(self, x):
        """The bracket, F_trans and its error bar at slider position x [m]."""
        red = self.reductions(x)
        seed = red["halfspace"]["at_position"]
        slope = _reduction_slope(HalfSpace(self.scene), x, seed)
        self._mesh_load[x] = seed * (1.0 + MESH_SPREAD)
        pts = [self.solve(x, seed * (1.0 - SEED_SPREAD)), self.solve(x, seed * (1.0 + SEED_SPREAD))]
        lo, hi = bracket(pts, self.p_crit)
        while (lo is None or hi is None) and len(pts) < MAX_SOLVES:
            pts.append(self.solve(x, next_load(pts, self.p_crit, slope)))
            lo, hi = bracket(pts, self.p_crit)
        res = dict(slider_x=x, reductions=red, seed=seed, reduction_slope=slope,
                   points=[_brief(p) for p in pts])
        return summarise(res, self.p_crit, self.refine)

    def run(self) -> dict:
        t0 = time.perf_counter()
        results = dict(kind="transition", scene=self.scene.to_dict(), p_crit=self.p_crit,
                       level=self.level, positions=[], refine=self.refine,
                       versions=versions(), machine=machine(),
                       command=f"superlub transition {self.scene.source or self.scene.name}")
        for x in self.positions:
            if self.progress and self.comm.rank == 0:
                _say(f"[{len(results['positions']) + 1}/{len(self.positions)}] slider at "
                     f"x = {x * 1e6:.2f} um")
            results["positions"].append(self.position(x))
            self._write(results)
        results["governing"] = governing(results)
        results["wall_time"] = time.perf_counter() - t0
        self._write(results)
        if self.comm.rank == 0:
            from continuum.report.transition import plot
            plot(self.scene, results, self.out_dir / "transition.png")
        return results

    def _write(self, results):
        if self.comm.rank == 0:
            write_json(self.out_dir / "results.json", results)


def _reduction_slope(solver, x, f):
    """d ln P_max / d ln F_N of a reduction at slider x and load f (central, +-10 %)."""
    p = [float(np.max(solver.solve_at(f * k, x, 0.0)["pmax"])) for k in (0.9, 1.1)]
    return math.log(p[1] / p[0]) / math.log(1.1 / 0.9)


def _brief(p):
    return {k: p.get(k) for k in ("normal_load", "pmax_max", "pmax_moment_max", "pmax_shape_ratio", "pmax_nodal",
                                  "pmax_cell_max", "method", "n_contacts", "dofs", "wall_time",
                                  "newton_iterations", "iterations", "zone_replans", "arrays")}


