"""Physics invariants over random snow, load and depth (hypothesis).

Domain: the built-in snows with the compressive strength scaled 0.8-1.25, depth 0.08-0.19 m, load 600-2000 N.
Below 0.08 m in wet snow (M5, M6) the model's motion resistance can dip under the bare-track value: that
gap is pinned in test_shallow_wet_snow_gap and listed in docs/validation.md. It applies to each pass's own
snow depth: a first pass that reaches the ground leaves a millimetre layer for the next (M6, 0.0801 m,
1885 N, strength 0.81: pass 2 on 1.5 mm has mu_r = 0.0399991).
"""
import math

import pytest

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import snowwheel as sw


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(name=st.sampled_from(["M1", "M2", "M3", "M4", "M5", "M6"]),
       depth=st.floats(0.08, 0.19), load=st.floats(600.0, 2000.0),
       strength=st.floats(0.8, 1.25))
def test_equilibria_are_physical(name, depth, load, strength):
    snow = sw.snow_types[name]
    snow = snow.replace(pressure_sinkage=snow.pressure_sinkage.scaled(strength))
    try:
        res = sw.solve_passes(snow=snow, depth=depth, load=load, passes=3)
    except sw.EquilibriumError as exc:  # a typed error with diagnostics is an allowed outcome
        assert exc.kind in {"too_deep", "no_torque_balance", "no_load_balance", "not_converged"}
        assert exc.diagnostics is not None
        return
    for p in res.passes:
        values = [v for v in p.to_json().values() if isinstance(v, float)]
        assert all(math.isfinite(v) for v in values)
        assert abs(p.residual_force) <= 1.0001e-6 * load
        assert abs(p.residual_torque) <= 1.0001e-6 * load * res.tyre.radius
        assert 0.0 < p.sinkage <= p.depth + 1e-12
        if not (name in ("M5", "M6") and p.depth < 0.08):
            assert p.motion_resistance_coefficient >= res.tyre.bare_track_coefficient - 1e-9
        # the share exceeds 1 where compression and flow shear together push forward (docs/validation.md)
        assert p.flow_resistance_share >= 0.0
        assert -1.0 < p.slip < 1.0


def test_shallow_wet_snow_gap():
    """Known gap: M6, 0.05 m, 2000 N: the propulsive flow shear and rear compression outweigh the resistances."""
    res = sw.solve_passes(snow="M6", depth=0.05, load=2000.0, passes=1)
    p = res.passes[0]
    assert p.motion_resistance_coefficient == pytest.approx(0.0302, abs=0.002)
    assert p.components["flow_shear_Fy_N"] > 0
