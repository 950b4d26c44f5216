"""Resultant forces and torque on the wheel at a given entry angle and slip (Eq. 55-57, 62-64).

The kernel ``evaluate`` strings the equation functions of tyre/, kinematics/, contact/ and
forces/ together: contact geometry, compression start (Eq. 26), the compressed length along
the cycloid (Eq. 28) and the shear limit (Eq. 44), then integrates with fixed Gauss-Legendre
rules split at the integrands' breakpoints (theta_cs, theta_tau, 2 pi and where delta crosses
pi/2, where the width rule of Eq. 47 switches).
"""
from __future__ import annotations

import math

import numpy as np

from .._jit import kernel, leaf_kernel
from ..contact.width import (compressive_width, friction_width, friction_width_closed, friction_width_limited,
                             immersed_width, width_2pi_limit, width_2pi_region)
from ..kinematics.cycloid import advance_per_radian
from ..tyre.geometry import deformed_a_axis, deformed_b_axis
from .breakpoints import N_DETECT, N_SCAN_COLUMNS, compression_start_angle, refine_angle, shear_limit_angle
from .compression import friction_coefficient_at, pressure_normal, shear_strength
from .flow_region import flow_resistance_force, flow_shear_force_y, flow_shear_force_z, flow_shear_torque, flow_torque
from .layout import (N_GEO, N_OUT, O_AF, O_FF, O_FR0, O_FTY, O_FTZ, O_FY, O_FYC, O_FZ, O_FZC, O_PTAU, O_SCOTAU, O_T,
                     O_TC, O_TF, O_THCS, O_THMAX, O_THTAU, O_TR0, O_TT, O_Z, P_A, P_AMU, P_B, P_B2PI, P_BCOC, P_BMU,
                     P_CFT, P_FIRST, P_FR0, P_KRES, P_KSH, P_LUG, P_PDA, P_PDB, P_PF, P_R, P_R0, P_RD, P_RDL, P_SC,
                     P_SCOP, P_TLIM, P_TSHEAR)
from .local_pressure import bounded_components, held_ratio, pressure_fast, pressure_fast_at, tread_shear_ratio
from .roots import _sort_small, falsi_point, falsi_start, falsi_update
from .segments import SLOW_SHARP, SLOW_SPAN, arc_length, hermite_arc, segment_nodes, slowest_point
from .state import HALF_PI, TWO_PI, contact_geometry, fast_state
from .tolerances import ANGLE_TOL, DW, DX, KINK_TOL, RW, RX

N_SCAN_WIDTH = 12  # scan points for the width switches (isolated kinks)
WIDTH_TOL = 1e-7   # rad, for the width switches: a kink misplaced by 1e-7 rad costs ~1e-14
MAX_SWITCHES = 8   # delta = pi/2 crossings, and width switches with b_mu roots, kept per evaluation
N_FLOW_SCAN = 8    # scan intervals over the flow sector for the jumps of its shear integrands


@leaf_kernel
def grip_residual(p, sin_delta, prm):
    """Eq. 24's condition at the tread's centre, sin(delta) sqrt(1 + mu(p_n)^2) - 1: where it turns negative
    b_mu of Eq. 45 falls to 0 like a square root, a breakpoint of the integrands."""
    mu = friction_coefficient_at(p * sin_delta, prm[P_AMU], prm[P_BMU])
    return sin_delta * math.sqrt(1.0 + mu * mu) - 1.0


@leaf_kernel
def grip_residual_at(theta, s_co, t_tau, p_tau, slip, prm, geo):
    """grip_residual at theta for compressed length s_co (p held at p_tau from theta_tau on)."""
    st = fast_state(theta, slip, prm, geo)
    p = p_tau if theta >= t_tau else pressure_fast(st[2], st[8], s_co, prm, geo)
    return grip_residual(p, st[6], prm)


@leaf_kernel
def refine_grip_root(a, b, ga, gb, arc, t_tau, p_tau, slip, prm, geo):
    """The root of grip_residual in [a, b] (ga, gb of opposite sign; arc = s_co and ds/dtheta at a and b for
    hermite_arc), Illinois, rad."""
    fs = falsi_start(a, b, ga, gb)
    x = b
    for _ in range(60):
        x = falsi_point(fs)
        if fs[1] - fs[0] < WIDTH_TOL:  # a square-root onset misplaced by 1e-7 rad costs ~1e-11
            break
        s_x = hermite_arc(x, a, b, arc[0], arc[1], arc[2], arc[3])
        gx = grip_residual_at(x, s_x, t_tau, p_tau, slip, prm, geo)
        if gx == 0.0 or abs(gx) * (fs[1] - fs[0]) < WIDTH_TOL * abs(fs[3] - fs[2]):
            break
        fs = falsi_update(fs, x, gx)
    return x


@kernel
def scan_switches(scan, ns, t_tau, p_tau, slip, prm, geo, cr, ws, gr):
    """From the scan rows of shear_limit_angle: the delta = pi/2 crossings (Eq. 47's 2 pi region) into cr, the
    switches of Eq. 48's max() into ws and the roots of grip_residual (b_mu reaching 0) into gr; returns
    their counts (nc, nw, ng)."""
    nc = 0
    nw = 0
    ng = 0
    fa = 0.0
    ga = 0.0
    la = 0.0
    arc = np.empty(4)
    for k in range(ns):
        th = scan[k, 0]
        p = scan[k, 2] if (th < t_tau and scan[k, 2] >= 0.0) else p_tau
        b_com, b_2pi = width_parts(th, scan[k, 7], p, scan[k, 3], scan[k, 4], scan[k, 5], scan[k, 6], prm, geo)
        fb = b_com - b_2pi
        gb = grip_residual(p, scan[k, 3], prm)
        lb = grip_limit_residual(p, scan[k, 3], scan[k, 5], scan[k, 6], scan[k, 7], prm, geo)
        if k > 0:
            a = scan[k - 1, 0]
            arc[0] = scan[k - 1, 1]
            arc[1] = scan[k, 1]
            arc[2] = scan[k - 1, 8]
            arc[3] = scan[k, 8]
            # (not in the first interval: at theta_cs itself the residual is 0 by Eq. 26, with mu = mu_p0)
            if k > 1 and (ga < 0.0) != (gb < 0.0) and ng < gr.shape[0]:
                gr[ng] = refine_grip_root(a, th, ga, gb, arc, t_tau, p_tau, slip, prm, geo)
                ng += 1
            if (scan[k - 1, 4] > 0.0) != (scan[k, 4] > 0.0) and nc < cr.shape[0]:
                da = math.atan2(scan[k - 1, 3], scan[k - 1, 4]) - HALF_PI
                db = math.atan2(scan[k, 3], scan[k, 4]) - HALF_PI
                cr[nc] = refine_angle(1, a, th, da, db, slip, prm, geo, KINK_TOL)
                nc += 1
            if (fa < 0.0) != (fb < 0.0) and nw < ws.shape[0]:
                ws[nw] = refine_width_switch(0, a, th, fa, fb, arc, t_tau, p_tau, slip, prm, geo)
                nw += 1
            if (la < 0.0) != (lb < 0.0) and nw < ws.shape[0]:
                ws[nw] = refine_width_switch(1, a, th, la, lb, arc, t_tau, p_tau, slip, prm, geo)
                nw += 1
        fa = fb
        ga = gb
        la = lb
    return nc, nw, ng


@kernel
def width_at(theta, p, delta, r_R, z_iR, prm, geo):
    """Compressive width b_co on the first pass (Eq. 45-48), b_coc on later passes (Eq. 62-64), m."""
    if prm[P_FIRST] < 0.5:
        return prm[P_BCOC]
    d_R = prm[P_R] - r_R
    a_dR = deformed_a_axis(prm[P_A], prm[P_PDA], d_R)
    b_dR = deformed_b_axis(prm[P_B], prm[P_PDB], d_R)
    mu = friction_coefficient_at(pressure_normal(p, delta), prm[P_AMU], prm[P_BMU])
    b_mu = friction_width(delta, mu, a_dR, b_dR)
    c = math.cos(theta)
    depth = (geo[5] - z_iR) / c if c > 1e-9 else 1.0
    b_max = immersed_width(depth, a_dR, b_dR)
    b_com = friction_width_limited(b_mu, b_max)
    b_2pi = width_2pi_region(theta, delta, prm[P_B2PI], b_max, a_dR)
    return compressive_width(b_2pi, b_com)


@leaf_kernel
def width_parts(theta, cos_theta, p, sin_delta, cos_delta, r_R, z_iR, prm, geo):
    """First pass (Eq. 45-47) from fast_state's sines and cosines: (b_co_mu, b_2pi_lim), m."""
    d_R = prm[P_R] - r_R
    a_dR = deformed_a_axis(prm[P_A], prm[P_PDA], d_R)
    b_dR = deformed_b_axis(prm[P_B], prm[P_PDB], d_R)
    mu = friction_coefficient_at(p * sin_delta, prm[P_AMU], prm[P_BMU])
    depth = (geo[5] - z_iR) / cos_theta if cos_theta > 1e-9 else 1.0
    b_max = immersed_width(depth, a_dR, b_dR)
    b_com = friction_width_limited(friction_width_closed(sin_delta, mu, a_dR, b_dR), b_max)
    # delta > pi/2 exactly where cos(delta) < 0 (delta lies in (-pi/2, pi))
    return b_com, width_2pi_limit(theta > TWO_PI or cos_delta < 0.0, prm[P_B2PI], b_max, a_dR)


@leaf_kernel
def width_switch_residual(kind, theta, s_co, t_tau, p_tau, slip, prm, geo):
    """kind 0: b_co_mu - b_2pi at theta (Eq. 46-48), whose sign changes are where the max() of Eq. 48
    switches; kind 1: b_mu - b_max (Eq. 45-46), where the min() of Eq. 46 switches, m."""
    st = fast_state(theta, slip, prm, geo)
    p = p_tau if theta >= t_tau else pressure_fast(st[2], st[8], s_co, prm, geo)
    if kind == 1:
        return grip_limit_residual(p, st[6], st[0], st[8], st[10], prm, geo)
    b_com, b_2pi = width_parts(theta, st[10], p, st[6], st[7], st[0], st[8], prm, geo)
    return b_com - b_2pi


@leaf_kernel
def grip_limit_residual(p, sin_delta, r_R, z_iR, cos_theta, prm, geo):
    """b_mu - b_max (Eq. 45-46) from fast_state's values: the min() of Eq. 46 switches at its roots, m."""
    d_R = prm[P_R] - r_R
    a_dR = deformed_a_axis(prm[P_A], prm[P_PDA], d_R)
    b_dR = deformed_b_axis(prm[P_B], prm[P_PDB], d_R)
    mu = friction_coefficient_at(p * sin_delta, prm[P_AMU], prm[P_BMU])
    depth = (geo[5] - z_iR) / cos_theta if cos_theta > 1e-9 else 1.0
    return friction_width_closed(sin_delta, mu, a_dR, b_dR) - immersed_width(depth, a_dR, b_dR)


@leaf_kernel
def refine_width_switch(kind, a, b, fa, fb, arc, t_tau, p_tau, slip, prm, geo):
    """The root of width_switch_residual(kind) in [a, b] (fa, fb of opposite sign; arc as for
    refine_grip_root), Illinois, rad."""
    fs = falsi_start(a, b, fa, fb)
    x = b
    for _ in range(60):
        x = falsi_point(fs)
        if fs[1] - fs[0] < WIDTH_TOL:
            break
        s_x = hermite_arc(x, a, b, arc[0], arc[1], arc[2], arc[3])
        fx = width_switch_residual(kind, x, s_x, t_tau, p_tau, slip, prm, geo)
        if abs(fx) < 1e-13 or abs(fx) * (fs[1] - fs[0]) < WIDTH_TOL * abs(fs[3] - fs[2]):
            break
        fs = falsi_update(fs, x, fx)
    return x


@kernel
def width_switches(t_cs, t_tau, p_tau, slip, prm, geo, out):
    """Angles in (t_cs, theta_max) where the compressive width switches between b_co_mu and b_2pi; their count.

    An independent uniform scan (N_SCAN_WIDTH intervals); the kernel uses scan_switches, this gives the
    adaptive reference of bench.py its breakpoints."""
    tm = geo[1]
    n = 0
    h = (tm - t_cs) / N_SCAN_WIDTH
    a = t_cs
    arc = np.empty(4)
    arc[1] = prm[P_SCOP]
    arc[3] = fast_state(a, slip, prm, geo)[1]
    fa = width_switch_residual(0, a, arc[1], t_tau, p_tau, slip, prm, geo)
    for k in range(1, N_SCAN_WIDTH + 1):
        b = t_cs + k * h
        arc[0] = arc[1]
        arc[2] = arc[3]
        arc[1] = arc[0] + arc_length(a, b, slip, prm, geo, RX, RW)
        arc[3] = fast_state(b, slip, prm, geo)[1]
        fb = width_switch_residual(0, b, arc[1], t_tau, p_tau, slip, prm, geo)
        if (fa < 0.0) != (fb < 0.0) and n < out.shape[0]:
            out[n] = refine_width_switch(0, a, b, fa, fb, arc, t_tau, p_tau, slip, prm, geo)
            n += 1
        a = b
        fa = fb
    return n


@leaf_kernel
def flow_shear_at(theta, adv, slip, prm, geo, table):
    """The flow region's shear at theta (Eq. 50-51): (tau signed against the sliding, cos beta, sin beta, r_R).

    The shear opposes the sliding of the tyre surface over the snow (docs/model.md S1): the tyre slides
    back-down along its surface where adv cos(beta) < r_R, as Eq. 52-54 assume.
    """
    st = fast_state(theta, slip, prm, geo)
    cb = st[4]
    sb = st[5]
    tau = shear_strength(prm[P_PF] * sb, table)  # Eq. 50: p_fn = p_f sin(beta)
    if adv * cb > st[0]:
        tau = -tau
    return tau, cb, sb, st[0]


@leaf_kernel
def flow_switch_residual(kind, theta, adv, slip, prm, geo, table):
    """Where the flow shear integrands jump: kind -1: adv cos(beta) - r_R (the shear turns), kind k >= 0:
    p_f sin(beta) minus the k-th threshold of tau_max (a piece's p_min of Table 10, or where a Coulomb piece's
    clip at 0 sets in)."""
    st = fast_state(theta, slip, prm, geo)
    if kind < 0:
        return adv * st[4] - st[0]
    return prm[P_PF] * st[5] - shear_threshold(kind, table)


@leaf_kernel
def shear_threshold(kind, table):
    """The kind-th normal pressure where tau_max (Eq. 74/75, Table 10) jumps or kinks: kinds 0 .. n-2 are the
    p_min of pieces 1 .. n-1, kinds n-1 .. 2n-2 the zero of Coulomb piece kind - (n - 1) (inf if none), Pa."""
    n = table.shape[0]
    if kind < n - 1:
        return table[kind + 1, 0]
    j = kind - (n - 1)
    if table[j, 1] == 0.0 and table[j, 3] != 0.0:
        return -table[j, 2] / table[j, 3]
    return math.inf


@kernel
def flow_switches(theta_e, t_cs, adv, slip, prm, geo, table, bp):
    """The jumps of the flow shear integrands in (theta_e, t_cs) into bp, their count: the sign changes of
    flow_switch_residual on N_FLOW_SCAN intervals (one state per node for all kinds; thresholds above p_f,
    which p_f sin(beta) cannot reach, skipped), refined to KINK_TOL."""
    n_kinds = 2 * table.shape[0]  # kind -1 and the 2n - 1 thresholds
    p_f = prm[P_PF]
    nodes = np.empty(N_FLOW_SCAN + 1)
    vals = np.empty((N_FLOW_SCAN + 1, 2))  # adv cos(beta) - r_R, p_f sin(beta)
    h = (t_cs - theta_e) / N_FLOW_SCAN
    for k in range(N_FLOW_SCAN + 1):
        # the first node just inside the contact circle (Eq. 9 has a kink at its end)
        x = theta_e + ANGLE_TOL if k == 0 else (theta_e + k * h if k < N_FLOW_SCAN else t_cs)
        st = fast_state(x, slip, prm, geo)
        nodes[k] = x
        vals[k, 0] = adv * st[4] - st[0]
        vals[k, 1] = p_f * st[5]
    nb = 0
    for kk in range(n_kinds):
        kind = kk - 1
        level = 0.0
        col = 0
        if kind >= 0:
            level = shear_threshold(kind, table)
            col = 1
            if not (0.0 < level < p_f):
                continue
        for k in range(1, N_FLOW_SCAN + 1):
            fa = vals[k - 1, col] - level
            fb = vals[k, col] - level
            if (fa < 0.0) != (fb < 0.0) and nb < bp.shape[0]:
                fs = falsi_start(nodes[k - 1], nodes[k], fa, fb)
                x = nodes[k]
                for _ in range(60):
                    x = falsi_point(fs)
                    fx = flow_switch_residual(kind, x, adv, slip, prm, geo, table)
                    width = fs[1] - fs[0]
                    if width < KINK_TOL or abs(fx) * width < KINK_TOL * abs(fs[3] - fs[2]) or fx == 0.0:
                        break
                    fs = falsi_update(fs, x, fx)
                bp[nb] = x
                nb += 1
    return nb


@kernel
def flow_shear_integrals(theta_e, t_cs, slip, prm, geo, table, gx, gw):
    """The integrals of Eq. 52-54 over the flow sector, int tau cos(beta), int tau sin(beta), int tau dtheta,
    and the mean r_R there, split where the integrands jump (flow_switches)."""
    adv = advance_per_radian(prm[P_R0], slip)
    bp = np.empty(2 + MAX_SWITCHES)
    bp[0] = theta_e
    nb = 1 + flow_switches(theta_e, t_cs, adv, slip, prm, geo, table, bp[1:1 + MAX_SWITCHES])
    bp[nb] = t_cs
    nb += 1
    _sort_small(bp, nb)
    i_cos = 0.0
    i_sin = 0.0
    i_tau = 0.0
    i_r = 0.0
    for seg in range(nb - 1):
        hw = 0.5 * (bp[seg + 1] - bp[seg])
        mid = 0.5 * (bp[seg + 1] + bp[seg])
        for j in range(gx.shape[0]):
            tau, cb, sb, r_R = flow_shear_at(mid + hw * gx[j], adv, slip, prm, geo, table)
            w = gw[j] * hw
            i_cos += w * tau * cb
            i_sin += w * tau * sb
            i_tau += w * tau
            i_r += w * r_R
    return i_cos, i_sin, i_tau, i_r / (t_cs - theta_e)


@kernel
def evaluate(theta_e, slip, prm, table, gx, gw, gq, out):
    """F_z, F_y, T and their parts at (theta_e, i) (Eq. 55-57 first pass, 62-64 later passes) into ``out``."""
    for k in range(N_OUT):
        out[k] = 0.0
    geo = np.empty(N_GEO)
    r = prm[P_R]
    f_r0 = prm[P_FR0]
    out[O_FR0] = -f_r0
    out[O_TR0] = -f_r0 * prm[P_RDL]
    ok = contact_geometry(theta_e, prm, geo)
    out[O_Z] = geo[5]
    out[O_THMAX] = geo[1]
    if not ok:
        out[O_THCS] = theta_e
        out[O_THTAU] = theta_e
        out[O_FY] = out[O_FR0]
        out[O_T] = out[O_TR0]
        return
    tm = geo[1]
    # lug hold at driving slip (docs/traction.md "Lug hold"): the lugs carry the snow they enter, so it is
    # compacted as by a tread at zero slip (Eq. 26-48 at i = 0: theta_cs, s_co, p, theta_tau, b_co); the
    # pressure acts in the slipping cycloid's direction alpha(i), its tangential part bounded by tau_max
    held_snow = prm[P_LUG] > 0.5 and slip > 0.0
    slip_c = 0.0 if held_snow else slip
    t_cs = compression_start_angle(slip_c, prm, geo)
    out[O_THCS] = t_cs
    n = gx.shape[0]

    # --- flow region (Eq. 49-54) ---
    if t_cs > theta_e:
        z_cs = fast_state(t_cs, slip, prm, geo)[8]
        area = 2.0 * prm[P_A] * (geo[5] - z_cs)
        if area < 0.0:
            area = 0.0
        lever = prm[P_RD] - 0.5 * (geo[5] + z_cs)
        out[O_AF] = area
        out[O_FF] = flow_resistance_force(prm[P_PF], area)
        out[O_TF] = flow_torque(prm[P_PF], area, lever)
        # the flow sector's integrands are smooth between flow_switches: 8 points reach round-off (test_solver)
        i_cos, i_sin, i_tau, r_f = flow_shear_integrals(theta_e, t_cs, slip, prm, geo, table, DX, DW)
        a = prm[P_A]
        out[O_FTY] = flow_shear_force_y(prm[P_SC], prm[P_CFT], r_f, a, i_cos)
        out[O_FTZ] = flow_shear_force_z(prm[P_SC], prm[P_CFT], r_f, a, i_sin)
        out[O_TT] = flow_shear_torque(prm[P_SC], prm[P_CFT], r_f, a, i_tau)

    # --- compression region (Eq. 27-48, 55-57 / 62-64) ---
    if t_cs < tm:
        scan = np.empty((N_DETECT * DX.shape[0] + 2, N_SCAN_COLUMNS))
        t_tau, s_tau, ns = shear_limit_angle(t_cs, slip_c, prm, geo, table, RX, RW, scan)
        out[O_THTAU] = t_tau
        # the scan's s_co(theta_tau) places the width switches; the held p and s_co come from the segments
        p_tau = pressure_fast_at(t_tau, s_tau, slip_c, prm, geo)[0] if t_tau < tm else 0.0
        out[O_PTAU] = p_tau
        # breakpoints
        bp = np.empty(7 + 3 * MAX_SWITCHES)
        grip = np.empty(MAX_SWITCHES)  # the b_mu roots: square-root onsets, integrated in a quadratic map
        ng = 0
        nb = 0
        bp[nb] = t_cs
        nb += 1
        bp[nb] = tm
        nb += 1
        if t_tau > t_cs and t_tau < tm:
            bp[nb] = t_tau
            nb += 1
        if prm[P_FIRST] > 0.5:
            if TWO_PI > t_cs and TWO_PI < tm:
                bp[nb] = TWO_PI
                nb += 1
            cr = np.empty(MAX_SWITCHES)
            ws = np.empty(MAX_SWITCHES)
            nc, nw, ng = scan_switches(scan, ns, t_tau, p_tau, slip_c, prm, geo, cr, ws, grip)
            for k in range(nc):
                bp[nb] = cr[k]
                nb += 1
            for k in range(nw):
                bp[nb] = ws[k]
                nb += 1
            for k in range(ng):
                bp[nb] = grip[k]
                nb += 1
        t_slow, d_slow = slowest_point(t_cs, tm, slip_c, prm, geo)
        if t_slow > 0.0 and d_slow < SLOW_SHARP * (tm - t_cs):
            if t_cs < t_slow < tm:
                bp[nb] = t_slow
                nb += 1
            for side in (-1.0, 1.0):
                x = t_slow + side * SLOW_SPAN * d_slow
                if t_cs < x < tm:
                    bp[nb] = x
                    nb += 1
        else:
            t_slow = -1.0
        _sort_small(bp, nb)
        fz = 0.0
        fy = 0.0
        tq = 0.0
        s_start = prm[P_SCOP]
        first = prm[P_FIRST] > 0.5
        b_coc = prm[P_BCOC]
        tau_exact = False
        spd = np.empty(n)
        th = np.empty(n)
        jac = np.empty(n)
        nodes = np.empty((n, 11))
        limit = prm[P_TLIM] > 0.5
        shear_model = prm[P_TSHEAR] if prm.shape[0] > P_TSHEAR else 0.0
        adv = advance_per_radian(prm[P_R0], slip)
        j_start = 0.0  # shear displacement along the tread from theta_cs (docs/traction.md "Tread shear"), m
        slide = np.empty(n)
        for seg in range(nb - 1):
            a0 = bp[seg]
            a1 = bp[seg + 1]
            if a1 - a0 <= 1e-14:
                continue
            held = a0 >= t_tau
            if held and not tau_exact:
                # s_co(theta_tau) from this rule's own segments (the scan's 8-point panels do not resolve the
                # slowest point): the pressure held from theta_tau on, and the s_co carried to the next pass
                tau_exact = True
                p_tau = pressure_fast_at(t_tau, s_start, slip_c, prm, geo)[0]
                out[O_PTAU] = p_tau
                out[O_SCOTAU] = s_start
            # which end of the segment is a square-root onset of b_co (-1: a0, 1: a1): the b_mu roots, and
            # theta_cs on the first pass (Eq. 26's condition holds with equality there)
            onset = -1 if (first and a0 == t_cs) else 0
            for k in range(ng):
                if grip[k] == a0:
                    onset = -1
                elif grip[k] == a1:
                    onset = 1
            segment_nodes(a0, a1, t_slow, d_slow, onset, gx, th, jac)
            for j in range(n):
                st = fast_state(th[j], slip_c, prm, geo)
                spd[j] = st[1] * jac[j]
                nodes[j, 0] = st[0]
                nodes[j, 1] = st[2]
                nodes[j, 2] = st[3]
                nodes[j, 3] = st[6]
                nodes[j, 4] = st[7]
                nodes[j, 5] = st[8]
                nodes[j, 6] = st[9]
                nodes[j, 7] = st[10]
                nodes[j, 8] = st[4]
                nodes[j, 9] = st[5]
                # the tangential-to-normal stress ratio on the tread, cot(delta): at the wheel's own slip where the
                # lugs hold the snow (the normal stress stays the compaction's, p sin(delta) at i = 0)
                nodes[j, 10] = held_ratio(st[6], fast_state(th[j], slip, prm, geo)) if held_snow else st[7]
                if shear_model > 0.5:  # r_R - adv cos(beta): the tread's sliding per radian
                    slide[j] = (st[0] - adv * st[4]) * jac[j]
            for j in range(n):
                r_R = nodes[j, 0]
                ca = nodes[j, 1]
                sa = nodes[j, 2]
                if held:
                    p = p_tau
                else:
                    s = s_start
                    for m in range(n):
                        s += gq[j, m] * spd[m]
                    p = pressure_fast(ca, nodes[j, 5], s, prm, geo)
                if first:
                    b_com, b_2pi = width_parts(th[j], nodes[j, 7], p, nodes[j, 3], nodes[j, 4], r_R, nodes[j, 5],
                                               prm, geo)
                    b_co = compressive_width(b_2pi, b_com)
                else:
                    b_co = b_coc
                if held and shear_model > 0.5:
                    # past theta_tau the tread shear sub-model gives the tangential stress (Eq. 73 or
                    # Janosi-Hanamoto of the shear displacement j), in place of the held pressure's tangential part
                    jj = j_start
                    for m in range(n):
                        jj += gq[j, m] * slide[m]
                    p_n = p * nodes[j, 3]
                    p_t = shear_strength(p_n, table) * tread_shear_ratio(jj, shear_model, prm[P_KSH], prm[P_KRES])
                    p_z = p_n * nodes[j, 8] + p_t * nodes[j, 9]
                    p_y = p_t * nodes[j, 8] - p_n * nodes[j, 9]
                elif limit or held_snow:
                    # (the held snow's shear against the snow beneath is bounded by tau_max whatever P_TLIM)
                    p_z, p_y = bounded_components(p, nodes[j, 3], nodes[j, 10], nodes[j, 8], nodes[j, 9], table,
                                                  True)
                else:
                    p_z = p * ca  # Eq. 41, 55: p_z = p cos(alpha)
                    p_y = p * sa  # Eq. 40, 56: p_y = p sin(alpha)
                wj = gw[j] * jac[j] * b_co
                fz += wj * r_R * p_z
                fy += wj * r_R * p_y
                tq += wj * r_R * (nodes[j, 6] * p_z - nodes[j, 7] * p_y)  # Eq. 57: s_M = r_R sin(theta - alpha)
            if not held:
                w = 0.0
                for m in range(n):
                    w += gw[m] * spd[m]
                s_start += w
            if shear_model > 0.5:
                w = 0.0
                for m in range(n):
                    w += gw[m] * slide[m]
                j_start += w
        if not tau_exact:  # no shear failure: s_co at theta_max
            out[O_SCOTAU] = s_start
        out[O_FZC] = fz
        out[O_FYC] = fy
        out[O_TC] = r * tq
    else:  # no compression on this pass: the snow keeps the compression it carried in (Eq. 61)
        out[O_THTAU] = tm
        out[O_SCOTAU] = prm[P_SCOP]

    out[O_FZ] = out[O_FZC] + out[O_FTZ]
    out[O_FY] = out[O_FYC] + out[O_FTY] + out[O_FF] + out[O_FR0]
    out[O_T] = out[O_TC] + out[O_TT] + out[O_TF] + out[O_TR0]
