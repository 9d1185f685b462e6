"""[sweep] values: a list of values or a range table {from, to, count, spacing}."""
from __future__ import annotations

from .schema import SceneError, check_value

RANGE_KEYS = ("from", "to", "count", "spacing")
RANGE_EXAMPLE = '{from = "3 um", to = "10 um", count = 40, spacing = "log"}'


def flatten(d, prefix=""):
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict) and not set(v) & set(RANGE_KEYS):
            yield from flatten(v, key + ".")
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
    return tuple(check_value(f"{where}[{i}]", r, meta) for i, r in enumerate(raw))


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
    lo, hi = check_value(f"{where}.from", raw["from"], meta), check_value(f"{where}.to", raw["to"], meta)
    if lo == hi:
        raise SceneError(f"{where}: from = to = {lo:g}; allowed: two different ends")
    if spacing == "log" and (lo <= 0 or hi <= 0):
        raise SceneError(f"{where}: spacing = 'log' needs from and to > 0 (got {lo:g}, {hi:g})")
    vals = np.geomspace(lo, hi, count) if spacing == "log" else np.linspace(lo, hi, count)
    vals[0], vals[-1] = lo, hi
    return tuple(check_value(f"{where}[{i}]", float(v), meta) for i, v in enumerate(vals))
