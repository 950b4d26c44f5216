"""Benchmark of the model (``snowwheel bench``): speed on this machine and the adaptive-quadrature check.

Physics code neither prints nor plots: this returns numbers, the CLI prints them.
"""
from __future__ import annotations

import math
import time

import numpy as np
from scipy import integrate

from .forces import layout as Lay
from .forces.breakpoints import delta_crossings
from .forces.compression import pressure_y, pressure_z
from .forces.local_pressure import pressure_at
from .forces.quadrature import FIRST_PASS_ORDER
from .forces.resultants import evaluate
from .forces.state import contact_geometry, local_state
from .forces.switches import width_at, width_switches
from .kinematics.cycloid import moment_arm
from .passes.run import SnowState, solve_pass, solve_passes
from .solver.pack import pack_parameters, rule
from .validation.compare import solve_matrix


def _best(fn, repeat: int, number: int) -> float:
    fn()
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - t0) / number)
    return best


def adaptive_reference(prm, table, theta_e, slip, t_cs, t_tau, epsrel=1e-11):
    """F_z, F_y, T of Eq. 55-57 by adaptive quadrature (scipy.integrate.quad), nested for s_co (Eq. 28).

    Built from the equation-by-equation functions (local_state, width_at, Eq. 40, 41, 57), not from the
    sine-cosine forms of the fast kernel, so it checks those as well as the fixed rules."""
    geo = np.empty(Lay.N_GEO)
    contact_geometry(theta_e, prm, geo)
    tm = geo[1]

    def speed(t):
        st = local_state(t, slip, prm, geo)
        return math.hypot(st[2], st[3])

    def s_co(t):
        return prm[Lay.P_SCOP] + integrate.quad(speed, t_cs, t, epsabs=0, epsrel=epsrel, limit=200)[0]

    p_tau = pressure_at(t_tau, s_co(t_tau), slip, prm, geo)[0] if t_tau < tm else 0.0

    def parts(t):
        st = local_state(t, slip, prm, geo)
        r_R, alpha, delta = st[0], st[4], st[6]
        p = p_tau if t >= t_tau else pressure_at(t, s_co(t), slip, prm, geo)[0]
        b = width_at(t, p, delta, r_R, st[7], prm, geo)
        return b, r_R, p, alpha

    def fz(t):
        b, r_R, p, a = parts(t)
        return b * r_R * pressure_z(p, a)

    def fy(t):
        b, r_R, p, a = parts(t)
        return b * r_R * pressure_y(p, a)

    def tq(t):
        b, r_R, p, a = parts(t)
        return b * p * moment_arm(t, a, r_R)

    cr = np.empty(3)
    n = delta_crossings(t_cs, tm, slip, prm, geo, cr)
    p_tau = pressure_at(t_tau, s_co(t_tau), slip, prm, geo)[0] if t_tau < tm else 0.0
    ws = np.empty(4)
    nw = width_switches(t_cs, t_tau, p_tau, slip, prm, geo, ws)
    pts = sorted({t_tau, 2 * math.pi, *cr[:n], *ws[:nw]} - {t_cs, tm})
    pts = [p for p in pts if t_cs < p < tm]
    kw = dict(points=pts or None, epsabs=0, epsrel=epsrel, limit=400)
    return (integrate.quad(fz, t_cs, tm, **kw)[0], integrate.quad(fy, t_cs, tm, **kw)[0],
            prm[Lay.P_R] * integrate.quad(tq, t_cs, tm, **kw)[0])


def run_benchmark(repeat: int = 5) -> dict:
    """The figures of the issue, measured in one run on one core."""
    res = solve_passes(snow="M1", tyre="trelleborg-4.00-8", depth=0.15, passes=6)
    p1 = res.passes[0]
    prm, table = pack_parameters(snow=res.snow, tyre=res.tyre, load=res.load, speed=res.speed, depth=0.15,
                                 carried_compression=0.0, first_pass=True)
    R = rule(FIRST_PASS_ORDER)
    out = np.zeros(Lay.N_OUT)

    def force_eval():
        evaluate(p1.entry_angle, p1.slip, prm, table, R.x, R.w, R.q, out)

    t_force = _best(force_eval, repeat, 2000)
    t_pass = _best(lambda: solve_pass(snow=res.snow, tyre=res.tyre, load=res.load, speed=res.speed,
                                      state=SnowState(depth=0.15)), repeat, 20)
    t_case = _best(lambda: solve_passes(snow=res.snow, tyre=res.tyre, depth=0.15, passes=6), repeat, 5)
    t_matrix = _best(solve_matrix, max(1, repeat // 2), 1)
    force_eval()
    model = (out[Lay.O_FZC], out[Lay.O_FYC], out[Lay.O_TC])
    # warm-up: the reference's equation-by-equation kernels compile on their first call
    adaptive_reference(prm, table, p1.entry_angle, p1.slip, out[Lay.O_THCS], out[Lay.O_THTAU], epsrel=1e-3)
    t0 = time.perf_counter()
    ref = adaptive_reference(prm, table, p1.entry_angle, p1.slip, out[Lay.O_THCS], out[Lay.O_THTAU])
    t_ref = time.perf_counter() - t0
    rel = max(abs(m - r) / max(abs(r), 1e-12) for m, r in zip(model, ref))
    return {"force_eval_us": t_force * 1e6, "pass_solve_ms": t_pass * 1e3, "case_6pass_ms": t_case * 1e3,
            "matrix_ms": t_matrix * 1e3, "adaptive_ratio": t_ref / t_force, "adaptive_rel_diff": rel,
            "adaptive_reference_s": t_ref, "force_evaluations_per_pass": p1.iterations}
