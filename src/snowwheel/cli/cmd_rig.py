"""CLI: ``snowwheel rig reduce`` (a mobility-rig run -> passes.csv) and ``snowwheel rig compare`` (the model
beside the measured passes, Tables 14-15)."""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Optional

import typer

from .._files import check_writable
from ..errors import InputError
from ..units import cli_quantity

rig_app = typer.Typer(name="rig", no_args_is_help=True,
                      help="Mobility test rig (3.4-3.7): reduce logged runs to slip, sinkage, s_sf and motion "
                           "resistance per pass; compare them with the model.")

FIG_FORMATS = ("png", "svg")


def _check_figure(path: Optional[Path], name: str) -> None:
    if path is None:
        return
    if path.suffix.lstrip(".").lower() not in FIG_FORMATS:
        raise InputError(name, str(path), "a .png or .svg file")
    check_writable(path, name)


def _pm(v: float, u: float, k: float = 1.0, d: int = 4) -> str:
    return f"{v * k:.{d}g} ± {u * k:.2g}"


@rig_app.command("reduce")
def reduce_cmd(run: Path = typer.Argument(..., help="rig CSV of the run in snow (docs/measurements.md)"),
               bare: Path = typer.Option(..., "--bare", help="rig CSV of the bare-track run on the same track"),
               depth: float = typer.Option(..., "--depth", help="initial snow depth, m or '15 cm'",
                                           parser=cli_quantity("length", "depth"), metavar="DEPTH"),
               geometry: Optional[Path] = typer.Option(None, "--geometry",
                                                       help="rig TOML (default: the dissertation's rig)"),
               cutoff: Optional[str] = typer.Option(None, "--cutoff", help="low-pass cut-off, Hz or '8 Hz' "
                                                    "(default: the geometry's, 10 Hz as 3.7)"),
               output: Optional[Path] = typer.Option(None, "-o", "--output", help="write passes.csv"),
               fmt: str = typer.Option("table", "--format", help="table or json")) -> None:
    """Reduce a run: slip (19-pulse revolutions), s_sf and sinkage (against the bare track), motion resistance
    per wheel (tow-bar angle and track slope corrected), each ± its propagated Table 1 uncertainty."""
    from ..measurements.rig import reduce_rig_run
    if fmt not in ("table", "json"):
        raise InputError("--format", fmt, "table or json")
    if output is not None:
        check_writable(output, "--output")
    red = reduce_rig_run(run, bare=bare, depth=depth, geometry=geometry, cutoff=cutoff, warn=False)
    for w in red.warnings:
        typer.echo(f"snowwheel: warning: {w}", err=True)
    if output is not None:
        red.to_csv(output)
    if fmt == "json":
        d = red.to_dict()
        d["written"] = None if output is None else str(output)
        typer.echo(json.dumps(d, indent=2))
        return
    from rich.console import Console
    from rich.table import Table
    b = red.bare
    t = Table(title=f"{run.name}: {len(red.passes)} passes, initial depth {red.depth:.3g} m (3.4-3.7; ± Table 1 RSS)")
    for c in ("pass", "speed, m/s", "revs", "slip i", "s_sf, mm", "sinkage, mm", "resistance / wheel, N", "mu_r"):
        t.add_column(c, justify="right")
    for p in red.passes:
        t.add_row(str(p.pass_number), f"{p.speed:.3f}", str(p.revolutions), _pm(p.slip, p.slip_uncertainty, d=3),
                  _pm(p.final_length, p.final_length_uncertainty, 1e3, 3), _pm(p.sinkage, p.sinkage_uncertainty, 1e3, 3),
                  _pm(p.motion_resistance, p.motion_resistance_uncertainty, d=4),
                  _pm(p.motion_resistance_coefficient, p.motion_resistance_coefficient_uncertainty, d=3))
    console = Console(width=160)
    console.print(t)
    console.print(f"bare track: slope {_pm(b.slope, b.slope_uncertainty, d=3)}, motion resistance"
                  f" {_pm(b.motion_resistance, b.motion_resistance_uncertainty, d=3)} N per wheel"
                  f" (mu_r {_pm(b.motion_resistance_coefficient, b.motion_resistance_coefficient_uncertainty, d=3)})")
    if output is not None:
        console.print(f"wrote {output}")


@rig_app.command("compare")
def compare_cmd(passes_csv: Path = typer.Argument(..., help="passes.csv written by snowwheel rig reduce"),
                snow: str = typer.Option(..., "--snow", help="built-in snow type (M1-M6) or a snow TOML file"),
                depth: Optional[float] = typer.Option(None, "--depth", help="initial snow depth (default: the "
                                                      "passes.csv's)", parser=cli_quantity("length", "depth"),
                                                      metavar="DEPTH"),
                tyre: str = typer.Option("trelleborg-4.00-8", "--tyre", help="built-in tyre or tyre TOML"),
                load: Optional[float] = typer.Option(None, "--load", help="wheel load (default: the passes.csv's)",
                                                     parser=cli_quantity("force", "load"), metavar="LOAD"),
                speed: Optional[float] = typer.Option(None, "--speed", help="speed (default: the measured mean)",
                                                      parser=cli_quantity("speed", "speed"), metavar="SPEED"),
                figure: Optional[Path] = typer.Option(None, "-o", "--output", help="write the figure (.png, .svg)"),
                fmt: str = typer.Option("table", "--format", help="table or json")) -> None:
    """Solve the model for the measured passes and put it beside them: value, model, model error % (Tables 14-15)."""
    from ..measurements.rig import read_passes_csv
    from ..validation.rig import PERCENT, QUANTITIES, compare_rig
    if fmt not in ("table", "json"):
        raise InputError("--format", fmt, "table or json")
    _check_figure(figure, "--output")
    meta, rows = read_passes_csv(passes_csv)
    cmp = compare_rig(rows, snow=snow, depth=depth, tyre=tyre, load=load, speed=speed, meta=meta)
    if figure is not None:
        from ..viz.rig import comparison_figure, save_figure
        save_figure(comparison_figure(cmp, f"{passes_csv.name} beside the model: {cmp.result.snow.name},"
                                           f" {cmp.depth:.3g} m"), figure)
    if fmt == "json":
        d = cmp.to_dict()
        d["written"] = None if figure is None else str(figure)
        typer.echo(json.dumps(d, indent=2))
        return
    from rich.console import Console
    from rich.table import Table
    t = Table(title=f"{passes_csv.name} beside the model ({cmp.result.snow.name}, depth {cmp.depth:.3g} m):"
                    " model error % = 100 (model - measured) / measured, as Tables 14-15 (slip, s_sf: model - measured)")
    t.add_column("pass", justify="right")
    for q, label, unit, _ in QUANTITIES:
        t.add_column(f"{label}, {unit}\nmeasured | model | {'error %' if q in PERCENT else 'difference'}",
                     justify="right")
    for k in sorted({r.pass_number for r in cmp.rows}):
        cells = []
        for q, _, _, f in QUANTITIES:
            r = next(r for r in cmp.rows if r.pass_number == k and r.quantity == q)
            e = r.error_pct if q in PERCENT else r.difference * f
            model = "-" if not math.isfinite(r.model) else f"{r.model * f:.3g}"
            cmp_ = "-" if not math.isfinite(e) else (f"{e:+.0f}" if q in PERCENT else f"{e:+.2g}")
            cells.append(f"{_pm(r.measured, r.uncertainty, f, 3)} | {model} | {cmp_}")
        t.add_row(str(k), *cells)
    console = Console(width=200)
    console.print(t)
    for n in cmp.notes:
        console.print(f"note: {n}")
    if figure is not None:
        console.print(f"wrote {figure}")


def register(app: typer.Typer) -> None:
    app.add_typer(rig_app, name="rig")
