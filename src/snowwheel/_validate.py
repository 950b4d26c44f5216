"""Small range checks shared by the value objects; each raises InputError naming the field."""
from __future__ import annotations

import math

from .errors import InputError


def check_range(field: str, value: float, lo: float | None = None, hi: float | None = None, *,
                lo_open: bool = False, hi_open: bool = False, unit: str = "", source: str | None = None) -> float:
    """Return ``value`` as float if lo <= value <= hi (open ends where asked), else raise InputError."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(field, value, "a number", source) from None
    finite = math.isfinite(v)
    if (finite and (lo is None or not (v < lo or (lo_open and v == lo)))
            and (hi is None or not (v > hi or (hi_open and v == hi)))):
        return v  # (the message below is only built for a value out of range: solve_pass checks 7 values)
    lo_s = "-inf" if lo is None else f"{lo:g}"
    hi_s = "inf" if hi is None else f"{hi:g}"
    rng = f"{'(' if lo_open or lo is None else '['}{lo_s}, {hi_s}{')' if hi_open or hi is None else ']'}"
    if unit:
        rng += f" {unit}"
    shown = value if type(value) in (int, float) else v
    if not finite:   # the message shows a Python number, never a NumPy repr
        raise InputError(field, shown, "a finite number in " + rng, source)
    raise InputError(field, shown, rng, source)
