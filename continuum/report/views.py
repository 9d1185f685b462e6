"""3D views for reports, rendered off-screen with pyvista in their own process.

    python -m continuum.report.views pmax ARRAYS.npz OUT.png TITLE

VTK aborts inside a process that has loaded dolfinx and PETSc (continuum/report/surface.py),
so callers (continuum.report.dem.pmax_view) run these as subprocesses.
"""
import sys

import numpy as np


def pmax_view(npz, png, title):
    """Contacts of one load point as spheres at their sites, coloured by P_max [GPa]."""
    import pyvista as pv

    from meshes.render import offscreen_plotter
    a = np.load(npz)
    if len(a["force"]) == 0:
        return False
    xyz = np.column_stack([a["site"], np.zeros(len(a["force"]))]) * 1e6
    cloud = pv.PolyData(xyz)
    cloud["P_max [GPa]"] = a["pmax"] / 1e9
    pitch = np.min(np.linalg.norm(xyz[1:] - xyz[0], axis=1)) if len(xyz) > 1 else 1.0
    glyphs = cloud.glyph(geom=pv.Sphere(radius=0.35 * pitch), scale=False, orient=False)
    pl = offscreen_plotter((1000, 800))
    pl.add_mesh(glyphs, scalars="P_max [GPa]", cmap="inferno")
    pl.add_text(f"{title}: {len(xyz)} contacts", font_size=10)
    pl.show_bounds(xtitle="x [um]", ytitle="y [um]", ztitle="")
    pl.camera_position = "xy"
    pl.camera.elevation = -35.0
    pl.screenshot(str(png))
    pl.close()
    return True


def main(argv=None):
    argv = argv or sys.argv[1:]
    if argv[0] == "pmax":
        return 0 if pmax_view(*argv[1:4]) else 1
    raise SystemExit(f"unknown view {argv[0]!r}")


if __name__ == "__main__":
    sys.exit(main())
