"""The slip walk (docs/machines.md): the driveline's slip raised from just below a towed wheel's skid (Table 13)
through DRIVE_SLIPS, the machine's net pull (``chain._Chain.net``) at each; the operating slip where it first
balances (Brent, or down SKID_SLIPS where it already balances at the first: downhill), an axle immobilized before
it, and the spare drawbar pull: the largest net pull up to the first immobilized slip (bounded Brent between the
grid slips).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from scipy.optimize import brentq, minimize_scalar

from ..errors import EquilibriumError
from .chain import _Chain, _message, _Stuck

# slips the driveline passes through as its torque rises from zero: from just below a towed wheel's few per
# cent of skid (Table 13) upwards; SKID_SLIPS downwards where the machine already runs at the first one (downhill)
DRIVE_SLIPS = (-0.05, -0.04, -0.03, -0.02, -0.01, 0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08, 0.1, 0.12,
               0.15, 0.2, 0.25, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9)
SKID_SLIPS = (-0.05, -0.07, -0.1, -0.15, -0.2, -0.3)
SLIP_TOL = 1e-6       # operating slip to this (Brent's xtol)
SPARE_XATOL = 1e-4    # slip of the largest pull to this (bounded Brent; the pull is flat there)


@dataclass
class _Walk:
    """What raising the driveline's torque from zero finds: the operating slip, or where it sticks."""

    slip: float = math.nan          # operating slip (net = 0)
    spare: float = -math.inf        # largest net reached (beyond the operating slip where there is one), N
    spare_slip: float = math.nan
    stuck: str = ""                 # reason where an axle is immobilized before the forces balance
    stuck_slip: float = math.nan
    failed: tuple = ()              # slips without a converged answer
    last_error: str = ""            # the last of their errors
    slides: str = ""                # no braking balance (downhill): why, where the skid search ended without one


def _walk(ch: _Chain, operating: bool = True, sign_only: bool = False) -> _Walk:
    """Raise the slip from DRIVE_SLIPS[0]: the first slip where net >= 0 (refined by Brent where ``operating``)
    is the operating slip; an immobilized axle before it sticks the machine; past it, the largest net up to
    the first immobilized slip is the spare drawbar pull (refined by bounded Brent between grid slips).
    ``sign_only``: stop at the first slip where net >= 0 (the spare pull is then that net, not its largest)."""
    w = _Walk()
    failed = []
    prev = None  # (slip, net) with net < 0
    seen = []    # (slip, net) reachable
    for s in DRIVE_SLIPS:
        try:
            n = ch.net(s)
        except EquilibriumError as exc:
            if exc.kind != "not_converged":
                raise
            failed.append(s)
            w.last_error = _message(exc)
            continue
        except _Stuck as exc:
            if math.isnan(w.slip):
                w.stuck, w.stuck_slip = str(exc), s
            break
        seen.append((s, n))
        if sign_only and n >= 0.0:
            w.slip, w.spare, w.spare_slip, w.failed = s, n, s, tuple(failed)
            return w
        if math.isnan(w.slip) and n >= 0.0:
            if not operating:
                w.slip = s  # (the spare pull is all a grade search needs)
            elif prev is None:
                w.slip, w.slides = _skid_root(ch, s, n)
                if w.slides:
                    break
            else:
                w.slip = _root(ch, prev[0], s, prev[1], n)
        if n < 0.0:
            prev = (s, n)
    w.failed = tuple(failed)
    if not seen:
        return w
    k = max(range(len(seen)), key=lambda j: seen[j][1])
    w.spare, w.spare_slip = seen[k][1], seen[k][0]
    lo = seen[k - 1][0] if k > 0 else seen[k][0]
    hi = seen[k + 1][0] if k + 1 < len(seen) else seen[k][0]
    if hi > lo:
        def neg(i):
            try:
                return -ch.net(float(i))
            except (_Stuck, EquilibriumError):
                return ch.m.weight * 1e3  # no answer: far worse than any reachable pull (finite for the search)
        m = minimize_scalar(neg, bounds=(lo, hi), method="bounded", options={"xatol": SPARE_XATOL})
        if -m.fun > w.spare:
            w.spare, w.spare_slip = float(-m.fun), float(m.x)
    return w


class _NoNet(Exception):
    """A slip inside a root's bracket without a net pull (an axle immobilized, a numerical failure)."""


def _root(ch: _Chain, lo: float, hi: float, f_lo: float, f_hi: float) -> float:
    """The slip in [lo, hi] (net(lo) < 0 <= net(hi)) where net = 0, by Brent to SLIP_TOL; where a slip inside
    has no answer, by bisection of the bracket left, such a slip counting as short of balance."""
    br = [lo, hi]

    def f(i: float) -> float:
        try:
            v = ch.net(float(i))
        except (_Stuck, EquilibriumError):
            raise _NoNet from None
        br[0 if v < 0.0 else 1] = float(i)
        return v

    try:
        return float(brentq(f, lo, hi, xtol=SLIP_TOL))
    except _NoNet:
        lo, hi = br
    while hi - lo > SLIP_TOL:
        mid = 0.5 * (lo + hi)
        try:
            ok = ch.net(mid) >= 0.0
        except (_Stuck, EquilibriumError):
            ok = False
        if ok:
            hi = mid
        else:
            lo = mid
    return hi


def _skid_root(ch: _Chain, s0: float, n0: float) -> tuple[float, str]:
    """Where the machine balances already at the first drive slip (downhill): the slip below it, down
    SKID_SLIPS, where net turns negative, refined: (slip, ""). Where the search ends without a balance, at the
    strongest braking slip SKID_SLIPS[-1] or at a slip without an answer, (NaN, why): no braking balance, the
    machine slides (issue 26: never the last slip as if balanced)."""
    hi, f_hi = s0, n0
    for s in SKID_SLIPS[1:]:
        try:
            n = ch.net(s)
        except (_Stuck, EquilibriumError) as exc:
            return math.nan, (f"no braking balance: at slip {hi:.3g} {_force(f_hi)} of downhill force is left "
                              f"unbalanced and slip {s:.3g} has no answer ({exc})")
        if n < 0.0:
            return _root(ch, s, hi, n, f_hi), ""
        hi, f_hi = s, n
    return math.nan, (f"no braking balance: the machine slides: at slip {hi:.3g}, the strongest braking searched, "
                      f"{_force(f_hi)} of downhill force is left unbalanced")


def _force(f: float) -> str:
    return f"{f:,.0f} N".replace(",", " ")
