"""The compiled driven wheel at slip (traction.compiled) against an independent root finding.

The reference below scans F_z - W densely, on DENSE = 400 log-spaced sinkages from 1e-3 z_max to the deepest
admissible sinkage z_max (a step of 1.7 % of the sinkage), each force a Python call into the force kernel, and
takes the shallowest sinkage that carries the load: the sign change before it refined by scipy.optimize.brentq.
Where no sinkage of the scan carries the load the wheel goes to the ground (snow no deeper than r_d) or is
immobilized. It uses nothing of the compiled wheel's search (its log-spaced scan, the near-top sinkages of
traction.compiled.top_sinkages, its Brent): both must give the same regime and the same sinkage.
"""
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from snowwheel.errors import EquilibriumError
from snowwheel.forces import layout as Lay
from snowwheel.passes.run import SnowState, SolverOptions, solve_passes
from snowwheel.traction import compiled as Cp
from snowwheel.traction.driven import _solve_at_slip, buried, prepare

RTOL = SolverOptions().rtol
DENSE = 400


def reference(ps, tyre, load, state, slip, options):
    """(regime, sinkage) by a dense scan of F_z - W in sinkage; ('error', kind) where no root can be had."""
    zmax = ps.zmax
    if buried(state.depth, tyre):
        return "immobilized", math.nan
    zs = zmax * np.geomspace(1e-3, 1.0, DENSE)
    fz = lambda x: ps.forces(x, slip)[Lay.O_FZ] - load  # noqa: E731
    f = np.array([fz(z) for z in zs])
    carried = np.flatnonzero(f >= 0.0)
    if carried.size == 0:
        return ("immobilized", zmax) if state.depth > tyre.deflected_radius else ("ground", zmax)
    j = int(carried[0])
    if j == 0:
        return "error", "no_load_balance"
    z = brentq(fz, zs[j - 1], zs[j], xtol=1e-15, rtol=1e-15, maxiter=200)
    return "snow", z  # at a jump of F_z across W too (E3): Brent's bracket collapses on the jump


def _states():
    """(snow, tyre, load, state): virgin snow and the ruts of one and three towed passes ahead."""
    out = []
    for snow, depth in (("M1", 0.15), ("M1", 0.05), ("M3", 0.15), ("M6", 0.15)):
        out.append((snow, "trelleborg-4.00-8", 1300.0, SnowState(depth=depth)))
        ahead = solve_passes(snow=snow, depth=depth, passes=3)
        out += [(snow, "trelleborg-4.00-8", 1300.0, ahead[k].next_state()) for k in (0, 2) if k < len(ahead) and ahead[k].answered]
    out.append(("M3", "710/45-26.5@220kPa,28.2kN", 28.2e3, SnowState(depth=0.4)))
    return out


SLIPS = (-0.3, -0.05, 0.0, 0.03, 0.06, 0.1, 0.2, 0.5, 0.8)


@pytest.mark.parametrize("snow,tyre,load,state", _states(), ids=lambda v: str(getattr(v, "depth", v)))
def test_compiled_root_equals_a_dense_scan(snow, tyre, load, state):
    checked = 0
    for slip in SLIPS:
        ps, ty, w, opt = prepare(snow, tyre, load, 1.0, state, "none", None, slip)
        regime, z_ref = reference(ps, ty, w, state, slip, opt)
        ps2 = prepare(snow, tyre, load, 1.0, state, "none", None, slip)[0]
        try:
            d = _solve_at_slip(ps2, ty, w, state, slip, opt)
        except EquilibriumError as exc:
            assert (regime, z_ref) == ("error", exc.kind), (slip, exc)
            continue
        assert d.regime == regime, slip
        if regime == "immobilized":
            continue
        # the same root: the compiled one meets |F_z - W| <= rtol W, and |dF_z/dz| z >= W / 5 on the grids
        # measured (docs/model.md), so the sinkages agree to 5 rtol relative (a jump of F_z: to the bracket's end)
        assert abs(d.sinkage - z_ref) <= 5 * RTOL * z_ref, (slip, d.sinkage, z_ref)
        if regime == "snow" and not d.discontinuity:
            assert abs(d.vertical_force - w) <= RTOL * w
        checked += 1
    assert checked >= 3


@pytest.mark.parametrize("snow,tyre,load,state", _states()[:6], ids=lambda v: str(getattr(v, "depth", v)))
def test_warm_start_finds_the_cold_root(snow, tyre, load, state):
    """The machine's warm start (a neighbouring slip's sinkage share and local power) lands on the root of the
    cold scan: F_z within the root tolerance of W, the same regime."""
    ps, ty, w, opt = prepare(snow, tyre, load, 1.0, state, "none", None)
    r = ps.rule
    out = np.zeros(Lay.N_OUT)
    info = np.zeros(Cp.N_INFO)
    guess, power = 0.0, 0.0
    ftol = 0.1 * RTOL * w
    warm_evals = cold_evals = 0
    for slip in np.linspace(-0.1, 0.3, 21):
        info[5] = 0.0
        cold = Cp.driven_at_slip(ps.prm, ps.table, r.x, r.w, r.q, slip, RTOL, 0.0, 0.0, out, info)
        z_cold, cold_evals = info[0], cold_evals + info[1]
        info[5] = power
        warm = Cp.driven_at_slip(ps.prm, ps.table, r.x, r.w, r.q, slip, RTOL, ftol, guess, out, info)
        warm_evals += info[1]
        assert warm == cold, slip
        if warm == Cp.SNOW:
            assert abs(out[Lay.O_FZ] - w) <= ftol
            # |dF_z/dz| z >= W / 5 on the grids measured (docs/model.md): the sinkage to 5 ftol / W relative
            assert abs(info[0] - z_cold) <= 5 * ftol / w * z_cold
        if warm in (Cp.SNOW, Cp.GROUND):
            guess, power = info[0] / ps.zmax, info[5] or power
    assert warm_evals <= cold_evals
