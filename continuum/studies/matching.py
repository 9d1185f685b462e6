"""Per-bump matching of a reduction's contacts to the continuum's bumps (superlub compare).

A reduction stores its contacts (ids, force, pmax, ...) and the continuum its bumps (ids,
x, y, force, pmax, the full-bump equivalents); both are matched by bump id, a bump the
reduction does not touch counting as force 0. The mismatch of two force sets is
RMS(f_reduction - f_continuum) / max f_continuum (the "forces" check, continuum.studies.verdicts).
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from continuum.scene import Scene


def load_arrays(directory: str | Path, rec: Mapping[str, Any]) -> dict[str, np.ndarray]:
    """Per-contact / per-bump arrays of a point record ({} when none were kept)."""
    if not rec.get("arrays"):
        return {}
    f = Path(directory) / rec["arrays"]
    return dict(np.load(f)) if f.exists() else {}


def by_id(arr: Mapping[str, Any], key: str, ids: Any) -> np.ndarray:
    """arr[key] of the bumps ``ids`` (0 where the reduction has no contact)."""
    table = dict(zip(np.asarray(arr.get("ids", [])).tolist(), np.asarray(arr.get(key, [])).tolist()))
    return np.array([table.get(int(k), 0.0) for k in ids])


def matched_forces(dem_arrays: Mapping[str, Any], fe_arrays: Mapping[str, Any]
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(ids, r [m], f_dem, f_fe) over the FE's bumps, DEM force 0 where it has no contact."""
    ids = np.asarray(fe_arrays["ids"])
    r = np.hypot(fe_arrays["x"], fe_arrays["y"])
    return ids, r, by_id(dem_arrays, "force", ids), np.asarray(fe_arrays["force"])


def force_mismatch(f_dem: np.ndarray, f_fe: np.ndarray) -> float:
    """RMS(f_dem - f_fe) / max f_fe over matched bumps."""
    top = float(np.max(f_fe)) if len(f_fe) else 0.0
    return float(np.sqrt(np.mean((f_dem - f_fe) ** 2)) / top) if top > 0 else math.nan


def dz_of(scene: Scene, ids: Any, reach: float) -> np.ndarray:
    """dz [m] of the bumps ``ids`` (the DEM's lattice function), 0 for unknown ids."""
    from dem_ref.lattice import Bumps
    b = Bumps(scene.pattern, -reach, reach, -reach, reach)
    return by_id(dict(ids=b.ids, dz=b.dz), "dz", ids)
