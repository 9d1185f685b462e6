"""The scene schema: its sections (dataclasses whose fields carry their SI unit and allowed
range, from dem_ref.params, meshes.params, continuum.fe.params and continuum.bem.params),
the resolved Scene, and the one-line check of a value against a field's metadata."""
from __future__ import annotations

import dataclasses
import itertools
import math
from pathlib import Path
from typing import Any

from continuum.bem.params import Bem
from continuum.fe.params import Continuum
from dem_ref.errors import InputError
from dem_ref.grading import Grading
from dem_ref.lattice import pitch_at_density
from dem_ref.params import DEM_SECTIONS, Coating, Dem, Load, Material, Pattern, Slider, Tethers
from dem_ref.sites import SiteTable
from meshes.params import Mesh

from .sites import read_sites
from .units import describe, to_si

SECTIONS = dict(DEM_SECTIONS, mesh=Mesh, continuum=Continuum, bem=Bem)
# keys that moved to another section: their old place -> the new one
MOVED = {"continuum.friction_rule": "coating.friction_rule"}


class SceneError(InputError):
    """A scene file that does not validate."""


class Scene:
    """A validated scene: one dataclass instance per section, values in SI."""

    # the sections, read through __getattr__ (declared here for the type checker)
    pattern: Pattern
    material: Material
    tethers: Tethers
    slider: Slider
    coating: Coating
    load: Load
    dem: Dem
    mesh: Mesh
    continuum: Continuum
    bem: Bem

    def __init__(self, name: str, sections: dict[str, Any], sweep: dict[str, tuple],
                 source: str | None = None, design: dict[str, Any] | None = None) -> None:
        self.name = name
        self.sections = sections
        self.sweep = sweep          # {dotted key: tuple of SI values}
        self.source = source
        self.design = design or {}  # the [design] section (design_section), SI

    def __getattr__(self, item: str) -> Any:
        try:
            return self.__dict__["sections"][item]
        except KeyError:
            raise AttributeError(item) from None

    def to_dict(self) -> dict[str, Any]:
        """The resolved scene (SI), as written into results.json; a key without a value (None:
        [pattern] sites unset) is left out, as a scene file leaves it out."""
        d: dict[str, Any] = {k: {f: x for f, x in _plain(dataclasses.asdict(v)).items() if x is not None}
                             for k, v in self.sections.items()}
        d["sweep"] = {k: list(v) for k, v in self.sweep.items()}
        if self.design:
            d["design"] = {k: ({f: list(b) for f, b in v.items()} if k == "free" else v)
                           for k, v in self.design.items()}
        d["name"] = self.name
        return d

    def replace(self, params: dict[str, Any]) -> Scene:
        """A copy with dotted keys set to SI values, e.g. {"coating.p_crit": 2e9} or a table's
        key {"pattern.radius_grading.to": 8e-6} (the table set): one point of the scene, so
        without its [sweep] (variants() builds every point this way)."""
        sections = dict(self.sections)
        for key, value in params.items():
            sec, name, *part = key.split(".")          # part: a table's key ("pattern.radius_grading.to")
            if part:
                value = dataclasses.replace(getattr(sections[sec], name), **{part[0]: value})
            sections[sec] = dataclasses.replace(sections[sec], **{name: value})
        if sections["pattern"].areal_density is not None and "pattern.pitch" in params:
            raise SceneError("[sweep] pattern.pitch: the scene sets [pattern] areal_density, which fixes the "
                             "pitch; allowed: vary pattern.areal_density, or set pitch instead of it")
        sections["pattern"] = density_pitch(sections["pattern"])
        return Scene(self.name, sections, {}, self.source, self.design)

    def variants(self) -> list[tuple[dict[str, Any], Scene]]:
        """[(params, scene)] for every combination of the sweep (one, unswept, without);
        a variant carries no [design] section (its points do not depend on it)."""
        keys = list(self.sweep)
        combos = itertools.product(*(self.sweep[k] for k in keys)) if keys else [()]
        out = [(dict(zip(keys, c)), self.replace(dict(zip(keys, c)))) for c in combos]
        for _params, variant in out:
            variant.design = {}
        return out


def _plain(d):
    """A section's asdict with its tuples as lists (a site table's columns too: results.json)."""
    return {k: (list(v) if isinstance(v, tuple) else _plain(v) if isinstance(v, dict) else v) for k, v in d.items()}


def bounds(meta):
    """The field's range as text, e.g. ["> 0", "< 0.5"] (SI values; [] when unbounded)."""
    parts = []
    if meta["lo"] is not None:
        parts.append(("> " if meta["lo_open"] else ">= ") + f"{meta['lo']:g}")
    if meta["hi"] is not None:
        parts.append(("< " if meta["hi_open"] else "<= ") + f"{meta['hi']:g}")
    return parts


def allowed(meta):
    """What a field takes, for a one-line error: 'a quantity in m (like "5 um") > 0'."""
    if meta["choices"]:
        old = "".join(f" ({a!r}: the old name of {c!r})" for a, c in meta.get("aliases", {}).items())
        return "one of " + ", ".join(repr(c) for c in meta["choices"]) + old
    parts = bounds(meta)
    what = "an integer" if meta["kind"] is int else describe(meta["unit"])
    return what + (" " + " and ".join(parts) if parts else "") + (' or "auto"' if meta.get("auto") else "")


def check_value(where, raw, meta):
    """Convert and check one scalar against the field's metadata."""
    def fail(reason):
        raise SceneError(f"{where} = {raw!r}: {reason}; allowed: {allowed(meta)}")
    if meta.get("auto") and raw == "auto":
        return raw
    if meta["kind"] is str:
        raw = meta.get("aliases", {}).get(raw, raw) if isinstance(raw, str) else raw
        if not isinstance(raw, str) or raw not in meta["choices"]:
            fail("not an allowed choice")
        return raw
    if meta["kind"] is int:
        if isinstance(raw, bool) or not isinstance(raw, int):
            fail("expected an integer")
        v = raw
    else:
        try:
            v = to_si(raw, meta["unit"])
        except ValueError as exc:
            fail(str(exc))
        if not math.isfinite(v):
            fail("not a finite number")
    lo, hi = meta["lo"], meta["hi"]
    if lo is not None and (v <= lo if meta["lo_open"] else v < lo):
        fail("out of range")
    if hi is not None and (v >= hi if meta["hi_open"] else v > hi):
        fail("out of range")
    return v


def field_value(sec, name, raw, meta, base=None):
    """The SI value of key ``name`` of section ``sec`` from its TOML value ``raw``; ``base`` the
    scene file's folder (a file a key names is relative to it; default the working folder)."""
    where = f"[{sec}] {name}"
    if meta["kind"] is SiteTable:          # None: no sites (as Scene.to_dict writes the default)
        return raw if raw is None or isinstance(raw, SiteTable) else read_sites(raw, Path(base or "."))
    if meta["kind"] is Grading:
        return grading_value(where, raw, meta)
    if isinstance(meta.get("_default"), tuple):
        if not isinstance(raw, list):
            raw = [raw]
        if not raw:
            raise SceneError(f"{where} = []: empty list; allowed: a non-empty list of {allowed(meta)}")
        return tuple(check_value(f"{where}[{i}]", r, meta) for i, r in enumerate(raw))
    if isinstance(raw, list):
        raise SceneError(f"{where} = {raw!r}: a list here; allowed: one value "
                         f"(sweep it in [sweep] \"{sec}.{name}\" = [...])")
    return check_value(where, raw, meta)


def grading_value(where: str, raw: Any, meta: dict[str, Any]) -> Grading | None:
    """The Grading of a table {to = ..., over = ...} (quantities; SI numbers as results.json
    writes it back), each key checked against its unit and range (meta["parts"]); None stays
    None (no grading)."""
    if raw is None or isinstance(raw, Grading):
        return raw
    keys = meta["parts"]
    example = ", ".join(f'{k} = "..."' for k in keys)
    if not isinstance(raw, dict) or set(raw) != set(keys):
        got = f"keys {', '.join(sorted(raw))}" if isinstance(raw, dict) else repr(raw)
        raise SceneError(f"{where} = {got}: expected a table of {', '.join(keys)}; allowed: {where.split()[-1]} = "
                         f"{{{example}}} ({'; '.join(f'{k} {allowed(m)}' for k, m in keys.items())})")
    return Grading(**{k: check_value(f"{where}.{k}", raw[k], m) for k, m in keys.items()})


def fields_of(cls):
    return {f.name: dict(f.metadata, _default=f.default) for f in dataclasses.fields(cls)}


def moved_from(key, where=None):
    """A one-line SceneError when the dotted ``key`` is one that moved (MOVED): named as a
    section's key, or as the dotted key of ``where`` (e.g. "[sweep]")."""
    if key in MOVED:
        new = MOVED[key]
        (old_sec, old_name), (sec, name) = key.split("."), new.split(".")
        said = f"{where} {key}: moved to {new}" if where else f"[{old_sec}] {old_name}: moved to [{sec}] {name}"
        raise SceneError(f"{said} (it applies to every model); allowed: {name} in [{sec}]")


def key_meta(key, where, real=True, example="pattern.pitch", tables=False):
    """The field metadata of a dotted scene key (``real``: a real-valued scalar one; ``tables``:
    also a key of a table-valued field, "pattern.radius_grading.to"), or a one-line SceneError
    naming ``where`` and an ``example`` key."""
    moved_from(key, where)
    parts = key.split(".")
    if tables and len(parts) == 3 and parts[0] in SECTIONS and parts[1] in fields_of(SECTIONS[parts[0]]):
        table = fields_of(SECTIONS[parts[0]])[parts[1]]["parts"]
        if parts[2] in table:
            return dict(table[parts[2]], _default=None)
    if len(parts) != 2 or parts[0] not in SECTIONS or parts[1] not in fields_of(SECTIONS[parts[0]]):
        raise SceneError(f"{where} {key}: not a scene key; allowed: section.key, e.g. \"{example}\"")
    meta = fields_of(SECTIONS[parts[0]])[parts[1]]
    if real and (meta["kind"] is not float or isinstance(meta["_default"], (tuple, str))):
        raise SceneError(f"{where} {key}: not a real-valued scalar key")
    return meta


def density_pitch(pattern: Pattern, given_pitch: float | None = None) -> Pattern:
    """The pattern with the pitch of its [pattern] areal_density (lattice.pitch_at_density)
    when it sets one; ``given_pitch``: a pitch the scene file also gives (refused unless it is
    that pitch, as results.json writes both back)."""
    n = pattern.areal_density
    if n is None:
        return pattern
    if pattern.lattice not in ("hex", "square"):
        raise SceneError(f"[pattern] areal_density with lattice = {pattern.lattice!r}: a density sets the "
                         "pitch of a hex or square lattice; allowed: lattice = \"hex\" or \"square\"")
    pitch = pitch_at_density(n, pattern.lattice)
    if given_pitch is not None and abs(given_pitch / pitch - 1.0) > 1e-12:
        raise SceneError("[pattern] pitch and areal_density: give one (the density sets the pitch, "
                         f"{pitch:.6g} m here)")
    return dataclasses.replace(pattern, pitch=pitch)


def key_value(sections: dict[str, Any], key: str, where: str) -> Any:
    """The SI value of a dotted scene key in ``sections`` (a table's key too,
    "pattern.radius_grading.to"), or a one-line SceneError naming ``where`` when the key's
    table is not set (nothing to vary)."""
    sec, name, *part = key.split(".")
    value = getattr(sections[sec], name)
    if not part:
        return value
    if value is None:
        raise SceneError(f"{where} {key}: [{sec}] has no {name} to vary; allowed: set [{sec}] {name} = "
                         f"{{{', '.join(f'{k} = ...' for k in fields_of(SECTIONS[sec])[name]['parts'])}}} "
                         f"and vary one of its keys")
    return getattr(value, part[0])
