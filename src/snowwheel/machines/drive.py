"""The machine in snow, go / no-go (docs/machines.md): ``drive`` and ``drive_passes`` check the inputs, run each
pass of the machine over its own ruts from the ruts the one before left, and give the verdict with its reason and
margins: an axle immobilized before the driven wheels pull enough, no slip that balances (the spare pull short), the
belly ploughing, or go at the operating slip. The axles at one slip are ``chain._Chain``, the slip walk, operating
slip and spare pull ``walk``, the steepest slope ``limits``, the answer ``results.DriveResult``.
"""
from __future__ import annotations

import math

import numpy as np

from .._validate import check_range
from ..errors import EquilibriumDiagnostics, EquilibriumError, InputError
from ..materials.catalogue import resolve_snow
from ..passes.layers import resolve_snowpack
from ..passes.run import MAX_CARRIED_COMPRESSION, MAX_DEPTH, MAX_SPEED, SnowState, SolverOptions
from ..kinematics.cycloid import advance_per_radian
from ..traction.bound import DRAWBAR_COEFFICIENT_MAX
from ..tyre.tyre import resolve_tyre
from ..units import to_si
from .chain import _Chain, _Count, _Guesses, high_centred
from .limits import GRADE_TOL, _max_descent, _max_grade, _Steepest
from .machine import BELLY_WIDTH_DEFAULT, Machine, parse_grade, resolve_machine
from .results import DriveResult
from .walk import SKID_SLIPS, _walk, _Walk

MAX_MACHINE_PASSES = 100


def _states(machine: Machine, state, depth: float) -> dict:
    """The starting rut of every track: virgin snow of ``depth``, one SnowState for all, or per track."""
    tracks = list(dict.fromkeys(a.track for a in machine.axles))
    if state is None:
        return {t: SnowState(depth=depth) for t in tracks}
    if isinstance(state, SnowState):
        given = {t: state for t in tracks}
    elif isinstance(state, dict):
        for t in state:
            if t not in tracks:
                raise InputError("state", t, "a track of the machine: " + ", ".join(tracks))
        given = {t: state.get(t, SnowState(depth=depth)) for t in tracks}
    else:
        raise InputError("state", state, "a passes.run.SnowState or a dict of track name -> SnowState")
    for t, s in given.items():
        if not isinstance(s, SnowState):
            raise InputError(f"state[{t}]", s, "a passes.run.SnowState")
        check_range(f"state[{t}].depth", s.depth, 0.0, MAX_DEPTH, lo_open=True, unit="m")
        check_range(f"state[{t}].carried_compression", s.carried_compression, 0.0, MAX_CARRIED_COMPRESSION,
                    unit="m")
        if s.pass_number < 1:
            raise InputError(f"state[{t}].pass_number", s.pass_number, "an integer >= 1")
    return given


def drive(machine, *, snow=None, depth=None, slope=0.0, drawbar_load: float = 0.0, speed: float | None = None,
          options: SolverOptions | None = None, state=None, passes: int = 1, snowpack=None,
          tyres=None) -> DriveResult:
    """Go or no-go of ``machine`` in ``depth`` of ``snow`` on ``slope`` (grade: '10%', '5 deg' or rise over run)
    with an external ``drawbar_load``; depth, drawbar load and speed in SI or as strings with units ('40 cm',
    '2 kN', '5 km/h').

    ``snowpack``: a layered snow cover (snowpack.Snowpack or a snowpack file) instead of snow and depth.
    ``state``: the rut the machine starts in (passes.run.SnowState for every track, or a dict track ->
    SnowState; default virgin snow of ``depth``, which stays the original depth the ruts are measured from).
    ``passes``: the machine drives N times over its own ruts; the answer is that of pass N, or of the pass on
    which it stopped (``machine_pass``), with the solves of all passes counted (drive_passes gives each).
    ``tyres``: one Tyre per axle instead of the machine's (machines.uncertainty draws them).
    """
    return drive_passes(machine, snow=snow, depth=depth, slope=slope, drawbar_load=drawbar_load, speed=speed,
                        options=options, state=state, passes=passes, snowpack=snowpack, tyres=tyres,
                        _last_only=True)[-1]


def drive_passes(machine, *, snow=None, depth=None, slope=0.0, drawbar_load: float = 0.0,
                 speed: float | None = None, options: SolverOptions | None = None, state=None, passes: int = 1,
                 snowpack=None, tyres=None, _last_only: bool = False) -> tuple[DriveResult, ...]:
    """The machine ``passes`` times over its own ruts (drive's arguments): one DriveResult per machine pass,
    each starting in the ruts the one before left; it ends early at the first no-go (the machine does not get
    through, so it leaves no ruts for another pass)."""
    m = resolve_machine(machine)
    pack, snow, depth = resolve_snowpack(snow, snowpack, depth)
    snow = resolve_snow(snow)
    grade = parse_grade(slope)
    speed = m.speed if speed is None else check_range("speed", to_si(speed, "speed", "speed"), 0.0, MAX_SPEED,
                                                        lo_open=True, unit="m/s")
    depth = check_range("depth", to_si(depth, "length", "depth"), 0.0, MAX_DEPTH, lo_open=True, unit="m")
    drawbar_load = check_range("drawbar_load", to_si(drawbar_load, "force", "drawbar_load"), 0.0, 10.0 * m.weight,
                               unit="N (up to ten times the weight)")
    if isinstance(passes, bool) or not isinstance(passes, (int, np.integer)) or not 1 <= passes <= MAX_MACHINE_PASSES:
        raise InputError("passes", passes, f"an integer in [1, {MAX_MACHINE_PASSES}]")
    if tyres is not None and len(tyres) != len(m.axles):
        raise InputError("tyres", f"{len(tyres)} tyres", f"one Tyre per axle ({len(m.axles)})")
    options = options or SolverOptions()
    start = _states(m, state, depth)
    out: list[DriveResult] = []
    count = _Count()
    for n in range(1, int(passes) + 1):
        before = (count.solves, count.evaluations)
        r = _drive_once(m, snow, pack, depth, grade, speed, options, drawbar_load, start, count,
                        steepest=not _last_only or n == passes, tyres=tyres)
        out.append(_with(r, machine_pass=n, solves=count.solves - (0 if _last_only else before[0]),
                         evaluations=count.evaluations - (0 if _last_only else before[1])))
        if r.verdict != "go":
            break
        start = r.track_states
    return tuple(out)


def _with(r: DriveResult, **changes) -> DriveResult:
    from dataclasses import replace
    return replace(r, **changes)


def _drive_once(m: Machine, snow, pack, depth: float, grade: float, speed: float, options: SolverOptions,
                drawbar_load: float, start: dict, count: _Count, steepest: bool = True, tyres=None) -> DriveResult:
    """One pass of the machine from the ruts ``start``: the verdict, the margins and the ruts it leaves.

    With ``steepest`` the limits come from level ground, the same for every given slope (docs/machines.md,
    "The verdict"): the steepest slope is the first slope above level at which the machine stops, and a slope
    beyond it is no-go; the steepest descent is the first downhill slope at which the braked wheels no longer
    hold it, and a descent beyond it is no-go ("slides")."""
    guesses = _Guesses(len(m.axles))
    tyres = [resolve_tyre(m.tyre_spec(k)) for k in range(len(m.axles))] if tyres is None else list(tyres)

    def chain_at(g: float) -> _Chain:
        return _Chain(m, snow, depth, g, speed, options, drawbar_load, start, pack, count, guesses, tyres)

    ch = chain_at(grade)
    base = dict(machine=m.name, snow=pack.name if pack is not None else snow.name, depth=depth, grade=grade,
                drawbar_load=drawbar_load, speed=speed, grade_resistance=ch.grade_force, snowpack=pack,
                track_states=dict(start))
    if not any(a.driven for a in m.axles):
        return _towed_only(m, ch, base)
    w = _walk(ch)
    if w.stuck:
        rs = ch.run(w.stuck_slip)
        b = ch.belly_of(rs) if rs[-1].regime != "immobilized" else None
        belly = w.stuck.startswith("belly:")
        reason = w.stuck if belly else f"{w.stuck}, before the driven wheels pull enough"
        return DriveResult(**base, verdict="no-go", reason=reason, limit="belly" if belly else "immobilized",
                           slip=math.nan, motion_resistance=math.nan,
                           spare_drawbar_pull=w.spare if math.isfinite(w.spare) else math.nan, max_slope=math.nan,
                           clearance_margin=_clearance(m, rs) if b is not None else math.nan, axles=rs,
                           undercarriage_drag=b.drag if b is not None else math.nan)
    if not math.isfinite(w.slip) and not w.slides and not math.isfinite(w.spare):
        raise EquilibriumError("not_converged", f"no slip tried ({len(w.failed)} from {w.failed[0]:g} to "
                               f"{w.failed[-1]:g}) gave the machine a converged answer; the last: {w.last_error}",
                               EquilibriumDiagnostics(kind="not_converged"))
    st = _Steepest(grade=math.nan)
    descent = math.nan
    if steepest:
        level = w if grade == 0.0 else _walk(chain_at(0.0), operating=False)
        st = _max_grade(chain_at, m, drawbar_load, 0.0, level)
        descent = _max_descent(chain_at, m)
    limits = dict(max_slope=st.grade, max_slope_at_jump=st.jump is not None, max_descent=descent)
    if w.slides or (grade < 0.0 and -grade > descent):
        at = w.spare_slip if math.isfinite(w.spare_slip) else SKID_SLIPS[-1]
        rs = _run_or_empty(ch, at)
        why = w.slides or (f"no braking balance: the machine slides: the descent ({-100.0 * grade:.3g} %) is "
                           f"steeper than the {100.0 * descent:.3g} % the braked wheels hold")
        return DriveResult(**base, verdict="no-go", reason=why, limit="slides", slip=math.nan,
                           motion_resistance=_total_mr(rs) if rs else math.nan, spare_drawbar_pull=math.nan,
                           clearance_margin=_clearance(m, rs) if rs else math.nan,
                           axles=rs, notes=_notes(ch, w, st, descent), **limits)
    if not math.isfinite(w.slip):
        rs = ch.run(w.spare_slip)
        b = ch.belly_at(w.spare_slip)
        need = ch.grade_force + ch.drawbar_load
        limit = "belly" if b.drag > 0.0 and w.spare + b.drag >= 0.0 else "no_slip_balances"
        if limit == "belly":
            reason = (f"belly: the undercarriage drag ({_n(b.drag)}, {b.snow_above_belly:.3g} m of snow above the "
                      f"belly) exceeds the {_n(w.spare + b.drag)} the wheels have to spare at best (slip "
                      f"{w.spare_slip:.3g})")
        else:
            reason = (f"no slip balances: at best (slip {w.spare_slip:.3g}) all wheels together pull "
                      f"{_n(w.spare + need + b.drag)}, {_n(-w.spare)} short of the {_n(need + b.drag)} of grade, "
                      f"drawbar load and undercarriage drag")
        return DriveResult(**base, verdict="no-go", reason=reason, limit=limit, slip=math.nan,
                           motion_resistance=_total_mr(rs) + b.drag, spare_drawbar_pull=w.spare,
                           clearance_margin=_clearance(m, rs), axles=rs, notes=_notes(ch, w, st, descent),
                           undercarriage_drag=b.drag, **limits)
    rs = ch.run(w.slip)
    margin = _clearance(m, rs)
    b = ch.belly_at(w.slip)
    belly = (f"; the belly ploughs {b.snow_above_belly:.3g} m of snow with {_n(b.drag)} of undercarriage drag"
             if b.drag > 0.0 else f" and {margin:.3g} m of ground clearance")
    if steepest and grade > 0.0 and grade > st.grade:
        base["track_states"] = dict(start)
        return DriveResult(**base, verdict="no-go", limit="stops_uphill",
                           reason=(f"stops on the way up: the steepest slope it climbs from level ground is "
                                   f"{100.0 * st.grade:.3g} %, below this slope ({100.0 * grade:.3g} %; here alone "
                                   f"it would run at slip {w.slip:.3g})"),
                           slip=math.nan, motion_resistance=_total_mr(rs) + b.drag, spare_drawbar_pull=w.spare,
                           clearance_margin=margin, axles=rs, notes=_notes(ch, w, st, descent),
                           undercarriage_drag=b.drag,
                           **limits)
    base["track_states"] = ch.track_states(rs)
    base.update(speed_from_power(m, rs, tyres))
    return DriveResult(**base, verdict="go",
                       reason=f"runs at slip {w.slip:.3g} with {_n(w.spare)} of drawbar pull to spare" + belly,
                       slip=w.slip, motion_resistance=_total_mr(rs) + b.drag, spare_drawbar_pull=w.spare,
                       clearance_margin=margin, axles=rs, notes=_notes(ch, w, st, descent), undercarriage_drag=b.drag,
                       **limits)


def speed_from_power(m: Machine, rs, tyres) -> dict:
    """NRMM's speed made good for one cell, from the machine file's engine power P and driveline efficiency eta:
    the axles take sum_k wheels_k M_k omega_k = v sum_k wheels_k M_k / (r_0,k (1 - i)) (Eq. 3's advance per
    radian), so the power-limited speed is v_max = eta P / sum_k wheels_k M_k / (r_0,k (1 - i)) and the engine's
    energy per km 1000 m sum_k (...) / eta (the forces at the machine's speed: the flow resistance's speed
    dependence, Eq. 79, is not iterated); fuel per km at the file's specific consumption. {} without power."""
    if m.engine_power is None or m.driveline_efficiency is None:
        return {}
    force = sum(r.wheels * max(r.torque, 0.0) / advance_per_radian(t.rolling_radius, r.slip)
                for r, t in zip(rs, tyres) if r.driven)
    if not force > 0.0:
        return {"max_speed": math.inf, "energy_per_km": 0.0, "fuel_per_km": 0.0 if m.fuel_consumption else math.nan}
    energy = 1000.0 * force / m.driveline_efficiency
    return {"max_speed": m.driveline_efficiency * m.engine_power / force, "energy_per_km": energy,
            "fuel_per_km": energy * m.fuel_consumption if m.fuel_consumption is not None else math.nan}


def _run_or_empty(ch: _Chain, slip: float) -> tuple:
    """The axles at ``slip``, or () where a pass there has no converged answer."""
    try:
        return ch.run(slip)
    except EquilibriumError:
        return ()


def _notes(ch: _Chain, w: _Walk, st: _Steepest, descent: float = math.nan) -> tuple[str, ...]:
    """Where the margins rest on readings no measurement checks (docs/machines.md): a driven axle at a traction
    bound at the slip of the largest pull (traction.bound), the belly's assumed width, a steepest slope at a jump
    or the search limit."""
    notes = []
    if math.isfinite(w.spare_slip):
        try:
            rs = ch.run(w.spare_slip)
        except EquilibriumError:
            rs = ()
        bound = [r for r in rs if r.driven and r.traction_bound != "none"]
        if bound:
            notes.append("at the slip of the largest pull (" + f"{w.spare_slip:.3g}) axle"
                         + ("s " if len(bound) > 1 else " ") + ", ".join(str(r.axle) for r in bound)
                         + " pull at a traction bound (" + ", ".join(sorted({r.traction_bound for r in bound}))
                         + f"; drawbar-pull coefficient at most tan 32 deg = {DRAWBAR_COEFFICIENT_MAX:.3f}, Diamond & "
                         "Bader 1955, docs/traction.md D5): the spare pull there is the bound's, an upper limit "
                         "no measured wheel pull backs")
    if ch.m.belly_width is None:
        notes.append(f"the machine file gives no belly_width: {BELLY_WIDTH_DEFAULT:g} m is assumed for the "
                     "undercarriage drag")
    if st.jump is not None:
        notes.append(f"the spare pull jumps across zero at the steepest slope ({100.0 * st.grade:.2f} %: from "
                     f"{_n(st.jump[0])} to {_n(st.jump[1])} within {100.0 * GRADE_TOL:g} % of grade): the "
                     "steepest slope is that jump, not a smooth balance (docs/machines.md)")
    if abs(st.grade) == 1.0:
        notes.append("the steepest slope is the search limit (100 %), not a found balance")
    if descent == 1.0:
        notes.append("the steepest descent is the search limit (100 %): the braked wheels hold the machine on every "
                     "descent searched")
    return tuple(notes)


def _towed_only(m: Machine, ch: _Chain, base: dict) -> DriveResult:
    """A machine without a driven axle (a trailer, the dissertation's towed test axle): it moves when towed; the
    tow force it needs is its motion resistance, the belly's drag and the grade and drawbar loads."""
    rs = ch.run(0.0)
    if rs[-1].regime == "immobilized":
        return DriveResult(**base, verdict="no-go", reason=rs[-1].reason, limit="immobilized", slip=math.nan,
                           motion_resistance=math.nan, spare_drawbar_pull=math.nan, max_slope=math.nan,
                           clearance_margin=math.nan, axles=rs)
    b = ch.belly_of(rs)
    mr = _total_mr(rs) + b.drag
    margin = _clearance(m, rs)
    need = mr + ch.grade_force + ch.drawbar_load
    if b.high_centred:
        verdict, reason = "no-go", high_centred(b, m.weight * math.cos(math.atan(ch.grade)))
    else:
        verdict, reason = "go", f"no driven axle: it moves when towed with {_n(need)}"
        if b.drag > 0.0:
            reason += f" (of which {_n(b.drag)} undercarriage drag)"
        base["track_states"] = ch.track_states(rs)
    return DriveResult(**base, verdict=verdict, reason=reason, limit="belly" if b.high_centred else "",
                       slip=math.nan, motion_resistance=mr,
                       spare_drawbar_pull=-need, max_slope=math.nan, clearance_margin=margin, axles=rs,
                       undercarriage_drag=b.drag)


def _total_mr(rs) -> float:
    return float(sum(r.motion_resistance for r in rs))


def _clearance(m: Machine, rs) -> float:
    depths = [r.wheel_depth for r in rs if math.isfinite(r.wheel_depth)]
    return m.ground_clearance - max(depths) if depths else math.nan


def _n(force: float) -> str:
    return f"{force:,.0f} N".replace(",", " ")
