"""Snow sub-models (Eq. 30-39, 74-79) and the one conformance test every swappable implementation passes."""
import math

import numpy as np
import pytest

from snowwheel.errors import InputError, UnknownNameError
from snowwheel.forces.compression import compression_pressure, shear_strength
from snowwheel.materials import (ConstantFriction, CoulombShear, ExponentialFriction, ExponentialShear,
                                 PiecewiseShear, SnowType, WongCycloidalPressure, snow_types, wong_pressure)
from snowwheel.materials.pressure_sinkage import k_p_from_plates, k_z_from_plates

TABLE8 = {"M1": ((53.32e3, 33.17e3), (0.144, 0.120)), "M5": ((156.74e3, 71.77e3), (0.108, 0.060))}


@pytest.mark.parametrize("name", ["M1", "M5"])
def test_eq31_32_with_eq34_37_reproduce_both_plates_of_table8(name):
    (pw1, pw2), (zw1, zw2) = TABLE8[name]
    r1, r2 = 0.035, 0.055
    kp1, kp2 = k_p_from_plates(r1, r2, pw1, pw2)
    kz1, kz2 = k_z_from_plates(r1, r2, zw1, zw2)
    assert kp1 + r1 * kp2 == pytest.approx(pw1) and kp1 + r2 * kp2 == pytest.approx(pw2)
    assert kz1 + kz2 / r1 == pytest.approx(zw1) and kz1 + kz2 / r2 == pytest.approx(zw2)


def test_eq38_39_asymptote_is_the_whole_pack_and_the_law_is_wongs():
    ps = snow_types["M1"].pressure_sinkage
    # r_pc makes the cycloidal asymptote the pack length itself (up to delta r_p), whatever the angle
    assert 1.0 < ps.asymptote_ratio < 1.0 + 1e-4
    assert 0.0 < ps.plate_radius < 0.035
    # Eq. 39 is Eq. 30 with p_w(r_pc) and z_w = asymptote_ratio * s_coi
    s_co, s_coi = 0.05, 0.14
    expect = wong_pressure(s_co, ps.pressure_coefficient, ps.asymptote_ratio * s_coi)
    assert ps.pressure(s_co, s_coi) == pytest.approx(expect)
    assert compression_pressure(s_co, s_coi, *ps.kernel_params()) == pytest.approx(expect, rel=1e-13)
    # hand check of p_w(r_pc) for M1 from Table 8: k_p1 + r_pc k_p2
    kp1 = -(53.32e3 * 0.055 - 33.17e3 * 0.035) / (0.035 - 0.055)
    kp2 = (53.32e3 - 33.17e3) / (0.035 - 0.055)
    assert ps.pressure_coefficient == pytest.approx(kp1 + ps.plate_radius * kp2)


def test_table10_pieces():
    m1 = snow_types["M1"].shear
    assert m1.tau_max(50e3) == pytest.approx(50e3 * math.tan(0.519))
    assert m1.tau_max(100e3) == pytest.approx(-7.8e3 + 100e3 * math.tan(0.632))
    m6 = snow_types["M6"].shear
    assert m6.tau_max(100e3) == pytest.approx(26.8e3 * math.exp(1.5e-5 * 100e3))
    # above 125 kPa M6 behaves like M5 (4.2.2)
    assert m6.tau_max(150e3) == pytest.approx(snow_types["M5"].shear.tau_max(150e3))


def test_friction_eq77_78_as_43():
    a = {n: s.friction_model.a_mu for n, s in snow_types.items()}
    assert max(a, key=a.get) == "M2"
    assert 6.5 < a["M2"] / a["M5"] < 8.0 and 6.5 < a["M2"] / a["M6"] < 8.0   # "roughly seven times"
    assert snow_types["M6"].friction_model.b_mu == pytest.approx(-9.0e-7, rel=0.02)


def test_flow_pressures_of_424():
    expect = {"M1": 5.5, "M2": 6.9, "M3": 7.4, "M4": 7.6, "M5": 10.6, "M6": 11.3}
    for n, kpa in expect.items():
        assert snow_types[n].flow_pressure(0.42) / 1e3 == pytest.approx(kpa, abs=0.05)


# ---- conformance: every swappable implementation of an interface passes the same checks ----
SHEAR_MODELS = [CoulombShear(phi=0.5), CoulombShear(cohesion=-7.8e3, phi=0.632), ExponentialShear(b=26.8e3, c=1.5e-5),
                snow_types["M1"].shear, snow_types["M6"].shear]


@pytest.mark.parametrize("model", SHEAR_MODELS, ids=lambda m: type(m).__name__)
def test_shear_model_conformance(model):
    p = np.linspace(0, 300e3, 61)
    tau = np.asarray(model.tau_max(p))
    assert tau.shape == p.shape and np.all(np.isfinite(tau)) and np.all(tau >= 0)
    table = (PiecewiseShear(p_min=(0.0,), pieces=(model,)) if not isinstance(model, PiecewiseShear)
             else model).kernel_table()
    assert [shear_strength(x, table) for x in p] == pytest.approx(list(tau), rel=1e-12, abs=1e-9)


FRICTION_MODELS = [ExponentialFriction(a_mu=0.5, b_mu=-7e-6), ConstantFriction(mu0=0.3),
                   snow_types["M6"].friction_model]


@pytest.mark.parametrize("model", FRICTION_MODELS, ids=lambda m: type(m).__name__)
def test_friction_model_conformance(model):
    p = np.linspace(0, 500e3, 51)
    mu = np.asarray(model.mu(p))
    a, b = model.kernel_params()
    assert mu[0] == pytest.approx(a) and np.all(np.diff(mu) <= 0) and np.all(mu > 0)
    assert list(a * np.exp(b * p)) == pytest.approx(list(mu))


PRESSURE_MODELS = [snow_types[n].pressure_sinkage for n in ("M1", "M5")] + [
    WongCycloidalPressure(plate_radii=(0.03, 0.06), p_w=(60e3, 40e3), z_w=(0.14, 0.11))]


@pytest.mark.parametrize("model", PRESSURE_MODELS, ids=lambda m: type(m).__name__)
def test_pressure_model_conformance(model):
    s_coi = 0.15
    s = np.linspace(0.0, 0.149, 50)
    p = np.asarray(model.pressure(s, s_coi))
    assert p[0] == 0.0 and np.all(np.diff(p) > 0) and np.all(np.isfinite(p))
    assert [compression_pressure(x, s_coi, *model.kernel_params()) for x in s[1:]] == pytest.approx(list(p[1:]))


def test_snow_file_round_trip_and_errors(tmp_path):
    m3 = snow_types["M3"]
    path = m3.to_toml(tmp_path / "m3.toml")
    back = SnowType.from_toml(path)
    assert back == m3
    with pytest.raises(UnknownNameError, match="M1, M2, M3, M4, M5, M6"):
        snow_types["M7"]
    with pytest.raises(InputError, match=r"density = 5000.0 is invalid; allowed: \[20, 917\] kg/m3"):
        m3.replace(density=5000.0)
    bad = tmp_path / "bad.toml"
    bad.write_text(path.read_text().replace("density = 337.0", "density = -3.0"))
    with pytest.raises(InputError, match="bad.toml: density = -3.0"):
        SnowType.from_toml(bad)
    with pytest.raises(InputError, match="z_w"):
        WongCycloidalPressure(plate_radii=(0.035, 0.055), p_w=(50e3, 30e3), z_w=(0.10, 0.12))


def test_the_friction_slopes_are_the_derivatives_of_eq_77_78():
    """materials.friction's d a_mu / d w and d b_mu / d w (the snow estimate's spread of a_mu, b_mu) against
    central differences of Eq. 77 and 78 themselves, over the data's range (1-9.8 %wgt, 223-491 kg/m3)."""
    from snowwheel.materials.friction import friction_a_mu, friction_a_mu_slope, friction_b_mu, friction_b_mu_slope
    h = 1e-6
    for w in (0.01, 0.05, 0.098):
        fd = (friction_a_mu(w + h) - friction_a_mu(w - h)) / (2 * h)
        assert friction_a_mu_slope(w) == pytest.approx(fd, rel=1e-6)
        for rho in (223.0, 350.0, 491.0):
            fd = (friction_b_mu(w + h, rho) - friction_b_mu(w - h, rho)) / (2 * h)
            assert friction_b_mu_slope(w, rho) == pytest.approx(fd, rel=1e-6)
