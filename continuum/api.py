"""superlub from Python (notebooks, scripts): the studies the command line runs, with plain
results and matplotlib Figures.

    from continuum import api
    scene = api.scene("scenes/default.toml")                   # a file, or a dict with units:
    scene = api.scene({"coating": {"p_crit": "2 GPa"}, "load": {"normal_load": ["1 mN", "5 mN"]}})
    scene = api.with_values(scene, {"pattern.bump_radius": "4 um"})
    sweep = api.reduction(scene, model="halfspace")             # every load and F_trans
    sweep.f_trans[0].value                                      # N
    point = api.reduction_point(scene, "3 mN")                  # one load
    fe = api.continuum(scene, loads=["1 mN"], level=0)          # the continuum (dolfinx)
    check = api.compare(scene)                                  # reductions against it
    fig = api.cof_figure(sweep, fe)                             # matplotlib Figure

Every function runs the study module the matching ``superlub`` command runs
(continuum.studies.dem.run_dem, .fe.run_fe, .compare.run_compare) into a directory, so a
result is the same numbers as the CLI's on the same scene and is cached the same way (a
repeated call reuses the finished points). Quantities are SI in every result (N, m, Pa);
inputs take numbers in SI or strings with units ("3 mN", "4 GPa"), and every value a scene
takes (``model="independent"``, the scene's old name of "tethered", as well). Bad input, and
a load beyond a model's range or budget, raise an InputError of one line, the one the
command line prints. Figures are built
without pyplot (continuum/report/figure.py): no backend is chosen for the caller; show one
in a notebook by leaving it as a cell's value, or ``fig.savefig("x.png")``.
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from continuum.scene import Scene, SceneError, from_dict, load
from continuum.scene.schema import SECTIONS, fields_of
from dem_ref.params import Tethers, choice_names

if TYPE_CHECKING:
    from matplotlib.figure import Figure

# the reductions by every name a scene gives them: [tethers] model's choices and old names
MODELS = choice_names(Tethers, "model")

Quantity = float | str
SceneSource = str | Path | Mapping | Scene


# --- results as plain objects -----------------------------------------------------------
@dataclass(frozen=True)
class Point:
    """One load point of a study. SI: loads and forces [N], lengths [m], pressures [Pa];
    ``error`` names why a failed point failed (its numbers are then NaN). ``cof`` is under
    the scene's ``friction_rule``; a reduction's point also has ``cof_by_rule``, the COF
    under both rules ({"pointwise": ..., "per_bump": ...})."""

    normal_load: float
    n_contacts: float
    contact_radius: float
    pmax_max: float
    pmax_mean: float
    friction_force: float
    cof: float
    params: dict = field(default_factory=dict)
    error: str | None = None
    friction_rule: str | None = None
    cof_by_rule: dict = field(default_factory=dict)
    record: dict = field(default_factory=dict, repr=False)

    @classmethod
    def of(cls, rec: Mapping) -> Point:
        other = ("params", "error", "friction_rule", "cof_by_rule", "record")
        names = [f.name for f in dataclasses.fields(cls) if f.name not in other]
        nums = {k: math.nan if rec.get(k) is None else float(rec[k]) for k in names}
        return cls(**nums, params=dict(rec.get("params") or {}), error=rec.get("error"),
                   friction_rule=rec.get("friction_rule"), cof_by_rule=dict(rec.get("cof_by_rule") or {}),
                   record=dict(rec))


@dataclass(frozen=True)
class FTrans:
    """The transition load of one scene variant: ``value`` [N] (None: no transition within
    the search range), or ``error`` when its search failed."""

    value: float | None
    params: dict = field(default_factory=dict)
    error: str | None = None


@dataclass(frozen=True)
class Study:
    """A finished study: ``model`` ("tethered", "halfspace" or "continuum"), its points in
    the study's order, F_trans per variant (reductions), its directory and its results.json."""

    model: str
    points: list[Point]
    f_trans: list[FTrans]
    directory: Path
    results: dict = field(repr=False)

    @property
    def failed(self) -> list[Point]:
        """The points whose solve failed (each with its ``error``), in the study's order."""
        return [p for p in self.points if p.error]


@dataclass(frozen=True)
class Comparison:
    """`superlub compare`'s answer: the load ranges [N] where each reduction holds (None:
    nowhere), F_trans per model [N], every check with its tolerance, the runs' directory."""

    holds_tethered: tuple[float, float] | None
    holds_halfspace: tuple[float, float] | None
    f_trans: dict
    verdicts: list[dict]
    directory: Path
    results: dict = field(repr=False)
    cross_check: dict | None = None      # the other continuum method per bump (compare's cross_check)
    friction: list[dict] = field(default_factory=list)     # the friction rows (compare --friction)


# --- scenes -----------------------------------------------------------------------------
def scene(source: SceneSource, name: str | None = None) -> Scene:
    """A validated Scene from a TOML file, a dict {section: {key: value}} (values with units,
    as in a scene file; unset keys are the paper's defaults) or a Scene (returned as is).
    Bad input raises SceneError, one line naming the key and what is allowed."""
    if isinstance(source, Scene):
        return source
    if isinstance(source, Mapping):
        return from_dict(dict(source), name=name or "scene")
    sc = load(source)
    return sc if name is None else Scene(name, sc.sections, sc.sweep, sc.source, sc.design)


def with_values(sc: Scene, values: Mapping[str, Any]) -> Scene:
    """A copy of ``sc`` with dotted keys set, values with units: {"coating.p_crit": "4 GPa",
    "load.normal_load": ["1 mN", "2 mN"]}; a key that was swept is no longer swept. The
    copy is validated as a scene file is (and no longer claims the file as its source)."""
    data = sc.to_dict()
    data.pop("name")
    design = data.pop("design", None)
    for key, value in values.items():
        sec, _, name = key.partition(".")
        if sec not in SECTIONS or name not in fields_of(SECTIONS[sec]):
            raise SceneError(f"{key}: not a scene key; allowed: section.key, e.g. \"coating.p_crit\"")
        data.setdefault(sec, {})[name] = list(value) if isinstance(value, (list, tuple)) else value
        data["sweep"].pop(key, None)
    out = from_dict(data, name=sc.name)
    return Scene(out.name, out.sections, out.sweep, None, sc.design if design else {})


def _with_loads(sc: Scene, loads: Sequence[Quantity] | Quantity | None) -> Scene:
    if loads is None:
        return sc
    loads = [loads] if isinstance(loads, (str, int, float)) else list(loads)
    return with_values(sc, {"load.normal_load": loads})


def _out(out: str | Path | None, sc: Scene, kind: str) -> Path:
    return Path(out) if out is not None else Path("out") / "api" / f"{sc.name}-{kind}"


# --- studies ----------------------------------------------------------------------------
def reduction(source: SceneSource, model: str = "tethered", loads: Sequence[Quantity] | None = None,
              out: str | Path | None = None, progress: bool = False) -> Study:
    """A reduction's load sweep (every [sweep] variant) and F_trans per variant: what
    ``superlub dem SCENE --model tethered|halfspace --out DIR`` computes.

    ``model``: "tethered" (the paper's independent tethers; "independent", the scene's old
    name, is taken too) or "halfspace" (bumps coupled through the elastic half-space), the
    values of [tethers] model; ``loads``: replace [load] normal_load; ``out``: the study's
    directory (default out/api/<scene>-<model>)."""
    from continuum.studies.dem import run_dem
    if model not in MODELS:
        raise SceneError(f"model = {model!r}: not a reduction; allowed: 'tethered', 'halfspace' "
                         "(or 'independent', the old name of 'tethered')")
    model = MODELS[model]
    sc = _with_loads(scene(source), loads)
    directory = _out(out, sc, model)
    res = run_dem(sc, directory, progress=progress, model=model)
    return _study(model, res, directory)


def reduction_point(source: SceneSource, load: Quantity, model: str = "tethered",
                    out: str | Path | None = None) -> Point:
    """One load [N, or a string with units] through a reduction (a scene without [sweep]).
    A load beyond the model's range or the scene's budget (docs/scenes.md, "Ranges and
    budgets") raises dem_ref.errors.BeyondRange, an InputError of one line, before any solve."""
    sc = scene(source)
    if sc.sweep:
        raise SceneError("reduction_point: the scene has a [sweep]; pick a variant with "
                         "with_values (e.g. {\"coating.p_crit\": \"2 GPa\"}) or call reduction()")
    return reduction(sc, model, [load], out).points[0]


def f_trans(source: SceneSource, model: str = "tethered", out: str | Path | None = None) -> list[FTrans]:
    """F_trans [N] of every [sweep] variant by a reduction (the search of ``superlub dem``,
    started from the scene's smallest load)."""
    return reduction(source, model, None, out).f_trans


def continuum(source: SceneSource, loads: Sequence[Quantity] | None = None, out: str | Path | None = None,
              level: int | None = None, fields: bool = True, progress: bool = True) -> Study:
    """The continuum model at the scene's loads (``superlub fe SCENE --level L --out DIR``):
    normal loading, then sliding unless [continuum] sliding = "no"; boundary elements for
    frictionless points under [continuum] method = "bem"/"auto". A point that does not
    converge comes back with ``error`` (the others still run). ``fields``: write the XDMF
    series (DIR/fields/F=<load>_<variant>/). Under mpirun, every rank calls it."""
    from continuum.studies.fe import run_fe
    if level is not None and level < 0:
        raise SceneError(f"level = {level}: must be >= 0")
    sc = _with_loads(scene(source), loads)
    directory = _out(out, sc, "fe")
    res = run_fe(sc, directory, level=level, progress=progress, fields=fields)
    return _study("continuum", res, directory)


def compare(source: SceneSource, out: str | Path | None = None, level: int | None = None,
            progress: bool = True, continuum: str | Path | None = None, friction: bool = False,
            cross_check: str | Path | None = None) -> Comparison:
    """Both reductions against the continuum at the scene's loads (``superlub compare``):
    the ranges where each holds, F_trans per model, every check with its tolerance.

    As the command's options: ``continuum`` a finished `superlub fe` run (DIR with its
    results.json) whose points are the continuum's, ``friction`` the friction rows also for a
    scene without sliding, ``cross_check`` a finished run of the same bodies by the other
    continuum method, compared per bump (its sentence in ``Comparison.cross_check``)."""
    from continuum.studies.compare import run_compare
    sc = scene(source)
    directory = _out(out, sc, "compare")
    res = run_compare(sc, directory, level=level, progress=progress, continuum_dir=continuum,
                      friction=friction, cross_check_dir=cross_check)
    holds, holds_halfspace = (_range(res[k]["range"]) for k in ("holds", "holds_halfspace"))
    return Comparison(holds, holds_halfspace, dict(res["f_trans"]), list(res["verdicts"]), directory, res,
                      res.get("cross_check"), list(res.get("friction", [])))


def _range(r: Sequence[float] | None) -> tuple[float, float] | None:
    """A holding range [lo, hi] [N] of results.json as a pair (None: nowhere)."""
    return None if r is None else (r[0], r[1])


def report(directory: str | Path, title: str | None = None) -> Path:
    """Write report.html and report.md of every results.json below ``directory`` (``superlub
    report``); returns the path of report.html."""
    from continuum.report.page import build_report
    return build_report(Path(directory), title=title)[0]


def _study(model: str, res: dict, directory: str | Path) -> Study:
    fts = [FTrans(f.get("value"), dict(f.get("params") or {}), f.get("error")) for f in res.get("f_trans", [])]
    return Study(model, [Point.of(p) for p in res["points"]], fts, Path(directory), res)


# --- figures ----------------------------------------------------------------------------
def cof_figure(*studies: Study) -> Figure:
    """COF and friction force [mN] against F_N [mN] of every study given (one line per model
    and variant, failed points left out; a reduction's COF under the other friction rule
    dashed), each reduction's F_trans dotted: a Figure."""
    from continuum.report.figure import friction_axes, subplots
    fig, (a_cof, a_force) = subplots(1, 2, figsize=(10, 4))
    for i, st in enumerate(studies):
        for j, (label, pts) in enumerate(_series(st)):
            color = f"C{(2 * i + j) % 10}"
            pts = [p for p in pts if st.model != "continuum" or p.record.get("slide_curve")]   # slid only
            loads = [p.normal_load * 1e3 for p in pts]
            rule = pts[0].friction_rule if pts else None
            a_cof.plot(loads, [p.cof for p in pts], "o-", ms=4, color=color,
                       label=f"{label}, {rule.replace('_', ' ')}" if rule else label)
            a_force.plot(loads, [p.friction_force * 1e3 for p in pts], "o-", ms=4, color=color, label=label)
            other = [r for r in (pts[0].cof_by_rule if pts else {}) if r != rule]
            if other and all(p.cof_by_rule for p in pts):
                a_cof.plot(loads, [p.cof_by_rule[other[0]] for p in pts], "s--", ms=4, mfc="none", color=color,
                           label=f"{label}, {other[0].replace('_', ' ')}")
            for ft in st.f_trans:
                if ft.value and _label(st.model, ft.params) == label:
                    a_cof.axvline(ft.value * 1e3, ls=":", color=color)
    friction_axes(a_cof, a_force, "coefficient of friction", "COF (dotted: F_trans)")
    a_cof.legend(fontsize=7)
    fig.tight_layout()
    return fig


def pmax_figure(*studies: Study, p_crit: float | None = None) -> Figure:
    """The largest peak pressure [GPa] against F_N [mN] of every study, P_crit [Pa] dashed."""
    from continuum.report.figure import subplots
    fig, ax = subplots(figsize=(5.5, 4))
    for i, st in enumerate(studies):
        for j, (label, pts) in enumerate(_series(st)):
            ax.plot([p.normal_load * 1e3 for p in pts], [p.pmax_max / 1e9 for p in pts], "o-", ms=4,
                    color=f"C{(2 * i + j) % 10}", label=label)
    if p_crit is not None:
        ax.axhline(p_crit / 1e9, ls="--", color="k", lw=0.8, label=f"P_crit {p_crit / 1e9:g} GPa")
    ax.set_xscale("log")
    ax.set(xlabel="normal load F_N [mN]", ylabel="largest peak pressure P_max [GPa]",
           title="largest microcontact pressure")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def slide_figure(study: Study) -> Figure:
    """The continuum's friction force [mN] against the slide distance [nm] of each sliding point."""
    from continuum.report.figure import subplots
    fig, ax = subplots(figsize=(5.5, 4))
    for i, p in enumerate(q for q in study.points if q.record.get("slide_curve")):
        curve = p.record["slide_curve"]
        ax.plot([c["offset"] * 1e9 for c in curve], [c["friction_force"] * 1e3 for c in curve], "o-", ms=3,
                color=f"C{i % 10}", label=f"F_N = {p.normal_load * 1e3:.3g} mN")
    ax.set(xlabel="slide distance [nm]", ylabel="friction force [mN]", title="continuum: friction while sliding")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def _series(st: Study) -> list[tuple[str, list[Point]]]:
    """[(label, points)] of a study: one per variant, solved points only, by load."""
    groups: dict[str, list[Point]] = {}
    for p in st.points:
        if not p.error:
            groups.setdefault(_label(st.model, p.params), []).append(p)
    return [(k, sorted(v, key=lambda p: p.normal_load)) for k, v in groups.items()]


def _label(model: str, params: Mapping[str, Any]) -> str:
    from continuum.results import format_params
    extra = format_params({k: v for k, v in params.items() if isinstance(v, (int, float))})
    return f"{model} {extra}".strip()
