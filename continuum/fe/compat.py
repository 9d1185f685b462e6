"""Every dolfinx call whose spelling differs between 0.5 and 0.9, in one place.

The FE package (continuum/fe) imports dolfinx only through here for these calls, so a
version change edits this file only. Written against dolfinx 0.5.2 (Debian); the 0.9
spellings are selected by ``NEW_API``.
"""
import numpy as np

import dolfinx
import dolfinx.fem.petsc
from dolfinx import fem
from petsc4py import PETSc

VERSION = tuple(int(p) for p in dolfinx.__version__.split(".")[:2])
NEW_API = VERSION >= (0, 8)


def read_msh(path, comm, gdim=3):
    """(mesh, cell_tags, facet_tags) of a gmsh .msh file, read on rank 0 and distributed.

    0.5.2's gmshio.read_from_msh returns an undefined name, so the model is loaded here
    and handed to gmshio.model_to_mesh (the same function in 0.9).
    """
    import gmsh
    from dolfinx.io import gmshio
    if comm.rank == 0:
        gmsh.initialize(["-noenv"])
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.merge(str(path))
    try:
        out = gmshio.model_to_mesh(gmsh.model, comm, 0, gdim=gdim)
    finally:
        if comm.rank == 0:
            gmsh.finalize()
    return out[0], out[1], out[2]


def vector_space(mesh, degree):
    """Continuous Lagrange space of 3-vectors of polynomial ``degree``."""
    return (fem.functionspace(mesh, ("Lagrange", degree, (mesh.geometry.dim,))) if NEW_API
            else fem.VectorFunctionSpace(mesh, ("Lagrange", degree)))


def scalar_space(mesh, family, degree):
    """Scalar space ("Lagrange" or "DG") of ``degree``."""
    return (fem.functionspace if NEW_API else fem.FunctionSpace)(mesh, (family, degree))


def interpolate_expression(function, expr):
    """Interpolate the UFL expression ``expr`` into ``function`` (point evaluation)."""
    points = function.function_space.element.interpolation_points
    points = points if NEW_API else points()
    function.interpolate(fem.Expression(expr, points))
    function.x.scatter_forward()


def meshtags(mesh, dim, indices, values):
    """Mesh tags of dimension ``dim``, indices sorted as dolfinx requires."""
    order = np.argsort(indices)
    indices = np.asarray(indices, dtype=np.int32)[order]
    values = np.asarray(values, dtype=np.int32)[order]
    return dolfinx.mesh.meshtags(mesh, dim, indices, values)


def tagged(tags, value):
    """Local indices of the entities carrying ``value``."""
    return tags.indices[tags.values == value]


def zero_bc(V, component, dofs):
    """u_component = 0 on ``dofs`` (component None: the whole vector)."""
    if component is None:
        return fem.dirichletbc(np.zeros(3, dtype=PETSc.ScalarType), dofs, V)
    return fem.dirichletbc(PETSc.ScalarType(0.0), dofs, V.sub(component))


def nonlinear_problem(F, u, bcs, J, form_params):
    """A fem.petsc NonlinearProblem with methods F(x, b) and J(x, A)."""
    return (_NonlinearProblem09(F, u, bcs, J, form_params) if NEW_API
            else dolfinx.fem.petsc.NonlinearProblem(F, u, bcs, J=J, form_compiler_params=form_params))


class _NonlinearProblem09:
    """The 0.5 NonlinearProblem interface spelled with 0.9 calls."""

    def __init__(self, F, u, bcs, J, form_params):
        self.L = fem.form(F, form_compiler_options=form_params)
        self.a = fem.form(J, form_compiler_options=form_params)
        self.bcs = bcs

    def F(self, x, b):
        with b.localForm() as b_local:
            b_local.set(0.0)
        dolfinx.fem.petsc.assemble_vector(b, self.L)
        dolfinx.fem.petsc.apply_lifting(b, [self.a], bcs=[self.bcs], x0=[x], alpha=-1.0)
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        dolfinx.fem.petsc.set_bc(b, self.bcs, x, -1.0)

    def J(self, x, A):
        A.zeroEntries()
        dolfinx.fem.petsc.assemble_matrix(A, self.a, self.bcs)
        A.assemble()


def create_matrix(a):
    return dolfinx.fem.petsc.create_matrix(a)


def create_vector(L):
    return dolfinx.fem.petsc.create_vector(L)


def assemble_scalar(compiled, comm):
    """The value of a compiled functional summed over ranks."""
    from mpi4py import MPI
    return comm.allreduce(fem.assemble_scalar(compiled), op=MPI.SUM)


def petsc_vector(V):
    """A PETSc vector with the layout of the function space V (for near-nullspaces)."""
    return dolfinx.la.create_petsc_vector(V.dofmap.index_map, V.dofmap.index_map_bs)


def petsc_vec_of(function):
    """The PETSc vector wrapping a Function's values."""
    return function.x.petsc_vec if NEW_API else function.vector


def vtk_grid_arrays(V):
    """(topology, cell types, points) of a Lagrange space, for a pyvista UnstructuredGrid."""
    from dolfinx import plot
    return plot.vtk_mesh(V) if NEW_API else plot.create_vtk_mesh(V)
