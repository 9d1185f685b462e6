"""Figure of a speed-against-error study (`superlub speed`, continuum.studies.speed)."""
from __future__ import annotations

import math

from .figure import save, subplots


def plot(entries, path):
    """Log-log largest error (the worst of continuum.studies.speed.QUANTITIES) against wall time."""
    fig, ax = subplots(figsize=(6.5, 4.5))
    for i, fam in enumerate(dict.fromkeys(e["family"] for e in entries)):
        pts = [(e["wall_time"], e["errors"]["worst"]) for e in entries
               if e["family"] == fam and e["errors"]["worst"] and math.isfinite(e["errors"]["worst"])]
        if pts:
            t, err = zip(*sorted(pts))
            ax.loglog(t, err, "o-", color=f"C{i}", label=fam)
    ax.set(xlabel="wall time [s]", ylabel="largest relative error", title="speed against error")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    save(fig, path)
