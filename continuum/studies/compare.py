"""superlub compare: the same scene through the reductions and the continuum model.

Runs (cached, resumable) the tethered reduction, the half-space reduction and the
continuum (the scene's [continuum] method: FE or boundary elements) over the scene's loads,
plus a single-bump FE study for the bump compliance (not under the boundary elements:
continuum.studies.calibration.single_bump_plan), and writes DIR/results.json (kind
"compare") with:

- per load, side by side: bumps in contact N, peak pressure, COF (the continuum's only
  where it slid), contact radius; per-bump forces and P_max matched by bump id (the FE's
  are full-bump equivalents, continuum.studies.matching) with the bumps' positions, for
  the maps;
- fitted exponents of N and P_max against F_N next to the S (1/2, 1/6) and O (2/5, 1/5)
  limits (docs/model.md section 3); F_trans of each model, the continuum's interpolated in
  log P_max against log F_N between the loads that bracket P_crit, with an error bar
  (continuum.studies.transition.continuum_f_trans);
- K_z calibration and the neighbours' share of each bump's substrate deflection
  (continuum.studies.calibration);
- verdicts: each check with its reduction, both values, the difference, the tolerance,
  pass or fail, the load range in which each reduction holds, and their summary
  (continuum.studies.verdicts);
- with ``--cross-check DIR`` (a finished `superlub fe` run of the same bodies by the other
  method, as a rule the dolfinx FE beside the boundary elements), how the two continuum
  methods agree per bump at the loads both solved (continuum.studies.cross_check);
- speed against error: per load, each model's wall time per load point against its error
  relative to the continuum (continuum.studies.speed_error).

This module runs the study and assembles those pieces; the checks' rules live in
verdicts.py, the calibration in calibration.py.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from continuum.bem.moduli import fe_slides
from dem_ref.errors import InputError
from dem_ref.quasistatic import QuasiStatic

from .calibration import fit_kz, neighbour_share, single_bump_kz, single_bump_plan
from .cross_check import cross_check
from .friction_check import continuum_cof
from .matching import by_id, dz_of, force_mismatch, load_arrays, matched_forces
from .speed_error import speed_error
from .transition import continuum_f_trans
from .verdicts import f_trans_verdict, holding_range, verdict, verdict_summary

if TYPE_CHECKING:
    from continuum.scene import Scene
    from continuum.studies.distributed import Engine

LIMITS = {"n_contacts": {"S": 0.5, "O": 0.4}, "pmax_max": {"S": 1 / 6, "O": 0.2}}
MODELS = ("tethered", "halfspace", "fe")


def fitted_exponent(loads, values) -> float:
    """Least-squares slope of log value against log F_N (nan with fewer than 2 points)."""
    x, y = np.asarray(loads, float), np.asarray(values, float)
    keep = (x > 0) & (y > 0)
    if keep.sum() < 2:
        return math.nan
    return float(np.polyfit(np.log(x[keep]), np.log(y[keep]), 1)[0])


def analyse(scene: Scene, runs: dict, single: list[dict] | None = None,
            cross_dir: str | Path | None = None) -> dict:
    """The compare results from finished runs {model: (directory, results dict)}; ``single``
    the single-bump continuum points (None: no calibration from them); ``cross_dir`` the
    other continuum method's finished run (continuum.studies.cross_check; None: none)."""
    from dem_ref.contact import contact_constants
    c = contact_constants(scene.pattern, scene.material, scene.slider, scene.coating)
    fe_pts, fe_arr = _continuum_points(scene, *runs["fe"])
    rows, forces, verdicts, holds = _per_load(scene, runs, fe_pts, fe_arr)
    loads = [r["normal_load"] for r in rows]
    exponents = _exponents(rows, verdicts)
    f_trans = _f_trans(scene, runs, fe_pts)
    verdicts += [f_trans_verdict(f_trans[m], f_trans["fe"], f_trans["fe_note"], loads, model=m)
                 for m in ("tethered", "halfspace")]
    calib = {"k_z_scene": scene.tethers.k_z, "k_z_single_bump": single_bump_kz(single, c) if single else math.nan}
    if any(fe_arr):
        calib["k_z_fit"], calib["fit_cost"] = fit_kz(scene, fe_pts, fe_arr)
    share = [neighbour_share(scene, p, fa, calib["k_z_single_bump"], c) for p, fa in zip(fe_pts, fe_arr)]
    held = {m: dict(passed=[h.get(f, False) for f in loads], range=holding_range(h.items()))
            for m, h in holds.items()}
    res = dict(kind="compare", rows=[_row_table(r) for r in rows], forces=forces,
               exponents=exponents, f_trans=f_trans, calibration=calib,
               neighbour_share=[dict(load=f, median=s[0], max=s[1]) for f, s in zip(loads, share)],
               verdicts=verdicts, holds=dict(loads=loads, **held["tethered"]), holds_halfspace=held["halfspace"],
               continuum_slid=any(slid(p) for p in fe_pts))
    if cross_dir is not None:
        res["cross_check"] = cross_check(scene.to_dict(), runs["fe"][0], fe_pts, cross_dir)
    res["speed_error"] = speed_error(rows, verdicts, scene.to_dict(), res.get("cross_check"))
    res["summary"] = verdict_summary(res)
    return res


def slid(point: dict) -> bool:
    """True when a continuum point ran its sliding phase (an FE point with a slide distance):
    only then are its COF and friction force computed (a normal-only FE point stores 0,
    a boundary-element point NaN)."""
    return point.get("method", "fe") == "fe" and (point.get("slide_distance") or 0.0) > 0


def _continuum_points(scene, fe_dir, fe):
    """(finished points, their per-bump arrays with the bumps' dz) of the continuum run."""
    fe_pts = [p for p in fe["points"] if "error" not in p]
    fe_arr = [load_arrays(fe_dir, p) for p in fe_pts]
    for fa in fe_arr:
        if fa:
            fa["dz"] = dz_of(scene, fa["ids"], 4 * max(np.hypot(fa["x"], fa["y"]).max(), 1e-9))
    return fe_pts, fe_arr


def _per_load(scene, runs, fe_pts, fe_arr):
    """Per continuum load: the side-by-side row, the per-bump force entries, the verdicts and
    whether each reduction passes all its checks there ({model: {load: passed}})."""
    by_load = {m: {p["normal_load"]: p for p in runs[m][1]["points"] if "error" not in p}
               for m in ("tethered", "halfspace")}
    rows, forces, verdicts = [], [], []
    holds = {"tethered": {}, "halfspace": {}}
    for p, fa in zip(fe_pts, fe_arr):
        target = p.get("target_load", p["normal_load"])
        row = dict(normal_load=target, fe=p)
        for m in ("tethered", "halfspace"):
            d = by_load[m].get(target)
            if d is None:
                row[m], holds[m][target] = None, False
                continue
            arr = load_arrays(runs[m][0], d)
            row[m] = dict(d, **_at_origin(arr))
            entry, vs = _model_checks(m, row[m], arr, p, fa, target)
            forces.append(entry)
            verdicts.extend(vs)
            holds[m][target] = all(v["passed"] for v in vs)
        rows.append(row)
    return rows, forces, verdicts, holds


def _model_checks(model, d, arr, p, fa, load):
    """(per-bump force entry, verdicts) of one reduction ``d`` against the continuum point
    ``p`` at ``load`` [N]; ``arr``, ``fa`` their per-contact / per-bump arrays."""
    entry = dict(model=model, load=load)
    if fa and arr:
        ids, r, f_dem, f_fe = matched_forces(arr, fa)
        entry.update(ids=ids.tolist(), r=r.tolist(), x=np.asarray(fa["x"]).tolist(),
                     y=np.asarray(fa["y"]).tolist(), reduction=f_dem.tolist(),
                     continuum=f_fe.tolist(), pmax_reduction=by_id(arr, "pmax", ids).tolist(),
                     pmax_continuum=np.asarray(fa["pmax"]).tolist(),
                     mismatch=force_mismatch(f_dem, f_fe))
    vs = [verdict("n_contacts", _origin(d, "n_contacts"), p["n_contacts"], load=load, floor=1.0, model=model),
          verdict("pmax_max", _origin(d, "pmax_max"), p["pmax_max"], load=load, model=model)]
    cof = continuum_cof(p)
    if cof is not None:
        vs.append(verdict("cof", _origin(d, "cof"), cof, load=load, model=model))
    if "mismatch" in entry:
        vs.append(verdict("forces", entry["mismatch"], 0.0, load=load, absolute=True, model=model))
    return entry, vs


def _exponents(rows, verdicts):
    """Fitted exponents of N and P_max per model beside the S and O limits; appends the
    tethered reduction's exponent verdicts."""
    loads = [r["normal_load"] for r in rows]
    exponents = {}
    for q in ("n_contacts", "pmax_max"):
        exponents[q] = {m: fitted_exponent(loads, [r[m][q] if m == "fe" else
                                                   _origin(r[m], q) if r.get(m) else math.nan
                                                   for r in rows]) for m in MODELS}
        exponents[q].update(LIMITS[q])
        verdicts.append(verdict(f"exponent of {q}", exponents[q]["tethered"], exponents[q]["fe"],
                                tol_key="exponent", absolute=True, model="tethered"))
    return exponents


def _f_trans(scene, runs, fe_pts):
    """F_trans [N] per model: the reductions' own searches (a secant to 1e-4 relative over
    the lattice period, dem_ref.transition), the continuum's interpolated with its error bar
    (continuum_f_trans)."""
    out = {m: (runs[m][1].get("f_trans") or [{}])[0].get("value") for m in ("tethered", "halfspace")}
    ft = continuum_f_trans(fe_pts, scene.coating.p_crit)
    out.update(fe=ft["value"], fe_note=ft["note"], fe_error=ft.get("error"),
               fe_range=ft.get("range"), fe_bracket=ft.get("bracket"),
               fe_error_parts=ft.get("parts"))
    return out


def _at_origin(arr):
    """A reduction's count and peak pressure with the slider over the origin (its stored
    contact arrays, slider position 0), where the continuum's slider stands; the point's
    own n_contacts and pmax_max are averages / maxima over the lattice period."""
    if not arr or "force" not in arr:
        return {}
    f = np.asarray(arr["force"])
    on = f > 0
    out = dict(n_contacts_origin=float(on.sum()),
               pmax_max_origin=float(np.max(np.asarray(arr["pmax"])[on])) if on.any() else 0.0)
    if "mu" in arr and on.any():      # COF there: the load-weighted mu, as the continuum's int mu p dA / F_N
        out["cof_origin"] = float(np.sum(np.asarray(arr["mu"])[on] * f[on]) / np.sum(f[on]))
    return out


def _origin(d, q):
    return d.get(q + "_origin", d[q])


def _row_table(row):
    out = dict(normal_load=row["normal_load"])
    for m in MODELS:
        d = row.get(m)
        for q in ("n_contacts", "pmax_max", "cof", "contact_radius", "wall_time"):
            if not d:
                out[f"{q}_{m}"] = None
            else:
                out[f"{q}_{m}"] = continuum_cof(d) if (m == "fe" and q == "cof") else d.get(q)
        if m != "fe" and d:
            for q in ("n_contacts", "pmax_max", "cof"):
                out[f"{q}_{m}_origin"] = _origin(d, q)
    return out


def run_compare(scene: Scene, out_dir: str | Path, level: int | None = None, progress: bool = True,
                continuum_dir: str | Path | None = None, friction: bool = False,
                engine: Engine | None = None, cross_check_dir: str | Path | None = None) -> dict:
    """Run every model on ``scene`` (cached), analyse, write DIR/results.json and plots.

    ``continuum_dir``: take the continuum's points from that finished ``superlub fe`` run
    (its results.json and points/) instead of solving them here. ``friction``: the friction
    rows (continuum/studies/friction_check.py) also for a scene without sliding. ``engine``
    (continuum.studies.distributed.Engine) runs the four studies (two reductions, the continuum,
    the single-bump continuum, by the scene's own [continuum] method) as tasks, serially by
    default. ``cross_check_dir``: a finished `superlub fe` run of the same bodies by the other
    continuum method, compared per bump (continuum.studies.cross_check)."""
    import json

    from continuum.results import machine, versions, write_json

    from .dem import run_dem
    from .distributed import Engine
    from .fe import run_fe
    if continuum_dir is not None and not (Path(continuum_dir) / "results.json").exists():
        raise InputError(f"continuum {continuum_dir}: no results.json there; run superlub fe first")
    out_dir = Path(out_dir)
    engine = engine or Engine()
    say = progress and engine.task_lines
    single, single_note = single_bump_plan(scene)
    jobs: list[tuple[Callable[..., dict], tuple]] = [
        (run_dem, (scene.replace({"tethers.model": m}), out_dir / name, None, say))
        for name, m in (("tethered", "tethered"), ("halfspace", "halfspace"))]
    if continuum_dir is None:
        jobs.append((run_fe, (scene, out_dir / "fe", level, say, False)))
    if single is not None:
        jobs.append((run_fe, (single, out_dir / "fe_single", level, say, False)))
    done = engine.map(_call, jobs, label="compare")
    runs = {"tethered": (out_dir / "tethered", done[0]), "halfspace": (out_dir / "halfspace", done[1])}
    runs["fe"] = ((out_dir / "fe", done[2]) if continuum_dir is None else
                  (Path(continuum_dir), json.loads((Path(continuum_dir) / "results.json").read_text())))
    single_pts = [p for p in done[-1]["points"] if "error" not in p] if single is not None else None
    res = analyse(scene, runs, single_pts, cross_check_dir)
    res["calibration"].update(single_bump_method=scene.continuum.method, single_bump_note=single_note)
    if fe_slides(scene) or friction:
        res["friction"] = _friction(scene, *runs["fe"])
    res.update(scene=scene.to_dict(), versions=versions(), machine=machine(),
               command=f"superlub compare {scene.source or scene.name}"
                       + (f" --level {level}" if level is not None else "")
                       + (f" --continuum {continuum_dir}" if continuum_dir is not None else "")
                       + (" --friction" if friction else "")
                       + (f" --cross-check {cross_check_dir}" if cross_check_dir is not None else ""),
               single_bump_loads=list(single.load.normal_load) if single is not None else [])
    write_json(out_dir / "results.json", res)
    from continuum.report.compare import plot
    plot(res, out_dir)
    return res


def _friction(scene, fe_dir, fe):
    """compare's friction rows (continuum.studies.friction_check) on the continuum's points."""
    from dem_ref.halfspace import HalfSpace

    from .dem import other_rule
    from .friction_check import friction_rows
    pts = [p for p in fe["points"] if "error" not in p]
    rules = (scene.coating.friction_rule, other_rule(scene.coating.friction_rule))
    return friction_rows(scene, pts, [load_arrays(fe_dir, p) for p in pts],
                         {name: {r: cls(scene.replace({"coating.friction_rule": r})) for r in rules}
                          for name, cls in (("tethered", QuasiStatic), ("halfspace", HalfSpace))})


def _call(fn, args):
    """One of run_compare's studies (a task of its engine)."""
    return fn(*args)
