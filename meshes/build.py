"""build_mesh: a scene's patterned block as .msh, XDMF, a JSON summary and a PNG, cached.

The mesh is stored under a key hashing everything that determines it (the scene's
sections that the zone prediction and the geometry read, the level, the sources of
dem_ref and meshes); the same scene gives the identical mesh, read back from disk.
Gmsh runs single-threaded with a fixed algorithm, so the result is deterministic; its
content hash (nodes, cells, tags) is in the summary.
"""
from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import sys
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from dem_ref.store import code_version, key_of, write_json

from . import tags
from .plan import MeshError
from .plan import plan as make_plan
from .quality import edge_lengths, mean_ratio, signed_volumes

if TYPE_CHECKING:
    from .params import MeshScene

SCENE_KEYS = ("pattern", "material", "tethers", "slider", "coating", "load", "dem", "mesh")
DEFAULT_ROOT = Path("out") / "meshes"
QUALITY_FLOOR = 0.1   # worst mean ratio (quality.py) below which the mesh is optimised again
# the pass below the floor: Gmsh's own optimiser on every tetrahedron of Gmsh quality < 0.5,
# 10 sweeps (the height-scatter scene's sliver, 0.028: 0.176 in 5 s; 5 sweeps at Gmsh's
# default threshold 0.3, or Relocate3D, left it at 0.028; Netgen is not in Debian's Gmsh)
OPTIMIZE_THRESHOLD, OPTIMIZE_SWEEPS = 0.5, 10


@dataclass
class MeshResult:
    directory: Path
    summary: dict[str, Any]

    @property
    def msh_path(self) -> Path:
        return self.directory / "mesh.msh"


def mesh_key(scene: MeshScene, level: int) -> str:
    """The cache key of the mesh of ``scene`` at ``level``."""
    d = scene.to_dict()
    parts = {k: d[k] for k in SCENE_KEYS if k in d}
    parts["load"] = max(scene.load.normal_load)
    parts["slide"] = getattr(getattr(scene, "continuum", None), "slide_distance", 0.0)
    parts["slider_x"] = getattr(getattr(scene, "continuum", None), "slider_x", 0.0)
    return key_of("mesh", parts, int(level), code_version(("dem_ref", "meshes")))


def build_mesh(scene: MeshScene, level: int | None = None, out_dir: str | Path | None = None,
               progress: Callable[[str], object] | None = None, render: bool = True) -> MeshResult:
    """The mesh of ``scene`` at ``level`` in ``out_dir`` (default out/meshes/<key>); cached."""
    level = scene.mesh.refinement if level is None else int(level)
    key = mesh_key(scene, level)
    out = Path(out_dir) if out_dir is not None else DEFAULT_ROOT / key
    with _building(out):
        cached = _cached(out, key)
        if cached is not None:
            return MeshResult(out, cached)
        return _build(scene, level, key, out, progress, render)


@contextlib.contextmanager
def _building(out):
    """Hold out/.lock (an advisory file lock) while the mesh in ``out`` is looked up and
    built: two processes asking for the same mesh (two Dask workers, two test workers) build
    it once, the second reading the first's files when they are whole."""
    import fcntl
    out.mkdir(parents=True, exist_ok=True)
    with open(out / ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def _build(scene, level, key, out, progress, render):
    """Plan, mesh with Gmsh, write and render the mesh of ``scene`` at ``level`` in ``out``."""
    say = progress or (lambda msg: None)
    t0 = time.perf_counter()
    pl = make_plan(scene, level)
    say(f"plan: {pl.symmetry} model, {len(pl.caps) if pl.caps is not None else 0} caps, "
        f"~{pl.estimated_nodes:.3g} nodes estimated")
    arrays, timing = _run_gmsh(pl, out, say)
    summary = _summary(scene, pl, arrays, key, timing, time.perf_counter() - t0)
    _write_xdmf(out, arrays)
    write_json(out / "summary.json", summary)
    if render:
        from .render import render_isolated
        render_isolated(out)
        summary["files"].append("mesh.png")
        write_json(out / "summary.json", summary)
    say(f"mesh: {summary['nodes']} nodes, {summary['cells']} cells in {summary['time']:.1f} s")
    return MeshResult(out, summary)


def _cached(out, key):
    f = out / "summary.json"
    if not (f.exists() and (out / "mesh.msh").exists()):
        return None
    try:
        s = json.loads(f.read_text())
    except (OSError, json.JSONDecodeError):
        return None
    return s if s.get("key") == key else None


def _run_gmsh(pl, out, say):
    """Geometry, size field, 3D mesh; returns the mesh arrays and stage timings."""
    import gmsh

    from . import geometry
    from .geometry import UNIT, build
    out.mkdir(parents=True, exist_ok=True)
    timing = {}
    gmsh.initialize(["gmsh", "-nopopup"], False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("General.NumThreads", 1)
        gmsh.model.add("superlub")
        t = time.perf_counter()
        build(pl)
        timing["geometry"] = time.perf_counter() - t
        say(f"geometry: {timing['geometry']:.1f} s; meshing")
        for name, value in (("Mesh.MeshSizeFromPoints", 0), ("Mesh.MeshSizeFromCurvature", 0),
                            ("Mesh.MeshSizeExtendFromBoundary", 0), ("Mesh.Algorithm", 6),
                            ("Mesh.Algorithm3D", 1), ("Mesh.Optimize", 1),
                            ("Mesh.MeshSizeMin", 0.5 * pl.sizes.finest / UNIT),
                            ("Mesh.MeshSizeMax", pl.sizes.scale * pl.sizes.h_far / UNIT),
                            ("Mesh.Binary", 1)):
            gmsh.option.setNumber(name, value)
        gmsh.model.mesh.setSizeCallback(geometry.size_callback(pl.sizes))
        t = time.perf_counter()
        with _heartbeat(say, f"meshing (~{pl.estimated_nodes:.3g} nodes expected)"):
            try:
                gmsh.model.mesh.generate(3)
            except Exception as exc:          # Gmsh raises a bare Exception with its last error
                raise MeshError(f"Gmsh failed to mesh the block ({str(exc).splitlines()[0]}); "
                                "try another [mesh] refinement, growth or cap_base_radius") from None
        timing["mesh"] = time.perf_counter() - t
        arrays = _arrays(UNIT)
        if len(arrays["tets"]) == 0:
            raise MeshError("Gmsh produced no tetrahedra; try another [mesh] growth or refinement")
        arrays = _improve(arrays, UNIT, timing, say)
        gmsh.option.setNumber("Mesh.ScalingFactor", UNIT)
        gmsh.write(str(out / "mesh.msh"))
    finally:
        gmsh.finalize()
    return arrays, timing


def _improve(arrays, unit, timing, say):
    """Gmsh's optimiser once more (OPTIMIZE_THRESHOLD, OPTIMIZE_SWEEPS) when the worst
    tetrahedron's mean ratio is below QUALITY_FLOOR (a sliver where caps of scattered
    heights crowd); a mesh above it is returned untouched, so its hash stays. Returns the
    arrays of the mesh Gmsh then holds (and writes)."""
    import gmsh
    q_min = float(mean_ratio(arrays["x"], arrays["tets"]).min())
    if q_min >= QUALITY_FLOOR:
        return arrays
    t = time.perf_counter()
    gmsh.option.setNumber("Mesh.OptimizeThreshold", OPTIMIZE_THRESHOLD)
    gmsh.model.mesh.optimize("", niter=OPTIMIZE_SWEEPS)
    better = _arrays(unit)
    timing["optimize"] = time.perf_counter() - t
    q_new = float(mean_ratio(better["x"], better["tets"]).min())
    say(f"worst tetrahedron {q_min:.3f} < {QUALITY_FLOOR}: optimised again -> {q_new:.3f} "
        f"({timing['optimize']:.1f} s)")
    return better


@contextlib.contextmanager
def _heartbeat(say, what, every=10.0):
    """Report ``what`` and the elapsed time every ``every`` s while the block runs (Gmsh
    releases the GIL in its C++ meshing, so a thread can speak)."""
    stop = threading.Event()
    t0 = time.perf_counter()

    def beat():
        while not stop.wait(every):
            say(f"{what}: {time.perf_counter() - t0:.0f} s")
    th = threading.Thread(target=beat, daemon=True)
    th.start()
    try:
        yield
    finally:
        stop.set()
        th.join()


def _arrays(unit):
    """Nodes (m, 3) [m], tetrahedra (n, 4) and tagged triangles from the Gmsh model."""
    import gmsh
    node_tags, coords, _ = gmsh.model.mesh.getNodes()
    order = np.argsort(node_tags)
    x = coords.reshape(-1, 3)[order] * unit
    index = np.empty(int(node_tags.max()) + 1, dtype=np.int64)
    index[node_tags[order]] = np.arange(len(order))
    tets = [gmsh.model.mesh.getElements(3, ent)[2][0].reshape(-1, 4)
            for ent in gmsh.model.getEntitiesForPhysicalGroup(3, tags.VOLUME)]
    tris, tri_tags = [], []
    for dim, ptag in gmsh.model.getPhysicalGroups(2):
        for ent in gmsh.model.getEntitiesForPhysicalGroup(dim, ptag):
            _, _, conn = gmsh.model.mesh.getElements(2, ent)
            tri = conn[0].reshape(-1, 3)
            tris.append(tri)
            tri_tags.append(np.full(len(tri), ptag))
    return dict(x=x, tets=index[np.concatenate(tets)], tris=index[np.concatenate(tris)],
                tri_tags=np.concatenate(tri_tags))


def content_hash(arrays: Mapping[str, np.ndarray]) -> str:
    """sha256 of nodes, tetrahedra and tagged triangles: equal for identical meshes."""
    h = hashlib.sha256()
    for k in ("x", "tets", "tris", "tri_tags"):
        h.update(np.ascontiguousarray(arrays[k]).tobytes())
    return h.hexdigest()[:16]


def _summary(scene, pl, arrays, key, timing, wall):
    x, tets = arrays["x"], arrays["tets"]
    q = mean_ratio(x, tets)
    vol = signed_volumes(x, tets)
    edges = edge_lengths(x, tets)
    bumps = []
    if pl.caps is not None:
        c = pl.caps
        apex = np.column_stack([c.xy, c.height])
        for n, k in enumerate(c.ids):
            bumps.append(dict(id=int(k), i=int(c.ij[n, 0]), j=int(c.ij[n, 1]),
                              x=float(c.xy[n, 0]), y=float(c.xy[n, 1]), dz=float(c.dz[n]),
                              apex_z=float(c.height[n]), base_radius=float(c.base[n]),
                              apex_radius=float(c.apex_radius[n]),
                              fraction=float(c.fraction[n]), predicted_force=float(c.force[n]),
                              predicted_radius=float(c.a_micro[n]),
                              apex_size=float(pl.sizes(apex[n:n + 1])[0])))
    return dict(
        kind="mesh", key=key, mesh_hash=content_hash(arrays), level=pl.level,
        scene=scene.name, symmetry=pl.symmetry, box_lo=list(pl.box_lo), box_hi=list(pl.box_hi),
        depth=-pl.box_lo[2], half_width=pl.box_hi[0],
        cap_height=pl.caps.nominal_height if pl.caps is not None else 0.0,
        cap_base_radius=pl.caps.nominal_base if pl.caps is not None else 0.0,
        nodes=int(len(x)), cells=int(len(tets)), facets=int(len(arrays["tris"])),
        bumps_meshed=len(bumps), bumps=bumps,
        inverted=int(np.sum(vol <= 0.0)), quality_min=float(q.min()),
        quality_median=float(np.median(q)), size_min=float(edges.min()),
        size_max=float(edges.max()), estimated_nodes=float(pl.estimated_nodes),
        rules=pl.rules, tags=dict(bottom=tags.BOTTOM, symmetry_x=tags.SYM_X,
                                  symmetry_y=tags.SYM_Y, sides=tags.SIDES,
                                  top_flat=tags.TOP_FLAT, bump0=tags.BUMP0, volume=tags.VOLUME),
        time=wall, timing=timing, files=["mesh.msh", "mesh.xdmf", "facets.xdmf"],
        mesh_options=dataclasses.asdict(scene.mesh))


def _write_xdmf(out, arrays):
    """mesh.xdmf (tetrahedra, cell data 'volume') and facets.xdmf (triangles, 'facet_tags')."""
    import meshio
    meshio.write(out / "mesh.xdmf", meshio.Mesh(
        arrays["x"], [("tetra", arrays["tets"])],
        cell_data={"volume": [np.full(len(arrays["tets"]), tags.VOLUME, dtype=np.int32)]}))
    meshio.write(out / "facets.xdmf", meshio.Mesh(
        arrays["x"], [("triangle", arrays["tris"])],
        cell_data={"facet_tags": [arrays["tri_tags"].astype(np.int32)]}))


def stderr_progress(msg: str) -> None:
    print("      " + msg, file=sys.stderr, flush=True)
