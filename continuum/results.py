"""Results are data: atomic JSON and npz files, a per-point cache, versions and machine.

A study writes each finished solve under DIR/points/<key>.json (+ .npz arrays), the key
hashing the resolved scene variant, the load and the code version, so an interrupted
or repeated run reuses what it finished. results.json is rewritten atomically after
every point: a reader never sees half a file. Ctrl-C (KeyboardInterrupt) inside a study's
keep_finished block writes its results.json once more with the points finished so far
(``interrupted``: true) and raises Interrupted, whose message `superlub` prints as its one
line before exiting with 130.
"""
import contextlib
import json
import os
import platform
import sys
from importlib import metadata
from pathlib import Path

from dem_ref.store import atomic_write_text, code_version, key_of, write_json, write_npz  # noqa: F401

# What a cached point depends on besides its scene and load: the sources of the layers
# that compute it (a docstring edit in a report or study module keeps every point)
FE_SOURCES = ("dem_ref", "meshes", "continuum/fe", "continuum/bem", "continuum/studies/fe.py",
              "continuum/studies/zone_guard.py")
DEM_SOURCES = ("dem_ref", "continuum/studies/dem.py")


# how reports and summaries name the models and the checked quantities of a results.json
MODEL_NAMES = {"tethered": "tethered", "halfspace": "half-space", "fe": "continuum"}
CHECK_NAMES = {"n_contacts": "bumps in contact", "pmax_max": "largest P_max", "forces": "per-bump forces",
               "cof": "COF", "F_trans": "F_trans", "exponent of n_contacts": "exponent of N",
               "exponent of pmax_max": "exponent of P_max"}
# what compare's verdict rows of the half-space reduction were suffixed with before each row
# carried its ``model`` (read by verdict_rows only)
_OLD_HALFSPACE_SUFFIX = " (half-space)"


def verdict_rows(verdicts: list[dict]) -> list[dict]:
    """A compare result's verdict rows, each with its ``model`` ("tethered", "halfspace")
    and its bare ``quantity``. A results.json written before rows carried ``model`` named
    the half-space's checks "forces (half-space)"; such rows are read as the same row with
    the field."""
    out = []
    for v in verdicts:
        if "model" not in v:
            half = v["quantity"].endswith(_OLD_HALFSPACE_SUFFIX)
            v = dict(v, quantity=v["quantity"].removesuffix(_OLD_HALFSPACE_SUFFIX),
                     model="halfspace" if half else "tethered")
        out.append(v)
    return out


def format_params(params):
    """'p_crit=2e+09 friction_rule=pointwise' of a variant's swept keys (SI values, each key
    by its last part; choices as they are)."""
    return " ".join(f"{k.split('.')[-1]}={v:g}" if isinstance(v, (int, float)) else f"{k.split('.')[-1]}={v}"
                    for k, v in params.items())


def format_load(f_n):
    """A load [N] as people write it: '17 mN', '0.3 N', '2.5 uN' (3 significant digits)."""
    for scale, unit, above in ((1.0, "N", 0.1), (1e-3, "mN", 1e-3)):
        if abs(f_n) >= above:
            return f"{f_n / scale:.3g} {unit}"
    return f"{f_n / 1e-6:.3g} uN"


def failure(params, what, exc, **fields):
    """The record of a failed solve (never cached): the variant, what failed and the
    solver's message in ``error``, and ``fields``."""
    return dict(params=params, error=f"{format_params(params) or 'scene'}, {what}: {exc}", **fields)


def ok_points(results):
    """The points of a results dict that were solved (failed ones carry ``error``)."""
    return [p for p in results["points"] if "error" not in p]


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


def recorded(root=None):
    """What a benchmark row records beside its numbers (bench/*.json, docs/performance.md):
    the UTC date and time, the version (superlub's, with the git commit and "-dirty" for
    uncommitted changes when run from a checkout) and the machine (CPU model, cores,
    memory, system, Python, the 1-minute load average before the run)."""
    import datetime
    import subprocess
    root = Path(root or Path(__file__).resolve().parents[1])

    def git(*args):
        try:
            return subprocess.run(["git", *args], cwd=root, capture_output=True, text=True,
                                  check=True).stdout.strip()
        except (OSError, subprocess.CalledProcessError):
            return ""
    commit = git("rev-parse", "--short", "HEAD")
    if commit and git("status", "--porcelain", "--untracked-files=no"):
        commit += "-dirty"
    try:
        version = metadata.version("superlub")
    except metadata.PackageNotFoundError:
        version = None
    return {"date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
            "version": version, "commit": commit or None,
            "machine": {"cpu": _cpu_model(), "cpus": os.cpu_count(), "memory_gib": _memory_gib(),
                        "system": platform.platform(), "python": sys.version.split()[0],
                        "load_average": round(os.getloadavg()[0], 2)}}


def _cpu_model():
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _memory_gib():
    try:
        kib = int(Path("/proc/meminfo").read_text().split("MemTotal:")[1].split()[0])
        return round(kib / 2 ** 20, 1)
    except (OSError, IndexError, ValueError):
        return None


class Interrupted(KeyboardInterrupt):
    """Ctrl-C during a study, raised once its finished points are written: the message says
    how many and where (continuum.cli.main prints it as one line, exit 130)."""


@contextlib.contextmanager
def keep_finished(results, path, save=None):
    """Run a study's block; on Ctrl-C write ``results`` with ``interrupted`` = True (``save()``,
    default: to ``path``) and raise Interrupted naming its finished points. An Interrupted of
    a study inside the block (compare's reductions) passes through: it has written its own."""
    try:
        yield
    except Interrupted:
        raise
    except KeyboardInterrupt:
        results["interrupted"] = True
        if save is not None:
            save()
        else:
            write_json(path, results)
        n = len(results.get("points", []))
        raise Interrupted(f"{n} finished point{'s' * (n != 1)} written to {path}; "
                          "the next run resumes from them") from None


class PointCache:
    """Finished solves of a study on disk: DIR/points/<key>.json and .npz."""

    def __init__(self, directory):
        self.dir = Path(directory) / "points"

    def get(self, key):
        """The cached record of ``key``, None when it is missing or unreadable."""
        try:
            return json.loads((self.dir / f"{key}.json").read_text())
        except (OSError, json.JSONDecodeError):
            return None

    def put(self, key, record, arrays=None):
        if arrays is not None:
            write_npz(self.dir / f"{key}.npz", arrays)
            record = dict(record, arrays=f"points/{key}.npz")
        write_json(self.dir / f"{key}.json", record)
        return record
