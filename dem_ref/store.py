"""Content hashes and atomic files, shared by every layer (dem_ref <- meshes <- continuum).

Results and meshes are cached on disk under a key that hashes what determines them
(scene, options, code version); files are written through a temporary file and an
atomic rename, so a reader never sees half a file and a crash leaves no torn output.
"""
from __future__ import annotations

import hashlib
import json
import os
import tempfile
from collections.abc import Callable, Mapping, Sequence
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np


def _atomic(path: Path, write: Callable[[str], object], prefix: str, suffix: str = "") -> None:
    """Write ``path`` by ``write(tmp)`` on a temporary file beside it (mkstemp's ``prefix``
    and ``suffix``), then an atomic rename; the temporary file is removed on any failure."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=prefix, suffix=suffix)
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o666 & ~_umask())          # mkstemp's 0600 -> the usual file mode
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_write_text(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and an atomic rename."""
    path = Path(path)
    _atomic(path, lambda tmp: Path(tmp).write_text(text), prefix=f".{path.name}.")


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_json(path: str | Path, data: Any) -> None:
    """Atomically write ``data`` (anything json takes, numpy scalars and arrays too: Any) as JSON."""
    atomic_write_text(path, json.dumps(data, indent=1, default=_jsonable) + "\n")


def write_npz(path: str | Path, arrays: Mapping[str, Any]) -> None:
    """Atomically write a dict of arrays as .npz."""
    path = Path(path)
    _atomic(path, lambda tmp: np.savez_compressed(tmp, **arrays), prefix=f".{path.stem}.", suffix=".npz")


def _jsonable(o: object) -> object:
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.bool_):
        return bool(o)
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def code_version(packages: Sequence[str] = ("dem_ref", "meshes", "continuum"), root: str | Path | None = None) -> str:
    """The package version plus a hash of the sources of ``packages`` (a cache key part):
    each entry a package or folder (every .py below it) or one .py file, relative to the
    project root (``root``, default this checkout)."""
    h = hashlib.sha256()
    root = Path(root) if root is not None else Path(__file__).resolve().parent.parent
    for pkg in packages:
        path = root / pkg
        for f in [path] if path.is_file() else sorted(path.rglob("*.py")):
            h.update(f.read_bytes())
    return f"{metadata.version('superlub')}+{h.hexdigest()[:12]}"


def key_of(*parts: Any) -> str:
    """A short stable hash of JSON-serialisable parts (anything json takes: Any)."""
    blob = json.dumps(parts, sort_keys=True, default=_jsonable).encode()
    return hashlib.sha256(blob).hexdigest()[:16]
