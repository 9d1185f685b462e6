#!/usr/bin/env bash
# Install everything superlub needs on a Debian 12/13 machine, idempotently:
# Debian packages (FEniCSx, Gmsh, meshio, MPI), a venv that sees them, numpy
# pinned to Debian's build, and the project itself (editable).
set -euo pipefail
cd "$(dirname "$0")/.."

DEB_PKGS="python3-dolfinx python3-gmsh python3-meshio mpi-default-bin python3-venv python3-scipy python3-pip python3-h5py"
SUDO=""
if [ "$(id -u)" != "0" ]; then SUDO="sudo"; fi

missing=""
for p in $DEB_PKGS; do
    dpkg -s "$p" >/dev/null 2>&1 || missing="$missing $p"
done
if [ -n "$missing" ]; then
    echo "bootstrap: installing Debian packages:$missing"
    $SUDO apt-get update
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends $missing
fi

if [ ! -x .venv/bin/python ]; then
    echo "bootstrap: creating .venv (with Debian's site packages)"
    /usr/bin/python3 -m venv --system-site-packages .venv
fi

# Pin numpy (and scipy) to Debian's builds: a pip numpy 2 breaks petsc4py/dolfinx.
/usr/bin/python3 - > .venv/constraints.txt <<'PY'
import numpy, scipy
print(f"numpy=={numpy.__version__}")
print(f"scipy=={scipy.__version__}")
PY
grep -v '^#' tools/constraints.txt >> .venv/constraints.txt
echo "bootstrap: installing superlub into .venv ($(tr '\n' ' ' < .venv/constraints.txt))"
.venv/bin/pip install --quiet --disable-pip-version-check -c .venv/constraints.txt -e ".[test,viz]"
