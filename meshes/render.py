"""A PNG of a mesh's contact surface and its refinement, rendered off-screen with pyvista.

Left: the whole top surface seen from above, coloured by log10 of the local edge
length; right: the central contact zone, with element edges. VTK renders off-screen
(OSMesa when no display exists), set up here rather than by the user.
"""
import numpy as np

from . import tags


def _surface(arrays):
    import pyvista as pv
    top = np.isin(arrays["tri_tags"], tags.contact_tags(np.unique(arrays["tri_tags"])))
    tri = arrays["tris"][top]
    faces = np.column_stack([np.full(len(tri), 3), tri]).ravel()
    surf = pv.PolyData(arrays["x"], faces)
    e = np.linalg.norm(arrays["x"][tri] - arrays["x"][np.roll(tri, 1, axis=1)], axis=2)
    surf.cell_data["log10 edge [m]"] = np.log10(e.mean(axis=1))
    return surf.clean()


def render_png(path, arrays, summary, window=(1600, 800)):
    """Write the two-panel PNG to ``path``."""
    import pyvista as pv
    from vtkmodules.vtkCommonCore import vtkObject
    vtkObject.GlobalWarningDisplayOff()      # no "bad X server" noise when falling back to OSMesa
    pv.OFF_SCREEN = True
    surf = _surface(arrays)
    zoom_r = summary["rules"]["zone_radius"] + summary["rules"]["slide_distance"]
    b = surf.bounds
    near = surf.clip_box([-zoom_r, zoom_r, -zoom_r, zoom_r, b[4] - 1, b[5] + 1], invert=False)
    pl = pv.Plotter(off_screen=True, shape=(1, 2), window_size=window)
    args = dict(scalars="log10 edge [m]", cmap="viridis", show_scalar_bar=True)
    pl.subplot(0, 0)
    pl.add_mesh(surf, **args)
    pl.add_text(f"{summary['scene']} level {summary['level']}: {summary['nodes']} nodes, "
                f"{summary['symmetry']} model", font_size=10)
    pl.view_xy()
    pl.subplot(0, 1)
    pl.add_mesh(near if near.n_cells else surf, show_edges=True, **args)
    pl.add_text(f"contact zone, r = {zoom_r * 1e6:.3g} um; {summary['bumps_meshed']} caps",
                font_size=10)
    pl.view_xy()
    pl.screenshot(str(path))
    pl.close()
