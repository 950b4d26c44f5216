"""The emulator of bulk snow and the hybrid against the layered full model on a layered grid (docs/maps.md, "Input",
"Gaps").

    PYTHONPATH=src python benchmarks/bench_map_layers.py [--y 5 --x 4 --days 3 --check 60 --max-solves 400
                                                          --uniform 0.5 --layers hybrid bulk]

Writes a SYNTHETIC Crocus-like layered grid (SNOWDZ, SNOWRHO, SNOWTEMP; four layers top down, all dry): in a share
``--uniform`` of the cell-days (drawn at random) all four layers of one density drawn from 200-350 kg/m3 (each
layer +-3 kg/m3, so near its bulk), in the others 0.05-0.15 m of new snow of 120-140 kg/m3 over a settled pack of
0.15-0.65 m in three layers of about 220, 300 and 380 kg/m3; maps forwarder-8w over it with the emulator for each
``--layers`` method in turn (the first builds the table, the others reuse it) and prints the map's classes, how
many cell-days were emulated and solved, the time and the error check, which solves its sample with the full
model on each cell's layered snowpack (the cells a hybrid map solved itself agree by construction).
"""
from __future__ import annotations

import argparse
import json
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np


def layered_grid(path, ny: int, nx: int, days: int, seed: int = 3, uniform: float = 0.0):
    """The synthetic layered grid (module docstring)."""
    import pandas as pd
    import xarray as xr
    rng = np.random.default_rng(seed)
    dz = np.zeros((days, 4, ny, nx))
    rho = np.zeros_like(dz)
    for t in range(days):
        base = 0.15 + 0.5 * rng.random((ny, nx))
        dz[t] = np.stack([0.05 + 0.1 * rng.random((ny, nx)), base * 0.3, base * 0.4, base * 0.3])
        rho[t] = np.stack([np.full((ny, nx), 120.0 + 10 * t), np.full((ny, nx), 220.0), np.full((ny, nx), 300.0),
                           np.full((ny, nx), 380.0)]) + 10 * rng.standard_normal((4, ny, nx))
        same = rng.random((ny, nx)) < uniform
        one = 200.0 + 150.0 * rng.random((ny, nx))
        rho[t][:, same] = (one + 3.0 * rng.standard_normal((4, ny, nx)))[:, same]
    dims = ("time", "snow_layer", "y", "x")
    xr.Dataset({"SNOWDZ": (dims, dz, {"units": "m"}), "SNOWRHO": (dims, rho, {"units": "kg m-3"}),
                "SNOWTEMP": (dims, np.full_like(dz, 265.0), {"units": "K"})},
               coords={"time": pd.date_range("2024-01-01", periods=days), "y": 1000.0 * np.arange(ny),
                       "x": 1000.0 * np.arange(nx)},
               attrs={"title": "SYNTHETIC layered snow (not data)"}).to_netcdf(path)


def main(argv=None) -> None:
    from snowwheel.maps import run_map
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--y", type=int, default=5)
    ap.add_argument("--x", type=int, default=4)
    ap.add_argument("--days", type=int, default=3)
    ap.add_argument("--check", type=int, default=60)
    ap.add_argument("--max-solves", type=int, default=400)
    ap.add_argument("--uniform", type=float, default=0.5, help="share of cell-days of one density throughout")
    ap.add_argument("--layers", nargs="+", default=["hybrid", "bulk"], help="layers methods, in turn")
    a = ap.parse_args(argv)
    warnings.simplefilter("ignore")
    with tempfile.TemporaryDirectory() as tmp:
        grid = Path(tmp) / "layered.nc"
        layered_grid(grid, a.y, a.x, a.days, uniform=a.uniform)
        table = None
        for method in a.layers:
            t0 = time.perf_counter()
            s = run_map(grid, Path(tmp) / f"{method}.zarr", machine="forwarder-8w", check_sample=a.check,
                        max_solves=a.max_solves, layers_method=method, table=table)
            print(f"{method}: map of {s.cells} layered cell-days: {time.perf_counter() - t0:.1f} s (chunks "
                  f"{s.seconds['chunks']:.1f} s, check {s.seconds['check']:.1f} s), table "
                  f"{s.table_solves} solves{' (reused)' if table else ''}, classes {s.counts}, cell-days "
                  f"{s.layer_cells}")
            print("error check against the layered full model:", json.dumps(s.error_check, indent=1))
            table = table or Path(s.output)


if __name__ == "__main__":
    main()
