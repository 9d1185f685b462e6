"""The transition load F_trans: the largest F_N at which every contact stays below P_crit.

Found on the load with the quasi-static solver (never read off the sampled loads), in
log F to a relative tolerance RTOL: a bracket [lo, hi] with lo superlubric, hi not and
hi / lo <= 1 + RTOL, F_trans = lo. "Below P_crit" means at every slider position along
the lattice period; the pressure of each contact grows monotonically with the load at
fixed slider position, so the bracket is valid. A solver gives ``peak_ratio(f)``, the
largest P_max / P_crit at load f (below 1 exactly when ``superlubric(f)``), and the
bracket shrinks by regula falsi on ln(ratio) against ln F (secant_transition): P_max goes
as F^s with s = 0.12-0.33, so that line is nearly straight and a search takes 5-8 solves
where bisection took 16-20 (the 40 x 40 design map's cells).
"""
from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Protocol

from .errors import BeyondRange, OutOfRange

if TYPE_CHECKING:
    from .analytic import SeriesModel
    from .params import DemScene

RTOL = 1e-4
BELOW_ONE = math.nextafter(1.0, 0.0)   # the largest peak ratio of a superlubric state
OVERSHOOT = 1.15   # the peak ratio aimed at when the seed was superlubric (_extrapolate)


def bisect_transition(superlubric: Callable[[float], bool], lo: float, hi: float,
                      rtol: float = RTOL) -> tuple[float, float, int]:
    """Bisect between a superlubric load lo and a failed load hi [N]; returns (lo, hi, n solves)."""
    n = 0
    while hi / lo > 1.0 + rtol:
        mid = math.sqrt(lo * hi)
        n += 1
        lo, hi = (mid, hi) if superlubric(mid) else (lo, mid)
    return lo, hi, n


def secant_transition(ratio: Callable[[float], float], lo: float, hi: float, r_lo: float,
                      r_hi: float, rtol: float = RTOL) -> tuple[float, float, int]:
    """Shrink a bracket [lo, hi] [N] of the transition (ratio(lo) = r_lo < 1 <= r_hi =
    ratio(hi)) to hi / lo <= 1 + rtol; returns (lo, hi, n solves).

    Each trial is the secant root of ln(ratio) against ln F through the two latest solves
    (the bracket's ends when that root lies outside the bracket), moved by half the
    tolerance w = ln(1 + rtol) away from the bracket's nearer end, so that an accurate
    estimate is passed and the next trial closes the bracket (a root within w of an end:
    the trial w from it); once the bracket is narrower than 2 w the trial splits it into
    two parts narrower than w (the last solve). Two steps in a row that moved the same
    end without halving the bracket are followed by a bisection, so the search takes at
    most about twice bisection's solves whatever the ratio's shape.
    """
    w = math.log1p(rtol)
    ends = [(math.log(lo), _log(r_lo)), (math.log(hi), _log(r_hi))]
    last = list(ends)
    n, halve, side = 0, False, None
    while hi / lo > 1.0 + rtol:
        xl, xh = math.log(lo), math.log(hi)
        x = 0.5 * (xl + xh) if halve else _trial(xl, xh, ends, last, w)
        f = min(max(math.exp(x), math.nextafter(lo, hi)), math.nextafter(hi, lo))
        r = ratio(f)
        n += 1
        last = [last[1], (math.log(f), _log(r))]
        if r < 1.0:
            lo, ends[0] = f, last[1]
        else:
            hi, ends[1] = f, last[1]
        stalled = (r < 1.0) == side and math.log(hi / lo) > 0.5 * (xh - xl) and xh - xl >= 2.0 * w
        halve, side = not halve and stalled, r < 1.0
    return lo, hi, n


def _log(r):
    return math.log(r) if r > 0.0 else -math.inf


def _root(p, q):
    """The root in x of the line through the points p, q = (x, g); None when undefined."""
    (x1, g1), (x2, g2) = p, q
    if not (math.isfinite(g1) and math.isfinite(g2)) or g1 == g2:
        return None
    return x1 - g1 * (x2 - x1) / (g2 - g1)


def _trial(xl, xh, ends, last, w):
    """The next trial in ln F inside the bracket (xl, xh) (secant_transition's rule): the
    secant root through the last two solves, else through the ends (x, g), else the
    midpoint; a root within 0.9 w of an end gives the trial w from that end (it closes
    the bracket if the root is where estimated)."""
    x = _root(*last)
    if x is None or not xl < x < xh:
        x = _root(*ends)
    if x is None or not xl < x < xh:
        x = 0.5 * (xl + xh)
    if xh - xl < 2.0 * w:
        return min(max(x, xh - w), xl + w)
    if x - xl < 0.9 * w:
        return xl + w
    if xh - x < 0.9 * w:
        return xh - w
    x += 0.5 * w if x - xl < xh - x else -0.5 * w
    return min(max(x, xl + 0.5 * w), xh - 0.5 * w)


def _extrapolate(lo, hi, r_lo, r_hi):
    """The next load [N] to try above a superlubric hi: along the line through the last two
    (ln F, ln ratio) to ratio OVERSHOOT, so that it most likely fails close above F_trans;
    between 2 and 100 times hi."""
    g_lo, g_hi = _log(r_lo), _log(r_hi)
    if not math.isfinite(g_lo) or g_hi <= g_lo:
        return 2.0 * hi
    slope = (g_hi - g_lo) / math.log(hi / lo)
    return hi * min(max(math.exp((math.log(OVERSHOOT) - g_hi) / slope), 2.0), 100.0)


class Reduction(Protocol):
    """What transition_load reads of a reduction (PeriodSolver's, analytic.SeriesReduction's):
    its scene, its series model (the seed) and the peak ratio at a load; ``load_limit()``
    and ``last_superlubric`` where it has them."""
    scene: DemScene
    series: SeriesModel

    def peak_ratio(self, f_n: float) -> float: ...


def transition_load(solver: Reduction, f_min: float, rtol: float = RTOL, f_cap: float = 1e6) -> dict:
    """F_trans [N] of a quasi-static reduction (a ``peak_ratio(f)`` method), searched from
    the smallest load f_min upward.

    Returns a dict: value (None when f_min already fails), bracket [lo, hi],
    evaluations, rtol, and at_value (contacts averaged over the slider positions and the
    largest P_max [Pa] at F_trans) when the solver records its last superlubric solve.
    The series model's F_trans seeds the bracket (raised by _extrapolate until it fails),
    which secant_transition closes. The search stays at or below the solver's
    ``load_limit()`` (dem_ref.sizing: the slider buried, the scene's bump budget): a
    solver still superlubric there gives value None, ``range_limit`` and the note "F_trans
    beyond the model's range (above X N)", as does a refusal (BeyondRange) during the
    search; a start beyond the model's range (OutOfRange at f_min) gives value None and a
    note too.
    """
    limit = solver.load_limit() if hasattr(solver, "load_limit") else None
    if limit is not None and f_min > limit:
        return dict(value=None, bracket=[None, None], evaluations=0, rtol=rtol, range_limit=limit,
                    note=f"F_trans beyond the model's range: the search's start {f_min:g} N lies above {limit:.4g} N")
    cap = f_cap if limit is None else min(f_cap, limit)
    evaluations = 0

    def ratio(f):
        nonlocal evaluations
        evaluations += 1
        return solver.peak_ratio(f)

    try:
        r_lo = ratio(f_min)
    except OutOfRange as exc:            # the start itself lies beyond the model's range
        return dict(value=None, bracket=[None, None], evaluations=evaluations, rtol=rtol,
                    note=f"no F_trans within the model's range: its start {f_min:g} N is beyond it ({exc})")
    if r_lo >= 1.0:
        return dict(value=None, bracket=[None, f_min], evaluations=evaluations, rtol=rtol)
    guess = float(solver.series.transition_load(solver.scene.coating.p_crit))
    lo, hi = f_min, max(guess, 2.0 * f_min)
    if limit is not None:
        hi = min(hi, limit)

    def beyond(f):
        return dict(value=None, bracket=[f, None], evaluations=evaluations, rtol=rtol, range_limit=limit,
                    note=f"F_trans beyond the model's range (above {f:.4g} N)")
    while True:
        if hi <= lo:                     # f_min is the limit itself
            return beyond(lo)
        try:
            r_hi = ratio(hi)
        except BeyondRange:              # a candidate disc that grew past the budget
            return beyond(lo)
        except RuntimeError as exc:      # a load beyond what the solver can solve
            return dict(value=None, bracket=[lo, None], evaluations=evaluations, rtol=rtol,
                        note=f"superlubric up to {lo:g} N; the solver failed at {hi:g} N ({exc})")
        if r_hi >= 1.0:
            break
        if limit is not None and hi >= limit:
            return beyond(hi)
        lo, r_lo, hi = hi, r_hi, _extrapolate(lo, hi, r_lo, r_hi)
        if hi > cap and cap == limit:    # the last trial: the limit itself
            hi = limit
        elif hi > cap:
            return dict(value=None, bracket=[lo, None], evaluations=evaluations, rtol=rtol,
                        note=f"superlubric up to {lo:g} N")
    lo, hi, _ = secant_transition(ratio, lo, hi, r_lo, r_hi, rtol)
    out = dict(value=lo, bracket=[lo, hi], evaluations=evaluations, rtol=rtol)
    last = getattr(solver, "last_superlubric", None)      # every superlubric solve became lo
    if last is not None and last[0] == lo:
        out["at_value"] = dict(n_contacts=last[1], pmax_max=last[2])
    return out
