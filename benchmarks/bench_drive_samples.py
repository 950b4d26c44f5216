"""Benchmark of the probability of go, ``snowwheel.machines.drive_samples`` (docs/machines.md, "Probability of go").

    PYTHONPATH=src python benchmarks/bench_drive_samples.py              # 256 draws, minutes on one core
    PYTHONPATH=src python benchmarks/bench_drive_samples.py --samples 64 --compare 256

One case: the built-in forwarder-8w in 0.62 m of an estimated snow (250 kg/m3, dry, rounded grains;
snowwheel.estimate_snow), where most draws go (P(go) about 0.98), each with its steepest-slope search: the
costly case. Prints the CPU and wall time of the draws in this process (one core; the Numba kernels compiled beforehand by a warm-up call, not counted), the time per draw, the
probability of go with its standard error and the quantiles; with --compare M a second run of M draws (another
seed) and whether each of its medians lies within the first run's stated 95 % interval.
"""
from __future__ import annotations

import argparse
import json
import time
import warnings


def main(argv=None) -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=256)
    ap.add_argument("--compare", type=int, default=0)
    ap.add_argument("--depth", type=float, default=0.62)
    ap.add_argument("--json", default=None, help="write the answers here")
    a = ap.parse_args(argv)
    warnings.simplefilter("ignore")
    from snowwheel.machines import drive, drive_samples
    from snowwheel.snowpack import estimate_snow
    snow = estimate_snow(density=250.0, liquid_water=0.0, grain_type="RG", warn=False, name="estimated 250 kg/m3")
    t = time.perf_counter()
    drive("forwarder-8w", snow=snow, depth=a.depth)
    print(f"warm-up (compile or cache load): {time.perf_counter() - t:.1f} s")
    out = {}
    for label, n, seed in (("run", a.samples, 0), ("compare", a.compare, 1)):
        if not n:
            continue
        c0, w0 = time.process_time(), time.perf_counter()
        r = drive_samples("forwarder-8w", snow=snow, depth=a.depth, samples=n, seed=seed)
        cpu, wall = time.process_time() - c0, time.perf_counter() - w0
        d = r.to_dict()
        out[label] = {**d, "cpu_s": cpu, "wall_s": wall}
        print(f"{label}: {n} draws: CPU {cpu:.1f} s, wall {wall:.1f} s ({1e3 * cpu / n:.0f} ms CPU a draw); "
              f"P(go) = {d['probability_of_go']:.3f} +- {d['probability_of_go_se']:.3f} "
              f"({d['answered']} answered, {d['redraws']} redraws)")
        for k, q in d["quantiles"].items():
            print(f"  {k}: n {q['n']}, p05 {q['p05']}, p50 {q['p50']} (95 % {q['p50_ci95']}), p95 {q['p95']}")
        print("  drivers (spare pull): " + ", ".join(f"{x['input']} {x['spare_drawbar_pull_N']:+.2f}"
                                                  for x in d["drivers"][:4] if x["spare_drawbar_pull_N"] is not None))
    if "compare" in out:
        for k, q in out["compare"]["quantiles"].items():
            lo, hi = out["run"]["quantiles"][k]["p50_ci95"]
            v = q["p50"]
            ok = None if v is None or lo is None else lo <= v <= hi
            print(f"median of {k} of the {a.compare}-draw run {v} within the {a.samples}-draw run's interval "
                  f"[{lo}, {hi}]: {ok}")
    if a.json:
        with open(a.json, "w", encoding="utf-8") as fh:
            json.dump(out, fh, indent=1)


if __name__ == "__main__":
    main()
