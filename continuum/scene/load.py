"""Reading a scene: TOML text -> validated Scene (every section, the sweep, [design])."""
from __future__ import annotations

import sys
from pathlib import Path

from .design import design_section
from .schema import SECTIONS, Scene, SceneError, density_pitch, field_value, fields_of, key_meta, key_value, moved_from
from .sites import check_spacing
from .sweep import flatten, sweep_values

if sys.version_info >= (3, 11):
    import tomllib
else:  # Python < 3.11
    import tomli as tomllib


def from_dict(data: dict, name: str = "scene", source: str | None = None) -> Scene:
    """Validate a parsed TOML document into a Scene."""
    sections, sweep_raw = {}, data.get("sweep", {})
    for sec in data:
        if sec not in ("sweep", "design") and sec not in SECTIONS:
            raise SceneError(f"[{sec}]: unknown section; allowed: "
                             + ", ".join(f"[{s}]" for s in list(SECTIONS) + ["sweep", "design"]))
    for sec, cls in SECTIONS.items():
        given = data.get(sec, {})
        if not isinstance(given, dict):
            raise SceneError(f"{sec} = {given!r}: expected a [{sec}] table")
        fields = fields_of(cls)
        for key in given:
            moved_from(f"{sec}.{key}")
            if key not in fields:
                raise SceneError(f"[{sec}] {key}: unknown key; allowed: {', '.join(fields)}")
        base = Path(source).parent if source else None
        sections[sec] = cls(**{k: field_value(sec, k, v, fields[k], base) for k, v in given.items()})
    sections["pattern"] = density_pitch(sections["pattern"], sections["pattern"].pitch
                                        if "pitch" in data.get("pattern", {}) else None)
    sweep = {}
    if not isinstance(sweep_raw, dict):
        raise SceneError("sweep: expected a [sweep] table of dotted keys")
    for key, raw in flatten(sweep_raw):
        meta = key_meta(key, "[sweep]", real=False, example="coating.p_crit", tables=True)
        key_value(sections, key, "[sweep]")
        if isinstance(meta["_default"], tuple):
            raise SceneError(f"[sweep] {key}: a list-valued key cannot be swept; set it in [{key.split('.')[0]}]")
        sweep[key] = sweep_values(key, raw, meta)
    scene = Scene(name, sections, sweep, source, design_section(data.get("design", {}), sections))
    for _params, variant in scene.variants():
        _check_consistency(variant)
    return scene


def _check_consistency(scene):
    """Rules across fields: the cap model's geometry (docs/model.md section 4), the slider larger
    than a bump, a continuum method that can run the scene."""
    p = scene.pattern
    if (p.lattice == "sites") != (p.sites is not None):
        raise SceneError('[pattern] sites: given without lattice = "sites"; allowed: lattice = "sites" with '
                         'sites = "FILE.csv"' if p.sites is not None else
                         '[pattern] lattice = "sites": no [pattern] sites; allowed: sites = "FILE.csv" (the '
                         'bumps, one a line under a header like "x [um], y [um], radius [um], dz [nm]")')
    if p.sites is not None:
        check_spacing(p.sites, p.pitch)
    for key in ("radius_grading", "height_grading"):
        if getattr(p, key) is not None and p.lattice not in ("hex", "square"):
            raise SceneError(f"[pattern] {key} with lattice = {p.lattice!r}: a grading needs a lattice; allowed: "
                             'lattice = "hex" or "square" (listed sites give each bump its radius and dz)')
    if p.radius_grading is not None and p.radius_grading.to < 0.5 * p.pitch:
        raise SceneError(f"[pattern] radius_grading.to = {p.radius_grading.to:g} m: below half the pitch "
                         f"({0.5 * p.pitch:g} m), outside the cap model (caps of base radius p/2); allowed: to >= p/2")
    if p.lattice != "flat" and p.pitch > 2.0 * p.bump_radius:
        raise SceneError(f"[pattern] pitch = {p.pitch:g} m: more than twice bump_radius = {p.bump_radius:g} m, "
                         "outside the cap model (caps of base radius p/2 on spheres of radius R); "
                         "allowed: p <= 2 R")
    if p.height_scatter >= p.bump_radius:
        raise SceneError(f"[pattern] height_scatter = {p.height_scatter:g} m: not below "
                         f"bump_radius = {p.bump_radius:g} m; allowed: 0 <= Dz < R")
    if scene.slider.radius <= p.bump_radius:
        raise SceneError(f"[slider] radius = {scene.slider.radius:g} m: not larger than the "
                         f"bump radius {p.bump_radius:g} m; allowed: R_s > R")


def load(path: str | Path) -> Scene:
    """Read and validate a scene file; the scene's name is the file's stem."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise SceneError(f"{path}: cannot read the scene file ({exc.strerror})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{path}: not valid TOML ({exc})") from None
    try:
        return from_dict(data, name=path.stem, source=str(path))
    except SceneError as exc:
        raise SceneError(f"{path.name}: {exc}") from None


def default() -> Scene:
    """The paper's defaults (docs/model.md section 1) as a Scene."""
    return from_dict({}, name="default")
