"""A point's fields over its increments: an XDMF time series on the solution's own grid.

``fields.xdmf`` + ``fields.h5`` (ParaView: open fields.xdmf with the XDMF reader and step
through time; h5py reads fields.h5 directly): one step per accepted increment of the
normal loading and its load corrections, of the slide and of its final load balance,
each with

- ``displacement`` [m]: the solution at the order it was solved with, on the nodes of
  its Lagrange space (P2: 10-node tetrahedra, ``Tetrahedron_10``, no interpolation);
- ``pressure`` [Pa]: the lumped nodal contact pressure (P1, interpolated exactly onto
  the same nodes) and ``slip`` [m]: |s_T| (P1, the same).

``steps.json`` lists per step its stage, the slider's approach and offset [m] and F_N [N];
the XDMF time of step k is k. Written by rank 0 (the ranks' nodes gathered: nodes shared by
two ranks appear twice, each with the same values). dolfinx 0.5 has no VTXWriter here and
its XDMFFile writes P1 only, hence this writer (h5py).
"""
from pathlib import Path

import numpy as np

from dolfinx import fem

from . import compat

# (VTK cell type, nodes per cell) -> XDMF topology type; 71, VTK's Lagrange tetrahedron, of
# degree 2 orders its nodes as the quadratic tetrahedron (24) and XDMF's Tetrahedron_10 do
XDMF_CELLS = {(10, 4): "Tetrahedron", (24, 10): "Tetrahedron_10", (71, 10): "Tetrahedron_10"}


class FieldSeries:
    """Writes ``model``'s fields into ``directory`` at every ``write(model, stage)`` (the
    FeModel's on_state); ``close()`` ends the files and returns their names."""

    def __init__(self, model, directory):
        self.dir = Path(directory)
        self.comm = model.pb.mesh.comm
        V = model.pb.V
        self.Q, self._nodes = _scalar_nodes(V)
        self._q = fem.Function(self.Q)
        topology, cell_types, x = compat.vtk_grid_arrays(V)
        nodes = int(topology[0]) if len(topology) else 0
        kinds = {(int(t), nodes) for t in np.unique(cell_types)}
        if len(kinds) != 1 or not kinds <= set(XDMF_CELLS):
            raise ValueError(f"field series: cells {sorted(kinds)} (VTK type, nodes) not supported: "
                             "tetrahedra of degree 1 or 2 only")
        self.xdmf_type = XDMF_CELLS[kinds.pop()]
        cells = np.asarray(topology).reshape(-1, nodes + 1)[:, 1:]
        gathered = self.comm.gather((cells, np.asarray(x)), root=0)
        self.steps, self.h5 = [], None
        if self.comm.rank == 0:
            import h5py
            self.dir.mkdir(parents=True, exist_ok=True)
            offsets = np.cumsum([0] + [len(g[1]) for g in gathered])
            self.h5 = h5py.File(self.dir / "fields.h5", "w")
            self.h5["Mesh/topology"] = np.vstack([c + o for (c, _x), o in zip(gathered, offsets)]).astype(np.int64)
            self.h5["Mesh/geometry"] = np.vstack([g[1] for g in gathered])

    def write(self, model, stage):
        """One step: the current displacement, pressure and slip (collective)."""
        post, pb = model.post, model.pb
        post.nodal_fields()
        n_nodes = len(pb.u.x.array) // 3
        fields = dict(displacement=pb.u.x.array.reshape(n_nodes, 3).copy(),
                      pressure=self._on_nodes(post.p_nodal, n_nodes), slip=self._on_nodes(post.s_nodal, n_nodes))
        gathered = {k: self.comm.gather(v, root=0) for k, v in fields.items()}
        info = dict(step=len(self.steps), stage=stage, approach=float(pb.slider.approach.value),
                    offset=float(pb.slider.offset.value), normal_force=post.normal_force())
        self.steps.append(info)
        if self.comm.rank == 0:
            k = info["step"]
            for name, parts in gathered.items():
                self.h5[f"Step/{k}/{name}"] = np.concatenate(parts)
            self.h5.flush()
            self._write_xml()

    def _on_nodes(self, f, n_nodes):
        """A P1 scalar Function's values at the vector space's nodes (exact interpolation)."""
        self._q.interpolate(f)
        out = np.empty(n_nodes)
        out[self._nodes] = self._q.x.array
        return out

    def _write_xml(self):
        """fields.xdmf anew: one temporal collection, each step's grid naming the one mesh."""
        n_cells, nodes = self.h5["Mesh/topology"].shape
        n_pts = self.h5["Mesh/geometry"].shape[0]
        item = '<DataItem Dimensions="{dims}" NumberType="{num}" Format="HDF">fields.h5:{path}</DataItem>'
        mesh = (f'<Topology TopologyType="{self.xdmf_type}" NumberOfElements="{n_cells}" '
                f'NodesPerElement="{nodes}">'
                + item.format(dims=f"{n_cells} {nodes}", num="Int", path="/Mesh/topology")
                + '</Topology><Geometry GeometryType="XYZ">'
                + item.format(dims=f"{n_pts} 3", num="Float", path="/Mesh/geometry") + "</Geometry>")
        grids = []
        for s in self.steps:
            attrs = "".join(
                f'<Attribute Name="{name}" AttributeType="{kind}" Center="Node">'
                + item.format(dims=f"{n_pts} {dim}", num="Float", path=f"/Step/{s['step']}/{name}")
                + "</Attribute>"
                for name, kind, dim in (("displacement", "Vector", 3), ("pressure", "Scalar", 1),
                                        ("slip", "Scalar", 1)))
            grids.append(f'<Grid Name="step {s["step"]}" GridType="Uniform">{mesh}'
                         f'<Time Value="{s["step"]}"/>{attrs}</Grid>')
        text = ('<?xml version="1.0"?>\n<Xdmf Version="3.0"><Domain>'
                '<Grid Name="fields" GridType="Collection" CollectionType="Temporal">\n'
                + "\n".join(grids) + "\n</Grid></Domain></Xdmf>\n")
        from continuum.results import atomic_write_text
        atomic_write_text(self.dir / "fields.xdmf", text)

    def close(self):
        """Close the files; returns their names (in the point's directory)."""
        if self.comm.rank != 0:
            return []
        self.h5.close()
        from continuum.results import write_json
        write_json(self.dir / "steps.json", {"steps": self.steps})
        return ["fields.xdmf", "fields.h5", "steps.json"]


def _scalar_nodes(V):
    """(the scalar space of V's element, for each of its dofs the node of V it sits on)."""
    Q, parent = V.sub(0).collapse()
    return Q, np.asarray(parent) // V.dofmap.index_map_bs

