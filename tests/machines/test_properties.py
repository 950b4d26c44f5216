"""Property grid over the built-in machines x estimated snows x depths x slopes (issue 23, "Must show"): no
verdict inversion in slope (uphill: a no-go implies no-go on every steeper slope; downhill: sliding at a descent
implies sliding on every steeper one), no driven axle pulling more than tan 32 deg times its load (the cited
bound, Diamond & Bader 1955); no depth inversion of a mobility no-go (a no-go other than "slides" with a go
in deeper snow, same slope). A descent that slides in shallow snow and is held in deeper snow is counted apart
("held deeper"), not as an inversion: the snow's motion resistance opposes the motion on a descent too, so it
grows with depth on the braking side of the balance (docs/machines.md, "The verdict"). The spare pull's jumps
between neighbours are counted (``python tests/machines/test_properties.py`` prints them and every count;
docs/machines.md gives today's)."""
import math
import sys
import warnings

import pytest

from snowwheel.errors import EquilibriumError
from snowwheel.machines import drive, resolve_machine
from snowwheel.snowpack import estimate_snow

TAN32 = math.tan(math.radians(32.0))
MACHINES = ("forwarder-8w", "forwarder-8w-unloaded", "harvester-6w", "farm-tractor-trailer", "light-4x4")
SNOWS = ((120.0, "dry"), (250.0, "dry"), (400.0, "moist"), (550.0, "wet"))
DEPTHS = (0.05, 0.2, 0.45, 0.8, 1.5)
SLOPES = (-40.0, -20.0, -5.0, 0.0, 10.0, 25.0, 40.0, 60.0)


def _snow(rho, wetness):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return estimate_snow(density=rho, wetness=wetness, grain_type="RG", warn=False, name=f"{rho:g} {wetness}")


def grid(machines=MACHINES, snows=SNOWS, depths=DEPTHS, slopes=SLOPES):
    """{(machine, snow, depth, slope): DriveResult or the error's kind}."""
    out = {}
    for m in machines:
        for rho, wet in snows:
            snow = _snow(rho, wet)
            for h in depths:
                for g in slopes:
                    try:
                        out[(m, (rho, wet), h, g)] = drive(m, snow=snow, depth=h, slope=f"{g}%")
                    except EquilibriumError as exc:
                        out[(m, (rho, wet), h, g)] = exc.kind
    return out


def inversions(res):
    """(slope inversions uphill, descent inversions, depth inversions of a mobility no-go, axles over the bound,
    cases answered, slides held deeper: a "slides" no-go with a go in deeper snow, same slope)."""
    up = down = deep = over = answered = held = 0
    keys = sorted(res, key=lambda k: (k[0], k[1], k[2], k[3]))
    for k in keys:
        r = res[k]
        if isinstance(r, str):
            continue
        answered += 1
        m, s, h, g = k
        for a in r.axles:
            if a.driven and a.drawbar_pull > TAN32 * a.wheels * a.wheel_load * (1 + 1e-9):
                over += 1
        if r.verdict != "no-go":
            continue
        for g2 in SLOPES:
            o = res.get((m, s, h, g2))
            if o is None or isinstance(o, str):
                continue
            if g >= 0.0 and g2 > g and o.verdict == "go":
                up += 1
            if g < 0.0 and g2 < g and "slides" in r.reason and o.verdict == "go":
                down += 1
        for h2 in DEPTHS:
            o = res.get((m, s, h2, g))
            if h2 > h and o is not None and not isinstance(o, str) and o.verdict == "go":
                if r.limit == "slides":
                    held += 1
                else:
                    deep += 1
    return up, down, deep, over, answered, held


@pytest.mark.slow
def test_no_inversion_in_slope_and_no_axle_beyond_the_bound():
    res = grid(machines=("forwarder-8w", "light-4x4"), snows=SNOWS[:3], depths=(0.2, 0.45, 0.8))
    up, down, deep, over, answered, _held = inversions(res)
    assert answered >= 0.8 * len(res)
    assert up == 0 and down == 0 and over == 0 and deep == 0


def test_no_depth_inversion_and_deeper_snow_holds_a_steeper_descent():
    # the farm-tractor-trailer (tractor axles braked, trailer axles free-rolling) in estimated 120 kg/m3 dry
    # snow: the trailer's motion resistance grows with depth (the towed model's) and on a descent it brakes, so
    # the steepest descent the machine holds grows with the depth while the tractor's braking traction barely
    # changes; no mobility no-go inverts. (With the towed wheel read at its own side of a jump of T(i) the
    # trailer resisted 24 kN at 0.45 m and held a 20 % descent there; with the two sides mixed, docs/model.md M6,
    # it resists 17 kN and holds 19 %; with the driven wheels at a jump of F_z mixed too, M7, 17.9 %.)
    res = grid(machines=("farm-tractor-trailer",), snows=((120.0, "dry"),), depths=(0.05, 0.2, 0.45, 0.8),
               slopes=(-20.0, 0.0, 25.0))
    up, down, deep, over, answered, held = inversions(res)
    assert answered == len(res)
    assert up == 0 and down == 0 and over == 0 and deep == 0
    at = lambda h, g: res[("farm-tractor-trailer", (120.0, "dry"), h, g)]  # noqa: E731
    shallow, deeper = at(0.05, -20.0), at(0.45, -20.0)
    assert (shallow.verdict, shallow.limit) == ("no-go", "slides")
    # 15.1 % at 0.05 m, 19 % at 0.45 m (at 0.2 m 14.0 %: the tractor's braking changes with depth too, so the
    # descent is not monotone in depth and need not be, docs/machines.md "Steepest descent")
    assert at(0.05, 0.0).max_descent < at(0.45, 0.0).max_descent
    # the holding force is resistance: the towed trailer axles resist more in deeper snow
    trailer = lambda r: sum(a.motion_resistance for a in r.axles if not a.driven)  # noqa: E731  (wheels together)
    assert trailer(shallow) < trailer(at(0.2, -20.0)) < trailer(deeper) and trailer(deeper) > 2.0 * trailer(shallow)


@pytest.mark.slow
def test_the_machine_mass_does_not_change_the_bound():
    # every driven axle of every built-in machine in wet snow on level ground: DP <= tan 32 deg W
    for m in MACHINES:
        r = drive(m, snow=_snow(550.0, "wet"), depth=0.2)
        for a in r.axles:
            assert a.drawbar_pull <= TAN32 * a.wheels * a.wheel_load * (1 + 1e-9) or not a.driven
        assert resolve_machine(m).weight > 0


def _jumps(machine, rho, wet, depths, tol_share=0.01):
    """Neighbours 1 mm apart whose spare pulls differ by more than tol_share of the weight."""
    snow = _snow(rho, wet)
    w = resolve_machine(machine).weight
    n = bad = 0
    for h in depths:
        a, b = (drive(machine, snow=snow, depth=x) for x in (h, h + 1e-3))
        if math.isfinite(a.spare_drawbar_pull) and math.isfinite(b.spare_drawbar_pull):
            n += 1
            bad += abs(a.spare_drawbar_pull - b.spare_drawbar_pull) > tol_share * w
    return n, bad


def _density_jumps(machine, rhos, depth, wet="dry", tol_share=0.01):
    w = resolve_machine(machine).weight
    n = bad = 0
    for rho in rhos:
        a, b = (drive(machine, snow=_snow(x, wet), depth=depth) for x in (rho, rho + 1.0))
        if math.isfinite(a.spare_drawbar_pull) and math.isfinite(b.spare_drawbar_pull):
            n += 1
            bad += abs(a.spare_drawbar_pull - b.spare_drawbar_pull) > tol_share * w
    return n, bad


if __name__ == "__main__":  # the counts of docs/machines.md
    import time
    t = time.time()
    machines = ("forwarder-8w", "farm-tractor-trailer", "light-4x4")
    snows = ((120.0, "dry"), (250.0, "dry"), (550.0, "wet"))
    res = grid(machines=machines, snows=snows)
    print(f"machines {machines}, snows {snows}, depths {DEPTHS}, slopes {SLOPES}")
    up, down, deep, over, answered, held = inversions(res)
    fails = sum(isinstance(r, str) for r in res.values())
    print(f"cases {len(res)}, answered {answered}, failed {fails}; inversions: uphill {up}, descent {down}, "
          f"depth {deep}; slides held deeper {held}; axles beyond tan 32 deg: {over}; {time.time() - t:.0f} s",
          flush=True)
    depths = [0.1 + 0.037 * k for k in range(20)]
    for m in ("forwarder-8w", "light-4x4"):
        n, bad = _jumps(m, 197.0, "dry", depths)
        n2, bad2 = _density_jumps(m, [150.0 + 9.0 * k for k in range(20)], 0.4)
        print(f"{m}: 1 mm neighbours {n}, spare pull apart by > 1 % of the weight: {bad}; 1 kg/m3 neighbours "
              f"{n2}: {bad2}", flush=True)
    sys.exit(0)
