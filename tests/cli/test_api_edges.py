"""The Python API's user-facing edges (issue 12 §3): pint quantities, unit-named frame columns, one-screen
reprs, ContactProfile.to_frame, and `snow show` with units."""
from __future__ import annotations

import pint
import pytest

import snowwheel as sw

u = pint.UnitRegistry()


@pytest.fixture(scope="module")
def m1():
    return sw.solve_passes(snow="M1", depth=0.15, load=1300.0, speed=0.42, passes=3)


def test_pint_quantities_equal_si(m1):
    q = sw.solve_passes(snow="M1", depth=15 * u.cm, load=1.3 * u.kN, speed=1.512 * u.km / u.hour, passes=3)
    assert q.depth == pytest.approx(0.15, rel=1e-12) and q.load == pytest.approx(1300.0, rel=1e-12)
    assert q.speed == pytest.approx(0.42, rel=1e-12)
    assert [p.sinkage for p in q.passes] == pytest.approx([p.sinkage for p in m1.passes], rel=1e-9)
    one = sw.solve_pass(snow="M1", tyre="trelleborg-4.00-8", load=1300 * u.N, speed=42 * u.cm / u.s,
                        state=sw.SnowState(depth=0.15))
    assert one.sinkage == pytest.approx(m1.passes[0].sinkage, rel=1e-9)


def test_wrong_dimension_is_input_error():
    with pytest.raises(sw.InputError, match="depth = '1 kilogram' is invalid; allowed: a scalar quantity of length"):
        sw.solve_passes(snow="M1", depth=1 * u.kg)


def test_frame_columns_carry_units_and_no_internals(m1):
    df = m1.to_frame()
    assert df.index.name == "pass" and list(df.index) == [1, 2, 3]
    assert list(df.columns) == [k for k in m1.passes[0].to_json() if k != "pass"]
    assert {"sinkage_m", "motion_resistance_N", "torque_Nm", "flow_sector_rad"} <= set(df.columns)
    assert not {"jacobian", "components", "sinkage"} & set(df.columns)
    assert df["sinkage_m"].tolist() == pytest.approx([p.sinkage for p in m1.passes], rel=0, abs=0)


def test_repr_is_one_screen(m1):
    res = sw.solve_passes(snow="M1", depth=0.15, passes=6)
    text = repr(res)
    lines = text.splitlines()
    assert len(lines) == 7 and max(map(len, lines)) <= 120
    assert lines[0].startswith("PassesResult(snow='M1'") and "6 passes" in lines[0]
    # each pass line shows that pass's regime, sinkage and mu_r to 4 significant digits (its own numbers)
    for p, line in zip(res.passes, lines[1:]):
        assert f"pass {p.pass_number}, {p.regime}: sinkage {p.sinkage:.4g} m" in line
        assert f"mu_r {p.motion_resistance_coefficient:.4g}" in line


def test_contact_profile_frame(m1):
    cp = sw.contact_profile(m1, pass_number=1, n=50)
    df = cp.to_frame()
    assert df.shape == (50, 13)
    assert {"theta_rad", "pressure_Pa", "width_m", "path_z_m"} <= set(df.columns)
    assert df["theta_rad"].iloc[0] == pytest.approx(m1.passes[0].entry_angle)
    assert df["theta_rad"].iloc[-1] == pytest.approx(m1.passes[0].trailing_angle)
    assert len(repr(cp).splitlines()) == 1


def test_snow_show_prints_units(capsys):
    from snowwheel.cli.main import run
    assert run(["snow", "show", "M3"]) == 0
    rows = {ln.split("│")[1].strip(): [c.strip() for c in ln.split("│")[2:4]]
            for ln in capsys.readouterr().out.splitlines() if ln.count("│") == 4}
    assert rows["density"] == ["337", "kg/m3"] and rows["p_w"][1] == "Pa" and rows["z_w"][1] == "m"
    assert rows["flow.b_f"][1] == "m3/kg" and rows["derived.k_p2_Pa_per_m"][1] == "Pa/m"
