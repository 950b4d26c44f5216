"""tyre.sizing: size markings, the Smiley & Horne deflection and rolling radius, the scaling rule of 4.3.1's
parameters, and the check of a tyre derived from its size against the measured 4.00-8 (3.4)."""
import math
import warnings

import pint
import pytest

import snowwheel as sw
from snowwheel.errors import InputError
from snowwheel.tyre.sizing import (TyreRangeWarning, is_size_marking, parse_size, rolling_radius,
                                   smiley_horne_deflection, smiley_horne_load, tyre_from_size)

IN = 0.0254
# 3.4 p. 41: the measured test tyre at 1.3 kN and 200 kPa
RIG_RD, RIG_R0_SNOW, RIG_R0_LOOSE, RIG_R0_FROZEN = 0.1946, 0.1947, 0.2002, 0.2041


@pytest.mark.parametrize("marking,w,h,rim,constr", [
    ("600/55-26.5", 0.600, 0.330, 26.5 * IN, "bias"),           # metric, '-' = cross-ply
    ("710/45R26.5", 0.710, 0.3195, 26.5 * IN, "radial"),
    ("LT235/85R16", 0.235, 0.19975, 16 * IN, "radial"),          # light-truck metric
    ("37x12.50R16.5", 12.5 * IN, 0.5 * (37 - 16.5) * IN, 16.5 * IN, "radial"),   # flotation: D x W R rim
    ("4.00-8", 4.0 * IN, 4.0 * IN, 8 * IN, "bias"),              # 100-series numeric size: h = w
    ("18.4-34", 18.4 * IN, 0.85 * 18.4 * IN, 34 * IN, "bias"),   # decimal agricultural size: 85 series
    ("16.9R28", 16.9 * IN, 0.85 * 16.9 * IN, 28 * IN, "radial"),
])
def test_every_supported_marking_parses(marking, w, h, rim, constr):
    s = parse_size(marking)
    assert (s.section_width, s.section_height, s.rim_diameter) == pytest.approx((w, h, rim), rel=1e-12)
    assert s.overall_diameter == pytest.approx(rim + 2 * h, rel=1e-12) and s.construction == constr
    assert is_size_marking(marking) and is_size_marking(marking + "@250kPa,40kN")


@pytest.mark.parametrize("bad", ["600/55", "4.00", "37x12.50", "nokian", "600/5-26.5", "600/250-26.5",
                                 "20x30R16", "", "LT235/85R"])
def test_bad_markings_are_rejected_naming_the_forms(bad):
    with pytest.raises(InputError) as e:
        parse_size(bad)
    msg = str(e.value)
    assert msg.startswith(f"size marking = {bad!r} is invalid; allowed: ") and "\n" not in msg
    assert "600/55-26.5" in msg or "e.g." in msg


def test_smiley_horne_deflection_by_hand():
    # F_z = C_z (p + 0.08 p_rated) w sqrt(w d) (delta/w - 0.03), C_z = 2.4; solved by hand for the 4.00-8's
    # measured dimensions (w 0.120 m, d 0.425 m) at 1.3 kN and 200 kPa:
    k = 2.4 * (200e3 + 0.08 * 200e3) * 0.120 * math.sqrt(0.120 * 0.425)     # = 14 048.6 N
    assert k == pytest.approx(14048.6, abs=0.1)
    delta = 0.120 * (0.03 + 1300.0 / k)                                     # = 14.704 mm
    assert smiley_horne_deflection(1300.0, 200e3, 0.120, 0.425, 200e3) == pytest.approx(delta, rel=1e-12)
    assert delta == pytest.approx(0.014704, abs=1e-6)
    # zero load leaves the published 3 % offset, and the load relation is the exact inverse
    assert smiley_horne_deflection(0.0, 200e3, 0.12, 0.425, 200e3) == pytest.approx(0.03 * 0.12, rel=1e-12)
    assert smiley_horne_load(delta, 200e3, 0.120, 0.425, 200e3) == pytest.approx(1300.0, rel=1e-12)
    # a higher inflation (or rated inflation) stiffens the tyre
    assert smiley_horne_deflection(1300.0, 300e3, 0.12, 0.425, 300e3) < delta
    assert rolling_radius(0.2, 0.03) == pytest.approx(0.19, rel=1e-12)      # r_e = r - delta / 3


def test_from_the_4_00_8_marking_within_10_percent_of_the_measured_tyre():
    t = tyre_from_size("4.00-8", inflation="200 kPa", load="1.3 kN", construction="bias")
    # docs/tyres.md: the nominal 4.00-8 is smaller than the measured one (r over lugs 203.2 vs 212.5 mm,
    # width 101.6 vs 120 mm), so r_d comes out 16 mm (8.3 %) and r_0 6 mm (3.1 %) low
    assert t.radius_over_lugs == pytest.approx(0.2032, abs=1e-6)
    assert abs(t.deflected_radius - RIG_RD) <= 0.10 * RIG_RD
    assert abs(t.rolling_radius - RIG_R0_SNOW) <= 0.05 * RIG_R0_SNOW
    assert t.deflected_radius < RIG_RD and t.rolling_radius < RIG_R0_SNOW


def test_from_the_measured_4_00_8_dimensions_within_3_percent():
    t = tyre_from_size(diameter="425 mm", width="120 mm", section_height="95 mm", inflation="200 kPa",
                       load="1.3 kN", construction="bias")
    # lug-weighted r = 0.2125 - 0.73 x 12.0 mm = 0.2037 m, as the dissertation's mean trailing angle gives
    assert t.radius == pytest.approx(0.2125 - 0.73 * 0.012, rel=1e-12)
    assert t.radius == pytest.approx(sw.tyres["trelleborg-4.00-8"].radius, abs=2e-4)
    # r_d: 189.0 mm against the measured 194.6 mm (-2.9 %); stated tolerance 3 %
    assert abs(t.deflected_radius - RIG_RD) <= 0.03 * RIG_RD
    # r_0: 198.8 mm against the zero-torque radii 194.7 (snow on frozen sand, +2.1 %), 200.2 (loose sand,
    # -0.7 %) and 204.1 mm (frozen sand, -2.6 %): within 3 % of each
    for measured in (RIG_R0_SNOW, RIG_R0_LOOSE, RIG_R0_FROZEN):
        assert abs(t.rolling_radius - measured) <= 0.03 * measured
    assert t.warnings == ()


def test_the_scaling_rule_gives_back_the_rig_parameters_on_the_rig_tyre():
    # 4.3.1: b_2pi 0.06 m, b_coc 0.08 m, c_ftau 0.66, p_da 0.37, p_db 0.75 for the 120 mm wide tyre; 3.3: b 0.035 m
    t = tyre_from_size(diameter=0.425, width=0.120, section_height=0.095, inflation=200e3, load=1300.0,
                       construction="bias")
    assert (t.width_2pi, t.width_constant, t.ellipse_a, t.ellipse_b) == pytest.approx((0.06, 0.08, 0.06, 0.035))
    assert (t.c_ftau, t.p_da, t.p_db, t.bare_track_coefficient) == (0.66, 0.37, 0.75, 0.04)
    # a tyre twice as wide gets twice the widths; the dimensionless parameters stay
    t2 = tyre_from_size(diameter=0.85, width=0.240, section_height=0.19, inflation=200e3, load=5200.0,
                        construction="bias")
    assert (t2.width_2pi, t2.width_constant, t2.ellipse_b) == pytest.approx((0.12, 0.16, 0.07))
    # every carried-over value has a standard deviation and a source
    for k in ("width_2pi", "width_constant", "p_da", "p_db", "c_ftau", "bare_track_coefficient", "ellipse_b",
              "deflected_radius", "rolling_radius"):
        assert t.uncertainties[k] > 0 and t.sources[k]
    assert t.uncertainties["width_2pi"] == pytest.approx(0.25 * 0.06)


def test_deflection_outside_10_to_30_percent_warns_in_one_line():
    with pytest.warns(TyreRangeWarning) as rec:
        t = tyre_from_size("4.00-8", inflation="200 kPa", load="3.5 kN", construction="bias")
    assert len(t.warnings) == 1 and "outside 10-30 %" in t.warnings[0] and "\n" not in t.warnings[0]
    assert len(rec) == 1
    share = t.deflection / t.section_height
    assert share > 0.30
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert tyre_from_size("4.00-8", inflation="200 kPa", load="1.3 kN").warnings == ()


def test_explicit_dimensions_and_units():
    a = tyre_from_size(diameter="0.76 m", width="235 mm", inflation="180 kPa", load="6.8 kN", construction="radial",
                       lugs="block")
    b = tyre_from_size(diameter=0.76, width=0.235, inflation=180e3, load=6800.0, construction="radial", lugs="block")
    for k in ("radius", "deflected_radius", "rolling_radius", "ellipse_b", "width_2pi", "width_constant"):
        assert getattr(a, k) == pytest.approx(getattr(b, k), rel=1e-12)
    assert a.radius_over_lugs == 0.38 and a.section_width == pytest.approx(0.235, rel=1e-12)
    assert "assumed" in a.sources["section_height"]
    u = pint.UnitRegistry()
    c = tyre_from_size(diameter=0.76 * u.m, width=23.5 * u.cm, inflation=1.8 * u.bar, load=6.8 * u.kN,
                       construction="radial", lugs="block")
    assert c.deflected_radius == pytest.approx(a.deflected_radius, rel=1e-12)


@pytest.mark.parametrize("kwargs,field", [
    (dict(inflation="1 kPa", load="1 kN"), "inflation"),
    (dict(inflation="200 kPa", load="0 kN"), "load"),
    (dict(inflation="200 kPa", load="200 kN"), "load"),
    (dict(inflation="200 kPa", load="1 kN", lugs="chevron"), "lugs"),
    (dict(inflation="200 kPa", load="1 kN", construction="belted"), "construction"),
])
def test_bad_inputs_name_the_field(kwargs, field):
    with pytest.raises(InputError) as e:
        tyre_from_size("4.00-8", **kwargs)
    assert e.value.field == field


def test_construction_must_be_known_without_a_marking():
    with pytest.raises(InputError) as e:
        tyre_from_size(diameter=0.76, width=0.235, inflation=180e3, load=6800.0)
    assert e.value.field == "construction"


def test_moving_the_operating_point_follows_the_deflection_relation():
    from snowwheel.tyre.sizing import at_operating_point
    t = sw.tyres["710/45-26.5"]
    moved = at_operating_point(t, inflation="150 kPa", load="30 kN")
    with pytest.warns(TyreRangeWarning):      # 31.7 % of the section height at 150 kPa
        direct = tyre_from_size("710/45-26.5", inflation="150 kPa", load="30 kN", lugs="forestry")
    assert moved.warnings == direct.warnings and len(moved.warnings) == 1
    assert moved.deflected_radius == pytest.approx(direct.deflected_radius, rel=1e-12)
    assert moved.rolling_radius == pytest.approx(direct.rolling_radius, rel=1e-12)
    assert (moved.inflation, moved.nominal_load) == (150e3, 30e3)
    # the measured rig tyre keeps its measured r_d at its own point and moves by the relation's change
    rig = sw.tyres["trelleborg-4.00-8"]
    assert at_operating_point(rig).deflected_radius == rig.deflected_radius
    lower = at_operating_point(rig, inflation="100 kPa")
    change = (smiley_horne_deflection(1300, 100e3, 0.12, 0.425, 100e3)
              - smiley_horne_deflection(1300, 200e3, 0.12, 0.425, 200e3))
    assert rig.deflected_radius - lower.deflected_radius == pytest.approx(change, rel=1e-9)
    assert rig.rolling_radius - lower.rolling_radius == pytest.approx(change / 3, rel=1e-9)
