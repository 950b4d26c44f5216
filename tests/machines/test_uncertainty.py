"""Probability of go for a case (docs/machines.md, "Probability of go"): machines.drive_samples.

The fast tests drive a closed-form model of the drawn inputs whose answer is known analytically (a normal spare
pull: P(go) = Phi(mu / sigma), its quantiles mu + sigma z_q); the slow test drives the built-in forwarder in an
estimated snow and checks the quantiles of 64 draws against a run of 256 within the stated intervals."""
import json
import math

import numpy as np
import pytest
from scipy.stats import norm

from snowwheel.cli.main import run as cli
from snowwheel.machines.uncertainty import drive_samples
from snowwheel.sensitivity.inputs import uncertain_inputs

MU, SIGMA = 1000.0, 2000.0


def _linear_model(base):
    """spare pull = MU + SIGMA x (the drawn p_w[0]'s standard deviate): P(go) = Phi(0.5) = 0.6915."""
    u = next(x for x in uncertain_inputs(base) if x.name == "p_w[0]")

    def model(machine, *, snow, tyres, **_):
        zeta = (snow.pressure_sinkage.p_w[0] - u.value) / u.se
        spare = MU + SIGMA * zeta
        return {"go": spare > 0.0, "spare_drawbar_pull_N": spare, "rut_depth_m": 0.1 + 0.01 * zeta,
                "max_slope_pct": 20.0 + tyres[0].p_da * 0.0}
    return model


def test_probability_and_quantiles_of_a_known_normal():
    from snowwheel.materials.catalogue import resolve_snow
    base = resolve_snow("M3")
    r = drive_samples("forwarder-8w", snow=base, depth=0.4, samples=256, seed=1, model=_linear_model(base))
    p_true = norm.cdf(MU / SIGMA)
    assert r.answered == 256 and r.probability_of_go_se == pytest.approx(math.sqrt(r.probability_of_go
                                                                                    * (1 - r.probability_of_go) / 256))
    assert abs(r.probability_of_go - p_true) < 2.0 * r.probability_of_go_se       # within the stated error
    q = r.quantiles["spare_drawbar_pull_N"]
    for tag, zq in (("p05", -1.6449), ("p50", 0.0), ("p95", 1.6449)):
        lo, hi = q[f"{tag}_ci95"]
        assert lo <= MU + SIGMA * zq <= hi and lo <= q[tag] <= hi
    assert r.drivers[0]["input"] == "p_w[0]" and r.drivers[0]["spare_drawbar_pull_N"] > 0.99
    assert all(abs(d["spare_drawbar_pull_N"]) < 0.2 for d in r.drivers[1:])      # the rest do not drive it
    assert any(d["input"].startswith("tyre.") for d in r.drivers)               # the tyre scaling was drawn
    d = json.loads(json.dumps(r.to_dict(), allow_nan=False))                    # the JSON of --format json
    assert d["probability_of_go"] == r.probability_of_go and len(d["probability_of_go_ci95"]) == 2
    big = drive_samples("forwarder-8w", snow=base, depth=0.4, samples=4096, seed=2, model=_linear_model(base))
    assert abs(big.probability_of_go - p_true) < 3.0 * big.probability_of_go_se
    for tag in ("p05", "p50", "p95"):
        lo, hi = q[f"{tag}_ci95"]
        assert lo <= big.quantiles["spare_drawbar_pull_N"][tag] <= hi           # 256 consistent with 4,096


def test_a_mass_spread_is_drawn_and_a_bad_one_is_one_line(capsys):
    from snowwheel.materials.catalogue import resolve_snow
    base = resolve_snow("M3")
    seen = []

    def model(machine, *, snow, tyres, **_):
        seen.append(machine.mass)
        return {"go": True, "spare_drawbar_pull_N": 1.0, "rut_depth_m": 0.1, "max_slope_pct": 10.0}
    r = drive_samples("forwarder-8w", snow=base, depth=0.4, samples=512, seed=3, mass_sd="1 t", model=model,
                      se_scale=0.0, tyre_scale=0.0)
    assert [d["input"] for d in r.drivers] == ["machine.mass"] and r.probability_of_go == 1.0
    lo, hi = r.probability_of_go_ci95            # Wilson at 512 of 512: 1 - z^2 / (n + z^2) = 0.99255
    assert hi == pytest.approx(1.0) and lo == pytest.approx(512 / (512 + 1.959964 ** 2), rel=1e-6)
    assert np.std(seen) == pytest.approx(1000.0, rel=0.05)
    assert cli(["drive", "--machine", "forwarder-8w", "--snow", "M3", "--depth", "0.4", "--samples", "1"]) == 2
    assert "samples" in capsys.readouterr().err


@pytest.mark.slow
def test_the_forwarder_in_an_estimated_snow_128_against_512():
    """The full model, forwarder-8w in 0.62 m of an estimated 250 kg/m3 snow (most draws go, each a full drive
    with its steepest slope: the costly case): the medians of 512 draws lie within the stated 95 % intervals of
    128 and P(go) within 3 standard errors (the issue's 256 against 4,096 draws is
    benchmarks/bench_drive_samples.py; here a quarter of the draws, some 150 s of the suite's time, with
    intervals twice as wide)."""
    from snowwheel.snowpack import estimate_snow
    snow = estimate_snow(density=250.0, liquid_water=0.0, grain_type="RG", warn=False, name="estimated 250")
    small = drive_samples("forwarder-8w", snow=snow, depth=0.62, samples=128, seed=11)
    big = drive_samples("forwarder-8w", snow=snow, depth=0.62, samples=512, seed=12)
    both = math.hypot(small.probability_of_go_se, big.probability_of_go_se)
    assert abs(small.probability_of_go - big.probability_of_go) <= 3.0 * max(both, 1.0 / 128)
    for k, q in big.quantiles.items():
        for tag in ("p50",):
            if q["n"] >= 20 and small.quantiles[k]["n"] >= 10:
                lo, hi = small.quantiles[k][f"{tag}_ci95"]
                assert lo - 1e-9 <= q[tag] <= hi + 1e-9, (k, q, small.quantiles[k])


def test_inputs_are_truncated_to_their_valid_ranges_not_redrawn_whole():
    """An estimated 250 kg/m3 snow's z_w[0] sits at the plate test depth (0.149 of 0.15 m): each input's normal
    is truncated to where it alone is valid, so every draw keeps z_w[0] within (0, 0.15] m and few draws (a joint
    condition) are replaced; the untruncated p_w[1] keeps its standard error."""
    from snowwheel.snowpack import estimate_snow
    snow = estimate_snow(density=250.0, liquid_water=0.0, grain_type="RG", warn=False, name="estimated 250")
    seen = []

    def model(machine, *, snow, tyres, **_):
        seen.append((snow.pressure_sinkage.z_w[0], snow.pressure_sinkage.p_w[1]))
        return {"go": True, "spare_drawbar_pull_N": 1.0, "rut_depth_m": 0.1, "max_slope_pct": 10.0}
    r = drive_samples("forwarder-8w", snow=snow, depth=0.62, samples=256, seed=4, model=model)
    z0, p1 = np.array(seen).T
    assert z0.max() <= 0.15 + 1e-12 and z0.min() > 0.0
    assert r.redraws < 0.25 * 256
    u = next(x for x in uncertain_inputs(snow) if x.name == "p_w[1]")
    assert np.std(p1) == pytest.approx(u.se, rel=0.1) and np.mean(p1) == pytest.approx(u.value, abs=0.15 * u.se)


def test_quantile_intervals_cover_the_true_quantile():
    """The distribution-free intervals of the 5, 50 and 95 % quantiles cover the standard normal's (-1.645, 0,
    1.645) in at least 92 % of 400 samples of 21, 102 and 256 draws (nominal 95 %; the binomial ranks make them
    conservative, and an end 21 draws cannot bound is infinite)."""
    from snowwheel.machines.uncertainty import _quantile_ci
    rng = np.random.default_rng(0)
    for n in (21, 102, 256):
        for q in (0.05, 0.5, 0.95):
            hits = [lo <= norm.ppf(q) <= hi for _, lo, hi in (_quantile_ci(rng.standard_normal(n), q)
                                                            for _ in range(400))]
            assert np.mean(hits) >= 0.92, (n, q, np.mean(hits))


def test_drive_with_the_machine_s_own_tyres_is_the_same_answer():
    """``drive(..., tyres=)`` with the machine's own tyres is drive without them, number for number; a tyre list
    of the wrong length is one line naming tyres."""
    from snowwheel.errors import InputError
    from snowwheel.machines import drive, resolve_machine
    from snowwheel.tyre.tyre import resolve_tyre
    m = resolve_machine("forwarder-8w")
    own = [resolve_tyre(m.tyre_spec(k)) for k in range(len(m.axles))]
    a = drive(m, snow="M3", depth=0.3).to_dict()
    b = drive(m, snow="M3", depth=0.3, tyres=own).to_dict()
    assert a == b and a["verdict"] == "go"
    with pytest.raises(InputError, match="tyres"):
        drive(m, snow="M3", depth=0.3, tyres=own[:1])
