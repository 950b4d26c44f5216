"""Worker side of a sweep: solve every case of one chunk and return its arrays (nothing is written here)."""
from __future__ import annotations

import importlib
import inspect
import math
from collections.abc import Mapping
from typing import Any, Callable

import numpy as np

from ..errors import EquilibriumError, InputError
from ..forces.layout import N_OUT
from ..solver import chain as Ch
from ..solver.equilibrium import OK
from .fields import (ERROR_CODE, IMMOBILIZED_CODE, MACHINE_FIELDS, PASS_FIELDS, REASON_CODE, REASON_WIDTH,
                     REGIME_CODE, VERDICT_CODE, derive_rut_depth, outcome)
from .plan import ChunkTask

CaseSolver = Callable[..., Any]
"""``solver(*, snow, tyre, load, depth, speed, passes)`` (and ``snowpack=`` with ``snow=None`` for a
snowpack sweep) -> object with ``.passes`` (or a sequence) of
per-pass records carrying the PassResult fields (attributes or mapping keys); raises EquilibriumError
when a case has no equilibrium."""

SOLVERS = {"model": "snowwheel:solve_passes", "synthetic": "snowwheel.sweeps.synthetic:solve_passes"}
MACHINE_SOLVERS = {"model": "snowwheel.machines:drive"}
"""A machine sweep's case solver: ``solver(machine, *, snow, depth, slope, drawbar_load[, speed])`` -> an object
with the DriveResult fields (``verdict``, ``reason``, ``slip``, ``spare_drawbar_pull``, ``max_slope``,
``motion_resistance``, ``clearance_margin``, ``axles`` with ``regime`` and ``rut_depth``)."""


def resolve_solver(name: str | CaseSolver, kind: str = "towed") -> CaseSolver:
    """A case solver from a callable, ``model`` (snowwheel.solve_passes; machines.drive for a machine sweep),
    ``synthetic`` or ``module:function``."""
    if callable(name):
        return name
    target = (MACHINE_SOLVERS if kind == "machine" else SOLVERS).get(name, name)
    if ":" not in target:
        raise InputError("solver", name, "model, synthetic or module:function")
    mod, _, attr = target.partition(":")
    try:
        obj = importlib.import_module(mod)
        for part in attr.split("."):
            obj = getattr(obj, part)
    except (ImportError, AttributeError) as exc:
        raise InputError("solver", name, f"an importable case solver ({exc})") from None
    return obj


def solver_name(solver: str | CaseSolver, kind: str = "towed") -> str:
    if isinstance(solver, str):
        return (MACHINE_SOLVERS if kind == "machine" else SOLVERS).get(solver, solver)
    fn = getattr(solver, "func", solver)  # functools.partial
    return f"{getattr(fn, '__module__', '?')}:{getattr(fn, '__qualname__', repr(fn))}"


def _cover(params: dict[str, Any], cache: dict) -> tuple[Any, Any, float]:
    """(snowpack or None, the snow in contact, depth) of a case: a snowpack's top layer and total depth, or
    the (scaled) snow and the case's depth."""
    pack = params.get("snowpack")
    if pack is not None:
        return pack, pack.surface_snow(), pack.depth
    return None, _material(params, cache), params["depth"]


def _material(params: dict[str, Any], cache: dict) -> Any:
    snow = params["snow"]
    cs = params.get("scale.compressive_strength", 1.0)
    ss = params.get("scale.shear_strength", 1.0)
    if cs == 1.0 and ss == 1.0:
        return snow
    key = (id(snow), cs, ss)
    if key not in cache:
        changes = {}
        if cs != 1.0:
            changes["pressure_sinkage"] = snow.pressure_sinkage.scaled(cs)
        if ss != 1.0:
            changes["shear"] = snow.shear.scaled(ss)
        cache[key] = snow.replace(**changes)
    return cache[key]


def _num(v: Any) -> float:
    if v is None:
        return math.nan
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def empty_block(shape: tuple[int, ...], passes: int) -> dict[str, np.ndarray]:
    full = shape + (passes,)
    out = {f.var: np.full(full, -1 if f.dtype.startswith("int") else np.nan, dtype=f.dtype) for f in PASS_FIELDS}
    out["regime"] = np.zeros(full, dtype="int8")
    out["error_kind"] = np.zeros(shape, dtype="int8")
    out["immobilized_reason"] = np.zeros(shape, dtype="int8")
    return out


MAX_CRASH_NOTES = 5


def _crash_note(idx, exc: BaseException, crashes: list) -> None:
    """Keep the first few crashes of a chunk (its index in the chunk and the exception in one line)."""
    if len(crashes) < MAX_CRASH_NOTES:
        crashes.append({"index": [int(i) for i in idx], "error": f"{type(exc).__name__}: {exc}"[:300]})


def solve_chunk(task: ChunkTask, solver: str | CaseSolver) -> dict[str, np.ndarray]:
    """Solve all cases of ``task`` into a block of arrays (empty_block). A case without an answer gets its
    error kind and NaN fields; a wheel that cannot get through keeps the passes before and an ``immobilized``
    pass; a case whose solver raises anything else is ``crashed`` and the others go on.

    The model (snowwheel.solve_passes) runs compiled case after case (solve_model_chunk); any other solver
    case by case. ``out["crashes"]`` (a list, not an array) notes the first crashes of the chunk.
    """
    if task.kind == "machine":
        out = empty_machine_block(task.block_shape)
        out["crashes"] = crashes = []
        _solve_machine_chunk(task, resolve_solver(solver, "machine"), out, crashes)
        return out
    fn = resolve_solver(solver)
    out = empty_block(task.block_shape, task.passes)
    crashes: list = []
    from ..passes.run import solve_passes
    if fn is solve_passes:
        solve_model_chunk(task, out, crashes)
    else:
        _solve_case_by_case(task, fn, out, crashes)
    derive_rut_depth(out)
    out["crashes"] = crashes
    return out


def _solve_case_by_case(task: ChunkTask, fn: CaseSolver, out: dict[str, np.ndarray], crashes: list) -> None:
    cols = [(f.var, f.attr, out[f.var]) for f in PASS_FIELDS]
    regime, err, immob = out["regime"], out["error_kind"], out["immobilized_reason"]
    cache: dict = {}
    # neighbouring cases of a chunk have similar equilibria: a solver that takes a ``guess`` starts from the
    # last case answered in every pass (as the model's compiled loop does; deterministic per chunk, so
    # resumes match)
    extra: dict = {}
    takes_guess = "guess" in inspect.signature(fn).parameters
    for idx, params in task.cases():
        tyre = params["tyre"]
        pack, snow, depth = _cover(params, cache)
        cover = {"snow": snow} if pack is None else {"snow": None, "snowpack": pack}
        try:
            res = fn(**cover, tyre=tyre, load=params.get("load", tyre.nominal_load), depth=depth,
                     speed=params.get("speed", tyre.nominal_speed), passes=task.passes, **extra)
        except EquilibriumError as exc:
            err[idx], immob[idx] = outcome(exc.kind)
            if immob[idx]:  # a solver that raises for a wheel that cannot get through: the passes before
                before = tuple(getattr(exc, "partial", ()) or ())
                n = _fill(idx, before, cols, regime)
                if n < task.passes:  # the immobilized pass starts where the last one left the snow
                    regime[idx + (n,)] = REGIME_CODE["immobilized"]
                    out["pass_depth_m"][idx + (n,)] = before[-1].next_depth if n else depth
                    out["carried_in_m"][idx + (n,)] = before[-1].carried_compression if n else 0.0
            continue
        except InputError:  # e.g. deeper than the tyre's r_d + r: outside the model's range
            err[idx] = ERROR_CODE["invalid_input"]
            continue
        except Exception as exc:  # noqa: BLE001 - a bug in the case solver: this case, not the sweep
            err[idx] = ERROR_CODE["crashed"]
            _crash_note(idx, exc, crashes)
            continue
        passes = list(getattr(res, "passes", res))
        _fill(idx, passes, cols, regime)
        if REGIME_CODE["immobilized"] in regime[idx]:
            immob[idx] = IMMOBILIZED_CODE[_immobilized_kind(res, passes)]
        elif takes_guess:
            extra = {"guess": res}


def _immobilized_kind(res, passes) -> str:
    """The reason code of an answered immobilized case: the solver's kind where it names one."""
    for obj in (res, passes[-1]):
        kind = getattr(obj, "immobilized_kind", None) or (obj.get("immobilized_kind") if isinstance(obj, Mapping)
                                                          else None)
        if kind in IMMOBILIZED_CODE and kind:
            return kind
    return "unspecified"


def solve_model_chunk(task: ChunkTask, out: dict[str, np.ndarray], crashes: list | None = None) -> None:
    """The model's cases of ``task`` in compiled code (solver.chain.solve_chain_kernel, one call per case),
    each case started from the last case that solved all its passes (as solve_passes with ``guess`` does
    it), its fields written into the block ``out`` (from empty_block). A wheel that cannot get through keeps
    the passes before and gets an ``immobilized`` pass; a case whose kernel raises is ``crashed``."""
    from ..passes.run import KERNEL_OUTCOMES, SolverOptions, _check_case, depth_adjustment
    from ..solver.pack import pack_layers, pack_parameters

    crashes = [] if crashes is None else crashes
    cases = [params for _, params in task.cases()]  # C order: case c is the block's flat index c
    n, n_passes = len(cases), task.passes
    err = out["error_kind"].reshape(n)
    immob = out["immobilized_reason"].reshape(n)
    regime = out["regime"].reshape(n, n_passes)
    blocks = [(out[f.var].reshape(n, n_passes), Ch.FIELDS.index(f.attr)) for f in PASS_FIELDS
              if f.attr in Ch.FIELDS]
    depth_in, scop_in = out["pass_depth_m"].reshape(n, n_passes), out["carried_in_m"].reshape(n, n_passes)
    evals = out["iterations"].reshape(n, n_passes)
    options = SolverOptions()
    rules = options.chain_rules()
    guess = np.full((n_passes, Ch.N_GUESS), np.nan)
    res = np.zeros((n_passes, Ch.N_RES))
    outs = np.zeros((n_passes, N_OUT))
    diags = np.zeros((n_passes, 8))
    jacs = np.empty((n_passes, 4))
    f = np.empty((n_passes, Ch.N_FIELDS))
    cache: dict = {}
    for c, params in enumerate(cases):
        tyre = params["tyre"]
        load = params.get("load", tyre.nominal_load)
        speed = params.get("speed", tyre.nominal_speed)
        try:
            pack, snow, depth = _cover(params, cache)
            _check_case(tyre, load, speed, depth)
            prm, table = pack_parameters(snow=snow, tyre=tyre, load=load, speed=speed, depth=depth,
                                         carried_compression=0.0, first_pass=True)
            if pack is not None:   # a layered cover: the layers' series law (one layer: prm unchanged)
                prm = pack_layers(prm, thicknesses=pack.thicknesses, snows=pack.snows)
        except InputError:  # e.g. deeper than the tyre's r_d + r: outside the model's range
            err[c] = ERROR_CODE["invalid_input"]
            continue
        except Exception as exc:  # noqa: BLE001 - this case, not the sweep
            err[c] = ERROR_CODE["crashed"]
            _crash_note(np.unravel_index(c, task.block_shape), exc, crashes)
            continue
        jacs[:, :] = np.nan
        try:
            done = Ch.solve_chain_kernel(prm, table, *rules, options.rtol, depth_adjustment(tyre),
                                         tyre.bare_track_coefficient, guess, res, outs, diags, jacs, f)
        except Exception as exc:  # noqa: BLE001 - e.g. a ZeroDivisionError in compiled code
            err[c] = ERROR_CODE["crashed"]
            _crash_note(np.unravel_index(c, task.block_shape), exc, crashes)
            continue
        # each status's regime and name (passes.run.KERNEL_OUTCOMES: jumps and the held ground are answers)
        kinds = [KERNEL_OUTCOMES.get(int(s), ("error", "other")) for s in res[:done, Ch.R_STATUS]]
        answered = done if kinds[-1][0] in ("snow", "ground") else done - 1
        if answered < done:
            err[c], immob[c] = outcome(kinds[-1][1])
            if not immob[c]:  # no equilibrium: the case keeps no passes (NaN fields)
                continue
            regime[c, answered] = REGIME_CODE["immobilized"]
            depth_in[c, answered], scop_in[c, answered] = res[answered, Ch.R_DEPTH], res[answered, Ch.R_SCOP]
            evals[c, answered] = res[answered, Ch.R_EVALS]   # as the immobilized PassResult reports them
        for block, col in blocks:
            block[c, :answered] = f[:answered, col]
        regime[c, :answered] = [REGIME_CODE[r] for r, _ in kinds[:answered]]
        if answered < n_passes:
            continue
        for k in range(n_passes):  # the next case starts from this one (its snow-regime passes)
            snow = int(res[k, Ch.R_STATUS]) == OK
            guess[k, Ch.G_Z] = res[k, Ch.R_Z] if snow else np.nan
            guess[k, Ch.G_SLIP] = res[k, Ch.R_SLIP]
            guess[k, Ch.G_JAC:] = jacs[k]


def _fill(idx, passes, cols, regime) -> int:
    """One case's passes into the block: each field's values over the passes in one slice assignment;
    returns the number of passes filled."""
    passes = list(passes)
    if not passes:
        return 0
    at = idx + (slice(0, len(passes)),)
    # a solver returns records of one kind: mappings or objects with attributes (the ABC check once)
    get = (lambda pr, name: pr.get(name)) if isinstance(passes[0], Mapping) else (
        lambda pr, name: getattr(pr, name, None))
    for _var, attr, arr in cols:
        values = [get(pr, attr) for pr in passes]
        if arr.dtype.kind == "i":
            arr[at] = [-1 if v is None or (isinstance(v, float) and not math.isfinite(v)) else int(v)
                       for v in values]
        else:
            arr[at] = [v if type(v) is float else _num(v) for v in values]
    regime[at] = [REGIME_CODE.get(get(pr, "regime")) or REGIME_CODE["snow"] for pr in passes]
    return len(passes)


def empty_machine_block(shape: tuple[int, ...]) -> dict[str, np.ndarray]:
    """The arrays of a machine sweep's chunk: per case, NaN / no verdict until solved."""
    out = {f.var: np.full(shape, np.nan) for f in MACHINE_FIELDS}
    out["max_slope_at_search_limit"] = np.full(shape, -1, dtype="int8")
    out["verdict"] = np.zeros(shape, dtype="int8")
    out["reason_class"] = np.zeros(shape, dtype="int8")
    out["reason"] = np.full(shape, "", dtype=f"<U{REASON_WIDTH}")
    out["error_kind"] = np.zeros(shape, dtype="int8")
    return out


def reason_class(res) -> str:
    """The class of a drive verdict (fields.REASON_CLASSES) from the result's structure, not its wording, in
    the order machines.drive decides: an immobilized axle; the belly (``DriveResult.limit`` 'belly':
    high-centred, or its drag exceeding what the wheels spare); driven axles without a balancing slip (no slip
    balances, sliding downhill, steeper than the steepest slope)."""
    if res.verdict == "go":
        return "go"
    if any(getattr(a, "regime", "") == "immobilized" for a in res.axles):
        return "immobilized"
    if getattr(res, "limit", "") == "belly":
        return "belly_ploughs"
    return "no_slip_balances"


def _text(s: str) -> str:
    return s if len(s) <= REASON_WIDTH else s[:REASON_WIDTH - 3] + "..."


def _solve_machine_chunk(task: ChunkTask, fn: Callable[..., Any], out: dict[str, np.ndarray], crashes: list) -> None:
    """Every case of a machine sweep's chunk through ``fn`` (machines.drive): its verdict, reason class and
    text, margins and rut; a case without an answer gets its error kind, reason class ``failed`` and the
    error's text; one whose solver raises anything else is ``crashed`` and the others go on."""
    cache: dict = {}
    for idx, params in task.cases():
        pack, snow, depth = _cover(params, cache)
        kw = {"snow": snow, "depth": depth} if pack is None else {"snowpack": pack}
        kw.update(slope=params.get("slope", 0.0), drawbar_load=params.get("drawbar_load", 0.0))
        if "speed" in params:
            kw["speed"] = params["speed"]
        try:
            res = fn(params["machine"], **kw)
        except EquilibriumError as exc:
            out["error_kind"][idx] = ERROR_CODE.get(exc.kind, ERROR_CODE["other"])
            out["reason"][idx] = _text(f"no verdict: {exc}")
        except InputError as exc:  # a case outside the machine's or the model's valid range
            out["error_kind"][idx] = ERROR_CODE["invalid_input"]
            out["reason"][idx] = _text(f"outside the valid range: {exc}")
        except Exception as exc:  # noqa: BLE001 - a bug in the case solver: this case, not the sweep
            out["error_kind"][idx] = ERROR_CODE["crashed"]
            out["reason"][idx] = _text(f"crashed: {type(exc).__name__}: {exc}")
            _crash_note(idx, exc, crashes)
        else:
            cls = reason_class(res)
            out["verdict"][idx] = VERDICT_CODE[res.verdict]
            out["reason_class"][idx] = REASON_CODE[cls]
            out["reason"][idx] = _text(str(res.reason))
            grade = _num(res.max_slope)
            out["max_slope_at_search_limit"][idx] = -1 if not math.isfinite(grade) else int(abs(grade) == 1.0)
            for f in MACHINE_FIELDS:
                if f.attr == "rut_depth":
                    ruts = [_num(a.rut_depth) for a in res.axles]
                    ruts = [r for r in ruts if math.isfinite(r)]
                    out[f.var][idx] = max(ruts) if ruts and cls != "immobilized" else math.nan
                elif f.attr == "max_slope":
                    out[f.var][idx] = 100.0 * grade
                else:
                    out[f.var][idx] = _num(getattr(res, f.attr))
            continue
        out["reason_class"][idx] = REASON_CODE["failed"]
