"""Progress lines of a continuum point on stderr: its increments and Newton iterations.

A patterned sliding point can take half an hour, so the point says what it is doing:

    normal loading: newton 3 |R| 4.1e-06 N (9.2 s)
    normal loading: increment at 3.34e-09 m (100 %), 5 newton, 6.1 s; point 41 s, left ~1.2 min
    load balance: F_N 0.000983 N for 0.001 N (-1.7 %), 4 newton, 3.1 s; point 44 s, left ~58 s
    sliding: increment at 1.2e-08 m (33 %), 7 newton, 9.0 s; point 1.1 min, left ~40 s

A Newton line is printed when the previous line is at least NEWTON_EVERY seconds old (so
a fast solve prints only its increments and a slow one every iteration), an increment
line after every accepted increment. "left" is an estimate: the increments still planned
(the current stage's, then the later stages' planned counts) times the mean time of an
increment of this point so far. Only rank 0 prints; ``None`` in place of a Progress (the
``--quiet`` runs) prints nothing. No dolfinx here.
"""
import sys
import time

NEWTON_EVERY = 2.0     # s between two Newton lines at most once


def duration(seconds):
    """'42 s', '3.5 min', '1.2 h'."""
    if seconds < 90:
        return f"{seconds:.0f} s" if seconds >= 10 else f"{seconds:.1f} s"
    if seconds < 5400:
        return f"{seconds / 60:.1f} min"
    return f"{seconds / 3600:.1f} h"


class Progress:
    """The progress lines of one load point (module docstring); ``rank``: this process's MPI
    rank (only 0 prints); ``planned``: {stage: increments planned} of the stages to come."""

    def __init__(self, rank=0, stream=None, indent="      "):
        self.rank, self.stream, self.indent = rank, stream, indent
        self.t0 = self._last = time.perf_counter()
        self.increments, self.planned = 0, {}
        self._inc_t0 = self.t0

    def say(self, msg):
        if self.rank == 0:
            print(self.indent + msg, file=self.stream or sys.stderr, flush=True)
        self._last = time.perf_counter()

    def newton(self, stage, iteration, residual):
        """A SNES monitor call: iteration number, residual norm [N]."""
        now = time.perf_counter()
        if iteration > 0 and now - self._last >= NEWTON_EVERY:
            self.say(f"{stage}: newton {iteration} |R| {residual:.2e} N ({duration(now - self._inc_t0)})")

    def increment(self, stage, value, start, end, newton, unit="m"):
        """An accepted increment of ``stage`` at ``value`` [unit] on the way from start to end,
        after ``newton`` Newton iterations."""
        share = 1.0 if end == start else (value - start) / (end - start)
        self.step(stage, f"increment at {value:.4g} {unit} ({100 * share:.0f} %), {newton} newton")

    def balance(self, stage, force, target):
        """An accepted load correction: F_N [N] against the target [N]."""
        self.step(stage, f"F_N {force:.4g} N for {target:.4g} N ({100 * (force / target - 1):+.2g} %)")

    def step(self, stage, text):
        """One finished increment of ``stage``: its line with its time, the point's, what is left."""
        now = time.perf_counter()
        self.increments += 1
        self.planned[stage] = max(0, self.planned.get(stage, 0) - 1)
        left = self.left()
        self.say(f"{stage}: {text}, {duration(now - self._inc_t0)}; point {duration(now - self.t0)}"
                 + (f", left ~{duration(left)}" if left is not None else ""))
        self._inc_t0 = now

    def cut(self, stage, value, reason):
        """A failed increment (it is halved and retried)."""
        self.say(f"{stage}: no convergence at {value:.4g} (SNES reason {reason}), halving the increment")
        self._inc_t0 = time.perf_counter()

    def left(self):
        """Seconds the planned increments would take at this point's mean so far, or None."""
        if not self.increments:
            return None
        mean = (time.perf_counter() - self.t0) / self.increments
        return mean * sum(self.planned.values())

    def plan(self, stage, increments):
        self.planned[stage] = increments
