"""The pattern itself (issue 27): pattern.png of a `superlub dem` result, the bumps as seen
from above, each a disc of its cap's base radius coloured by its apex radius (a graded or
listed design shows its grading), and the contact at F_trans: the bumps the scene's
reduction touches there (slider over the origin) outlined, their convex hull drawn.

pattern_contact() computes what the figure draws, so it is tested without pixels.
"""
from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from dem_ref.lattice import Bumps

from .figure import save, subplots

if TYPE_CHECKING:
    from dem_ref.params import DemScene

MARGIN = 1.6           # the window's half-width over the contact radius at F_trans (at least 3 pitches)


def pattern_contact(scene: DemScene, f_trans: float) -> dict[str, Any]:
    """What pattern.png draws: the bumps of the window (site xy [m], apex radius [m], ids),
    the ids touching at F_trans [N] in the scene's reduction ([tethers] model) with the
    slider over the origin, the contact radius [m] (the farthest touching site) and the
    outline (the touching sites' convex hull, (m, 2) [m], closed; fewer than three: none)."""
    from scipy.spatial import ConvexHull

    from dem_ref.halfspace import HalfSpace
    from dem_ref.quasistatic import QuasiStatic
    cls = HalfSpace if scene.tethers.model == "halfspace" else QuasiStatic
    st = cls(scene).solve_at(f_trans, 0.0, 0.0)
    site = np.asarray(st["site"], float).reshape(-1, 2)
    a_c = float(np.hypot(site[:, 0], site[:, 1]).max()) if len(site) else 0.0
    half = max(MARGIN * a_c, 3.0 * scene.pattern.pitch)
    b = Bumps(scene.pattern, -half, half, -half, half)
    outline = np.zeros((0, 2))
    if len(site) >= 3:
        try:
            hull = ConvexHull(site)
            outline = site[np.r_[hull.vertices, hull.vertices[:1]]]
        except Exception:           # collinear contacts (scipy's QhullError): no area to outline
            outline = np.zeros((0, 2))
    return dict(xy=b.xy, radius=b.radius, ids=b.ids, touching=np.asarray(st["ids"]), contact_radius=a_c,
                outline=outline, half_width=half, model=cls.MODEL, f_trans=f_trans)


def plot_pattern(scene: DemScene, f_trans: float, path: Path, title: str = "") -> None:
    """pattern.png (module doc) at ``path``: the scene's bumps coloured by apex radius [um],
    the contact at F_trans [N]."""
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle
    d = pattern_contact(scene, f_trans)
    p = scene.pattern
    fig, ax = subplots(figsize=(5.8, 4.8))
    discs = PatchCollection([Circle((x * 1e6, y * 1e6), 0.5 * p.pitch * 1e6) for x, y in d["xy"]],
                            cmap="viridis", edgecolor="none")
    r_um = d["radius"] * 1e6
    discs.set_array(r_um)
    if np.ptp(r_um) == 0.0:                     # one radius: a flat colour, the bar still says which
        discs.set_clim(r_um[0] - 0.5, r_um[0] + 0.5)
    ax.add_collection(discs)
    fig.colorbar(discs, ax=ax, label="bump apex radius R_k [um]")
    on = np.isin(d["ids"], d["touching"])
    ax.scatter(d["xy"][on, 0] * 1e6, d["xy"][on, 1] * 1e6, s=14, facecolors="none", edgecolors="w", lw=0.8,
               label=f"in contact at F_trans ({int(on.sum())} bumps)")
    if len(d["outline"]):
        ax.plot(d["outline"][:, 0] * 1e6, d["outline"][:, 1] * 1e6, "r-", lw=1.2,
                label=f"contact outline, radius {d['contact_radius'] * 1e6:.3g} um")
    h = d["half_width"] * 1e6
    ax.set(xlim=(-h, h), ylim=(-h, h), aspect="equal", xlabel="x [um]", ylabel="y [um]",
           title=title or f"the pattern, contact at F_trans = {f_trans * 1e3:.3g} mN ({d['model']})")
    ax.legend(fontsize=7, loc="upper right")
    save(fig, path)
