"""snowwheel tyre list | show | from-size, and a forest tyre in snowwheel passes."""
import json
import subprocess
import sys

import pytest

EXE = [sys.executable, "-m", "snowwheel.cli.main"]


def run(*args, rc=0):
    p = subprocess.run([*EXE, *args], capture_output=True, text=True, timeout=600)
    assert p.returncode == rc, (p.returncode, p.stdout[-2000:], p.stderr[-2000:])
    return p


def test_from_size_json_has_the_documented_keys(tmp_path):
    out = tmp_path / "my-tyre.toml"
    d = json.loads(run("tyre", "from-size", "600/55-26.5", "--inflation", "250kPa", "--load", "45kN",
                       "--construction", "radial", "--lugs", "forestry", "-o", str(out), "--format", "json").stdout)
    for k in ("radius_m", "deflected_radius_m", "rolling_radius_m", "section_width_m", "section_height_m",
              "carcass_share", "load_N", "inflation_Pa", "width_2pi_m", "width_constant_m", "p_da", "p_db", "c_ftau"):
        assert k in d, k
    assert d["load_N"] == 45e3 and d["inflation_Pa"] == 250e3 and d["section_width_m"] == 0.6
    assert set(d["uncertainties"]) >= {"width_2pi_m", "width_constant_m", "p_da", "p_db", "c_ftau"}
    assert out.exists()
    again = json.loads(run("tyre", "show", str(out), "--format", "json").stdout)
    assert again["deflected_radius_m"] == d["deflected_radius_m"] and again["construction"] == "radial"


def test_from_size_explicit_dimensions_and_the_rig_size():
    d = json.loads(run("tyre", "from-size", "--diameter", "0.76m", "--width", "0.235m", "--inflation", "180kPa",
                       "--load", "6.8kN", "--construction", "radial", "--format", "json").stdout)
    assert d["radius_over_lugs_m"] == 0.38 and d["section_width_m"] == 0.235
    d = json.loads(run("tyre", "from-size", "4.00-8", "--inflation", "200kPa", "--load", "1.3kN",
                       "--construction", "bias", "--format", "json").stdout)
    assert abs(d["deflected_radius_m"] - 0.1946) <= 0.10 * 0.1946


@pytest.mark.parametrize("args,needle", [
    (("tyre", "from-size", "600/55", "--inflation", "250kPa", "--load", "45kN"), "size marking = '600/55'"),
    (("tyre", "from-size", "600/55-26.5", "--inflation", "2bar", "--load", "45kN"), "inflation = '2bar'"),
    (("tyre", "from-size", "--diameter", "0.76m", "--inflation", "180kPa", "--load", "6.8kN"), "size = None"),
    (("tyre", "show", "650/60-26.5"), "inflation and load"),
])
def test_bad_tyres_are_one_line_exit_2(args, needle):
    p = run(*args, rc=2)
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in p.stderr


def test_out_of_range_deflection_is_one_warning_line():
    p = run("tyre", "from-size", "4.00-8", "--inflation", "200kPa", "--load", "3.5kN", "--format", "json")
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("snowwheel: warning: ") and "outside 10-30 %" in lines[0]
    assert len(json.loads(p.stdout)["warnings"]) == 1


def test_list_and_show():
    out = run("tyre", "list").stdout
    for needle in ("710/45-26.5", "18.4-34", "crrel-civ", "trelleborg-4.00-8", "inflation range", "load rating"):
        assert needle in out, needle
    out = run("tyre", "show", "710/45-26.5").stdout
    assert "Smiley & Horne" in out and "width_2pi" in out and "unit" in out


def test_a_forest_tyre_in_snow_answers():
    # issue 14: this case must answer; the 710/45-26.5 reaches the ground through 0.4 m of M3 at 40 kN
    d = json.loads(run("passes", "--snow", "M3", "--depth", "0.4", "--tyre", "710/45-26.5", "--load", "40kN",
                       "--format", "json").stdout)
    assert d["tyre"] == "710/45-26.5" and d["load_N"] == 40e3 and len(d["passes"]) == 6
    # r_d = 0.548 m > 0.4 m: the snow under full sinkage does not carry 40 kN, so the wheel sinks through the
    # whole layer to the ground (sinkage = the depth), which carries the rest of the load; so on every pass
    assert [p["regime"] for p in d["passes"]] == ["ground"] * 6
    p1 = d["passes"][0]
    assert p1["sinkage_m"] == pytest.approx(0.4, rel=1e-9)
    assert 0.0 < p1["ground_force_N"] < 40e3 and 0.0 < p1["vertical_force_N"] < 40e3
    for p in d["passes"]:
        assert p["vertical_force_N"] + p["ground_force_N"] == pytest.approx(40e3, rel=1e-5)
