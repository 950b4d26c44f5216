"""Benchmark of the machine solve, ``snowwheel.machines.drive`` (docs/machines.md, "Speed").

    PYTHONPATH=src python benchmarks/bench_drive.py            # about a minute on a quiet core
    PYTHONPATH=src python benchmarks/bench_drive.py --repeat 5

Runs, in one process and one run, each case of a fixed set with three implementations, alternating:
  old     drive.py and traction.driven._solve_at_slip of commit 431889c (the 26-slip walk, bisection to 1e-6,
          bounded maximisation to 1e-5, Brent over grade; each driven wheel by a Python scan and SciPy brentq,
          each force a Python call into the compiled kernel), from benchmarks/drive_431889c.py with the
          Python root finding put back;
  old+cw  the same walk on today's compiled driven wheel (traction.compiled, cold scan);
  new     today's drive (the machine at a slip in one compiled call, warm-started wheels, Brent, the
          steepest slope by secant).
Prints per case the CPU time per call of this process (steepest slope included; the rate of one core on a
shared machine) and the wall time, the wheel-pass solves per call (driven wheels at a slip and towed passes)
and the solves per CPU second, and the ratios new / old.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
import warnings
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

CASES = [("forwarder-8w", "M3", 0.4, 0.0), ("forwarder-8w", "M3", 0.4, 0.1), ("forwarder-8w-unloaded", "M1", 0.15, 0.0),
         ("harvester-6w", "M3", 0.4, 0.1), ("light-4x4", "M2", 0.15, 0.0), ("farm-tractor-trailer", "M3", 0.4, 0.0)]


def python_solve_at_slip(ps, tyre, load, state, slip, options, *_):
    """traction.driven._solve_at_slip as of commit 431889c: the scan and SciPy brentq in Python."""
    from snowwheel.errors import EquilibriumDiagnostics, EquilibriumError
    from snowwheel.forces import layout as Lay
    from snowwheel.traction import driven as D
    zmax = ps.zmax
    if D.buried(state.depth, tyre):
        return D._immobilized(ps, tyre, load, state, slip, math.nan, D.buried(state.depth, tyre))
    f_max = ps.forces(zmax, slip)[Lay.O_FZ] - load
    if f_max < 0.0:
        if state.depth > tyre.deflected_radius:
            return D._immobilized(ps, tyre, load, state, slip, load + f_max)
        return D._result(ps, tyre, load, state, slip, zmax, "ground")
    zs = zmax * np.geomspace(1e-3, 1.0, 16)
    if ps.forces(zs[0], slip)[Lay.O_FZ] - load >= 0.0:
        raise EquilibriumError("no_load_balance", f"pass {state.pass_number}: F_z exceeds W already",
                               EquilibriumDiagnostics(kind="no_load_balance", iterations=ps.count))
    z_lo, z_hi = zs[0], zmax
    for z in zs[1:]:
        f = f_max if z == zmax else ps.forces(z, slip)[Lay.O_FZ] - load
        if f >= 0.0:
            z_hi = z
            break
        z_lo = z
    fz = lambda x: ps.forces(x, slip)[Lay.O_FZ] - load  # noqa: E731
    z = brentq(fz, z_lo, z_hi, xtol=1e-15, rtol=1e-15, maxiter=200)
    if abs(fz(z)) > options.rtol * load:
        raise EquilibriumError("not_converged", f"pass {state.pass_number}: F_z jumps across W at sinkage {z:.6g} m",
                               EquilibriumDiagnostics(kind="not_converged", iterations=ps.count))
    return D._result(ps, tyre, load, state, slip, z, "snow")


class Counted:
    """The reference drive with its wheel-pass solves counted (solve_driven and solve_pass in its namespace)."""

    def __init__(self, python_root: bool):
        import drive_431889c as ref
        from snowwheel.traction import driven as D
        self.ref, self.D, self.python_root = ref, D, python_root
        self.solves = 0
        self._sd, self._sp = ref.solve_driven, ref.solve_pass

        def solve_driven(**kw):
            self.solves += 1
            return self._sd(**kw)

        def solve_pass(**kw):
            self.solves += 1
            return self._sp(**kw)
        ref.solve_driven, ref.solve_pass = solve_driven, solve_pass

    def __call__(self, machine, snow, depth, slope):
        compiled = self.D._solve_at_slip
        if self.python_root:
            self.D._solve_at_slip = python_solve_at_slip
        try:
            self.solves = 0
            r = self.ref.drive(machine, snow=snow, depth=depth, slope=slope)
            return r, self.solves
        finally:
            self.D._solve_at_slip = compiled


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=2, help="calls per case and implementation (alternating)")
    a = ap.parse_args(argv)
    warnings.simplefilter("ignore")
    from snowwheel.machines import drive

    def new(machine, snow, depth, slope):
        r = drive(machine, snow=snow, depth=depth, slope=slope)
        return r, r.solves

    impls = {"old": Counted(python_root=True), "old+cw": Counted(python_root=False), "new": new}
    for f in impls.values():  # compile and load the caches
        f(*CASES[0])
    total = {k: [0.0, 0, 0] for k in impls}  # seconds, solves, calls
    print(f"{'case':44s} {'impl':7s} {'CPU ms':>9s} {'wall ms':>9s} {'solves':>7s} {'solves/s':>9s}  verdict, "
          "spare pull, steepest")
    for case in CASES:
        times = {k: [] for k in impls}
        walls = {k: [] for k in impls}
        out = {}
        for _ in range(a.repeat):
            for k, f in impls.items():
                t, c = time.perf_counter(), time.process_time()
                r, n = f(*case)
                times[k].append(time.process_time() - c)
                walls[k].append(time.perf_counter() - t)
                out[k] = (r, n)
        label = f"{case[0]} {case[1]} {case[2]} m {100 * case[3]:g} %"
        for k in impls:
            r, n = out[k]
            dt = float(np.mean(times[k]))
            total[k][0] += sum(times[k])
            total[k][1] += n * a.repeat
            total[k][2] += a.repeat
            print(f"{label:44s} {k:7s} {1e3 * dt:9.1f} {1e3 * float(np.mean(walls[k])):9.1f} {n:7d} {n / dt:9.0f}  "
                  f"{r.verdict}, "
                  f"{r.spare_drawbar_pull:.0f} N, {100 * r.max_slope:.2f} %")
        t_old, t_new = np.mean(times["old"]), np.mean(times["new"])
        print(f"{'':44s} new/old: {t_old / t_new:.1f}x calls/s, "
              f"{(out['new'][1] / t_new) / (out['old'][1] / t_old):.2f}x solves/s")
    print("all cases:")
    for k, (sec, n, calls) in total.items():
        print(f"  {k:7s} {1e3 * sec / calls:8.1f} CPU ms per call, {n / sec:8.0f} wheel-pass solves per CPU second")
    print(f"  new/old {total['old'][0] / total['new'][0]:.1f}x calls/s; new/old+cw "
          f"{total['old+cw'][0] / total['new'][0]:.1f}x calls/s")


if __name__ == "__main__":
    main()
