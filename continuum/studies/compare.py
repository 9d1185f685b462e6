"""superlub compare: the same scene through the reductions and the continuum model.

Runs (cached, resumable) the tethered reduction, the half-space reduction and the
continuum (the scene's [continuum] method: FE or boundary elements) over the scene's loads,
plus a single-bump FE study for the bump compliance (not under the boundary elements:
_single_bump), and writes DIR/results.json (kind "compare") with:

- per load, side by side: bumps in contact N, peak pressure, COF (the continuum's only
  where it slid), contact radius; per-bump forces and P_max matched by bump id (the FE's
  are full-bump equivalents) with the bumps' positions, for the maps;
- fitted exponents of N and P_max against F_N next to the S (1/2, 1/6) and O (2/5, 1/5)
  limits (docs/model.md section 3); F_trans of each model, the continuum's interpolated in
  log P_max against log F_N between the loads that bracket P_crit, with an error bar
  (continuum_f_trans);
- K_z calibration: from the single-bump compliance, w = f / K_z + (f / k_H)^(2/3) solved
  for K_z at each single-bump load (median), and by fitting the tethered reduction's
  per-bump forces to the continuum's (golden section in log K_z);
- what the reduction leaves out: the share of each FE bump's substrate deflection that
  its neighbours' loads cause, (w_i - delta_H(f_i) - f_i / K_single) / (w_i - delta_H(f_i)),
  w_i the rigid slider's interference at bump i;
- verdicts: each quantity, both values, the difference, the tolerance (TOLERANCES, with
  the reason), pass or fail, the load range in which each reduction holds, and their
  summary (verdict_summary: what a report opens with, with a sentence of reading).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from continuum.bem.moduli import fe_slides
from continuum.results import CHECK_NAMES, MODEL_NAMES
from dem_ref import hertz
from dem_ref.lattice import sag
from dem_ref.quasistatic import QuasiStatic

from .friction_check import continuum_cof

if TYPE_CHECKING:
    from continuum.scene import Scene
    from continuum.studies.distributed import Engine

# relative tolerances of the verdicts, and why
TOLERANCES = {
    "n_contacts": (0.05, "bumps in contact: 5 %, and at least one bump"),
    "pmax_max": (0.03, "F_trans ~ P_max^(1/s), s ~ 0.12-0.17: 3 % in P_max is 18-25 % in F_trans"),
    "cof": (0.03, "COF under the scene's friction rule, slider over the continuum's position: 3 %, "
                  "the accuracy a design above F_trans is judged by (below it every model gives mu1)"),
    "forces": (0.02, "per-bump forces: RMS difference within 2 % of the largest continuum force "
                     "(the continuum's own level 0 -> 1 change is 0.4 % RMS)"),
    "f_trans": (0.25, "3 % in P_max at the switch (the P_max tolerance) over the slope s ~ 0.12-0.17"),
    "exponent": (0.05, "fitted exponents: absolute 0.05 (the S and O limits differ by 0.1)"),
}
LIMITS = {"n_contacts": {"S": 0.5, "O": 0.4}, "pmax_max": {"S": 1 / 6, "O": 0.2}}
MODELS = ("tethered", "halfspace", "fe")


def load_arrays(directory, rec):
    """Per-contact / per-bump arrays of a point record ({} when none were kept)."""
    if not rec.get("arrays"):
        return {}
    f = Path(directory) / rec["arrays"]
    return dict(np.load(f)) if f.exists() else {}


def fitted_exponent(loads, values):
    """Least-squares slope of log value against log F_N (nan with fewer than 2 points)."""
    x, y = np.asarray(loads, float), np.asarray(values, float)
    keep = (x > 0) & (y > 0)
    if keep.sum() < 2:
        return math.nan
    return float(np.polyfit(np.log(x[keep]), np.log(y[keep]), 1)[0])


def bracketed_f_trans(points, p_crit):
    """F_N [N] where max P_max reaches p_crit, log-log interpolated between the solved loads
    that bracket it (continuum.studies.transition's bracket and interpolate).

    Returns (value, "interpolated", (below, above, slope)), or (None, note, None) with the
    note "above"/"below" the load range (or "no points").
    """
    from .transition import bracket, interpolate
    pts = [p for p in points if "error" not in p]
    if not pts:
        return None, "no points", None
    lo, hi = bracket(pts, p_crit)
    if hi is None:
        return None, f"above {max(p['normal_load'] for p in pts):g} N", None
    if lo is None:
        return None, f"below {min(p['normal_load'] for p in pts):g} N", None
    value, s = interpolate(lo, hi, p_crit)
    return value, "interpolated", (lo, hi, s)


def matched_forces(dem_arrays, fe_arrays):
    """(ids, r [m], f_dem, f_fe) over the FE's bumps, DEM force 0 where it has no contact."""
    ids = np.asarray(fe_arrays["ids"])
    r = np.hypot(fe_arrays["x"], fe_arrays["y"])
    return ids, r, _by_id(dem_arrays, "force", ids), np.asarray(fe_arrays["force"])


def force_mismatch(f_dem, f_fe):
    """RMS(f_dem - f_fe) / max f_fe over matched bumps."""
    top = float(np.max(f_fe)) if len(f_fe) else 0.0
    return float(np.sqrt(np.mean((f_dem - f_fe) ** 2)) / top) if top > 0 else math.nan


def single_bump_kz(points, c):
    """K_z [N/m] from single-bump FE points: f / (w - delta_H(f)), median over loads."""
    subs = [(p["normal_load"], p["approach"] - hertz.overlap(p["normal_load"], c.e_eff, c.r_eff)) for p in points]
    ks = [f / sub for f, sub in subs if f > 0 and sub > 0]
    return float(np.median(ks)) if ks else math.nan


def fit_kz(scene, fe_points, fe_arrays, lo=1e3, hi=1e8, iterations=40):
    """K_z [N/m] minimising the tethered reduction's per-bump force mismatch to the FE's."""
    def cost(log_k):
        qs = QuasiStatic(scene.replace({"tethers.k_z": math.exp(log_k)}))
        num = den = 0.0
        for p, fa in zip(fe_points, fe_arrays):
            if not fa:
                continue
            st = qs.solve_at(p["normal_load"], 0.0, 0.0)
            _, _, f_dem, f_fe = matched_forces(dict(ids=st["ids"], force=st["force"]), fa)
            num += float(np.sum((f_dem - f_fe) ** 2))
            den += float(np.sum(f_fe ** 2))
        return num / den if den else math.nan
    a, b = math.log(lo), math.log(hi)
    g = (math.sqrt(5.0) - 1.0) / 2.0
    x1, x2 = b - g * (b - a), a + g * (b - a)
    c1, c2 = cost(x1), cost(x2)
    for _ in range(iterations):
        if c1 <= c2:
            b, x2, c2 = x2, x1, c1
            x1 = b - g * (b - a)
            c1 = cost(x1)
        else:
            a, x1, c1 = x1, x2, c2
            x2 = a + g * (b - a)
            c2 = cost(x2)
    best = x1 if c1 <= c2 else x2
    return math.exp(best), float(min(c1, c2))


def neighbour_share(scene, fe_rec, fe_arr, k_single, c):
    """Median and max over FE bumps of the neighbours' share of the substrate deflection."""
    if not fe_arr or not math.isfinite(k_single):
        return math.nan, math.nan
    f = np.asarray(fe_arr["force"])
    touching = f > 0
    if not touching.any():
        return math.nan, math.nan
    r_s = scene.slider.radius
    r = np.hypot(fe_arr["x"], fe_arr["y"])
    dz = np.asarray(fe_arr.get("dz", np.zeros(len(f))))
    w = fe_rec["approach"] - sag(r, r_s) - (float(np.max(dz)) - dz)
    sub = w - hertz.overlap(f, c.e_eff, c.r_eff)
    share = (sub - f / k_single) / np.where(sub > 0, sub, np.nan)
    share = share[touching & (sub > 0)]
    if not len(share):
        return math.nan, math.nan
    return float(np.median(share)), float(np.max(share))


def verdict(quantity, reduction, continuum, tol_key=None, load=None, absolute=False, floor=0.0):
    """One verdict row: difference (relative unless ``absolute``) against its tolerance."""
    tol, why = TOLERANCES[tol_key or quantity]
    row = dict(quantity=quantity, load=load, reduction=reduction, continuum=continuum)
    if reduction is None or continuum is None or not all(
            math.isfinite(v) for v in (reduction, continuum)):
        return dict(row, difference=None, tolerance=tol, passed=False, why=why + " (value missing)")
    if absolute:
        diff = abs(reduction - continuum)
    else:
        diff = abs(reduction - continuum) / max(abs(continuum), 1e-300)
        tol = max(tol, floor / max(abs(continuum), 1e-300))
    return dict(row, difference=diff, tolerance=tol, passed=bool(diff <= tol), why=why)


def f_trans_verdict(reduction, continuum, note, loads, quantity="F_trans"):
    """F_trans check; when the continuum's lies outside its loads, agree on the side."""
    row = verdict(quantity, reduction, continuum, tol_key="f_trans")
    if continuum is not None or not loads:
        return row
    above = note.startswith("above")
    passed = (reduction is None or reduction > max(loads)) if above else (
        reduction is not None and reduction < min(loads))
    return dict(row, continuum=note, passed=bool(passed), why=TOLERANCES["f_trans"][1]
                + f"; the continuum's F_trans is {note}: the reduction's must be too")


def _dz_of(scene, ids, reach):
    """dz [m] of the bumps ``ids`` (the DEM's lattice function), 0 for unknown ids."""
    from dem_ref.lattice import Bumps
    b = Bumps(scene.pattern, -reach, reach, -reach, reach)
    return _by_id(dict(ids=b.ids, dz=b.dz), "dz", ids)


def analyse(scene, runs, single=None):
    """The compare results from finished runs {model: (directory, results dict)}; ``single``
    the single-bump continuum points (None: no calibration from them)."""
    from dem_ref.contact import contact_constants
    c = contact_constants(scene.pattern, scene.material, scene.slider, scene.coating)
    fe_pts, fe_arr = _continuum_points(scene, *runs["fe"])
    rows, forces, verdicts, holds = _per_load(scene, runs, fe_pts, fe_arr)
    loads = [r["normal_load"] for r in rows]
    exponents = _exponents(rows, verdicts)
    f_trans = _f_trans(scene, runs, fe_pts)
    verdicts += [f_trans_verdict(f_trans[m], f_trans["fe"], f_trans["fe_note"], loads, quantity="F_trans" + tag)
                 for m, tag in (("tethered", ""), ("halfspace", " (half-space)"))]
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
    res["summary"] = verdict_summary(res)
    return res


def slid(point):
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
            fa["dz"] = _dz_of(scene, fa["ids"], 4 * max(np.hypot(fa["x"], fa["y"]).max(), 1e-9))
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
            entry, vs = _model_checks(scene, m, row[m], arr, p, fa, target)
            forces.append(entry)
            verdicts.extend(vs)
            holds[m][target] = all(v["passed"] for v in vs)
        rows.append(row)
    return rows, forces, verdicts, holds


def _model_checks(scene, model, d, arr, p, fa, load):
    """(per-bump force entry, verdicts) of one reduction ``d`` against the continuum point
    ``p`` at ``load`` [N]; ``arr``, ``fa`` their per-contact / per-bump arrays."""
    entry = dict(model=model, load=load)
    if fa and arr:
        ids, r, f_dem, f_fe = matched_forces(arr, fa)
        entry.update(ids=ids.tolist(), r=r.tolist(), x=np.asarray(fa["x"]).tolist(),
                     y=np.asarray(fa["y"]).tolist(), reduction=f_dem.tolist(),
                     continuum=f_fe.tolist(), pmax_reduction=_by_id(arr, "pmax", ids).tolist(),
                     pmax_continuum=np.asarray(fa["pmax"]).tolist(),
                     mismatch=force_mismatch(f_dem, f_fe))
    tag = "" if model == "tethered" else " (half-space)"
    vs = [verdict("n_contacts" + tag, _origin(d, "n_contacts"), p["n_contacts"], load=load,
                  floor=1.0, tol_key="n_contacts"),
          verdict("pmax_max" + tag, _origin(d, "pmax_max"), p["pmax_max"], load=load,
                  tol_key="pmax_max")]
    cof = continuum_cof(p)
    if cof is not None:
        vs.append(verdict("cof" + tag, _origin(d, "cof"), cof, load=load, tol_key="cof"))
    if "mismatch" in entry:
        vs.append(verdict("forces" + tag, entry["mismatch"], 0.0, load=load, absolute=True,
                          tol_key="forces"))
    return entry, vs


def _by_id(arr, key, ids):
    """arr[key] of the bumps ``ids`` (0 where the reduction has no contact)."""
    table = dict(zip(np.asarray(arr.get("ids", [])).tolist(), np.asarray(arr.get(key, [])).tolist()))
    return np.array([table.get(int(k), 0.0) for k in ids])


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
                                tol_key="exponent", absolute=True))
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


def continuum_f_trans(points, p_crit):
    """The continuum's F_trans [N] from its solves, with a relative error bar.

    Between the two loads that bracket P_crit, log P_max is interpolated linearly in log
    F_N (bracketed_f_trans). Error parts, in quadrature: the deciding bump's P_max error
    dP/P (the shape check of the bracket solves, continuum.studies.transition.pmax_error)
    over the bracket's slope s; and the interpolation's own error, the shift of the
    crossing when a quadratic in log-log through the bracket and its nearest third solve
    replaces the line (without a third solve the interpolation error is unknown: no error
    bar). Returns dict(value, note, error, range, bracket, parts)."""
    from .transition import pmax_error
    value, note, found = bracketed_f_trans(points, p_crit)
    if value is None:
        return dict(value=None, note=note)
    lo, hi, s = found
    pts = sorted((p for p in points if "error" not in p), key=lambda p: p["normal_load"])
    d_p, _parts = pmax_error(lo, hi)
    parts = dict(pmax=d_p, slope=s, from_pmax=d_p / s, interpolation=_quadratic_shift(pts, lo, hi, p_crit, value))
    out = dict(value=value, note=note, bracket=[lo["normal_load"], hi["normal_load"]], parts=parts)
    if parts["interpolation"] is not None:
        err = math.hypot(parts["from_pmax"], parts["interpolation"])
        out.update(error=err, range=[value * (1 - err), value * (1 + err)])
    return out


def _quadratic_shift(pts, lo, hi, p_crit, linear):
    """|F_quadratic / F_linear - 1| of the P_crit crossing (continuum_f_trans), None without
    a third solve next to the bracket."""
    i = pts.index(lo)
    third = [q for q in (pts[i - 1] if i > 0 else None, pts[i + 2] if i + 2 < len(pts) else None) if q]
    if not third:
        return None
    near = min(third, key=lambda q: abs(math.log(q["normal_load"] / linear)))
    x = np.log([p["normal_load"] for p in (lo, hi, near)])
    y = np.log([p["pmax_max"] for p in (lo, hi, near)])
    a, b, c0 = np.polyfit(x, y, 2)
    roots = np.roots([a, b, c0 - math.log(p_crit)])
    roots = [float(r.real) for r in roots if abs(r.imag) < 1e-12 and x[0] - 1e-12 <= r.real <= x[1] + 1e-12]
    if not roots:
        return None
    return abs(math.exp(roots[0]) / linear - 1.0)


def verdict_summary(res):
    """The verdict a report opens with: per reduction the load range [N] where it holds, its
    checks grouped by quantity (tolerance, loads passed, worst difference and where), its
    F_trans beside the continuum's, and one sentence of reading (``reading``)."""
    loads = res["holds"]["loads"]
    out = dict(loads=loads, reductions={}, f_trans=res["f_trans"])
    for m, key, tag in (("tethered", "holds", ""), ("halfspace", "holds_halfspace", " (half-space)")):
        mine = [v for v in res["verdicts"] if v["quantity"].endswith(tag) and
                (tag or "(half-space)" not in v["quantity"])]
        passed, rng = res[key]["passed"], res[key]["range"]
        first = min((f for f, ok in zip(loads, passed) if not ok and (rng is None or f > rng[1])), default=None)
        out["reductions"][m] = dict(range=rng, fails_from=first, loads_passed=sum(passed), checks=_grouped(mine, tag),
                                    failed_at=[v["quantity"].removesuffix(tag) for v in mine  # failing at first
                                               if first is not None and v["load"] == first and not v["passed"]])
    out["reading"] = reading(out)
    return out


def _grouped(verdicts, tag):
    """Verdicts grouped by quantity (the model's tag dropped): tolerance, passed / of, the
    worst difference and its load."""
    groups = {}
    for v in verdicts:
        groups.setdefault(v["quantity"].removesuffix(tag), []).append(v)
    out = []
    for q, vs in groups.items():
        worst = max((v for v in vs if v["difference"] is not None),
                    key=lambda v: v["difference"] / max(v["tolerance"], 1e-300), default=None)
        out.append(dict(quantity=q, tolerance=vs[0]["tolerance"], why=vs[0]["why"],
                        passed=sum(v["passed"] for v in vs), of=len(vs),
                        worst=worst["difference"] if worst else None,
                        worst_load=worst["load"] if worst else None))
    return out


def _mn(f):
    return f"{f * 1e3:.3g} mN"


def reading(summary):
    """One sentence: where each reduction holds over the loads checked, and how its F_trans
    stands to the continuum's (inside its error bar or how far off)."""
    loads = summary["loads"]
    parts = []
    for m, r in summary["reductions"].items():
        if r["range"] is None:
            parts.append(f"the {MODEL_NAMES[m]} reduction holds at none of them")
        elif r["loads_passed"] == len(loads):
            parts.append(f"the {MODEL_NAMES[m]} reduction holds at every one")
        else:
            fail = (f" and fails at {_mn(r['fails_from'])} ("
                    + ", ".join(CHECK_NAMES.get(q, q) for q in r["failed_at"]) + ")"
                    if r["fails_from"] is not None else "")
            parts.append(f"the {MODEL_NAMES[m]} reduction holds from {_mn(r['range'][0])} to "
                         f"{_mn(r['range'][1])}{fail}")
    text = f"Over {_mn(loads[0])} to {_mn(loads[-1])}, " + " and ".join(parts)
    ft = summary["f_trans"]
    if ft["fe"] is None:
        return text + f"; the continuum's F_trans lies {ft['fe_note']}, beyond the loads run."
    err = ft.get("fe_error")
    text += f"; the continuum's F_trans is {_mn(ft['fe'])}" + (f" +- {err:.1%}" if err else " (no error bar)")
    rel = []
    for m in ("halfspace", "tethered"):
        v = ft.get(m)
        if v is None:
            rel.append(f"the {MODEL_NAMES[m]} reduction finds none")
            continue
        d = v / ft["fe"] - 1.0
        inside = err is not None and abs(d) <= err
        where = f"inside its error bar ({d:+.1%})" if inside else f"{abs(d):.1%} {'low' if d < 0 else 'high'}"
        rel.append(f"the {MODEL_NAMES[m]} reduction's {_mn(v)} is {where}")
    return text + ": " + ", ".join(rel) + "."


def holding_range(holds):
    """[lowest, highest] load [N] of the longest unbroken run of passing loads in
    ``holds`` [(load, passed)] (the lowest such run on a tie), or None when none passes: a
    reduction that fails at 10 mN and passes again at 30 mN holds up to 5 mN, not to 30."""
    best, run = None, []
    for f, ok in sorted(holds) + [(math.inf, False)]:
        if ok:
            run.append(f)
            continue
        if run and (best is None or len(run) > len(best)):
            best = run
        run = []
    return [best[0], best[-1]] if best else None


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
        for q in ("n_contacts", "pmax_max", "cof", "contact_radius"):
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
                engine: Engine | None = None) -> dict:
    """Run every model on ``scene`` (cached), analyse, write DIR/results.json and plots.

    ``continuum_dir``: take the continuum's points from that finished ``superlub fe`` run
    (its results.json and points/) instead of solving them here. ``friction``: the friction
    rows (continuum/studies/friction_check.py) also for a scene without sliding. ``engine``
    (continuum.studies.distributed.Engine) runs the four studies (two reductions, the continuum,
    the single-bump continuum, by the scene's own [continuum] method) as tasks, serially by
    default."""
    import json

    from continuum.results import machine, versions, write_json

    from .dem import run_dem
    from .distributed import Engine
    from .fe import run_fe
    out_dir = Path(out_dir)
    engine = engine or Engine()
    say = progress and not engine.distributed
    single, single_note = _single_bump(scene)
    jobs = [(run_dem, (scene.replace({"tethers.model": m}), out_dir / name, None, say))
            for name, m in (("tethered", "independent"), ("halfspace", "halfspace"))]
    if continuum_dir is None:
        jobs.append((run_fe, (scene, out_dir / "fe", level, say, False)))
    if single is not None:
        jobs.append((run_fe, (single, out_dir / "fe_single", level, say, False)))
    done = engine.map(_call, jobs, label="compare")
    runs = {"tethered": (out_dir / "tethered", done[0]), "halfspace": (out_dir / "halfspace", done[1])}
    runs["fe"] = ((out_dir / "fe", done[2]) if continuum_dir is None else
                  (Path(continuum_dir), json.loads((Path(continuum_dir) / "results.json").read_text())))
    single_pts = [p for p in done[-1]["points"] if "error" not in p] if single is not None else None
    res = analyse(scene, runs, single_pts)
    res["calibration"].update(single_bump_method=scene.continuum.method, single_bump_note=single_note)
    if fe_slides(scene) or friction:
        res["friction"] = _friction(scene, *runs["fe"])
    res.update(scene=scene.to_dict(), versions=versions(), machine=machine(),
               command=f"superlub compare {scene.source or scene.name}"
                       + (f" --level {level}" if level is not None else "")
                       + (f" --continuum {continuum_dir}" if continuum_dir is not None else "")
                       + (" --friction" if friction else ""),
               single_bump_loads=list(single.load.normal_load) if single is not None else [])
    write_json(out_dir / "results.json", res)
    from continuum.report.compare import plot
    plot(res, out_dir)
    return res


def _single_bump(scene):
    """(the single-bump FE scene or None, a note) of the K_z calibration. Under
    ``[continuum] method = "bem"`` it is skipped: at the single-apex loads the boundary
    elements' cells (8 per microcontact radius, a few nm) make a ~2500^2 grid, minutes per
    point, and on a half-space Hertz already holds the substrate's share, so their
    single-bump K_z would be the cap's compliance alone, not the FE block's. The fit of
    the tethered reduction's per-bump forces to the continuum's (k_z_fit) still runs.
    Also None when the height scatter leaves no load at which only the central apex touches."""
    if scene.continuum.method == "bem":
        return None, ("no single-bump K_z: the scene's continuum is the boundary elements "
                      "(a half-space: no block compliance to calibrate; the fitted K_z still runs)")
    try:
        single = single_bump_scene(scene)
    except ValueError as exc:
        return None, f"no single-bump K_z: {exc}"
    return single.replace({"continuum.method": "fe"}), "single-bump K_z from the FE (fe_single)"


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


def single_bump_scene(scene):
    """The scene at loads where only the central apex touches, frictionless normal loading.

    The first ring of bumps (distance p) meets the slider once the centre's approach
    exceeds the slider's sag there, R_s - sqrt(R_s^2 - p^2); the loads are 0.1, 0.2 and
    0.4 of the Hertz force at that approach (the tethers only make it later).
    """
    from dem_ref.contact import contact_constants
    c = contact_constants(scene.pattern, scene.material, scene.slider, scene.coating)
    r_s, p = scene.slider.radius, scene.pattern.pitch
    gap = sag(p, r_s) - 2.0 * scene.pattern.height_scatter
    if gap <= 0:
        raise ValueError("height scatter too large for a single-bump study")
    f1 = float(hertz.normal_force(gap, c.e_eff, c.r_eff))
    return scene.replace({"load.normal_load": (0.1 * f1, 0.2 * f1, 0.4 * f1),
                          "continuum.sliding": "no"})
