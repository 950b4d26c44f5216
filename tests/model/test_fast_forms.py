"""The force kernel's sine-cosine forms (docs/model.md Q1) equal the equation-by-equation functions."""
import math

import numpy as np
import pytest

import snowwheel as sw
from snowwheel.contact.width import friction_width, friction_width_closed
from snowwheel.forces import layout as L
from snowwheel.forces.breakpoints import N_DETECT, N_SCAN_COLUMNS, compression_start_angle, shear_limit_angle
from snowwheel.forces.local_pressure import pressure_fast, pressure_fast_at, pressure_from_state, shear_residual_fast
from snowwheel.forces.quadrature import FIRST_PASS_ORDER
from snowwheel.forces.resultants import evaluate
from snowwheel.forces.segments import arc_length, hermite_arc
from snowwheel.forces.state import contact_geometry, delta_at, fast_state, local_state
from snowwheel.forces.switches import width_at, width_parts
from snowwheel.forces.tolerances import ANGLE_TOL, DX, KINK_TOL, RW, RX
from snowwheel.solver.equilibrium import entry_from_sinkage
from snowwheel.solver.pack import pack_parameters, rule as quadrature_rule

TOL = 1e-12


def _case(rng, first):
    snow = sw.snow_types[f"M{rng.integers(1, 7)}"]
    depth = rng.uniform(0.02, 0.3) if first else rng.uniform(0.002, 0.05)
    prm, _ = pack_parameters(snow=snow, tyre=sw.tyres["trelleborg-4.00-8"], load=rng.uniform(500, 2500),
                             speed=0.42, depth=depth, carried_compression=0.0 if first else 0.1, first_pass=first)
    z = rng.uniform(0.05, 1.0) * min(depth, prm[L.P_RD])
    geo = np.empty(L.N_GEO)
    assert contact_geometry(entry_from_sinkage(z, prm), prm, geo)
    return prm, geo, rng.uniform(-0.2, 0.1)


@pytest.mark.parametrize("first", [True, False])
def test_fast_state_equals_the_equation_functions(first):
    rng = np.random.default_rng(7)
    for _ in range(40):
        prm, geo, slip = _case(rng, first)
        for theta in np.linspace(geo[0], geo[1] + 0.2, 37):
            r_R, dr, dy, dz, alpha, beta, delta, z_iR = local_state(theta, slip, prm, geo)
            f = fast_state(theta, slip, prm, geo)
            want = (r_R, math.hypot(dy, dz), math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta),
                    math.sin(delta), math.cos(delta), z_iR, math.sin(theta), math.cos(theta))
            assert f == pytest.approx(want, rel=TOL, abs=TOL)
            assert delta_at(theta, slip, prm, geo) == pytest.approx(delta, abs=TOL)


def test_pressure_and_width_forms_equal_the_equation_functions():
    rng = np.random.default_rng(11)
    n_compared = 0
    for _ in range(40):
        prm, geo, slip = _case(rng, True)
        for theta in np.linspace(geo[0], geo[1], 23)[1:-1]:
            st = local_state(theta, slip, prm, geo)
            s_co = rng.uniform(0.0, 0.1)
            p_ref = pressure_from_state(st[4], st[7], s_co, prm, geo)
            f = fast_state(theta, slip, prm, geo)
            p = pressure_fast(f[2], f[8], s_co, prm, geo)
            assert p == pytest.approx(p_ref, rel=1e-11, abs=1e-9)
            b_com, b_2pi = width_parts(theta, f[10], p_ref, f[6], f[7], f[0], f[8], prm, geo)
            assert max(b_com, b_2pi) == pytest.approx(width_at(theta, p_ref, st[6], st[0], st[7], prm, geo),
                                                      rel=1e-11, abs=1e-13)
            n_compared += 1
    assert n_compared == 40 * 21


@pytest.mark.parametrize("mu", [0.05, 0.2, 0.6])
def test_closed_form_friction_width_equals_eq_24_25_45(mu):
    for delta in np.linspace(0.0, math.pi, 181):
        for a, b in ((0.06, 0.035), (0.07, 0.02)):
            assert friction_width_closed(math.sin(delta), mu, a, b) == pytest.approx(
                friction_width(delta, mu, a, b), rel=1e-12, abs=1e-15)


def test_hermite_arc_between_scan_nodes_matches_the_arc_length():
    """hermite_arc (the refinements' s_co) against the 4-point arc length, between the nodes of the scan:
    within 1e-5 of the whole arc (the worst is near the cycloid's slowest point close to theta_max, where
    ds/dtheta has a sharp minimum; a width switch misplaced by the ~1e-5 rad this allows costs ~1e-10)."""
    rng = np.random.default_rng(13)
    worst = 0.0
    for _ in range(40):
        prm, geo, slip = _case(rng, True)
        nodes = np.linspace(geo[0], geo[1], 6 * 8 + 1)  # about the spacing of the scan's 8-point panels
        s_total = arc_length(geo[0], geo[1], slip, prm, geo, RX, RW)
        for a, b in zip(nodes[:-1], nodes[1:]):
            s_b = arc_length(a, b, slip, prm, geo, RX, RW)
            # the speeds just inside the contact circle, as the scan's end rows take them
            v_a = fast_state(a + ANGLE_TOL, slip, prm, geo)[1]
            v_b = fast_state(b - ANGLE_TOL, slip, prm, geo)[1]
            for x in (a + 0.3 * (b - a), a + 0.7 * (b - a)):
                want = arc_length(a, x, slip, prm, geo, RX, RW)
                worst = max(worst, abs(hermite_arc(x, a, b, 0.0, s_b, v_a, v_b) - want) / s_total)
    assert worst < 1e-5, worst


def _arc(t0, t1, slip, prm, geo, n=64):
    """s_co gained from t0 to t1 by the 4-point rule on n panels (converged to ~1e-14), m."""
    edges = np.linspace(t0, t1, n + 1)
    return sum(arc_length(a, b, slip, prm, geo, RX, RW) for a, b in zip(edges[:-1], edges[1:]))


def _first_pass_state(rng):
    """A random first-pass state about the equilibria: (snow, depth, prm, table, theta_e, slip)."""
    snow = sw.snow_types[f"M{rng.integers(1, 7)}"]
    depth = rng.uniform(0.03, 0.3)
    prm, table = pack_parameters(snow=snow, tyre=sw.tyres["trelleborg-4.00-8"], load=1300.0, speed=0.42,
                                 depth=depth, carried_compression=0.0, first_pass=True)
    theta_e = entry_from_sinkage(rng.uniform(0.3, 1.0) * min(depth, prm[L.P_RD]), prm)
    return snow, depth, prm, table, theta_e, rng.uniform(-0.1, 0.0)


def test_theta_tau_is_a_root_of_eq_44_with_the_exact_arc_length():
    """refine_shear_limit searches with hermite_arc, then polishes with the exact arc length from the scan
    node before it: Eq. 44's residual with that s_co changes sign within 10 KINK_TOL of theta_tau. (The
    scan's own s_co, from 8-point panels, is within ~4e-5 of the converged arc length: docs/model.md.)"""
    rng = np.random.default_rng(17)
    checked = 0
    for _ in range(60):
        snow, depth, prm, table, theta_e, slip = _first_pass_state(rng)
        geo = np.empty(L.N_GEO)
        assert contact_geometry(theta_e, prm, geo)
        t_cs = compression_start_angle(slip, prm, geo)
        if not t_cs < geo[1]:
            continue
        scan = np.empty((N_DETECT * DX.shape[0] + 2, N_SCAN_COLUMNS))
        t_tau, s_tau, _ = shear_limit_angle(t_cs, slip, prm, geo, table, RX, RW, scan)
        if not t_cs < t_tau < geo[1]:
            continue
        offset = s_tau - _arc(t_cs, t_tau, slip, prm, geo)  # the scan's error in s_co there
        assert abs(offset) < 1e-4 * s_tau

        def g(x):
            p, sd, cd = pressure_fast_at(x, _arc(t_cs, x, slip, prm, geo) + offset, slip, prm, geo)
            return shear_residual_fast(p, sd, cd, table)
        h = 10 * KINK_TOL
        assert g(t_tau - h) > 0.0 >= g(t_tau + h), (snow.name, depth, slip, t_tau)
        checked += 1
    assert checked >= 30


def test_the_carried_and_held_s_co_is_the_converged_arc_length():
    """evaluate's s_co(theta_tau) (held pressure, Eq. 61's s_cop) comes from the integration's own segments,
    not the scan's panels: equal to the converged arc length to 1e-9 (measured <= 6e-10, where a skid's slowest
    point lies at theta_max, outside the region's interior), and p(theta_tau) to that s_co."""
    rng = np.random.default_rng(19)
    rule = quadrature_rule(FIRST_PASS_ORDER)
    checked = 0
    for _ in range(60):
        _, _, prm, table, theta_e, slip = _first_pass_state(rng)
        out = np.zeros(L.N_OUT)
        evaluate(theta_e, slip, prm, table, rule.x, rule.w, rule.q, out)
        t_cs, t_tau, t_max = out[L.O_THCS], out[L.O_THTAU], out[L.O_THMAX]
        if not t_cs < t_max:
            continue
        geo = np.empty(L.N_GEO)
        contact_geometry(theta_e, prm, geo)
        s_tau = _arc(t_cs, t_tau, slip, prm, geo, n=1024)
        assert out[L.O_SCOTAU] == pytest.approx(s_tau, rel=1e-9, abs=1e-15)
        if t_tau < t_max:
            assert out[L.O_PTAU] == pytest.approx(pressure_fast_at(t_tau, s_tau, slip, prm, geo)[0], rel=1e-8)
        checked += 1
    assert checked >= 40
