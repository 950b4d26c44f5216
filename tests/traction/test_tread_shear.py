"""Tread shear sub-models (docs/traction.md "Tread shear"): the kernel's tau/tau_max against Eq. 73's
reference implementation and Janosi-Hanamoto by hand, and what they do to the wheel."""
import pytest

from snowwheel.errors import InputError
from snowwheel.forces.local_pressure import tread_shear_ratio
from snowwheel.measurements.shear import oida_shear
from snowwheel.passes.run import SnowState
from snowwheel.traction import TreadShear, solve_driven, solve_driven_torque

W = 1300.0
ST = SnowState(depth=0.15)


@pytest.mark.parametrize("j", [1e-4, 2e-3, 4e-3, 1e-2, 5e-2])
def test_oida_ratio_is_eq73_over_tau_max(j):
    assert tread_shear_ratio(j, 2.0, 4e-3, 0.7) == pytest.approx(float(oida_shear(j, 1.0, 4e-3, 0.7)), rel=1e-12)
    assert tread_shear_ratio(-j, 2.0, 4e-3, 0.7) == -tread_shear_ratio(j, 2.0, 4e-3, 0.7)


def test_oida_hump_and_residual():
    assert tread_shear_ratio(4e-3, 2.0, 4e-3, 0.7) == pytest.approx(1.0, abs=1e-9)  # tau_max at j = K_w
    assert tread_shear_ratio(1.0, 2.0, 4e-3, 0.7) == pytest.approx(0.7, abs=1e-9)   # residual K_r tau_max


def test_janosi_hanamoto_by_hand():
    # 1 - exp(-j/K): j = K gives 1 - 1/e = 0.632121
    assert tread_shear_ratio(0.02, 1.0, 0.02, 0.0) == pytest.approx(0.632121, abs=1e-6)
    assert tread_shear_ratio(-0.02, 1.0, 0.02, 0.0) == pytest.approx(-0.632121, abs=1e-6)


def _gt(ts, slip=0.1):
    return solve_driven(snow="M1", load=W, speed=0.42, state=ST, slip=slip, tread_shear=ts).gross_traction


def test_tread_shear_replaces_the_tangential_part_past_theta_tau():
    # a stiff Janosi-Hanamoto snow (K = 0.1 mm) mobilises tau_max at once, a very soft one (K = 1 m) almost
    # nothing past theta_tau: the gross traction orders accordingly, with "none" (the bounded held pressure)
    # between them or at the stiff end
    stiff = _gt(TreadShear(model="janosi-hanamoto", k=1e-4))
    soft = _gt(TreadShear(model="janosi-hanamoto", k=1.0))
    none = _gt("none")
    assert soft < none <= stiff + 1e-6 * W
    assert stiff - soft > 0.02 * W


def test_tread_shear_moves_the_towed_point():
    # the towed point of the driven wheel (M = 0): -0.0246 without, -0.0215 with K = 20 mm (measured)
    base = solve_driven_torque(snow="M1", load=W, speed=0.42, state=ST, torque=0.0)
    jh = solve_driven_torque(snow="M1", load=W, speed=0.42, state=ST, torque=0.0,
                             tread_shear=TreadShear(model="janosi-hanamoto", k=0.02))
    assert jh.slip - base.slip > 0.001
    assert abs(jh.motion_resistance - base.motion_resistance) < 0.01 * base.motion_resistance


@pytest.mark.parametrize("ts,field", [(TreadShear(model="oida", k=4e-3), "tread_shear.k_r"),
                                      (TreadShear(model="janosi-hanamoto"), "tread_shear.k"),
                                      ("oida", "tread_shear.k"), ("grip", "tread_shear")])
def test_missing_parameters_are_named(ts, field):
    with pytest.raises(InputError) as exc:
        solve_driven(snow="M1", load=W, speed=0.42, state=ST, slip=0.1, tread_shear=ts)
    assert exc.value.field == field
