"""Machines: axles as passes in the rut, the longitudinal equilibrium, the verdict, machine files."""
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from snowwheel.errors import InputError, UnknownNameError
from snowwheel.machines import Machine, builtin_names, drive, parse_grade, resolve_machine
from snowwheel.machines.machine import G
from snowwheel.passes.run import SnowState, solve_passes
from snowwheel.traction.driven import solve_driven
from snowwheel.tyre.tyre import resolve_tyre

DATA = Path(__file__).parent / "data"
RIG = DATA / "rig-4x4.toml"
FRONT = DATA / "rig-front-drive.toml"
TOWED3 = DATA / "rig-towed-3.toml"


def test_all_towed_machine_gives_the_passes_of_solve_passes():
    m = resolve_machine(TOWED3)
    w = m.wheel_load(0)
    assert w == pytest.approx(1300.0, rel=1e-4)  # 795.3786 kg g / 3 axles / 2 wheels
    res = drive(m, snow="M1", depth=0.15)
    ref = solve_passes(snow="M1", tyre="trelleborg-4.00-8", load=w, speed=0.42, depth=0.15, passes=3)
    assert [a.pass_number for a in res.axles] == [1, 2, 3]
    for a, p in zip(res.axles, ref.passes):
        # two solves of one equilibrium to rtol 1e-6 (docs/model.md: starts agree to 4e-6 in sinkage)
        assert a.sinkage == pytest.approx(p.sinkage, rel=1e-5)
        assert a.slip == pytest.approx(p.slip, abs=1e-5)
        assert a.motion_resistance == pytest.approx(2 * p.motion_resistance, rel=1e-5)
        assert a.rut_depth == pytest.approx(0.15 - p.next_depth, rel=1e-5)
    assert res.motion_resistance == pytest.approx(2 * sum(p.motion_resistance for p in ref.passes), rel=1e-5)
    # a trailer: it goes when towed, and needs its motion resistance as tow force on level ground
    assert res.verdict == "go" and math.isnan(res.slip)
    assert res.spare_drawbar_pull == pytest.approx(-res.motion_resistance, rel=1e-12)


def test_axles_on_their_own_track_start_on_virgin_snow(tmp_path):
    text = TOWED3.read_text().replace('driven = false\n[[axle]]\nposition = "1.2 m"',
                                      'driven = false\n[[axle]]\nposition = "1.2 m"\ntrack = "other"')
    p = tmp_path / "split.toml"
    p.write_text(text)
    res = drive(p, snow="M1", depth=0.15)
    assert [a.pass_number for a in res.axles] == [1, 2, 1]
    assert res.axles[2].sinkage == pytest.approx(res.axles[0].sinkage, rel=1e-9)


def test_verdict_flips_with_depth():
    go = drive(RIG, snow="M1", depth=0.15)
    assert go.verdict == "go" and go.spare_drawbar_pull > 0.0 and go.clearance_margin > 0.0
    # the driven wheels balance near the towed wheel's few per cent of skid (Table 13: -0.02 to -0.05)
    assert -0.05 < go.slip < 0.05
    stuck = drive(RIG, snow="M1", depth=0.25)
    # 0.25 m exceeds r_d = 0.1946 m and the snow under full sinkage carries less than the 1293 N
    assert stuck.verdict == "no-go"
    assert "sinks to the axle" in stuck.reason
    assert stuck.axles[-1].regime == "immobilized"


def test_verdict_flips_with_slope_at_the_steepest_slope():
    # M1 0.10 m: the front-drive rig goes on level ground (in 0.15 m its front pull falls short of the towed
    # rear's motion resistance: a no-go)
    level = drive(FRONT, snow="M1", depth=0.10)
    assert level.verdict == "go" and 0.0 < level.max_grade < 1.0 and not level.max_grade_at_jump
    g = level.max_grade
    below = drive(FRONT, snow="M1", depth=0.10, slope=g - 0.003)
    above = drive(FRONT, snow="M1", depth=0.10, slope=g + 0.003)
    assert below.verdict == "go"
    assert above.verdict == "no-go" and above.reason.startswith("no slip balances")
    assert above.spare_drawbar_pull < 0.0
    # the spare pull falls by about the added grade resistance m g sin(slope) (load change with cos: ~1e-5)
    m = resolve_machine(FRONT)
    drop = below.spare_drawbar_pull - above.spare_drawbar_pull
    assert drop == pytest.approx(m.weight * (math.sin(math.atan(g + 0.003)) - math.sin(math.atan(g - 0.003))),
                                 rel=0.5)
    # the steepest slope found from the slope below it agrees to the search tolerance; from the no-go above
    # it the search runs downwards to the same grade
    assert below.max_grade == pytest.approx(g, abs=5e-4)
    assert above.max_grade == pytest.approx(g, abs=5e-4)
    # the first sign change from level: the spare pull is not negative at any grade between
    for frac in (0.25, 0.5, 0.75):
        assert drive(FRONT, snow="M1", depth=0.10, slope=frac * g).spare_drawbar_pull >= 0.0


def test_steepest_slope_at_a_jump_of_the_spare_pull():
    # farm-tractor-trailer in M1 0.15 m: the spare pull jumps across zero with grade (the traction model's
    # jumps); the steepest slope is the first grade from level where it is below zero, and notes say it jumps
    name = "farm-tractor-trailer"
    m = resolve_machine(name)
    try:
        for k in range(len(m.axles)):
            resolve_tyre(m.tyre_spec(k))
    except UnknownNameError as exc:
        pytest.skip(f"{name}: a tyre does not resolve here: {exc}")
    level = drive(name, snow="M1", depth=0.15)
    g = level.max_grade
    assert level.verdict == "go" and 0.0 < g < 1.0 and level.max_grade_at_jump
    assert level.to_dict()["max_slope_at_jump"] is True and level.to_dict()["max_slope_at_search_limit"] is False
    assert any("jumps across zero at the steepest slope" in n for n in level.notes)
    # across the reported grade (bracketed to 1e-4) the spare pull changes sign by far more than the smooth
    # change in grade resistance there (1e-4 m g): a jump
    below = drive(name, snow="M1", depth=0.15, slope=g - 1e-4)
    above = drive(name, snow="M1", depth=0.15, slope=g + 1.5e-4)
    assert below.spare_drawbar_pull >= 0.0 > above.spare_drawbar_pull
    assert below.spare_drawbar_pull - above.spare_drawbar_pull > 1e-2 * m.weight
    # and it is the first: no grade between level and it has a negative spare pull (sampled every 2 %)
    for k in range(1, int(g / 0.02) + 1):
        assert drive(name, snow="M1", depth=0.15, slope=0.02 * k).spare_drawbar_pull >= 0.0, 0.02 * k


def test_drawbar_load_counts_like_grade_resistance():
    m = resolve_machine(FRONT)
    a = drive(FRONT, snow="M1", depth=0.10, drawbar_load=50.0)
    b = drive(FRONT, snow="M1", depth=0.10)
    assert a.verdict == b.verdict == "go"
    assert a.spare_drawbar_pull == pytest.approx(b.spare_drawbar_pull - 50.0, abs=1e-6 * m.weight)
    assert a.slip > b.slip
    # at the operating slip the axles' pulls together balance the drawbar load
    assert sum(x.drawbar_pull for x in a.axles) == pytest.approx(50.0, abs=1e-3 * m.weight)


def test_belly_ploughs_when_the_wheels_sink_below_the_clearance(tmp_path):
    p = tmp_path / "low.toml"
    p.write_text(RIG.read_text().replace('ground_clearance = "0.25 m"', 'ground_clearance = "0.10 m"'))
    res = drive(p, snow="M1", depth=0.15)
    assert res.verdict == "no-go" and "belly ploughs" in res.reason
    assert res.clearance_margin < 0.0
    deepest = max(a.wheel_depth for a in res.axles)
    assert res.clearance_margin == pytest.approx(0.10 - deepest, abs=1e-12)


def test_grades():
    assert parse_grade("10%") == pytest.approx(0.10)
    assert parse_grade("45 deg") == pytest.approx(1.0)
    assert parse_grade(0.2) == 0.2
    with pytest.raises(InputError) as exc:
        parse_grade("steep")
    assert exc.value.field == "slope"


BAD = [  # (edit of the rig's file, field named)
    (lambda t: t.replace('mass = "530 kg"\n', ""), "mass"),
    (lambda t: t.replace('mass = "530 kg"', 'mass = "530 parsec"'), "mass"),
    (lambda t: t.replace('mass = "530 kg"', 'mass = -5'), "mass"),
    (lambda t: t.replace('ground_clearance = "0.25 m"', 'ground_clearance = "25 furlong"'), "ground_clearance"),
    (lambda t: t.replace('speed = "0.42 m/s"', 'speed = "0 m/s"'), "speed"),
    (lambda t: t.replace("load_share = 0.5\ndriven = true\n[[axle]]", "load_share = 0.4\ndriven = true\n[[axle]]"),
     "axle.load_share"),
    (lambda t: t.replace('position = "0.8 m"', 'position = "-1 m"'), "axle[2].position"),
    (lambda t: t.replace("driven = true\n[[axle]]", 'driven = "yes"\n[[axle]]'), "axle[1].driven"),
    (lambda t: t.replace("driven = true\n[[axle]]", "driven = true\nwheels = 0\n[[axle]]"), "axle[1].wheels"),
    (lambda t: t.replace("driven = true\n[[axle]]", "driven = true\ncolour = 'red'\n[[axle]]"), "axle[1].colour"),
    (lambda t: 'turbo = true\n' + t, "turbo"),
    (lambda t: t.replace('tyre = "trelleborg-4.00-8"\nload_share = 0.5\ndriven = true\n[[axle]]',
                         'tyre = "710/45-26.5@220kPa,30kN"\ninflation = "220 kPa"\nload_share = 0.5\ndriven = true\n'
                         '[[axle]]'), "axle[1].inflation"),
    (lambda t: t.split("[[axle]]")[0], "axle"),
]


@pytest.mark.parametrize("edit,field", BAD, ids=[f for _, f in BAD])
def test_bad_machine_files_name_the_field(tmp_path, edit, field):
    p = tmp_path / "bad.toml"
    p.write_text(edit(RIG.read_text()))
    with pytest.raises(InputError) as exc:
        Machine.from_toml(p)
    assert exc.value.field == field
    assert str(p) in str(exc.value) and "\n" not in str(exc.value)


def test_unknown_machine_lists_the_built_in_ones():
    with pytest.raises(UnknownNameError) as exc:
        resolve_machine("tank")
    for n in ("forwarder-8w", "harvester-6w", "test-axle"):
        assert n in str(exc.value)


@pytest.mark.parametrize("name", builtin_names())
def test_built_in_machines_are_complete_and_cited(name):
    m = resolve_machine(name)
    assert sum(a.load_share for a in m.axles) == pytest.approx(1.0, abs=0.005)
    for key in ("mass", "ground_clearance", "speed"):
        assert key in m.sources and m.sources[key].strip()
    # every axle field that the file sets is cited for the machine or for that axle
    for k, _ in enumerate(m.axles):
        for f in ("tyre", "load_share", "driven"):
            assert f"axle.{f}" in m.sources or f"axle.{k + 1}.{f}" in m.sources, (name, k + 1, f)


def test_test_axle_is_the_dissertations_cart():
    m = resolve_machine("test-axle")
    assert m.weight == pytest.approx(2600.0, rel=1e-4)  # 2.6 kN axle (3.4)
    res = drive("test-axle", snow="M1", depth=0.15)
    ref = solve_passes(snow="M1", depth=0.15, passes=1)  # the tyre's nominal 1300 N and 0.42 m/s
    assert res.motion_resistance == pytest.approx(2 * ref[0].motion_resistance, rel=1e-5)


@pytest.mark.parametrize("name", [n for n in builtin_names() if n != "test-axle"])
def test_built_in_forest_machines_drive(name):
    m = resolve_machine(name)
    try:
        for k in range(len(m.axles)):
            resolve_tyre(m.tyre_spec(k))
    except UnknownNameError as exc:
        pytest.skip(f"{name}: its tyre {m.axles[k].tyre} does not resolve here (tyres from size markings are on "
                    f"the tyre branch): {exc}")
    # issue 15's forest case (M3, 0.4 m): deep snow, where the towed trailer axles' solve converges (in shallow
    # snow the towed kernel does not converge near ground contact for some large tyres: docs/machines.md)
    res = drive(name, snow="M3", depth=0.4)
    assert res.verdict in ("go", "no-go") and res.reason
    assert res.axles[0].wheel_load == pytest.approx(m.wheel_load(0), rel=1e-12)
    json.dumps(res.to_dict(), allow_nan=False)


EXE = [sys.executable, "-m", "snowwheel.cli.main"]


def run(*args):
    return subprocess.run([*EXE, *args], capture_output=True, text=True, timeout=600)


def test_cli_drive_json():
    p = run("drive", "--machine", str(FRONT), "--snow", "M1", "--depth", "10 cm", "--slope", "2%", "--format", "json")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    for key in ("verdict", "reason", "slip", "motion_resistance_N", "spare_drawbar_pull_N", "max_slope_pct"):
        assert key in d
    assert d["verdict"] == "go" and d["slope_pct"] == pytest.approx(2.0)
    assert d["max_slope_at_jump"] is False and 2.0 < d["max_slope_pct"] < 100.0
    for a in d["axles"]:
        for key in ("sinkage_m", "rut_depth_m", "drawbar_pull_N"):
            assert isinstance(a[key], float)


def test_cli_machine_list_show_and_bad_file(tmp_path):
    p = run("machine", "list")
    assert p.returncode == 0 and "forwarder-8w" in p.stdout and "light-4x4" in p.stdout
    p = run("machine", "show", "forwarder-8w", "--format", "json")
    d = json.loads(p.stdout)
    assert d["mass_kg"] == 24000.0 and d["axles"][0]["tyre"] == "710/45-26.5"
    assert d["wheel_loads_N"][0] == pytest.approx(0.24 * 24000.0 * G / 2)
    bad = tmp_path / "bad.toml"
    bad.write_text(RIG.read_text().replace('mass = "530 kg"', 'mass = "heavy"'))
    p = run("drive", "--machine", str(bad), "--snow", "M1", "--depth", "0.15")
    assert p.returncode == 2 and "mass" in p.stderr and len(p.stderr.strip().splitlines()) == 1


def test_drive_result_to_frame_has_one_row_per_axle_with_units_in_the_columns():
    go = drive(RIG, snow="M1", depth=0.15)
    df = go.to_frame()
    assert len(df) == len(go.axles) and list(df["axle"]) == [a.axle for a in go.axles]
    assert list(df.columns) == list(go.axles[0].to_json())
    assert {"wheel_load_N", "sinkage_m", "rut_depth_m", "drawbar_pull_N", "torque_Nm"} <= set(df.columns)
    assert df["drawbar_pull_N"].tolist() == [a.drawbar_pull for a in go.axles]
    stuck = drive(RIG, snow="M1", depth=0.25)          # the immobilized axle's forces: NaN, not None
    last = stuck.to_frame().iloc[-1]
    assert last["regime"] == "immobilized" and math.isnan(last["drawbar_pull_N"])


def test_snow_deeper_than_the_wheel_is_a_no_go_not_an_error():
    # r_d + r of the test tyre is 0.1946 + 0.2037 = 0.398 m
    res = drive(RIG, snow="M1", depth=0.5)
    assert res.verdict == "no-go" and "buried" in res.reason
    json.dumps(res.to_dict(), allow_nan=False)


def test_cli_numerical_failure_exits_3(monkeypatch, capsys):
    import snowwheel.machines as machines
    from snowwheel.cli.main import main
    from snowwheel.errors import EquilibriumError

    def fail(*args, **kwargs):
        raise EquilibriumError("not_converged", "axle 3 (600/50-22.5, pass 1): the load balance did not converge")

    monkeypatch.setattr(machines, "drive", fail)
    with pytest.raises(SystemExit) as exc:
        main(["drive", "--machine", str(RIG), "--snow", "M1", "--depth", "0.15"])
    assert exc.value.code == 3
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not_converged" in err[0] and "axle 3" in err[0]


def test_a_driven_axle_pulling_more_than_its_load_is_noted():
    # wet snow M5: Table 10's shear strength at zero normal pressure lets the front wheels pull 1.10 times
    # their load at the slip of the largest pull (docs/traction.md: 1435.4 N of 1300 N at slip 0.9, first pass)
    res = drive(FRONT, snow="M5", depth="15 cm")
    assert res.depth == pytest.approx(0.15)
    [note] = [n for n in res.notes if "times its load" in n]
    assert note.startswith("axle 1 pulls 1.10 times its load") and "snow regime" in note and "Table 10" in note
    # dry M1: no axle pulls its load, no note
    front = drive(FRONT, snow="M1", depth=0.10)
    assert front.notes == ()
    # the ground regime (M1 0.04 m): the ground's traction (at most 0.88 of the ground's share, Brixius, and
    # less where M1's Table 10 strength on the footprint is lower) keeps the pull below the load: no note
    thin = drive(FRONT, snow="M1", depth=0.04)
    assert thin.axles[0].regime == "ground" and thin.notes == ()
    # wet M6 0.02 m: at the slip of the largest pull the front wheels are in the ground regime and pull more
    # than their load (M6's strength at zero normal pressure keeps the snow's bound on the ground's traction
    # above Brixius's; the driven wheel alone, solve_driven, gives the same ratio); the note names both readings
    wet = drive(FRONT, snow="M6", depth=0.02)
    [note] = [n for n in wet.notes if "times its load" in n]
    load = resolve_machine(FRONT).wheel_load(0)
    slip = float(note.split(" at slip ")[1].split(" ")[0])
    alone = solve_driven(snow="M6", load=load, speed=0.42, state=SnowState(depth=0.02), slip=slip)
    assert alone.regime == "ground" and alone.drawbar_pull > load
    assert note.startswith(f"axle 1 pulls {alone.drawbar_pull / load:.2f} times its load")
    assert "ground regime" in note and "cone index 5 MPa" in note and "Table 10" in note
