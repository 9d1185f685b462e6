"""The transition load F_trans: the largest F_N at which every contact stays below P_crit.

Found by bisection on the load with the quasi-static solver (never read off the sampled
loads), in log F to a relative tolerance RTOL. "Below P_crit" means at every slider
position along the lattice period; the pressure of each contact grows monotonically
with the load at fixed slider position, so the bracket is valid.
"""
from __future__ import annotations

import math
from collections.abc import Callable

RTOL = 1e-4


def bisect_transition(superlubric: Callable[[float], bool], lo: float, hi: float,
                      rtol: float = RTOL) -> tuple[float, float]:
    """Bisect between a superlubric load lo and a failed load hi [N]; returns (lo, hi, n)."""
    n = 0
    while hi / lo > 1.0 + rtol:
        mid = math.sqrt(lo * hi)
        n += 1
        if superlubric(mid):
            lo = mid
        else:
            hi = mid
    return lo, hi, n


def transition_load(solver, f_min: float, rtol: float = RTOL, f_cap: float = 1e6) -> dict:
    """F_trans [N] of a QuasiStatic solver, searched from the smallest load f_min upward.

    Returns a dict: value (None when f_min already fails), bracket [lo, hi],
    evaluations, rtol. The series model's F_trans seeds the bracket.
    """
    def ok(f):
        ok.n += 1
        return solver.superlubric(f)
    ok.n = 0
    if not ok(f_min):
        return dict(value=None, bracket=[None, f_min], evaluations=ok.n, rtol=rtol)
    guess = float(solver.series.transition_load(solver.scene.coating.p_crit))
    lo, hi = f_min, max(guess, 2.0 * f_min)
    while True:
        try:
            if not ok(hi):
                break
        except RuntimeError as exc:      # a load beyond what the solver can solve
            return dict(value=None, bracket=[lo, None], evaluations=ok.n, rtol=rtol,
                        note=f"superlubric up to {lo:g} N; the solver failed at {hi:g} N ({exc})")
        lo, hi = hi, 2.0 * hi
        if hi > f_cap:
            return dict(value=None, bracket=[lo, None], evaluations=ok.n, rtol=rtol,
                        note=f"superlubric up to {lo:g} N")
    if hi / 4.0 > lo:          # tighten from the guess downward before bisecting
        if ok(hi / 4.0):
            lo = hi / 4.0
    lo, hi, _ = bisect_transition(ok, lo, hi, rtol)
    return dict(value=lo, bracket=[lo, hi], evaluations=ok.n, rtol=rtol)
