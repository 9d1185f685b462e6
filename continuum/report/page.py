"""superlub report: any results directory as one self-contained HTML page and a Markdown file.

The report walks DIR (and its subdirectories) for study outputs, each a JSON file with a
``kind``: ``results.json`` of ``superlub dem`` / ``fe`` / ``compare`` / ``refine`` /
``transition`` / ``design``, ``summary.json`` of ``superlub mesh``, ``work_precision.json``
of ``superlub speed``. It opens with the verdict of every compare result and the steps of
the job that wrote DIR (continuum.report.verdict, DIR/steps.json: a failed step is shown as
FAILED). Then each study is a section: the scene's values that differ from the defaults
(once per distinct scene), the tables of its kind, its PNG images (embedded in the HTML as
data URIs, linked from the Markdown), the command that reproduces it. Last the software
versions and machine, every command, and an appendix with every resolved scene.

Each kind's tables live in its own module (continuum/report/<kind>.py), registered in
RENDERERS {kind: Renderer}; a kind without one gets its load points and F_trans tables.
This module assembles the page: finding the results, the sections' frame, the scenes.
"""
from __future__ import annotations

import json
from pathlib import Path

from continuum.results import atomic_write_text

from . import compare, dem, design, fe, mesh, refine, speed, transition
from .doc import Doc, Renderer, fmt
from .points import f_trans_table, points_table

RENDERERS: dict[str, Renderer] = {
    "dem": dem.RENDERER, "fe": fe.RENDERER, "mesh": mesh.RENDERER, "compare": compare.RENDERER,
    "refine": refine.RENDERER, "work_precision": speed.RENDERER, "transition": transition.RENDERER,
    "design": design.RENDERER,
}


def _any_points(doc, path, data):
    """A kind without a renderer: its load points and F_trans, where it has them."""
    points_table(doc, data)
    f_trans_table(doc, data)


def renderer(kind: str) -> Renderer:
    """The Renderer of a study kind (RENDERERS; the load points and F_trans tables, titled
    by the kind, for any other)."""
    return RENDERERS.get(kind) or Renderer(kind, _any_points)


def find_results(root: str | Path) -> list[tuple[Path, dict]]:
    """[(path, data)] of every study output under ``root``, sorted by path."""
    out = []
    for f in sorted(Path(root).rglob("*.json")):
        if f.name not in ("results.json", "summary.json", "work_precision.json") or "points" in f.parts:
            continue
        try:
            data = json.loads(f.read_text())
        except (OSError, json.JSONDecodeError):
            continue
        if isinstance(data, dict) and "kind" in data:
            out.append((f, data))
    # the runs a refine or compare study made (level-L/, fe/, ...) are shown by that study
    owners = [f.parent for f, d in out if d["kind"] in ("refine", "compare", "design")]
    return [(f, d) for f, d in out
            if not any(o != f.parent and o in f.parents for o in owners)]


# how a scene value is shown: SI unit -> (scale, unit people use)
DISPLAY_UNITS = {"m": (1e6, "um"), "Pa": (1e-9, "GPa"), "N": (1e3, "mN"), "s": (1e6, "us")}


def _scene_value(sec, key, value):
    """A scene value in the units people use ('5 um', '2 GPa', '1, 2 mN')."""
    from continuum.scene.schema import SECTIONS, fields_of
    unit = fields_of(SECTIONS[sec]).get(key, {}).get("unit") if sec in SECTIONS else None
    scale, shown = DISPLAY_UNITS.get(unit, (1.0, unit or ""))
    if _is_sites(value):
        return _sites_cell(value)
    if isinstance(value, (list, tuple)):
        return ", ".join(fmt(v * scale if isinstance(v, float) else v) for v in value) + f" {shown}".rstrip()
    if isinstance(value, float):
        return f"{fmt(value * scale)} {shown}".rstrip()
    return fmt(value)


def _is_sites(value):
    """True for a [pattern] sites table as results.json holds it (its columns, SI)."""
    return isinstance(value, dict) and "x" in value and "y" in value


def _sites_cell(value):
    """'7486 sites (vacancy.csv)': a sites table in one cell, not its columns."""
    return f"{len(value['x'])} sites ({Path(value.get('source') or 'inline').name})"


def scene_changes(scene: dict) -> list[tuple]:
    """[(section, key, value, default)] of the scene's values that differ from the defaults
    (the paper's, docs/model.md section 1), formatted; a sweep as its own rows."""
    from continuum.scene import from_dict
    defaults = from_dict({}).to_dict()
    rows: list[tuple] = []
    for sec, values in scene.items():
        if sec == "sweep":
            rows.extend(("[sweep]", k, ", ".join(fmt(x) for x in v), "-") for k, v in values.items())
        elif isinstance(values, dict) and sec in defaults:
            rows.extend((f"[{sec}]", k, _scene_value(sec, k, v), _scene_value(sec, k, defaults[sec].get(k)))
                        for k, v in values.items() if v != defaults[sec].get(k))
    return rows


def _scene_section(doc, scene):
    """The scene's values that differ from the defaults (the full scene: the appendix)."""
    doc.heading(f"Scene {scene.get('name', '')}: what differs from the defaults", 3)
    rows = scene_changes(scene)
    doc.table(("section", "key", "value", "default"), rows)       # nothing without rows
    if not rows:
        doc.para("The paper's defaults throughout.")


def _appendix(doc, scenes):
    """Every distinct resolved scene, every key, as the solver saw it (SI)."""
    if not scenes:
        return
    doc.heading("Appendix: the resolved scenes")
    for scene in scenes:
        doc.heading(f"Scene {scene.get('name', '')}", 3)
        doc.table(("section", "key", "value (SI)"), [(f"[{sec}]", k, _sites_cell(v) if _is_sites(v) else fmt(v))
                                                     for sec, values in scene.items()
                                                     if isinstance(values, dict) for k, v in values.items()])


def _study_section(doc, path, data, seen_scenes, steps=()):
    """One study: its heading (marked when its step failed), the scene's changes (once per
    distinct scene), its kind's tables (``renderer``), its images, the command that
    reproduces it."""
    kind = data["kind"]
    rend = renderer(kind)
    doc.heading(f"{rend.title}: {doc.rel(path.parent)}")
    for st in steps:
        doc.para(f"FAILED: step {st['name']} exited with {st['returncode']} in this run; "
                 + ("these results are from an earlier run." if st["stale"] else
                    "what it wrote before failing follows."))
    if data.get("interrupted"):
        doc.para("INTERRUPTED (Ctrl-C): the points below are the ones finished; the same command "
                 "again solves the rest.")
    scene = data.get("scene")
    if isinstance(scene, dict):
        key = json.dumps(scene, sort_keys=True)
        if key not in seen_scenes:
            seen_scenes[key] = scene
            _scene_section(doc, scene)
    rend.render(doc, path, data)
    _images(doc, path, data, rend.skip_images)
    if data.get("command"):
        doc.heading("Reproduce", 4)
        doc.code([data["command"]])


def _images(doc, path, data, skip):
    """The study's PNGs but those in ``skip`` (the verdict's, the ones its renderer showed),
    then the continuum's field pictures of its points."""
    for png in sorted(path.parent.glob("*.png")):
        if png.name not in skip:
            doc.image(png, CAPTIONS.get(png.name, png.stem.replace("_", " ")))
    for p in data.get("points", []):
        for f in p.get("fields", []):
            if f.endswith(".png") and (path.parent / f).exists():
                doc.image(path.parent / f, f"the continuum's contact surface coloured by pressure in GPa, "
                                           f"F_N = {fmt(p.get('normal_load') * 1e3)} mN")


CAPTIONS = {
    "compare_maps.png": "per-bump force and peak pressure over the lattice: both reductions, the "
                        "continuum and their differences",
    "compare_forces.png": "per-bump force against distance from the contact centre",
    "compare_scaling.png": "bumps in contact and largest P_max against load, fitted slopes",
    "slide_curve.png": "the continuum's friction force against slide distance",
    "spring_force.png": "dynamic protocol: pulling-spring force against time",
    "cof_vs_load.png": "COF and friction force against load",
    "contacts_vs_load.png": "bumps in contact and P_max against load with the S and O limits",
    "pmax_map.png": "P_max of every contact at the largest load",
    "f_trans.png": "F_trans against the swept parameter, fitted power law",
    "pattern.png": "the pattern from above, bumps coloured by apex radius, the contact at F_trans",
}


def build_report(root: str | Path, title: str | None = None) -> tuple[Path, Path]:
    """Write root/report.html and root/report.md (what they hold: the module docstring);
    returns their paths."""
    from .verdict import step_records, steps_section, verdict_section
    root = Path(root)
    found = find_results(root)
    steps = step_records(root, found)
    if not found and not steps:
        from dem_ref.errors import InputError
        raise InputError(f"{root}: no results.json or summary.json with a 'kind' below it; "
                         "run superlub dem / mesh / fe / compare / refine first")
    doc = Doc(root)
    failed = [st for st in steps if st["returncode"] != 0]
    for path, data in found:
        if data["kind"] == "compare":
            verdict_section(doc, path, data, _steps_of(failed, path))
    if failed and not any(d["kind"] == "compare" for _, d in found):
        doc.heading("Verdict")
        doc.para("No cross-check result: " + ", ".join(f"step {st['name']} FAILED" for st in failed) + ".")
    steps_section(doc, steps)
    seen: dict = {}
    for path, data in found:
        _study_section(doc, path, data, seen, _steps_of(failed, path))
    _software(doc, found, root)
    _appendix(doc, list(seen.values()))
    page, md = doc.page(title or f"superlub report: {root.name}")
    atomic_write_text(root / "report.html", page)
    atomic_write_text(root / "report.md", md)
    return root / "report.html", root / "report.md"


def _steps_of(steps, path):
    """The steps whose --out directory is this study's."""
    return [st for st in steps if st.get("dir") == path.parent.resolve()]


def _software(doc, found, root):
    doc.heading("Software and machine")
    for key, header in (("versions", ("package", "version")), ("machine", ("machine", ""))):
        merged = {k: v for _, data in found for k, v in data.get(key, {}).items()}
        doc.table(header, sorted((k, fmt(v)) for k, v in merged.items()))
    doc.heading("Commands")
    doc.code([d["command"] for _, d in found if d.get("command")] + [f"superlub report {root}"])
