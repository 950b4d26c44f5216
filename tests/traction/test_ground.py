"""Tyre-ground traction in the ground regime (traction.ground, Brixius 1987 bounded by the compacted snow's
Eq. 74/75 shear strength) against hand calculations."""
import math

import numpy as np
import pytest

from snowwheel.materials.catalogue import resolve_snow
from snowwheel.passes.run import SnowState
from snowwheel.traction import solve_driven
from snowwheel.traction.ground import (FROZEN_SOIL, footprint_length, ground_forces, ground_parameters,
                                       ground_traction_ratios, mobility_number)
from snowwheel.tyre.tyre import resolve_tyre

M1 = np.ascontiguousarray(resolve_snow("M1").shear.kernel_table(), dtype=np.float64)


def test_brixius_ratios_by_hand():
    # Bn = 30, s = 0.15: GT/W - 0.04 = 0.88 (1 - e^-3)(1 - e^-1.125) = 0.88 * 0.950213 * 0.675348 = 0.564717;
    # MR/W - 0.04 = 1/30 + 0.5 * 0.15 / sqrt(30) = 0.033333 + 0.013693 = 0.047026
    mu, rho = ground_traction_ratios(0.15, 30.0)
    assert mu == pytest.approx(0.564717, abs=2e-6)
    assert rho == pytest.approx(0.047026, abs=2e-6)
    # the firm-surface limit (Bn -> infinity): 0.88 (1 - e^-1.5) = 0.683646 at s = 0.2
    assert ground_traction_ratios(0.2, 1e12)[0] == pytest.approx(0.683646, abs=2e-6)


def test_sign_follows_the_slip():
    mu_d, rho_d = ground_traction_ratios(0.1, 200.0)
    mu_b, rho_b = ground_traction_ratios(-0.1, 200.0)
    assert mu_d > 0.0 and mu_b == -mu_d and rho_b == rho_d
    assert ground_traction_ratios(0.0, 200.0)[0] == 0.0
    tyre = resolve_tyre("trelleborg-4.00-8")
    pull, torque = ground_forces(0.0, 800.0, tyre, M1)
    assert torque == 0.0 and pull == pytest.approx(-800.0 * ground_traction_ratios(0.0, _bn(tyre, 800.0))[1])
    pull_b, torque_b = ground_forces(-0.2, 800.0, tyre, M1)
    assert pull_b < 0.0 and torque_b < 0.0  # braked: the ground holds the wheel back
    assert ground_forces(0.2, 0.0, tyre, M1) == (0.0, 0.0)


def _bn(tyre, load):
    # Bn = (CI b d / W)(1 + 5 delta/h)/(1 + 3 b/d) with the tyre's section width and height (3.4 of the dissertation)
    b, h, d = tyre.section_width, tyre.section_height, 2.0 * tyre.radius
    delta = tyre.radius - tyre.deflected_radius
    return FROZEN_SOIL.cone_index * b * d / load * (1.0 + 5.0 * delta / h) / (1.0 + 3.0 * b / d)


def test_mobility_number_of_the_test_tyre():
    tyre = resolve_tyre("trelleborg-4.00-8")
    bn = mobility_number(FROZEN_SOIL.cone_index, tyre.section_width, 2.0 * tyre.radius,
                         tyre.radius - tyre.deflected_radius, tyre.section_height, 1000.0)
    assert bn == pytest.approx(_bn(tyre, 1000.0), rel=1e-12)
    assert bn > 100.0  # frozen ground: the firm-surface end of the Brixius curve


def test_driven_wheel_on_the_ground_gets_the_ground_traction():
    # as printed (no lug hold) M1 0.15 m at i = 0.2 reaches the ground, which carries almost all of the load:
    # the drawbar pull and axle torque are the snow's plus the ground's Brixius forces for G = W - F_z
    st = SnowState(depth=0.15)
    d = solve_driven(snow="M1", load=1300.0, speed=0.42, state=st, slip=0.2, lug_hold=False)
    assert d.regime == "ground" and d.ground_force > 0.9 * 1300.0
    pull, torque = ground_forces(0.2, d.ground_force, resolve_tyre("trelleborg-4.00-8"), M1)
    assert d.components["ground_Fy_N"] == pytest.approx(pull, rel=1e-12)
    assert d.components["ground_torque_Nm"] == pytest.approx(torque, rel=1e-12)
    # G ~ 1300 N on b l_g = 0.0144 m2: sigma_g ~ 90 kPa, M1's Table 10 bound (-7.8 kPa + sigma tan 0.632) / sigma
    # ~ 0.646 < Brixius 0.684: the snow's shear strength sets the ground's traction
    sigma = d.ground_force / ground_parameters(resolve_tyre("trelleborg-4.00-8"))[6]
    cap = (-7.8e3 + sigma * math.tan(0.632)) / sigma
    assert torque == pytest.approx(d.ground_force * cap * 0.1947, rel=1e-9)
    assert 0.6 * d.ground_force < pull < cap * d.ground_force
    snow_pull = d.drawbar_pull - pull
    assert math.isfinite(snow_pull) and snow_pull < 0.0  # the snow alone resists (flow region only)


def _test_tyre_footprint():
    # trelleborg-4.00-8: r = 0.2036862 m, r_d = 0.1946 m (delta = 0.0090862 m), b = 0.12 m (section width);
    # l_g = 2 sqrt(2 r delta - delta^2) = 2 sqrt(0.00370146 - 0.00008256) = 0.120315 m, b l_g = 0.0144378 m2
    return 0.12 * 0.120315


def test_footprint_of_the_test_tyre():
    tyre = resolve_tyre("trelleborg-4.00-8")
    assert footprint_length(tyre.radius, tyre.deflected_radius) == pytest.approx(0.120315, abs=2e-6)
    assert ground_parameters(tyre)[6] == pytest.approx(_test_tyre_footprint(), rel=2e-5)
    # the chord of the circle at r_d from the axle: l_g / 2 = sqrt(r^2 - r_d^2)
    assert footprint_length(0.5, 0.4) == pytest.approx(2.0 * math.sqrt(0.25 - 0.16), rel=1e-12)


def test_snow_bound_binds_at_high_slip():
    # test tyre, G = 1300 N in M1: sigma_g = 1300 / 0.0144378 = 90041 Pa (above 70 kPa: the modified Coulomb row)
    # tau_max = -7800 + 90041 tan(0.632) = -7800 + 90041 * 0.732182 = 58127 Pa; tau/sigma = 0.645556;
    # Brixius at i = 0.2, Bn = 147.5: 0.88 (1 - e^-14.75)(1 - e^-1.5) = 0.683646 > 0.645556: the snow binds
    tyre = resolve_tyre("trelleborg-4.00-8")
    g = 1300.0
    bn = _bn(tyre, g)
    mu_b, rho = ground_traction_ratios(0.2, bn)
    assert mu_b == pytest.approx(0.683646, abs=2e-6)
    pull, torque = ground_forces(0.2, g, tyre, M1)
    assert torque / (g * tyre.rolling_radius) == pytest.approx(0.645556, abs=2e-5)
    assert pull / g == pytest.approx(0.645556 - rho, abs=2e-5)
    pull_b, torque_b = ground_forces(-0.2, g, tyre, M1)  # braked: the same bound, mirrored
    assert torque_b == pytest.approx(-torque, rel=1e-12) and pull_b == pytest.approx(-0.645556 * g - rho * g, rel=1e-3)
    # G = 800 N: sigma_g = 55410 Pa (below 70 kPa: zero-cohesion Coulomb), tau/sigma = tan(0.519) = 0.571235
    assert ground_forces(0.2, 800.0, tyre, M1)[1] / (800.0 * tyre.rolling_radius) == pytest.approx(0.571235, abs=2e-5)


def test_brixius_binds_at_low_slip():
    # test tyre, G = 1300 N in M1, i = 0.1: Brixius 0.88 (1 - e^-0.75) = 0.464317 < the snow's 0.645556
    tyre = resolve_tyre("trelleborg-4.00-8")
    pull, torque = ground_forces(0.1, 1300.0, tyre, M1)
    mu_b, rho = ground_traction_ratios(0.1, _bn(tyre, 1300.0))
    assert mu_b == pytest.approx(0.464317, abs=2e-6)
    assert torque == pytest.approx(1300.0 * 0.464317 * tyre.rolling_radius, rel=1e-5)
    assert pull == pytest.approx(1300.0 * (mu_b - rho), rel=1e-12)


def test_compiled_machine_and_python_wheel_agree_where_the_snow_bound_binds():
    # forwarder-8w in M3 0.4 m: axles 2-4 in the ground regime. At i = 0.2 Brixius gives 0.88 (1 - e^-1.5)
    # = 0.6836 at the firm-surface end, above M3's bound tan(0.426) = 0.4538 (zero-cohesion Coulomb: the same
    # at every sigma_g), so the bound sets the ground's traction. The machine (drive: the compiled chain,
    # machine_at_slip -> ground_pull) with a drawbar load equal to the net pull that the wheels solved one by one
    # give at i = 0.2 (tests/machines/brute_drive.py: solve_driven -> ground_forces per axle in its rut) runs at
    # i = 0.2, to the solvers' tolerance over the net pull's slope there (the net rises up to i = 0.25).
    import sys
    from pathlib import Path

    from snowwheel.machines import drive, resolve_machine

    sys.path.insert(0, str(Path(__file__).parents[1] / "machines"))
    import brute_drive as brute

    m = resolve_machine("forwarder-8w")
    assert ground_traction_ratios(0.2, 1e12)[0] == pytest.approx(0.683646, abs=2e-6)
    assert math.tan(0.426) == pytest.approx(0.453789, abs=2e-6)
    wheels = brute.Chain("forwarder-8w", "M3", 0.4)
    assert [a.regime for a in wheels.run(0.2)] == ["snow", "ground", "ground", "ground"]
    pull = wheels.net(0.2)
    slope = (wheels.net(0.21) - wheels.net(0.19)) / 0.02          # N per unit slip, > 0 below the largest pull
    # 0.2 is the first crossing of the drawbar load: the net is below it at every slip of the grid before
    assert slope > 0.0 and all(wheels.net(s) < pull for s in brute.SLIPS[::4] if s < 0.2)
    res = drive("forwarder-8w", snow="M3", depth=0.4, drawbar_load=pull)
    assert res.verdict == "go" and [a.regime for a in res.axles] == ["snow", "ground", "ground", "ground"]
    assert res.slip == pytest.approx(0.2, abs=1e-5 * m.weight / slope + 1e-6)
    assert sum(a.drawbar_pull for a in res.axles) == pytest.approx(pull, abs=1e-5 * m.weight)
