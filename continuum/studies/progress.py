"""Progress of a study: points done and left, and an estimate of the time left."""
from __future__ import annotations

from continuum.fe.progress import duration


class StudyClock:
    """Points done and left in a study, and an estimate of the time left: the points left
    times the mean wall time of the points solved so far (cached ones cost nothing)."""

    def __init__(self, total):
        self.total, self.finished, self.solved, self.seconds = total, 0, 0, 0.0

    def done(self, seconds=None):
        """A point finished: ``seconds`` of solving, None if it came from the cache."""
        self.finished += 1
        if seconds is not None:
            self.solved += 1
            self.seconds += seconds

    def line(self):
        """'2 of 5 points done, 3 left, ETA ~4.1 min' (no ETA before a point was solved)."""
        left = max(0, self.total - self.finished)
        eta = f", ETA ~{duration(left * self.seconds / self.solved)}" if self.solved else ""
        return f"{self.finished} of {self.total} points done, {left} left{eta}"
