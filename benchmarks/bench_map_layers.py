"""The emulator of bulk snow against the layered full model on a layered grid (docs/maps.md, "Input", "Gaps").

    PYTHONPATH=src python benchmarks/bench_map_layers.py [--y 5 --x 4 --days 3 --check 60 --max-solves 400]

Writes a SYNTHETIC Crocus-like layered grid (SNOWDZ, SNOWRHO, SNOWTEMP; four layers top down: 0.05-0.15 m of new
snow of 120-140 kg/m3 over a settled pack of 0.15-0.65 m in three layers of about 220, 300 and 380 kg/m3, all dry),
maps forwarder-8w over it with the emulator (whose table is of bulk snow) and prints the map's classes and the
error check, which solves its sample with the full model on each cell's layered snowpack.
"""
from __future__ import annotations

import argparse
import json
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np


def layered_grid(path, ny: int, nx: int, days: int, seed: int = 3):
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
    a = ap.parse_args(argv)
    warnings.simplefilter("ignore")
    with tempfile.TemporaryDirectory() as tmp:
        grid = Path(tmp) / "layered.nc"
        layered_grid(grid, a.y, a.x, a.days)
        t0 = time.perf_counter()
        s = run_map(grid, Path(tmp) / "em.zarr", machine="forwarder-8w", check_sample=a.check,
                    max_solves=a.max_solves)
        print(f"emulator map of {s.cells} layered cell-days: {time.perf_counter() - t0:.1f} s, table "
              f"{s.table_solves} solves, classes {s.counts}")
        print("error check against the layered full model:", json.dumps(s.error_check, indent=1))


if __name__ == "__main__":
    main()
