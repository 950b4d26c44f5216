"""The fitted snow parameters that carry a standard error, and a snow with some of them replaced (Tables 8, 10,
11, 12; an estimated snow's from docs/snow-estimate.md): what ``sensitivity.uncertainty.monte_carlo`` and
``machines.uncertainty.drive_samples`` draw. No terminal or figure library here (machines may use it)."""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from ..errors import InputError
from ..materials.friction import ExponentialFriction
from ..materials.pressure_sinkage import WongCycloidalPressure
from ..materials.shear import PiecewiseShear


@dataclass(frozen=True)
class UncertainInput:
    """One fitted parameter with its asymptotic standard error (SI)."""

    name: str
    value: float
    se: float
    source: str


def uncertain_inputs(snow) -> list[UncertainInput]:
    """The snow's parameters that carry an asymptotic standard error (Tables 8, 10, 11, 12)."""
    out: list[UncertainInput] = []
    est = "snow estimate (docs/snow-estimate.md)" if "estimate" in snow.provenance else None
    ps = snow.pressure_sinkage
    for key, vals in (("p_w", ps.p_w), ("z_w", ps.z_w)):
        ses = snow.provenance.get(f"{key}_se")
        if ses:
            for k, (v, se) in enumerate(zip(vals, ses)):
                out.append(UncertainInput(f"{key}[{k}]", float(v), float(se), est or "Table 8"))
    for k, piece in enumerate(snow.shear.pieces):
        for f in ("cohesion", "phi", "b", "c"):
            se = getattr(piece, f"{f}_se", None)
            if se is not None and hasattr(piece, f):
                out.append(UncertainInput(f"shear[{k}].{f}", float(getattr(piece, f)), float(se),
                                          est or "Table 10"))
    fr = snow.friction
    if isinstance(fr, ExponentialFriction):
        for f in ("a_mu", "b_mu"):
            se = getattr(fr, f"{f}_se")
            if se is not None:
                out.append(UncertainInput(f"friction.{f}", float(getattr(fr, f)), float(se), est or "Table 11"))
    for f in ("a_f", "b_f", "k_f", "n_f"):
        se = getattr(snow.flow, f"{f}_se")
        if se is not None:
            out.append(UncertainInput(f"flow.{f}", float(getattr(snow.flow, f)), float(se), "Table 12"))
    return out


def apply_inputs(snow, values: dict[str, float]):
    """A new SnowType with the named parameters replaced (raises InputError where a value is invalid)."""
    ps = snow.pressure_sinkage
    p_w, z_w = list(ps.p_w), list(ps.z_w)
    pieces = list(snow.shear.pieces)
    friction, flow = snow.friction, snow.flow
    piece_changes: dict[int, dict[str, float]] = {}
    fr_changes, flow_changes = {}, {}
    for name, v in values.items():
        if name.startswith("p_w["):
            p_w[int(name[4])] = v
        elif name.startswith("z_w["):
            z_w[int(name[4])] = v
        elif name.startswith("shear["):
            k, f = name[6:].split("].")
            piece_changes.setdefault(int(k), {})[f] = v
        elif name.startswith("friction."):
            fr_changes[name[9:]] = v
        elif name.startswith("flow."):
            flow_changes[name[5:]] = v
        else:
            raise InputError("uncertain input", name, "a name from uncertain_inputs()")
    for k, ch in piece_changes.items():
        pieces[k] = dataclasses.replace(pieces[k], **ch)
    new_ps = WongCycloidalPressure(plate_radii=ps.plate_radii, p_w=tuple(p_w), z_w=tuple(z_w),
                                   test_depth=ps.test_depth, delta_r_p=ps.delta_r_p)
    shear = PiecewiseShear(p_min=snow.shear.p_min, pieces=tuple(pieces))
    if fr_changes:
        friction = dataclasses.replace(friction, **fr_changes)
    if flow_changes:
        flow = dataclasses.replace(flow, **flow_changes)
    return snow.replace(pressure_sinkage=new_ps, shear=shear, friction=friction, flow=flow)
