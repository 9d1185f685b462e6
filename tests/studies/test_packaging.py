"""The project as citable software: the version the CLI prints, the package metadata, the
citation file and the licence agree."""
import re
import subprocess
import sys
from importlib import metadata
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_superlub_version_matches_the_package_metadata():
    out = subprocess.run([sys.executable, "-m", "continuum.cli.main", "--version"], cwd=ROOT,
                         capture_output=True, text=True, check=True).stdout.strip()
    assert out == f"superlub {metadata.version('superlub')}"


def test_citation_and_licence_name_the_package_version_and_licence():
    cff = (ROOT / "CITATION.cff").read_text()
    pyproject = (ROOT / "pyproject.toml").read_text()
    version = re.search(r'^version = "([^"]+)"', pyproject, re.M).group(1)
    assert re.search(rf"^version: {re.escape(version)}$", cff, re.M)
    assert "10.1021/acsami.5c16288" in cff
    assert "GPL-3.0-or-later" in cff and "GPL-3.0-or-later" in pyproject
    assert "GNU GENERAL PUBLIC LICENSE" in (ROOT / "LICENSE").read_text()[:200]


def test_the_wheel_holds_every_subpackage_and_its_cli_runs_from_it(tmp_path):
    """A wheel built from pyproject.toml has every package of the tree (each folder with an
    __init__.py under dem_ref, meshes, continuum) and its data files; installed into a
    plain folder, `superlub fe --help` runs from it (not from this checkout)."""
    import zipfile
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
                    "-q", "-w", str(tmp_path / "w"), str(ROOT)], check=True, cwd=tmp_path)
    wheel = next((tmp_path / "w").glob("superlub-*.whl"))
    names = set(zipfile.ZipFile(wheel).namelist())
    packages = {str(p.parent.relative_to(ROOT)) for top in ("dem_ref", "meshes", "continuum")
                for p in (ROOT / top).rglob("__init__.py")}
    assert {p for p in packages if f"{p}/__init__.py" not in names} == set()
    assert "continuum/studies/design/validated.toml" in names
    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target",
                    str(target), str(wheel)], check=True, cwd=tmp_path)
    env = {"PYTHONPATH": str(target), "PATH": "/usr/bin:/bin", "HOME": str(tmp_path)}
    where = subprocess.run([sys.executable, "-c", "import continuum.fe; print(continuum.fe.__file__)"],
                           capture_output=True, text=True, check=True, cwd=tmp_path, env=env).stdout
    assert where.startswith(str(target))
    out = subprocess.run([sys.executable, "-m", "continuum.cli.main", "fe", "--help"],
                         capture_output=True, text=True, check=True, cwd=tmp_path, env=env).stdout
    assert "usage: superlub fe" in out
