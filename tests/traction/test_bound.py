"""Traction bounds (traction.bound, docs/traction.md "Traction bounds"): Mohr-Coulomb on the contact and the
drawbar-pull coefficient of trafficked snow (Diamond & Bader 1955, SIPRE TR 35 pt 1: phi 26-32 deg)."""
import math

import numpy as np
import pytest

from snowwheel.passes.run import SnowState
from snowwheel.traction.bound import DRAWBAR_COEFFICIENT_MAX, bounded_wheel, contact_area
from snowwheel.traction.driven import solve_driven, tractive_efficiency

TAN32 = math.tan(math.radians(32.0))  # 0.62487
COHESIONLESS = np.array([[0.0, 0.0, 0.0, math.tan(0.519)]])   # M1's first Table 10 piece: a_tau = 0
WET = np.array([[0.0, 1.0, 26.8e3, 1.5e-5]])                 # M6's first piece: b_tau = 26.8 kPa


def test_the_bound_is_tan_32_degrees():
    assert DRAWBAR_COEFFICIENT_MAX == pytest.approx(0.62487, abs=1e-5)


def test_mohr_coulomb_cap_on_a_cohesionless_snow():
    # W = 10 kN, r_0 = 0.5 m, M = 4500 N m: H = 9000 N above W tan 32 = 6248.7 N; the excess 2751.3 N leaves both
    # the pull (then 3248.7 N of 6000) and the torque (H r_0)
    pull, torque, code = bounded_wheel(6000.0, 4500.0, 0.5, 10e3, 0.3, COHESIONLESS)
    excess = 9000.0 - 10e3 * TAN32
    assert code == 1
    assert pull == pytest.approx(6000.0 - excess, rel=1e-12)
    assert torque == pytest.approx(0.5 * 10e3 * TAN32, rel=1e-12)
    # the motion resistance H - DP is unchanged
    assert torque / 0.5 - pull == pytest.approx(9000.0 - 6000.0, rel=1e-12)


def test_cohesion_acts_on_the_contact_area_only_and_the_drawbar_coefficient_caps_the_rest():
    # A = 0.2 m2 of M6 (26.8 kPa at p_n = 0): cap = 5360 + 6248.7 = 11608.7 N; H = 11000 N passes, but DP = 10500 N
    # exceeds 0.6249 W = 6248.7 N: the drawbar coefficient acts
    pull, torque, code = bounded_wheel(10500.0, 5500.0, 0.5, 10e3, 0.2, WET)
    assert code == 2
    assert pull == pytest.approx(10e3 * TAN32, rel=1e-12)
    assert torque == pytest.approx(5500.0 - 0.5 * (10500.0 - 10e3 * TAN32), rel=1e-12)
    # a small pull passes untouched
    assert bounded_wheel(1000.0, 700.0, 0.5, 10e3, 0.2, WET) == (1000.0, 700.0, 0)


def test_braking_is_bounded_by_mohr_coulomb_only():
    # H = -9000 N beyond -6248.7 N (cohesionless): the braking force is capped, the resistance adds
    pull, torque, code = bounded_wheel(-12000.0, -4500.0, 0.5, 10e3, 0.3, COHESIONLESS)
    assert code == 1 and torque == pytest.approx(-0.5 * 10e3 * TAN32)
    assert pull == pytest.approx(-12000.0 + (9000.0 - 10e3 * TAN32))


def test_contact_area():
    assert contact_area(5.5, 6.5, 0.4, 0.1) == pytest.approx(0.2 * 0.4 * 1.0)
    assert contact_area(6.5, 6.4, 0.4, 0.1) == 0.0


def test_forwarder_tyre_in_wet_snow_pulls_within_the_bound():
    # issue 23: in M6 the 710/45-26.5 pulled 1.9-3.2 times its load; now DP / W <= tan 32 deg
    load = 28243.152  # forwarder-8w's front wheel, 0.24 * 24 t * g / 2
    for slip in (0.2, 0.5):
        r = solve_driven(snow="M6", tyre="710/45-26.5@220kPa,28.243kN", load=load, speed=1.0,
                         state=SnowState(depth=0.15), slip=slip)
        assert r.drawbar_pull <= TAN32 * load * (1 + 1e-12)
        assert r.traction_bound in ("mohr-coulomb", "drawbar-coefficient")
        assert r.to_json()["traction_bound"] == r.traction_bound


def test_tractive_efficiency_is_defined_only_where_the_axle_gives_drawbar_power():
    # braking axle of issue 23 (TE -9.08): negative pull, or skid, gives no tractive efficiency
    assert math.isnan(tractive_efficiency(-100.0, 50.0, 0.1, 0.3))
    assert math.isnan(tractive_efficiency(100.0, 50.0, -0.1, 0.3))
    assert math.isnan(tractive_efficiency(100.0, -50.0, 0.1, 0.3))
    # 100 N at 0.3 (1 - 0.1) m per radian over 50 N m: 0.54
    assert tractive_efficiency(100.0, 50.0, 0.1, 0.3) == pytest.approx(0.54, rel=1e-9)
