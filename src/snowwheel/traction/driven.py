"""A driven (or braked) wheel at a prescribed slip or axle torque, on the towed model's force kernel.

The towed model (2.2.7) varies sinkage and slip until F_z = W and T = 0. A driven wheel keeps the first
condition and gives up the second: at a prescribed slip i the sinkage is solved from F_z(z, i) = W alone,
and the axle torque the drive must supply is what the snow's torque leaves, M = -T(z, i). At the slip
where M = 0 this is the towed equilibrium. Everything is evaluated by the compiled force kernel
(forces.resultants.evaluate) for one pass state; the root in sinkage is found in compiled code too
(traction.compiled), the torque-prescribed slip here (SciPy).

Sign conventions (docs/traction.md): F_y > 0 pulls forward (drawbar pull); M > 0 drives the wheel forward;
gross traction M / r_0; motion resistance = gross traction - drawbar pull (= -F_y when M = 0); tractive
efficiency = drawbar power / axle power = F_y v / (M omega) with v / omega = r_0 (1 - i) (i >= 0) or
r_0 / (1 + i) (i < 0, Eq. 3).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from .._validate import check_range
from ..errors import EquilibriumDiagnostics, EquilibriumError, InputError
from ..forces import layout as Lay
from ..forces.resultants import evaluate
from ..kinematics.cycloid import advance_per_radian
from ..materials.catalogue import resolve_snow
from ..materials.snow import SnowType
from ..passes.run import MAX_CARRIED_COMPRESSION, SnowState, SolverOptions, case_limits, depth_adjustment
from ..solver import chain as Ch
from ..solver import equilibrium as Eq
from ..solver.pack import TRACTION_LIMITS, pack_parameters
from ..tyre.tyre import Tyre, resolve_tyre
from . import compiled as Cp
from .compiled import SCAN_LOW, SCAN_POINTS  # noqa: F401  (the scan of F_z - W, traction.compiled)
from .bound import BOUND_NAMES, bounded_wheel, contact_area
from .ground import ground_forces

TREAD_SHEAR_MODELS = {"none": 0.0, "janosi-hanamoto": 1.0, "oida": 2.0}
"""Tread shear sub-models (docs/traction.md "Tread shear"), with their codes in the packed parameters
(forces.layout.P_TSHEAR): "none" is the dissertation's model as published (4.2.2: "shear strain was omitted in
the mobility model"); "janosi-hanamoto" (tau = tau_max (1 - exp(-j/K))) and "oida" (Eq. 73 with K_w, K_r)
give the tangential stress past theta_tau from the shear displacement j along the tread."""


@dataclass(frozen=True, kw_only=True)
class TreadShear:
    """A tread shear sub-model with its parameters (``tread_shear=`` of solve_driven and traction_curve)."""

    model: str
    """One of TREAD_SHEAR_MODELS."""
    k: float = math.nan
    """Janosi-Hanamoto's shear deformation modulus K, or Oida's K_w (displacement at tau_max), m."""
    k_r: float = math.nan
    """Oida's ratio of residual to maximum shear strength K_r, - (0 < K_r < 1)."""


DRIVEN_TRACTION_LIMIT = "mohr-coulomb"
"""The driven wheel's default traction limit (solver.pack.TRACTION_LIMITS; docs/traction.md "Traction
limit"): the towed model keeps "none", as published, because the bound moves its validation (M6's first-pass
flow sector 0.655 rad against the published 0.603, tolerance 0.05)."""
SLIP_MAX = 0.95          # |i| below this (the towed solver's admissible box, solver.equilibrium.SLIP_LIMIT)


@dataclass(frozen=True, kw_only=True)
class DrivenResult:
    """One wheel at a prescribed slip: the sinkage that carries the load and the forces there."""

    slip: float
    """Wheel slip i, - (negative = skid, Eq. 3)."""
    regime: str
    """'snow' (the snow carries the load), 'ground' (the wheel reaches the ground, which carries the rest)
    or 'immobilized' (the wheel sinks to the axle: the snow is deeper than r_d and cannot carry the load;
    or it is buried: the snow is deeper than r_d + r)."""
    reason: str
    """Plain-language reason where immobilized, else ""."""
    sinkage: float
    """Sinkage z below the snow surface of this pass, m."""
    load: float
    """Wheel load W, N."""
    vertical_force: float
    """F_z carried by the snow, N."""
    ground_force: float
    """Load carried by the ground (ground regime), N."""
    drawbar_pull: float
    """F_y on the wheel, positive forward (drawbar pull), N."""
    axle_torque: float
    """Torque M = -T the drive applies to the axle, positive driving forward, N m."""
    gross_traction: float
    """M / r_0, N."""
    motion_resistance: float
    """Gross traction minus drawbar pull, N (-F_y of a towed wheel)."""
    tractive_efficiency: float
    """Drawbar power / axle power, -; NaN where the axle takes no power (M <= rtol W r: towed or braked)."""
    final_length: float
    """Snow s_sf left under the wheel, m."""
    next_depth: float
    """Snow depth s_sn for the next pass (Eq. 60), m."""
    carried_compression: float
    """s_cop carried to the next pass (Eq. 61), m."""
    depth: float
    """Snow depth at the start of the pass, m."""
    pass_number: int
    """Pass number in the rut, 1-based."""
    evaluations: int
    """Force evaluations used."""
    components: dict
    """Parts of F_y and T (compression, flow, flow shear, internal) and the contact angles, N, N m, rad."""
    discontinuity: bool = False
    """True where F_z(z) jumps across W at this slip: the wheel sits at the jump, on the side where the snow
    carries the load (docs/model.md E3), and vertical_force exceeds the load by the jump's step."""
    traction_bound: str = "none"
    """The traction bound that acts (traction.bound): 'none', 'mohr-coulomb' (the gross traction at the snow's
    Mohr-Coulomb strength on the contact area) or 'drawbar-coefficient' (DP / W at tan 32 deg, Diamond & Bader
    1955)."""
    compaction_limit: float = math.nan
    """Densest snow the pass can leave at its compaction pressure, kg/m3 (passes.run.PassResult)."""
    density_after: float = math.nan
    """Density of the snow left under the wheel, kg/m3 (at most compaction_limit)."""
    displaced_share: float = math.nan
    """Share of the snow's mass the pass pushed out of the track, 0-1 (docs/model.md "Mass in the track")."""
    compaction_pressure: float = math.nan
    """Pressure that compacted the snow left under the wheel, Pa."""

    def next_state(self) -> SnowState:
        """The snow this wheel leaves for the next one in its rut."""
        return SnowState(depth=self.next_depth, carried_compression=self.carried_compression,
                         pass_number=self.pass_number + 1,
                         density=(Ch.next_pass_density(self.density_after, self.final_length, self.next_depth)
                                  if math.isfinite(self.density_after) else None))

    def to_json(self) -> dict:
        """Plain JSON record; NaN (meaningless in an immobilized pass) as null."""
        d = {"slip": self.slip, "regime": self.regime, "reason": self.reason, "sinkage_m": self.sinkage,
             "load_N": self.load, "vertical_force_N": self.vertical_force, "ground_force_N": self.ground_force,
             "drawbar_pull_N": self.drawbar_pull, "torque_Nm": self.axle_torque,
             "gross_traction_N": self.gross_traction, "motion_resistance_N": self.motion_resistance,
             "tractive_efficiency": self.tractive_efficiency, "final_length_m": self.final_length,
             "next_depth_m": self.next_depth, "carried_compression_m": self.carried_compression,
             "compacted_layer_m": self.final_length, "density_after_kg_m3": self.density_after,
             "compaction_limit_kg_m3": self.compaction_limit, "compaction_pressure_Pa": self.compaction_pressure,
             "displaced_share": self.displaced_share,
             "depth_m": self.depth, "pass": self.pass_number, "evaluations": self.evaluations,
             "traction_bound": self.traction_bound}
        return {k: _json_number(v) for k, v in d.items()}


def _json_number(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def tractive_efficiency(drawbar_pull: float, axle_torque: float, slip: float, rolling_radius: float,
                        torque_floor: float = 0.0) -> float:
    """Tractive efficiency F_y v / (M omega) with v / omega from Eq. 3 (advance per radian), in [0, 1]; NaN where
    M <= torque_floor (no axle power: towed, within the solver's torque tolerance, or braked), where the drawbar
    pull is negative (the axle takes power and gives no drawbar power) or where the wheel skids (i < 0)."""
    if not axle_torque > torque_floor or drawbar_pull < 0.0 or slip < 0.0:
        return math.nan
    return drawbar_pull * advance_per_radian(rolling_radius, slip) / axle_torque


class _Pass:
    """One pass packed for the force kernel (the state's depth, s_cop and first-pass flag as solve_pass sets
    them), with its quadrature rule and an evaluation counter."""

    def __init__(self, snow: SnowType, tyre: Tyre, load: float, speed: float, state: SnowState,
                 options: SolverOptions):
        self.snow, self.speed = snow, speed
        self.prm, self.table = pack_parameters(snow=snow, tyre=tyre, load=load, speed=speed, depth=state.depth,
                                               carried_compression=state.carried_compression, first_pass=True)
        self.prm[Lay.P_FIRST] = Ch.first_pass_flag(state.pass_number, state.carried_compression)
        if state.density is not None:
            self.prm[Lay.P_RHOIN] = state.density
        self.rule = options.rule_for(self.prm[Lay.P_FIRST])
        self.out = np.zeros(Lay.N_OUT)
        self.count = 0
        self.zmax = Eq.max_sinkage(self.prm)
        self.torque_floor = options.rtol * load * tyre.radius

    def forces(self, z: float, slip: float) -> np.ndarray:
        """The kernel's output vector (forces.layout) at sinkage z and slip i (a copy)."""
        self.count += 1
        r = self.rule
        evaluate(Eq.entry_from_sinkage(z, self.prm), slip, self.prm, self.table, r.x, r.w, r.q, self.out)
        return self.out.copy()


def _check(tyre: Tyre, load: float, speed: float, state: SnowState, slip: float | None) -> None:
    limits = case_limits(tyre)   # the model's ranges, the one place they are defined
    for name, value in (("load", load), ("speed", speed), ("depth", state.depth)):
        lo, hi, unit = limits[name]
        check_range(name, value, lo, hi, lo_open=True, unit=unit)
    check_range("carried_compression", state.carried_compression, 0.0, MAX_CARRIED_COMPRESSION, unit="m")
    if slip is not None:
        check_range("slip", slip, -SLIP_MAX, SLIP_MAX, lo_open=True, hi_open=True)


def _tread_shear(spec) -> TreadShear:
    """The tread shear sub-model of a name or a TreadShear, checked (InputError naming the field)."""
    ts = spec if isinstance(spec, TreadShear) else TreadShear(model=spec)
    if ts.model not in TREAD_SHEAR_MODELS:
        raise InputError("tread_shear", ts.model, "one of " + ", ".join(TREAD_SHEAR_MODELS))
    if ts.model != "none":
        if not (math.isfinite(ts.k) and ts.k > 0.0):
            raise InputError("tread_shear.k", ts.k, "a shear displacement modulus > 0 m (K, or Oida's K_w; the "
                             "dissertation's snows do not give it: from `snowwheel lab fit`)")
        check_range("tread_shear.k", ts.k, 0.0, 1.0, lo_open=True, unit="m")
    if ts.model == "none" and not (math.isnan(ts.k) and math.isnan(ts.k_r)):
        raise InputError("tread_shear.k" if not math.isnan(ts.k) else "tread_shear.k_r",
                         ts.k if not math.isnan(ts.k) else ts.k_r, "none with tread shear 'none' (it has no "
                         "parameters: janosi-hanamoto takes k, oida k and k_r)")
    if ts.model == "oida":
        check_range("tread_shear.k_r", ts.k_r, 0.0, 1.0, lo_open=True, hi_open=True)
    elif not math.isnan(ts.k_r):
        raise InputError("tread_shear.k_r", ts.k_r, f"none with tread shear {ts.model!r} (only oida takes k_r)")
    return ts


def solve_driven(*, snow, tyre="trelleborg-4.00-8", load: float | None = None, speed: float | None = None,
                 state: SnowState, slip: float, tread_shear: "str | TreadShear" = "none",
                 options: SolverOptions | None = None, traction_limit: str = DRIVEN_TRACTION_LIMIT,
                 lug_hold: bool = True) -> DrivenResult:
    """The wheel at slip i: F_z(z, i) = W in sinkage (Eq. 55 / 62), then M = -T (Eq. 57 / 64) and F_y (Eq. 56 / 63).

    The sinkage is the shallowest that carries the load: F_z - W is scanned on log-spaced sinkages up to the
    deepest admissible one and the first sign change refined with Brent's method to |F_z - W| <= rtol W.
    Where even the deepest sinkage does not carry the load the wheel reaches the ground (depth <= r_d) or
    is immobilized (sinks to the axle).
    """
    ps, tyre, load, options = prepare(snow, tyre, load, speed, state, tread_shear, options, slip, traction_limit,
                                      lug_hold)
    return _solve_at_slip(ps, tyre, load, state, float(slip), options)


def prepare(snow, tyre, load, speed, state: SnowState, tread_shear, options: SolverOptions | None,
            slip: float | None = None, traction_limit: str = DRIVEN_TRACTION_LIMIT, lug_hold: bool = True) -> tuple:
    """Resolve and check the inputs of one wheel and pack its pass: (pass, tyre, load, options)."""
    snow = resolve_snow(snow)
    tyre = resolve_tyre(tyre)
    load = tyre.nominal_load if load is None else float(load)
    speed = tyre.nominal_speed if speed is None else float(speed)
    options = options or SolverOptions()
    shear = _tread_shear(tread_shear)
    if traction_limit not in TRACTION_LIMITS:
        raise InputError("traction_limit", traction_limit, "one of " + ", ".join(TRACTION_LIMITS))
    _check(tyre, load, speed, state, slip)
    ps = _Pass(snow, tyre, load, speed, state, options)
    ps.prm[Lay.P_TLIM] = TRACTION_LIMITS[traction_limit]
    ps.prm[Lay.P_LUG] = 1.0 if lug_hold else 0.0
    ps.prm[Lay.P_TSHEAR] = TREAD_SHEAR_MODELS[shear.model]
    ps.prm[Lay.P_KSH] = shear.k if shear.model != "none" else 0.0
    ps.prm[Lay.P_KRES] = shear.k_r if shear.model == "oida" else 0.0
    return ps, tyre, load, options


def _solve_at_slip(ps: _Pass, tyre: Tyre, load: float, state: SnowState, slip: float,
                   options: SolverOptions, guess: tuple[float, float] = (0.0, 0.0), ftol: float = 0.0
                   ) -> DrivenResult:
    """solve_driven on a packed pass: the scan and Brent root of F_z(z, i) = W in compiled code
    (traction.compiled.driven_at_slip). ``guess`` (share of the deepest sinkage, local power) of a
    neighbouring solve starts it warm, to |F_z - W| <= ftol (machines.drive); without one, the cold scan."""
    if buried(state.depth, tyre):
        return _immobilized(ps, tyre, load, state, slip, math.nan, buried(state.depth, tyre))
    r = ps.rule
    info = np.zeros(Cp.N_INFO)
    info[5] = guess[1]
    status = Cp.driven_at_slip(ps.prm, ps.table, r.x, r.w, r.q, slip, options.rtol, ftol, guess[0], ps.out, info)
    ps.count += int(info[1])
    z = float(info[0])
    if status == Cp.SNOW:
        return _result(ps, tyre, load, state, slip, z, "snow", discontinuity=bool(info[Cp.I_JUMP] > 0.5))
    if status == Cp.GROUND:
        return _result(ps, tyre, load, state, slip, z, "ground")
    if status == Cp.IMMOBILIZED:
        return _immobilized(ps, tyre, load, state, slip, float(info[2]))
    if status == Cp.BURIED:  # pragma: no cover - checked above
        return _immobilized(ps, tyre, load, state, slip, math.nan, buried(state.depth, tyre))
    if status == Cp.NO_LOAD_BALANCE:
        raise EquilibriumError("no_load_balance", f"pass {state.pass_number}: F_z exceeds W already at sinkage "
                               f"{z:.3g} m at slip {slip:.4g}",
                               EquilibriumDiagnostics(kind="no_load_balance", iterations=ps.count))
    if status == Cp.NOT_CONVERGED:
        # F_z jumps across W between two sinkages (the kernel's discontinuities, docs/model.md Solver)
        raise EquilibriumError("not_converged", f"pass {state.pass_number}: F_z jumps across W at sinkage "
                               f"{z:.6g} m, slip {slip:.4g}",
                               EquilibriumDiagnostics(kind="not_converged", bracket=(float(info[3]), float(info[4])),
                                                      residuals=(float(info[2]), float(info[2])),
                                                      iterations=ps.count))
    raise EquilibriumError("not_converged", f"pass {state.pass_number}: non-finite forces at sinkage {z:.5g} m, "
                           f"slip {slip:.5g}", EquilibriumDiagnostics(kind="not_converged", iterations=ps.count))


def _result(ps: _Pass, tyre: Tyre, load: float, state: SnowState, slip: float, z: float,
            regime: str, discontinuity: bool = False) -> DrivenResult:
    """The DrivenResult at (z, i): the pass fields as solver.chain.pass_fields derives them for a towed wheel. At
    a jump of a natural snow the kernel's output is the mixture of the jump's sides (docs/model.md M7), kept."""
    out = ps.out.copy() if discontinuity and ps.prm[Lay.P_NATURAL] > 0.5 else ps.forces(z, slip)
    row = np.zeros(Ch.N_RES)
    row[Ch.R_Z] = z
    row[Ch.R_SLIP] = slip
    row[Ch.R_STATUS] = Eq.GROUND if regime == "ground" else Eq.OK
    row[Ch.R_EVALS] = ps.count
    row[Ch.R_DEPTH] = state.depth
    row[Ch.R_SCOP] = state.carried_compression
    fields = np.full(Ch.N_FIELDS, np.nan)
    if not Ch.pass_fields(row, out, ps.prm, load, tyre.bare_track_coefficient, depth_adjustment(tyre), fields):
        raise EquilibriumError("not_converged", f"pass {state.pass_number}: non-finite forces at sinkage {z:.5g} m, "
                               f"slip {slip:.5g}", EquilibriumDiagnostics(kind="not_converged", iterations=ps.count))
    f = dict(zip(Ch.FIELDS, fields.tolist()))
    # the ground's traction for the load it carries (ground regime; traction.ground: Brixius 1987 bounded by
    # the compacted snow's Eq. 74/75 strength on the footprint, with this pass's shear table)
    g_pull, g_torque = ground_forces(slip, f["ground_force"], tyre, ps.table) if regime == "ground" else (0.0, 0.0)
    torque = -float(out[Lay.O_T]) + g_torque
    pull = float(out[Lay.O_FY]) + g_pull
    r0 = tyre.rolling_radius
    bound = 0
    if ps.prm[Lay.P_TLIM] > 0.5:  # the driven wheel's bounds (traction.bound), off with the printed model's "none"
        area = contact_area(Eq.entry_from_sinkage(z, ps.prm), float(out[Lay.O_THMAX]), ps.prm[Lay.P_R],
                            ps.prm[Lay.P_A])
        pull, torque, bound = bounded_wheel(pull, torque, r0, load, area, ps.table)
    return DrivenResult(slip=slip, regime=regime, reason="", sinkage=z, load=load, vertical_force=f["vertical_force"],
                        ground_force=f["ground_force"], drawbar_pull=pull, axle_torque=torque,
                        gross_traction=torque / r0, motion_resistance=torque / r0 - pull,
                        tractive_efficiency=tractive_efficiency(pull, torque, slip, r0, ps.torque_floor),
                        final_length=f["final_length"], next_depth=f["next_depth"],
                        carried_compression=f["carried_compression"], depth=state.depth,
                        pass_number=state.pass_number, evaluations=ps.count,
                        components={**_components(out), "ground_Fy_N": g_pull, "ground_torque_Nm": g_torque},
                        discontinuity=discontinuity, traction_bound=BOUND_NAMES[int(bound)],
                        compaction_limit=f["compaction_limit"], density_after=f["density_after"],
                        displaced_share=f["displaced_share"], compaction_pressure=f["compaction_pressure"])


def _components(out: np.ndarray) -> dict:
    o = out.tolist()
    return {"compression_Fy_N": o[Lay.O_FYC], "compression_T_Nm": o[Lay.O_TC], "flow_Fy_N": o[Lay.O_FF],
            "flow_T_Nm": o[Lay.O_TF], "flow_shear_Fy_N": o[Lay.O_FTY], "flow_shear_T_Nm": o[Lay.O_TT],
            "internal_Fy_N": o[Lay.O_FR0], "internal_T_Nm": o[Lay.O_TR0],
            "compression_start_angle_rad": o[Lay.O_THCS], "shear_limit_angle_rad": o[Lay.O_THTAU],
            "trailing_angle_rad": o[Lay.O_THMAX]}


class _NoAnswer(Exception):
    """A slip where no sinkage carries the load (F_z jumps across W)."""


def _no_answer(i: float) -> float:
    raise _NoAnswer(i)


def buried(depth: float, tyre: Tyre) -> str:
    """The reason where the snow is deeper than the wheel is high (r_d + r: immobilized whatever the slip), else ""."""
    if depth <= tyre.deflected_radius + tyre.radius:
        return ""
    return (f"buried: the snow ({depth:.3g} m) is deeper than the wheel is high "
            f"(r_d + r = {tyre.deflected_radius + tyre.radius:.3g} m)")


def _usable(r: DrivenResult | None) -> bool:
    return r is not None and r.regime != "immobilized"


def _immobilized(ps: _Pass, tyre: Tyre, load: float, state: SnowState, slip: float, carried: float,
                 reason: str = "") -> DrivenResult:
    nan = math.nan
    reason = reason or (f"sinks to the axle: at slip {slip:.3g} the snow carries {carried:,.0f} N of the {load:,.0f} "
                        f"N load at full sinkage ({ps.zmax:.3g} m) in {state.depth:.3g} m of snow").replace(",", " ")
    return DrivenResult(slip=slip, regime="immobilized", reason=reason, sinkage=ps.zmax, load=load,
                        vertical_force=carried, ground_force=0.0, drawbar_pull=nan, axle_torque=nan,
                        gross_traction=nan, motion_resistance=nan, tractive_efficiency=nan, final_length=nan,
                        next_depth=nan, carried_compression=nan, depth=state.depth, pass_number=state.pass_number,
                        evaluations=ps.count, components={})


def solve_driven_torque(*, snow, tyre="trelleborg-4.00-8", load: float | None = None, speed: float | None = None,
                        state: SnowState, torque: float, tread_shear: "str | TreadShear" = "none",
                        options: SolverOptions | None = None, slip_range: tuple[float, float] = (-0.5, 0.9),
                        traction_limit: str = DRIVEN_TRACTION_LIMIT, lug_hold: bool = True) -> DrivenResult:
    """The wheel at a prescribed axle torque M: the slip with -T(z(i), i) = M (z(i) from F_z = W), by Brent.

    The slip is bracketed on a 57-point grid over ``slip_range``: the sign changes of M(i) - M in the snow or
    ground regime, nearest to zero slip first, are refined until one meets |M(i) - M| <= rtol W r (a bracket
    that collapses on a jump of the torque is passed over; one that meets a slip where F_z jumps across W is
    searched on a finer grid).
    """
    ps, tyre, load, options = prepare(snow, tyre, load, speed, state, tread_shear, options,
                                      traction_limit=traction_limit, lug_hold=lug_hold)
    check_range("torque", torque, -50.0 * load * tyre.radius, 50.0 * load * tyre.radius, unit="N m")
    cache: dict[float, DrivenResult | None] = {}

    def at(i: float) -> DrivenResult | None:
        """The wheel at slip i; None where F_z jumps across W (no sinkage carries the load there)."""
        if i not in cache:
            try:
                cache[i] = _solve_at_slip(ps, tyre, load, state, i, options)
            except EquilibriumError as exc:
                if exc.kind != "not_converged":
                    raise
                cache[i] = None
        return cache[i]

    def g(i: float) -> float:
        return at(i).axle_torque - torque

    tol = options.rtol * load * tyre.radius
    jumps: list[float] = []

    def refine(lo: float, hi: float, level: int) -> DrivenResult | None:
        """A root of M(i) - M in [lo, hi] (usable ends of opposite sign): Brent, or, where it meets a slip
        without an answer, the sign changes of a finer sub-grid (up to two levels)."""
        try:
            s = brentq(lambda i: g(i) if _usable(at(i)) else _no_answer(i), lo, hi, xtol=1e-13, maxiter=200)
        except _NoAnswer:
            if level >= 2:
                return None
            return search(np.linspace(lo, hi, 9).tolist(), level + 1)
        res = at(s)
        if abs(res.axle_torque - torque) <= tol:
            return res
        jumps.append(s)
        return None

    def search(grid: list[float], level: int) -> DrivenResult | None:
        pts = [i for i in grid if _usable(at(i))]
        # neighbouring usable slips, nearest to zero slip first: far skid and far slip can hold jumps of the
        # torque where theta_tau or theta_cs moves (docs/model.md, Solver)
        for lo, hi in sorted(zip(pts, pts[1:]), key=lambda p: abs(p[0] + p[1])):
            if (g(lo) < 0.0) != (g(hi) < 0.0):
                res = refine(lo, hi, level)
                if res is not None:
                    return res
        return None

    res = search(np.linspace(slip_range[0], slip_range[1], 57).tolist(), 0)
    if res is not None:
        return res
    if jumps:
        raise EquilibriumError("not_converged", f"the axle torque jumps across {torque:.4g} N m at slip "
                               + ", ".join(f"{j:.6g}" for j in jumps) + " and meets it nowhere else",
                               EquilibriumDiagnostics(kind="not_converged", iterations=ps.count))
    raise EquilibriumError("no_torque_balance", f"no slip in [{slip_range[0]:g}, {slip_range[1]:g}] gives the axle "
                           f"torque {torque:.4g} N m", EquilibriumDiagnostics(kind="no_torque_balance",
                                                                              iterations=ps.count))
