"""A scene through the continuum model: every sweep combination and load (like dem_study).

For each variant the mesher (meshes.build.build_mesh, rank 0) builds or reuses the mesh;
every load point is a fresh FeModel (normal loading, then sliding unless [continuum]
sliding = "no"), cached on disk under a key of the resolved scene, load, level and code
version; results.json is rewritten atomically after each point, with the per-point keys
of ``superlub dem`` (dem_ref.period.PointResult.summary) plus the FE's own.
"""
from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from continuum.bem.method import split
from continuum.bem.moduli import fe_coupling, fe_slides, moduli, scene_beta
from continuum.fe.progress import Progress
from continuum.results import (
    FE_SOURCES,
    PointCache,
    code_version,
    failure,
    format_params,
    keep_finished,
    key_of,
    machine,
    versions,
    write_json,
)
from continuum.studies.progress import StudyClock
from dem_ref import hertz
from dem_ref.coating import switched
from dem_ref.errors import InputError
from dem_ref.mindlin import full_slip_distance, shear_modulus
from dem_ref.sizing import check_continuum

if TYPE_CHECKING:
    from continuum.scene import Scene
    from continuum.studies.distributed import Engine


def on_root(comm, fn):
    """fn() on rank 0, its value broadcast to every rank. An exception raised there is raised
    on every rank, so that a bad input found on rank 0 (a mesh that cannot be planned) ends
    an mpirun with its one-line error instead of leaving the other ranks in the broadcast."""
    value, error = None, None
    if comm.rank == 0:
        try:
            value = fn()
        except Exception as exc:            # re-raised below, on every rank
            error = exc
    value, error = comm.bcast((value, error), root=0)
    if error is not None:
        raise error
    return value


def _say(comm, msg):
    if comm.rank == 0:
        print(msg, file=sys.stderr, flush=True)


def resolve_slide(scene):
    """The scene with [continuum] sliding resolved ('auto': moduli.fe_slides) and an explicit
    slide distance when it slides and the distance is 0 (auto):
    three Cattaneo-Mindlin full-slip distances 3 mu F (2 - nu) / (16 G a) of a Hertz contact
    of the slider on a flat of the same material at the largest load, so the mesher cuts a
    half model and crops to the path. The solver extends the slide if full sliding needs it."""
    c = scene.continuum
    if c.sliding == "auto":
        scene = scene.replace({"continuum.sliding": "yes" if fe_slides(scene) else "no"})
        c = scene.continuum
    if c.sliding != "yes" or c.slide_distance > 0:
        return scene
    e_sub = moduli(scene)[1]        # the FE's substrate modulus (fe.model.substrate_modulus)
    nu = scene.material.poisson_ratio
    f = max(scene.load.normal_load)
    a = float(hertz.radius_at_force(f, hertz.plane_strain_modulus(e_sub, nu), scene.slider.radius))
    mu = max(scene.coating.mu_low, scene.coating.mu_high)
    slip = full_slip_distance(mu, f, a, shear_modulus(e_sub, nu), nu)
    return scene.replace({"continuum.slide_distance": 3 * slip})


def mesh_for(scene, level, comm, progress):
    """(dolfinx mesh, facet tags, mesher summary) of the scene, built on rank 0 (no mesh PNG:
    VTK crashes in a process that has loaded dolfinx, see continuum/report/surface.py)."""
    from continuum.fe import compat
    from meshes.build import build_mesh
    def build():
        res = build_mesh(scene, level=level, render=False,
                         progress=(lambda m: _say(comm, "      " + m)) if progress else None)
        return str(res.msh_path), res.summary
    path, summary = on_root(comm, build)
    mesh, _cells, facets = compat.read_msh(path, comm)
    return mesh, facets, summary


def point_record(model, state, curve, distance, target, wall, cof_field=None):
    """The per-point dict (SI) and per-bump arrays of a solved FeModel; ``cof_field`` the
    full-sliding COF of its normal state's field (beta = 0, postprocess.field_cof)."""
    sc, c = model.scene, model.cont
    f_n = state["normal_force"]
    bumps = state.get("bumps")
    x_s = model.pb.slider.x0 + float(model.pb.slider.offset.value)
    arrays = {}
    if bumps is not None:
        images = bumps["images"]
        touching = bumps["force"] > 0
        n_contacts = float(np.sum(images[touching]))
        pm = np.repeat(bumps["pmax"][touching], np.rint(images[touching]).astype(int))
        radius = float(np.max(np.hypot(bumps["x"][touching] - x_s, bumps["y"][touching]))) if touching.any() else 0.0
        arrays = {k: np.asarray(v) for k, v in bumps.items()}
        any_switched = bool(np.any(switched(bumps["pmax"][touching], sc.coating.p_crit)))
    else:
        n_contacts = 1.0 if f_n > 0 else 0.0
        pm = np.array([state["pmax_max"]])
        radius = state["contact_radius_area"]
        any_switched = bool(switched(state["pmax_max"], sc.coating.p_crit))
    st = model.steppers
    rec = dict(
        normal_load=f_n, n_contacts=n_contacts, contact_radius=radius,
        pmax_mean=float(pm.mean()) if len(pm) else 0.0, pmax_std=float(pm.std()) if len(pm) else 0.0,
        pmax_max=state["pmax_max"], pmax_nodal=state["pmax_nodal"],
        pmax_moment_max=state.get("pmax_moment_max"), pmax_shape_ratio=state.get("pmax_shape_ratio"),
        **_friction(state, f_n, bool(curve), cof_field, sc), approach=float(model.pb.slider.approach.value),
        switched=any_switched, wall_time=wall, iterations=model.counters["newton"],
        target_load=target, modulus=model.modulus, substrate_modulus=model.e_sub,
        element_order=c.element_order, dofs=model.dofs(), cells=model.summary.get("cells"),
        mesh_size_min=model.summary.get("size_min"), level=model.summary.get("level"),
        symmetry=model.summary["symmetry"], newton_iterations=model.counters["newton"],
        linear_iterations=model.counters["linear"], pc_rebuilds=model.pc_rebuilds, solves=model.counters["solves"],
        failed_solves=model.counters["failed_solves"],
        mu_iterations=model.counters.get("mu_iterations", 0),
        mu_change=model.counters.get("mu_change"),
        load_steps={k: len(s.steps) for k, s in st.items()},
        step_cuts={k: s.total_cuts for k, s in st.items()},
        load_iterations=model.load_iterations, slide_distance=distance,
        slip_fraction=state["slip_fraction"], contact_area=state["contact_area"],
        hertz_reference=hertz.reference(f_n, model.e_star, sc.slider.radius), slide_curve=curve)
    return rec, arrays


def solve_point(scene, mesh, facets, summary, f_n, progress=None, fields_dir=None):
    """One load point on a mesh; returns (FeModel, record, arrays, final state).

    ``progress``: a continuum.fe.progress.Progress (or None: silent); ``fields_dir``: write
    the field series (and the PNG) there, the record's ``fields`` naming the files."""
    from continuum.fe.model import FeModel
    t0 = time.perf_counter()
    model = FeModel(scene, mesh, facets, summary, progress=progress)
    series = None
    try:
        if fields_dir is not None:
            from continuum.fe.output import open_series
            series = open_series(model, fields_dir)
        model.progress.say(f"model: {model.dofs()} DOFs, P{scene.continuum.element_order}, "
                           f"F_N = {f_n:g} N" + (", then sliding" if scene.continuum.sliding == "yes" else ""))
        # normal loading to f_n [N], then sliding if the scene asks
        state = model.normal_state = model.normal(f_n)
        cof_field = model.post.field_cof(state)
        state, curve, distance = model.slide(f_n, state) if scene.continuum.sliding == "yes" else (state, [], 0.0)
    except BaseException:
        if series is not None:
            series.close()
        model.destroy()
        raise
    rec, arrays = point_record(model, state, curve, distance, f_n, time.perf_counter() - t0, cof_field)
    if series is not None:
        from continuum.fe.output import write_png
        rec["fields"] = series.close() + write_png(model, fields_dir)
    rec["normal_phase"] = {k: model.normal_state.get(k) for k in (
        "normal_force", "pmax_max", "pmax_nodal", "pmax_moment_max", "pmax_shape_ratio",
        "contact_radius_area", "contact_area")}
    return model, rec, arrays, state


def solve_guarded(scene, level, comm, progress, f_n, mesh=None, fields_dir=None):
    """solve_point under the contact-zone guard (continuum.studies.zone_guard): while the contact of
    the normal or the final state reaches the meshed zone's edge, re-plan the zone with a
    larger [mesh] safety_factor, re-mesh and solve again. Returns (model, record, arrays,
    mesh, scene): the mesh and scene finally used, for the variant's next loads."""
    from continuum.fe.newton import ConvergenceError

    from . import zone_guard
    t0, history = time.perf_counter(), []
    while True:
        mesh = mesh or mesh_for(scene, level, comm, progress)
        point_progress = Progress(rank=comm.rank) if progress else None     # rank 0 prints
        model, rec, arrays, state = solve_point(scene, *mesh, f_n, point_progress, fields_dir)
        summary = mesh[2]
        if not summary.get("bumps"):
            return model, rec, arrays, mesh, scene
        checks = [zone_guard.check(summary, s, scene.pattern) for s in (model.normal_state, state)]
        history.append(checks[-1] if checks[0]["ok"] else checks[0])
        if all(c["ok"] for c in checks):
            break
        bad = history[-1]
        if len(history) > zone_guard.MAX_REPLANS:
            raise ConvergenceError(
                f"the contact at F_N = {f_n:g} N still reaches the meshed zone's edge after "
                f"{zone_guard.MAX_REPLANS} re-plans (reach {bad['contact_reach']:.3g} m, zone "
                f"{bad['zone_radius']:.3g} m); raise [mesh] safety_factor")
        safety = zone_guard.replanned_safety(summary, bad, scene.pattern)
        _say(comm, f"      zone guard: contact reaches the zone's edge (edge bumps touching "
                   f"{bad['edge_touching']}, flat {bad['flat_force']:.3g} N at "
                   f"{bad['contact_reach'] * 1e6:.2f} um; zone {bad['zone_radius'] * 1e6:.2f} um): "
                   f"re-planning with safety_factor {safety:.3g}")
        model.destroy()
        scene, mesh = scene.replace({"mesh.safety_factor": safety}), None
    rec.update(zone_replans=len(history) - 1, zone_guard=history,
               wall_time=time.perf_counter() - t0)
    return model, rec, arrays, mesh, scene


class PointRunner:
    """Cached, guarded load points of one scene variant in ``out_dir`` (points/<key>): the
    variant's mesh and its zone-guard re-plan are kept between its loads."""

    def __init__(self, variant, out_dir, level, comm, progress=True, fields=True, params=None):
        self.variant, self.mesh = variant, None
        self.out_dir, self.level, self.comm = Path(out_dir), level, comm
        self.progress, self.fields, self.params = progress, fields, dict(params or {})
        self.cache, self.version = PointCache(self.out_dir), code_version(FE_SOURCES)
        self._vdict = variant.to_dict()
        # [continuum] method per load; under 'auto' the FE mesh is planned for the FE's loads
        self.methods, self.solved = split(variant, level)

    def point(self, f_n):
        """(record, reused) of the load point f_n [N]: from the cache, or solved and cached."""
        comm = self.comm
        key = key_of("fe-point", self._vdict, f_n, self.level, self.version)
        rec = comm.bcast(self.cache.get(key) if comm.rank == 0 else None, root=0)
        if rec is not None:
            return rec, True
        if self.methods.get(f_n) == "bem":      # the boundary elements (continuum/bem), on rank 0
            def bem():
                from continuum.bem.point import solve_point as bem_solve
                level = self.variant.mesh.refinement if self.level is None else self.level
                rec, arrays = bem_solve(self.variant, f_n, level, self.progress)
                return self.cache.put(key, dict(params=self.params, **rec), arrays or None)
            return on_root(comm, bem), False
        name = None
        if self.fields:
            from continuum.fe.output import point_dir_name
            name = point_dir_name(f_n, self.params)
        model, rec, arrays, self.mesh, self.solved = solve_guarded(
            self.solved, self.level, comm, self.progress, f_n, self.mesh,
            fields_dir=self.out_dir / "fields" / name if name else None)
        rec = dict(params=self.params, method="fe", **rec)
        if name:
            rec["fields"] = [f"fields/{name}/{f}" for f in rec.get("fields", [])]
        model.destroy()
        if comm.rank == 0:
            rec = self.cache.put(key, rec, arrays or None)
        return rec, False


def run_fe(scene: Scene, out_dir: str | Path, level: int | None = None, progress: bool = True,
           fields: bool = True, engine: Engine | None = None) -> dict:
    """Run ``scene`` through the continuum model; writes out_dir/results.json (rank 0).
    ``engine`` (continuum.studies.distributed.Engine) runs the variants, serially by default."""
    from mpi4py import MPI

    from .distributed import Engine
    comm = MPI.COMM_WORLD
    out_dir = Path(out_dir)
    engine = engine or Engine()
    results = {"kind": "fe", "scene": scene.to_dict(), "points": [], "versions": versions(),
               "machine": machine(), "ranks": comm.size, "level": level, "engine": engine.describe(),
               "command": f"superlub fe {scene.source or scene.name}"
                          + (f" --level {level}" if level is not None else "")}
    variants = scene.variants()
    on_root(comm, lambda: check_fe_study(variants, level))
    loads = scene.load.normal_load
    t_start = time.perf_counter()
    slots: list[list[dict]] = [[] for _ in variants]

    def write(i, recs):
        slots[i] = recs
        results["points"] = [r for s in slots for r in s]
        if comm.rank == 0:
            write_json(out_dir / "results.json", results)

    tasks = [(params, variant, str(out_dir), level, progress and engine.task_lines, fields,
              (i * len(loads), len(variants) * len(loads)))
             for i, (params, variant) in enumerate(variants)]
    def save():
        if comm.rank == 0:
            write_json(out_dir / "results.json", results)
    with keep_finished(results, out_dir / "results.json", save):
        if engine.distributed:
            engine.map(fe_variant, tasks, on_result=write, label="fe", points=[len(loads)] * len(tasks))
        else:
            clock = StudyClock(len(variants) * len(loads))
            for i, task in enumerate(tasks):
                fe_variant(*task, on_record=lambda recs, i=i: write(i, recs), clock=clock)
    results["failed"] = sum("error" in r for r in results["points"])
    results["wall_time"] = time.perf_counter() - t_start
    if comm.rank == 0:
        write_json(out_dir / "results.json", results)
    return results


def check_fe_study(variants, level):
    """Every variant's loads against the continuum's range and budgets before any solve: the
    slider buried (dem_ref.sizing.check_continuum), the FE mesh of the variant's FE loads
    ([mesh] max_nodes, meshes.plan) and each boundary-element grid ([bem] max_cells,
    continuum.bem.grid.plan_grid). Raises the first refusal (an InputError), prefixed with
    the variant."""
    from continuum.bem.grid import plan_grid
    from meshes.plan import plan
    for params, variant in variants:
        try:
            for f_n in variant.load.normal_load:
                check_continuum(variant, f_n)
            methods, solved = split(resolve_slide(variant), level)      # as PointRunner plans them
            for f_n, method in methods.items():
                if method == "bem":
                    plan_grid(variant, f_n, variant.mesh.refinement if level is None else level)
            if "fe" in methods.values():
                plan(solved, level)
        except InputError as exc:
            raise type(exc)(f"{format_params(params) + ': ' if params else ''}{exc}") from None


def fe_variant(params: dict[str, Any], variant: Scene, out_dir: str | Path, level: int | None, progress: bool,
               fields: bool, counter: tuple[int, int] = (0, 0), on_record: Callable[..., object] | None = None,
               clock: StudyClock | None = None) -> list[dict]:
    """The load points of one variant, in order, on MPI.COMM_WORLD (cached in out_dir);
    returns their records. ``on_record(records)`` after each (the serial study's write).
    A point whose solve fails (ConvergenceError, a PETSc error) is recorded with ``error``
    (continuum.studies.dem's pattern, never cached) and the next load still runs.
    ``clock``: the study's StudyClock for the progress lines' estimate (default: this
    variant's own)."""
    from mpi4py import MPI

    from continuum.fe.newton import ConvergenceError
    comm = MPI.COMM_WORLD
    runner = PointRunner(resolve_slide(variant), out_dir, level, comm, progress, fields, params)
    clock = clock or StudyClock(counter[1] or len(variant.load.normal_load))
    recs = []
    for n, f_n in enumerate(variant.load.normal_load):
        head = f"[{counter[0] + n + 1}/{counter[1]}] {format_params(params)} F_N={f_n:g} N"
        if progress:
            _say(comm, f"{head}: solving; {clock.line()}")
        t0 = time.perf_counter()
        try:
            rec, reused = runner.point(f_n)
        except (ConvergenceError, RuntimeError) as exc:
            rec, reused = failure(params, f"F_N = {f_n:g} N", exc, normal_load=f_n, target_load=f_n), False
        clock.done(None if reused else time.perf_counter() - t0)
        recs.append(rec)
        if on_record is not None:
            on_record(recs)
        if progress:
            _say(comm, f"{head}: " + (f"FAILED {rec['error']}" if "error" in rec else point_line(rec, reused)))
    return recs


def _friction(state, f_n, slid, cof_field, scene):
    """friction_force [N] (less the normal load's share), cof and friction_force_x [N], and
    which coupling they are (moduli.fe_coupling): of the slide for a point that slid; of the
    normal field (cof_field) for a normal point of a scene with beta = 0; None (absent, not
    0) otherwise. ``cof_field`` is kept either way."""
    beta, coupling, scene_coupling = fe_coupling(scene, slid)
    out = dict(cof_field=cof_field, friction_rule=scene.coating.friction_rule, beta_scene=scene_beta(scene),
               beta_solved=beta, coupling=coupling, coupling_is_scene=scene_coupling)
    if slid:
        ft = state["friction_force"] - state["friction_force_normal_part"]
        return dict(out, friction_force=ft, cof=ft / f_n if f_n > 0 else math.nan,
                    friction_force_x=state["friction_force"])
    if scene_coupling and cof_field is not None:
        return dict(out, friction_force=cof_field * f_n, cof=cof_field, friction_force_x=None)
    return dict(out, friction_force=None, cof=None, friction_force_x=None)


def point_line(rec, reused):
    """One progress line's summary of a point record."""
    cost = "cached" if reused else f"{rec['wall_time']:.1f} s"
    return (f"N={rec['n_contacts']:.0f} Pmax={rec['pmax_max'] / 1e9:.3f} GPa "
            f"a={rec['contact_radius'] * 1e6:.2f} um "
            + (f"COF={rec['cof']:.4f} " if rec.get("cof") is not None and rec["cof"] == rec["cof"] else "")
            + f"dofs={rec['dofs']} "
            + (f"cg={rec['iterations']}" if rec.get("method") == "bem" else f"newton={rec['newton_iterations']}")
            + f" ({cost})")

