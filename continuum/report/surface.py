"""PNG of the contact surface coloured by pressure [GPa], from an npz of P1 arrays.

Runs as its own process (``python -m continuum.report.surface IN.npz OUT.png``): VTK's scalar
bar crashes (a std::regex stack overflow) inside a process that has loaded dolfinx and
PETSc, so output.py hands the arrays over instead of rendering in place. Imports numpy
and pyvista only; VTK renders off-screen (OSMesa without a display).

A flat block: the deformed surface (displacement magnified) near the contact, isometric.
A patterned block (its top surface carries caps): the undeformed top seen from above at a
tilt, cut to the contact's reach plus a fifth, mirrored to the full model where the mesh is
a quarter or a half model, the bumps grey and each microcontact coloured by its nodal
pressure, so that every bump in contact shows.
"""
import sys

import numpy as np

REACH_MARGIN = 1.2      # a patterned view: the contact's reach times this


def _top(grid, x):
    """The block's top surface (caps and flat) of the volume grid with nodes ``x``."""
    top = grid.extract_surface(algorithm="dataset_surface")
    keep = top.points[:, 2] > -1e-3 * np.ptp(x[:, 2])
    return top.extract_points(keep, adjacent_cells=False).extract_surface(algorithm="dataset_surface")


def _mirrored(surf, scale):
    """``surf`` reflected across x = 0 and y = 0 where it lies on one side of them only
    (a quarter or half model), merged into the full surface."""
    parts = [surf]
    for axis, normal in ((0, (1, 0, 0)), (1, (0, 1, 0))):
        if surf.points[:, axis].min() > -1e-9 * scale:
            parts += [s.reflect(normal, point=(0.0, 0.0, 0.0)) for s in parts]
    return parts[0].merge(parts[1:]) if len(parts) > 1 else parts[0]


def _colour_map():
    """inferno with zero pressure light grey: the open surface grey, every contact coloured."""
    from matplotlib import colormaps
    from matplotlib.colors import ListedColormap
    colours = colormaps["inferno"](np.linspace(0.0, 1.0, 256))
    colours[0] = (0.83, 0.83, 0.83, 1.0)
    return ListedColormap(colours)


def render_patterned(d, png_path):
    """The patterned view (module docstring) of the arrays ``d``."""
    import pyvista

    from meshes.render import offscreen_plotter
    x, p = d["x"], d["pressure"]
    grid = pyvista.UnstructuredGrid(d["topology"], d["cell_types"], x)
    grid.point_data["pressure [GPa]"] = p / 1e9
    surf = _top(grid, x)
    on = p > 0
    reach = float(np.hypot(x[on, 0], x[on, 1]).max()) if on.any() else float(d["zoom"])
    half = REACH_MARGIN * reach if reach > 0 else float(d["zoom"])
    b = surf.bounds
    cut = surf.clip_box([-half, half, -half, half, b[4] - 1, b[5] + 1], invert=False)
    surf = (cut if cut.n_cells else surf).extract_surface(algorithm="dataset_surface")
    full = _mirrored(surf, np.ptp(x[:, 0]))
    full.points = full.points * 1e6                 # um, so VTK's depth range suits the caps
    plotter = offscreen_plotter((1200, 900))
    top = float(p.max() / 1e9) if on.any() else 1.0
    plotter.add_mesh(full, scalars="pressure [GPa]", cmap=_colour_map(), clim=[0.0, top],
                     scalar_bar_args=dict(title="contact pressure [GPa]"))
    plotter.add_text(f"{d['title']}: contact pressure on the patterned surface, "
                     f"{2 * half * 1e6:.3g} um across, bumps grey where open", font_size=10)
    plotter.camera_position = "xy"
    plotter.camera.elevation = -40.0
    plotter.camera.zoom(1.3)
    plotter.renderer.ResetCameraClippingRange()
    plotter.screenshot(str(png_path))
    plotter.close()


def render(npz_path, png_path):
    import pyvista

    from meshes.render import offscreen_plotter
    d = np.load(npz_path)
    x, disp = d["x"], d["displacement"]
    grid = pyvista.UnstructuredGrid(d["topology"], d["cell_types"], x)
    if np.ptp(_top(grid, x).points[:, 2]) > 1e-9 * np.ptp(x[:, 0]):     # caps above the flat
        return render_patterned(d, png_path)
    umax = np.abs(disp[:, 2]).max() or 1.0
    zoom = float(d["zoom"])
    magnify = 0.2 * (zoom if zoom > 0 else np.ptp(x[:, 0])) / umax
    grid.point_data["pressure [GPa]"] = d["pressure"] / 1e9
    grid.point_data["u"] = disp * magnify
    top = grid.extract_surface(algorithm="dataset_surface")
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
