"""The equilibrium: residuals, quadrature convergence, the adaptive reference, the regimes and the errors."""
import dataclasses
import json
import math

import numpy as np
import pytest

import snowwheel as sw
from snowwheel.bench import adaptive_reference
from snowwheel.forces import layout as L
from snowwheel.forces.breakpoints import compression_start_angle
from snowwheel.forces.quadrature import DEFAULT_ORDER, FIRST_PASS_ORDER
from snowwheel.forces.resultants import evaluate, flow_shear_integrals
from snowwheel.forces.state import contact_geometry
from snowwheel.passes.run import SnowState, SolverOptions, depth_adjustment, ellipse_mean_height
from snowwheel.solver.equilibrium import entry_from_sinkage
from snowwheel.solver.pack import pack_parameters, rule
from snowwheel.validation import published as P


@pytest.fixture(scope="module")
def m1():
    return sw.solve_passes(snow="M1", depth=0.15, passes=6)


def test_every_returned_equilibrium_meets_the_tolerance():
    for name, depth in P.VALIDATION_CASES:
        res = sw.solve_passes(snow=name, depth=depth)
        for p in res.passes:
            assert abs(p.residual_force) <= 1e-6 * res.load * 1.0001
            assert abs(p.residual_torque) <= 1e-6 * res.load * res.tyre.radius * 1.0001
            assert p.iterations > 0


def _forces(res, k, order):
    p = res.passes[k]
    prm, table = pack_parameters(snow=res.snow, tyre=res.tyre, load=res.load, speed=res.speed, depth=p.depth,
                                 carried_compression=p.carried_in, first_pass=k == 0)
    R = rule(order)
    out = np.zeros(L.N_OUT)
    evaluate(p.entry_angle, p.slip, prm, table, R.x, R.w, R.q, out)
    return prm, table, out


def _scaled(res, k, order):
    """(F_z / W, F_y / W, T / (W r)) at pass k's equilibrium with an ``order``-point rule."""
    prm, _, out = _forces(res, k, order)
    return np.array([out[L.O_FZ], out[L.O_FY], out[L.O_T] / prm[L.P_R]]) / res.load


@pytest.mark.parametrize("name,depth", P.VALIDATION_CASES)
def test_quadrature_convergence_study_sizes_the_rules(name, depth):
    """FIRST_PASS_ORDER (12) points per segment on the first pass and DEFAULT_ORDER (24) on later passes
    against a 96-point reference at every equilibrium of the validation matrix: to 1e-9 of W, three orders
    below the solver's rtol (measured: first passes <= 5e-11, later passes <= 2e-11; at the equilibria of 150
    random cases <= 7e-10 and <= 6e-10); the error falls with the order (down to round-off, 1e-12). Later
    passes need more points: the compacted snow's pressure (Eq. 39) nears its log singularity."""
    res = sw.solve_passes(snow=name, depth=depth, passes=6)
    for k in range(6):
        ref = _scaled(res, k, 96)
        orders = (6, 8, FIRST_PASS_ORDER) if k == 0 else (8, 16, DEFAULT_ORDER)
        errs = [np.abs(_scaled(res, k, order) - ref).max() for order in orders]
        assert errs[2] < 1e-9, (name, depth, k + 1, errs)
        assert errs[2] <= max(errs[1], 1e-12) and errs[1] <= max(errs[0], 1e-12), (name, depth, k + 1, errs)


def test_the_flow_sector_rule_reaches_round_off():
    """The flow sector (Eq. 52-54) is integrated with a fixed 8-point rule per segment between its switches:
    against 96 points at every equilibrium of the matrix with a flow sector, to 1e-14 of W (measured
    <= 5e-16)."""
    seen = 0
    for name, depth in P.VALIDATION_CASES:
        res = sw.solve_passes(snow=name, depth=depth, passes=6)
        for k, p in enumerate(res.passes):
            prm, table = pack_parameters(snow=res.snow, tyre=res.tyre, load=res.load, speed=res.speed,
                                         depth=p.depth, carried_compression=p.carried_in, first_pass=k == 0)
            geo = np.empty(L.N_GEO)
            contact_geometry(p.entry_angle, prm, geo)
            t_cs = compression_start_angle(p.slip, prm, geo)
            if not t_cs > p.entry_angle:
                continue
            seen += 1
            scale = 2.0 * prm[L.P_SC] * prm[L.P_CFT] * prm[L.P_A] / res.load
            parts = [np.array(flow_shear_integrals(p.entry_angle, t_cs, p.slip, prm, geo, table, r.x, r.w))
                     for r in (rule(8), rule(96))]
            got, ref = (np.array([q[0], q[1], q[2]]) * q[3] * scale for q in parts)
            assert np.abs(got - ref).max() < 1e-14, (name, depth, k + 1, got, ref)
    assert seen >= 8


@pytest.mark.parametrize("name", ["M1", "M6"])
def test_fixed_rule_matches_adaptive_quadrature(name):
    res = sw.solve_passes(snow=name, depth=0.15, passes=1)
    prm, table, out = _forces(res, 0, FIRST_PASS_ORDER)
    p1 = res.passes[0]
    ref = adaptive_reference(prm, table, p1.entry_angle, p1.slip, out[L.O_THCS], out[L.O_THTAU])
    for got, want in zip((out[L.O_FZC], out[L.O_FYC], out[L.O_TC]), ref):
        assert got == pytest.approx(want, rel=1e-6)


@pytest.mark.parametrize("name", ["M1", "M5"])
def test_a_neighbours_guess_changes_the_speed_not_the_equilibrium(name):
    """solve_passes(guess=...) starts each pass from the neighbour's sinkage, slip and Jacobian: the same
    equilibria (to what rtol implies, 1e-6 of W in F_z) in fewer force evaluations."""
    near = sw.solve_passes(snow=name, depth=0.152, load=1310.0)
    cold = sw.solve_passes(snow=name, depth=0.15)
    warm = sw.solve_passes(snow=name, depth=0.15, guess=near)
    for c, w in zip(cold.passes, warm.passes):
        assert w.regime == c.regime
        assert abs(w.residual_force) <= 1e-6 * 1300.0 * 1.0001
        # sinkage and slip within what the tolerances allow, carried along the chain of passes
        assert w.sinkage == pytest.approx(c.sinkage, rel=1e-4)
        assert w.slip == pytest.approx(c.slip, abs=1e-5)
    assert sum(p.iterations for p in warm.passes) < sum(p.iterations for p in cold.passes)


def test_the_kept_jacobian_is_the_residuals_derivative(m1):
    """PassResult.jacobian (the solver's last Broyden estimate) against central differences of the scaled
    residuals at the equilibrium: within 20 % entry by entry, the determinant's sign the same, on every pass
    whose residuals have no jump within the last Newton steps (secants over +-1e-3 in slip and z/1e3 within
    20 % of the local derivative; M1 pass 2 has a jump of F_z 0.027 W at +5e-4 in slip, which Broyden's
    secant spans)."""
    checked = 0
    for k in range(6):
        p = m1.passes[k]
        assert len(p.jacobian) == 4
        prm, table = pack_parameters(snow=m1.snow, tyre=m1.tyre, load=m1.load, speed=m1.speed, depth=p.depth,
                                     carried_compression=p.carried_in, first_pass=k == 0)
        R = SolverOptions().rule_for(prm[L.P_FIRST])
        out = np.zeros(L.N_OUT)

        def f(z, i):
            evaluate(entry_from_sinkage(z, prm), i, prm, table, R.x, R.w, R.q, out)
            return np.array([out[L.O_FZ] - m1.load, out[L.O_T] / prm[L.P_R]]) / m1.load
        hz, hi = 1e-6 * p.sinkage, 1e-6
        fd = np.column_stack([(f(p.sinkage + hz, p.slip) - f(p.sinkage - hz, p.slip)) / (2 * hz),
                              (f(p.sinkage, p.slip + hi) - f(p.sinkage, p.slip - hi)) / (2 * hi)])
        wide = [np.column_stack([(f(p.sinkage + s * 1e3 * hz, p.slip) - f(p.sinkage, p.slip)) / (s * 1e3 * hz),
                                 (f(p.sinkage, p.slip + s * 1e3 * hi) - f(p.sinkage, p.slip)) / (s * 1e3 * hi)])
                for s in (-1.0, 1.0)]
        if any(np.any(np.abs(w - fd) > 0.2 * np.abs(fd).max(axis=1, keepdims=True)) for w in wide):
            continue  # a jump of the model within the last steps (docs/model.md E3)
        checked += 1
        jac = np.reshape(p.jacobian, (2, 2))
        assert np.all(np.abs(jac - fd) <= 0.2 * np.abs(fd).max(axis=1, keepdims=True)), (k + 1, jac, fd)
        assert np.sign(np.linalg.det(jac)) == np.sign(np.linalg.det(fd))
    assert checked >= 4


def test_profile_integrates_to_the_solver_forces(m1):
    prof = sw.contact_profile(m1, 1, n=4001)
    fz = np.trapezoid(prof.width * prof.radius * prof.p_z, prof.theta)
    assert fz == pytest.approx(m1.passes[0].components["compression_Fz_N"], rel=2e-3)
    assert prof.pressure[0] == 0.0 and prof.pressure.max() > 1e5


def test_force_balance_and_motion_resistance_bookkeeping(m1):
    for p in m1.passes:
        c = p.components
        assert p.vertical_force == pytest.approx(c["compression_Fz_N"] + c["flow_shear_Fz_N"])
        assert -p.horizontal_force == pytest.approx(p.motion_resistance)
        assert p.horizontal_force == pytest.approx(c["compression_Fy_N"] + c["flow_shear_Fy_N"] + c["flow_Fy_N"]
                                                   + c["internal_Fy_N"])
        assert c["internal_Fy_N"] == pytest.approx(-0.04 * 1300.0)
        # the snow-induced part from the components (not the reported value, which a clamp keeps >= 0.04 W):
        # M1 0.15 m resists on every pass, unbounded (docs/model.md E6 bounds only shallow wet snow)
        snow_part = -(c["compression_Fy_N"] + c["flow_shear_Fy_N"] + c["flow_Fy_N"])
        assert snow_part > 0.0 and "motion_resistance_bounded" not in p.flags
        assert p.motion_resistance_coefficient == pytest.approx(0.04 + snow_part / 1300.0, rel=1e-9)
        assert p.final_length == pytest.approx(p.depth - p.sinkage)


def test_a_solved_pass_is_the_dataclass_it_claims(m1):
    """PassResult._from_kernel skips the frozen __init__: every field is set, of the declared kind, and the
    object equals one built through __init__ from the same values."""
    names = {f.name for f in dataclasses.fields(sw.PassResult)}
    for p in m1.passes:
        assert set(vars(p)) == names
        rebuilt = sw.PassResult(**{n: getattr(p, n) for n in names})
        assert rebuilt == p and rebuilt.components == p.components and rebuilt.jacobian == p.jacobian
        assert isinstance(p.iterations, int) and isinstance(p.pass_number, int) and p.regime in ("snow", "ground")
        assert all(type(v) is float for v in p.components.values())
        with pytest.raises(dataclasses.FrozenInstanceError):
            p.slip = 0.0


def test_passes_chain_eq58_61(m1):
    diff_b = depth_adjustment(m1.tyre)
    # Eq. 58 at theta_max: undeformed ellipse a = 0.06, b = 0.035 over half of b_2pi = 0.03 m (hand integral)
    x, a, b = 0.03, 0.06, 0.035
    expect = b / a * 0.5 * (x * math.sqrt(a * a - x * x) + a * a * math.asin(x / a)) / x
    assert ellipse_mean_height(x, a, b) == pytest.approx(expect)
    assert diff_b == pytest.approx(b - expect)
    for prev, nxt in zip(m1.passes, m1.passes[1:]):
        assert nxt.depth == pytest.approx(prev.final_length + diff_b)
        assert nxt.carried_in == pytest.approx(prev.carried_compression)


def test_trailing_angle_is_the_tyres(m1):
    assert all(p.trailing_angle == pytest.approx(6.583, abs=1e-12) for p in m1.passes)


def test_ground_regime_is_reported_not_raised():
    res = sw.solve_passes(snow="M1", depth=0.05, passes=3)
    for p in res.passes:
        assert p.regime == "ground"
        assert p.ground_force > 0 and p.vertical_force + p.ground_force == pytest.approx(1300.0)
        assert p.sinkage == pytest.approx(p.depth)


def test_an_equilibrium_at_a_jump_is_answered_with_both_sides():
    """M2, 0.2 m, 1300 N, pass 3: F_z(z) jumps across W (theta_tau moving to another shear-failure window);
    the wheel sits at the jump, flagged, with the residuals on both sides (docs/model.md E3). Before, the
    solve raised not_converged and discarded passes 1-2."""
    res = sw.solve_passes(snow="M2", depth=0.2, load=1300.0, passes=4)
    p = res.passes[2]
    assert [q.regime for q in res.passes] == ["snow"] * 4
    assert p.flags[0] == "discontinuity" and p.discontinuity["variable"] == "sinkage"
    (z_lo, z_hi), (f_lo, f_hi) = p.discontinuity["bracket"], p.discontinuity["residuals"]
    assert z_hi - z_lo < 1e-4 * z_hi and z_lo <= p.sinkage <= z_hi
    assert f_lo < -1.0 and f_hi > 1.0  # both sides miss the 1.3e-3 N tolerance: no root exists
    # the side returned: here T(i) jumps across 0 too (theta_tau 6.297 -> 6.484 rad between slips -0.03087 and
    # -0.03037), and the torque balance sits at that jump, so F_z - W is one of the bracket's two values
    assert min(abs(p.residual_force - f_lo), abs(p.residual_force - f_hi)) < 0.05
    assert abs(p.residual_torque) < 0.01 * 1300.0 * res.tyre.radius
    assert p.to_json()["discontinuity"]["residual_unit"] == "N"


def test_m1_at_017_m_is_answered_on_every_pass():
    """The case of issue 17 (not_converged at pass 2, pass 1 discarded): six answered passes now."""
    res = sw.solve_passes(snow="M1", depth=0.17)
    assert len(res.passes) == 6 and not res.immobilized
    for p in res.passes:
        assert p.regime in ("snow", "ground")
        if "discontinuity" not in p.flags:
            assert abs(p.residual_force) <= 1.0001e-6 * 1300.0


def test_an_immobilized_wheel_is_an_answer():
    """M3, 0.2 m (deeper than r_d = 0.1946 m), 2000 N: the snow cannot carry the load with the wheel sunk to
    the axle. Before, too_deep was raised; now the pass is 'immobilized' with its reason, and the numbers
    without meaning are JSON null."""
    res = sw.solve_passes(snow="M3", depth=0.2, load=2000.0)
    assert res.immobilized and len(res.passes) == 1
    p = res.passes[0]
    assert p.regime == "immobilized" and p.flags == ("too_deep",) and res.immobilized_kind == "too_deep"
    assert res.reason == p.reason and p.reason.startswith("sinks to the axle: the snow carries ")
    assert p.reason.endswith("of the 2 000 N load at full sinkage (194.6 mm)")
    carried = float(p.reason.split("carries ")[1].split(" N")[0].replace(" ", ""))
    assert 1000.0 < carried < 2000.0
    js = p.to_json()
    assert js["regime"] == "immobilized" and js["sinkage_m"] is None and js["rut_depth_m"] is None
    assert p.depth == 0.2 and js["iterations"] > 0
    d = json.loads(json.dumps(res.to_dict(), allow_nan=False))
    assert d["immobilized"] is True and d["reason"] == p.reason


def test_an_immobilized_pass_has_no_contact_profile():
    res = sw.solve_passes(snow="M3", depth=0.2, load=2000.0)
    with pytest.raises(sw.InputError) as ei:
        sw.contact_profile(res, 1)
    assert ei.value.field == "pass_number" and "immobilized" in str(ei.value)


def test_deeper_than_the_wheel_is_answered_not_refused():
    """0.5 m of snow on the test tyre (r_d + r = 0.398 m), refused as bad input before: immobilized."""
    from snowwheel.passes.run import case_limits
    res = sw.solve_passes(snow="M1", depth=0.5)
    assert res.immobilized and "sinks to the axle" in res.reason
    lo, hi, unit = case_limits(sw.tyres["trelleborg-4.00-8"])["depth"]
    assert lo == 0.0 and hi >= 5.0 and unit == "m"


def test_a_non_finite_force_is_an_error_not_a_silent_nan():
    from snowwheel.passes.run import _pass_result
    from snowwheel.solver import chain as Ch
    tyre = sw.tyres["trelleborg-4.00-8"]
    prm, _ = pack_parameters(snow=sw.snow_types["M1"], tyre=tyre, load=1300.0, speed=0.42, depth=0.15,
                             carried_compression=0.0, first_pass=True)
    row = np.zeros(Ch.N_RES)
    row[Ch.R_Z], row[Ch.R_SLIP], row[Ch.R_DEPTH] = 0.13, -0.04, 0.15
    out = np.zeros(L.N_OUT)
    fields = np.zeros(Ch.N_FIELDS)
    assert Ch.pass_fields(row, out, prm, 1300.0, 0.04, 0.01, fields)
    out[L.O_FY] = np.nan
    assert not Ch.pass_fields(row, out, prm, 1300.0, 0.04, 0.01, fields)
    row[Ch.R_STATUS] = Ch.NOT_FINITE
    with pytest.raises(sw.EquilibriumError) as ei:
        _pass_result(prm, tyre=tyre, pass_number=1, options=SolverOptions(), result=row, diag=np.zeros(8), out=out,
                     jac=np.full(4, np.nan), fields=fields, original_depth=0.15)
    assert ei.value.kind == "not_converged" and "non-finite" in str(ei.value)


def test_a_not_converged_solve_is_a_typed_error_with_diagnostics():
    """EquilibriumError is kept for numerical failures: a solve stopped after one force evaluation."""
    from snowwheel.passes.run import _pass_result
    from snowwheel.solver import chain as Ch
    from snowwheel.solver import equilibrium as E
    tyre = sw.tyres["trelleborg-4.00-8"]
    prm, _ = pack_parameters(snow=sw.snow_types["M1"], tyre=tyre, load=1300.0, speed=0.42, depth=0.15,
                             carried_compression=0.0, first_pass=True)
    row = np.zeros(Ch.N_RES)
    row[Ch.R_Z], row[Ch.R_STATUS], row[Ch.R_DEPTH] = 0.13, E.NOT_CONVERGED, 0.15
    diag = np.array([0.0, 0.0, 0.0, 0.0, 0.12, -5.0, 0.14, 7.0])
    with pytest.raises(sw.EquilibriumError) as ei:
        _pass_result(prm, tyre=tyre, pass_number=1, options=SolverOptions(), result=row, diag=diag,
                     out=np.zeros(L.N_OUT), jac=np.full(4, np.nan), fields=np.zeros(Ch.N_FIELDS), original_depth=0.15)
    assert ei.value.kind == "not_converged"
    assert "bracket 0.12 .. 0.14" in str(ei.value) and ei.value.diagnostics.residuals == (-5.0, 7.0)


@pytest.mark.parametrize("kwargs,field", [
    (dict(depth=0.0), "depth"), (dict(depth=-0.1), "depth"), (dict(depth=6.0), "depth"),
    (dict(depth=0.15, load=0.0), "load"), (dict(depth=0.15, load=float("nan")), "load"),
    (dict(depth=0.15, speed=-1.0), "speed"), (dict(depth=0.15, passes=0), "passes"),
])
def test_bad_input_names_the_field(kwargs, field):
    with pytest.raises(sw.InputError) as ei:
        sw.solve_passes(snow="M1", **kwargs)
    assert ei.value.field == field and "allowed" in str(ei.value)


def test_solve_pass_takes_a_state_and_returns_the_next():
    p = sw.solve_pass(snow="M2", tyre="trelleborg-4.00-8", load=1300.0, speed=0.42, state=SnowState(depth=0.15))
    nxt = p.next_state()
    assert nxt.pass_number == 2 and nxt.depth == pytest.approx(p.next_depth)
    q = sw.solve_pass(snow="M2", tyre="trelleborg-4.00-8", load=1300.0, speed=0.42, state=nxt)
    assert q.sinkage < p.sinkage and q.pass_number == 2
    with pytest.raises(sw.InputError):
        SolverOptions(rtol=0.5)


def test_results_frame_and_json(m1):
    df = m1.to_frame()
    assert list(df.index) == [1, 2, 3, 4, 5, 6]
    assert {"sinkage_m", "slip", "motion_resistance_coefficient", "iterations"} <= set(df.columns)
    assert "jacobian" not in df.columns and "components" not in df.columns
    d = m1.to_dict()
    assert d["snow"] == "M1" and d["depth_m"] == 0.15 and len(d["passes"]) == 6
    keys = {"pass", "regime", "entry_angle_rad", "compression_start_angle_rad", "shear_limit_angle_rad",
            "trailing_angle_rad", "slip", "sinkage_m", "final_length_m", "next_depth_m", "carried_compression_m",
            "vertical_force_N", "horizontal_force_N", "torque_Nm", "motion_resistance_N",
            "motion_resistance_coefficient", "flow_resistance_share", "flow_sector_rad", "compressive_sector_rad",
            "iterations"}
    assert keys <= set(d["passes"][0])
