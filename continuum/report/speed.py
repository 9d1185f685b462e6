"""A speed-against-error study (`superlub speed`, continuum.studies.speed) in the report:
its figure (largest error against wall time) and its table."""
from __future__ import annotations

import math
from pathlib import Path

from .doc import Doc, Renderer, fmt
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


def tables(doc: Doc, path: Path, data: dict) -> None:
    """Per family and setting: the wall time, the errors per quantity, the largest, the reference."""
    if not data.get("entries"):
        return
    doc.heading(f"Work and precision at F_N = {fmt(data.get('normal_load'))} N", 3)
    doc.table(("family", "setting", "time [s]", "errors", "largest", "reference"),
              [(e["family"], e["setting"], fmt(e["wall_time"]),
                fmt({k: v for k, v in e["errors"].items() if k != "worst"}),
                fmt(e["errors"]["worst"]), e["reference"]) for e in data["entries"]])


RENDERER = Renderer("Speed against error", tables)
