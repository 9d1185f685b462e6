"""Figure of a speed-against-error study (`superlub speed`, continuum.studies.speed)."""
from __future__ import annotations

import math

from .figure import save, subplots


def plot(entries, path, quantity="worst"):
    """Log-log error in ``quantity`` (default: the worst of QUANTITIES) against wall time."""
    fig, ax = subplots(figsize=(6.5, 4.5))
    families = list(dict.fromkeys(e["family"] for e in entries))
    for i, fam in enumerate(families):
        pts = [(e["wall_time"], e["errors"][quantity]) for e in entries
               if e["family"] == fam and e["errors"][quantity] and math.isfinite(e["errors"][quantity])]
        if pts:
            t, err = zip(*sorted(pts))
            ax.loglog(t, err, "o-", color=f"C{i}", label=fam)
    label = "largest relative error" if quantity == "worst" else f"relative error in {quantity}"
    ax.set(xlabel="wall time [s]", ylabel=label,
           title="speed against error")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    save(fig, path)
