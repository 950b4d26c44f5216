"""Sweep throughput and scale: pass-solves per second for 1 and 2 local Dask workers, scaling efficiency,
and (``--million``) a sweep of 10^6 pass-solves with its wall time and peak memory.

    .venv/bin/python benchmarks/bench_sweep.py                       # rates, real model, 1 vs 2 workers
    .venv/bin/python benchmarks/bench_sweep.py --million synthetic   # + 10^6 pass-solves, machinery solver
    .venv/bin/python benchmarks/bench_sweep.py --million model       # + 10^6 pass-solves of the real model

A pass-solve is one (case, pass) of the sweep grid: cases x passes, whether or not the case found an
equilibrium (a case without one stops at its failing pass, so the model does less work there; the
share of such cases is printed). The rate sweep has 3,030 cases (18,180 pass-solves) in chunks of
200 by default; ``--ndepth 21 --chunk 20`` is the earlier, smaller one. Prints measured figures only;
nothing here is a test.
"""
from __future__ import annotations

import argparse
import logging
import os
import sys
import tempfile
import textwrap
import threading
import time
from pathlib import Path

import psutil

from snowwheel.sweeps import load_sweep, run_sweep
from snowwheel.sweeps.compute import solve_chunk
from snowwheel.sweeps.plan import SweepPlan

RATE_SWEEP = """
title = "bench: rates"
passes = 6
chunk_cases = {chunk}
[axes]
snow = ["M1", "M2", "M3", "M4", "M5", "M6"]
depth = {{ start = 0.05, stop = 0.35, num = {ndepth} }}
load = [900.0, 1100.0, 1300.0, 1500.0, 1700.0]
"""

MILLION_SWEEP = """
title = "bench: 10^6 pass-solves"
passes = 10
chunk_cases = {chunk}
[axes]
snow = ["M1", "M2", "M3", "M4", "M5", "M6"]
depth = {{ start = 0.05, stop = 0.39, num = 50 }}
load = {{ start = 800.0, stop = 1750.0, step = 50.0 }}
scale.compressive_strength = {{ start = 0.6, stop = 1.4, step = 0.05 }}
"""


class TreeMemory:
    """Samples the resident memory of this process and all its children (workers) every ``dt`` s."""

    def __init__(self, dt: float = 0.25):
        self.dt, self.samples, self._stop = dt, [], threading.Event()
        self._t = threading.Thread(target=self._run, daemon=True)

    def _rss(self) -> int:
        me = psutil.Process()
        total = me.memory_info().rss
        for c in me.children(recursive=True):
            try:
                total += c.memory_info().rss
            except psutil.Error:
                pass
        return total

    def _run(self):
        t0 = time.perf_counter()
        while not self._stop.is_set():
            self.samples.append((time.perf_counter() - t0, self._rss()))
            self._stop.wait(self.dt)

    def __enter__(self):
        self._t.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._t.join()

    @property
    def peak_mib(self) -> float:
        return max(s[1] for s in self.samples) / 2**20

    def profile(self, n: int = 5) -> list[tuple[float, float]]:
        """(time, MiB) at n evenly spaced moments: flat memory shows as a flat profile."""
        if not self.samples:
            return []
        idx = [round(k * (len(self.samples) - 1) / (n - 1)) for k in range(n)]
        return [(self.samples[i][0], self.samples[i][1] / 2**20) for i in idx]


def in_process_rate(solver: str, sweep: Path, seconds: float = 8.0) -> tuple[float, float]:
    """Pass-solves/s of one core, in this process (no store): the solver's own speed."""
    plan = SweepPlan(load_sweep(sweep))
    solve_chunk(plan.task(0), solver)  # warm (JIT cache load)
    n, errs, t0 = 0, 0, time.perf_counter()
    for cid in range(plan.n_chunks):
        block = solve_chunk(plan.task(cid), solver)
        n += block["error_kind"].size * plan.spec.passes
        errs += int((block["error_kind"] > 0).sum())
        if time.perf_counter() - t0 > seconds:
            break
    dt = time.perf_counter() - t0
    return n / dt, errs / (n / plan.spec.passes)


def cluster_rate(sweep: Path, out: Path, workers: int, solver: str) -> tuple[float, float, object]:
    """Pass-solves/s of a sweep on a warm local Dask cluster of ``workers`` processes (start-up excluded)."""
    from distributed import Client, LocalCluster
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
        warm = out.with_name(out.name + ".warm.zarr")
        client.run(_warm_worker, solver)
        run_sweep(sweep, warm, solver=solver, scheduler=cluster.scheduler_address, overwrite=True, chunk_cases=5)
        t0 = time.perf_counter()
        s = run_sweep(sweep, out, solver=solver, scheduler=cluster.scheduler_address, overwrite=True)
        wall = time.perf_counter() - t0
    return s.pass_solves / wall, wall, s


def _warm_worker(solver: str) -> bool:
    import snowwheel
    from snowwheel.sweeps.compute import resolve_solver
    fn = resolve_solver(solver)
    try:
        fn(snow=snowwheel.snow_types["M1"], tyre=snowwheel.tyres["trelleborg-4.00-8"], load=1300.0, depth=0.1,
           speed=0.42, passes=1)
    except snowwheel.SnowwheelError:
        pass
    return True


def _same(a: Path, b: Path) -> bool:
    import numpy as np

    from snowwheel.sweeps import open_results
    x, y = open_results(a).load(), open_results(b).load()
    return all(np.array_equal(x[v].values, y[v].values, equal_nan=x[v].dtype.kind == "f") for v in x.data_vars)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--solver", default="model", help="model (default) or synthetic")
    ap.add_argument("--ndepth", type=int, default=101, help="depths in the rate sweep (x 30 cases x 6 passes)")
    ap.add_argument("--chunk", type=int, default=200,
                    help="cases per chunk in the rate sweep (near a sweep file's default of 256, and 16 chunks for"
                         " two workers; each chunk costs the client ~50 ms of durable writes, so 20-case chunks"
                         " measure mostly that)")
    ap.add_argument("--million", choices=["none", "synthetic", "model"], default="none")
    ap.add_argument("--million-workers", type=int, default=2)
    ap.add_argument("--million-chunk", type=int, default=2000)
    ap.add_argument("--keep", help="folder to keep the stores in (default: a temporary one)")
    a = ap.parse_args()
    tmp = Path(a.keep or tempfile.mkdtemp(prefix="bench-sweep-"))
    tmp.mkdir(parents=True, exist_ok=True)
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} (shared machines: rates vary)")
    rate_file = tmp / "rates.toml"
    rate_file.write_text(textwrap.dedent(RATE_SWEEP.format(chunk=a.chunk, ndepth=a.ndepth)))
    spec = load_sweep(rate_file)
    print(f"rate sweep: {spec.n_cases} cases x {spec.passes} passes = {spec.n_pass_solves} pass-solves,"
          f" chunks of {a.chunk} cases, solver {a.solver}")
    r0, err_share = in_process_rate(a.solver, rate_file)
    print(f"  in-process, 1 core, no store : {r0:9.1f} pass-solves/s   (cases without equilibrium {err_share:.0%})")
    rates = {}
    for w in (1, 2):
        r, wall, s = cluster_rate(rate_file, tmp / f"rates-{w}.zarr", w, a.solver)
        rates[w] = r
        print(f"  local Dask, {w} worker{'s' if w > 1 else ' '}     : {r:9.1f} pass-solves/s   ({wall:.2f} s,"
              f" errors {s.errors})")
    same = _same(tmp / "rates-1.zarr", tmp / "rates-2.zarr")
    print(f"  1- and 2-worker results identical: {'yes' if same else 'NO (the model is not deterministic across processes)'}")
    eff = rates[2] / (2 * rates[1])
    print(f"  speed-up 2 vs 1 workers       : {rates[2] / rates[1]:9.2f} x   scaling efficiency {eff:.0%}")
    print(f"  batch kernel vs 5000/s/core   : {r0 / 5000:9.1%} of the target (in-process: the model's batch kernel"
          f" on one core)")
    print(f"  sweep per worker vs 5000/s    : {rates[1] / 5000:9.1%} (1 worker: kernel + Dask + durable store writes)")
    if a.million == "none":
        return
    mfile = tmp / "million.toml"
    mfile.write_text(textwrap.dedent(MILLION_SWEEP.format(chunk=a.million_chunk)))
    mspec = load_sweep(mfile)
    out = tmp / "million.zarr"
    print(f"10^6 sweep: {mspec.n_cases} cases x {mspec.passes} passes = {mspec.n_pass_solves:,} pass-solves,"
          f" solver {a.million}, local Dask x {a.million_workers}, chunks of {a.million_chunk} cases")
    with TreeMemory() as mem:
        t0 = time.perf_counter()
        s = run_sweep(mfile, out, solver=a.million, workers=a.million_workers, overwrite=True, progress=sys.stderr.isatty())
        wall = time.perf_counter() - t0
    print(f"  wall time {wall:.1f} s (cluster start included), {s.pass_solves / wall:,.0f} pass-solves/s"
          f" ({s.pass_solves / wall / a.million_workers:,.0f} per worker), {s.chunks_computed} chunks,"
          f" errors {s.errors}, ground cases {s.ground_cases}")
    print(f"  peak memory (this process + workers): {mem.peak_mib:.0f} MiB")
    print("  memory over the run (s, MiB): " + ", ".join(f"({t:.0f}, {m:.0f})" for t, m in mem.profile()))
    size = sum(f.stat().st_size for f in out.rglob("*") if f.is_file())
    print(f"  store size {size / 2**20:.1f} MiB")


if __name__ == "__main__":
    main()
