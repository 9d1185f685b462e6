"""[pattern] sites: the bumps of lattice = "sites" from a CSV file, or inline (docs/scenes.md,
"Listed sites"; what the models do with them: dem_ref/sites.py).

The file (relative to the scene file) starts with a header naming each column with its unit,
``x [um], y [um], radius [um], dz [nm]``: x and y required, radius and dz optional, any
length unit, any order; then one bump a line (blank lines and lines starting with # are
skipped). Every fault is a one-line SceneError naming the file and line: a missing or
unknown column, a unit that is no length, a row with a missing or extra value, a value that
is no finite number, a radius not above 0, a duplicate site. The caps' overlap depends on
[pattern] pitch (sites closer than p) and is checked per scene variant (check_spacing).

Inline (as results.json writes a scene back): a table of SI numbers
``{x = [...], y = [...], dz = [...], radius = [...], lines = [...], source = "..."}``.
"""
from __future__ import annotations

import csv
import math
import re
from pathlib import Path
from typing import Any

import numpy as np

from dem_ref.sites import SNAP, SiteTable

from .units import to_si

COLUMNS = ("x", "y", "radius", "dz")
HEADER = "x [um], y [um], radius [um], dz [nm] (radius and dz optional)"
_CELL = re.compile(r"^\s*([A-Za-z_]+)\s*\[\s*([^\]]*?)\s*\]\s*$")


def read_sites(raw: Any, base: Path) -> SiteTable:
    """The SiteTable of a [pattern] sites value: a file name (relative to ``base``, the scene
    file's folder) or an inline table (module doc). SceneError on any fault."""
    from .schema import SceneError
    if isinstance(raw, dict):
        return _inline(raw)
    if not isinstance(raw, str) or not raw.strip():
        raise SceneError(f"[pattern] sites = {raw!r}: expected the name of a CSV file; allowed: "
                         f'sites = "FILE.csv" with a header {HEADER}')
    path = (base / raw).resolve()
    try:
        text = path.read_text()
    except OSError as exc:
        raise SceneError(f"[pattern] sites = {raw!r}: cannot read {path} ({exc.strerror})") from None
    return parse_sites(text, raw, str(path))


def parse_sites(text: str, name: str, source: str = "") -> SiteTable:
    """The SiteTable of the CSV ``text`` of file ``name`` (module doc)."""
    rows = [(n, cells) for n, cells in enumerate(csv.reader(text.splitlines()), start=1)
            if cells and any(c.strip() for c in cells) and not cells[0].lstrip().startswith("#")]
    if not rows:
        _fail(name, 1, "no header", f"a first line {HEADER}")
    line0, header = rows[0]
    scale = _header(name, line0, header)
    cols: dict[str, list[float]] = {k: [] for k in scale}
    lines = []
    for n, cells in rows[1:]:
        if len(cells) != len(header):
            _fail(name, n, f"{len(cells)} values for the {len(header)} columns of line {line0} "
                  f"({', '.join(c.strip() for c in header)})", "one value per column")
        for key, cell in zip(scale, cells):
            cols[key].append(float(f"{_number(name, n, key, cell) * scale[key]:.15g}"))   # SI to 15 digits, as to_si
        lines.append(n)
    if not lines:
        _fail(name, line0, "a header but no sites", "one bump a line under the header")
    for n, r in zip(lines, cols.get("radius", [])):
        if not r > 0.0:
            _fail(name, n, f"radius {r:g} m", "a radius > 0")
    _no_duplicates(name, lines, cols["x"], cols["y"])
    return SiteTable(tuple(cols["x"]), tuple(cols["y"]), tuple(cols.get("dz", ())),
                     tuple(cols.get("radius", ())), tuple(lines), source or name)


def check_spacing(table: SiteTable, pitch: float) -> None:
    """SceneError naming the line when two caps overlap: sites closer than [pattern] pitch p
    (caps of base radius p/2, docs/model.md section 4; to SNAP p, the precision a site is
    snapped to its lattice with), or a radius below p/2."""
    from scipy.spatial import cKDTree
    name = Path(table.source).name or "sites"
    for n, r in zip(table.lines, table.radius):
        if r < 0.5 * pitch * (1.0 - SNAP):
            _fail(name, n, f"radius {r:g} m is below half the pitch ({0.5 * pitch:g} m): no cap of base "
                  "radius p/2 fits it", "radius >= pitch / 2")
    xy = table.xy()
    pairs = cKDTree(xy).query_pairs(pitch * (1.0 - SNAP), output_type="ndarray")
    if len(pairs):
        first = pairs[np.argmin(np.max(pairs, axis=1))]
        i, j = sorted(int(k) for k in first)
        d = float(np.hypot(*(xy[i] - xy[j])))
        _fail(name, table.lines[j], f"the cap at ({xy[j, 0]:g}, {xy[j, 1]:g}) m overlaps the cap of line "
              f"{table.lines[i]}: centres {d:g} m apart, closer than [pattern] pitch = {pitch:g} m "
              "(caps of base radius p/2)", "sites at least pitch apart, or a smaller pitch")


def _header(name, line, header):
    """{column: SI factor} from the header cells, in file order."""
    scale: dict[str, float] = {}
    for cell in header:
        m = _CELL.match(cell)
        if m is None:
            _fail(name, line, f"column {cell.strip()!r} has no unit in brackets", f"a header {HEADER}")
        key, unit = m.group(1).lower(), m.group(2)
        if key not in COLUMNS:
            _fail(name, line, f"unknown column {key!r}", f"columns {', '.join(COLUMNS)} ({HEADER})")
        if key in scale:
            _fail(name, line, f"column {key!r} twice", "each column once")
        try:
            scale[key] = to_si(f"1 {unit}", "m")
        except ValueError as exc:
            _fail(name, line, f"column '{key} [{unit}]': {unit!r} is not a length ({exc})",
                  'a length unit such as "um", "nm", "mm"')
    for key in ("x", "y"):
        if key not in scale:
            _fail(name, line, f"no column {key!r}", f"a header {HEADER}")
    return scale


def _number(name, line, key, cell):
    try:
        v = float(cell)
    except ValueError:
        v = math.nan
    if not math.isfinite(v):
        _fail(name, line, f"{key} = {cell.strip()!r} is not a finite number", "a plain number in the column's unit")
    return v


def _no_duplicates(name, lines, x, y):
    seen: dict[tuple[float, float], int] = {}
    for n, site in zip(lines, zip(x, y)):
        if site in seen:
            _fail(name, n, f"duplicate site ({site[0]:g}, {site[1]:g}) m, the site of line {seen[site]}",
                  "each site once")
        seen[site] = n


def _inline(raw):
    from .schema import SceneError
    unknown = set(raw) - {"x", "y", "dz", "radius", "lines", "source"}
    if unknown or not {"x", "y"} <= set(raw):
        raise SceneError(f"[pattern] sites: an inline table needs x and y (SI numbers) and takes dz, radius, "
                         f"lines, source; got {', '.join(sorted(raw))}")
    try:
        cols = {k: tuple(float(v) for v in raw.get(k, ())) for k in ("x", "y", "dz", "radius")}
    except (TypeError, ValueError):
        raise SceneError("[pattern] sites: an inline table's columns are lists of SI numbers") from None
    n = len(cols["x"])
    lines = tuple(int(v) for v in raw.get("lines", range(1, n + 1)))
    if any(len(cols[k]) not in ((n,) if k in ("x", "y") else (0, n)) for k in cols) or len(lines) != n or not n:
        raise SceneError(f"[pattern] sites: an inline table's columns differ in length (x has {n})")
    return SiteTable(cols["x"], cols["y"], cols["dz"], cols["radius"], lines, str(raw.get("source", "")))


def _fail(name, line, what, allowed):
    from .schema import SceneError
    raise SceneError(f"[pattern] sites {name} line {line}: {what}; allowed: {allowed}")
