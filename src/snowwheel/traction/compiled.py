"""The driven wheel at a prescribed slip, and a machine's axles at one driveline slip, in compiled code.

``driven_at_slip`` solves F_z(z, i) = W in sinkage for one packed pass (the scan and bracketed root of
traction.driven, docs/traction.md): cold, exactly that algorithm; warm (a neighbouring slip's or grade's
sinkage as a share of the deepest one), a safeguarded power-law secant from the guess that falls back to
the cold scan wherever it does not settle. ``machine_at_slip`` runs a machine's axles front to rear at
one slip (driven axles by driven_at_slip, towed ones by the towed solver, solver.equilibrium), carrying
each track's rut on (Eq. 60-61, solver.chain.pass_fields). The Python layers (traction.driven,
machines.drive) turn the status codes into results and typed errors.
"""
from __future__ import annotations

import math

import numpy as np

from .._jit import kernel
from ..forces.layout import (O_FY, O_FZ, O_T, O_THCS, O_THMAX, O_THTAU, P_A, P_DEPTH, P_FIRST, P_LOAD, P_NATURAL, P_R,
                             P_R0, P_RD, P_RHOIN, P_SCOP, P_TLIM)
from ..forces.resultants import evaluate
from ..solver import chain as Ch
from ..solver import equilibrium as Eq
from .bound import bounded_wheel, contact_area
from .ground import ground_pull

SCAN_POINTS = 16         # log-spaced sinkages from SCAN_LOW z_max to z_max where F_z = W is first bracketed
SCAN_LOW = 1e-3
SCAN = np.geomspace(SCAN_LOW, 1.0, SCAN_POINTS)
TOP_HEIGHTS = np.array([0.256, 0.128, 0.064, 0.032, 0.016, 0.008, 0.004, 0.002])
"""Heights above the deepest sinkage, m, checked (the highest first, those above TOP_SPAN of it left out) before a
wheel that the deepest sinkage does not carry is put on the ground: F_z(z) can fall across W within millimetres of
the ground (theta_tau jumping to a shear-failure window further forward as the snow left under the wheel thins,
docs/model.md E3), and the wheel stops where the snow first carries it."""
TOP_SPAN = 0.64
"""Heights above this share of the deepest sinkage are not checked (no check shallower than 36 % of it)."""
SAME_ANGLE = 0.05
"""rad: where theta_tau and theta_cs at the shallowest checked sinkage are within this of their values at the deepest,
no window changes between them; F_z rises with z inside a window, so it stays below W there, and the other checks
are not needed (tests/traction/test_driven_jump.py checks the ground answers against all of them)."""
MAX_BRENT = 200
BRENT_XTOL = 1e-15       # the cold root to the last bits (as scipy.optimize.brentq with xtol = rtol = 1e-15)
WARM_STEPS = 10          # secant steps of the warm start before it falls back to the scan
WARM_POWER = 2.0         # F_z ~ z^p for the warm start's first step where no local power is known
POWER_MIN = 0.2
POWER_MAX = 20.0

# status of driven_at_slip (traction.driven maps each to its regime or error)
SNOW = 0             # the snow carries the load at info[0]
GROUND = 1           # even the deepest sinkage does not carry it and the snow is no deeper than r_d
IMMOBILIZED = 2      # ... and the snow is deeper than r_d: the wheel sinks to the axle (info[2]: what F_z carries)
BURIED = 3           # the snow is deeper than r_d + r
NO_LOAD_BALANCE = 4  # F_z > W already at the shallowest scanned sinkage (info[0])
NOT_CONVERGED = 5    # no root and no jump: Brent ended off W (info[0] the root, info[3:5] the bracket, info[2] the residual)
NOT_FINITE = 6       # a force that is not finite
N_INFO = 8           # info: z, evaluations, residual or carried force, bracket lo, hi, local power, at a jump, -
I_JUMP = 6           # info[I_JUMP] = 1: SNOW at a jump of F_z across W, on the side that carries the load (E3)

# status of machine_at_slip per axle (beside the statuses above for driven axles)
TOWED_OK = 10        # towed axle solved (snow or ground regime)
TOWED_STUCK = 11     # towed axle immobilized (TOO_DEEP, NO_TORQUE_BALANCE) or buried
TOWED_ERROR = 12     # towed axle: a numerical failure
BAD_STATE = 13       # the rut's depth left the admissible range (0, 5] m: the Python layer names it
F_GROUND = Ch.FIELDS.index("ground_force")  # fields column of the load the ground carries
R_PASS = Ch.N_RES    # machine_at_slip's res rows: solver.chain's columns, then the pass number
N_RES = Ch.N_RES + 1


@kernel
def load_residual(z, slip, prm, table, gx, gw, gq, out):
    """F_z(z, i) - W (Eq. 55 / 62 against the wheel load) at sinkage z, N; ``out`` holds the kernel's vector."""
    evaluate(Eq.entry_from_sinkage(z, prm), slip, prm, table, gx, gw, gq, out)
    return out[O_FZ] - prm[P_LOAD]


@kernel
def _root(lo, hi, flo, fhi, ftol, slip, prm, table, gx, gw, gq, out, info):
    """Brent's method on [lo, hi] (flo < 0 <= fhi) to |F_z - W| <= ftol or the last bits; out at the root.
    With ftol > 0 it stops at a jump of F_z across W (solver.equilibrium.is_jump: a bracket narrower than
    JUMP_WIDTH z, or steeper than JUMP_SLOPE W / z, both ends far from W). Returns (z, residual, the last
    bracket's end where F_z >= W and its residual)."""
    bs = np.empty(11)
    Eq.brent_start(bs, lo, hi, flo, fhi, BRENT_XTOL, ftol)
    last = hi
    load = prm[P_LOAD]
    for _ in range(MAX_BRENT):
        x, done = Eq.brent_step(bs)
        if done:
            break
        fx = load_residual(x, slip, prm, table, gx, gw, gq, out)
        bs[4] = fx
        info[1] += 1
        last = x
        if fx < 0.0:
            lo = x
            flo = fx
        else:
            hi = x
            fhi = fx
        if ftol > 0.0 and Eq.is_jump(lo, hi, flo, fhi, Eq.JUMP_WIDTH * hi, Eq.sinkage_slope_max(prm, hi), ftol):
            break
    root = bs[1]
    res = bs[4]
    if last != root:
        res = load_residual(root, slip, prm, table, gx, gw, gq, out)
        info[1] += 1
    return root, res, lo, flo, hi, fhi


@kernel
def top_sinkages(zmax):
    """The sinkages _below_deepest checks below a deepest sinkage zmax, m (shallowest first)."""
    return zmax - TOP_HEIGHTS[TOP_HEIGHTS <= TOP_SPAN * zmax]


@kernel
def _below_deepest(f_deep, zmax, slip, prm, table, gx, gw, gq, out, info):
    """Where F_z - W = f_deep < 0 at the deepest sinkage zmax (``out`` there): (-1, z, F_z - W) at the shallowest
    of the top_sinkages where the snow carries the load (the caller scans below it), else (GROUND or
    IMMOBILIZED, 0, 0) with ``out`` back at zmax."""
    deep = out.copy()
    zs = top_sinkages(zmax)
    for j in range(zs.size):
        f = load_residual(zs[j], slip, prm, table, gx, gw, gq, out)
        info[1] += 1
        if math.isfinite(f) and f >= 0.0:
            return -1, zs[j], f
        if j == 0 and abs(out[O_THTAU] - deep[O_THTAU]) <= SAME_ANGLE and \
                abs(out[O_THCS] - deep[O_THCS]) <= SAME_ANGLE:
            break  # one window from the highest check to z_max: F_z < W all the way
    out[:] = deep
    return _short_at_deepest(f_deep, zmax, prm[P_LOAD], Eq.bed_top(prm), prm, info), 0.0, 0.0


@kernel
def _short_at_deepest(f, zmax, load, depth, prm, info):
    """Where F_z - W = f < 0 at the deepest sinkage zmax: IMMOBILIZED (the snow is deeper than r_d; info[2] what
    the snow carries) or GROUND, info[0] = zmax."""
    info[0] = zmax
    if depth > prm[P_RD]:
        info[2] = load + f
        return IMMOBILIZED
    return GROUND


@kernel
def _cold(slip, prm, table, gx, gw, gq, rtol, ftol, out, info):
    """traction.driven's algorithm: F_z - W at the deepest sinkage; where negative, at the top_sinkages (ground or
    immobilized where none carries the load, else the scan below the shallowest that does); then on SCAN
    sinkages up to it, the first sign change refined by Brent."""
    load = prm[P_LOAD]
    zmax = Eq.max_sinkage(prm)
    f_max = load_residual(zmax, slip, prm, table, gx, gw, gq, out)
    info[1] += 1
    info[0] = zmax
    if not math.isfinite(f_max):
        return NOT_FINITE
    if f_max < 0.0:
        st, z_top, f_top = _below_deepest(f_max, zmax, slip, prm, table, gx, gw, gq, out, info)
        if st >= 0:
            return st
        zmax = z_top  # the snow carries the load above the deepest sinkage: the scan below that
        f_max = f_top
    z_lo = zmax * SCAN[0]
    f_lo = load_residual(z_lo, slip, prm, table, gx, gw, gq, out)
    info[1] += 1
    if not math.isfinite(f_lo):
        info[0] = z_lo
        return NOT_FINITE
    if f_lo >= 0.0:
        info[0] = z_lo
        return NO_LOAD_BALANCE
    z_hi = zmax
    f_hi = f_max
    for j in range(1, SCAN_POINTS - 1):
        z = zmax * SCAN[j]
        f = load_residual(z, slip, prm, table, gx, gw, gq, out)
        info[1] += 1
        if not math.isfinite(f):
            info[0] = z
            return NOT_FINITE
        if f >= 0.0:
            z_hi = z
            f_hi = f
            break
        z_lo = z
        f_lo = f
    info[3] = z_lo
    info[4] = z_hi
    z, res, b_lo, b_flo, b_hi, b_fhi = _root(z_lo, z_hi, f_lo, f_hi, ftol, slip, prm, table, gx, gw, gq, out, info)
    tol = rtol * load
    if math.isfinite(res) and Eq.load_jumps(res, b_lo, b_hi, b_flo, b_fhi, prm, tol):
        if prm[P_NATURAL] > 0.5 and b_flo < 0.0 <= b_fhi and mix_load_jump(b_lo, b_hi, slip, prm, table, gx, gw,
                                                                            gq, out, info):
            # a natural snow: the jump's two sides mixed in the shares that carry the load (docs/model.md M7)
            return _settled(info[0], out[O_FZ] - load, z_lo, z_hi, f_lo, f_hi, load, math.inf, info)
        # F_z(z) jumps across W (theta_tau moving between shear-failure windows): the wheel sits at the jump, on
        # the side where the snow carries the load, as the towed wheel does (docs/model.md E3); settled there
        # whatever its residual (the jump's step)
        z = b_hi
        res = load_residual(z, slip, prm, table, gx, gw, gq, out)
        info[1] += 1
        info[I_JUMP] = 1.0
        return _settled(z, res, z_lo, z_hi, f_lo, f_hi, load, math.inf, info)
    return _settled(z, res, z_lo, z_hi, f_lo, f_hi, load, tol, info)


@kernel
def mix_load_jump(z_lo, z_hi, slip, prm, table, gx, gw, gq, out, info):
    """A natural snow's driven wheel at slip i where F_z(z) jumps across W between z_lo and z_hi (docs/model.md
    M7, as solver.equilibrium.mix_load_jump for the towed wheel): ``out`` becomes (1 - w) out(z_lo) + w out(z_hi)
    with w = -f_lo / (f_hi - f_lo), so F_z is W, and info[0] the sinkage (1 - w) z_lo + w z_hi, info[I_JUMP] 1;
    False (``out`` at z_hi) where the sides' re-evaluation no longer brackets W."""
    f_lo = load_residual(z_lo, slip, prm, table, gx, gw, gq, out)
    side = out.copy()
    f_hi = load_residual(z_hi, slip, prm, table, gx, gw, gq, out)
    info[1] += 2
    info[I_JUMP] = 1.0
    if not (f_lo < 0.0 <= f_hi):
        return False
    w = -f_lo / (f_hi - f_lo)
    Eq.blend(side, out, w, out)
    info[0] = (1.0 - w) * z_lo + w * z_hi
    return True


@kernel
def _settled(z, res, lo, hi, flo, fhi, load, tol, info):
    """The status of a root z with residual res found in [lo, hi]: SNOW, or NOT_CONVERGED where F_z jumps
    across W; info[5] gets the log-log slope of F_z across the bracket (the next warm start's power)."""
    info[0] = z
    info[2] = res
    info[3] = lo
    info[4] = hi
    if not math.isfinite(res):
        return NOT_FINITE
    if abs(res) > tol:
        return NOT_CONVERGED
    if flo > -load and fhi > -load and hi > lo:
        q = (math.log1p(fhi / load) - math.log1p(flo / load)) / (math.log(hi) - math.log(lo))
        if POWER_MIN < q < POWER_MAX:
            info[5] = q
    return SNOW


@kernel
def driven_at_slip(prm, table, gx, gw, gq, slip, rtol, ftol, guess, out, info):
    """The driven wheel of packed pass ``prm`` at slip i: F_z(z, i) = W in sinkage (Eq. 55 / 62), the
    shallowest sinkage that carries the load to |F_z - W| <= rtol W; returns the status (SNOW, GROUND,
    IMMOBILIZED, BURIED, NO_LOAD_BALANCE, NOT_CONVERGED, NOT_FINITE) with info (N_INFO: z, evaluations, the
    residual or the load the snow carries, the scan bracket, the local power) and ``out`` at z.

    guess: the sinkage of a neighbouring solve as a share of its deepest sinkage (0 or less: none, the cold
    scan); info[5] on entry: its local power d ln F_z / d ln z (0: none). ftol: the root's own tolerance
    (0: to the last bits, as the scan of traction.driven; at most rtol W).
    """
    for k in range(N_INFO):
        if k != 5:
            info[k] = 0.0
    power = info[5]
    info[5] = 0.0
    if prm[P_DEPTH] > prm[P_RD] + prm[P_R]:
        info[0] = Eq.max_sinkage(prm)
        return BURIED
    if guess > 0.0:
        st = _warm(slip, prm, table, gx, gw, gq, rtol, ftol, guess, power, out, info)
        if st >= 0:
            return st
    return _cold(slip, prm, table, gx, gw, gq, rtol, ftol, out, info)


@kernel
def _warm(slip, prm, table, gx, gw, gq, rtol, ftol, guess, power, out, info):
    """Warm start: power-law secant steps in log z from guess z_max, kept inside the bracket seen; -1 where it
    does not settle within WARM_STEPS, or where the deepest sinkage falls short and a checked sinkage carries the
    load (the caller scans)."""
    load = prm[P_LOAD]
    zmax = Eq.max_sinkage(prm)
    z_floor = zmax * SCAN[0]
    tol = min(ftol, rtol * load) if ftol > 0.0 else 1e-3 * rtol * load
    lo = 0.0       # F_z < W here (0: none seen)
    hi = zmax      # F_z >= W here where hi_known
    hi_known = False
    x0 = min(guess, 1.0) * zmax
    f0 = load_residual(x0, slip, prm, table, gx, gw, gq, out)
    info[1] += 1
    if not math.isfinite(f0):
        return -1
    if x0 >= zmax and f0 < 0.0:
        return _below_deepest(f0, zmax, slip, prm, table, gx, gw, gq, out, info)[0]  # -1: the cold scan
    p = power if POWER_MIN < power < POWER_MAX else WARM_POWER
    y0 = math.log1p(f0 / load) if f0 > -load else -math.inf
    for _ in range(WARM_STEPS):
        if abs(f0) <= tol:
            info[0] = x0
            info[2] = f0
            info[5] = p
            return SNOW
        if f0 < 0.0:
            lo = max(lo, x0)
        else:
            hi = min(hi, x0)
            hi_known = True
        if math.isfinite(y0):
            x1 = x0 * math.exp(min(max(-y0 / p, -1.4), 1.4))
        else:
            x1 = 4.0 * x0
        if not lo < x1 < hi:
            if hi_known and lo > 0.0:
                x1 = math.sqrt(lo * hi)
            elif x1 >= hi:
                x1 = hi  # step to the deepest sinkage (not yet known to carry the load)
            else:
                x1 = max(0.5 * x0, z_floor)
        if x1 <= z_floor and not lo > 0.0:
            return -1
        f1 = load_residual(x1, slip, prm, table, gx, gw, gq, out)
        info[1] += 1
        if not math.isfinite(f1):
            return -1
        if x1 >= zmax and f1 < 0.0:
            return _below_deepest(f1, zmax, slip, prm, table, gx, gw, gq, out, info)[0]
        y1 = math.log1p(f1 / load) if f1 > -load else -math.inf
        if math.isfinite(y0) and math.isfinite(y1) and x1 != x0:
            q = (y1 - y0) / (math.log(x1) - math.log(x0))
            if POWER_MIN < q < POWER_MAX:
                p = q
        x0 = x1
        f0 = f1
        y0 = y1
    return -1


@kernel
def machine_at_slip(prms, table, fx, fw, fq, gx, gw, gq, rtol, ftol, slip, driven, wheels, prev, start, diff_b,
                    bare, fixed, guess, powers, res, outs, fields, status, infos, ground):
    """A machine's axles front to rear at driveline slip i; returns (axles attempted, net pull Sum wheels F_y, N).

    prms (axles x P): each axle's packed pass (its tyre, load, snow), whose depth, s_cop and first-pass flag
    are set here, and the density of the snow it starts on (P_RHOIN). prev[k]: the axle ahead of k on its
    track (-1: k starts its track on start[k] = (depth, s_cop, pass number[, density])). Driven axles (driven[k]) by driven_at_slip from guess[k] / powers[k] (the share of
    the deepest sinkage and the local power of a neighbouring solve, updated here) to |F_z - W| <= ftol W,
    towed ones by the towed solver from its default start (as passes.run.solve_pass); fixed[k]: a towed axle
    whose rows hold its pass already (a track without a driven axle ahead: the same at every slip). Per axle out: res (N_RES: z, slip,
    status, evaluations, ground force, depth, s_cop, pass number), outs (the forces), fields (solver.chain.pass_fields),
    status (SNOW, GROUND, TOWED_OK or the failing status), infos (driven_at_slip's info). A driven axle in the
    ground regime adds the ground's traction for the load the ground carries (traction.ground.ground_pull with
    ground[k] and the snow's shear table, as traction.driven's result does). Stops after the first axle without
    an answer.
    """
    n = prms.shape[0]
    net = 0.0
    result = np.zeros(5)
    diag = np.zeros(8)
    jac = np.empty((2, 2))
    for k in range(n):
        if fixed[k]:
            status[k] = TOWED_OK
            net -= wheels[k] * fields[k, Ch.F_MR]  # a towed wheel resists (E6: bounded below by its bare MR)
            continue
        prm = prms[k]
        if prev[k] >= 0:
            j = prev[k]
            depth = fields[j, 7]
            s_cop = fields[j, 8]
            pass_number = res[j, R_PASS] + 1.0
            prm[P_RHOIN] = Ch.next_pass_density(fields[j, Ch.F_DENSITY_AFTER], fields[j, 6], depth)  # ahead's
        else:
            depth = start[k, 0]
            s_cop = start[k, 1]
            pass_number = start[k, 2]
            if start.shape[1] > 3:
                prm[P_RHOIN] = start[k, 3]  # the track's density where an earlier machine pass left it
        res[k, R_PASS] = pass_number
        res[k, Ch.R_DEPTH] = depth
        res[k, Ch.R_SCOP] = s_cop
        if not (0.0 < depth <= 5.0) or not (0.0 <= s_cop <= 10.0):
            status[k] = BAD_STATE
            return k + 1, net
        prm[P_DEPTH] = depth
        prm[P_SCOP] = s_cop
        prm[P_FIRST] = Ch.first_pass_flag(int(pass_number), s_cop)
        rx, rw, rq = (fx, fw, fq) if prm[P_FIRST] > 0.5 else (gx, gw, gq)
        load = prm[P_LOAD]
        info = infos[k]
        if driven[k]:
            info[5] = powers[k]
            st = driven_at_slip(prm, table, rx, rw, rq, slip, rtol, ftol * load, guess[k], outs[k], info)
            status[k] = st
            if st != SNOW and st != GROUND:
                return k + 1, net
            zmax = Eq.max_sinkage(prm)
            guess[k] = info[0] / zmax
            if info[5] > 0.0:
                powers[k] = info[5]
            res[k, Ch.R_Z] = info[0]
            res[k, Ch.R_SLIP] = slip
            res[k, Ch.R_STATUS] = Eq.GROUND if st == GROUND else Eq.OK
            res[k, Ch.R_EVALS] = info[1]
            res[k, Ch.R_GROUND] = 0.0
        else:
            if depth > prm[P_RD] + prm[P_R]:
                status[k] = TOWED_STUCK
                return k + 1, net
            jac[:, :] = np.nan
            Eq.solve_pass_kernel(prm, table, rx, rw, rq, rtol, Ch.FIRST_SLIP_GUESS, 0.0, jac, result, diag, outs[k])
            for c in range(5):
                res[k, c] = result[c]
            info[1] = result[3]
            s = int(result[2])
            if s == Eq.TOO_DEEP or s == Eq.NO_TORQUE_BALANCE:
                status[k] = TOWED_STUCK
                return k + 1, net
            if not Ch.answered(s):
                status[k] = TOWED_ERROR
                return k + 1, net
            status[k] = TOWED_OK
        if not Ch.pass_fields(res[k], outs[k], prm, load, bare[k], diff_b[k], fields[k]):
            status[k] = NOT_FINITE
            return k + 1, net
        if not driven[k]:
            net -= wheels[k] * fields[k, Ch.F_MR]  # (E6, as AxleResult.drawbar_pull)
            continue
        pull = outs[k, O_FY]
        torque = -outs[k, O_T]
        if status[k] == GROUND:
            g_pull, g_torque = ground_pull(slip, fields[k, F_GROUND], ground[k], table)
            pull += g_pull
            torque += g_torque
        if prm[P_TLIM] > 0.5:  # the driven wheel's bounds (traction.bound), as traction.driven's result
            area = contact_area(Eq.entry_from_sinkage(res[k, Ch.R_Z], prm), outs[k, O_THMAX], prm[P_R], prm[P_A])
            pull = bounded_wheel(pull, torque, prm[P_R0], load, area, table)[0]
        net += wheels[k] * pull
    return n, net
