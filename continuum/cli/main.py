"""The ``superlub`` command line: one module per subcommand, each with add_arguments and run.

Subcommands import their heavy dependencies (dolfinx) only when they run, so
``superlub dem`` starts fast. Bad input (dem_ref.errors.InputError) is printed as one
line and exits with code 2; Ctrl-C prints one line (how many finished points the study
wrote, and where) and exits with code 130.
"""
import argparse
import importlib
import sys

from dem_ref.errors import InputError

SUBCOMMANDS = {
    "dem": ("continuum.cli.dem", "bump reductions (tethered or half-space): load sweep, F_trans, plots"),
    "mesh": ("continuum.cli.mesh", "Gmsh mesh of the scene's patterned block (.msh, XDMF, PNG)"),
    "fe": ("continuum.cli.fe", "continuum model (dolfinx): normal load and sliding on the mesh"),
    "compare": ("continuum.cli.compare", "reductions against the continuum: tables, K_z, verdicts"),
    "transition": ("continuum.cli.transition", "the continuum's F_trans from solves that bracket it, with error bars"),
    "refine": ("continuum.cli.refine", "mesh refinement study: observed order, Richardson, GCI"),
    "speed": ("continuum.cli.speed", "speed against error (work-precision diagram) at one load"),
    "design": ("continuum.cli.design",
               "design maps of F_trans and COF over two keys; inverse design to a target F_trans"),
    "report": ("continuum.cli.report", "HTML + Markdown report of a results directory"),
}


def package_version():
    """The installed package's version (pyproject.toml's, through its metadata)."""
    from importlib import metadata
    try:
        return metadata.version("superlub")
    except metadata.PackageNotFoundError:
        return "unknown (not installed: run make)"


def build_parser():
    parser = argparse.ArgumentParser(prog="superlub", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"superlub {package_version()}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, (module, help_text) in SUBCOMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        importlib.import_module(module).add_arguments(p)
        p.set_defaults(_module=module)
    return parser


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return importlib.import_module(args._module).run(args) or 0
    except InputError as exc:
        mpi = sys.modules.get("mpi4py.MPI")       # under mpirun every rank raises it: say it once
        if mpi is None or mpi.COMM_WORLD.rank == 0:
            print(f"superlub {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:          # Ctrl-C: the study wrote what it finished
        from continuum.results import Interrupted
        mpi = sys.modules.get("mpi4py.MPI")
        if mpi is None or mpi.COMM_WORLD.rank == 0:
            detail = str(exc) if isinstance(exc, Interrupted) else "finished points are kept"
            print(f"superlub {args.command}: interrupted; {detail}", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
