"""The model's CLI: outputs, scenario files and one-line errors with exit code 2."""
import json
import subprocess
import sys

import pytest

EXE = [sys.executable, "-m", "snowwheel.cli.main"]


def run(*args, check_rc=None):
    p = subprocess.run([*EXE, *args], capture_output=True, text=True, timeout=300)
    if check_rc is not None:
        assert p.returncode == check_rc, (p.returncode, p.stdout[-2000:], p.stderr[-2000:])
    return p


def test_passes_json_is_the_stable_schema():
    d = json.loads(run("passes", "--snow", "M6", "--depth", "0.15", "--format", "json", check_rc=0).stdout)
    assert d["snow"] == "M6" and d["tyre"] == "trelleborg-4.00-8" and d["depth_m"] == 0.15 and d["load_N"] == 1300.0
    assert [p["pass"] for p in d["passes"]] == [1, 2, 3, 4, 5, 6]
    p1 = d["passes"][0]
    assert p1["regime"] == "snow" and 0.0 <= p1["flow_resistance_share"] <= 1.0
    assert p1["flow_sector_rad"] == pytest.approx(0.603, abs=0.05)


def test_passes_table_and_units_on_the_command_line():
    out = run("passes", "--snow", "M1", "--depth", "15 cm", "--passes", "2", check_rc=0).stdout
    assert "M1 | trelleborg-4.00-8 | depth 0.15 m | load 1300 N" in out
    header = next(ln for ln in out.splitlines() if "mu_r" in ln)
    cols = [c.strip() for c in header.strip("┃ ").split("┃")]
    rows = [[c.strip() for c in ln.strip("│ ").split("│")] for ln in out.splitlines() if ln.startswith("│")]
    assert [r[0] for r in rows] == ["1", "2"]
    # "15 cm" is the case of 0.15 m: the table shows the JSON's numbers at their printed precision
    d = json.loads(run("passes", "--snow", "M1", "--depth", "0.15", "--passes", "2", "--format", "json",
                       check_rc=0).stdout)
    for row, p in zip(rows, d["passes"]):
        v = dict(zip(cols, row))
        assert v["regime"] == p["regime"]
        assert float(v["z (mm)"]) == pytest.approx(1e3 * p["sinkage_m"], abs=0.005)
        assert float(v["mu_r"]) == pytest.approx(p["motion_resistance_coefficient"], abs=5e-5)
        assert float(v["slip"]) == pytest.approx(p["slip"], abs=5e-5)
    # and the first pass's sectors are Table 13's for M1 (0.078 and 1.484 rad) to the validation's 0.05 rad
    first = dict(zip(cols, rows[0]))
    assert float(first["flow rad"]) == pytest.approx(0.078, abs=0.05)
    assert float(first["comp rad"]) == pytest.approx(1.484, abs=0.05)


def test_run_scenario_with_units(tmp_path):
    sc = tmp_path / "case.toml"
    sc.write_text('snow = "M2"\ndepth_cm = 10\nload = "1.3 kN"\nspeed_m_s = 0.42\npasses = 3\n')
    d = json.loads(run("run", str(sc), "--format", "json", check_rc=0).stdout)
    assert d["depth_m"] == pytest.approx(0.10) and d["load_N"] == pytest.approx(1300.0) and len(d["passes"]) == 3


def test_validate_json_has_every_case():
    d = json.loads(run("validate", "--format", "json", check_rc=0).stdout)
    assert [(c["snow"], c["depth_m"]) for c in d["cases"]] == [
        ("M1", 0.15), ("M2", 0.15), ("M3", 0.15), ("M4", 0.15), ("M5", 0.15), ("M6", 0.15), ("M1", 0.10), ("M1", 0.05)]
    assert all(len(c["passes"]) == 6 for c in d["cases"])
    assert sum(c["within"] for c in d["checks"]) == len(d["checks"]) - 3


def test_snow_and_tyre_commands():
    assert "M6" in run("snow", "list", check_rc=0).stdout
    d = json.loads(run("snow", "show", "M3", "--format", "json", check_rc=0).stdout)
    assert d["density"] == 337.0 and d["p_w"] == [52.16e3, 36.42e3]
    d = json.loads(run("tyre", "show", "trelleborg-4.00-8", "--format", "json", check_rc=0).stdout)
    assert d["deflected_radius_m"] == 0.1946 and d["derived"]["trailing_angle_rad"] == pytest.approx(6.583)


@pytest.mark.parametrize("args,needle", [
    (("passes", "--snow", "M9", "--depth", "0.15"), "snow = 'M9' is invalid; allowed: one of M1, M2, M3, M4, M5, M6"),
    (("passes", "--snow", "M1", "--depth", "-0.1"), "depth = -0.1 is invalid"),
    (("passes", "--snow", "M1", "--depth", "0.15", "--load", "0"), "load = 0.0 is invalid"),
    (("passes", "--snow", "M1", "--depth", "0.15", "--passes", "0"), "passes = 0 is invalid"),
    (("passes", "--snow", "M1"), "Missing option '--depth'"),
    (("tyre", "show", "nokian"), "tyre = 'nokian' is invalid; allowed: one of 16.9-28, 18.4-34,"),
    (("passes", "--snow", "M1", "--depth", "0.15", "--speed", "99"), "speed = 99.0 is invalid"),
    (("passes", "--snow", "M1", "--depth", "15 furlongs"), "depth = '15 furlongs' is invalid"),
])
def test_bad_input_is_one_line_exit_2(args, needle):
    p = run(*args, check_rc=2)
    lines = [ln for ln in p.stderr.splitlines() if ln.strip() and "compiling" not in ln]
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in p.stderr


def test_bad_scenario_files(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('snow = "M1"\ndepth = 0.15\nwheels = 4\n')
    p = run("run", str(bad), check_rc=2)
    assert "wheels = 4 is invalid" in p.stderr and str(bad) in p.stderr
    bad.write_text('snow = "M1"\ndepth = "15 furlongs"\n')
    assert "depth = '15 furlongs' is invalid" in run("run", str(bad), check_rc=2).stderr
    bad.write_text('snow = "M1"\ndepth = [0.15\n')
    assert "valid TOML" in run("run", str(bad), check_rc=2).stderr
    bad.write_text('snow = "M1"\ndepth = 0.15\npasses = 500\n')
    assert "passes" in run("run", str(bad), check_rc=2).stderr


def test_help_lists_the_commands():
    out = run("--help", check_rc=0).stdout
    for cmd in ("passes", "run", "validate", "snow", "tyre", "bench"):
        assert cmd in out
