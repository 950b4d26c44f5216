"""A synthetic mobility-rig run generated from the model itself (docs/measurements.md, "Mobility rig").

    python examples/lab/make_rig_run.py -o /tmp/rig      # writes run.csv, bare.csv, truth.csv there
    snowwheel rig reduce /tmp/rig/run.csv --bare /tmp/rig/bare.csv --depth 0.15 -o /tmp/rig/passes.csv
    snowwheel rig compare /tmp/rig/passes.csv --snow M1 -o /tmp/rig/compare.png

The model (M1, 0.15 m, six passes, the Trelleborg 4.00-8 at 1.3 kN and 0.42 m/s) gives each pass's slip, final
length s_sf and motion resistance; snowwheel.measurements.synthetic turns them into the rig's channels with the
lug-frequency oscillation, Table 1's transducer noise and a 3 % track slope (RIG_CASE).
"""
import argparse
from pathlib import Path

import snowwheel as sw
from snowwheel.measurements.synthetic import synthetic_rig_run


def truths(snow: str = "M1", depth: float = 0.15, passes: int = 6) -> list[dict]:
    res = sw.solve_passes(snow=snow, depth=depth, passes=passes)
    return [{"pass": p.pass_number, "slip": p.slip, "final_length": p.final_length,
             "sinkage": p.sinkage if p.pass_number == 1 else depth - p.final_length,
             "motion_resistance": p.motion_resistance} for p in res.passes]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", type=Path, required=True, help="folder to write run.csv, bare.csv, truth.csv")
    ap.add_argument("--seed", type=int, default=27)
    a = ap.parse_args()
    a.output.mkdir(parents=True, exist_ok=True)
    tr = truths()
    run, bare = synthetic_rig_run(a.output, tr, seed=a.seed)
    lines = ["pass,slip,final_length_mm,sinkage_mm,motion_resistance_N"]
    lines += [f"{t['pass']},{t['slip']:.6f},{t['final_length'] * 1e3:.4f},{t['sinkage'] * 1e3:.4f},"
              f"{t['motion_resistance']:.4f}" for t in tr]
    (a.output / "truth.csv").write_text("\n".join(lines) + "\n", encoding="utf-8")
    print(f"wrote {run}, {bare}, {a.output / 'truth.csv'}")


if __name__ == "__main__":
    main()
