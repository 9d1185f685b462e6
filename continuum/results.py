"""Results are data: atomic JSON and npz files, a per-point cache, versions and machine.

A study writes each finished solve under DIR/points/<key>.json (+ .npz arrays), the key
hashing the resolved scene variant, the load and the code version, so an interrupted
or repeated run reuses what it finished. results.json is rewritten atomically after
every point: a reader never sees half a file.
"""
import hashlib
import json
import os
import platform
import sys
import tempfile
from importlib import metadata
from pathlib import Path

import numpy as np


def atomic_write_text(path, text):
    """Write ``text`` to ``path`` through a temporary file and an atomic rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_json(path, data):
    atomic_write_text(path, json.dumps(data, indent=1, default=_jsonable) + "\n")


def write_npz(path, arrays):
    """Atomically write a dict of arrays as .npz."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=".npz")
    os.close(fd)
    try:
        np.savez_compressed(tmp, **arrays)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _jsonable(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.bool_):
        return bool(o)
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def code_version():
    """The package version plus a hash of the dem_ref/continuum sources (cache key part)."""
    h = hashlib.sha256()
    root = Path(__file__).resolve().parent.parent
    for pkg in ("dem_ref", "meshes", "continuum"):
        for f in sorted((root / pkg).rglob("*.py")):
            h.update(f.read_bytes())
    return f"{metadata.version('superlub')}+{h.hexdigest()[:12]}"


def versions():
    out = {"python": sys.version.split()[0], "superlub": code_version()}
    for pkg in ("numpy", "numba", "pint", "matplotlib"):
        try:
            out[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            out[pkg] = None
    return out


def machine():
    return {"platform": platform.platform(), "processor": platform.machine(),
            "cpus": os.cpu_count(), "node": platform.node()}


def key_of(*parts):
    """A short stable hash of JSON-serialisable parts."""
    blob = json.dumps(parts, sort_keys=True, default=_jsonable).encode()
    return hashlib.sha256(blob).hexdigest()[:16]


class PointCache:
    """Finished solves of a study on disk: DIR/points/<key>.json and .npz."""

    def __init__(self, directory):
        self.dir = Path(directory) / "points"

    def get(self, key):
        f = self.dir / f"{key}.json"
        if not f.exists():
            return None
        try:
            return json.loads(f.read_text())
        except (OSError, json.JSONDecodeError):
            return None

    def put(self, key, record, arrays=None):
        if arrays is not None:
            write_npz(self.dir / f"{key}.npz", arrays)
            record = dict(record, arrays=f"points/{key}.npz")
        write_json(self.dir / f"{key}.json", record)
        return record
