"""The project as citable software: the version the CLI prints, the package metadata, the
citation file and the licence agree."""
import re
import subprocess
import sys
from importlib import metadata
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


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
