"""Sensitivity and uncertainty on the real model (snowwheel.solve_passes), against 4.3.5 / 5.4.4.

Where the model reproduces what the dissertation reports, the test checks the claim; where it
does not, the test pins the value the model gives (and docs/sensitivity.md states the gap).
"""
import pytest

import snowwheel as sw
from snowwheel.peers import compare
from snowwheel.sensitivity import PARAMETERS, monte_carlo, oat, sobol_sensitivity


@pytest.fixture(scope="module")
def m1():
    return oat("M1", depth=0.15, step=0.05)


@pytest.fixture(scope="module")
def m6():
    return oat("M6", depth=0.15, step=0.05)


def ranked(res, output):
    return sorted(PARAMETERS, key=lambda p: -res.max_abs(p, output))


def test_m1_sinkage_most_sensitive_to_compressive_strength_and_tyre_width(m1):
    # 4.3.5: "most sensitive to changes in the compressive strength of snow and tyre width, whereas the free
    # water content of snow had a lesser effect ... the rest ... very little or no effect"
    assert m1.failures == 0
    assert set(ranked(m1, "sinkage")[:2]) == {"compressive_strength", "tyre_width"}
    assert ranked(m1, "sinkage")[2] == "water_content"
    for p in ("shear_strength", "density", "rolling_radius"):
        assert m1.max_abs(p, "sinkage") < 0.3


def test_m1_sinkage_deflection_effect_is_0p37_pct_not_0p5(m1):
    # 4.3.5: |effect of tyre deflection| "only about 0.5 %"; the model gives 0.37 % (gap stated in docs)
    assert m1.max_abs("tyre_deflection", "sinkage") == pytest.approx(0.37, abs=0.1)


def test_m1_mr_most_sensitive_to_tyre_width_and_water_content(m1):
    # 4.3.5: mu_r "most sensitive to changes in tyre width and the water content of snow, the effect of
    # compressive strength of snow was smaller ... other tested input variables ... less than 1 %"
    top = ranked(m1, "mr")
    assert set(top[:2]) == {"tyre_width", "water_content"}
    assert top[2] == "compressive_strength"
    for p in ("shear_strength", "density", "rolling_radius", "tyre_deflection"):
        assert m1.max_abs(p, "mr") < 1.0


def test_density_matters_far_more_in_m6_than_in_m1(m1, m6):
    # 4.3.5: "In M6 snow, the absolute effect of snow density was clearly higher than in M1 snow"
    assert m6.max_abs("density", "mr") > 10 * m1.max_abs("density", "mr")


def test_m6_density_effect_is_not_above_every_m1_effect(m1, m6):
    # 5.4.4 says the M6 density effect "was greater than that of any single studied variable in M1";
    # the model gives ~2.0 % for M6 density against ~2.9 % for M1 tyre width on sinkage (gap in docs)
    m6_rho = m6.max_abs("density", "mr")
    m1_max = max(m1.max_abs(p, out) for p in PARAMETERS for out in ("sinkage", "mr"))
    assert m6_rho == pytest.approx(2.0, abs=0.3)
    assert m1_max == pytest.approx(2.9, abs=0.3)


def test_compare_with_the_real_model():
    res = compare("M1", depth=0.15)
    row = res.rows[0]
    assert row.name == "snowwheel" and 0.05 < row.sinkage_m < 0.15 and 0.04 < row.motion_resistance_coefficient < 1


def test_monte_carlo_on_the_model_counts_and_shrinks():
    full = monte_carlo("M1", passes=2, samples=30, seed=11)
    half = monte_carlo("M1", passes=2, samples=30, seed=11, se_scale=0.5)
    for res in (full, half):
        assert res.successes + sum(res.failures.values()) == 30
        assert res.successes >= 20
    nominal = sw.solve_passes(snow="M1", depth=0.15, passes=2).passes[0]
    for out, value in (("sinkage", nominal.sinkage), ("mu_r", nominal.motion_resistance_coefficient)):
        lo, med, hi = full.interval(1, out)
        lo2, med2, hi2 = half.interval(1, out)
        # the samples scatter about the nominal case: a spread, and the nominal answer inside both intervals
        assert lo < hi and lo2 < hi2
        assert lo < value < hi and lo2 < value < hi2, (out, lo, value, hi)
        assert hi2 - lo2 < hi - lo


def test_sobol_on_the_model_small_sample():
    res = sobol_sensitivity("M1", samples=16, parameters=["compressive_strength", "tyre_width", "rolling_radius"],
                            second_order=False)
    assert res.evaluations == 16 * 5
    assert res.failures == {}
    z = res.table("sinkage")
    assert z["rolling_radius"]["ST"] < 1e-6  # r_0 only sets the slip scale
    assert z["tyre_width"]["ST"] > z["compressive_strength"]["ST"] > 0.05
