"""The machine solve (compiled chain at a slip, Brent, the steepest slope by secant) against the algorithm it
replaced, kept verbatim in reference_drive.py (drive.py of commit 431889c); the machine over its own ruts;
layered snow."""
import json
import math
import sys
from pathlib import Path

import pytest

from snowwheel.errors import EquilibriumError, InputError, UnknownNameError
from snowwheel.machines import drive, drive_passes, resolve_machine
from snowwheel.materials.catalogue import resolve_snow
from snowwheel.passes.run import SnowState, solve_passes
from snowwheel.snowpack.snowpack import SnowLayer, Snowpack
from snowwheel.tyre.tyre import resolve_tyre

sys.path.insert(0, str(Path(__file__).parent))
import reference_drive as reference  # noqa: E402

DATA = Path(__file__).parent / "data"
RIG = DATA / "rig-4x4.toml"
FRONT = DATA / "rig-front-drive.toml"
TOWED3 = DATA / "rig-towed-3.toml"
EXAMPLES = Path(__file__).parents[2] / "examples" / "snowpacks"

FOREST = ("forwarder-8w", "forwarder-8w-unloaded", "harvester-6w", "farm-tractor-trailer", "light-4x4")
CASES = ([(m, "M3", 0.4, g) for m in FOREST for g in (0.0, 0.15)]
         + [(m, "M1", 0.15, 0.0) for m in FOREST]
         + [(str(p), "M1", 0.15, g) for p in (RIG, FRONT) for g in (0.0, 0.03)]
         + [(str(FRONT), "M1", 0.10, 0.0), (str(RIG), "M2", 0.15, 0.0), (str(RIG), "M1", 0.25, 0.0),
            ("test-axle", "M1", 0.15, 0.0)])


def _resolves(name) -> bool:
    m = resolve_machine(name)
    try:
        for k in range(len(m.axles)):
            resolve_tyre(m.tyre_spec(k))
    except UnknownNameError:
        return False
    return True


def _close(a: float, b: float, tol: float) -> bool:
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return abs(a - b) <= tol


@pytest.mark.parametrize("machine,snow,depth,grade", CASES, ids=[f"{Path(c[0]).stem}-{c[1]}-{c[2]}-{c[3]}"
                                                                   for c in CASES])
def test_drive_agrees_with_the_algorithm_it_replaced(machine, snow, depth, grade):
    if not _resolves(machine):
        pytest.skip(f"{machine}: a tyre of it does not resolve here (size markings need the tyre catalogue)")
    try:
        old = reference.drive(machine, snow=snow, depth=depth, slope=grade)
    except EquilibriumError as exc:
        with pytest.raises(EquilibriumError) as new_exc:
            drive(machine, snow=snow, depth=depth, slope=grade)
        assert new_exc.value.kind == exc.kind
        return
    new = drive(machine, snow=snow, depth=depth, slope=grade)
    weight = resolve_machine(machine).weight
    assert new.verdict == old.verdict
    assert new.reason.split(":")[0].split(" ")[:3] == old.reason.split(":")[0].split(" ")[:3]
    # the operating slip: bisection to 1e-6 there, Brent to 1e-6 here
    assert _close(new.slip, old.slip, 1e-4)
    # the largest pull: the same bounded Brent, stopped at 1e-4 instead of 1e-5 in slip
    assert _close(new.spare_drawbar_pull, old.spare_drawbar_pull, 0.005 * weight)
    assert _close(new.motion_resistance, old.motion_resistance, 0.005 * weight)
    # the steepest slope: Brent to 1e-4 in grade there, a bracket of 1e-4 here (or the same search limit);
    # where the spare pull has several zeros in grade (jumps of the traction model) the old Brent search may
    # end at a later one (or at a touch of zero): the new one must then be a sign change of the spare pull
    assert (abs(new.max_grade) == 1.0) == (abs(old.max_grade) == 1.0)
    if not _close(new.max_grade, old.max_grade, 1e-3):
        below = drive(machine, snow=snow, depth=depth, slope=new.max_grade - 2e-4)
        above = drive(machine, snow=snow, depth=depth, slope=new.max_grade + 2e-4)
        assert (below.spare_drawbar_pull >= 0.0) == (new.spare_drawbar_pull >= 0.0)
        assert (above.spare_drawbar_pull >= 0.0) != (new.spare_drawbar_pull >= 0.0)
    assert _close(new.clearance_margin, old.clearance_margin, 1e-4)
    assert len(new.axles) == len(old.axles)
    for a, b in zip(new.axles, old.axles):
        assert a.regime == b.regime and a.pass_number == b.pass_number
        assert _close(a.rut_depth, b.rut_depth, 1e-4)
    # the notes on a driven axle pulling more than its load: the same condition in both
    assert any("times its load" in n for n in new.notes) == any("times its load" in n for n in old.notes)
    assert new.solves > 0 and new.evaluations >= new.solves
    d = new.to_dict()
    assert d["solves"] == new.solves and d["evaluations"] == new.evaluations
    json.dumps(d, allow_nan=False)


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
    assert res.verdict in ("go", "no-go") and res.reason
    assert res.depth == pytest.approx(0.5)
    d = res.to_dict()
    assert [x["thickness_m"] for x in d["snowpack"]["layers"]] == pytest.approx([0.2, 0.3])
    json.dumps(d, allow_nan=False)
    shallow = drive(FRONT, snowpack=EXAMPLES / "new-over-old-shallow.toml")
    assert shallow.verdict in ("go", "no-go") and shallow.axles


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
