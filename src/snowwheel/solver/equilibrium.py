"""Equilibrium of the towed wheel: F_z(z, i) = W and T(z, i) = 0 (2.2.7, 2.3).

Fast path: Newton's method on (z, i) with a forward-difference Jacobian and Broyden updates,
started from a neighbouring solution or from the load balance at the guessed slip; it accepts
only a point where both residuals are below rtol/10. Robust path (whatever Newton does not
settle, the ground and too-deep regimes): T(i) = 0 nested inside F_z(z) = W, both bracketed by
stepping and solved with Brent's method. Everything runs inside compiled code; status codes
come back to the Python layer (passes/), which raises the typed errors.
"""
from __future__ import annotations

import math

import numpy as np

from .._jit import kernel
from ..forces.layout import N_OUT, O_FZ, O_T, P_DEPTH, P_FIRST, P_LOAD, P_NATURAL, P_R, P_RD, P_RDL
from ..forces.local_pressure import bed_thickness
from ..forces.resultants import evaluate

TWO_PI = 2.0 * math.pi

# status codes (passes.run.KERNEL_OUTCOMES maps each to its regime and flag, or to its error kind)
OK = 0
NO_TORQUE_BALANCE = 1   # immobilized: no slip in the range balances the torque (the snow carries the load)
NO_LOAD_BALANCE = 2
NOT_CONVERGED = 3
TOO_DEEP = 4            # immobilized: the snow cannot carry the load even with the wheel sunk to the axle
GROUND = 5
SNOW_LOAD_JUMP = 6      # snow regime at a jump of F_z(z) across W (docs/model.md E3)
SNOW_TORQUE_JUMP = 7    # snow regime at a jump of T(i) across 0
GROUND_TORQUE_JUMP = 8  # ground regime at a jump of T(i) across 0
GROUND_HELD = 9         # ground regime where no skid balances the torque: the ground does (E4)
SLIP_JUMP = 10          # (inner) the torque balance sits at a jump of T(i)

SLIP_STEP = 0.004        # first step from the warm start; doubled up to SLIP_STEP_MAX
SLIP_STEP_MAX = 0.032
SLIP_LIMIT = 0.95
SINKAGE_STEPS = 12
SHALLOW_FRACTION = 0.05
COARSE_RTOL = 1e-3      # torque tolerance (relative) at the bracket ends of the sinkage
COARSE_MARGIN = 1e-2    # a coarse F_z - W within this share of W is re-solved precisely
GUESS_STEP = 0.01        # first step (share of the guess) of the bracket around a guessed sinkage
GUESS_TRIES = 4
QUICK_MARGIN = 0.5      # an unbalanced F_z - W beyond this share of W settles the sign of a bracket end
MAX_BRENT = 100
# a bracket whose ends both miss the tolerance by JUMP_MARGIN is a jump when it is narrower than JUMP_WIDTH
# (relative sinkage) or SLIP_JUMP_WIDTH (slip), or when F_z changes across it faster than JUMP_SLOPE W/z (T
# faster than SLIP_JUMP_SLOPE W r per unit slip): on the grids measured |dF_z/dz| z < 3 W, |dT/di| < 30 W r
JUMP_WIDTH = 1e-7
SLIP_JUMP_WIDTH = 1e-12
JUMP_SLOPE = 1e3
SLIP_JUMP_SLOPE = 1e4
JUMP_MARGIN = 100.0
START_ITERATIONS = 8    # secant steps of the Newton start in sinkage ...
START_MARGIN = 0.02     # ... to this share of W
START_POWER = 4.0       # F_z ~ z^START_POWER for the start's first step, and wherever a secant's power ...
START_POWER_MIN = 0.2   # ... falls outside (START_POWER_MIN, START_POWER_MAX); on virgin snow near z_max
START_POWER_LATER = 1.6  # ... and on compacted snow (later passes: 1.4-1.7 from z_max on M1 and M5)
START_POWER_MAX = 20.0
DEEP_START = 0.97       # Newton start (share of the deepest sinkage) where that only just fails the load ...
DEEP_MARGIN = 0.2       # ... by less than this share of W
NEWTON_ITERATIONS = 16
NEWTON_HALVINGS = 4
GROUND_ITERATIONS = 10
FD_STEP = 1e-6          # forward-difference step: relative in z, absolute in slip


@kernel
def brent_start(s, a, b, fa, fb, xtol, ftol):
    """Start Brent's method on the bracket [a, b] (f(a) f(b) <= 0) in the state vector s (reverse communication)."""
    s[0] = a
    s[1] = b
    s[2] = b
    s[3] = fa
    s[4] = fb
    s[5] = fb
    s[6] = b - a
    s[7] = b - a
    s[8] = xtol
    s[9] = ftol
    s[10] = 0.0


@kernel
def brent_step(s):
    """One step of Brent's method: (x, done). When not done, store f(x) in s[4] and step again; root = s[1]."""
    a = s[0]
    b = s[1]
    c = s[2]
    fa = s[3]
    fb = s[4]
    fc = s[5]
    d = s[6]
    e = s[7]
    xtol = s[8]
    ftol = s[9]
    if (fb > 0.0) == (fc > 0.0):
        c = a
        fc = fa
        d = b - a
        e = d
    if abs(fc) < abs(fb):
        a = b
        b = c
        c = a
        fa = fb
        fb = fc
        fc = fa
    tol1 = 2.0 * 2.2e-16 * abs(b) + 0.5 * xtol
    xm = 0.5 * (c - b)
    done = abs(xm) <= tol1 or abs(fb) <= ftol
    if not done:
        if abs(e) >= tol1 and abs(fa) > abs(fb):
            r3 = fb / fa
            if a == c:
                p = 2.0 * xm * r3
                q = 1.0 - r3
            else:
                q = fa / fc
                r = fb / fc
                p = r3 * (2.0 * xm * q * (q - r) - (b - a) * (r - 1.0))
                q = (q - 1.0) * (r - 1.0) * (r3 - 1.0)
            if p > 0.0:
                q = -q
            p = abs(p)
            if 2.0 * p < min(3.0 * xm * q - abs(tol1 * q), abs(e * q)):
                e = d
                d = p / q
            else:
                d = xm
                e = d
        else:
            d = xm
            e = d
        a = b
        fa = fb
        if abs(d) > tol1:
            b += d
        else:
            b += tol1 if xm > 0.0 else -tol1
        s[10] += 1.0
    s[0] = a
    s[1] = b
    s[2] = c
    s[3] = fa
    s[4] = fb
    s[5] = fc
    s[6] = d
    s[7] = e
    return b, done


@kernel
def is_jump(lo, hi, f_lo, f_hi, width, slope_max, ftol):
    """A bracket narrower than ``width``, or across which f changes faster than ``slope_max``, whose ends both
    miss the tolerance by JUMP_MARGIN: the function jumps there (theta_tau moving between shear-failure
    windows), no root to refine."""
    if abs(f_lo) <= JUMP_MARGIN * ftol or abs(f_hi) <= JUMP_MARGIN * ftol:
        return False
    return hi - lo < width or abs(f_hi - f_lo) > slope_max * (hi - lo)


@kernel
def sinkage_slope_max(prm, z):
    """The steepest dF_z/dz a sinkage bracket ending at z may show before is_jump calls it a jump, N/m:
    JUMP_SLOPE W / z for a lab snow; none for a natural snow, whose stiffening by its compaction limit
    (forces.local_pressure.column_stiffening) makes F_z rise steeply but continuously near the densest snow it
    leaves, so that only a bracket collapsed below JUMP_WIDTH z is a jump there (docs/model.md "Mass in the
    track", M5)."""
    if prm[P_NATURAL] > 0.0:
        return math.inf
    return JUMP_SLOPE * prm[P_LOAD] / z


@kernel
def load_jumps(f_root, lo, hi, f_lo, f_hi, prm, tol):
    """F_z(z) jumps across W in the last sinkage bracket [lo, hi] of a root with residual f_root: the root misses
    ``tol`` and the bracket collapsed below JUMP_WIDTH z or is_jump says so (docs/model.md E3)."""
    return abs(f_root) > tol and (hi - lo < JUMP_WIDTH * hi or is_jump(
        lo, hi, f_lo, f_hi, JUMP_WIDTH * hi, sinkage_slope_max(prm, hi), tol))


@kernel
def torque_at(slip, ctx):
    """Axle torque T at slip i for the entry angle held in ctx."""
    theta_e, prm, table, gx, gw, gq, out, counter = ctx
    counter[0] += 1
    evaluate(theta_e[0], slip, prm, table, gx, gw, gq, out)
    return out[O_T]


@kernel
def torque_balance(theta_e, slip_guess, prm, table, gx, gw, gq, out, counter, rtol, diag):
    """Slip with T = 0 at theta_e: (slip, status). diag gets the last bracket ends and torques."""
    te = np.empty(1)
    te[0] = theta_e
    ctx = (te, prm, table, gx, gw, gq, out, counter)
    t_scale = prm[P_LOAD] * prm[P_R]
    # solve the inner condition far below the outer tolerance so that the outer residual is a
    # deterministic function of the sinkage whatever the warm start
    ftol = 1e-4 * rtol * t_scale
    # bracket: step from the guess towards skid if T < 0 (more skid drives the wheel), else towards slip
    a = slip_guess
    fa = torque_at(a, ctx)
    if abs(fa) <= ftol:  # the guess balances the torque already (a re-evaluation at a root: the same root)
        return a, OK
    step = -SLIP_STEP if fa < 0.0 else SLIP_STEP
    b = a
    fb = fa
    found = False
    for _ in range(200):
        b = a + step
        if b <= -SLIP_LIMIT or b >= SLIP_LIMIT:
            b = -SLIP_LIMIT if step < 0.0 else SLIP_LIMIT
        fb = torque_at(b, ctx)
        if (fa < 0.0) != (fb < 0.0) or fb == 0.0:
            found = True
            break
        if b <= -SLIP_LIMIT or b >= SLIP_LIMIT:
            break
        a = b
        fa = fb
        if abs(step) < SLIP_STEP_MAX:
            step *= 2.0
    diag[0] = a
    diag[1] = b
    diag[2] = fa
    diag[3] = fb
    if not found:
        return b, 1
    lo = a if a < b else b
    hi = b if a < b else a
    flo = fa if a < b else fb
    fhi = fb if a < b else fa
    bs = np.empty(11)
    brent_start(bs, lo, hi, flo, fhi, max(1e-15, 1e-9 * rtol), ftol)
    last = b  # the last slip evaluated into ``out``
    for _ in range(MAX_BRENT):
        x, done = brent_step(bs)
        if done:
            break
        fx = torque_at(x, ctx)
        bs[4] = fx
        last = x
        if (fx < 0.0) == (flo < 0.0):
            lo = x
            flo = fx
        else:
            hi = x
            fhi = fx
        if is_jump(lo, hi, flo, fhi, SLIP_JUMP_WIDTH, SLIP_JUMP_SLOPE * t_scale, ftol):
            break
    root = bs[1]
    froot = bs[4]
    if last != root:
        froot = torque_at(root, ctx)  # leave ``out`` at the root
    if abs(froot) > rtol * t_scale:
        diag[0] = lo
        diag[1] = hi
        diag[2] = flo
        diag[3] = fhi
        if hi - lo < SLIP_JUMP_WIDTH or is_jump(lo, hi, flo, fhi, SLIP_JUMP_WIDTH, SLIP_JUMP_SLOPE * t_scale, ftol):
            if prm[P_NATURAL] > 0.5 and (flo < 0.0) != (fhi < 0.0):
                mix_jump_sides(te[0], lo, hi, flo, fhi, prm, table, gx, gw, gq, out, counter)
            return root, SLIP_JUMP  # T(i) jumps across 0 here: the wheel sits at the jump (E3)
        return root, NOT_CONVERGED
    return root, OK


@kernel
def blend(a, b, w, out):
    """out = (1 - w) a + w b, element by element (``out`` may be ``a`` or ``b``): the mixture of a jump's two sides
    (M6, M7)."""
    for k in range(out.shape[0]):
        out[k] = (1.0 - w) * a[k] + w * b[k]


@kernel
def mix_jump_sides(theta_e, lo, hi, t_lo, t_hi, prm, table, gx, gw, gq, out, counter):
    """A natural snow's wheel at a jump of T(i) across 0 (docs/model.md E3, M6): neither side is an equilibrium,
    so the wheel rolls in the two states in turn, in the shares whose torques cancel on average: ``out`` becomes
    (1 - w) out(lo) + w out(hi) with w = t_lo / (t_lo - t_hi), so its T is 0 and its F_z, F_y and every other
    output the same mixture. It varies continuously as the jump's sides do (a load between them, a snow that
    moves the jump), where one side's forces jumped by the step."""
    w = t_lo / (t_lo - t_hi)
    side = np.empty(out.shape[0])
    counter[0] += 2
    evaluate(theta_e, hi, prm, table, gx, gw, gq, side)
    evaluate(theta_e, lo, prm, table, gx, gw, gq, out)
    blend(out, side, w, out)


@kernel
def max_sinkage(prm):
    """Deepest admissible sinkage: the snow depth (a natural snow's: down to its bed, bed_top), or r_d where
    theta_e would reach 3 pi / 2, m."""
    return min(bed_top(prm), prm[P_RD])


@kernel
def bed_top(prm):
    """The depth of the ground the wheel can reach, below the snow surface, m: the snow depth; for a natural
    snow the top of its bed (forces.local_pressure.bed_thickness), which carries the load as the ground does."""
    return prm[P_DEPTH] - bed_thickness(prm)


@kernel
def entry_from_sinkage(z, prm):
    """theta_e = 2 pi - arccos((r_d - z) / r) (Eq. 6), rad."""
    return TWO_PI - math.acos((prm[P_RD] - z) / prm[P_R])


@kernel
def balanced(status):
    """Whether an inner torque balance gave a slip (exactly, or at a jump of T(i))."""
    return status == OK or status == SLIP_JUMP


@kernel
def load_residual(z, ctx):
    """F_z - W at sinkage z with the torque-balanced slip (slip kept in ctx as warm start)."""
    prm, table, gx, gw, gq, out, counter, state, diag = ctx
    slip, status = torque_balance(entry_from_sinkage(z, prm), state[0], prm, table, gx, gw, gq, out,
                                  counter, state[1], diag)
    if balanced(status):
        state[0] = slip
    state[2] = status
    return out[O_FZ] - prm[P_LOAD]


@kernel
def quick_residual(z, ctx):
    """F_z - W at sinkage z and the warm-start slip, without a torque balance (one evaluation)."""
    prm, table, gx, gw, gq, out, counter, state, diag = ctx
    counter[0] += 1
    evaluate(entry_from_sinkage(z, prm), state[0], prm, table, gx, gw, gq, out)
    return out[O_FZ] - prm[P_LOAD]


@kernel
def solve_pass_kernel(prm, table, gx, gw, gq, rtol, slip_guess, z_guess, jac_io, result, diag, out):
    """Solve one pass. result = (z, slip, status, evaluations, ground_force); diag = bracket diagnostics;
    ``out`` is left at the returned point.

    Fast path: a 2-D Newton-Broyden iteration on (z, i) from the guess (a neighbouring case's solution or
    the last pass's prediction) or, without one, from the load balance at the guessed slip; it only returns
    a point where both residuals are below rtol/10. Whatever it cannot settle goes to the robust nested
    brackets (robust_solve). jac_io (2 x 2): in, the Jacobian of the scaled residuals to start a guess with
    (the neighbour's or last pass's, as it ended; NaN: none, a forward difference is taken); out, the
    Jacobian where the fast path settled a snow-regime point, NaN otherwise.
    """
    counter = np.zeros(1, dtype=np.int64)
    state = np.empty(3)
    state[0] = slip_guess
    state[1] = rtol
    state[2] = 0.0
    ctx = (prm, table, gx, gw, gq, out, counter, state, diag)
    zmax = max_sinkage(prm)
    f = np.empty(2)
    jac = np.empty((2, 2))
    have_jac = usable_jacobian(jac_io)
    jac[:, :] = jac_io
    jac_io[:, :] = np.nan
    if 0.0 < z_guess < zmax:
        if have_jac:
            settled = scaled_residuals(z_guess, slip_guess, ctx, f) and newton_iterate(
                z_guess, slip_guess, f, jac, False, True, zmax, ctx, rtol, result)
        else:
            settled = newton_solve(z_guess, slip_guess, zmax, ctx, rtol, result, f, jac)
        if settled:
            settle(result, jac, counter, jac_io)
            return
    z0 = start_sinkage(zmax, slip_guess, ctx, f, jac)
    if z0 > 0.0 and slip_column(z0, slip_guess, f, ctx, jac) and newton_iterate(
            z0, slip_guess, f, jac, False, False, zmax, ctx, rtol, result):
        settle(result, jac, counter, jac_io)
        return
    if z0 < 0.0 and deepest_settles(zmax, slip_guess, ctx, rtol, result):
        result[3] = counter[0]
        return
    robust_solve(ctx, rtol, slip_guess, z_guess, result)


@kernel
def usable_jacobian(jac):
    """Whether a given 2 x 2 Jacobian can start Newton: finite, with a non-zero determinant."""
    det = jac[0, 0] * jac[1, 1] - jac[0, 1] * jac[1, 0]
    return math.isfinite(det) and det != 0.0


@kernel
def settle(result, jac, counter, jac_io):
    """The fast path's end: the evaluation count into result, the Jacobian into jac_io (snow regime only)."""
    result[3] = counter[0]
    if result[2] == OK:
        jac_io[:, :] = jac


@kernel
def start_sinkage(zmax, slip, ctx, f, jac):
    """A start for Newton without a guess: F_z(z) = W at the guessed slip to START_MARGIN of W, from z_max
    down by inverse interpolation of log z against log F_z (F_z grows like a power of z, 1.5-5 on the grids
    measured: 3-5 evaluations).

    Returns z; where z > 0 the scaled residuals there are in f, ``out`` is there and jac[:, 0] holds the z
    column of the Jacobian (the local power law for F_z, the last secant for T). DEEP_START z_max where the
    deepest sinkage only just fails (at another slip it may carry the load), -1 where it is far from
    carrying it (ground or too deep), 0 where the start finds no z.
    """
    if not scaled_residuals(zmax, slip, ctx, f):
        return 0.0
    if not f[0] > 0.0:
        if not f[0] > -DEEP_MARGIN:
            return -1.0
        # at another slip the deepest sinkage may still carry the load: a close call starts Newton near it
        z = DEEP_START * zmax
        if not z_column(z, slip, f, zmax, ctx, jac):
            return 0.0
        return z
    z_lo = 0.0  # F_z < W below z_lo ... (0: none seen yet)
    z_hi = zmax  # ... F_z > W from z_hi on
    # the last three points in log z (x) and log(F_z / W) (y): the newest is x1, y1
    x0 = math.log(zmax)
    y0 = math.log1p(f[0])
    t0 = f[1]
    xp = 0.0
    yp = 0.0
    p0 = START_POWER if ctx[0][P_FIRST] > 0.5 else START_POWER_LATER
    z1 = zmax * math.exp(-y0 / p0)
    for k in range(START_ITERATIONS):
        if not scaled_residuals(z1, slip, ctx, f):
            return 0.0
        x1 = math.log(z1)
        y1 = math.log1p(f[0]) if f[0] > -1.0 else -math.inf
        power = (y1 - y0) / (x1 - x0) if x1 != x0 else p0
        if not START_POWER_MIN < power < START_POWER_MAX:
            power = p0
        if abs(f[0]) < START_MARGIN:
            jac[0, 0] = power * (1.0 + f[0]) / z1
            jac[1, 0] = (f[1] - t0) / (z1 - math.exp(x0))
            return z1
        if f[0] < 0.0:
            z_lo = max(z_lo, z1)
        else:
            z_hi = min(z_hi, z1)
        zn = 0.0
        if math.isfinite(y1):
            if k > 0 and y1 != y0 and y1 != yp and y0 != yp:
                # inverse quadratic interpolation of x(y) at y = 0 (F_z = W): log F_z is convex in log z
                zn = math.exp(xp * y0 * y1 / ((yp - y0) * (yp - y1)) + x0 * yp * y1 / ((y0 - yp) * (y0 - y1))
                              + x1 * yp * y0 / ((y1 - yp) * (y1 - y0)))
            if not z_lo < zn < z_hi:
                zn = z1 * math.exp(-y1 / power)  # the secant (power law) through the last two
        if not z_lo < zn < z_hi:  # outside the bracket: its geometric mean (or a tenth of its top end)
            zn = math.sqrt(z_lo * z_hi) if z_lo > 0.0 else 0.1 * z_hi
        xp = x0
        yp = y0
        x0 = x1
        y0 = y1
        t0 = f[1]
        z1 = zn
    return 0.0


@kernel
def scaled_residuals(z, slip, ctx, f):
    """(F_z - W) / W and T / (W r) at sinkage z and slip i into f; False if not finite (one evaluation)."""
    prm, table, gx, gw, gq, out, counter, _, _ = ctx
    counter[0] += 1
    load = prm[P_LOAD]
    evaluate(entry_from_sinkage(z, prm), slip, prm, table, gx, gw, gq, out)
    f[0] = (out[O_FZ] - load) / load
    f[1] = out[O_T] / (load * prm[P_R])
    return math.isfinite(f[0]) and math.isfinite(f[1])


@kernel
def fd_jacobian(z, sl, f, zmax, ctx, jac):
    """Forward-difference Jacobian of the scaled residuals at (z, i) (two evaluations); False if not finite."""
    return z_column(z, sl, f, zmax, ctx, jac) and slip_column(z, sl, f, ctx, jac)


@kernel
def z_column(z, sl, f, zmax, ctx, jac):
    """Scaled residuals at (z, i) into f and the z column of the Jacobian by a forward difference (two
    evaluations); False if not finite."""
    fd = np.empty(2)
    hz = FD_STEP * max(z, 1e-4)
    if z + hz > zmax:
        hz = -hz
    if not scaled_residuals(z, sl, ctx, f) or not scaled_residuals(z + hz, sl, ctx, fd):
        return False
    jac[0, 0] = (fd[0] - f[0]) / hz
    jac[1, 0] = (fd[1] - f[1]) / hz
    return True


@kernel
def slip_column(z, sl, f, ctx, jac):
    """The slip column of the Jacobian at (z, i), residuals f there, by a forward difference (one
    evaluation); False if not finite."""
    fd = np.empty(2)
    hs = FD_STEP if sl < 0.0 else -FD_STEP
    if not scaled_residuals(z, sl + hs, ctx, fd):
        return False
    jac[0, 1] = (fd[0] - f[0]) / hs
    jac[1, 1] = (fd[1] - f[1]) / hs
    return True


@kernel
def newton_solve(z0, slip0, zmax, ctx, rtol, result, f, jac):
    """F_z = W, T = 0 by Newton's method on (z, i): forward-difference Jacobian, Broyden updates, step halving.

    True with result = (z, slip, OK) and ``out`` at the root (both residuals <= rtol/10); False if it does
    not settle within NEWTON_ITERATIONS steps or leaves the admissible box 0 < z <= zmax, |i| < SLIP_LIMIT.
    f and jac (2 and 2 x 2) are work arrays; jac ends as the last Broyden estimate.
    """
    if not fd_jacobian(z0, slip0, f, zmax, ctx, jac):
        return False
    return newton_iterate(z0, slip0, f, jac, True, False, zmax, ctx, rtol, result)


@kernel
def newton_iterate(z, sl, f, jac, fresh, synced, zmax, ctx, rtol, result):
    """The Newton-Broyden iteration of newton_solve from (z, i) with residuals f and Jacobian jac (``fresh``:
    jac is a forward difference there, otherwise a failed step first refreshes it; ``synced``: the last
    evaluation, into ``out``, was at (z, i), as it is not after a forward difference)."""
    ftol = newton_tolerance(rtol)
    fn = np.empty(2)
    for _ in range(NEWTON_ITERATIONS):
        if abs(f[0]) <= ftol and abs(f[1]) <= ftol:
            if not synced and not scaled_residuals(z, sl, ctx, f):
                return False
            result[0] = z
            result[1] = sl
            result[2] = OK
            result[4] = 0.0
            return True
        det = jac[0, 0] * jac[1, 1] - jac[0, 1] * jac[1, 0]
        if det == 0.0 or not math.isfinite(det):
            return False
        dz = -(jac[1, 1] * f[0] - jac[0, 1] * f[1]) / det
        ds = -(jac[0, 0] * f[1] - jac[1, 0] * f[0]) / det
        lam = 1.0
        if z + dz > zmax:
            lam = (zmax - z) / dz
            if lam < 1e-3:  # pressed against the deepest sinkage: the wheel may reach the ground
                return ground_solve(zmax, sl, jac[1, 1], ctx, ftol, result)
        if z + lam * dz <= 0.0:
            lam = 0.5 * z / abs(dz)
        if abs(sl + lam * ds) >= SLIP_LIMIT:
            lam = min(lam, 0.5 * (SLIP_LIMIT - abs(sl)) / abs(ds))
        norm = max(abs(f[0]), abs(f[1]))
        accepted = False
        zn = z
        sn = sl
        for _ in range(NEWTON_HALVINGS):
            zn = z + lam * dz
            sn = sl + lam * ds
            if 0.0 < zn <= zmax and scaled_residuals(zn, sn, ctx, fn) and max(abs(fn[0]), abs(fn[1])) < norm:
                accepted = True
                break
            lam *= 0.5
        if not accepted:
            if fresh:
                return False
            # a stale Broyden Jacobian: refresh it at the current point and try again
            if not fd_jacobian(z, sl, f, zmax, ctx, jac):
                return False
            fresh = True
            synced = False
            continue
        # Broyden's (good) update with the step taken
        sz = zn - z
        ss = sn - sl
        yz = fn[0] - f[0] - (jac[0, 0] * sz + jac[0, 1] * ss)
        ys = fn[1] - f[1] - (jac[1, 0] * sz + jac[1, 1] * ss)
        den = sz * sz + ss * ss
        if den > 0.0:
            jac[0, 0] += yz * sz / den
            jac[0, 1] += yz * ss / den
            jac[1, 0] += ys * sz / den
            jac[1, 1] += ys * ss / den
        fresh = False
        synced = True
        z = zn
        sl = sn
        f[0] = fn[0]
        f[1] = fn[1]
    return False


@kernel
def ground_solve(zmax, slip0, dtds, ctx, ftol, result):
    """The deepest sinkage without a load balance: T = 0 in slip at z_max by the secant method, started with
    the slope dT/di. True where F_z < W there, with result = (z_max, slip, GROUND, -, ground force) if the
    ground is within reach (depth <= r_d), else TOO_DEEP; False otherwise (robust_solve decides).
    """
    prm = ctx[0]
    diag = ctx[8]
    if dtds == 0.0 or not math.isfinite(dtds):
        return False
    f = np.empty(2)
    sl = slip0
    if not scaled_residuals(zmax, sl, ctx, f):
        return False
    for _ in range(GROUND_ITERATIONS):
        if abs(f[1]) <= ftol:
            if f[0] >= 0.0:
                return False  # the snow carries the load after all
            result[0] = zmax
            result[1] = sl
            if bed_top(prm) <= prm[P_RD]:
                result[2] = GROUND
                result[4] = -f[0] * prm[P_LOAD]
            else:
                result[2] = TOO_DEEP  # the load cannot be carried whatever the slip
                diag[4] = zmax
                diag[5] = f[0] * prm[P_LOAD]
            return True
        step = -f[1] / dtds
        sn = sl + step
        if abs(sn) >= SLIP_LIMIT:
            return False
        t_old = f[1]
        if not scaled_residuals(zmax, sn, ctx, f):
            return False
        if f[1] != t_old:
            dtds = (f[1] - t_old) / step
        sl = sn
    return False


@kernel
def deepest_settles(zmax, slip0, ctx, rtol, result):
    """Ground or too deep straight from the deepest sinkage (where it is far from carrying the load at the
    guessed slip): the slope dT/di by a forward difference, then ground_solve; False if it does not settle."""
    f = np.empty(2)
    fd = np.empty(2)
    if not scaled_residuals(zmax, slip0, ctx, f):
        return False
    hs = FD_STEP if slip0 < 0.0 else -FD_STEP
    if not scaled_residuals(zmax, slip0 + hs, ctx, fd) or fd[1] == f[1]:
        return False
    dtds = (fd[1] - f[1]) / hs
    return ground_solve(zmax, slip0 - f[1] / dtds, dtds, ctx, newton_tolerance(rtol), result)


@kernel
def newton_tolerance(rtol):
    """Tolerance of the scaled residuals on the fast path: rtol/10 (rtol itself below 1e-10), so that
    equilibria found from different starts agree to ~1e-6 in every field, not only in the residuals."""
    return 0.1 * rtol if rtol >= 1e-10 else rtol


@kernel
def robust_solve(ctx, rtol, slip_guess, z_guess, result):
    """The nested brackets: T(i) = 0 by Brent inside F_z(z) = W by Brent, with the ground and too-deep checks.

    z_guess > 0 (a neighbouring case's sinkage) first tries a tight bracket around it.
    """
    prm, table, gx, gw, gq, out, counter, state, diag = ctx
    load = prm[P_LOAD]
    zmax = max_sinkage(prm)
    ground_possible = bed_top(prm) <= prm[P_RD]
    if 0.0 < z_guess < zmax:
        found, z_lo, f_lo, z_hi, f_hi, slip_hi = bracket_near(z_guess, zmax, ctx)
        if found:
            refine_sinkage(ctx, z_lo, f_lo, z_hi, f_hi, slip_hi, rtol, result, diag)
            return
        state[0] = slip_guess
        state[1] = rtol
    # the deepest admissible sinkage first: if it cannot carry the load, ground regime (or too deep).
    # The bracket ends only need their sign: a coarse torque balance there, a precise one where it matters.
    state[1] = COARSE_RTOL
    f_max = quick_residual(zmax, ctx)
    if f_max < QUICK_MARGIN * load:
        f_max = load_residual(zmax, ctx)
    if f_max < COARSE_MARGIN * load:
        state[1] = rtol
        f_max = load_residual(zmax, ctx)
    status_max = state[2]
    result[3] = counter[0]
    if f_max < 0.0:
        result[0] = zmax
        result[1] = state[0]
        diag[4] = zmax
        diag[5] = f_max
        if not ground_possible:
            result[2] = TOO_DEEP  # the load cannot be carried whatever the slip
        elif status_max == OK or status_max == SLIP_JUMP:
            result[4] = -f_max
            result[2] = GROUND if status_max == OK else GROUND_TORQUE_JUMP
        elif status_max == NO_TORQUE_BALANCE:
            ground_held(zmax, ctx, result)
        else:
            result[2] = status_max
        return
    z_hi = zmax
    f_hi = f_max
    slip_hi = state[0]
    # a shallow sinkage that does not carry the load, shrinking towards zero
    z_lo = SHALLOW_FRACTION * zmax
    state[1] = COARSE_RTOL
    f_lo = quick_residual(z_lo, ctx)
    if f_lo > -QUICK_MARGIN * load:
        f_lo = load_residual(z_lo, ctx)
    for _ in range(SINKAGE_STEPS):
        if f_lo < 0.0:
            break
        z_hi = z_lo
        f_hi = f_lo
        slip_hi = state[0]
        z_lo *= 0.1
        f_lo = load_residual(z_lo, ctx)
    state[1] = rtol
    if f_lo > -COARSE_MARGIN * load:  # too close to call with a coarse torque balance
        f_lo = load_residual(z_lo, ctx)
    if 0.0 <= f_hi < COARSE_MARGIN * load:
        state[0] = slip_hi
        f_hi = load_residual(z_hi, ctx)
        slip_hi = state[0]
    if f_lo >= 0.0:
        result[0] = z_lo
        result[1] = state[0]
        result[2] = NO_LOAD_BALANCE
        result[3] = counter[0]
        return
    refine_sinkage(ctx, z_lo, f_lo, z_hi, f_hi, slip_hi, rtol, result, diag)


@kernel
def ground_held(zmax, ctx, result):
    """The wheel on the ground where no skid in the slip range balances the torque (thin snow under a heavy
    load, docs/model.md E4): the ground turns the wheel as on a bare track, slip 0; the snow layer's forces
    there, the ground carries the rest of the load and the torque (result = (z, 0, GROUND_HELD, -, ground
    force)); ``out`` is left there. Where the layer at slip 0 carries more than the load, the wheel rides on
    it where F_z(z, 0) reaches W (bisection; its side below W), its lugs on the ground, if the layer is
    thinner than the lugs reach below r (P_RDL - P_RD); in a thicker layer the wheel is immobilized
    (NO_TORQUE_BALANCE)."""
    prm, table, gx, gw, gq, out, counter, _, _ = ctx
    load = prm[P_LOAD]
    counter[0] += 1
    evaluate(entry_from_sinkage(zmax, prm), 0.0, prm, table, gx, gw, gq, out)
    result[0] = zmax
    result[1] = 0.0
    result[2] = GROUND_HELD
    f_hi = out[O_FZ] - load
    if f_hi > 0.0:
        if prm[P_DEPTH] > prm[P_RDL] - prm[P_RD]:
            result[2] = NO_TORQUE_BALANCE
        else:
            lo = 0.0
            hi = zmax
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                counter[0] += 1
                evaluate(entry_from_sinkage(mid, prm), 0.0, prm, table, gx, gw, gq, out)
                if out[O_FZ] > load:
                    hi = mid
                else:
                    lo = mid
                if hi - lo < 1e-12 * zmax:
                    break
            if lo > 0.0:  # the side where the layer carries at most the load (the lugs' ground the rest)
                counter[0] += 1
                evaluate(entry_from_sinkage(lo, prm), 0.0, prm, table, gx, gw, gq, out)
                result[0] = lo
            else:
                result[0] = hi
    result[3] = counter[0]
    result[4] = max(load - out[O_FZ], 0.0)


@kernel
def refine_sinkage(ctx, z_lo, f_lo, z_hi, f_hi, slip_hi, rtol, result, diag):
    """Brent's method on a sinkage bracket (f_lo < 0 <= f_hi); fills result like solve_pass_kernel."""
    prm, table, gx, gw, gq, out, counter, state, _ = ctx
    load = prm[P_LOAD]
    state[0] = slip_hi
    state[1] = rtol
    bs = np.empty(11)
    brent_start(bs, z_lo, z_hi, f_lo, f_hi, 1e-15, rtol * load)
    slip_lo = slip_hi  # the torque-balanced slip at each bracket end (warm start of the root's re-evaluation,
    # so that it finds the same torque root where T(i) has several)
    for _ in range(MAX_BRENT):
        x, done = brent_step(bs)
        if done:
            break
        fx = load_residual(x, ctx)
        bs[4] = fx
        if fx < 0.0:
            z_lo = x
            f_lo = fx
            slip_lo = state[0]
        else:
            z_hi = x
            f_hi = fx
            slip_hi = state[0]
        if is_jump(z_lo, z_hi, f_lo, f_hi, JUMP_WIDTH * z_hi, sinkage_slope_max(prm, z_hi), rtol * load):
            break
    diag[4] = z_lo  # the last bracket: where the load function jumps, if it did not converge
    diag[5] = f_lo
    diag[6] = z_hi
    diag[7] = f_hi
    root = bs[1]
    if root == z_lo:
        state[0] = slip_lo
    elif root == z_hi:
        state[0] = slip_hi
    froot = load_residual(root, ctx)  # leave ``out`` and the slip at the root
    # a bracket collapsed below JUMP_WIDTH without a root within the tolerance: F_z(z) jumps there
    jump = load_jumps(froot, z_lo, z_hi, f_lo, f_hi, prm, rtol * load)
    mixed = False
    slip_mix = 0.0
    status_mix = 0.0
    if jump and prm[P_NATURAL] > 0.5 and f_lo < 0.0 <= f_hi:
        # a natural snow: the two sides mixed in the shares that carry the load (docs/model.md M7)
        root, slip_mix, froot, status_mix = mix_load_jump(ctx, z_lo, slip_lo, z_hi, slip_hi)
        mixed = True
    elif jump and root != z_hi:
        # F_z(z) jumps across W: the wheel sits at the jump, on the side where the snow carries the load (E3)
        state[0] = slip_hi
        froot = load_residual(z_hi, ctx)
        root = z_hi
    result[0] = root
    result[1] = slip_mix if mixed else state[0]
    if mixed:
        state[2] = status_mix
    result[3] = counter[0]
    if not balanced(int(state[2])):
        result[2] = state[2]
    elif jump:
        result[2] = SNOW_LOAD_JUMP
    elif abs(froot) > rtol * load:
        # at a jump of T(i) F_z takes one of its two sides' values: the wheel sits at that jump (E3)
        result[2] = SNOW_TORQUE_JUMP if state[2] == SLIP_JUMP else NOT_CONVERGED
    else:
        result[2] = OK if state[2] == OK else SNOW_TORQUE_JUMP


@kernel
def mix_load_jump(ctx, z_lo, slip_lo, z_hi, slip_hi):
    """A natural snow's wheel at a jump of F_z(z) across W (docs/model.md M7): no sinkage carries the load, the
    shallower side too little, the deeper too much, so the wheel passes from one state to the other along the
    rut in the shares that carry it on average, w = -f_lo / (f_hi - f_lo) on the deeper side: ``out`` becomes
    (1 - w) out(z_lo) + w out(z_hi), so F_z is W, T stays 0 (each side's is, or M6's mixture), and the sinkage
    and slip are the same mixture. Where a side's re-evaluation no longer balances its torque or no longer
    brackets W, the deeper side alone (E3). Returns (sinkage, slip, F_z - W, the sides' torque-balance status)."""
    prm, table, gx, gw, gq, out, counter, state, diag = ctx
    state[0] = slip_lo
    f_lo = load_residual(z_lo, ctx)
    i_lo = state[0]
    st_lo = state[2]
    side = out.copy()
    state[0] = slip_hi
    f_hi = load_residual(z_hi, ctx)
    i_hi = state[0]
    st = state[2]
    if not (balanced(int(st_lo)) and balanced(int(st)) and f_lo < 0.0 <= f_hi):
        return z_hi, i_hi, f_hi, st
    w = -f_lo / (f_hi - f_lo)
    blend(side, out, w, out)
    if st_lo == SLIP_JUMP:
        st = SLIP_JUMP
    return (1.0 - w) * z_lo + w * z_hi, (1.0 - w) * i_lo + w * i_hi, out[O_FZ] - prm[P_LOAD], st


@kernel
def bracket_near(z_guess, zmax, ctx):
    """A sinkage bracket around a guess (a neighbouring case's solution): (found, z_lo, f_lo, z_hi, f_hi, slip_hi)."""
    state = ctx[7]
    fg = load_residual(z_guess, ctx)
    if not balanced(int(state[2])):
        return False, 0.0, 0.0, 0.0, 0.0, 0.0
    sg = state[0]
    step = GUESS_STEP * z_guess
    z = z_guess
    f = fg
    for _ in range(GUESS_TRIES):
        if fg < 0.0:
            zn = min(z + step, zmax)
        else:
            zn = max(z - step, 0.0)
        if zn <= 0.0 or zn == z:
            break
        fn = load_residual(zn, ctx)
        if not balanced(int(state[2])):
            break
        if (fn < 0.0) != (fg < 0.0):
            if fg < 0.0:
                return True, z, f, zn, fn, state[0]
            return True, zn, fn, z, f, sg
        z = zn
        f = fn
        sg = state[0]
        step *= 4.0
    state[0] = sg
    return False, 0.0, 0.0, 0.0, 0.0, 0.0
