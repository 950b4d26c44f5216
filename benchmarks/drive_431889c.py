"""The OLD implementation timed by benchmarks/bench_drive.py (not a test oracle: the tests check drive against
the independent brute-force search of tests/machines/brute_drive.py): src/snowwheel/machines/drive.py as of
commit 431889c (the slip walk of 26 slips, bisection to 1e-6, bounded maximisation, Brent over grade),
verbatim but for absolute imports. Its driven wheels go through traction.solve_driven.

The machine in snow: each axle a pass in its rut, the driven axles at one slip (a locked driveline), the
longitudinal equilibrium, and the verdict go / no-go with its reason and margin (docs/machines.md)."""
from __future__ import annotations

import math
from dataclasses import dataclass

from scipy.optimize import brentq, minimize_scalar

from snowwheel._validate import check_range
from snowwheel.errors import EquilibriumDiagnostics, EquilibriumError
from snowwheel.materials.catalogue import resolve_snow
from snowwheel.passes.run import SnowState, SolverOptions, solve_pass
from snowwheel.traction.driven import buried, solve_driven
from snowwheel.tyre.tyre import resolve_tyre
from snowwheel.units import to_si
from snowwheel.machines.machine import Machine, parse_grade, resolve_machine

# slips the driveline passes through as its torque rises from zero: from just below a towed wheel's few per
# cent of skid (Table 13) upwards; SKID_SLIPS downwards where the machine already runs at the first one (downhill)
DRIVE_SLIPS = (-0.05, -0.04, -0.03, -0.02, -0.01, 0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08, 0.1, 0.12,
               0.15, 0.2, 0.25, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9)
SKID_SLIPS = (-0.05, -0.07, -0.1, -0.15, -0.2, -0.3)
SLIP_TOL = 1e-6       # operating slip to this
GRADE_TOL = 1e-4      # steepest grade (rise over run) to this
PROVENANCE = ("snowwheel machines: each axle a pass of the Ala-Ilomaki (2000) model in its rut, driven axles by "
              "traction.solve_driven; NOT validated against measured machine traction in snow (docs/machines.md)")


@dataclass(frozen=True, kw_only=True)
class AxleResult:
    """One axle of the machine in its rut (each of its wheels alike)."""

    axle: int
    """Axle number, 1 = front."""
    tyre: str
    """The tyre's name."""
    driven: bool
    wheels: int
    track: str
    pass_number: int
    """Pass in its rut, 1-based."""
    wheel_load: float
    """Load on one wheel, N."""
    regime: str
    """'snow', 'ground' or 'immobilized' (docs/traction.md)."""
    reason: str
    """Why it is immobilized, else ""."""
    depth: float
    """Snow depth in the rut ahead of the axle, m."""
    sinkage: float
    """Sinkage below the snow surface ahead of the axle, m."""
    wheel_depth: float
    """Depth of the wheel's lowest point below the original snow surface, m."""
    rut_depth: float
    """Rut depth below the original snow surface behind the axle (after spring-back, Eq. 60), m."""
    drawbar_pull: float
    """F_y of the axle's wheels together, positive forward, N."""
    motion_resistance: float
    """Motion resistance of the axle's wheels together (gross traction - drawbar pull), N."""
    torque: float
    """Drive torque on one wheel, N m (0 for a towed axle)."""
    tractive_efficiency: float
    """Drawbar over axle power of a driven wheel, -; NaN where it takes no power."""
    slip: float
    """Wheel slip, - (the driveline's for a driven axle, the towed equilibrium's otherwise)."""
    next_state: SnowState | None
    """The rut this axle leaves; None where immobilized."""

    def to_json(self) -> dict:
        d = {"axle": self.axle, "tyre": self.tyre, "driven": self.driven, "wheels": self.wheels, "track": self.track,
             "pass": self.pass_number, "wheel_load_N": self.wheel_load, "regime": self.regime, "reason": self.reason,
             "depth_m": self.depth, "sinkage_m": self.sinkage, "wheel_depth_m": self.wheel_depth,
             "rut_depth_m": self.rut_depth, "drawbar_pull_N": self.drawbar_pull,
             "motion_resistance_N": self.motion_resistance, "torque_Nm": self.torque,
             "tractive_efficiency": self.tractive_efficiency, "slip": self.slip}
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in d.items()}


@dataclass(frozen=True, kw_only=True)
class DriveResult:
    """The machine's answer: go or no-go, why, and by how much."""

    machine: str
    snow: str
    depth: float
    """Initial snow depth, m."""
    grade: float
    """Slope, rise over run, -."""
    drawbar_load: float
    """External drawbar load (a trailer, a sledge), N."""
    speed: float
    """Forward speed, m/s."""
    verdict: str
    """'go' or 'no-go'."""
    reason: str
    """Plain-language reason of the verdict."""
    slip: float
    """The driveline's slip where the forces balance, -; NaN where none does (or no axle is driven)."""
    motion_resistance: float
    """All wheels' motion resistance at that slip, N."""
    grade_resistance: float
    """m g sin(slope), N."""
    spare_drawbar_pull: float
    """The most the machine pulls beyond its resistances, at any slip it can reach, N (negative: short of
    balance by this much; for a machine without a driven axle, minus the tow force it needs)."""
    max_slope: float
    """Steepest slope climbable (spare drawbar pull zero), rise over run, -; NaN where slope cannot help
    (immobilized, belly, no driven axle)."""
    clearance_margin: float
    """Ground clearance minus the deepest wheel's depth below the original snow surface, m (negative: the belly
    ploughs)."""
    axles: tuple[AxleResult, ...]
    """Every axle solved at the operating slip (or at the slip where the machine stuck)."""
    notes: tuple[str, ...] = ()
    """Warnings on how far to trust the margins (docs/machines.md)."""

    def to_dict(self) -> dict:
        """The JSON of ``snowwheel drive --format json``."""
        def num(v):
            return None if isinstance(v, float) and not math.isfinite(v) else v
        return {"machine": self.machine, "snow": self.snow, "depth_m": self.depth, "slope_pct": 100.0 * self.grade,
                "drawbar_load_N": self.drawbar_load, "speed_m_s": self.speed, "verdict": self.verdict,
                "reason": self.reason, "slip": num(self.slip), "motion_resistance_N": num(self.motion_resistance),
                "grade_resistance_N": self.grade_resistance, "spare_drawbar_pull_N": num(self.spare_drawbar_pull),
                "max_slope_pct": num(100.0 * self.max_slope),
                "max_slope_at_search_limit": abs(self.max_slope) == 1.0,
                "clearance_margin_m": num(self.clearance_margin),
                "provenance": PROVENANCE, "notes": list(self.notes), "axles": [a.to_json() for a in self.axles]}


class _Stuck(Exception):
    """An axle is immobilized at this slip."""


class _Chain:
    """The machine's axles pass after pass in their ruts at one driveline slip."""

    def __init__(self, machine: Machine, snow, depth: float, grade: float, speed: float, options: SolverOptions):
        self.m = machine
        self.snow = snow
        self.depth = depth
        self.grade = grade
        self.speed = speed
        self.options = options
        self.tyres = [resolve_tyre(machine.tyre_spec(k)) for k in range(len(machine.axles))]
        self.loads = [machine.wheel_load(k, grade) for k in range(len(machine.axles))]
        self.grade_force = machine.weight * math.sin(math.atan(grade))
        self._towed: dict = {}
        self._runs: dict = {}

    def run(self, slip: float) -> tuple[AxleResult, ...]:
        """Every axle at ``slip`` (driven ones) front to rear; stops after an immobilized axle. Raises
        EquilibriumError (not_converged) where a pass has no converged answer."""
        if slip not in self._runs:
            self._runs[slip] = self._run(slip)
        return self._runs[slip]

    def _run(self, slip: float) -> tuple[AxleResult, ...]:
        states: dict[str, SnowState] = {}
        out = []
        for k, axle in enumerate(self.m.axles):
            st = states.get(axle.track, SnowState(depth=self.depth))
            r = self._axle(k, st, slip)
            out.append(r)
            if r.regime == "immobilized":
                break
            states[axle.track] = r.next_state
        return tuple(out)

    def _axle(self, k: int, st: SnowState, slip: float) -> AxleResult:
        try:
            return self._solve_axle(k, st, slip)
        except EquilibriumError as exc:  # name the axle in the message, keep the diagnostics
            err = EquilibriumError(exc.kind, f"axle {k + 1} ({self.tyres[k].name}, pass {st.pass_number} on track "
                                   f"'{self.m.axles[k].track}', slip {slip:.4g}): {_message(exc)}")
            err.diagnostics = exc.diagnostics
            raise err from exc

    def _solve_axle(self, k: int, st: SnowState, slip: float) -> AxleResult:
        axle, tyre, load = self.m.axles[k], self.tyres[k], self.loads[k]
        if buried(st.depth, tyre):  # (solve_pass refuses such a depth as input)
            return self._stuck(k, st, slip, buried(st.depth, tyre))
        if axle.driven:
            d = solve_driven(snow=self.snow, tyre=tyre, load=load, speed=self.speed, state=st, slip=slip,
                             options=self.options)
            if d.regime == "immobilized":
                return self._stuck(k, st, slip, d.reason)
            return self._result(k, st, d.regime, d.slip, d.sinkage, d.final_length, d.next_depth, d.drawbar_pull,
                                d.motion_resistance, d.axle_torque, d.tractive_efficiency, d.next_state())
        key = (k, st.depth, st.carried_compression, st.pass_number)
        if key not in self._towed:
            try:
                p = solve_pass(snow=self.snow, tyre=tyre, load=load, speed=self.speed, state=st, options=self.options)
            except EquilibriumError as exc:
                if exc.kind not in ("too_deep", "no_torque_balance"):
                    raise
                self._towed[key] = self._stuck(k, st, math.nan, f"has no towed equilibrium ({_message(exc)})")
            else:
                if getattr(p, "regime", "snow") == "immobilized":
                    self._towed[key] = self._stuck(k, st, p.slip, getattr(p, "reason", "immobilized"))
                else:
                    self._towed[key] = self._result(k, st, p.regime, p.slip, p.sinkage, p.final_length, p.next_depth,
                                                    p.horizontal_force, p.motion_resistance, 0.0, math.nan,
                                                    p.next_state())
        return self._towed[key]

    def _result(self, k, st, regime, slip, z, s_sf, s_sn, fy, mr, torque, te, nxt) -> AxleResult:
        a = self.m.axles[k]
        return AxleResult(axle=k + 1, tyre=self.tyres[k].name, driven=a.driven, wheels=a.wheels, track=a.track,
                          pass_number=st.pass_number, wheel_load=self.loads[k], regime=regime, reason="",
                          depth=st.depth, sinkage=z, wheel_depth=self.depth - s_sf, rut_depth=self.depth - s_sn,
                          drawbar_pull=a.wheels * fy, motion_resistance=a.wheels * mr, torque=torque,
                          tractive_efficiency=te, slip=slip, next_state=nxt)

    def _stuck(self, k, st, slip, reason) -> AxleResult:
        a = self.m.axles[k]
        nan = math.nan
        return AxleResult(axle=k + 1, tyre=self.tyres[k].name, driven=a.driven, wheels=a.wheels, track=a.track,
                          pass_number=st.pass_number, wheel_load=self.loads[k], regime="immobilized",
                          reason=f"axle {k + 1} {reason}", depth=st.depth, sinkage=nan, wheel_depth=nan, rut_depth=nan,
                          drawbar_pull=nan, motion_resistance=nan, torque=nan, tractive_efficiency=nan, slip=slip,
                          next_state=None)

    def net(self, slip: float) -> float:
        """Drawbar pull of all wheels minus the grade and external loads at ``slip``, N; raises _Stuck where an
        axle is immobilized."""
        rs = self.run(slip)
        if rs[-1].regime == "immobilized":
            raise _Stuck(rs[-1].reason)
        return sum(r.drawbar_pull for r in rs) - self.grade_force - self.drawbar_load

    drawbar_load = 0.0


@dataclass
class _Walk:
    """What raising the driveline's torque from zero finds: the operating slip, or where it sticks."""

    slip: float = math.nan          # operating slip (net = 0)
    spare: float = -math.inf        # largest net reached (beyond the operating slip where there is one), N
    spare_slip: float = math.nan
    stuck: str = ""                 # reason where an axle is immobilized before the forces balance
    stuck_slip: float = math.nan
    failed: tuple = ()              # slips without a converged answer
    last_error: str = ""            # the last of their errors


def _walk(ch: _Chain) -> _Walk:
    """Raise the slip from DRIVE_SLIPS[0]: the first slip where net >= 0 (refined by bisection) is the operating
    slip; an immobilized axle before it sticks the machine; past it, the largest net up to the first
    immobilized slip is the spare drawbar pull."""
    w = _Walk()
    failed = []
    prev = None  # (slip, net) with net < 0
    seen = []    # (slip, net) reachable
    for s in DRIVE_SLIPS:
        try:
            n = ch.net(s)
        except EquilibriumError as exc:
            if exc.kind != "not_converged":
                raise
            failed.append(s)
            w.last_error = _message(exc)
            continue
        except _Stuck as exc:
            if math.isnan(w.slip):
                w.stuck, w.stuck_slip = str(exc), s
            break
        seen.append((s, n))
        if math.isnan(w.slip) and n >= 0.0:
            if prev is None:
                w.slip = _skid_root(ch, s)
            else:
                w.slip = _bisect(ch, prev[0], s)
        if n < 0.0:
            prev = (s, n)
    w.failed = tuple(failed)
    if not seen:
        return w
    k = max(range(len(seen)), key=lambda j: seen[j][1])
    w.spare, w.spare_slip = seen[k][1], seen[k][0]
    lo = seen[k - 1][0] if k > 0 else seen[k][0]
    hi = seen[k + 1][0] if k + 1 < len(seen) else seen[k][0]
    if hi > lo:
        def neg(i):
            try:
                return -ch.net(float(i))
            except (_Stuck, EquilibriumError):
                return ch.m.weight * 1e3  # no answer: far worse than any reachable pull (finite for the search)
        m = minimize_scalar(neg, bounds=(lo, hi), method="bounded", options={"xatol": 1e-5})
        if -m.fun > w.spare:
            w.spare, w.spare_slip = float(-m.fun), float(m.x)
    return w


def _bisect(ch: _Chain, lo: float, hi: float) -> float:
    """The slip in [lo, hi] (net(lo) < 0 <= net(hi)) where net = 0, by bisection to SLIP_TOL (a slip without an
    answer, or with an axle immobilized, counts as short of balance)."""
    while hi - lo > SLIP_TOL:
        mid = 0.5 * (lo + hi)
        try:
            ok = ch.net(mid) >= 0.0
        except (_Stuck, EquilibriumError):
            ok = False
        if ok:
            hi = mid
        else:
            lo = mid
    return hi


def _skid_root(ch: _Chain, s0: float) -> float:
    """Where the machine balances already at the first drive slip (downhill): the slip below it, down
    SKID_SLIPS, where net turns negative, refined; the last skid slip if none."""
    hi = s0
    for s in SKID_SLIPS[1:]:
        try:
            if ch.net(s) < 0.0:
                return _bisect(ch, s, hi)
        except (_Stuck, EquilibriumError):
            return hi
        hi = s
    return hi


def drive(machine, *, snow, depth: float, slope=0.0, drawbar_load: float = 0.0, speed: float | None = None,
          options: SolverOptions | None = None) -> DriveResult:
    """Go or no-go of ``machine`` in ``depth`` of ``snow`` on ``slope`` (grade: '10%', '5 deg' or rise over run)
    with an external ``drawbar_load``; depth, drawbar load and speed in SI or as strings with units ('40 cm',
    '2 kN', '5 km/h')."""
    m = resolve_machine(machine)
    snow = resolve_snow(snow)
    grade = parse_grade(slope)
    speed = m.speed if speed is None else check_range("speed", to_si(speed, "speed", "speed"), 0.0, 30.0,
                                                        lo_open=True, unit="m/s")
    depth = check_range("depth", to_si(depth, "length", "depth"), 0.0, 5.0, lo_open=True, unit="m")
    drawbar_load = check_range("drawbar_load", to_si(drawbar_load, "force", "drawbar_load"), 0.0, 10.0 * m.weight,
                               unit="N (up to ten times the weight)")
    options = options or SolverOptions()
    ch = _make_chain(m, snow, depth, grade, speed, options, drawbar_load)
    base = dict(machine=m.name, snow=snow.name, depth=depth, grade=grade, drawbar_load=drawbar_load,
                speed=speed, grade_resistance=ch.grade_force)
    if not any(a.driven for a in m.axles):
        return _towed_only(m, ch, base)
    w = _walk(ch)
    if not math.isfinite(w.slip):
        if w.stuck:
            rs = ch.run(w.stuck_slip)
            return DriveResult(**base, verdict="no-go", reason=f"{w.stuck}, before the driven wheels pull enough",
                               slip=math.nan, motion_resistance=math.nan,
                               spare_drawbar_pull=w.spare if math.isfinite(w.spare) else math.nan, max_slope=math.nan,
                               clearance_margin=math.nan, axles=rs)
        if not math.isfinite(w.spare):
            raise EquilibriumError("not_converged", f"no slip tried ({len(w.failed)} from {w.failed[0]:g} to "
                                   f"{w.failed[-1]:g}) gave the machine a converged answer; the last: {w.last_error}",
                                   EquilibriumDiagnostics(kind="not_converged"))
        rs = ch.run(w.spare_slip)
        mg = _max_grade(m, snow, depth, speed, options, drawbar_load, grade, w)
        return DriveResult(**base, verdict="no-go",
                           reason=(f"no slip balances: at best (slip {w.spare_slip:.3g}) all wheels together pull "
                                   f"{_n(w.spare + ch.grade_force + ch.drawbar_load)}, {_n(-w.spare)} short of the "
                                   f"{_n(ch.grade_force + ch.drawbar_load)} of grade and drawbar load"),
                           slip=math.nan, motion_resistance=_total_mr(rs), spare_drawbar_pull=w.spare, max_slope=mg,
                           clearance_margin=_clearance(m, rs), axles=rs, notes=_notes(ch, w, mg))
    rs = ch.run(w.slip)
    margin = _clearance(m, rs)
    if margin < 0.0:
        deepest = max(rs, key=lambda r: r.wheel_depth)
        return DriveResult(**base, verdict="no-go",
                           reason=(f"the belly ploughs: axle {deepest.axle}'s wheels run {deepest.wheel_depth:.3g} m "
                                   f"below the snow surface, deeper than the ground clearance "
                                   f"{m.ground_clearance:.3g} m"),
                           slip=w.slip, motion_resistance=_total_mr(rs), spare_drawbar_pull=w.spare,
                           max_slope=math.nan, clearance_margin=margin, axles=rs)
    mg = _max_grade(m, snow, depth, speed, options, drawbar_load, grade, w)
    return DriveResult(**base, verdict="go",
                       reason=(f"runs at slip {w.slip:.3g} with {_n(w.spare)} of drawbar pull to spare and "
                               f"{margin:.3g} m of ground clearance"),
                       slip=w.slip, motion_resistance=_total_mr(rs), spare_drawbar_pull=w.spare, max_slope=mg,
                       clearance_margin=margin, axles=rs, notes=_notes(ch, w, mg))


def _notes(ch: _Chain, w: _Walk, max_slope: float) -> tuple[str, ...]:
    """Where the margins rest on the model's unbounded traction (docs/traction.md): a driven wheel pulling more
    than its load at the slip of the largest pull, the steepest slope at the search limit."""
    notes = []
    if math.isfinite(w.spare_slip):
        for r in ch.run(w.spare_slip):
            if r.driven and r.drawbar_pull > r.wheels * r.wheel_load:
                notes.append(f"axle {r.axle} pulls {r.drawbar_pull / (r.wheels * r.wheel_load):.2f} times its load "
                             f"at slip {w.spare_slip:.3g} (pass {r.pass_number}): the published model does not bound "
                             "traction by the snow's shear strength, so the spare pull and the steepest slope are "
                             "likely too high (docs/traction.md)")
    if abs(max_slope) == 1.0:
        notes.append("the steepest slope is the search limit (100 %), not a found balance")
    return tuple(notes)


def _make_chain(m, snow, depth, grade, speed, options, drawbar_load) -> _Chain:
    ch = _Chain(m, snow, depth, grade, speed, options)
    ch.drawbar_load = drawbar_load
    return ch


def _towed_only(m: Machine, ch: _Chain, base: dict) -> DriveResult:
    """A machine without a driven axle (a trailer, the dissertation's towed test axle): it moves when towed; the
    tow force it needs is its motion resistance plus the grade and drawbar loads."""
    rs = ch.run(0.0)
    if rs[-1].regime == "immobilized":
        return DriveResult(**base, verdict="no-go", reason=rs[-1].reason, slip=math.nan, motion_resistance=math.nan,
                           spare_drawbar_pull=math.nan, max_slope=math.nan, clearance_margin=math.nan, axles=rs)
    mr = _total_mr(rs)
    margin = _clearance(m, rs)
    need = mr + ch.grade_force + ch.drawbar_load
    if margin < 0.0:
        deepest = max(r.wheel_depth for r in rs)
        verdict, reason = "no-go", (f"the belly ploughs: the wheels run {deepest:.3g} m below the snow surface"
                                    f", deeper than the ground clearance {m.ground_clearance:.3g} m")
    else:
        verdict, reason = "go", f"no driven axle: it moves when towed with {_n(need)}"
    return DriveResult(**base, verdict=verdict, reason=reason, slip=math.nan, motion_resistance=mr,
                       spare_drawbar_pull=-need, max_slope=math.nan, clearance_margin=margin, axles=rs)


def _message(exc: EquilibriumError) -> str:
    """An EquilibriumError's text without its leading kind."""
    text = str(exc)
    return text[len(exc.kind) + 2:] if text.startswith(exc.kind + ": ") else text


def _total_mr(rs) -> float:
    return float(sum(r.motion_resistance for r in rs))


def _clearance(m: Machine, rs) -> float:
    depths = [r.wheel_depth for r in rs if math.isfinite(r.wheel_depth)]
    return m.ground_clearance - max(depths) if depths else math.nan


def _n(force: float) -> str:
    return f"{force:,.0f} N".replace(",", " ")


def _max_grade(m, snow, depth, speed, options, drawbar_load, grade, w0: _Walk) -> float:
    """The grade where the spare drawbar pull (the walk's largest net) is zero, by Brent between the given grade
    and +-100 %; +-1 where it is still of one sign there."""
    def spare(g: float) -> float:
        if g == grade:
            return w0.spare
        w = _walk(_make_chain(m, snow, depth, g, speed, options, drawbar_load))
        return w.spare if math.isfinite(w.spare) else -m.weight
    s0 = spare(grade)
    end = 1.0 if s0 >= 0.0 else -1.0
    if (spare(end) >= 0.0) == (s0 >= 0.0):
        return end  # still of one sign at +-100 %: the search's end (DriveResult.to_dict flags it)
    return float(brentq(spare, grade, end, xtol=GRADE_TOL)) if s0 >= 0.0 else float(brentq(spare, end, grade,
                                                                                             xtol=GRADE_TOL))
