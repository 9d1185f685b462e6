"""The report section of a `superlub mesh` summary: its size, quality and the rules it was
built by (its picture is a PNG of its directory)."""
from __future__ import annotations

from pathlib import Path

from .doc import Doc, Renderer, fmt


def tables(doc: Doc, path: Path, data: dict) -> None:
    """Nodes, cells, bumps, symmetry, quality, edge sizes and time; then the mesh rules."""
    doc.table(("nodes", "cells", "bumps", "symmetry", "min quality", "median quality",
               "smallest edge [m]", "largest edge [m]", "time [s]"),
              [[fmt(data.get(k)) for k in ("nodes", "cells", "bumps_meshed", "symmetry",
                                           "quality_min", "quality_median", "size_min",
                                           "size_max", "time")]])
    doc.table(("rule", "value"), [(k, fmt(v)) for k, v in data.get("rules", {}).items()])


RENDERER = Renderer("Mesh (superlub mesh)", tables)
