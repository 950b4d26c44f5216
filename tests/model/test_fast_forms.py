"""The force kernel's sine-cosine forms (docs/model.md Q1) equal the equation-by-equation functions."""
import math

import numpy as np
import pytest

import snowwheel as sw
from snowwheel.contact.width import friction_width, friction_width_closed
from snowwheel.forces import layout as L
from snowwheel.forces import resultants as RS
from snowwheel.solver.equilibrium import entry_from_sinkage
from snowwheel.solver.pack import pack_parameters

TOL = 1e-12


def _case(rng, first):
    snow = sw.snow_types[f"M{rng.integers(1, 7)}"]
    depth = rng.uniform(0.02, 0.3) if first else rng.uniform(0.002, 0.05)
    prm, _ = pack_parameters(snow=snow, tyre=sw.tyres["trelleborg-4.00-8"], load=rng.uniform(500, 2500),
                             speed=0.42, depth=depth, carried_compression=0.0 if first else 0.1, first_pass=first)
    z = rng.uniform(0.05, 1.0) * min(depth, prm[L.P_RD])
    geo = np.empty(L.N_GEO)
    assert RS.contact_geometry(entry_from_sinkage(z, prm), prm, geo)
    return prm, geo, rng.uniform(-0.2, 0.1)


@pytest.mark.parametrize("first", [True, False])
def test_fast_state_equals_the_equation_functions(first):
    rng = np.random.default_rng(7)
    for _ in range(40):
        prm, geo, slip = _case(rng, first)
        for theta in np.linspace(geo[0], geo[1] + 0.2, 37):
            r_R, dr, dy, dz, alpha, beta, delta, z_iR = RS.local_state(theta, slip, prm, geo)
            f = RS.fast_state(theta, slip, prm, geo)
            want = (r_R, math.hypot(dy, dz), math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta),
                    math.sin(delta), math.cos(delta), z_iR, math.sin(theta), math.cos(theta))
            assert f == pytest.approx(want, rel=TOL, abs=TOL)
            assert RS.delta_at(theta, slip, prm, geo) == pytest.approx(delta, abs=TOL)


def test_pressure_and_width_forms_equal_the_equation_functions():
    rng = np.random.default_rng(11)
    n_compared = 0
    for _ in range(40):
        prm, geo, slip = _case(rng, True)
        for theta in np.linspace(geo[0], geo[1], 23)[1:-1]:
            st = RS.local_state(theta, slip, prm, geo)
            s_co = rng.uniform(0.0, 0.1)
            p_ref = RS.pressure_from_state(st[4], st[7], s_co, prm, geo)
            f = RS.fast_state(theta, slip, prm, geo)
            p = RS.pressure_fast(f[2], f[8], s_co, prm, geo)
            assert p == pytest.approx(p_ref, rel=1e-11, abs=1e-9)
            b_com, b_2pi = RS.width_parts(theta, f[10], p_ref, f[6], f[7], f[0], f[8], prm, geo)
            assert max(b_com, b_2pi) == pytest.approx(RS.width_at(theta, p_ref, st[6], st[0], st[7], prm, geo),
                                                      rel=1e-11, abs=1e-13)
            n_compared += 1
    assert n_compared == 40 * 21


@pytest.mark.parametrize("mu", [0.05, 0.2, 0.6])
def test_closed_form_friction_width_equals_eq_24_25_45(mu):
    for delta in np.linspace(0.0, math.pi, 181):
        for a, b in ((0.06, 0.035), (0.07, 0.02)):
            assert friction_width_closed(math.sin(delta), mu, a, b) == pytest.approx(
                friction_width(delta, mu, a, b), rel=1e-12, abs=1e-15)
