"""A PNG of a mesh's contact surface and its refinement, rendered off-screen with pyvista.

Left: the contact zone in 3D (relief x20), coloured by log10 of the local edge length;
right: the centre from above, with element edges. VTK renders off-screen (OSMesa when
no display exists), set up here rather than by the user. Rendering runs in its own
process (``python -m meshes.render DIR``, render_isolated): VTK aborts inside a process
that has loaded dolfinx and PETSc (continuum/report/surface.py), and a mesh may be built from
one.
"""
from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from . import tags

if TYPE_CHECKING:
    import pyvista as pv


def _surface(arrays):
    import pyvista as pv
    top = np.isin(arrays["tri_tags"], tags.contact_tags(np.unique(arrays["tri_tags"])))
    tri = arrays["tris"][top]
    surf = pv.PolyData(arrays["x"], np.column_stack([np.full(len(tri), 3), tri]).ravel())
    e = np.linalg.norm(arrays["x"][tri] - arrays["x"][np.roll(tri, 1, axis=1)], axis=2)
    surf.cell_data["log10 edge [m]"] = np.log10(e.mean(axis=1))
    return surf.clean()


def offscreen_plotter(window: tuple[int, int], shape: tuple[int, int] = (1, 1)) -> pv.Plotter:
    """A pyvista Plotter that renders off-screen (OSMesa when there is no display)."""
    import pyvista as pv
    from vtkmodules.vtkCommonCore import vtkObject
    vtkObject.GlobalWarningDisplayOff()      # no "bad X server" noise when falling back to OSMesa
    pv.OFF_SCREEN = True
    return pv.Plotter(off_screen=True, shape=shape, window_size=list(window))


def render_png(path: str | Path, arrays: Mapping[str, np.ndarray], summary: Mapping[str, Any],
               window: tuple[int, int] = (1600, 800)) -> None:
    """Write the two-panel PNG to ``path``: the zone in 3D (relief x20), the centre from above."""
    surf = _surface(arrays)
    rules = summary["rules"]
    zone_r = 1.3 * (rules["zone_radius"] + rules["slide_distance"])
    b = surf.bounds
    zone = surf.clip_box([-zone_r, zone_r, -zone_r, zone_r, b[4] - 1, b[5] + 1], invert=False)
    zone = zone if zone.n_cells else surf
    relief = zone.copy()
    relief.points[:, 2] *= 20.0
    c = 1.2 * (rules.get("cap_base_radius", 0.0) * 2 or rules["contact_radius"])
    centre = surf.clip_box([-c, c, -c, c, b[4] - 1, b[5] + 1], invert=False)
    pl = offscreen_plotter(window, shape=(1, 2))
    args: dict[str, Any] = dict(scalars="log10 edge [m]", cmap="viridis", show_scalar_bar=True)
    pl.subplot(0, 0)
    pl.add_mesh(relief, **args)
    pl.add_text(f"{summary['scene']} level {summary['level']}: {summary['nodes']} nodes, "
                f"{summary['bumps_meshed']} caps, {summary['symmetry']} model (relief x20)",
                font_size=10)
    pl.camera_position = "xy"
    pl.camera.elevation = -55.0
    pl.subplot(0, 1)
    pl.add_mesh(centre if centre.n_cells else zone, show_edges=True, **args)
    pl.add_text(f"centre, {2 * c * 1e6:.3g} um across", font_size=10)
    pl.view_xy()
    pl.screenshot(str(path))
    pl.close()


def render_isolated(directory: str | Path) -> None:
    """Render DIR/mesh.png from DIR/mesh.msh and DIR/summary.json in a fresh process."""
    p = subprocess.run([sys.executable, "-m", "meshes.render", str(directory)],
                       capture_output=True, text=True)
    if p.returncode != 0:
        last = (p.stderr.strip().splitlines() or ["no output"])[-1]
        raise RuntimeError(f"rendering {directory}/mesh.png failed: {last}")


def main(argv: Sequence[str] | None = None) -> None:
    import meshio
    directory = Path((argv or sys.argv[1:])[0])
    m = meshio.read(directory / "mesh.msh")
    arrays = dict(x=m.points, tris=m.cells_dict["triangle"],
                  tri_tags=m.cell_data_dict["gmsh:physical"]["triangle"])
    render_png(directory / "mesh.png", arrays, json.loads((directory / "summary.json").read_text()))


if __name__ == "__main__":
    main()
