"""Where a reduction was validated against the continuum, as a test on a design-map cell.

The data file (validated.toml beside this module, or the scene's [design] validated) gives
per reduction the load range of the continuum checks it passed and the scene they were
made on. A cell counts as validated when its F_trans lies in that load range and its
number of contacts at F_trans lies in the range the same reduction gives on the
validation scene at the two ends of it: on the validation scene the two conditions are
one; elsewhere (another pitch, radius, modulus) the contact count, which sets how much
the bumps share through the substrate (docs/validation.md), keeps the map from carrying
the validation to contacts larger than the ones checked. The operating-point and range
numbers are the docs'; nothing here is tuned.
"""
from __future__ import annotations

from pathlib import Path

from dem_ref.errors import InputError

DEFAULT = Path(__file__).with_name("validated.toml")
MODELS = {"tethered": "tethered", "halfspace": "halfspace"}


def load_region(model, path=None):
    """The validated region of ``model`` ("tethered" or "halfspace"): dict with
    normal_load (lo, hi) [N], n_contacts (lo, hi), source, file; None for other models."""
    from continuum.scene import from_dict, tomllib
    from continuum.scene.units import to_si
    from continuum.studies.dem import _quasistatic
    if model not in MODELS:
        return None
    path = Path(path) if path else DEFAULT
    try:
        data = tomllib.loads(path.read_text())
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise InputError(f"[design] validated = {str(path)!r}: cannot read it ({exc})") from None
    entry = data.get(MODELS[model])
    if entry is None:
        return None
    try:
        lo, hi = (to_si(v, "N") for v in entry["normal_load"])
        scene = from_dict(dict(entry.get("scene", {}), tethers=dict(
            entry.get("scene", {}).get("tethers", {}), model=model)), name="validated")
    except (KeyError, ValueError, InputError) as exc:
        raise InputError(f"{path}: [{MODELS[model]}] needs normal_load = [lo, hi] with units and a "
                         f"scene table ({exc})") from None
    contacts = tuple(float(_quasistatic(scene).solve(f).n_contacts) for f in (lo, hi))   # period means
    return dict(model=model, normal_load=(lo, hi), n_contacts=contacts, source=entry.get("source", ""),
                file=str(path))


def validated(region, f_trans, n_contacts, in_range=True):
    """True when a cell's F_trans [N] and contacts at F_trans lie in ``region``."""
    if region is None or f_trans is None or n_contacts is None or not in_range:
        return False
    (f_lo, f_hi), (n_lo, n_hi) = region["normal_load"], region["n_contacts"]
    slack = 1e-9
    return (f_lo * (1 - slack) <= f_trans <= f_hi * (1 + slack)
            and n_lo * (1 - slack) <= n_contacts <= n_hi * (1 + slack))
