"""The machine solve (compiled chain at a slip, Brent, the steepest slope by secant) against an independent
brute-force search over slip and grade on fine grids (brute_drive.py: only the per-wheel solvers shared); the
machine over its own ruts; layered snow."""
import json
import math
import sys
from pathlib import Path

import pytest

from snowwheel.errors import InputError
from snowwheel.machines import drive, drive_passes, resolve_machine
from snowwheel.materials.catalogue import resolve_snow
from snowwheel.passes.run import SnowState, solve_passes
from snowwheel.snowpack.snowpack import SnowLayer, Snowpack

sys.path.insert(0, str(Path(__file__).parent))
import brute_drive as brute  # noqa: E402

DATA = Path(__file__).parent / "data"
RIG = DATA / "rig-4x4.toml"
FRONT = DATA / "rig-front-drive.toml"
TOWED3 = DATA / "rig-towed-3.toml"
EXAMPLES = Path(__file__).parents[2] / "examples" / "snowpacks"

# (machine, snow, depth, grade, the steepest slope searched too): a go with a smooth steepest slope, a no-go
# whose steepest slope lies below level, a no-go stuck at the axle, a 4x4 and a four-axle forwarder
CASES = [(str(FRONT), "M1", 0.10, 0.0, True), (str(FRONT), "M1", 0.15, 0.0, True), (str(RIG), "M1", 0.25, 0.0, False),
         (str(RIG), "M1", 0.15, 0.03, False), ("forwarder-8w", "M3", 0.4, 0.0, False)]


@pytest.mark.slow
@pytest.mark.parametrize("machine,snow,depth,grade,steep", CASES,
                         ids=[f"{Path(c[0]).stem}-{c[1]}-{c[2]}-{c[3]}" for c in CASES])
def test_drive_agrees_with_a_brute_force_search(machine, snow, depth, grade, steep):
    new = drive(machine, snow=snow, depth=depth, slope=grade)
    ref = brute.drive(machine, snow, depth, grade, with_steepest=steep)
    weight = resolve_machine(machine).weight
    assert new.verdict == ref.verdict
    assert ref.reason in new.reason
    if ref.axles[-1].regime == "immobilized":   # the reason names the axle that sticks
        assert new.reason.startswith(f"axle {len(ref.axles)} ")
    assert [a.regime for a in new.axles] == [a.regime for a in ref.axles]
    if ref.verdict == "go":
        # the operating slip: the grid's bracket (0.005) placed by linear interpolation, within a fifth of the
        # step where the net pull is smooth across it (measured: 5e-5 at most)
        assert new.slip == pytest.approx(ref.slip, abs=brute.SLIP_STEP / 5)
        assert new.clearance_margin == pytest.approx(ref.clearance_margin, abs=1e-3)
    if math.isfinite(ref.spare):
        # the largest net pull: the grid's maximum is below the true one by at most spare_error; drive's (26
        # slips refined by bounded Brent to 1e-4) must not be below the grid's by more than the solver tolerance
        assert new.spare_drawbar_pull >= ref.spare - 1e-5 * weight
        assert new.spare_drawbar_pull <= ref.spare + ref.spare_error + 1e-5 * weight
    if steep:
        # the steepest slope: the brute-force scan's resolution 0.001 in grade
        assert new.max_slope == pytest.approx(ref.max_grade, abs=brute.GRADE_FINE)
    json.dumps(new.to_dict(), allow_nan=False)


def test_all_towed_machine_over_its_own_ruts_gives_the_later_passes_of_solve_passes():
    m = resolve_machine(TOWED3)
    w = m.wheel_load(0)
    ref = solve_passes(snow="M1", tyre="trelleborg-4.00-8", load=w, speed=0.42, depth=0.15, passes=6)
    res = drive(m, snow="M1", depth=0.15, passes=2)
    assert res.machine_pass == 2 and res.verdict == "go"
    assert [a.pass_number for a in res.axles] == [4, 5, 6]
    for a, p in zip(res.axles, ref.passes[3:]):
        assert a.sinkage == pytest.approx(p.sinkage, rel=1e-5)
        assert a.rut_depth == pytest.approx(0.15 - p.next_depth, rel=1e-5)
    # the rut the machine leaves: behind its third axle on the second pass (pass 6)
    assert res.track_states["main"].depth == pytest.approx(ref.passes[5].next_depth, rel=1e-5)
    assert res.track_states["main"].pass_number == 7
    assert res.rut_depth == pytest.approx(0.15 - ref.passes[5].next_depth, rel=1e-5)


def test_repeated_passes_start_in_the_ruts_of_the_one_before():
    # M1 0.10 m: the front-drive rig goes on every pass (in 0.15 m its front pull falls short of the rear's
    # motion resistance)
    each = drive_passes(FRONT, snow="M1", depth=0.10, passes=3)
    assert [r.machine_pass for r in each] == [1, 2, 3] and all(r.verdict == "go" for r in each)
    again = drive(FRONT, snow="M1", depth=0.10, state=each[0].track_states, passes=2)
    # the same third pass, whether from virgin snow three times or from the first pass's ruts twice
    assert again.verdict == each[2].verdict
    assert again.axles[0].pass_number == each[2].axles[0].pass_number == 5
    assert again.axles[0].sinkage == pytest.approx(each[2].axles[0].sinkage, rel=1e-6)
    assert again.spare_drawbar_pull == pytest.approx(each[2].spare_drawbar_pull, abs=1e-3 * 5200)
    # drive(passes=N) is drive_passes' last answer, its solves those of all N passes
    last = drive(FRONT, snow="M1", depth=0.10, passes=3)
    assert last.machine_pass == 3 and last.slip == pytest.approx(each[2].slip, abs=1e-5)
    assert last.solves > each[2].solves
    # the ruts do not get shallower from pass to pass (Eq. 60: the snow under the rut only compacts; in the
    # ground regime s_sn stays at diff_b, Eq. 59), and each pass's two axles add two passes to the rut
    ruts = [r.rut_depth for r in each]
    assert ruts[0] <= ruts[1] <= ruts[2] < 0.10
    assert [r.track_states["main"].pass_number for r in each] == [3, 5, 7]
    # the machine's pull is its axles' pull: net = sum of the axles' drawbar pulls (level, no drawbar load)
    for r in each:
        assert r.verdict == "go" and math.isfinite(r.slip)
    assert sum(a.drawbar_pull for a in each[2].axles) == pytest.approx(0.0, abs=1e-3 * 5200)


def test_a_no_go_pass_ends_the_passes_and_leaves_the_ruts_it_found():
    each = drive_passes(RIG, snow="M1", depth=0.25, passes=3)
    assert len(each) == 1 and each[0].verdict == "no-go"
    assert each[0].track_states["main"] == SnowState(depth=0.25)
    assert math.isnan(each[0].rut_depth)


def test_bad_state_and_passes_are_named():
    with pytest.raises(InputError) as exc:
        drive(FRONT, snow="M1", depth=0.15, state={"nowhere": SnowState(depth=0.1)})
    assert exc.value.field == "state"
    with pytest.raises(InputError) as exc:
        drive(FRONT, snow="M1", depth=0.15, passes=0)
    assert exc.value.field == "passes"
    with pytest.raises(InputError) as exc:
        drive(FRONT, snow="M1", depth=0.15, state=SnowState(depth=-1.0))
    assert exc.value.field == "state[main].depth"


def test_a_snowpack_of_one_snow_drives_as_that_snow():
    m1 = resolve_snow("M1")
    plain = drive(FRONT, snow="M1", depth=0.10)  # a go: an operating slip to compare
    assert plain.verdict == "go" and math.isfinite(plain.slip)
    one = drive(FRONT, snowpack=Snowpack(layers=(SnowLayer(thickness=0.10, snow=m1),), name="one"))
    assert one.verdict == plain.verdict and one.slip == pytest.approx(plain.slip, abs=1e-9)
    assert one.spare_drawbar_pull == pytest.approx(plain.spare_drawbar_pull, rel=1e-9)
    # two layers of the same snow: the layers' series law with equal laws is that law (forces.layered), so the
    # machine answers as in one snow, to the solver tolerance
    two = drive(FRONT, snowpack=Snowpack(layers=(SnowLayer(thickness=0.04, snow=m1),
                                                 SnowLayer(thickness=0.06, snow=m1)), name="two"))
    assert two.verdict == plain.verdict
    assert two.slip == pytest.approx(plain.slip, abs=1e-4)
    assert two.spare_drawbar_pull == pytest.approx(plain.spare_drawbar_pull, abs=1e-3 * 5200)
    for a, b in zip(two.axles, plain.axles):
        assert a.sinkage == pytest.approx(b.sinkage, rel=1e-5)
    assert len(two.track_states["main"].layers) == 2


def test_the_new_over_old_snowpack_is_answered():
    res = drive(RIG, snowpack=EXAMPLES / "new-over-old.toml")
    # 0.5 m of snow over the test tyre's r_d + r = 0.398 m: the front wheels are buried, whatever the layers
    assert res.verdict == "no-go" and res.reason.startswith("axle 1 buried")
    assert [a.regime for a in res.axles] == ["immobilized"]
    assert res.depth == pytest.approx(0.5)
    d = res.to_dict()
    assert [x["thickness_m"] for x in d["snowpack"]["layers"]] == pytest.approx([0.2, 0.3])
    json.dumps(d, allow_nan=False)
    # 0.15 m (less than r_d = 0.195 m): the wheels sink through the light new snow to the ground (both axles in
    # the ground regime), whose traction lets the front-drive rig go with pull to spare
    shallow = drive(FRONT, snowpack=EXAMPLES / "new-over-old-shallow.toml")
    assert shallow.verdict == "go" and shallow.reason.startswith("runs at slip")
    assert [a.regime for a in shallow.axles] == ["ground", "ground"]
    assert shallow.spare_drawbar_pull > 0.0
    assert sum(a.drawbar_pull for a in shallow.axles) == pytest.approx(0.0, abs=1e-3 * 5200)


def test_cli_drive_passes_and_snowpack():
    import subprocess
    exe = [sys.executable, "-m", "snowwheel.cli.main", "drive", "--machine", str(FRONT), "--format", "json"]
    p = subprocess.run([*exe, "--snowpack", str(EXAMPLES / "new-over-old-shallow.toml"), "--passes", "2"],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["snowpack"]["depth_m"] == pytest.approx(0.15)
    assert d["verdict"] == "go" and d["machine_pass"] == 2 and d["axles"][0]["pass"] == 3
    assert d["solves"] > 0 and d["evaluations"] > 0
    p = subprocess.run([*exe, "--snow", "M1", "--depth", "10 cm", "--passes", "2"], capture_output=True, text=True,
                       timeout=600)
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["machine_pass"] == 2 and d["axles"][0]["pass"] == 3 and d["rut_depth_m"] > 0.0
    p = subprocess.run([*exe, "--snow", "M1"], capture_output=True, text=True, timeout=600)
    assert p.returncode == 2 and "--depth" in p.stderr


def _synthetic_steepest(monkeypatch, spare_of_grade, grade=0.0):
    """limits._max_grade on a spare pull given as a function of grade (each walk answers it at its grade)."""
    import importlib
    from types import SimpleNamespace

    limits = importlib.import_module("snowwheel.machines.limits")
    from snowwheel.machines.walk import _Walk

    def walk(ch, operating=True, sign_only=False):
        return _Walk(spare=spare_of_grade(ch), spare_slip=0.1)
    monkeypatch.setattr(limits, "_walk", walk)
    return limits._max_grade(lambda g: g, SimpleNamespace(weight=1e4), 0.0, grade, _Walk(spare=spare_of_grade(grade)))


def test_steepest_slope_search_finds_the_first_sign_change(monkeypatch):
    w = 1e4
    # smooth: k cos(slope) - m g sin(slope), zero at grade k / W = 0.3 exactly
    smooth = _synthetic_steepest(monkeypatch, lambda g: 0.3 * w * math.cos(math.atan(g)) - w * math.sin(math.atan(g)))
    assert smooth.grade == pytest.approx(0.3, abs=1e-4) and smooth.jump is None
    # the same with a window of no pull from 10 % to 13 % (wider than the 2 % scan step): the first sign
    # change is the jump at 10 %, which the secant alone (aimed at 30 %) steps over
    def windowed(g):
        return -0.05 * w if 0.10 <= g <= 0.13 else 0.3 * w * math.cos(math.atan(g)) - w * math.sin(math.atan(g))
    first = _synthetic_steepest(monkeypatch, windowed)
    assert first.grade == pytest.approx(0.10, abs=1e-4) and first.grade < 0.10 and first.jump is not None
    assert first.jump[0] > 0.0 > first.jump[1]
    # a touch of zero without a sign change (spare 5e-5 W from 20 % to 20.1 %, then jumping up) is passed over
    def touch(g):
        return 0.2 * w - w * g if g < 0.2 - 1e-7 else (5e-5 * w if g < 0.2 + 1e-3 else 0.5 * w - w * g)
    passed = _synthetic_steepest(monkeypatch, touch)
    assert passed.grade == pytest.approx(0.5, abs=1e-4)
    # downhill for a no-go: the largest grade below the given one where the spare pull is not negative
    down = _synthetic_steepest(monkeypatch, lambda g: -0.1 * w - w * g, grade=0.05)
    assert down.grade == pytest.approx(-0.1, abs=1e-4)
