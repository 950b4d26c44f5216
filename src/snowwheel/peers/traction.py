"""Peer drawbar pull-slip curves beside snowwheel's driven wheel (docs/traction.md, "Peers").

Value objects shared by the peers (``PeerPoint``, ``PeerCurve``) and ``peer_traction``, which computes every
peer for one case: the Bekker-Janosi wheel (bekker_janosi.py), the Wong-Reece-Janosi wheel
(wong_reece.py) and the CRREL/NRMM snow traction relations (crrel.py: not available, their equations could
not be read). None of them, and not snowwheel's driven wheel, is validated against a drawbar pull-slip
measurement in characterised snow: none was found (``PEERS_PROVENANCE``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

PEERS_PROVENANCE = (
    "Peer models evaluated for the same snow, tyre, load and depth (docs/traction.md, 'Peers'): Bekker-Janosi and "
    "Wong-Reece-Janosi rigid wheels; the CRREL/NRMM snow traction equations could not be read and are not "
    "computed. NOT validated against measurement: no published drawbar pull-slip measurement in characterised "
    "snow was found; the shear deformation modulus K is assumed")


@dataclass(frozen=True, kw_only=True)
class PeerPoint:
    """The Wong-Reece wheel at one slip (SI)."""

    slip: float
    """Slip i, -."""
    sinkage: float
    """z_0 = r (1 - cos theta_1), m."""
    entry_angle: float
    """theta_1, rad."""
    drawbar_pull: float
    """DP minus the tyre's bare-track resistance (where added), N."""
    torque: float
    """Axle torque, driving positive, N m."""
    gross_traction: float
    """T / r, N."""
    motion_resistance: float
    """Gross traction minus drawbar pull, N."""
    tractive_efficiency: float
    """DP (1 - i) r / T for i >= 0 (DP r / ((1 + i) T) for i < 0); NaN where T <= 0."""

    def to_json(self) -> dict:
        te = self.tractive_efficiency
        return {"slip": self.slip, "sinkage_m": self.sinkage, "entry_angle_rad": self.entry_angle,
                "drawbar_pull_N": self.drawbar_pull, "torque_Nm": self.torque,
                "gross_traction_N": self.gross_traction, "motion_resistance_N": self.motion_resistance,
                "tractive_efficiency": te if math.isfinite(te) else None}


@dataclass(frozen=True, kw_only=True)
class PeerCurve:
    """A peer's drawbar pull-slip curve (or the reason it has none) for one case."""

    name: str
    """Model id, e.g. 'wong-reece-janosi'."""
    label: str
    """Legend text."""
    law: str
    """Pressure-sinkage / snow set used ('wong-log', 'us', ...); '' where not applicable."""
    rows: tuple[PeerPoint, ...]
    failed: tuple[tuple[float, str], ...]
    """(slip, reason) of slips without an answer."""
    towed_slip: float
    """Slip with zero torque, -; NaN where none on the curve."""
    max_drawbar_pull: float
    """Largest drawbar pull, N; NaN where no rows."""
    max_pull_slip: float
    """Slip of that maximum, -."""
    parameters: dict = field(default_factory=dict)
    sources: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()
    available: bool = True
    """False where the model's equations could not be obtained (no rows by construction)."""

    def to_dict(self) -> dict:
        def num(v):
            return v if isinstance(v, float) and math.isfinite(v) else None
        return {"name": self.name, "label": self.label, "law": self.law, "available": self.available,
                "towed_slip": num(self.towed_slip), "max_drawbar_pull_N": num(self.max_drawbar_pull),
                "max_pull_slip": num(self.max_pull_slip), "parameters": dict(self.parameters),
                "sources": list(self.sources), "notes": list(self.notes), "rows": [r.to_json() for r in self.rows],
                "failed": [{"slip": s, "error": m} for s, m in self.failed]}


def tractive_efficiency(drawbar_pull: float, torque: float, radius: float, slip: float) -> float:
    """Drawbar power over axle power, DP v / (T omega) with v/omega = r (1 - i) (i >= 0) or r / (1 + i) (i < 0), -."""
    if torque <= 0.0:
        return math.nan
    v_over_w = radius * (1.0 - slip) if slip >= 0.0 else radius / (1.0 + slip)
    return drawbar_pull * v_over_w / torque


DEFAULT_PEERS = (("bekker-janosi", "wong-log"), ("wong-reece-janosi", "wong-log"), ("bekker-janosi", "us"),
                 ("crrel-nrmm", ""))
"""(model, law) pairs ``peer_traction`` computes by default."""


@dataclass(frozen=True, kw_only=True)
class PeerTraction:
    """Every peer's curve for one case."""

    curves: tuple[PeerCurve, ...]
    notes: tuple[str, ...] = ()

    def to_dict(self) -> dict:
        """The ``peers`` block of ``snowwheel traction --format json``."""
        return {"provenance": PEERS_PROVENANCE, "notes": list(self.notes),
                "models": [c.to_dict() for c in self.curves]}


def peer_traction(*, snow, tyre="trelleborg-4.00-8", load: float, depth: float, slips, pass_number: int = 1,
                  shear_modulus: float | None = None, peers=DEFAULT_PEERS) -> PeerTraction:
    """The peers' drawbar pull-slip curves for one case (first pass on virgin snow only)."""
    from ..materials import resolve_snow
    from .bekker_janosi import bekker_janosi_curve
    from .crrel import crrel_traction_unavailable
    from .wong_reece import ASSUMED_SHEAR_MODULUS_K, wong_reece_curve
    if pass_number != 1:
        return PeerTraction(curves=(), notes=(f"pass {pass_number}: the peers are first-pass models on virgin snow; "
                                              "none is drawn for a wheel in a rut",))
    K = ASSUMED_SHEAR_MODULUS_K if shear_modulus is None else shear_modulus
    snow = resolve_snow(snow)
    from ..errors import InputError
    curves = []
    for model, law in peers:
        if model not in ("bekker-janosi", "wong-reece-janosi", "crrel-nrmm"):
            raise InputError("peer", model, "'bekker-janosi', 'wong-reece-janosi' or 'crrel-nrmm'")
        try:
            if model == "bekker-janosi":
                curves.append(bekker_janosi_curve(snow=snow, tyre=tyre, load=load, depth=depth, slips=slips, law=law,
                                                  shear_modulus=K))
            elif model == "wong-reece-janosi":
                curves.append(wong_reece_curve(snow=snow, tyre=tyre, load=load, depth=depth, slips=slips, law=law,
                                               shear_modulus=K))
            else:
                curves.append(crrel_traction_unavailable(depth=depth, density=snow.density))
        except InputError as exc:  # a peer outside its own range of validity: no curve, the reason instead
            curves.append(peer_outside_range(model, law, str(exc)))
    return PeerTraction(curves=tuple(curves))


def peer_outside_range(model: str, law: str, reason: str) -> PeerCurve:
    """A peer that cannot be evaluated for this case (its snow parameters do not reach the tyre's size, e.g. the
    Bekker-Wong two-plate fit at a plate radius of half the tread width): no rows, the reason in the notes."""
    return PeerCurve(name=model, label=f"{model} ({law or 'n/a'}): not computed", law=law, rows=(), failed=(),
                     towed_slip=math.nan, max_drawbar_pull=math.nan, max_pull_slip=math.nan,
                     notes=(f"not computed for this case: {reason}",), available=False)
