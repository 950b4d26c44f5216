"""The steepest slope the machine climbs (docs/machines.md, "Steepest slope"): the first grade from the given one
towards +-100 % at which the spare drawbar pull (walk._walk) changes sign, bracketed by a secant on the spare pull
scaled with the wheel loads (k cos(slope)^e - m g sin(slope) - F_drawbar = 0), the first sign change found by a scan
of the sign every GRADE_SCAN, and a jump of the spare pull across zero told from a smooth balance.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from scipy.optimize import brentq

from ..errors import EquilibriumError
from .chain import _Stuck
from .machine import Machine
from .walk import SKID_SLIPS, _walk, _Walk

GRADE_TOL = 1e-4      # steepest grade (rise over run): bracketed to this
GRADE_STEPS = 12      # secant steps on grade before bisection takes the bracket over
GRADE_SCAN = 0.02     # the spare pull's sign checked at least this often in grade up to the steepest slope
JUMP_SHARE = 1e-3     # spare pulls across a GRADE_TOL bracket differing by more than this share of the weight: a jump


@dataclass(frozen=True)
class _Steepest:
    """The steepest-slope search's answer."""

    grade: float                # rise over run, -; +-1 at the search limit
    jump: tuple | None = None   # (spare pull on the given grade's side, past it), N, where it jumps across zero


def _max_grade(chain_at, m: Machine, drawbar_load: float, grade: float, w0: _Walk) -> _Steepest:
    """The first grade from the given one towards +-100 % at which the spare drawbar pull (the walk's largest
    net) changes sign: for a machine that goes, the smallest grade above the given one at which it is below
    zero (the steepest slope it climbs); for one that does not, the largest grade below it at which it is not
    (docs/machines.md). +-1 where the sign holds up to +-100 %.

    1. A bracket by the load-scaled secant: the spare pull s(g) falls with the grade resistance m g sin(slope)
       and with the wheel loads, which scale with cos(slope); each step solves k cos(slope)^e - m g sin(slope)
       - F_drawbar = 0 through the last two spare pulls, kept GRADE_TOL / 4 inside a bracket once there is
       one, until the bracket is GRADE_TOL wide (bisection after GRADE_STEPS steps).
    2. The first sign change: the sign of the spare pull is checked at the multiples of GRADE_SCAN (one grid
       for every query, so that answers from different given grades agree) between the given grade and that
       bracket; where it changes earlier, that interval is bisected to GRADE_TOL.
    3. A jump: where the spare pulls at the bracket's ends differ by more than JUMP_SHARE of the weight (a
       smooth one changes by about GRADE_TOL m g across it), the spare pull jumps across zero there; the
       answer is the bracket's end on the given grade's side (the steepest grade found climbable).
    """
    weight = m.weight
    cache = {grade: w0.spare}
    signs: dict[float, bool] = {}
    side = w0.spare >= 0.0
    end = 1.0 if side else -1.0

    def spare(g: float) -> float:
        if g not in cache:
            w = _walk(chain_at(g), operating=False)
            cache[g] = w.spare if math.isfinite(w.spare) else -weight
        return cache[g]

    def holds(g: float) -> bool:
        """The spare pull at g has the given grade's sign (a walk that stops at the first net >= 0)."""
        if g in cache:
            return (cache[g] >= 0.0) == side
        if g not in signs:
            w = _walk(chain_at(g), operating=False, sign_only=True)
            signs[g] = ((w.spare if math.isfinite(w.spare) else -weight) >= 0.0) == side
        return signs[g]

    def bisect_to(lo: float, hi: float) -> tuple[float, float]:
        """(lo, hi) with holds(lo), not holds(hi): narrowed to GRADE_TOL."""
        while abs(hi - lo) > GRADE_TOL:
            mid = 0.5 * (lo + hi)
            if holds(mid):
                lo = mid
            else:
                hi = mid
        return lo, hi

    a, b = _secant_bracket(spare, weight, drawbar_load, grade, w0.spare, side, end)
    # the first sign change between the given grade and the bracket (or the search limit)
    near = a if b is not None else end
    prev = grade
    for g in grid_between(grade, near):
        if not holds(g):
            a, b = bisect_to(prev, g)
            break
        prev = g
    if b is None:
        return _Steepest(grade=end)  # still of one sign at +-100 %: the search's end (DriveResult.to_dict flags it)
    sa, sb = spare(a), spare(b)
    if abs(sa - sb) > JUMP_SHARE * weight:
        return _Steepest(grade=a, jump=(sa, sb))
    return _Steepest(grade=_secant((a, sa), (b, sb)) if (sa >= 0.0) != (sb >= 0.0) else a)


def grid_between(g0: float, g1: float) -> list[float]:
    """The multiples of GRADE_SCAN strictly between g0 and g1, from g0 towards g1."""
    k0 = g0 / GRADE_SCAN
    if g1 > g0:
        ks = range(math.floor(k0 + 1e-9) + 1, math.ceil(g1 / GRADE_SCAN - 1e-9))
    else:
        ks = range(math.ceil(k0 - 1e-9) - 1, math.floor(g1 / GRADE_SCAN + 1e-9), -1)
    return [round(k * GRADE_SCAN, 12) for k in ks]


def _max_descent(chain_at, m: Machine) -> float:
    """The steepest descent the braked wheels hold, a positive grade: the first multiple of GRADE_SCAN below level
    at which ``held`` fails, bisected to GRADE_TOL against the grade above it; 1 where every descent to -100 %
    is held (the search limit). ``held(g)``: at the strongest braking slip of walk.SKID_SLIPS with an answer,
    the net force is negative (the wheels hold the machine back; a machine whose wheels have no answer at any
    braking slip does not slide: its walk says why it sticks)."""
    def held(g: float) -> bool:
        ch = chain_at(g)
        for s in reversed(SKID_SLIPS):
            try:
                return ch.net(s) < 0.0
            except (_Stuck, EquilibriumError):
                continue
        return True

    prev = 0.0
    for g in grid_between(0.0, -1.0) + [-1.0]:
        if not held(g):
            lo, hi = prev, g
            while abs(hi - lo) > GRADE_TOL:
                mid = 0.5 * (lo + hi)
                if held(mid):
                    lo = mid
                else:
                    hi = mid
            return -lo
        prev = g
    return 1.0


def _secant_bracket(spare, weight: float, drawbar_load: float, grade: float, s0: float, side: bool,
                    end: float) -> tuple[float, float | None]:
    """Grades (a, b) GRADE_TOL apart with the spare pull of the given grade's sign at a and not at b, by the
    load-scaled secant (_max_grade, step 1); (a, None) where the sign holds at +-100 %."""
    a = (grade, s0)   # the bracket: the nearest grade on the given grade's side of the root ...
    b = None          # ... and past it
    last = a
    g = _load_scaled_root(a, a, weight, drawbar_load, end)
    for _ in range(GRADE_STEPS):
        s = spare(g)
        pt, before = (g, s), last
        last = pt
        if (s >= 0.0) == side:
            if g == end:
                return end, None
            a = pt
        else:
            b = pt
        if b is not None and abs(b[0] - a[0]) <= GRADE_TOL:
            return a[0], b[0]
        g_new = _load_scaled_root(before, pt, weight, drawbar_load, end)
        if b is not None:
            lo, hi = min(a[0], b[0]), max(a[0], b[0])
            if not lo < g_new < hi:
                g_new = _secant(a, b)
            # each new grade GRADE_TOL / 4 inside the bracket, so that it closes
            g_new = min(max(g_new, lo + 0.25 * GRADE_TOL), hi - 0.25 * GRADE_TOL)
        elif abs(g_new - g) <= GRADE_TOL:
            # the secant settles without a bracket: step past its root to close one (a touch of zero
            # without a sign change then goes on)
            g_new = min(max(g_new + 0.5 * GRADE_TOL * end, -1.0), 1.0)
        g = g_new
    if b is None:
        if (spare(end) >= 0.0) == side:
            return end, None
        b = (end, spare(end))
    lo, hi = a[0], b[0]
    while abs(hi - lo) > GRADE_TOL:
        mid = 0.5 * (lo + hi)
        if (spare(mid) >= 0.0) == side:
            lo = mid
        else:
            hi = mid
    return lo, hi


def _secant(a: tuple, b: tuple) -> float:
    """The zero of the line through (g_a, s_a) and (g_b, s_b) (opposite signs)."""
    return a[0] - a[1] * (b[0] - a[0]) / (b[1] - a[1])


def _load_scaled_root(p1: tuple, p2: tuple, weight: float, drawbar_load: float, end: float) -> float:
    """The grade where k cos(slope)^e - W sin(slope) = F_drawbar: the wheels' pull P = s + W sin + F_drawbar
    taken to scale with a power e of their load, fitted through the spare pulls s at grades (g1, s1) and
    (g2, s2) (e = 1 through one point); ``end`` where that has no root within +-100 %."""
    def pull(p):
        phi = math.atan(p[0])
        return p[1] + weight * math.sin(phi) + drawbar_load, math.cos(phi)
    q2, c2 = pull(p2)
    e = 1.0
    if p1[0] != p2[0]:
        q1, c1 = pull(p1)
        if q1 > 0.0 and q2 > 0.0 and c1 != c2:
            e = min(max(math.log(q2 / q1) / math.log(c2 / c1), 0.0), 5.0)
    k = q2 / c2 ** e

    def h(phi):
        return k * math.cos(phi) ** e - weight * math.sin(phi) - drawbar_load
    lo, hi = -0.25 * math.pi, 0.25 * math.pi
    if (h(lo) >= 0.0) == (h(hi) >= 0.0):
        return end
    return math.tan(brentq(h, lo, hi, xtol=1e-12))
