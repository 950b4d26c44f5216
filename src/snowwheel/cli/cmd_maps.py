"""``snowwheel map``, ``snowwheel map-plot``, ``snowwheel map-export`` and ``snowwheel roads``: trafficability maps from gridded snow data (docs/maps.md).

Bad input (a missing variable, wrong units, an unknown machine) is one line and exit code 2 (cli.main).
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

import typer

CLASS_COLOURS = {"go": ("#2e7d32", "go: the machine gets through"),
                 "no-go": ("#c62828", "no-go: immobilized, short of pull or the belly ploughs"),
                 "bad": ("#9e9e9e", "bad cell: input missing or out of range"),
                 "no-snow": ("#fff8e1", "no snow (under 1 cm)"),
                 "failed": ("#ff8f00", "no answer: numerical failure")}


def plot_map(store: Path, var: str, time: str | None, out: Path) -> Path:
    """The map of ``var`` at ``time`` (nearest step) from a map store; classes in words, numbers with their units."""
    import numpy as np
    import xarray as xr
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    from .._files import check_not_input
    from ..errors import InputError
    from ..maps.store import check_store
    from ..maps.export import pick_time
    from ..viz._common import format_of, new_figure, save_figure
    format_of(out)
    check_not_input(out, {"map store": store})
    if not Path(store).is_dir():
        raise InputError("STORE", str(store), "a map store written by snowwheel map (a Zarr folder)")
    check_store(store)                  # every chunk against its checksums, and finished
    try:
        ds = xr.open_zarr(store, consolidated=True)
    except (OSError, ValueError, KeyError) as exc:
        raise InputError("STORE", str(store), f"a map store written by snowwheel map ({exc})") from None
    plottable = [v for v in ds.data_vars if v not in ("reason", "reason_node") and ds[v].dims[-2:] ==
                 ds.verdict.dims[-2:] and set(ds[v].dims) <= set(ds.verdict.dims)]   # an ensemble's go_class too
    if var not in plottable:
        allowed = ", ".join(plottable)
        raise InputError("var", var, f"one of {allowed}")
    da = ds[var]
    da, label = pick_time(da, time)
    ydim, xdim = [d for d in da.dims]
    fig = new_figure(7.0, 5.0)
    ax = fig.add_subplot()
    x, y = ds[xdim].values, ds[ydim].values
    if da.dtype.kind in "USO":          # the verdict: text (UTF-8 bytes in the store, read as text)
        names = list(CLASS_COLOURS)
        codes = np.vectorize(lambda s: names.index(s) if s in names else -1)(da.values)
        cmap = ListedColormap([CLASS_COLOURS[n][0] for n in names])
        ax.pcolormesh(x, y, np.ma.masked_less(codes, 0), cmap=cmap, vmin=-0.5, vmax=len(names) - 0.5,
                      shading="nearest")
        present = [n for n in names if (codes == names.index(n)).any()]
        ax.legend(handles=[Patch(color=CLASS_COLOURS[n][0], label=CLASS_COLOURS[n][1]) for n in present],
                  loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    else:
        pm = ax.pcolormesh(x, y, da.values, shading="nearest", cmap="viridis")
        fig.colorbar(pm, ax=ax, label=f"{var} ({da.attrs.get('units', '-')})")
    ax.set_xlabel(f"{xdim} ({ds[xdim].attrs.get('units', '')})")
    ax.set_ylabel(f"{ydim} ({ds[ydim].attrs.get('units', '')})")
    ax.set_title(f"{ds.attrs.get('machine', '')}: {var} {label}\n{ds.attrs.get('method', '')}", fontsize=9)
    return save_figure(fig, out)


def register(app: typer.Typer) -> None:
    @app.command("map")
    def map_cmd(
        file: Path = typer.Argument(..., help="gridded snow: NetCDF, Zarr or GRIB (cfgrib)"),
        machine: str = typer.Option(..., "--machine", help="built-in machine name or machine TOML file"),
        output: Path = typer.Option(..., "-o", "--output",
                                    help="map store: .zarr, or .nc (NetCDF, converted when done)"),
        passes: int = typer.Option(1, "--passes", help="machine passes over the same ground (the verdict of the "
                                   "last, the rut after all; needs machines.drive(..., passes=))"),
        slope: Optional[str] = typer.Option(None, "--slope", help="terrain slope: a grade (10%, 5 deg) or a NetCDF/"
                                            "Zarr grid with a slope variable in percent or degrees covering the "
                                            "map's cells, or a GeoTIFF (taken uphill; regridded where on other "
                                            "coordinates)"),
        slope_regrid: str = typer.Option("linear", "--slope-regrid", help="a slope raster on other coordinates: "
                                         "linear (bilinear) or nearest"),
        slope_units: Optional[str] = typer.Option(None, "--slope-units", help="units of a slope raster that "
                                                  "carries none: percent or degrees"),
        exact: bool = typer.Option(False, "--exact", help="the full model in every cell instead of the emulator"),
        mapping: Optional[Path] = typer.Option(None, "--mapping", help="TOML [variables] role = name (and [layers] "
                                               "order = top-down/bottom-up, dim = NAME for layered snow)"),
        scheduler: Optional[str] = typer.Option(None, "--scheduler", help="a Dask scheduler, tcp://HOST:8786"),
        workers: Optional[int] = typer.Option(None, "--workers",
                                              help="local Dask workers (0: this process; default: this process "
                                                   "with the emulator, a process pool with --exact)"),
        processes: Optional[int] = typer.Option(None, "--processes",
                                                help="a local process pool of N processes for the emulator's table, "
                                                     "the chunks and the check (or --exact's cells)"),
        resume: bool = typer.Option(False, "--resume", help="continue an interrupted map: only missing chunks"),
        overwrite: bool = typer.Option(False, "--overwrite", help="replace an existing map store"),
        check: Optional[int] = typer.Option(None, "--check", help="cells sampled to measure the emulator's error "
                                            "(default 500; 3,000 bound a 0.1 % share of differing verdicts at 95 %; "
                                            "none with --exact)"),
        chunk_cells: int = typer.Option(2000, "--chunk-cells", help="cells (all times) per chunk"),
        max_solves: Optional[int] = typer.Option(None, "--max-solves", help="most full-model solves of the "
                                                 "emulator's table (default 3000; none with --exact)"),
        table: Optional[Path] = typer.Option(None, "--table", help="reuse the emulator table of another map (its "
                                             "store, or its _snowwheel/emulator.json) of this machine and passes"),
        layers: Optional[str] = typer.Option(None, "--layers", help="a layered grid with the emulator: hybrid (the "
                                             "default: cells whose layers are near their bulk emulated on it, the "
                                             "others the full model on their layers) or bulk (every cell emulated on "
                                             "its bulk); --exact: the full model in every cell"),
        go_if: Optional[str] = typer.Option(None, "--go-if", help="an ensemble grid's go rule over its members: "
                                            "'probability >= P' or 'probability > P', P 0 to 1 (default "
                                            "'probability >= 0.9'; gives go_class)"),
        model: str = typer.Option("model", "--model", hidden=True,
                                  help="'model' or module:function (tests: snowwheel.maps.synthetic:cell)"),
        as_json: bool = typer.Option(False, "--json", help="the summary as JSON"),
    ):
        """Go / no-go of a machine per grid cell and time, with its margins, into a CF Zarr store."""
        from dataclasses import asdict

        from ..maps import run_map
        s = run_map(file, output, machine=machine, passes=passes, exact=exact, mapping=mapping, model=model, slope=slope,
                    slope_regrid=slope_regrid, slope_units=slope_units,
                    scheduler=scheduler, workers=workers, processes=processes, resume=resume, overwrite=overwrite,
                    check_sample=check, chunk_cells=chunk_cells, max_solves=max_solves, table=table,
                    layers_method=layers, go_if=go_if)
        if as_json:
            typer.echo(json.dumps(asdict(s), indent=2))
            return
        typer.echo(f"wrote {s.output}: {s.cells:,} cell-days, " + ", ".join(f"{k} {v:,}" for k, v in s.counts.items()))
        typer.echo(f"chunks {s.chunks} ({s.computed_chunks} computed now); "
                   + ("full model in every cell" if s.exact else f"emulator table of {s.table_solves} model solves"))
        if s.layer_cells is not None:
            typer.echo(f"layered snow ({s.layers_method}): {s.layer_cells['emulated']:,} cell-days emulated on their "
                       f"bulk, {s.layer_cells['exact']:,} solved by the full model on their layers")
        if s.error_check:
            e = s.error_check
            typer.echo(f"emulator error on {e['sampled']} sampled cells: verdict identical in "
                       f"{100 * e['verdict_agreement']:.1f} %, spare drawbar pull within "
                       f"{100 * e['max_spare_error_of_load']:.2f} % of the weight (median "
                       f"{100 * e['median_spare_error_of_load']:.2f} %, {e['spare_compared']} compared); differing "
                       f"verdicts below {100 * e['disagreement_upper_95']:.2g} % at 95 % confidence "
                       f"({'meets' if e['meets_target'] else 'MISSES'} the target 99.9 % / 2 %)"
                       + (f"; {e['exact_in_sample']} of the sample solved by the full model in the map (agree by "
                          "construction)" if e.get("exact_in_sample") else ""))
        if s.members:
            typer.echo(f"ensemble of {s.members} members, rule {s.go_rule!r}: cell-days (members reduced) "
                       + ", ".join(f"{k} {v:,}" for k, v in s.go_counts.items()))
            p = (s.error_check or {}).get("probability_of_go")
            if p:
                typer.echo(f"probability_of_go against the full model on every member of {p['sampled_cell_days']} "
                           f"sampled cell-days ({p['member_solves']} solves): largest |difference| "
                           f"{p['max_abs_error']:.3f}, mean {p['mean_abs_error']:.4f}, identical in "
                           f"{100 * p['share_exact']:.1f} %, go_class the same in {100 * p['go_class_agreement']:.1f} %")
        for note in s.table_notes[:5]:
            typer.echo(f"table note: {note}")

    @app.command("map-plot")
    def map_plot(
        store: Path = typer.Argument(..., help="a map store written by snowwheel map"),
        var: str = typer.Option("verdict", "--var", help="verdict or a number (spare_drawbar_pull_N, ...)"),
        time: Optional[str] = typer.Option(None, "--time", help="date, nearest step (default the first)"),
        output: Path = typer.Option(..., "-o", "--output", help="figure: .png, .svg or .pdf"),
    ):
        """Draw one time of a map store: classes with a legend in words, numbers with their units."""
        p = plot_map(store, var, time, output)
        typer.echo(f"wrote {p}")

    @app.command("map-export")
    def map_export(
        store: Path = typer.Argument(..., help="a map store written by snowwheel map"),
        var: str = typer.Option("verdict_class", "--var", help="verdict_class, reason_class or a number "
                                "(spare_drawbar_pull_N, snow_depth_m, slope_pct, ...)"),
        time: Optional[str] = typer.Option(None, "--time", help="date, nearest step (default the first)"),
        output: Path = typer.Option(..., "-o", "--output", help="Cloud-Optimised GeoTIFF: .tif"),
        as_json: bool = typer.Option(False, "--json", help="what was written, as JSON"),
    ):
        """One variable of a map store at one time as a Cloud-Optimised GeoTIFF (classes: an 8-bit band with its
        flag meanings and a colour table)."""
        from ..maps.export import export_geotiff
        info = export_geotiff(store, var, output, time=time)
        if as_json:
            typer.echo(json.dumps(info, indent=2))
            return
        typer.echo(f"wrote {info['output']}: {info['var']} {info['time']} ({info['dtype']}, {info['crs'] or 'no CRS'}"
                   + (f"; classes {' '.join(info['classes'])}" if info["classes"] else "") + ")")

    @app.command("roads")
    def roads_cmd(
        roads: Path = typer.Argument(..., help="lines: a GeoPackage (.gpkg) or GeoJSON (.geojson) in a stated CRS"),
        store: Path = typer.Option(..., "--map", help="a map store written by snowwheel map"),
        output: Path = typer.Option(..., "-o", "--output", help="the segments with their verdicts: .gpkg or "
                                    ".geojson"),
        segment: float = typer.Option(100.0, "--segment", help="segment length, m"),
        time: Optional[str] = typer.Option(None, "--time", help="date, nearest step (default the first)"),
        lead: Optional[str] = typer.Option(None, "--lead", help="forecast lead of a forecast map, e.g. 24h "
                                           "(nearest; default the first)"),
        dem: Optional[Path] = typer.Option(None, "--dem", help="a GeoTIFF of elevations (m): each segment's "
                                           "own grade along the line"),
        exact: bool = typer.Option(False, "--exact", help="with --dem: the full model on each segment's worst "
                                   "cell at its grade, both ways"),
        as_json: bool = typer.Option(False, "--json", help="the summary as JSON"),
    ):
        """Strip roads on a map: each line cut into segments, each with the verdict of its worst cell, the
        limiting reason and where that cell is; on an ensemble map each segment's probability of go (every
        cell under it go in a member) and the verdict by the map's --go-if rule; with --dem its grade, and with
        --exact the full model at that grade in both directions."""
        from ..maps.roads import road_verdicts
        s = road_verdicts(roads, store, output, segment_length=segment, time=time, lead=lead, dem=dem, exact=exact)
        for w in s["warnings"]:
            typer.echo(f"snowwheel: warning: {w}", err=True)
        if s["segments_with_warnings"]:
            typer.echo(f"snowwheel: warning: {s['segments_with_warnings']} of {s['segments']} segments cross cells "
                       "whose snow lies outside the data of the estimate's relations (their warnings column)",
                       err=True)
        if as_json:
            typer.echo(json.dumps(s, indent=2))
            return
        typer.echo(f"wrote {s['output']}: {s['segments']} segments of {s['segment_length_m']:g} m on {s['roads']} "
                   f"lines ({s['time'] or 'no time'}): " + ", ".join(f"{k} {v / 1000:.2f} km"
                                                                     for k, v in s["length_m"].items())
                   + (f"; {s['members']} members, rule '{s['go_rule']}', probability of go per segment from "
                      f"{s['probability_of_go']['min']:.2f}" if s.get("members") and s["probability_of_go"]["min"]
                      is not None else "")
                   + ("; exact at each segment's grade: " + ", ".join(
                       f"{'against the line' if t else 'along the line'} "
                       + " ".join(f"{k} {v}" for k, v in c.items() if v) for t, c in s["exact"].items())
                      if s.get("exact") else ""))
