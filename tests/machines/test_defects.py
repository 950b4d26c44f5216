"""Issue 23's smaller defects, each with its test."""
import csv
import io
import json
import math
import subprocess
import sys

import pint
import pytest

from snowwheel.errors import InputError
from snowwheel.machines import parse_grade, resolve_machine
from snowwheel.tyre.sizing import smiley_horne_deflection
from snowwheel.tyre.tyre import resolve_tyre, tyres

U = pint.UnitRegistry()
EXE = [sys.executable, "-m", "snowwheel.cli.main"]


def run(*args):
    return subprocess.run([*EXE, *args], capture_output=True, text=True, timeout=600)


def test_pint_slopes():
    assert parse_grade(10 * U.percent) == pytest.approx(0.10, rel=1e-12)
    assert parse_grade(0.2 * U.dimensionless) == pytest.approx(0.2, rel=1e-12)
    assert parse_grade(5 * U.degree) == pytest.approx(math.tan(math.radians(5.0)), rel=1e-12)
    with pytest.raises(InputError, match="slope"):
        parse_grade(3 * U.m)
    with pytest.raises(InputError, match="slope"):
        parse_grade(60 * U.degree)  # beyond 100 %


def test_an_inflation_keeps_the_catalogue_tyre_s_tread():
    base = tyres["710/45-26.5"]
    t = resolve_tyre("710/45-26.5@220kPa,28.2kN")
    assert t.lug_height == base.lug_height and t.carcass_share == base.carcass_share  # forestry lugs kept
    assert "forestry" in t.description and t.inflation == pytest.approx(220e3)
    # r_d moves by the change of the Smiley & Horne (1958) deflection, computed here from the tyre's size
    w, d = base.section_width, 2.0 * base.radius_over_lugs
    dd = smiley_horne_deflection(28.2e3, 220e3, w, d, 220e3) - smiley_horne_deflection(
        base.nominal_load, base.inflation, w, d, base.inflation)
    assert t.deflected_radius == pytest.approx(base.deflected_radius - dd, rel=1e-12)


def test_machine_show_shows_the_tyre_the_model_uses():
    p = run("machine", "show", "forwarder-8w", "--format", "json")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    t = d["tyres"][0]
    assert t["inflation_Pa"] == pytest.approx(220e3) and "forestry" in t["description"]
    m = resolve_machine("forwarder-8w")
    assert t["nominal_load_N"] == pytest.approx(m.wheel_load(0), rel=1e-5)
    p = run("machine", "show", "forwarder-8w")
    assert "tyres as the model uses them" in p.stdout


def test_drive_csv_is_csv():
    p = run("drive", "--machine", "test-axle", "--snow", "M1", "--depth", "0.15", "--format", "csv")
    assert p.returncode == 0, p.stderr
    rows = list(csv.DictReader(io.StringIO(p.stdout)))
    assert len(rows) == 1 and rows[0]["machine"] == "test-axle" and rows[0]["verdict"] == "go"
    assert float(rows[0]["depth_m"]) == 0.15 and rows[0]["axle"] == "1"


def test_peers_outside_their_range_do_not_fail_the_traction_curve():
    # issue 23: 'plate_radius = 0.355 is invalid' (exit 2) for a forestry tyre in estimated snow
    from snowwheel.peers.traction import peer_traction
    from snowwheel.snowpack.estimate import estimate_snow
    with pytest.warns(Warning):
        snow = estimate_snow(density=162.5, wetness="dry", grain_type="RG")
    pt = peer_traction(snow=snow, tyre="710/45-26.5", load=40e3, depth=0.5, slips=[0.1])
    off = [c for c in pt.curves if not c.available and c.name != "crrel-nrmm"]
    assert off and all("plate_radius" in c.notes[0] for c in off)
    json.dumps(pt.to_dict(), allow_nan=False)
