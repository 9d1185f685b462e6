"""Fields of a solved point: XDMF (ParaView, pyvista, meshio) and, in serial runs, a PNG of
the deformed contact surface coloured by the contact pressure (continuum/report/surface.py)."""
from pathlib import Path

import numpy as np

from dolfinx import fem

from . import compat


def write_fields(model, directory):
    """directory/fields.xdmf with P1 displacement [m], pressure [Pa], slip |s_T| [m]; returns names."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    pb, post = model.pb, model.post
    post.nodal_fields()
    V1 = compat.vector_space(pb.mesh, 1)
    u1 = fem.Function(V1, name="displacement")
    u1.interpolate(pb.u)
    compat.xdmf_write(pb.mesh.comm, directory / "fields.xdmf", pb.mesh, [u1, post.p_nodal, post.s_nodal])
    files = ["fields.xdmf", "fields.h5"]
    if pb.mesh.comm.size == 1:
        # patterned: the mesher's contact zone; flat: three Hertz-like contact radii
        zone = model.summary.get("rules", {}).get("zone_radius") if model.summary.get("bumps") else None
        zoom = zone or 3.0 * max(model.normal_state["contact_radius_area"], 1e-12)
        files.append(_png(u1, post, directory / "surface.png", zoom, model.scene.name))
    return files


def _png(u1, post, path, zoom, title):
    """Hand the P1 arrays to continuum.report.surface in a fresh process (its docstring: why)."""
    import subprocess
    import sys
    topology, cell_types, x = compat.vtk_grid_arrays(u1.function_space)
    npz = path.with_suffix(".npz")
    np.savez(npz, topology=topology, cell_types=cell_types, x=x,
             displacement=u1.x.array.reshape(-1, 3), pressure=post.p_nodal.x.array,
             zoom=zoom, title=title)
    subprocess.run([sys.executable, "-m", "continuum.report.surface", str(npz), str(path)],
                   check=True, capture_output=True)
    npz.unlink()
    return path.name
