"""Where the compression region starts and where the tread's shear fails: theta_cs (Eq. 26), the
delta = pi/2 crossings of Eq. 47 and theta_tau (Eq. 44), breakpoints of the integrals of Eq. 55-57 / 62-64.

compression_start_angle finds theta_cs where delta (Eq. 14) first enters Eq. 26's window (angle_function,
refine_angle); delta_crossings scans for delta = pi/2, where Eq. 47's 2 pi region switches (the adaptive
reference's scan: the kernel finds them in forces.switches.scan_switches); shear_limit_angle finds theta_tau,
the first failure of Eq. 44 after the pressure has built up, refined to KINK_TOL (refine_shear_limit,
scan_shear_root), and leaves its scan rows over [theta_cs, theta_max] (N_DETECT panels of the 8-point rule,
N_SCAN_COLUMNS values a row) for forces.switches to place the width switches.
"""
from __future__ import annotations

import math

import numpy as np

from .._jit import kernel, leaf_kernel
from .layout import P_AMU, P_FIRST, P_SCOP
from .local_pressure import pressure_fast, pressure_fast_at, shear_residual_fast
from .roots import falsi_point, falsi_start, falsi_update
from .segments import arc_length, hermite_arc
from .state import HALF_PI, delta_at, fast_state
from .tolerances import ANGLE_TOL, DQ, DW, DX, KINK_TOL

N_SCAN = 24        # scan points for theta_cs, the delta = pi/2 crossings and the width switches
HERMITE_SHIFT = 1e-6  # rad, bound on the shift of a root located with hermite_arc (measured: < 2e-7)
N_DETECT = 6       # panels over [theta_cs, theta_max] for locating theta_tau (and scanning the width switches)
N_SCAN_COLUMNS = 9  # theta, s_co, p, sin delta, cos delta, r_R, z_iR, cos theta, ds/dtheta


@leaf_kernel
def angle_function(kind, theta, slip, prm, geo):
    """delta(theta) minus a threshold: kind 0: pi/2 - atan(mu_p0), 1: pi/2, 2: pi/2 + atan(mu_p0), rad.

    Eq. 26 holds (sin delta sqrt(1 + mu_p0^2) >= 1) exactly where delta lies between thresholds 0 and 2;
    kind 1 is the 2 pi-region switch of Eq. 47.
    """
    delta = delta_at(theta, slip, prm, geo)
    w = math.atan(prm[P_AMU])
    if kind == 0:
        return delta - (HALF_PI - w)
    if kind == 2:
        return delta - (HALF_PI + w)
    return delta - HALF_PI


@leaf_kernel
def refine_angle(kind, lo, hi, flo, fhi, slip, prm, geo, tol):
    """Root of angle_function in [lo, hi] (signs differ) by the Illinois regula falsi, rad."""
    st = falsi_start(lo, hi, flo, fhi)
    x = falsi_point(st)
    for _ in range(60):
        x = falsi_point(st)
        if st[1] - st[0] < tol:
            break
        fx = angle_function(kind, x, slip, prm, geo)
        if abs(fx) < 1e-15 or abs(fx) * (st[1] - st[0]) < tol * abs(st[3] - st[2]):
            break  # (or the bracket's secant puts the root within tol of x)
        st = falsi_update(st, x, fx)
    return x


@leaf_kernel
def compression_start_angle(slip, prm, geo):
    """theta_cs (Eq. 26): where delta first enters [pi/2 - atan mu_p0, pi/2 + atan mu_p0]; theta_e if inside at
    entry, theta_max if never. Crossings of either edge are located, so a narrow window is not stepped over.
    """
    te = geo[0]
    tm = geo[1]
    lo_a = angle_function(0, te, slip, prm, geo)
    hi_a = angle_function(2, te, slip, prm, geo)
    if lo_a >= 0.0 and hi_a <= 0.0:
        return te
    kind = 0 if lo_a < 0.0 else 2  # below the window: watch the lower edge, above it: the upper edge
    fa = lo_a if kind == 0 else hi_a
    h = (tm - te) / N_SCAN
    a = te
    for k in range(1, N_SCAN + 1):
        b = te + k * h
        fb = angle_function(kind, b, slip, prm, geo)
        if (fb >= 0.0) != (fa >= 0.0):
            return refine_angle(kind, a, b, fa, fb, slip, prm, geo, ANGLE_TOL)
        a = b
        fa = fb
    return tm


@leaf_kernel
def delta_crossings(t0, t1, slip, prm, geo, out):
    """Angles in (t0, t1) where delta crosses pi/2 (the 2 pi-region width switch of Eq. 47); returns their count."""
    n = 0
    h = (t1 - t0) / N_SCAN
    a = t0
    fa = angle_function(1, a, slip, prm, geo)
    for k in range(1, N_SCAN + 1):
        b = t0 + k * h
        fb = angle_function(1, b, slip, prm, geo)
        if (fa < 0.0) != (fb < 0.0) and n < out.shape[0]:
            out[n] = refine_angle(1, a, b, fa, fb, slip, prm, geo, KINK_TOL)
            n += 1
        a = b
        fa = fb
    return n


@kernel
def shear_limit_angle(theta_cs, slip, prm, geo, table, rx, rw, scan):
    """theta_tau of Eq. 44 and s_co there: the first failure after the pressure has built up (docs/model.md C3).

    Returns (theta_tau, s_co(theta_tau), n): the n scan rows (theta, s_co, p, sin delta, cos delta, r_R, z_iR,
    cos theta, ds/dtheta) of theta_cs, the 8-point nodes of N_DETECT panels over [theta_cs, theta_max] and
    theta_max, with p = -1 from theta_tau on (held at p(theta_tau)) and s_co up to the first node past
    theta_tau; scan_switches finds the width switches from them.
    On later passes (constant width b_coc) the scan stops at theta_tau's panel.
    """
    tm = geo[1]
    gx = DX  # the 8-point detection rule
    gw = DW
    gq = DQ
    n = gx.shape[0]
    h = (tm - theta_cs) / N_DETECT
    s_start = prm[P_SCOP]
    built = False
    found = False
    t_tau = tm
    s_tau = s_start
    spd = np.empty(n)
    cal = np.empty(n)
    prev_t = theta_cs
    prev_s = s_start
    prev_g = 0.0
    have_prev = False
    full = prm[P_FIRST] > 0.5  # only the first pass's width switches need the rows past theta_tau
    # the end rows take the state just inside the contact circle (at its ends r_R has a kink, Eq. 9)
    st0 = fast_state(max(theta_cs, geo[0] + ANGLE_TOL), slip, prm, geo)
    _scan_row(scan, 0, theta_cs, s_start, pressure_fast(st0[2], st0[8], s_start, prm, geo), st0)
    ns = 1
    for k in range(N_DETECT):
        if found and not full:
            return t_tau, s_tau, ns
        a = theta_cs + k * h
        hw = 0.5 * h
        mid = a + hw
        for j in range(n):
            st = fast_state(mid + hw * gx[j], slip, prm, geo)
            spd[j] = st[1]
            cal[j] = st[2]
            _scan_row(scan, ns + j, mid + hw * gx[j], 0.0, -1.0, st)
        for j in range(n):
            if found:
                break
            t = scan[ns + j, 0]
            s = s_start
            for m in range(n):
                s += hw * gq[j, m] * spd[m]
            p = pressure_fast(cal[j], scan[ns + j, 6], s, prm, geo)
            g = shear_residual_fast(p, scan[ns + j, 3], scan[ns + j, 4], table)
            if g > 0.0:
                built = True
            elif built and have_prev and prev_g > 0.0:
                # refine between prev_t (g > 0) and t (g <= 0) by the Illinois regula falsi
                t_tau = refine_shear_limit(prev_t, t, prev_g, g, prev_s, s, scan[ns + j - 1, 8], spd[j], slip, prm,
                                           geo, table, rx, rw)
                s_tau = prev_s + arc_length(prev_t, t_tau, slip, prm, geo, rx, rw)
                found = True
                if t >= t_tau:  # this node is already past theta_tau (its s_co is kept for scan_switches)
                    scan[ns + j, 1] = s
                    break
            scan[ns + j, 1] = s
            scan[ns + j, 2] = p
            prev_t = t
            prev_s = s
            prev_g = g
            have_prev = True
        ns += n
        w = 0.0
        for m in range(n):
            w += gw[m] * spd[m]
        s_start += hw * w
    if not found:
        s_tau = s_start
    st1 = fast_state(tm - ANGLE_TOL, slip, prm, geo)
    _scan_row(scan, ns, tm, s_start, pressure_fast(st1[2], st1[8], s_start, prm, geo) if not found else -1.0, st1)
    return t_tau, s_tau, ns + 1


@kernel
def refine_shear_limit(a, b, ga, gb, s_a, s_b, v_a, v_b, slip, prm, geo, table, rx, rw):
    """theta_tau (Eq. 44) between scan nodes a and b (residual ga > 0 >= gb, s_co and ds/dtheta at both), rad.

    p(theta_tau) is held beyond it, so theta_tau must be exact (KINK_TOL), not only a kink's place: the
    Illinois regula falsi on the residual with s_co from hermite_arc (cheap, within ~1e-7 rad), then again
    inside +-HERMITE_SHIFT of that with hermite_arc plus its offset from the exact arc length there (one
    4-point arc: the offset changes by ~1e-12 of s_co across that window); on the whole [a, b] with the exact
    arc length if the sign change is not there. The residual jumps where tau_max is piecewise (Table 10);
    the root is then the jump.
    """
    nodes = np.empty(7)
    nodes[0] = a
    nodes[1] = b
    nodes[2] = s_a
    nodes[3] = s_b
    nodes[4] = v_a
    nodes[5] = v_b
    nodes[6] = 0.0
    x = scan_shear_root(a, b, ga, gb, nodes, True, 0.1 * HERMITE_SHIFT, slip, prm, geo, table, rx, rw)
    nodes[6] = s_a + arc_length(a, x, slip, prm, geo, rx, rw) - hermite_arc(x, a, b, s_a, s_b, v_a, v_b)
    lo = max(a, x - HERMITE_SHIFT)
    hi = min(b, x + HERMITE_SHIFT)
    g_lo = ga if lo == a else scan_shear_residual(lo, nodes, True, slip, prm, geo, table, rx, rw)
    g_hi = gb if hi == b else scan_shear_residual(hi, nodes, True, slip, prm, geo, table, rx, rw)
    if g_lo > 0.0 and g_hi <= 0.0:
        return scan_shear_root(lo, hi, g_lo, g_hi, nodes, True, KINK_TOL, slip, prm, geo, table, rx, rw)
    return scan_shear_root(a, b, ga, gb, nodes, False, KINK_TOL, slip, prm, geo, table, rx, rw)


@leaf_kernel
def scan_shear_residual(x, nodes, cheap, slip, prm, geo, table, rx, rw):
    """Eq. 44's residual at x between the scan nodes (a, b, s_co(a), s_co(b), ds/dtheta at a and b, offset):
    s_co by hermite_arc plus the offset (``cheap``) or by the 4-point arc length from a, Pa."""
    a = nodes[0]
    if cheap:
        s_x = hermite_arc(x, a, nodes[1], nodes[2], nodes[3], nodes[4], nodes[5]) + nodes[6]
    else:
        s_x = nodes[2] + arc_length(a, x, slip, prm, geo, rx, rw)
    pr, sdr, cdr = pressure_fast_at(x, s_x, slip, prm, geo)
    return shear_residual_fast(pr, sdr, cdr, table)


@leaf_kernel
def scan_shear_root(lo, hi, g_lo, g_hi, nodes, cheap, tol, slip, prm, geo, table, rx, rw):
    """The root of scan_shear_residual in [lo, hi] (signs differ) by the Illinois regula falsi, rad: to tol,
    the bracket's width or the distance to the root that the bracket's secant estimates."""
    fs = falsi_start(lo, hi, g_lo, g_hi)
    x = hi
    for _ in range(60):
        x = falsi_point(fs)
        g = scan_shear_residual(x, nodes, cheap, slip, prm, geo, table, rx, rw)
        width = fs[1] - fs[0]
        if width < tol or abs(g) * width < tol * abs(fs[3] - fs[2]) or g == 0.0:
            break
        fs = falsi_update(fs, x, g)
    return x


@leaf_kernel
def _scan_row(scan, k, theta, s_co, p, st):
    scan[k, 0] = theta
    scan[k, 1] = s_co
    scan[k, 2] = p
    scan[k, 3] = st[6]
    scan[k, 4] = st[7]
    scan[k, 5] = st[0]
    scan[k, 6] = st[8]
    scan[k, 7] = st[10]
    scan[k, 8] = st[1]
