"""Undercarriage (belly) drag where the snow between the ruts stands higher than the belly (docs/machines.md,
"Undercarriage drag").

Where the wheels leave s_sf of snow under them, the belly runs at g + s_sf above the ground (g the machine's
ground clearance) and the snow between the ruts, of the initial depth h, stands d = h - s_sf - g above it. The
belly compresses that snow by d as it passes: the snow's own compression law of the towed model (Eq. 39, the
pack of initial length s_coi = h compressed by s_co),

    p(s_co) = -p_w ln(1 - s_co / (A h)),

and the work per unit travel is the drag

    D = B * integral_0^d p ds = B p_w [ (A h - d) ln(1 - d / (A h)) + d ],

B the belly's width. It carries p(d) B L of the machine's weight (L the belly's length): where that reaches
the weight the machine is high-centred (the snow carries it; A h <= d: the snow is compressed to its limit
under the belly). This is the compaction work of the model's own snow law applied to a flat belly, not a
published relation: Richmond (1995, CRREL Report 95-7, p. 12 and Table 6) estimated 734 and 770 N on the CRREL
Instrumented Vehicle's undercarriage in 32-34 cm of 160 kg/m3 snow (tests 0125h, 0125i, vehicle sinkage about
28 cm), and says that undercarriage drag "will be the primary cause of immobilization on level surfaces";
tests/machines/test_undercarriage.py compares the light-4x4 with those two values (a check, not a fit).
Snow pushed sideways or ahead of the belly (ploughing) and the belly's load taken off the wheels are not
modelled.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

SOURCE = ("belly drag: compaction work of the snow between the ruts by Eq. 39 (docs/machines.md); checked against "
          "the CIV's 734 and 770 N (Richmond 1995, CRREL Report 95-7, p. 12, tests 0125h and 0125i)")


@dataclass(frozen=True, kw_only=True)
class BellyDrag:
    """The belly in the snow (SI)."""

    snow_above_belly: float
    """d, m (0 where the belly clears the snow)."""
    drag: float
    """D, N (infinite where high-centred)."""
    pressure: float
    """p(d) under the belly, Pa."""
    support: float
    """p(d) B L, the weight the snow carries under the belly, N."""
    high_centred: bool
    """The snow under the belly carries the machine's weight (or is compressed to its limit)."""


def belly_drag(*, snow, depth: float, snow_above_belly: float, width: float, length: float,
               weight: float) -> BellyDrag:
    """Belly drag D = B p_w [(A h - d) ln(1 - d/(A h)) + d] (Eq. 39's compression work, this module), N."""
    d = max(0.0, float(snow_above_belly))
    if d == 0.0 or not depth > 0.0:
        return BellyDrag(snow_above_belly=0.0, drag=0.0, pressure=0.0, support=0.0, high_centred=False)
    p_w, ratio = snow.pressure_sinkage.kernel_params()
    c = ratio * depth
    if d >= c:
        return BellyDrag(snow_above_belly=d, drag=math.inf, pressure=math.inf, support=math.inf, high_centred=True)
    pressure = -p_w * math.log1p(-d / c)
    work = p_w * ((c - d) * math.log1p(-d / c) + d)
    support = pressure * width * length
    return BellyDrag(snow_above_belly=d, drag=width * work, pressure=pressure, support=support,
                     high_centred=support >= weight)
