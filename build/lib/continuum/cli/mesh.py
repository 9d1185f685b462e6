"""superlub mesh SCENE.toml [--level L] [--out DIR]

Builds the Gmsh model of the scene's patterned block (meshes.build_mesh): only the
bumps inside the predicted contact zone, a symmetry cut where the scene allows one,
sizes graded from each apex. Writes DIR/mesh.msh, mesh.xdmf + facets.xdmf,
summary.json and mesh.png; a mesh already built for the same scene and level is reused.
Default DIR: out/<scene name>/mesh-L<level>/.
"""
from pathlib import Path


def add_arguments(p):
    p.add_argument("scene", help="scene file (TOML)")
    p.add_argument("--level", type=int, help="refinement level (default: [mesh] refinement)")
    p.add_argument("--out", type=Path, help="output directory (default: out/<scene>/mesh-L<level>)")
    p.add_argument("--no-png", action="store_true", help="skip the PNG rendering")
    p.add_argument("--quiet", action="store_true", help="no progress lines")


def run(args):
    from continuum import scene as scene_mod
    from meshes.build import build_mesh, stderr_progress

    scene = scene_mod.load(args.scene)
    level = scene.mesh.refinement if args.level is None else args.level
    out = args.out or Path("out") / scene.name / f"mesh-L{level}"
    res = build_mesh(scene, level, out, progress=None if args.quiet else stderr_progress,
                     render=not args.no_png)
    s = res.summary
    print(f"superlub mesh: {s['nodes']} nodes, {s['cells']} cells, {s['bumps_meshed']} bumps, "
          f"{s['symmetry']} model, min quality {s['quality_min']:.3f}; {out / 'mesh.msh'}")
    return 0
