"""The continuum by its two methods, bump by bump (superlub compare --cross-check DIR).

DIR is a finished `superlub fe` run of the same bodies (the scene's [pattern], [material],
[slider] and the continuum's slider position and modulus) with the other method, as a rule
the dolfinx FE beside compare's boundary elements (docs/bem.md, "The patterned validation
scene against the FE"). At every load both solved, its point is matched by bump id to the
compare's continuum point (continuum.studies.matching): over the bumps touching in either
(the FE's meshed bumps; a quarter model holds one bump of each set of mirror images), the
per-bump force differences, RMS and largest, as shares of the largest force of the
compare's continuum, and the same for P_max (Hertz of each bump's force in both methods,
docs/model.md section 4) over its largest P_max, and the relative difference of the largest
P_max (what F_trans hangs on). P_max goes as the force to the power 1/3, so a bump that
barely touches in one method moves its P_max by far more than its force. The check: the
force RMS within 1 % of the largest force, the two methods' documented agreement at 1 mN
(docs/bem.md).
The sentence (``sentence``) is data of the result, as the verdict's reading.
"""
from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from dem_ref.errors import InputError

from .matching import by_id, load_arrays

FORCE_TOL = (0.01, "per-bump forces: RMS within 1 % of the largest bump force, the two methods' "
                   "documented agreement at 1 mN (docs/bem.md)")
METHOD_NAMES = {"fe": "dolfinx FE", "bem": "boundary elements"}
# what both runs must share for their bumps to be the same bumps under the same load
BODIES = ("pattern", "material", "slider")
CONTINUUM_KEYS = ("slider_x", "modulus")


def read_run(directory: str | Path) -> dict:
    """results.json of the finished run in ``directory`` ({} when there is none: its step
    failed or did not run, recorded as a note by ``cross_check``)."""
    f = Path(directory) / "results.json"
    if not f.exists():
        return {}
    return json.loads(f.read_text())


def check_bodies(scene: Mapping[str, Any], other: Mapping[str, Any], directory: str | Path) -> None:
    """InputError naming the first section (or [continuum] key) in which the cross-check
    run's scene differs from the compare's: its bumps would not be the same bumps."""
    for sec in BODIES:
        if scene.get(sec) != other.get(sec):
            raise InputError(f"--cross-check {directory}: its scene's [{sec}] differs from the compare "
                             f"scene's; run superlub fe on a scene with the same [{sec}]")
    for key in CONTINUUM_KEYS:
        if scene["continuum"].get(key) != other.get("continuum", {}).get(key):
            raise InputError(f"--cross-check {directory}: its [continuum] {key} differs from the compare "
                             f"scene's; run superlub fe with the same {key}")


def describe(point: Mapping[str, Any], scene: Mapping[str, Any]) -> str:
    """'dolfinx FE (P2, level 0, 126228 DOFs)' / 'boundary elements (8 cells per radius,
    level 0, 1.2e+05 cells)' of one continuum point of a run of ``scene``."""
    method = point.get("method", "fe")
    level = point.get("level")
    lv = f", level {level}" if level is not None else ""
    if method == "bem":
        cells = scene.get("bem", {}).get("cells_per_radius")
        return f"{METHOD_NAMES['bem']} ({cells:g} cells per radius{lv})" if cells else METHOD_NAMES["bem"]
    order = point.get("element_order", scene.get("continuum", {}).get("element_order"))
    return f"{METHOD_NAMES['fe']} (P{order}{lv}, {point.get('dofs', 0)} DOFs)"


def agreement(ref: Mapping[str, Any], ref_arr: Mapping[str, Any], other: Mapping[str, Any],
              other_arr: Mapping[str, Any]) -> dict:
    """One load's per-bump comparison of the ``other`` method's point to the reference point
    ``ref`` (the compare's continuum), each with its per-bump arrays (module docstring)."""
    ids = np.asarray(other_arr["ids"])
    f_o, p_o = np.asarray(other_arr["force"], float), np.asarray(other_arr["pmax"], float)
    f_r, p_r = by_id(ref_arr, "force", ids), by_id(ref_arr, "pmax", ids)
    touching = (f_o > 0) | (f_r > 0)
    top_f = float(np.max(ref_arr["force"])) if len(ref_arr.get("force", [])) else 0.0
    top_p = float(np.max(ref_arr["pmax"])) if len(ref_arr.get("pmax", [])) else 0.0
    df = (f_o - f_r)[touching] / top_f if top_f > 0 else np.array([math.nan])
    dp = (p_o - p_r)[touching] / top_p if top_p > 0 else np.array([math.nan])
    worst = int(np.argmax(np.abs(df))) if len(df) else 0
    force_rms = float(np.sqrt(np.mean(df ** 2))) if len(df) else math.nan
    tol, why = FORCE_TOL
    return dict(load=ref.get("target_load", ref["normal_load"]), bumps_compared=int(touching.sum()),
                same_contacts=bool(np.array_equal(f_o > 0, f_r > 0)),
                n_contacts=ref["n_contacts"], n_contacts_other=other["n_contacts"],
                force_rms=force_rms, force_max=float(np.max(np.abs(df))) if len(df) else math.nan,
                worst_bump=int(ids[touching][worst]) if len(df) else None,
                pmax_rms=float(np.sqrt(np.mean(dp ** 2))) if len(dp) else math.nan,
                pmax_max=float(np.max(np.abs(dp))) if len(dp) else math.nan,
                pmax_max_difference=abs(other["pmax_max"] / ref["pmax_max"] - 1.0) if ref["pmax_max"] else math.nan,
                wall_time=ref.get("wall_time"), wall_time_other=other.get("wall_time"),
                tolerance=tol, why=why, passed=bool(force_rms <= tol))


def cross_check(scene: Mapping[str, Any], ref_dir: str | Path, ref_points: Sequence[Mapping[str, Any]],
                directory: str | Path) -> dict:
    """The cross-check entry of a compare result: the two methods' descriptions, one
    ``agreement`` per load both solved, the loads only the compare's continuum has, and the
    sentence. A run without results (its step failed) gives an entry with only a ``note``."""
    directory = Path(directory)
    other = read_run(directory)
    if not other.get("points"):
        note = f"no finished continuum points in {directory} (its run failed or did not run)"
        return dict(directory=str(directory), note=note, loads=[], sentence=f"Cross-check: {note}.")
    check_bodies(scene, other.get("scene", {}), directory)
    mine = {p.get("target_load", p["normal_load"]): p for p in other["points"] if "error" not in p}
    loads, ref_only, ref_desc, other_desc = [], [], None, None
    for p in ref_points:
        load = p.get("target_load", p["normal_load"])
        q = mine.get(load)
        if q is None:
            ref_only.append(load)
            continue
        ref_arr, other_arr = load_arrays(ref_dir, p), load_arrays(directory, q)
        if not ref_arr or not other_arr:
            ref_only.append(load)
            continue
        ref_desc, other_desc = describe(p, scene), describe(q, other["scene"])
        loads.append(agreement(p, ref_arr, q, other_arr))
    out = dict(directory=str(directory), method=ref_desc, other_method=other_desc, loads=loads,
               reference_only=ref_only, failed=[p["normal_load"] for p in other["points"] if "error" in p])
    out["sentence"] = sentence(out)
    return out


def _mn(f: float) -> str:
    return f"{f * 1e3:.3g} mN"


def _short(method: str) -> str:
    return method.split(" (")[0]


def _times(a: Mapping[str, Any], check: Mapping[str, Any]) -> str:
    t = [a.get("wall_time_other"), a.get("wall_time")]
    return "" if None in t else (f" ({_short(check['other_method'])} {t[0]:.3g} s, "
                                 f"{_short(check['method'])} {t[1]:.3g} s)")


def sentence(check: Mapping[str, Any]) -> str:
    """How the two continuum methods agree per bump, load by load, and which loads the
    compare's continuum then carries alone."""
    if not check["loads"]:
        return (f"Cross-check: the run in {check['directory']} has no point at the compare's loads "
                "with per-bump arrays; the two continuum methods were not compared.")
    parts = []
    for a in check["loads"]:
        contacts = (f"touch the same {a['n_contacts']:.0f} bumps" if a["same_contacts"] and
                    a["n_contacts"] == a["n_contacts_other"] else
                    f"touch {a['n_contacts_other']:.0f} and {a['n_contacts']:.0f} bumps")
        verdict = "within" if a["passed"] else "NOT within"
        parts.append(f"at {_mn(a['load'])}{_times(a, check)} they {contacts}; over the {a['bumps_compared']} "
                     f"bumps compared the per-bump forces differ by {a['force_rms']:.2%} RMS and "
                     f"{a['force_max']:.2%} at most of the largest force ({verdict} the {a['tolerance']:.0%} RMS "
                     f"tolerance), P_max by {a['pmax_rms']:.2%} RMS and {a['pmax_max']:.2%} at most of the "
                     f"largest P_max, the largest P_max by {a['pmax_max_difference']:.2%}")
    text = (f"The continuum by two methods, the {check['other_method']} and the {check['method']}: "
            + "; ".join(parts) + ".")
    rest = [f for f in check["reference_only"] if f > max(a["load"] for a in check["loads"])]
    if rest:
        where = f"At {_mn(rest[0])}" if len(rest) == 1 else f"From {_mn(min(rest))} to {_mn(max(rest))}"
        text += f" {where} the continuum is the {_short(check['method'])} alone."
    return text
