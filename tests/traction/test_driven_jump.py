"""The driven wheel where F_z(z) jumps across W (theta_tau moving to another shear-failure window): it sits at the
jump, on the side where the snow carries the load, as the towed wheel does (docs/model.md E3), instead of failing.

The case: the forwarder's front tyre (710/45-26.5, 28.24 kN) in 0.338 m of estimated snow of 197 kg/m3 (the map
cell where the example grid's emulator met its largest error): at slips 0.04-0.9 F_z - W jumps from about -2.4 kN
to +1.5 kN between sinkages 0.3340 and 0.33425 m (measured with the force kernel below), so no sinkage carries
exactly W. Before, every such slip raised not_converged and the machine's slip walk stopped at slip 0.03.
"""
import math
from dataclasses import replace

import numpy as np
import pytest

from snowwheel.forces import layout as Lay
from snowwheel.machines import drive, resolve_machine
from snowwheel.passes.run import SnowState, SolverOptions
from snowwheel.snowpack import estimate_snow
from snowwheel.traction import compiled as Cp
from snowwheel.traction.driven import prepare, solve_driven
from snowwheel.tyre.sizing import from_size_spec
from snowwheel.tyre.tyre import resolve_tyre


def _jump_machine(tmp):
    """forwarder-8w with the tyres these cases were found with: each axle's size rebuilt at its inflation with
    agricultural lugs (sizing.from_size_spec; before issue 23 an axle's inflation rebuilt the catalogue tyre so),
    kept in tyre files."""
    m = resolve_machine("forwarder-8w")
    axles = []
    for k, a in enumerate(m.axles):
        path = from_size_spec(m.tyre_spec(k)).to_toml(tmp / f"axle{k + 1}.toml")
        axles.append(replace(a, tyre=str(path), inflation=None))
    return replace(m, axles=tuple(axles))


@pytest.fixture(scope="module")
def case(tmp_path_factory):
    m = _jump_machine(tmp_path_factory.mktemp("tyres"))
    # read as a lab snow (natural=False): the jump near the ground is Eq. 38's whole-length reading; a natural snow's
    # compaction limit keeps this wheel at 0.197 m, far from it (docs/model.md "Mass in the track")
    snow = estimate_snow(density=197.0, liquid_water=0.0, grain_type="RG", warn=False, name="cell 197", natural=False)
    return m, snow, resolve_tyre(m.tyre_spec(0)), m.wheel_load(0)


def _fz_minus_w(snow, tyre, load, depth, slip, z):
    """F_z - W at sinkage z by the force kernel (virgin snow of ``depth``, or a SnowState), N."""
    state = depth if isinstance(depth, SnowState) else SnowState(depth=depth)
    ps = prepare(snow, tyre, load, None, state, "none", SolverOptions(), slip)[0]
    out = np.zeros(Lay.N_OUT)
    return Cp.load_residual(z, slip, ps.prm, ps.table, ps.rule.x, ps.rule.w, ps.rule.q, out)


@pytest.mark.parametrize("slip", [0.04, 0.1, 0.5])
def test_the_driven_wheel_sits_at_the_jump_on_the_carrying_side(case, slip):
    _, snow, tyre, load = case
    r = solve_driven(snow=snow, tyre=tyre, load=load, state=SnowState(depth=0.338), slip=slip)
    assert r.regime == "snow" and r.discontinuity is True
    assert 0.3340 < r.sinkage < 0.33425          # the jump, bracketed by the kernel's own F_z above
    # the side returned carries the load; a micrometre shallower the snow does not (the jump is there)
    assert r.vertical_force >= load
    assert _fz_minus_w(snow, tyre, load, 0.338, slip, r.sinkage - 1e-6) < -SolverOptions().rtol * load
    assert r.vertical_force - load < 0.2 * load   # by the jump's upper step (1.5 kN at slip 0.1, 3.6 kN at 0.5)


def test_a_smooth_root_is_not_flagged(case):
    _, snow, tyre, load = case
    r = solve_driven(snow=snow, tyre=tyre, load=load, state=SnowState(depth=0.338), slip=0.02)
    assert r.regime == "snow" and not r.discontinuity
    assert abs(r.vertical_force - load) <= SolverOptions().rtol * load


def test_the_machine_is_continuous_across_the_depths_of_the_jump(case):
    """Across 0.335-0.341 m the spare drawbar pull moved from 69 kN to -2.8 kN (no-go) and back to 37 kN before
    (the walk stopped where the front axle had no answer); now it changes by less than 2 % of the weight."""
    m, snow, _, _ = case
    spares = [drive(m, snow=snow, depth=d).spare_drawbar_pull for d in (0.335, 0.3375, 0.338, 0.3385, 0.341)]
    assert all(math.isfinite(s) and s > 0 for s in spares)
    assert max(spares) - min(spares) < 0.02 * m.weight


@pytest.fixture(scope="module")
def snow175():
    return estimate_snow(density=175.0, liquid_water=0.0, grain_type="RG", warn=False, name="cell 175", natural=False)


def test_the_wheel_stops_where_the_snow_first_carries_it_though_the_deepest_sinkage_does_not(case, snow175):
    """0.48 m of 175 kg/m3, slip 0.2: F_z - W crosses zero upwards near z = 0.447 m and falls to -24 kN within
    6 mm of the ground (theta_tau jumping forward), so the deepest sinkage does not carry the load. Before, the
    cold scan put the wheel on the ground there, and the warm start (from a neighbouring slip) found the snow's
    root: the machine's spare pull alternated between 56 and 74 kN from one millimetre of depth to the next."""
    _, _, tyre, load = case
    assert _fz_minus_w(snow175, tyre, load, 0.48, 0.2, 0.48) < -0.5 * load       # the deepest sinkage
    assert _fz_minus_w(snow175, tyre, load, 0.48, 0.2, 0.46) > 0.0                # 20 mm above it carries
    r = solve_driven(snow=snow175, tyre=tyre, load=load, state=SnowState(depth=0.48), slip=0.2)
    assert r.regime == "snow" and r.ground_force == 0.0
    assert abs(r.vertical_force - load) <= SolverOptions().rtol * load
    # the shallowest root: just above it the snow does not carry the load
    assert 0.44 < r.sinkage < 0.46
    assert _fz_minus_w(snow175, tyre, load, 0.48, 0.2, r.sinkage - 1e-4) < 0.0


def test_the_machine_spare_pull_is_smooth_where_the_front_wheel_nears_the_ground(case, snow175):
    m = case[0]
    spares = [drive(m, snow=snow175, depth=d).spare_drawbar_pull for d in (0.476, 0.478, 0.480, 0.482, 0.484)]
    assert max(spares) - min(spares) < 0.01 * m.weight      # 56.3 to 55.9 kN measured


def _grid_cases():
    """The forwarder's front tyre in virgin snow and its second axle in the front one's rut, over the densities
    and depths of the example map grid, at six slips."""
    m = resolve_machine("forwarder-8w")
    t0, w0 = from_size_spec(m.tyre_spec(0)), m.wheel_load(0)
    out = []
    for rho in (175.0, 197.0, 250.0, 320.0):
        snow = estimate_snow(density=rho, liquid_water=0.0, grain_type="RG", warn=False, name=f"cell {rho:g}",
                             natural=False)  # the ground regime of the lab reading (a natural snow never reaches it)
        for depth in (0.15, 0.34, 0.48, 0.6, 0.9):
            out.append((snow, t0, w0, SnowState(depth=depth)))
            first = solve_driven(snow=snow, tyre=t0, load=w0, state=SnowState(depth=depth), slip=0.05)
            if first.regime != "immobilized":
                out.append((snow, t0, w0, first.next_state()))
    return out


def test_every_ground_answer_holds_against_all_near_top_sinkages():
    """The fast exit of _below_deepest (theta_tau and theta_cs the same at the highest check and at the deepest
    sinkage: one window, F_z rising with z) against the full check: wherever the wheel is put on the ground, none
    of the sinkages top_sinkages lists carries the load (F_z evaluated directly)."""
    grounds = 0
    for snow, tyre, load, state in _grid_cases():
        for slip in (-0.05, 0.02, 0.05, 0.1, 0.3, 0.6):
            r = solve_driven(snow=snow, tyre=tyre, load=load, state=state, slip=slip)
            if r.regime != "ground":
                continue
            grounds += 1
            for z in Cp.top_sinkages(r.sinkage):
                assert _fz_minus_w(snow, tyre, load, state, slip, z) < 0.0, (snow.name, state, slip, z)
    assert grounds >= 20


def test_a_natural_snow_s_driven_wheel_at_a_jump_mixes_the_sides_that_carry_the_load():
    """docs/model.md M7 for the driven wheel: the forwarder's second axle (28.24 kN) braking at slip -0.3 in the
    front axle's rut (0.271 m of estimated 250 kg/m3 natural snow, compacted to 441 kg/m3, s_cop 0.112 m; a state
    of the drive in 0.5 m at -2 %). F_z - W is about -W up to z = 0.056 m and jumps to about +2 W there (bracketed
    here by bisection on the force kernel, independently of the solver). The answer mixes the two sides in the
    shares that carry the load: F_z = W, and its axle torque and drawbar pull are the kernel's mixture (one side,
    E3's reading, gave a torque of -6.6 kN m and a pull of -7.8 kN, with F_z about 3 W)."""
    from snowwheel.forces import layout as Lay
    m = resolve_machine("forwarder-8w")
    snow = estimate_snow(density=250.0, liquid_water=0.0, grain_type="RG", warn=False, name="natural 250")
    tyre, load, slip = resolve_tyre(m.tyre_spec(1)), 28237.50506362445, -0.3
    state = SnowState(depth=0.27060740509706527, carried_compression=0.11168033450143484, pass_number=2,
                      density=441.2078815216323)
    r = solve_driven(snow=snow, tyre=tyre, load=load, state=state, slip=slip)
    assert r.regime == "snow" and r.discontinuity
    assert r.vertical_force == pytest.approx(load, rel=1e-9)
    # the jump, by bisection on F_z - W (the kernel alone)
    lo, hi = 0.05, 0.06
    assert _fz_minus_w(snow, tyre, load, state, slip, lo) < 0 < _fz_minus_w(snow, tyre, load, state, slip, hi)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if _fz_minus_w(snow, tyre, load, state, slip, mid) < 0:
            lo = mid
        else:
            hi = mid
    ps = prepare(snow, tyre, load, None, state, "none", SolverOptions(), slip)[0]
    sides = []
    for z in (lo, hi):
        out = np.zeros(Lay.N_OUT)
        Cp.load_residual(z, slip, ps.prm, ps.table, ps.rule.x, ps.rule.w, ps.rule.q, out)
        sides.append(out)
    f_lo, f_hi = sides[0][Lay.O_FZ] - load, sides[1][Lay.O_FZ] - load
    assert f_lo < -0.5 * load and f_hi > 0.5 * load                       # a jump, not a root
    w = -f_lo / (f_hi - f_lo)
    mixed = (1 - w) * sides[0] + w * sides[1]
    assert lo - 1e-9 <= r.sinkage <= hi + 1e-9
    assert r.axle_torque == pytest.approx(-mixed[Lay.O_T], rel=1e-4)
    deeper = -sides[1][Lay.O_T]
    assert abs(r.axle_torque - deeper) > 0.2 * abs(deeper)                 # not the deeper side's alone
