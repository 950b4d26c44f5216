"""Mobility-rig reduction (3.4-3.7): a synthetic run generated forwards from known values is reduced back to them
within the uncertainty propagated from Table 1; bad files are one line and exit 2."""
import math

import numpy as np
import pytest

import snowwheel as sw
from snowwheel.cli.main import run as cli
from snowwheel.errors import InputError
from snowwheel.measurements import rig
from snowwheel.measurements.synthetic import RIG_CASE, synthetic_rig_run

# Per-pass values of the kind the model gives for M1 at 0.15 m (slip skidding, s_sf, resistance per wheel):
# the generator's inputs, not outputs of the code under test.
TRUTHS = [dict(slip=-0.062, final_length=0.052, motion_resistance=310.0),
          dict(slip=-0.035, final_length=0.047, motion_resistance=150.0),
          dict(slip=-0.020, final_length=0.045, motion_resistance=95.0)]
DEPTH = 0.15


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    return synthetic_rig_run(tmp_path_factory.mktemp("rig"), TRUTHS, seed=27)


@pytest.fixture(scope="module")
def reduced(files):
    run, bare = files
    with pytest.warns(rig.RigWarning):
        return sw.reduce_rig_run(run, bare=bare, depth=DEPTH)


def test_each_pass_within_its_propagated_uncertainty(reduced):
    assert [p.pass_number for p in reduced.passes] == [1, 2, 3]
    for p, t in zip(reduced.passes, TRUTHS):
        assert abs(p.slip - t["slip"]) <= p.slip_uncertainty
        assert abs(p.final_length - t["final_length"]) <= p.final_length_uncertainty
        assert abs(p.sinkage - (DEPTH - t["final_length"])) <= p.sinkage_uncertainty
        assert abs(p.motion_resistance - t["motion_resistance"]) <= p.motion_resistance_uncertainty
        assert abs(p.motion_resistance_coefficient - t["motion_resistance"] / 1300.0) \
            <= p.motion_resistance_coefficient_uncertainty
        assert 4 <= p.revolutions <= 10   # 4.3.4: "4 to 10 overlapping revolutions"


def test_bare_track_slope_and_resistance(reduced):
    b = reduced.bare
    assert abs(b.slope - RIG_CASE["ground"]["slope"]) <= 0.002   # the 3 % line under 1-1.5 mm bumps
    assert abs(b.motion_resistance - 0.04 * 1300.0) <= b.motion_resistance_uncertainty   # 4.3.4: 0.04
    assert b.motion_resistance_uncertainty == pytest.approx(9.0, rel=0.01)               # Table 1: +-9 N


def test_uncertainties_are_table_1_propagated(reduced):
    p = reduced.passes[0]
    assert p.slip_uncertainty == pytest.approx(0.05, abs=0.005)          # 3.5: "in the order of +-0.05"
    assert p.final_length_uncertainty == pytest.approx(math.sqrt(2) * 0.66e-3)   # two axle heights, RSS
    assert 30.0 * 0.99 <= p.motion_resistance_uncertainty <= 31.0       # +-30 N per wheel dominates


def test_the_slope_correction_is_needed(files, reduced):
    """Without the track slope the resistance misses by W sin(psi) / 2 = 39 N, beyond the uncertainty."""
    run, _ = files
    g = reduced.geometry
    rec = rig.read_rig_csv(run).select(1)
    h, _ = rig.lowpass(rec.axle_height, rig.sample_rate(rec.time), 10.0)
    phi = rig.towbar_angle(h, rec.towbar_height, g)
    flat = float(np.mean(rig.motion_resistance(rec.tow_force, phi, 0.0, g)))
    assert abs(flat - TRUTHS[0]["motion_resistance"]) > reduced.passes[0].motion_resistance_uncertainty


def test_lowpass_removes_above_the_cutoff_and_keeps_below():
    t = np.arange(0, 8, 1 / 64)
    lo, hi = np.sin(2 * np.pi * 1.0 * t), np.sin(2 * np.pi * 20.0 * t)
    out, note = rig.lowpass(lo + hi, 64.0, 10.0)
    core = slice(64, -64)
    assert note == ""
    # order-4 Butterworth run forwards and backwards: |H(20 Hz)|^2 = 1 / (1 + 2^8) = 0.0039
    assert np.max(np.abs(out - lo)[core]) < 0.01
    same, note = rig.lowpass(lo + hi, 16.0, 10.0)   # Table 1's 16 Hz: Nyquist 8 Hz, nothing above 10 Hz
    assert "Nyquist" in note and np.array_equal(same, lo + hi)


def test_table_1_rate_of_16_hz_reduces_unfiltered_with_a_warning(tmp_path):
    """At Table 1's 16 Hz the 10 Hz cut-off is above the Nyquist frequency: no filter, said twice (bare, run);
    the pass means are still within their uncertainty (the lug oscillation averages out over a pass)."""
    run, bare = synthetic_rig_run(tmp_path, TRUTHS[:2], seed=27, case={"rate": 16.0})
    r = sw.reduce_rig_run(run, bare=bare, depth=DEPTH, warn=False)
    assert sum("Nyquist frequency 8 Hz" in w for w in r.warnings) == 2
    for p, t in zip(r.passes, TRUTHS):
        assert p.samples == 70   # 1.8 m at 0.42 m/s, 16 Hz
        assert abs(p.slip - t["slip"]) <= p.slip_uncertainty
        assert abs(p.final_length - t["final_length"]) <= p.final_length_uncertainty
        assert abs(p.motion_resistance - t["motion_resistance"]) <= p.motion_resistance_uncertainty


def test_geometry_file_overrides_and_clears_the_placeholder(tmp_path, files):
    run, bare = files
    geo = tmp_path / "rig.toml"
    geo.write_text('towbar_length_mm = 1000\ntowbar_offset_m = 0.0\ndeflected_radius_bare_m = 0.1946\n')
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = sw.reduce_rig_run(run, bare=bare, depth="15 cm", geometry=geo)
    assert r.warnings == () and r.geometry.towbar_length == 1.0


def test_s_sf_above_the_depth_is_a_warning(files):
    run, bare = files
    r = sw.reduce_rig_run(run, bare=bare, depth=0.06, warn=False)   # s_sf 45-52 mm is fine in 6 cm ...
    assert not any("exceeds the initial depth" in w for w in r.warnings)
    r = sw.reduce_rig_run(run, bare=bare, depth=0.03, warn=False)   # ... not in 3 cm
    assert sum("exceeds the initial depth" in w for w in r.warnings) == 3


def test_passes_csv_round_trip(tmp_path, reduced):
    p = reduced.to_csv(tmp_path / "passes.csv")
    meta, rows = rig.read_passes_csv(p)
    assert meta == {"depth_m": DEPTH, "wheel_load_N": 1300.0}
    assert rows[0]["final_length"] == pytest.approx(reduced.passes[0].final_length, rel=1e-5)


def _edit(src, dst, fn):
    lines = src.read_text().splitlines()
    dst.write_text("\n".join(fn(lines)) + "\n")
    return dst


@pytest.mark.parametrize("case, expect", [
    ("missing", "column tow_force"),
    ("units", "column axle_height_N"),
    ("nopulses", "pulses"),
    ("time", "a time later"),
    ("cell", "a number"),
])
def test_bad_run_file_one_line_exit_2(tmp_path, files, capsys, case, expect):
    run, bare = files
    def fn(lines):
        head = lines[1].split(",")
        if case == "missing":
            return [lines[0], ",".join(h for h in head if h != "tow_force_N")] + [
                ",".join(c for k, c in enumerate(l.split(",")) if head[k] != "tow_force_N") for l in lines[2:]]
        if case == "units":
            return [lines[0], lines[1].replace("axle_height_mm", "axle_height_N")] + lines[2:]
        if case == "nopulses":
            return lines[:2] + [",".join(l.split(",")[:-1] + ["0"]) for l in lines[2:]]
        if case == "time":
            return lines[:2] + [lines[3], lines[2]] + lines[4:]
        return lines[:2] + [lines[2].replace(lines[2].split(",")[4], "abc", 1)] + lines[3:]
    bad = _edit(run, tmp_path / "bad.csv", fn)
    code = cli(["rig", "reduce", str(bad), "--bare", str(bare), "--depth", "0.15"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len([e for e in err if not e.startswith("snowwheel: warning")]) == 1 and expect in err[-1]


def test_bad_geometry_and_depth_exit_2(tmp_path, files, capsys):
    run, bare = files
    geo = tmp_path / "g.toml"
    geo.write_text("tow_length_m = 1.0\n")
    assert cli(["rig", "reduce", str(run), "--bare", str(bare), "--depth", "0.15", "--geometry", str(geo)]) == 2
    assert "tow_length_m" in capsys.readouterr().err
    assert cli(["rig", "reduce", str(run), "--bare", str(bare), "--depth", "-1"]) == 2
    assert cli(["rig", "reduce", str(run), "--bare", str(bare), "--depth", "0.15", "--cutoff", "abc"]) == 2
    assert "cutoff" in capsys.readouterr().err
    geo.write_text("towbar_length_N = 1.0\n")   # a force for a length
    assert cli(["rig", "reduce", str(run), "--bare", str(bare), "--depth", "0.15", "--geometry", str(geo)]) == 2
    assert "towbar_length_N" in capsys.readouterr().err
    with pytest.raises(InputError, match="one bare-track run per file"):
        rig.read_rig_csv(run, bare=True)


def test_cli_reduce_writes_passes_csv(tmp_path, files, capsys):
    run, bare = files
    out = tmp_path / "passes.csv"
    assert cli(["rig", "reduce", str(run), "--bare", str(bare), "--depth", "15cm", "-o", str(out)]) == 0
    text = out.read_text()
    assert "# depth_m = 0.15" in text and "motion_resistance_uncertainty_N" in text
    assert "stand-in" in capsys.readouterr().err   # the placeholder warning travels to stderr and the file
    assert "# warning: towbar_length" in text


@pytest.mark.slow
def test_model_generated_run_recovered_and_compared(tmp_path, capsys):
    """The issue's example: the model's own passes (M1, 0.15 m) -> rig channels -> reduce -> within uncertainty;
    rig compare then puts the model beside them (errors within the uncertainty, since the data are the model's)."""
    res = sw.solve_passes(snow="M1", depth=DEPTH, passes=6)
    truths = [dict(slip=p.slip, final_length=p.final_length, motion_resistance=p.motion_resistance)
              for p in res.passes]
    run, bare = synthetic_rig_run(tmp_path, truths, seed=3)
    out = tmp_path / "passes.csv"
    assert cli(["rig", "reduce", str(run), "--bare", str(bare), "--depth", "0.15", "-o", str(out)]) == 0
    meta, rows = rig.read_passes_csv(out)
    for r, t in zip(rows, truths):
        for q in ("slip", "final_length", "motion_resistance"):
            assert abs(r[q] - t[q]) <= r[q + "_uncertainty"], q
    fig = tmp_path / "cmp.png"
    capsys.readouterr()
    assert cli(["rig", "compare", str(out), "--snow", "M1", "-o", str(fig), "--format", "json"]) == 0
    import json
    d = json.loads(capsys.readouterr().out)
    assert all(r["within_uncertainty"] for r in d["rows"]) and fig.stat().st_size > 10_000
