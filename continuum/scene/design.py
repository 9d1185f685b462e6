"""The [design] section of a scene: the inverse design's target and free keys (docs/design.md)."""
from __future__ import annotations

from .schema import SECTIONS, SceneError, check_value, fields_of, key_meta, key_value
from .sweep import flatten

DESIGN_KEYS = ("f_trans_min", "cof_max", "cof_load", "free", "grid", "check_load", "validated")


def design_section(raw, sections):
    """The [design] section (inverse design, docs/design.md), SI:

        f_trans_min = "1 N"                  a target: F_trans >= this
        cof_max = 0.05                       a target: COF <= this at cof_load (the scene's
        cof_load = "30 mN"                   friction rule); one target or both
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
    for key in ("f_trans_min", "check_load", "cof_load"):
        if key in raw:
            out[key] = check_value(f"[design] {key}", raw[key], dict(fields_of(SECTIONS["load"])["normal_load"]))
    if "cof_max" in raw:
        out["cof_max"] = check_value("[design] cof_max", raw["cof_max"], dict(fields_of(SECTIONS["coating"])["mu_high"],
                                                                               lo=0.0, lo_open=True))
    if ("cof_max" in out) != ("cof_load" in out):
        have, need = ("cof_max", "cof_load") if "cof_max" in out else ("cof_load", "cof_max")
        raise SceneError(f"[design] {need}: missing; {have} needs it (a friction target is COF <= cof_max "
                         'at cof_load, e.g. cof_max = 0.05 with cof_load = "30 mN")')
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
    out["free"], choices = {}, {}
    for key, bounds in flatten(free):
        allowed = key_meta(key, "[design.free]", real=False, tables=True)["choices"]
        if allowed:
            choices[key] = _choices(key, bounds, allowed, sections)
            continue
        meta = key_meta(key, "[design.free]", tables=True)
        if not isinstance(bounds, list) or len(bounds) != 2:
            raise SceneError(f"[design.free] {key} = {bounds!r}: expected [lower, upper], "
                             'e.g. ["3 um", "10 um"]')
        lo, hi = (check_value(f"[design.free] {key}[{i}]", b, meta) for i, b in enumerate(bounds))
        if not 0 < lo < hi:
            raise SceneError(f"[design.free] {key} = {bounds!r}: expected 0 < lower < upper "
                             "(the design distance is measured in ln of each key)")
        ref = key_value(sections, key, "[design.free]")
        if not lo <= ref <= hi:
            sec, name = key.split(".")[:2]
            raise SceneError(f"[design.free] {key}: the reference design's value {ref:g} lies "
                             f"outside [{lo:g}, {hi:g}]; set it in [{sec}] {name} or widen the bounds")
        out["free"][key] = (lo, hi)
    if choices and not out["free"]:
        raise SceneError(f"[design.free] {next(iter(choices))}: a choice needs a real-valued free key beside it "
                         '(one inverse design per choice), e.g. "pattern.bump_radius" = ["3 um", "10 um"]')
    if choices:
        out["choices"] = choices
    if out["free"] and "f_trans_min" not in out and "cof_max" not in out:
        raise SceneError("[design] f_trans_min: missing; the inverse design needs a target, "
                         'e.g. f_trans_min = "1 N", or cof_max = 0.05 with cof_load = "30 mN"')
    return out if (out["free"] or len(out) > 1) else {}


def _choices(key, raw, allowed, sections):
    """The choices of a free choice key ("pattern.lattice" = ["hex", "square"]): at least two of
    its ``allowed`` values, the scene's own among them."""
    if not isinstance(raw, list) or len(raw) < 2 or len(set(raw)) != len(raw) or any(c not in allowed for c in raw):
        raise SceneError(f"[design.free] {key} = {raw!r}: expected two or more of "
                         f"{', '.join(repr(c) for c in allowed)}, e.g. [\"hex\", \"square\"]")
    own = key_value(sections, key, "[design.free]")
    if own not in raw:
        raise SceneError(f"[design.free] {key}: the reference design's {own!r} is not among {raw!r}; "
                         f"add it or set [{key.split('.')[0]}] {key.split('.')[1]} to one of them")
    return tuple(raw)
