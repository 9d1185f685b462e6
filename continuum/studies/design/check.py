"""The continuum check of a design: the boundary elements at the largest load they afford.

The BEM (continuum/bem, docs/bem.md: 1 N in about a minute on this machine) solves the
design's frictionless normal contact at F_check = min(F_trans of the design, [design]
check_load, default 1 N), slider over a bump. Its largest per-bump peak pressure
(``pmax_max``, Hertz of the bump force as the FE's) is compared with P_crit and with the
reduction's at the same load and slider position (over a bump, the reduction's position 0).
When F_check < F_trans the continuum's transition load is
estimated from the local slope s = d ln P_max / d ln F_N of the reduction there:
F_trans,continuum ~ F_check (P_crit / P_max,BEM)^(1/s), an extrapolation (said so in the
record). The run is a ``superlub fe`` study in DIR/check (cached).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

from dem_ref.coating import switched

if TYPE_CHECKING:
    from continuum.scene import Scene
    from continuum.studies.distributed import Engine

DEFAULT_CHECK_LOAD = 1.0      # N: the BEM's affordable load here (docs/bem.md)
SLOPE_STEP = 1.05             # the reduction's P_max at F and 1.05 F for the local slope


def check_design(scene: Scene, design: dict[str, Any], f_trans: float | None, model: str, out_dir: str | Path,
                 engine: Engine | None = None, progress: bool = True) -> dict:
    """The BEM against the reduction at the design (dict of SI key values); returns a dict."""
    from continuum.studies.dem import _quasistatic
    from continuum.studies.fe import run_fe
    from dem_ref.analytic import SeriesReduction
    cap = scene.design.get("check_load", DEFAULT_CHECK_LOAD)
    f_check = min(f_trans, cap) if f_trans else cap
    variant = scene.replace(dict(design, **{"load.normal_load": (f_check,), "continuum.method": "bem",
                                            "continuum.sliding": "no"}))
    variant.design = {}
    pt = run_fe(variant, out_dir, progress=progress, fields=False, engine=engine)["points"][0]
    red = variant.replace({"tethers.model": model}) if model != "series" else variant
    if model == "series":
        s = SeriesReduction(red).series
        p1, p2 = float(s.pmax(f_check)), float(s.pmax(SLOPE_STEP * f_check))
    else:
        p1, p2 = (float(_quasistatic(red).solve(f).contacts["pmax"].max())
                  for f in (f_check, SLOPE_STEP * f_check))
    slope = math.log(p2 / p1) / math.log(SLOPE_STEP)
    p_crit = scene.coating.p_crit
    out = dict(load=f_check, check_load=cap, continuum_pmax=pt["pmax_max"],
               continuum_pmax_cell=pt.get("pmax_cell_max"), continuum_contacts=pt["n_contacts"],
               reduction_pmax=p1, reduction_slope=slope, p_crit=p_crit,
               continuum_over_p_crit=pt["pmax_max"] / p_crit, reduction_over_continuum=p1 / pt["pmax_max"],
               superlubric_in_continuum=not bool(switched(pt["pmax_max"], p_crit)), wall_time=pt["wall_time"],
               directory=str(out_dir), method=pt.get("method"))
    out["continuum_f_trans_estimate"] = f_check * (p_crit / pt["pmax_max"]) ** (1.0 / slope)
    out["estimate"] = ("at F_trans of the design" if f_check == f_trans else
                       f"extrapolated from {f_check:g} N with the reduction's local slope {slope:.3f}")
    return out
