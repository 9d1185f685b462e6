"""Test-only meshes: a flat elastic block graded toward the origin, with the tags of
meshes/tags.py (the mesher of issue 3 builds the real ones; this is just enough geometry
for the solver's unit tests before and independently of it).

Quarter block x in [0, W], y in [0, W]; half block x in [-W, W], y in [0, W]; full block
x, y in [-W, W]; z in [-D, 0]. Size h(r) = min(h_max, h0 + g max(r - r0, 0)), r the
distance from the origin.
"""
import gmsh
from mpi4py import MPI

from meshes import tags


def flat_block(path, width, depth, h0, r0, growth, h_max=None, symmetry="quarter"):
    """Write a graded flat block to ``path`` (.msh v4, rank 0 only); returns path."""
    if MPI.COMM_WORLD.rank != 0:
        return path
    h_max = h_max or width / 3.0
    gmsh.initialize(["-noenv"])
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.model.add("block")
    x0 = 0.0 if symmetry == "quarter" else -width
    y0 = -width if symmetry == "none" else 0.0
    gmsh.model.occ.addBox(x0, y0, -depth, width - x0, width - y0, depth)
    gmsh.model.occ.synchronize()
    groups = {tags.BOTTOM: [], tags.SYM_X: [], tags.SYM_Y: [], tags.SIDES: [], tags.TOP_FLAT: []}
    eps = 1e-9 * width
    for _dim, s in gmsh.model.getEntities(2):
        cx, cy, cz = gmsh.model.occ.getCenterOfMass(2, s)
        if abs(cz) < eps:
            groups[tags.TOP_FLAT].append(s)
        elif abs(cz + depth) < eps:
            groups[tags.BOTTOM].append(s)
        elif abs(cx) < eps and symmetry == "quarter":
            groups[tags.SYM_X].append(s)
        elif abs(cy) < eps and symmetry != "none":
            groups[tags.SYM_Y].append(s)
        else:
            groups[tags.SIDES].append(s)
    for tag, ents in groups.items():
        if ents:
            gmsh.model.addPhysicalGroup(2, ents, tag)
    gmsh.model.addPhysicalGroup(3, [1], tags.VOLUME)
    p = gmsh.model.occ.addPoint(0, 0, 0)
    gmsh.model.occ.synchronize()
    f = gmsh.model.mesh.field
    dist = f.add("Distance")
    f.setNumbers(dist, "PointsList", [p])
    ev = f.add("MathEval")
    f.setString(ev, "F", f"Min({h_max}, {h0} + {growth} * Max(F{dist} - {r0}, 0))")
    f.setAsBackgroundMesh(ev)
    for opt in ("MeshSizeExtendFromBoundary", "MeshSizeFromPoints", "MeshSizeFromCurvature"):
        gmsh.option.setNumber(f"Mesh.{opt}", 0)
    gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
    gmsh.model.mesh.generate(3)
    gmsh.write(str(path))
    gmsh.finalize()
    return path
