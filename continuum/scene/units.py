"""Quantities with units in scene files, parsed by pint; a bare number means SI."""
from functools import lru_cache


@lru_cache(maxsize=1)
def registry():
    import pint
    return pint.UnitRegistry()


def to_si(value, unit):
    """Convert a TOML value to a float in the SI ``unit`` (None: dimensionless).

    Numbers are taken as SI. Strings are parsed by pint ("5 um", "4 GPa"); a string
    without a unit for a dimensional quantity is refused. Raises ValueError with a
    short reason.
    """
    if isinstance(value, bool):
        raise ValueError("expected a number, got a boolean")
    if isinstance(value, (int, float)):
        return float(value)
    if not isinstance(value, str):
        raise ValueError(f"expected a number or a quantity string, got {type(value).__name__}")
    ureg = registry()
    try:
        q = ureg.Quantity(value.strip())
    except Exception as exc:  # pint raises several unrelated types
        raise ValueError(f"cannot parse {value!r} as a quantity ({type(exc).__name__})") from None
    target = ureg.Unit(unit) if unit else ureg.dimensionless
    if q.dimensionless and unit and not ureg.Quantity(1, target).dimensionless:
        raise ValueError("missing unit")
    if q.dimensionality != ureg.Quantity(1, target).dimensionality:
        raise ValueError(f"wrong dimension ({q.dimensionality})")
    return float(f"{q.to(target).magnitude:.15g}")


def describe(unit):
    """Words for what a field takes, e.g. 'a quantity in m, like \"5 um\"'."""
    examples = {"m": '"5 um"', "Pa": '"4 GPa"', "N": '"1 mN"', "N/m": '"1.1e5 N/m"',
                "kg": '"9.2e-11 g"', "s": '"1e-5 us"', "m/s": '"1 m/s"', "kg/m^3": '"2.2 g/cm^3"',
                "rad": '"0 deg"', "1/(m*s)": '"1e-3 1/(us*um)"',
                "m/N": '"1e-6 m/N"', "1/m^2": '"1.28e5 1/mm^2"'}
    return f"a quantity in {unit} (like {examples.get(unit, unit)})" if unit else "a plain number"
