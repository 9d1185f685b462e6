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


def hertz_scene(continuum=None, coating=None, material=None):
    """A flat-block scene (composite modulus by default) with [continuum] overrides."""
    from continuum.scene import from_dict
    return from_dict({"pattern": {"lattice": "flat"}, "continuum": dict(continuum or {}),
                      "coating": dict(coating or {}), "material": dict(material or {})},
                     name="fe-test")


def hertz_reference(scene, force):
    """(a, p0, delta) of Hertz for the FE's E* = E'/(1 - nu^2) and the slider radius."""
    import math
    from continuum.fe.model import substrate_modulus
    e_sub, _ = substrate_modulus(scene)
    nu = scene.material.poisson_ratio
    e_star, r = e_sub / (1 - nu * nu), scene.slider.radius
    a = (3 * force * r / (4 * e_star)) ** (1 / 3)
    return a, 3 * force / (2 * math.pi * a * a), a * a / r


def solve_flat(path, scene, force, n_a, width, symmetry="quarter", growth=0.3):
    """Mesh a graded block (contact radius / element size = n_a at the centre, block
    width = depth = ``width`` contact radii), run normal loading (and sliding if the
    scene asks); returns (model, final state, slide curve)."""
    from continuum import compat
    from continuum.fe.model import FeModel
    a, _p0, _d = hertz_reference(scene, force)
    comm = MPI.COMM_WORLD
    path = comm.bcast(str(path), root=0)
    flat_block(path, width * a, width * a, a / n_a, 1.1 * a, growth, symmetry=symmetry)
    comm.barrier()
    mesh, _ct, ft = compat.read_msh(path, comm)
    model = FeModel(scene, mesh, ft, {"symmetry": symmetry})
    state = model.normal(force)
    model.normal_state = state
    curve = []
    if scene.continuum.sliding == "yes":
        state, curve, _dist = model.slide(force, state)
    return model, state, curve
