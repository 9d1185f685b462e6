"""Fields of a solved point: the XDMF time series over its increments (continuum/fe/series.py)
and, in serial runs, a PNG of the deformed contact surface coloured by the contact pressure
(continuum/report/surface.py); the directory they go in, named by the point."""
from pathlib import Path

import numpy as np

from dolfinx import fem

from . import compat


def point_dir_name(f_n, params):
    """'F=1mN_friction_rule=pointwise' of a load f_n [N] and a variant's swept keys: the
    load in N, mN or uN to 4 significant digits, each key by its last part."""
    scale, unit = (1.0, "N") if f_n >= 0.1 else (1e-3, "mN") if f_n >= 1e-4 else (1e-6, "uN")
    parts = [f"F={f_n / scale:.4g}{unit}"]
    for k, v in (params or {}).items():
        parts.append(f"{k.split('.')[-1]}={v:.4g}" if isinstance(v, float) else f"{k.split('.')[-1]}={v}")
    return "_".join(p.replace("/", "-").replace(" ", "") for p in parts)


def open_series(model, directory):
    """A FieldSeries writing ``model``'s fields into ``directory`` at each increment."""
    from .series import FieldSeries
    series = FieldSeries(model, directory)
    model.on_state = series.write
    return series


def write_png(model, directory):
    """directory/surface.png of the final state (serial runs only); returns the names written."""
    pb, post = model.pb, model.post
    if pb.mesh.comm.size != 1:
        return []
    post.nodal_fields()
    u1 = fem.Function(compat.vector_space(pb.mesh, 1), name="displacement")
    u1.interpolate(pb.u)
    # patterned: the mesher's contact zone; flat: three Hertz-like contact radii
    zone = model.summary.get("rules", {}).get("zone_radius") if model.summary.get("bumps") else None
    zoom = zone or 3.0 * max(model.normal_state["contact_radius_area"], 1e-12)
    return [_png(u1, post, Path(directory) / "surface.png", zoom, model.scene.name)]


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
