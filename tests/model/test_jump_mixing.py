"""docs/model.md M6: a natural snow's towed wheel at a jump of its torque T(i) mixes the jump's two sides in the
shares whose torques cancel. Checked here against the force kernel evaluated on both sides of the reported
bracket (an independent recomputation of the mixture), and for continuity in the load; the lab snows keep the
published one-sided reading (tests/validation pins their values)."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

import snowwheel as sw


@pytest.fixture(scope="module")
def case():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        snow = sw.estimate_snow(density=220, wetness="dry", grain_type="RG", warn=False)
    return snow, sw.resolve_tyre("crrel-civ")


def test_the_answer_at_a_torque_jump_is_the_mixture_whose_torques_cancel(case):
    """The CIV tyre at 6,800 N in 0.21 m of estimated 220 kg/m3 snow (a Houghton row's case): the pass is flagged
    at a jump of T(i); T at the bracket's ends has opposite signs; the share w = T_lo / (T_lo - T_hi) of the upper
    side makes the kernel's mixed F_z the load and its mixed -F_y the pass's motion resistance."""
    from snowwheel.forces import layout as Lay
    from snowwheel.forces.resultants import evaluate
    from snowwheel.solver.equilibrium import entry_from_sinkage
    from snowwheel.solver.pack import pack_parameters
    snow, tyre = case
    load = 6800.0
    res = sw.solve_passes(snow=snow, tyre=tyre, load=load, depth=0.21, speed=1.4, passes=1)
    p = res.passes[0]
    d = res.to_dict()["passes"][0]
    assert "discontinuity" in p.flags and d["discontinuity"]["variable"] == "slip"
    assert abs(d["residual_torque_Nm"]) <= 1e-6 * load * tyre.radius and abs(d["residual_force_N"]) <= 1e-5 * load
    lo, hi = d["discontinuity"]["bracket"]
    prm, table = pack_parameters(snow=snow, tyre=tyre, load=load, speed=1.4, depth=0.21, carried_compression=0.0,
                                 first_pass=True)
    rule = sw.SolverOptions().rule_for(prm[Lay.P_FIRST])
    te = entry_from_sinkage(p.sinkage, prm)
    out_lo, out_hi = np.zeros(Lay.N_OUT), np.zeros(Lay.N_OUT)
    evaluate(te, lo, prm, table, rule.x, rule.w, rule.q, out_lo)
    evaluate(te, hi, prm, table, rule.x, rule.w, rule.q, out_hi)
    t_lo, t_hi = out_lo[Lay.O_T], out_hi[Lay.O_T]
    assert t_lo * t_hi < 0 and min(abs(t_lo), abs(t_hi)) > 10.0          # a jump across zero, not a root
    w = t_lo / (t_lo - t_hi)
    mixed = (1 - w) * out_lo + w * out_hi
    assert mixed[Lay.O_FZ] == pytest.approx(load, rel=1e-5)
    assert -mixed[Lay.O_FY] / load == pytest.approx(p.motion_resistance_coefficient, rel=1e-6)
    # neither side alone is the answer: each is off the pass's resistance by far more than the tolerance
    for side in (out_lo, out_hi):
        assert abs(-side[Lay.O_FY] / load - p.motion_resistance_coefficient) > 1e-3


def test_the_mixed_answer_is_continuous_in_the_load(case):
    """Loads 6,000 to 7,600 N in 50 N steps, all at the jump: sinkage and motion resistance rise with the load and
    no step between neighbours exceeds 0.002 in the coefficient (measured: at most 0.0006)."""
    snow, tyre = case
    rows = [sw.solve_passes(snow=snow, tyre=tyre, load=float(w), depth=0.21, speed=1.4, passes=1).passes[0]
            for w in np.arange(6000.0, 7601.0, 50.0)]
    assert all("discontinuity" in p.flags for p in rows)
    z = np.array([p.sinkage for p in rows])
    mu = np.array([p.motion_resistance_coefficient for p in rows])
    assert (np.diff(z) > 0).all() and (np.diff(mu) > 0).all()
    assert np.abs(np.diff(mu)).max() <= 0.002


def test_a_jump_of_the_load_is_mixed_so_that_the_pass_carries_its_load():
    """docs/model.md M7: the 710/45-26.5 at 40 kN on its second pass in 0.1 m of estimated 300 kg/m3 snow sits
    at a jump of F_z(z) across W (a bracket 1e-10 m wide, residuals -757 N and +1,139 N). A natural snow's pass
    mixes the two sides in the shares that carry the load: its residual is 0 (one side's was +1,140 N, 2.9 % of
    W) and its sinkage is the mixture (1 - w) z_lo + w z_hi with w = -r_lo / (r_hi - r_lo), from the reported
    bracket (the deeper side alone, E3's reading, is off the load by r_hi)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        natural = sw.estimate_snow(density=300, wetness="dry", grain_type="RG", warn=False)
    tyre = sw.resolve_tyre("710/45-26.5")
    load = 40_000.0
    d = sw.solve_passes(snow=natural, tyre=tyre, load=load, depth=0.1, passes=2).to_dict()["passes"][1]
    jump = d["discontinuity"]
    assert jump["variable"] == "sinkage"
    (z_lo, z_hi), (r_lo, r_hi) = jump["bracket"], jump["residuals"]
    assert r_lo < -0.01 * load and r_hi > 0.01 * load                 # a jump across W, both sides far from it
    assert abs(d["residual_force_N"]) <= 1e-6 * load
    w = -r_lo / (r_hi - r_lo)
    assert d["sinkage_m"] == pytest.approx((1 - w) * z_lo + w * z_hi, rel=1e-9)
    assert z_lo < d["sinkage_m"] < z_hi
