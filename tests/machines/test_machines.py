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
    assert level.verdict == "go" and 0.0 < level.max_slope < 1.0 and not level.max_slope_at_jump
    g = level.max_slope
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
    assert below.max_slope == pytest.approx(g, abs=5e-4)
    assert above.max_slope == pytest.approx(g, abs=5e-4)
    # the first sign change from level: the spare pull is not negative at any grade between
    for frac in (0.25, 0.5, 0.75):
        assert drive(FRONT, snow="M1", depth=0.10, slope=frac * g).spare_drawbar_pull >= 0.0


def test_steepest_slope_at_a_jump_of_the_spare_pull():
    # farm-tractor-trailer in M1 0.15 m: the spare pull jumps across zero with grade (the traction model's
    # jumps); the steepest slope is the first grade from level where it is below zero, and notes say it jumps
    name = "farm-tractor-trailer"
    m = resolve_machine(name)
    level = drive(name, snow="M1", depth=0.15)
    g = level.max_slope
    assert level.verdict == "go" and 0.0 < g < 1.0 and level.max_slope_at_jump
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


def test_belly_in_the_snow_drags_and_a_light_rig_is_high_centred(tmp_path):
    # the 530 kg rig with a 0.10 m clearance (the file gives no belly: 1 m wide, the 1 m wheelbase long) in
    # 0.15 m of M1: 45 mm of snow stand above the belly, whose compression (Eq. 39) carries more than the weight
    p = tmp_path / "low.toml"
    p.write_text(RIG.read_text().replace('ground_clearance = "0.25 m"', 'ground_clearance = "0.10 m"'))
    res = drive(p, snow="M1", depth=0.15)
    assert res.verdict == "no-go" and res.reason.startswith("belly: high-centred")
    assert res.clearance_margin < 0.0 and res.undercarriage_drag > 0.0
    deepest = max(a.wheel_depth for a in res.axles)
    assert res.clearance_margin == pytest.approx(0.10 - deepest, abs=1e-12)
    # a narrow belly (0.05 m, a frame rail) only drags: go, with the drag in the resistance and the reason
    p.write_text(RIG.read_text().replace('ground_clearance = "0.25 m"', 'ground_clearance = "0.10 m"\n'
                                         'belly_width = "0.05 m"'))
    res = drive(p, snow="M1", depth=0.15)
    assert res.verdict == "go" and "undercarriage drag" in res.reason and res.undercarriage_drag > 0.0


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


# issue 15's forest case (M3, 0.4 m), each machine's verdict and why (in shallow snow the towed kernel does not
# converge near ground contact for some large tyres: docs/machines.md)
FOREST_M3 = {
    # the 710/45-26.5 (r_d 0.548 m) reaches the ground through 0.4 m behind the front axle: the frozen ground's
    # traction (Brixius) pulls the machine with about a third of its weight to spare
    "forwarder-8w": ("go", "runs at slip"),
    "forwarder-8w-unloaded": ("go", "runs at slip"),
    "harvester-6w": ("go", "runs at slip"),
    # the tractor pulls, but not the towed trailer axles' motion resistance in 0.4 m of snow as well
    "farm-tractor-trailer": ("no-go", "no slip balances"),
    # the crrel-civ wheel (r_d 0.335 m) cannot reach the ground under 0.4 m, and the snow carries only part of
    # its load at full sinkage: the front axle sinks to the axle
    "light-4x4": ("no-go", "axle 1 sinks to the axle"),
}


def test_the_forest_case_covers_every_built_in_machine():
    assert set(FOREST_M3) == set(builtin_names()) - {"test-axle"}


@pytest.mark.parametrize("name", sorted(FOREST_M3))
def test_built_in_forest_machines_drive(name):
    m = resolve_machine(name)
    res = drive(name, snow="M3", depth=0.4)
    verdict, reason = FOREST_M3[name]
    assert res.verdict == verdict and res.reason.startswith(reason), res.reason
    assert res.axles[0].wheel_load == pytest.approx(m.wheel_load(0), rel=1e-12)
    if verdict == "go":
        # the equilibrium of a go on level ground without a drawbar load: the axles' pulls sum to zero
        assert res.spare_drawbar_pull > 0.0 and res.clearance_margin > 0.0 and -0.05 < res.slip < 0.9
        assert sum(a.drawbar_pull for a in res.axles) == pytest.approx(0.0, abs=1e-3 * m.weight)
        assert all(a.regime in ("snow", "ground") for a in res.axles)
    elif reason == "no slip balances":
        assert res.spare_drawbar_pull < 0.0 and math.isnan(res.slip)
    else:
        stuck = res.axles[-1]
        tyre = resolve_tyre(m.tyre_spec(stuck.axle - 1))
        assert stuck.regime == "immobilized" and 0.4 > tyre.deflected_radius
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


def test_a_driven_axle_at_a_traction_bound_is_noted():
    # wet snow M5: Table 10's strength at zero normal pressure let the front wheels pull 1.10 times their load
    # (1435.4 N of 1300 N at slip 0.9); now they stop at the drawbar-coefficient bound tan 32 deg W = 812.3 N
    # (docs/traction.md D5), which the notes say
    res = drive(FRONT, snow="M5", depth="15 cm")
    assert res.depth == pytest.approx(0.15)
    [note] = [n for n in res.notes if "traction bound" in n]
    assert "axle 1 " in note and "drawbar-coefficient" in note and "Diamond & Bader 1955" in note
    front = resolve_machine(FRONT).wheel_load(0)
    slip = float(note.split("largest pull (")[1].split(")")[0])
    alone = solve_driven(snow="M5", load=front, speed=0.42, state=SnowState(depth=0.15), slip=slip)
    assert alone.drawbar_pull == pytest.approx(math.tan(math.radians(32.0)) * front, rel=1e-9)
    assert alone.traction_bound == "drawbar-coefficient"
    # dry M1: the front wheels pull 0.16 of their load, far from any bound: no note
    assert not any("traction bound" in n for n in drive(FRONT, snow="M1", depth=0.10).notes)
    # wet M6 0.02 m, the ground regime (they pulled 2.72 times their load): at the bound too
    wet = drive(FRONT, snow="M6", depth=0.02)
    assert any("traction bound" in n for n in wet.notes)
    assert all(a.drawbar_pull <= math.tan(math.radians(32.0)) * a.wheels * a.wheel_load * (1 + 1e-9)
               for a in wet.axles)
