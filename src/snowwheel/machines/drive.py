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
from ..passes.run import SnowState, SolverOptions
from ..traction.ground import FROZEN_SOIL
from ..tyre.tyre import resolve_tyre
from ..units import to_si
from .chain import _Chain, _Count, _Guesses
from .limits import GRADE_TOL, _max_grade, _Steepest
from .machine import Machine, parse_grade, resolve_machine
from .results import DriveResult
from .walk import _walk, _Walk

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
        check_range(f"state[{t}].depth", s.depth, 0.0, 5.0, lo_open=True, unit="m")
        check_range(f"state[{t}].carried_compression", s.carried_compression, 0.0, 10.0, unit="m")
        if s.pass_number < 1:
            raise InputError(f"state[{t}].pass_number", s.pass_number, "an integer >= 1")
    return given


def drive(machine, *, snow=None, depth=None, slope=0.0, drawbar_load: float = 0.0, speed: float | None = None,
          options: SolverOptions | None = None, state=None, passes: int = 1, snowpack=None) -> DriveResult:
    """Go or no-go of ``machine`` in ``depth`` of ``snow`` on ``slope`` (grade: '10%', '5 deg' or rise over run)
    with an external ``drawbar_load``; depth, drawbar load and speed in SI or as strings with units ('40 cm',
    '2 kN', '5 km/h').

    ``snowpack``: a layered snow cover (snowpack.Snowpack or a snowpack file) instead of snow and depth.
    ``state``: the rut the machine starts in (passes.run.SnowState for every track, or a dict track ->
    SnowState; default virgin snow of ``depth``, which stays the original depth the ruts are measured from).
    ``passes``: the machine drives N times over its own ruts; the answer is that of pass N, or of the pass on
    which it stopped (``machine_pass``), with the solves of all passes counted (drive_passes gives each).
    """
    return drive_passes(machine, snow=snow, depth=depth, slope=slope, drawbar_load=drawbar_load, speed=speed,
                        options=options, state=state, passes=passes, snowpack=snowpack, _last_only=True)[-1]


def drive_passes(machine, *, snow=None, depth=None, slope=0.0, drawbar_load: float = 0.0,
                 speed: float | None = None, options: SolverOptions | None = None, state=None, passes: int = 1,
                 snowpack=None, _last_only: bool = False) -> tuple[DriveResult, ...]:
    """The machine ``passes`` times over its own ruts (drive's arguments): one DriveResult per machine pass,
    each starting in the ruts the one before left; it ends early at the first no-go (the machine does not get
    through, so it leaves no ruts for another pass)."""
    m = resolve_machine(machine)
    pack, snow, depth = resolve_snowpack(snow, snowpack, depth)
    snow = resolve_snow(snow)
    grade = parse_grade(slope)
    speed = m.speed if speed is None else check_range("speed", to_si(speed, "speed", "speed"), 0.0, 30.0,
                                                        lo_open=True, unit="m/s")
    depth = check_range("depth", to_si(depth, "length", "depth"), 0.0, 5.0, lo_open=True, unit="m")
    drawbar_load = check_range("drawbar_load", to_si(drawbar_load, "force", "drawbar_load"), 0.0, 10.0 * m.weight,
                               unit="N (up to ten times the weight)")
    if isinstance(passes, bool) or not isinstance(passes, (int, np.integer)) or not 1 <= passes <= MAX_MACHINE_PASSES:
        raise InputError("passes", passes, f"an integer in [1, {MAX_MACHINE_PASSES}]")
    options = options or SolverOptions()
    start = _states(m, state, depth)
    out: list[DriveResult] = []
    count = _Count()
    for n in range(1, int(passes) + 1):
        before = (count.solves, count.evaluations)
        r = _drive_once(m, snow, pack, depth, grade, speed, options, drawbar_load, start, count,
                        steepest=not _last_only or n == passes)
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
                drawbar_load: float, start: dict, count: _Count, steepest: bool = True) -> DriveResult:
    """One pass of the machine from the ruts ``start``: the verdict, the margins and the ruts it leaves."""
    guesses = _Guesses(len(m.axles))
    tyres = [resolve_tyre(m.tyre_spec(k)) for k in range(len(m.axles))]

    def chain_at(g: float) -> _Chain:
        return _Chain(m, snow, depth, g, speed, options, drawbar_load, start, pack, count, guesses, tyres)

    ch = chain_at(grade)
    base = dict(machine=m.name, snow=pack.name if pack is not None else snow.name, depth=depth, grade=grade,
                drawbar_load=drawbar_load, speed=speed, grade_resistance=ch.grade_force, snowpack=pack,
                track_states=dict(start))
    if not any(a.driven for a in m.axles):
        return _towed_only(m, ch, base)
    w = _walk(ch)
    if not math.isfinite(w.slip):
        if w.stuck:
            rs = ch.run(w.stuck_slip)
            return DriveResult(**base, verdict="no-go", reason=f"{w.stuck}, before the driven wheels pull enough",
                               slip=math.nan, motion_resistance=math.nan,
                               spare_drawbar_pull=w.spare if math.isfinite(w.spare) else math.nan, max_grade=math.nan,
                               clearance_margin=math.nan, axles=rs)
        if not math.isfinite(w.spare):
            raise EquilibriumError("not_converged", f"no slip tried ({len(w.failed)} from {w.failed[0]:g} to "
                                   f"{w.failed[-1]:g}) gave the machine a converged answer; the last: {w.last_error}",
                                   EquilibriumDiagnostics(kind="not_converged"))
        rs = ch.run(w.spare_slip)
        st = _max_grade(chain_at, m, drawbar_load, grade, w) if steepest else _Steepest(grade=math.nan)
        return DriveResult(**base, verdict="no-go",
                           reason=(f"no slip balances: at best (slip {w.spare_slip:.3g}) all wheels together pull "
                                   f"{_n(w.spare + ch.grade_force + ch.drawbar_load)}, {_n(-w.spare)} short of the "
                                   f"{_n(ch.grade_force + ch.drawbar_load)} of grade and drawbar load"),
                           slip=math.nan, motion_resistance=_total_mr(rs), spare_drawbar_pull=w.spare,
                           max_grade=st.grade, max_grade_at_jump=st.jump is not None,
                           clearance_margin=_clearance(m, rs), axles=rs, notes=_notes(ch, w, st))
    rs = ch.run(w.slip)
    margin = _clearance(m, rs)
    if margin < 0.0:
        deepest = max(rs, key=lambda r: r.wheel_depth)
        return DriveResult(**base, verdict="no-go",
                           reason=(f"the belly ploughs: axle {deepest.axle}'s wheels run {deepest.wheel_depth:.3g} m "
                                   f"below the snow surface, deeper than the ground clearance "
                                   f"{m.ground_clearance:.3g} m"),
                           slip=w.slip, motion_resistance=_total_mr(rs), spare_drawbar_pull=w.spare,
                           max_grade=math.nan, clearance_margin=margin, axles=rs)
    st = _max_grade(chain_at, m, drawbar_load, grade, w) if steepest else _Steepest(grade=math.nan)
    base["track_states"] = ch.track_states(rs)
    return DriveResult(**base, verdict="go",
                       reason=(f"runs at slip {w.slip:.3g} with {_n(w.spare)} of drawbar pull to spare and "
                               f"{margin:.3g} m of ground clearance"),
                       slip=w.slip, motion_resistance=_total_mr(rs), spare_drawbar_pull=w.spare,
                       max_grade=st.grade, max_grade_at_jump=st.jump is not None, clearance_margin=margin, axles=rs,
                       notes=_notes(ch, w, st))


def _notes(ch: _Chain, w: _Walk, st: _Steepest) -> tuple[str, ...]:
    """Where the margins rest on readings no measurement checks (docs/machines.md): a driven axle pulling more
    than its load at the slip of the largest pull (the ground's assumed traction in the ground regime; the
    snow's shear strength at zero normal pressure on snow), a steepest slope at a jump or the search limit."""
    notes = []
    if math.isfinite(w.spare_slip):
        for r in ch.run(w.spare_slip):
            if r.driven and r.drawbar_pull > r.wheels * r.wheel_load:
                head = (f"axle {r.axle} pulls {r.drawbar_pull / (r.wheels * r.wheel_load):.2f} times its load at "
                        f"slip {w.spare_slip:.3g} (pass {r.pass_number}, {r.regime} regime): ")
                if r.regime == "ground":
                    notes.append(head + "the ground under the snow gives at most 0.88 of the load it carries as "
                                 f"traction (Brixius 1987, with the assumed cone index {FROZEN_SOIL.cone_index / 1e6:g}"
                                 " MPa of frozen ground, bounded by the compacted snow's Table 10 strength on the "
                                 "footprint, docs/traction.md D4), the rest is the snow's shear strength "
                                 "at zero normal pressure (Table 10, D1); no measured pull backs either")
                else:
                    notes.append(head + "the traction limit is the snow's shear strength (Table 10), whose "
                                 "strength at zero normal pressure (large in the wet snows M5, M6) lets the "
                                 "tread pull more than the load; no measured pull backs it (docs/traction.md D1)")
    if st.jump is not None:
        notes.append(f"the spare pull jumps across zero at the steepest slope ({100.0 * st.grade:.2f} %: from "
                     f"{_n(st.jump[0])} to {_n(st.jump[1])} within {100.0 * GRADE_TOL:g} % of grade): the "
                     "steepest slope is that jump, not a smooth balance (docs/machines.md)")
    if abs(st.grade) == 1.0:
        notes.append("the steepest slope is the search limit (100 %), not a found balance")
    return tuple(notes)


def _towed_only(m: Machine, ch: _Chain, base: dict) -> DriveResult:
    """A machine without a driven axle (a trailer, the dissertation's towed test axle): it moves when towed; the
    tow force it needs is its motion resistance plus the grade and drawbar loads."""
    rs = ch.run(0.0)
    if rs[-1].regime == "immobilized":
        return DriveResult(**base, verdict="no-go", reason=rs[-1].reason, slip=math.nan, motion_resistance=math.nan,
                           spare_drawbar_pull=math.nan, max_grade=math.nan, clearance_margin=math.nan, axles=rs)
    mr = _total_mr(rs)
    margin = _clearance(m, rs)
    need = mr + ch.grade_force + ch.drawbar_load
    if margin < 0.0:
        deepest = max(r.wheel_depth for r in rs)
        verdict, reason = "no-go", (f"the belly ploughs: the wheels run {deepest:.3g} m below the snow surface"
                                    f", deeper than the ground clearance {m.ground_clearance:.3g} m")
    else:
        verdict, reason = "go", f"no driven axle: it moves when towed with {_n(need)}"
        base["track_states"] = ch.track_states(rs)
    return DriveResult(**base, verdict=verdict, reason=reason, slip=math.nan, motion_resistance=mr,
                       spare_drawbar_pull=-need, max_grade=math.nan, clearance_margin=margin, axles=rs)


def _total_mr(rs) -> float:
    return float(sum(r.motion_resistance for r in rs))


def _clearance(m: Machine, rs) -> float:
    depths = [r.wheel_depth for r in rs if math.isfinite(r.wheel_depth)]
    return m.ground_clearance - max(depths) if depths else math.nan


def _n(force: float) -> str:
    return f"{force:,.0f} N".replace(",", " ")
