"""PNG of the deformed contact surface coloured by pressure, from an npz of P1 arrays.

Runs as its own process (``python -m continuum.report.surface IN.npz OUT.png``): VTK's scalar
bar crashes (a std::regex stack overflow) inside a process that has loaded dolfinx and
PETSc, so output.py hands the arrays over instead of rendering in place. Imports numpy
and pyvista only; VTK renders off-screen (OSMesa without a display).
"""
import sys

import numpy as np


def render(npz_path, png_path):
    import pyvista

    from meshes.render import offscreen_plotter
    d = np.load(npz_path)
    x, disp = d["x"], d["displacement"]
    grid = pyvista.UnstructuredGrid(d["topology"], d["cell_types"], x)
    umax = np.abs(disp[:, 2]).max() or 1.0
    zoom = float(d["zoom"])
    magnify = 0.2 * (zoom if zoom > 0 else np.ptp(x[:, 0])) / umax
    grid.point_data["pressure [GPa]"] = d["pressure"] / 1e9
    grid.point_data["u"] = disp * magnify
    top = grid.extract_surface()
    keep = top.points[:, 2] > -1e-3 * np.ptp(x[:, 2])
    surf = top.extract_points(keep, adjacent_cells=False).warp_by_vector("u")
    if zoom > 0:
        b = surf.bounds
        near = surf.clip_box([-zoom, zoom, -zoom, zoom, b[4] - 1, b[5] + 1], invert=False)
        surf = near if near.n_cells else surf
    plotter = offscreen_plotter((1200, 800))
    plotter.add_mesh(surf, scalars="pressure [GPa]", cmap="viridis")
    plotter.add_text(f"{d['title']}: contact surface, displacement x{magnify:.3g}", font_size=10)
    plotter.view_isometric()
    plotter.screenshot(str(png_path))
    plotter.close()


if __name__ == "__main__":
    render(sys.argv[1], sys.argv[2])
