"""Scenes and one-call solves for the FE tests, meshed by the project's mesher
(meshes.build.build_mesh) on flat scenes ([pattern] lattice = "flat") and patterned ones.

A flat test block is the mesher's: size h0 = flat_size * a within 1.2 a of the slider's
path (a the Hertz radius), growing by ``growth`` per unit distance, capped at
far_size * depth; half-width block_width * a (+ the slide distance), depth block_depth * a.
The mesher picks the quarter model for normal loading and the half model for sliding
(continuum.studies.fe.resolve_slide fixes the slide distance first).
"""
import math

from mpi4py import MPI

FAR_SIZE = 0.3       # far-field size over the depth: coarser than the scene default (0.1)
# a coarse patterned mesh: 2 elements per predicted microcontact radius, block 20 a_c
COARSE = dict(apex_size=0.5, block_width=20.0, block_depth=20.0, far_size=0.3, growth=0.5)


def hertz_scene(continuum=None, coating=None, material=None, mesh=None):
    """A flat-block scene (composite modulus by default) with section overrides; it slides
    (the FE's rigid-slider coupling, tested as such) unless ``continuum`` says otherwise."""
    from continuum.scene import from_dict
    return from_dict({"pattern": {"lattice": "flat"}, "continuum": dict(dict(sliding="yes"), **(continuum or {})),
                      "coating": dict(coating or {}), "material": dict(material or {}),
                      "mesh": dict(mesh or {})}, name="fe-test")


def hertz_reference(scene, force):
    """(a, p0, delta) of Hertz for the FE's E* = E'/(1 - nu^2) and the slider radius."""
    from continuum.fe.model import substrate_modulus
    e_sub, _ = substrate_modulus(scene)
    nu = scene.material.poisson_ratio
    e_star, r = e_sub / (1 - nu * nu), scene.slider.radius
    a = (3 * force * r / (4 * e_star)) ** (1 / 3)
    return a, 3 * force / (2 * math.pi * a * a), a * a / r


def patterned_scene(continuum=None, mesh=None, coating=None, pattern=None, load=1e-3):
    """The paper's hex scene at ``load`` [N], P1, normal only, on the COARSE mesh (overrides)."""
    from continuum.scene import from_dict
    cont = dict(dict(element_order=1, sliding="no"), **(continuum or {}))
    return from_dict({"load": {"normal_load": [load]}, "continuum": cont,
                      "mesh": dict(COARSE, **(mesh or {})), "coating": dict(coating or {}),
                      "pattern": dict(pattern or {})}, name="fe-pattern")


def load_mesh(scene, out_dir, level=0):
    """(dolfinx mesh, facet tags, mesher summary) of ``scene`` built into ``out_dir``."""
    from continuum.fe import compat
    from meshes.build import build_mesh
    comm = MPI.COMM_WORLD
    res = build_mesh(scene, level=level, out_dir=out_dir, render=False) if comm.rank == 0 else None
    path, summary = comm.bcast((str(res.msh_path), res.summary) if res else None, root=0)
    mesh, _ct, ft = compat.read_msh(path, comm)
    return mesh, ft, summary


def run(scene, mesh, ft, summary, force):
    """Normal loading to ``force`` [N] (then sliding if the scene asks): (model, state, curve)."""
    from continuum.fe.model import FeModel
    model = FeModel(scene, mesh, ft, summary)
    state = model.normal(force)
    model.normal_state = state
    curve = []
    if scene.continuum.sliding == "yes":
        state, curve, _dist = model.slide(force, state)
    return model, state, curve


def solve_flat(out_dir, scene, force, n_a, width, symmetry="auto", growth=0.3, far_size=FAR_SIZE):
    """Mesh the flat scene (n_a elements across the Hertz radius at the centre, block
    half-width = depth = ``width`` contact radii) and run it; returns (model, state, curve)."""
    from continuum.studies.fe import resolve_slide
    scene = resolve_slide(scene.replace({
        "load.normal_load": (force,), "mesh.flat_size": 1.0 / n_a, "mesh.growth": growth,
        "mesh.block_width": float(width), "mesh.block_depth": float(width),
        "mesh.far_size": far_size, "mesh.symmetry": symmetry}))
    return run(scene, *load_mesh(scene, out_dir), force)


def hertz_friction_share(mu_of, p0, s_crit=None):
    """F_t / F_N [-] of full sliding on the Hertz pressure p = p0 sqrt(1 - r^2 / a^2) under
    a local law mu(p) (``mu_of``: pressures [Pa] -> mu [-]), F_t = int mu(p) q dA with q = p:
    the load between s = p / p0 and s + ds is 3 s^2 ds F_N, so
        F_t / F_N = int_0^1 mu(p0 s) 3 s^2 ds,
    for the sharp step at p_crit = s_c p0: mu_low + (mu_high - mu_low) (1 - s_c^3).
    ``s_crit`` (the step's place, if any) is a quadrature break point."""
    from scipy.integrate import quad
    val, _err = quad(lambda s: float(mu_of(p0 * s)) * 3.0 * s * s, 0.0, 1.0,
                     points=None if s_crit is None else [s_crit], limit=400,
                     epsabs=1e-13, epsrel=1e-12)
    return val
