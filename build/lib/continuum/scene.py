"""Scene files: one validated TOML description drives the DEM, the mesher and the FE solver.

    [pattern] [material] [tethers] [slider] [coating] [load] [dem] [mesh] [sweep]

Every section is a dataclass (dem_ref.params, meshes.params; later continuum) whose
fields carry their SI unit and allowed range; this module only reads TOML, converts
units and checks. Any problem raises SceneError with one line naming the key, the
value given and what is allowed. Sweeps: ``[sweep]`` maps dotted scalar keys
(``"coating.p_crit" = ["2 GPa", "4 GPa"]``) to lists or ranges
(``{from = "3 um", to = "10 um", count = 40, spacing = "log"}``); their cartesian product
is run, the load list inside each combination.
"""
from __future__ import annotations

import dataclasses
import itertools
import math
from pathlib import Path

from dem_ref.errors import InputError
from dem_ref.params import DEM_SECTIONS
from meshes.params import Mesh

from .bem.method import refusal as bem_refusal
from .bem.params import Bem
from .fe.params import Continuum
from .units import describe, to_si

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib

SECTIONS = dict(DEM_SECTIONS, mesh=Mesh)
SECTIONS["continuum"] = Continuum
SECTIONS["bem"] = Bem


class SceneError(InputError):
    """A scene file that does not validate."""


class Scene:
    """A validated scene: one dataclass instance per section, values in SI."""

    def __init__(self, name, sections, sweep, source=None, design=None):
        self.name = name
        self.sections = sections
        self.sweep = sweep          # {dotted key: tuple of SI values}
        self.source = source
        self.design = design or {}  # the [design] section (design_section), SI

    def __getattr__(self, item):
        try:
            return self.__dict__["sections"][item]
        except KeyError:
            raise AttributeError(item) from None

    def to_dict(self):
        """The resolved scene (SI), as written into results.json."""
        d = {k: _plain(dataclasses.asdict(v)) for k, v in self.sections.items()}
        d["sweep"] = {k: list(v) for k, v in self.sweep.items()}
        if self.design:
            d["design"] = {k: ({f: list(b) for f, b in v.items()} if k == "free" else v)
                           for k, v in self.design.items()}
        d["name"] = self.name
        return d

    def replace(self, params):
        """A copy with dotted keys set to SI values, e.g. {"coating.p_crit": 2e9}."""
        sections = dict(self.sections)
        for key, value in params.items():
            sec, name = key.split(".")
            sections[sec] = dataclasses.replace(sections[sec], **{name: value})
        return Scene(self.name, sections, {}, self.source, self.design)

    def variants(self):
        """[(params, scene)] for every combination of the sweep (one, unswept, without);
        a variant carries no [design] section (its points do not depend on it)."""
        keys = list(self.sweep)
        combos = itertools.product(*(self.sweep[k] for k in keys)) if keys else [()]
        out = [(dict(zip(keys, c)), self.replace(dict(zip(keys, c)))) for c in combos]
        for _params, variant in out:
            variant.design = {}
        return out


def _plain(d):
    return {k: (list(v) if isinstance(v, tuple) else v) for k, v in d.items()}


def _allowed(meta):
    if meta["choices"]:
        return "one of " + ", ".join(repr(c) for c in meta["choices"])
    parts = []
    if meta["lo"] is not None:
        parts.append(("> " if meta["lo_open"] else ">= ") + f"{meta['lo']:g}")
    if meta["hi"] is not None:
        parts.append(("< " if meta["hi_open"] else "<= ") + f"{meta['hi']:g}")
    what = "an integer" if meta["kind"] is int else describe(meta["unit"])
    return what + (" " + " and ".join(parts) if parts else "") + (' or "auto"' if meta.get("auto") else "")


def _value(where, raw, meta):
    """Convert and check one scalar against the field's metadata."""
    def fail(reason):
        raise SceneError(f"{where} = {raw!r}: {reason}; allowed: {_allowed(meta)}")
    if meta.get("auto") and raw == "auto":
        return raw
    if meta["kind"] is str:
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


def _field_value(sec, name, raw, meta):
    where = f"[{sec}] {name}"
    default = meta.get("_default")
    if isinstance(default, tuple):
        if not isinstance(raw, list):
            raw = [raw]
        if not raw:
            raise SceneError(f"{where} = []: empty list; allowed: a non-empty list of {_allowed(meta)}")
        return tuple(_value(f"{where}[{i}]", r, meta) for i, r in enumerate(raw))
    if isinstance(raw, list):
        raise SceneError(f"{where} = {raw!r}: a list here; allowed: one value "
                         f"(sweep it in [sweep] \"{sec}.{name}\" = [...])")
    return _value(where, raw, meta)


def _fields(cls):
    out = {}
    for f in dataclasses.fields(cls):
        meta = dict(f.metadata)
        meta["_default"] = f.default
        out[f.name] = meta
    return out


RANGE_KEYS = ("from", "to", "count", "spacing")
RANGE_EXAMPLE = '{from = "3 um", to = "10 um", count = 40, spacing = "log"}'


def _flatten(d, prefix=""):
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict) and not set(v) & set(RANGE_KEYS):
            yield from _flatten(v, key + ".")
        else:
            yield key, v


def sweep_values(key, raw, meta):
    """The SI values of one [sweep] key: a list, or a range table
    {from, to, count, spacing = "lin" | "log"} (count >= 2 points, both ends included;
    log: from and to > 0, geometric steps)."""
    where = f"[sweep] {key}"
    if isinstance(raw, dict):
        return _range_values(where, raw, meta)
    if not isinstance(raw, list) or not raw:
        raise SceneError(f"{where} = {raw!r}: expected a non-empty list of values or a range "
                         f"{RANGE_EXAMPLE}")
    return tuple(_value(f"{where}[{i}]", r, meta) for i, r in enumerate(raw))


def _range_values(where, raw, meta):
    import numpy as np
    bad = sorted(set(raw) - set(RANGE_KEYS))
    if bad or not {"from", "to", "count"} <= set(raw):
        raise SceneError(f"{where}: a range takes from, to, count and optionally spacing "
                         f"({'unknown: ' + ', '.join(bad) if bad else 'missing one'}); e.g. {RANGE_EXAMPLE}")
    count, spacing = raw["count"], raw.get("spacing", "lin")
    if isinstance(count, bool) or not isinstance(count, int) or count < 2:
        raise SceneError(f"{where}.count = {count!r}: expected an integer >= 2")
    if spacing not in ("lin", "log"):
        raise SceneError(f"{where}.spacing = {spacing!r}: allowed: 'lin' or 'log'")
    if meta["kind"] is not float:
        raise SceneError(f"{where}: a range needs a real-valued key; give a list of values")
    lo, hi = _value(f"{where}.from", raw["from"], meta), _value(f"{where}.to", raw["to"], meta)
    if lo == hi:
        raise SceneError(f"{where}: from = to = {lo:g}; allowed: two different ends")
    if spacing == "log" and (lo <= 0 or hi <= 0):
        raise SceneError(f"{where}: spacing = 'log' needs from and to > 0 (got {lo:g}, {hi:g})")
    vals = np.geomspace(lo, hi, count) if spacing == "log" else np.linspace(lo, hi, count)
    vals[0], vals[-1] = lo, hi
    return tuple(_value(f"{where}[{i}]", float(v), meta) for i, v in enumerate(vals))


def from_dict(data, name="scene", source=None):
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
        fields = _fields(cls)
        for key in given:
            if key not in fields:
                raise SceneError(f"[{sec}] {key}: unknown key; allowed: {', '.join(fields)}")
        values = {k: _field_value(sec, k, v, fields[k]) for k, v in given.items()}
        sections[sec] = cls(**values)
    sweep = {}
    if not isinstance(sweep_raw, dict):
        raise SceneError("sweep: expected a [sweep] table of dotted keys")
    for key, raw in _flatten(sweep_raw):
        parts = key.split(".")
        if len(parts) != 2 or parts[0] not in SECTIONS or parts[1] not in _fields(SECTIONS[parts[0]]):
            raise SceneError(f"[sweep] {key}: not a scene key; allowed: section.key, "
                             "e.g. \"coating.p_crit\"")
        meta = _fields(SECTIONS[parts[0]])[parts[1]]
        if isinstance(meta["_default"], tuple):
            raise SceneError(f"[sweep] {key}: a list-valued key cannot be swept; set it in [{parts[0]}]")
        sweep[key] = sweep_values(key, raw, meta)
    scene = Scene(name, sections, sweep, source, design_section(data.get("design", {}), sections))
    for _params, variant in scene.variants():
        _check_consistency(variant)
    return scene


DESIGN_KEYS = ("f_trans_min", "free", "grid", "check_load", "validated")


def design_section(raw, sections):
    """The [design] section (inverse design, docs/design.md), SI:

        f_trans_min = "1 N"                  the target: F_trans >= this
        grid = 9                             coarse grid points per free key (feasible designs)
        check_load = "1 N"                   largest load of the continuum check (BEM)
        validated = "file.toml"              the validated-region file (default: the shipped one)
        [design.free]
        "pattern.bump_radius" = ["3 um", "10 um"]    free keys with their bounds (> 0)

    The reference design is the scene's own value of each free key."""
    if not isinstance(raw, dict):
        raise SceneError("design: expected a [design] table")
    bad = sorted(set(raw) - set(DESIGN_KEYS))
    if bad:
        raise SceneError(f"[design] {bad[0]}: unknown key; allowed: {', '.join(DESIGN_KEYS)}")
    out = {}
    if "f_trans_min" in raw:
        out["f_trans_min"] = _value("[design] f_trans_min", raw["f_trans_min"],
                                    dict(_fields(SECTIONS["load"])["normal_load"]))
    if "check_load" in raw:
        out["check_load"] = _value("[design] check_load", raw["check_load"],
                                   dict(_fields(SECTIONS["load"])["normal_load"]))
    if "grid" in raw:
        g = raw["grid"]
        if isinstance(g, bool) or not isinstance(g, int) or g < 2:
            raise SceneError(f"[design] grid = {g!r}: expected an integer >= 2 (points per free key)")
        out["grid"] = g
    if "validated" in raw:
        if not isinstance(raw["validated"], str):
            raise SceneError(f"[design] validated = {raw['validated']!r}: expected a file path")
        out["validated"] = raw["validated"]
    free = raw.get("free", {})
    if not isinstance(free, dict):
        raise SceneError("[design] free: expected a [design.free] table of \"section.key\" = [lo, hi]")
    out["free"] = {}
    for key, bounds in _flatten(free):
        meta = _sweep_meta(key, "[design.free]")
        if not isinstance(bounds, list) or len(bounds) != 2:
            raise SceneError(f"[design.free] {key} = {bounds!r}: expected [lower, upper], "
                             'e.g. ["3 um", "10 um"]')
        lo, hi = (_value(f"[design.free] {key}[{i}]", b, meta) for i, b in enumerate(bounds))
        if not 0 < lo < hi:
            raise SceneError(f"[design.free] {key} = {bounds!r}: expected 0 < lower < upper "
                             "(the design distance is measured in ln of each key)")
        ref = getattr(sections[key.split(".")[0]], key.split(".")[1])
        if not lo <= ref <= hi:
            raise SceneError(f"[design.free] {key}: the reference design's value {ref:g} lies "
                             f"outside [{lo:g}, {hi:g}]; set it in [{key.split('.')[0]}] or widen the bounds")
        out["free"][key] = (lo, hi)
    if out["free"] and "f_trans_min" not in out:
        raise SceneError("[design] f_trans_min: missing; the inverse design needs a target, "
                         'e.g. f_trans_min = "1 N"')
    return out if (out["free"] or len(out) > 1) else {}


def _sweep_meta(key, where):
    """The field metadata of a dotted real-valued scene key, or a one-line SceneError."""
    parts = key.split(".")
    if len(parts) != 2 or parts[0] not in SECTIONS or parts[1] not in _fields(SECTIONS[parts[0]]):
        raise SceneError(f"{where} {key}: not a scene key; allowed: section.key, e.g. \"pattern.pitch\"")
    meta = _fields(SECTIONS[parts[0]])[parts[1]]
    if meta["kind"] is not float or isinstance(meta["_default"], (tuple, str)):
        raise SceneError(f"{where} {key}: not a real-valued scalar key")
    return meta


def _check_consistency(scene):
    """Rules across fields."""
    p = scene.pattern
    if p.height_scatter >= p.bump_radius:
        raise SceneError(f"[pattern] height_scatter = {p.height_scatter:g} m: not below "
                         f"bump_radius = {p.bump_radius:g} m; allowed: 0 <= Dz < R")
    if scene.slider.radius <= p.bump_radius:
        raise SceneError(f"[slider] radius = {scene.slider.radius:g} m: not larger than the "
                         f"bump radius {p.bump_radius:g} m; allowed: R_s > R")
    why = bem_refusal(scene)
    if why:
        raise SceneError(why)


def load(path):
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


def default():
    """The paper's defaults (MODEL.md section 1) as a Scene."""
    return from_dict({}, name="default")
