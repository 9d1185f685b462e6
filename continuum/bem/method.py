"""Which continuum solver a load point gets under [continuum] method (docs/bem.md, "auto").

'fe' and 'bem' are taken as given ('bem' with sliding is refused by the scene reader,
refusal). 'auto' picks the BEM for frictionless normal loading (the FE would not slide:
moduli.fe_slides) of a patterned scene whose FE mesh at this load and level would be larger than
[bem] fe_max_nodes (meshes.plan's node estimate; a mesh the mesher refuses counts as
larger), and the FE otherwise: the FE where it is affordable (it has the elastic caps and
friction), the BEM beyond, where it agrees with the FE to 1 % in per-bump force. A load
sweep may so be split: the FE's mesh is then planned for the largest FE load (split).
"""
from __future__ import annotations

from .moduli import fe_slides


def choose(scene, f_n, level):
    """'fe' or 'bem' for the load point f_n [N]. Under 'auto' the FE's mesh size is judged at
    the scene's own level ([mesh] refinement), never at a requested ``level``: a refinement
    study (superlub refine --levels) keeps one method over all its levels."""
    method = scene.continuum.method
    if method != "auto":
        return method
    if fe_slides(scene) or scene.pattern.lattice == "flat":
        return "fe"
    from meshes.plan import MeshError, plan

    from .grid import at_load
    try:
        nodes = plan(at_load(scene, f_n), scene.mesh.refinement).estimated_nodes
    except MeshError:
        return "bem"
    return "bem" if nodes > scene.bem.fe_max_nodes else "fe"


def split(scene, level):
    """({load: 'fe' | 'bem'} for the scene's loads, the scene the FE mesh is planned for):
    under 'auto' the FE's mesh carries only its own loads, planned for the largest of them."""
    methods = {f: choose(scene, f, level) for f in scene.load.normal_load}
    fe_loads = tuple(f for f, m in methods.items() if m == "fe")
    if fe_loads and len(fe_loads) < len(methods):
        scene = scene.replace({"load.normal_load": fe_loads})
    return methods, scene


def refusal(scene):
    """The one-line reason the BEM cannot run ``scene`` (method 'bem' with sliding), or None."""
    c = scene.continuum
    if c.method == "bem" and c.sliding == "yes":
        return ("[continuum] method = 'bem' with sliding = 'yes': the boundary-element solver is "
                "frictionless normal contact only; allowed: sliding = 'no', or method = 'fe' / 'auto'")
    return None
