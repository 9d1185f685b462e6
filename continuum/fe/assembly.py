"""The Newton Jacobian as the block's stiffness, assembled once per mesh, plus the contact terms.

docs/model.md section 4: the block is linear elastic, so its share of the Jacobian,
    K = int sigma(du) : eps(v) dx,
does not depend on u; only the penalty and friction terms on the contact surface do,
    C(u) = d/du [int kappa <g>_+ N . v ds - int t_T . v ds]   (problem.py).
``BlockJacobian`` assembles K once (with the Dirichlet rows and columns of the boundary
conditions zeroed and 1 on their diagonal) into a matrix of the full Jacobian's sparsity,
and per Newton iteration copies it (a memory copy of the values) and adds C(u): a surface
assembly over the contact facets instead of the volume. J = K + C equals the full form's
assembly to round-off (tests/fe/test_fe_assembly.py).
"""
import dolfinx.fem.petsc
from dolfinx import fem
from petsc4py import PETSc

from . import compat

SAME = PETSc.Mat.Structure.SAME_NONZERO_PATTERN


class BlockJacobian:
    """K assembled once into a matrix of the full Jacobian's pattern (``full_form``, the
    compiled Jacobian of the whole residual); ``phase(contact_form)`` gives the Jacobian
    K + C of one phase (normal or sliding)."""

    def __init__(self, block_form, full_form, bcs):
        self.bcs = bcs
        self.K = compat.create_matrix(full_form)
        self.K.zeroEntries()
        dolfinx.fem.petsc.assemble_matrix(self.K, fem.form(block_form), bcs)
        self.K.assemble()

    def phase(self, contact_form):
        """The Jacobian K + C(u) with C from the UFL form ``contact_form``."""
        return PhaseJacobian(self, fem.form(contact_form))

    def destroy(self):
        self.K.destroy()


class PhaseJacobian:
    """K + C(u) of one phase: ``matrix()`` a matrix of K's pattern, ``assemble(A)`` the values."""

    def __init__(self, block, contact):
        self.block, self.contact = block, contact

    def matrix(self):
        """A new assembled matrix of K's pattern (zeros), ready for ``assemble``."""
        return self.block.K.duplicate()

    def assemble(self, A):
        """A = K + C(u) at the current u: a copy of K's values, then the contact assembly,
        which skips the Dirichlet rows and columns and re-inserts their unit diagonal."""
        self.block.K.copy(A, structure=SAME)
        dolfinx.fem.petsc.assemble_matrix(A, self.contact, self.block.bcs)
        A.assemble()
