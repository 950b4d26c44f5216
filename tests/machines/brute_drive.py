"""An independent reference for the machine search of ``snowwheel.machines.drive``: brute force on grids.

Nothing of drive.py is used. The primitives are the per-wheel solvers of the public API, a driven axle's wheel
by ``traction.solve_driven`` at the driveline slip and a towed axle's by ``passes.solve_pass``; the machine
level is written here from docs/machines.md:

- the axles front to rear, each a pass in the rut its track's axles ahead of it left (virgin snow for the
  first), with the wheel load ``Machine.wheel_load(k, grade)`` (m g cos(slope) shared);
- an axle is immobilized where the snow is deeper than its wheel is high (r_d + r), where its driven wheel is
  ``immobilized`` or where a towed wheel has no towed equilibrium (``too_deep``, ``no_torque_balance``);
- the net pull at slip i: the wheels' F_y summed minus m g sin(atan grade) minus the drawbar load.

The search, by brute force:

- **slip**: net(i) on SLIPS, -0.05 to 0.90 in steps of SLIP_STEP = 0.005 (191 slips). The operating slip is the
  first grid slip walking up from -0.05 at which net >= 0, placed by linear interpolation with the grid slip
  before it (a resolution of one grid step, 0.005, in slip; far finer where net is smooth). The spare pull is the
  largest net on the grid up to the first slip where an axle is immobilized: it is below the true largest
  net by at most about |net''| h^2 / 8 (h = SLIP_STEP), which ``spare_error`` bounds from the grid's own
  neighbours of the maximum.
- **grade**: the spare pull at grades GRADE_COARSE = 0.02 apart from the given grade up to 1 (100 %), until
  its sign changes; that interval is then scanned GRADE_FINE = 0.001 apart and the steepest slope is the first
  fine grade where the sign has changed, placed by linear interpolation (a resolution of 0.001 in grade for a
  sign change that persists over 0.02; a change and change back within one coarse step is not seen).

It is slow (some thousand wheel solves per steepest slope): only a few cases are checked against it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from snowwheel.errors import EquilibriumError
from snowwheel.machines import resolve_machine
from snowwheel.passes import SnowState, solve_pass
from snowwheel.traction import solve_driven
from snowwheel.tyre import resolve_tyre

SLIP_STEP = 0.005
SLIPS = tuple(float(s) for s in np.round(np.arange(-0.05, 0.90 + 1e-12, SLIP_STEP), 10))
GRADE_COARSE = 0.02
GRADE_FINE = 0.001


@dataclass
class Axle:
    regime: str
    drawbar_pull: float     # all its wheels, N
    motion_resistance: float
    wheel_depth: float      # below the original snow surface, m
    rut_depth: float


@dataclass
class Machine:
    """The machine's answer by brute force."""

    verdict: str
    reason: str             # what drive's reason says: "runs at slip", "no slip balances", ...
    slip: float = math.nan
    spare: float = math.nan
    spare_slip: float = math.nan
    spare_error: float = 0.0
    max_grade: float = math.nan
    clearance_margin: float = math.nan
    axles: list = field(default_factory=list)


class Chain:
    """The machine's axles in their ruts at one grade: ``run(slip)`` axle by axle."""

    def __init__(self, machine, snow: str, depth: float, grade: float = 0.0, drawbar_load: float = 0.0):
        self.m = resolve_machine(machine)
        self.snow, self.depth, self.grade, self.drawbar_load = snow, depth, grade, drawbar_load
        self.tyres = [resolve_tyre(self.m.tyre_spec(k)) for k in range(len(self.m.axles))]
        self.loads = [self.m.wheel_load(k, grade) for k in range(len(self.m.axles))]
        self.grade_force = self.m.weight * math.sin(math.atan(grade))
        self._towed: dict = {}
        self._runs: dict = {}

    def _wheel(self, k: int, st: SnowState, slip: float):
        """(regime, F_y of one wheel, MR of one wheel, final length s_sf, next state) of axle k in st."""
        axle, tyre, load = self.m.axles[k], self.tyres[k], self.loads[k]
        if st.depth > tyre.deflected_radius + tyre.radius:
            return "immobilized", math.nan, math.nan, math.nan, None
        if axle.driven:
            d = solve_driven(snow=self.snow, tyre=tyre, load=load, speed=self.m.speed, state=st, slip=slip)
            if d.regime == "immobilized":
                return "immobilized", math.nan, math.nan, math.nan, None
            return d.regime, d.drawbar_pull, d.motion_resistance, d.final_length, d.next_state()
        key = (k, st.depth, st.carried_compression, st.pass_number)
        if key not in self._towed:
            try:
                p = solve_pass(snow=self.snow, tyre=tyre, load=load, speed=self.m.speed, state=st)
            except EquilibriumError as exc:
                if exc.kind not in ("too_deep", "no_torque_balance"):
                    raise
                self._towed[key] = ("immobilized", math.nan, math.nan, math.nan, None)
            else:
                self._towed[key] = ((p.regime, p.horizontal_force, p.motion_resistance, p.final_length,
                                     p.next_state()) if p.regime != "immobilized"
                                    else ("immobilized", math.nan, math.nan, math.nan, None))
        return self._towed[key]

    def run(self, slip: float) -> list[Axle]:
        if slip not in self._runs:
            states: dict[str, SnowState] = {}
            out = []
            for k, axle in enumerate(self.m.axles):
                st = states.get(axle.track, SnowState(depth=self.depth))
                regime, fy, mr, s_sf, nxt = self._wheel(k, st, slip)
                out.append(Axle(regime, axle.wheels * fy, axle.wheels * mr, self.depth - s_sf,
                                math.nan if nxt is None else self.depth - nxt.depth))
                if regime == "immobilized":
                    break
                states[axle.track] = nxt
            self._runs[slip] = out
        return self._runs[slip]

    def net(self, slip: float) -> float:
        """Net pull at ``slip``, N, the belly's drag taken off (machines.undercarriage, shared with drive, as the
        per-wheel solvers are); NaN where an axle is immobilized or the belly is high-centred."""
        from snowwheel.machines.undercarriage import belly_drag
        from snowwheel.materials.catalogue import resolve_snow
        rs = self.run(slip)
        if rs[-1].regime == "immobilized":
            return math.nan
        width, length = self.m.belly
        b = belly_drag(snow=resolve_snow(self.snow), depth=self.depth,
                       snow_above_belly=max(a.wheel_depth for a in rs) - self.m.ground_clearance, width=width,
                       length=length, weight=self.m.weight * math.cos(math.atan(self.grade)))
        if b.high_centred:
            return math.nan
        return sum(a.drawbar_pull for a in rs) - self.grade_force - self.drawbar_load - b.drag

    def scan(self):
        """(slips, nets) reachable from -0.05 up to the first immobilized slip, the first such slip or None."""
        slips, nets = [], []
        for s in SLIPS:
            n = self.net(s)
            if math.isnan(n):
                return slips, nets, s
            slips.append(s)
            nets.append(n)
        return slips, nets, None


def _spare(slips, nets) -> tuple[float, float, float]:
    """(largest net on the grid, its slip, a bound on how far the grid's maximum is below the true one)."""
    k = int(np.argmax(nets))
    err = 0.0
    if 0 < k < len(nets) - 1:
        curvature = abs(nets[k - 1] - 2.0 * nets[k] + nets[k + 1])  # h^2 |net''|
        err = curvature / 8.0 + 1e-9
    elif len(nets) > 1:
        err = abs(nets[k] - nets[k - 1 if k else 1])   # at the grid's end: one step's change
    return nets[k], slips[k], err


def spare_at(machine, snow, depth, grade, drawbar_load=0.0) -> float:
    ch = Chain(machine, snow, depth, grade, drawbar_load)
    slips, nets, _ = ch.scan()
    return _spare(slips, nets)[0] if nets else -ch.m.weight


def steepest(machine, snow, depth, grade=0.0, drawbar_load=0.0, spare0=None) -> float:
    """First grade from ``grade`` towards +1 (spare >= 0 there) or -1 (spare < 0) where the spare pull changes
    sign, +-1 where it does not up to +-100 %."""
    s0 = spare_at(machine, snow, depth, grade, drawbar_load) if spare0 is None else spare0
    side = s0 >= 0.0
    step = GRADE_COARSE if side else -GRADE_COARSE
    prev, sp = grade, s0
    g = grade
    while abs(g) < 1.0:
        g = max(min(g + step, 1.0), -1.0)
        s = spare_at(machine, snow, depth, g, drawbar_load)
        if (s >= 0.0) != side:
            # the fine scan of [prev, g]
            n = round(abs(g - prev) / GRADE_FINE)
            for j in range(1, n + 1):
                gj = prev + (g - prev) * j / n
                sj = s if j == n else spare_at(machine, snow, depth, gj, drawbar_load)
                if (sj >= 0.0) != side:
                    g_lo = prev + (g - prev) * (j - 1) / n
                    return g_lo + (gj - g_lo) * sp / (sp - sj) if sp != sj else gj
                sp = sj
            return g
        prev, sp = g, s
    return 1.0 if side else -1.0


def drive(machine, snow: str, depth: float, grade: float = 0.0, drawbar_load: float = 0.0,
          with_steepest: bool = True) -> Machine:
    """The verdict, the operating slip, the spare pull and the steepest slope by brute force."""
    ch = Chain(machine, snow, depth, grade, drawbar_load)
    slips, nets, stuck = ch.scan()
    first = next((j for j, n in enumerate(nets) if n >= 0.0), None)
    if first is None and stuck is not None:
        return Machine(verdict="no-go", reason="before the driven wheels pull enough",
                       axles=ch.run(stuck))
    spare, spare_slip, err = _spare(slips, nets)
    if first is None:
        return Machine(verdict="no-go", reason="no slip balances", spare=spare, spare_slip=spare_slip,
                       spare_error=err, axles=ch.run(spare_slip),
                       max_grade=steepest(machine, snow, depth, grade, drawbar_load, spare) if with_steepest
                       else math.nan)
    if first == 0:
        slip = slips[0]   # (runs at the lowest slip already: a skid root below it, not searched here)
    else:
        s0, s1, n0, n1 = slips[first - 1], slips[first], nets[first - 1], nets[first]
        slip = s0 + (s1 - s0) * (-n0) / (n1 - n0)
    axles = ch.run(slips[first])
    depths = [a.wheel_depth for a in axles]
    margin = ch.m.ground_clearance - max(depths)   # (a belly in the snow drags: in net, not a verdict of its own)
    return Machine(verdict="go", reason="runs at slip", slip=slip, spare=spare, spare_slip=spare_slip,
                   spare_error=err, clearance_margin=margin, axles=axles,
                   max_grade=steepest(machine, snow, depth, grade, drawbar_load, spare) if with_steepest
                   else math.nan)
