"""One direction of imports (docs/architecture.md): the reductions, the scene format and
the `superlub dem` path load neither dolfinx nor pyplot, so `superlub dem` starts fast and
a notebook keeps its own matplotlib backend."""
import subprocess
import sys

CODE = """
import sys
import dem_ref.dynamic, dem_ref.halfspace, dem_ref.quasistatic, dem_ref.transition
import continuum.cli.dem, continuum.studies.dem, continuum.scene, continuum.report.dem
print(sorted(m for m in ("dolfinx", "petsc4py", "ufl", "matplotlib.pyplot") if m in sys.modules))
"""


def test_the_reduction_path_loads_no_fe_stack_and_no_pyplot():
    out = subprocess.run([sys.executable, "-c", CODE], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout
