"""The model beside a reduced rig run, pass by pass, as Tables 14-15 set it beside the test axle
(``snowwheel rig compare``). Model error, % = 100 (model - measured) / measured (Tables 14, 15)."""
from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import InputError
from ..passes.run import PassesResult, solve_passes

QUANTITIES = (("slip", "slip", "-", 1.0), ("final_length", "final length s_sf", "mm", 1e3),
              ("sinkage", "sinkage", "mm", 1e3),
              ("motion_resistance_coefficient", "motion resistance coefficient mu_r", "-", 1.0))
"""(RigPass field, label, unit shown, factor from SI)."""
PERCENT = ("sinkage", "motion_resistance_coefficient")
"""The quantities whose model error Tables 14-15 give in %; slip and s_sf (near zero on late passes) are
compared by their difference."""


@dataclass(frozen=True, kw_only=True)
class RigComparisonRow:
    """One measured quantity of one pass beside the model (SI)."""

    pass_number: int
    quantity: str
    measured: float
    uncertainty: float
    model: float

    @property
    def error_pct(self) -> float:
        """Model error, % (Tables 14-15); NaN where the measured value is 0 or the model has no answer."""
        if not math.isfinite(self.model) or self.measured == 0.0:
            return math.nan
        return 100.0 * (self.model - self.measured) / self.measured

    @property
    def difference(self) -> float:
        """model - measured (SI)."""
        return self.model - self.measured

    @property
    def within(self) -> bool:
        """The model inside the measurement's propagated uncertainty."""
        return math.isfinite(self.model) and abs(self.model - self.measured) <= self.uncertainty


@dataclass(frozen=True, kw_only=True)
class RigComparison:
    rows: tuple
    result: PassesResult
    depth: float
    notes: tuple = ()

    def to_dict(self) -> dict:
        from .._files import json_safe
        return json_safe({"depth_m": self.depth, "snow": self.result.snow.name, "tyre": self.result.tyre.name,
                          "load_N": self.result.load, "speed_m_s": self.result.speed, "notes": list(self.notes),
                          "rows": [{"pass": r.pass_number, "quantity": r.quantity, "measured": r.measured,
                                    "uncertainty": r.uncertainty, "model": r.model, "difference": r.difference,
                                    "error_pct": r.error_pct if r.quantity in PERCENT else None,
                                    "within_uncertainty": r.within} for r in self.rows]})


def model_value(p, quantity: str, depth: float) -> float:
    """The model's value of a rig quantity for pass ``p``: sinkage is z on pass 1 and the rut depth below the
    original surface (depth - s_sf) afterwards, which is what the rig measures (4.3.2)."""
    if p.regime == "immobilized":
        return math.nan
    if quantity == "sinkage":
        return p.sinkage if p.pass_number == 1 else depth - p.final_length
    return float(getattr(p, quantity))


def compare_rig(measured: list[dict], *, snow, depth=None, tyre="trelleborg-4.00-8", load=None, speed=None,
                meta: dict | None = None) -> RigComparison:
    """Solve the passes of ``measured`` (rows of a passes.csv in SI, rig.read_passes_csv) with the model and
    set each beside its measurement. ``depth`` and ``load`` default to the passes.csv header's (the initial
    depth, the wheel load); ``speed`` to the passes' mean measured speed."""
    meta = meta or {}
    if not measured:
        raise InputError("passes", 0, "at least one pass")
    depth = depth if depth is not None else meta.get("depth_m")
    if depth is None:
        raise InputError("--depth", None, "the initial snow depth (the passes.csv has no '# depth_m =' line)")
    load = load if load is not None else meta.get("wheel_load_N")
    if speed is None:
        speed = sum(r["speed"] for r in measured) / len(measured)
    n = max(int(r["pass_number"]) for r in measured)
    res = solve_passes(snow=snow, tyre=tyre, depth=depth, load=load, speed=speed, passes=n)
    by_pass = {p.pass_number: p for p in res.passes}
    rows = []
    for r in measured:
        k = int(r["pass_number"])
        p = by_pass.get(k)
        for q, _, _, _ in QUANTITIES:
            rows.append(RigComparisonRow(pass_number=k, quantity=q, measured=r[q], uncertainty=r[q + "_uncertainty"],
                                         model=math.nan if p is None else model_value(p, q, res.depth)))
    notes = ("sinkage after pass 1 is the rut depth below the original surface (4.3.2: the snow depth in the rut"
             " could not be measured)",)
    if res.immobilized:
        notes += (f"the model's wheel is immobilized: {res.reason}",)
    return RigComparison(rows=tuple(rows), result=res, depth=res.depth, notes=notes)
