"""Quadrature segments, their maps and the arc lengths of the compression region (Eq. 28).

arc_length integrates the cycloid speed of Eq. 28 (s_co) with a fixed Gauss-Legendre rule and hermite_arc
interpolates s_co between scan nodes for the root refinements; slowest_point finds where the deforming cycloid
(Eq. 11-13) is slowest, whose narrow dip gets segments of its own (N_SLOW_SCAN, SLOW_SHARP, SLOW_SPAN), and
segment_nodes places a rule's nodes on one segment: linearly, in a sinh map about the slowest point, or in a
quadratic map at a square-root onset of the width b_co (Eq. 26, 45-48; docs/model.md "Quadrature").
"""
from __future__ import annotations

import math

from .._jit import leaf_kernel
from .state import fast_state
from .tolerances import ANGLE_TOL

N_SLOW_SCAN = 16   # scan intervals for the cycloid's slowest point in the compression region
SLOW_SHARP = 0.5   # ... which gets its own segments where its dip is narrower than this share of the region
SLOW_SPAN = 16.0   # ... reaching this many dip half-widths either side, integrated in the sinh map


@leaf_kernel
def arc_length(t0, t1, slip, prm, geo, gx, gw):
    """Eq. 28 integral of the cycloid speed from t0 to t1 (Gauss-Legendre), m."""
    hw = 0.5 * (t1 - t0)
    mid = 0.5 * (t1 + t0)
    s = 0.0
    for j in range(gx.shape[0]):
        s += gw[j] * fast_state(mid + hw * gx[j], slip, prm, geo)[1]
    return s * hw


@leaf_kernel
def hermite_arc(x, a, b, s_a, s_b, v_a, v_b):
    """s_co at x in [a, b] from s_co and ds/dtheta at a and b (cubic Hermite; ~1e-8 relative between scan
    nodes), m: the refinements only locate roots with it, the quadrature integrates the speed itself."""
    h = b - a
    t = (x - a) / h
    t2 = t * t
    t3 = t2 * t
    return ((2.0 * t3 - 3.0 * t2 + 1.0) * s_a + (t3 - 2.0 * t2 + t) * h * v_a + (3.0 * t2 - 2.0 * t3) * s_b
            + (t3 - t2) * h * v_b)


@leaf_kernel
def segment_nodes(a, b, t_slow, d_slow, onset, gx, th, jac):
    """Nodes th and weights' factors jac (dtheta per unit of the rule's [-1, 1]) of the rule gx on [a, b]:
    linear; where the segment lies within SLOW_SPAN dip half-widths d_slow of the slowest point t_slow (not
    across it: it is a breakpoint where it lies inside the region) in the map theta = t_slow + d sinh(u),
    which moves the singularities at t_slow +- i d to u = +- i pi/2;
    where it starts (onset -1) or ends (onset 1) at a square-root onset, in theta = onset point + L t^2,
    which makes sqrt(theta - onset point) smooth."""
    n = gx.shape[0]
    if onset != 0:
        # theta increases with the rule's x (the cumulative s_co runs from a): t = (1 +- x)/2 from the onset
        span = b - a
        for j in range(n):
            t = 0.5 * (1.0 - onset * gx[j])
            th[j] = a + span * t * t if onset < 0 else b - span * t * t
            jac[j] = span * t  # |dtheta/dx| = 2 L t |dt/dx|, |dt/dx| = 1/2
        return
    if (t_slow > 0.0 and not a < t_slow < b
            and max(abs(a - t_slow), abs(b - t_slow)) <= SLOW_SPAN * d_slow * (1.0 + 1e-12)):
        u_a = math.asinh((a - t_slow) / d_slow)
        u_b = math.asinh((b - t_slow) / d_slow)
        hu = 0.5 * (u_b - u_a)
        mu = 0.5 * (u_b + u_a)
        for j in range(n):
            u = mu + hu * gx[j]
            th[j] = t_slow + d_slow * math.sinh(u)
            jac[j] = hu * d_slow * math.cosh(u)
        return
    hw = 0.5 * (b - a)
    mid = 0.5 * (b + a)
    for j in range(n):
        th[j] = mid + hw * gx[j]
        jac[j] = hw


@leaf_kernel
def slowest_point(t0, t1, slip, prm, geo):
    """The cycloid's slowest point near (t0, t1) and the half-width of its dip: (theta_0, d); theta_0 = -1
    where ds/dtheta has no minimum there.

    Near a skidding wheel's slowest point (0.25-0.28 rad past 2 pi) ds/dtheta ~ sqrt(v0^2 + c^2
    (theta - theta_0)^2): the direction alpha of Eq. 13 turns within d = v0/c, so the integrands have
    complex singularities at theta_0 +- i d that a fixed rule over a wider segment cannot resolve. The
    square of the speed is a parabola there: scan, then three parabola steps on it. Where the scan's
    minimum is at an end (a strong skid's dip lies at or just past theta_max, the speed near 0 there)
    theta_0 is the vertex of one-sided parabolas at that end, and outside [t0, t1] d is at least the
    distance from theta_0 to the end (the map's scale: the singularities lie no nearer); -1 where the
    vertex is more than two scan intervals away.
    """
    if not t1 > t0:
        return -1.0, 0.0
    h = (t1 - t0) / N_SLOW_SCAN
    best = -1
    v_best = math.inf
    for k in range(N_SLOW_SCAN + 1):
        x = t0 + k * h
        x = min(max(x, geo[0] + ANGLE_TOL), geo[1] - ANGLE_TOL)
        v = fast_state(x, slip, prm, geo)[1]
        if v < v_best:
            v_best = v
            best = k
    if best == 0 or best == N_SLOW_SCAN:
        # the dip at or past an end: one-sided parabolas in (ds/dtheta)^2 at that end, on nodes inside
        side = 1.0 if best == N_SLOW_SCAN else -1.0  # the end's outward direction
        x_e = min(max(t1 if best == N_SLOW_SCAN else t0, geo[0] + ANGLE_TOL), geo[1] - ANGLE_TOL)
        step = h
        shift = 0.0
        q = 0.0
        v_min2 = 0.0
        for _ in range(3):
            v_e = fast_state(x_e, slip, prm, geo)[1] ** 2
            v_1 = fast_state(x_e - side * step, slip, prm, geo)[1] ** 2
            v_2 = fast_state(x_e - 2.0 * side * step, slip, prm, geo)[1] ** 2
            q = (v_e - 2.0 * v_1 + v_2) / (2.0 * step * step)
            if not q > 0.0:
                return -1.0, 0.0
            g = side * (3.0 * v_e - 4.0 * v_1 + v_2) / (2.0 * step)  # d(ds/dtheta)^2/dtheta at x_e
            shift = -g / (2.0 * q)
            if abs(shift) > 2.0 * h:
                return -1.0, 0.0
            v_min2 = v_e - q * shift * shift
            step *= 0.125
        x0 = x_e + shift
        d = math.sqrt(max(v_min2, 0.0) / q)
        if t0 < x0 < t1:
            return x0, max(d, 1e-12 * h)
        # outside: the singularities (x0 +- i d, or x0 itself at a cusp) lie at least |x0 - x_e| away
        return x0, max(d, abs(x0 - x_e))
    x0 = t0 + best * h
    step = h
    q = 0.0
    for _ in range(3):
        vm = fast_state(x0 - step, slip, prm, geo)[1] ** 2
        v0 = fast_state(x0, slip, prm, geo)[1] ** 2
        vp = fast_state(x0 + step, slip, prm, geo)[1] ** 2
        q = (vp - 2.0 * v0 + vm) / (2.0 * step * step)  # (ds/dtheta)^2 ~ v_min^2 + q (theta - theta_0)^2
        if not q > 0.0:
            return -1.0, 0.0
        shift = -(vp - vm) / (4.0 * q * step)
        if abs(shift) > step:
            shift = step if shift > 0.0 else -step
        x0 += shift
        step *= 0.125
    if not t0 < x0 < t1:
        return -1.0, 0.0
    v_min2 = fast_state(x0, slip, prm, geo)[1] ** 2
    return x0, math.sqrt(v_min2 / q)
