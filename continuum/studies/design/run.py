"""One ``superlub design`` run: the map (two-key [sweep]), the inverse design ([design]
section), the continuum check and the plots, into one results.json (kind "design")."""
from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from continuum.results import Interrupted, machine, versions, write_json
from dem_ref.errors import InputError

from .region import load_region, validated
from .study import model_name, operating_point, run_design

if TYPE_CHECKING:
    from continuum.scene import Scene
    from continuum.studies.distributed import Engine


def run(scene: Scene, out_dir: str | Path, model: str, engine: Engine | None = None, check: bool = False,
        plots: bool = True, progress: bool = True) -> dict:
    """Map and/or inverse design of ``scene`` into out_dir; returns the results dict."""
    out_dir = Path(out_dir)
    model = model_name(model)
    if not scene.sweep and not scene.design.get("free"):
        raise InputError("superlub design: the scene has neither a two-key [sweep] (a map) nor "
                         "[design] f_trans_min with [design.free] keys (an inverse design); see docs/design.md")
    if check and not scene.design.get("free"):
        raise InputError("--check: it checks the inverse design's result; add [design] f_trans_min "
                         "and [design.free]")
    if scene.sweep:
        res = run_design(scene, out_dir, model, engine=engine, progress=progress)
    else:
        res = dict(kind="design", model=model, scene=scene.to_dict(), keys=list(scene.design["free"]),
                   operating_point=operating_point(list(scene.design["free"])), versions=versions(),
                   machine=machine(), engine=(engine.describe() if engine else {"kind": "serial"}),
                   command=f"superlub design {scene.source or scene.name} --model {model}",
                   region=load_region(model, scene.design.get("validated")))
    if scene.design.get("free"):
        from .inverse import inverse_design, reference
        try:
            inv = inverse_design(scene, out_dir, model, engine=engine, progress=progress)
        except KeyboardInterrupt:       # its F_trans searches are cached one by one
            raise Interrupted(f"the inverse design's finished F_trans searches are in {out_dir / 'points'}; "
                              "the next run resumes from them") from None
        for g in inv["grid"]:
            g["validated"] = validated(res.get("region"), g["f_trans"], g["n_at_f_trans"], g["in_range"])
        res["inverse"] = inv
        res["reference"] = reference(scene, res["keys"]) | reference(scene)
        if check and inv.get("design") is not None:
            from .check import check_design
            chosen = scene.replace(inv.get("choice") or {})
            res["check"] = check_design(chosen, inv["design"], inv["design_f_trans"]["value"], model,
                                        out_dir / "check", engine=engine, progress=progress)
        res["command"] += " --check" if check else ""
    write_json(out_dir / "results.json", res)
    if plots:
        from continuum.report.design import plot_all, plot_inverse
        res["plots"] = [str(p.name) for p in (plot_all(res, out_dir) if "maps" in res else
                                              plot_inverse(res, out_dir))]
        write_json(out_dir / "results.json", res)
    return res
