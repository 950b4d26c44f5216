"""Unit conversion at the boundary: input files and the CLI may carry units ("15 cm", "1.3 kN"), the
Python API takes SI floats or pint quantities; the model is SI."""
from __future__ import annotations

import numbers
import re

from .errors import InputError

_FACTORS = {
    "length": {"m": 1.0, "cm": 0.01, "mm": 0.001, "km": 1000.0},
    "force": {"N": 1.0, "kN": 1000.0, "kgf": 9.80665},
    "speed": {"m/s": 1.0, "m_s": 1.0, "km/h": 1 / 3.6, "km_h": 1 / 3.6},
    "pressure": {"Pa": 1.0, "kPa": 1e3, "MPa": 1e6},
    "density": {"kg/m3": 1.0, "kg_m3": 1.0, "g/cm3": 1000.0, "Mg/m3": 1000.0},
    "angle": {"rad": 1.0, "deg": 3.141592653589793 / 180.0},
}
_SI = {"length": "m", "force": "N", "speed": "m/s", "pressure": "Pa", "density": "kg/m**3", "angle": "rad"}
_Q = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([A-Za-z/_0-9]*)\s*$")


def to_si(value, dimension: str, field: str, source: str | None = None) -> float:
    """A number (already SI), a string '15 cm' or a pint quantity converted to SI for ``dimension``."""
    units = _FACTORS[dimension]
    if isinstance(value, bool):
        raise InputError(field, value, f"a number or a quantity in {', '.join(units)}", source)
    if isinstance(value, numbers.Real):
        return float(value)
    if hasattr(value, "m_as") and hasattr(value, "dimensionality"):   # a pint Quantity
        try:
            return float(value.m_as(_SI[dimension]))
        except Exception:   # pint.DimensionalityError, or a non-scalar magnitude
            raise InputError(field, str(value), f"a scalar quantity of {dimension} (e.g. in {_SI[dimension]})",
                             source) from None
    if isinstance(value, str):
        m = _Q.match(value)
        if m:
            num, unit = float(m.group(1)), m.group(2) or next(iter(units))
            if unit in units:
                return num * units[unit]
        if value.strip().lower() in ("nan", "inf", "+inf", "-inf", "infinity", "-infinity"):
            return float(value)   # the range check that follows names the allowed range
    raise InputError(field, value, f"a number (SI) or a quantity with a unit in {', '.join(units)}", source)


def optional_si(value, dimension: str, field: str, source: str | None = None) -> float | None:
    """to_si, with None passed through (a default the model fills in)."""
    return None if value is None else to_si(value, dimension, field, source)


def cli_quantity(dimension: str, field: str):
    """A Typer ``parser`` for an option that takes a number in SI or a quantity string ('15 cm')."""
    def parse(text):
        return to_si(text, dimension, field)
    parse.__name__ = dimension
    return parse


def suffixed(table: dict, base: str, dimension: str, source: str | None = None):
    """Value of ``base`` from keys like base, base_m, base_cm (unit suffix), converted to SI; None if absent."""
    found = None
    for key, val in table.items():
        if key == base:
            found = (key, to_si(val, dimension, key, source))
        elif key.startswith(base + "_"):
            unit = key[len(base) + 1:]
            units = _FACTORS[dimension]
            if unit not in units:
                raise InputError(key, val, f"a unit suffix in {', '.join(units)}", source)
            if isinstance(val, bool) or not isinstance(val, (int, float)):
                raise InputError(key, val, f"a number in {unit}", source)
            found = (key, float(val) * units[unit])
    return None if found is None else found[1]


_UREG = None


def pint_registry():
    """The one pint UnitRegistry of the package (created on first use)."""
    global _UREG
    if _UREG is None:
        import pint
        _UREG = pint.UnitRegistry()
    return _UREG


def unit_factor(unit: str, si_unit: str, field: str, source: str | None = None) -> float:
    """Factor from ``unit`` (a pint unit string: 'mm', 'kN', 's', 'Hz') to ``si_unit``; InputError naming
    ``field`` where pint does not know the unit or its dimension is not that of ``si_unit``."""
    import pint
    ureg = pint_registry()
    text = unit.strip()
    try:
        q = ureg.Quantity(1.0, text) if text else ureg.Quantity(1.0)
        return float(q.to(si_unit).magnitude)
    except (pint.errors.PintError, ValueError, AttributeError, TypeError, AssertionError):
        dim = str(ureg.Quantity(1.0, si_unit).dimensionality)
        raise InputError(field, unit, f"a unit of {dim} (e.g. {si_unit})", source) from None
