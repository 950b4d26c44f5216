"""``snowwheel plot …``, ``snowwheel report`` and ``snowwheel serve``: figures, the HTML report, the web page.

``--snow`` and ``--depth`` take one or more values (``--snow M1 M2 M5 M6 --depth 0.10 "15 cm"``);
values are told apart by kind: lengths (a number in m, or with a unit) are depths, everything else a snow
(name or TOML file). ``--load`` and ``--speed`` take a number in SI or a quantity ("1.3 kN", "1.5 km/h").
"""
from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from .._files import check_writable
from ..errors import InputError
from ..units import to_si
from .cmd_model import DEPTH_OPT, LOAD_OPT, SPEED_OPT

MULTI = {"allow_extra_args": True, "ignore_unknown_options": True}


def _length(token: str) -> float | None:
    """``token`` as a depth in m (a number, or a length with its unit), None where it is not one."""
    try:
        return to_si(token, "length", "depth")
    except InputError:
        return None


def _split_extras(extra: list[str], snows: list[str], depths: list[str]) -> tuple[list[str], list[float]]:
    """Spread the extra values after ``--snow X`` / ``--depth Y`` onto snows and depths (SI)."""
    snows = [p for s in snows for p in s.split(",") if p]
    out = [to_si(p, "length", "depth") for d in depths for p in str(d).split(",") if p]
    for tok in extra:
        for part in (p for p in tok.split(",") if p):
            d = _length(part)
            if part.startswith("-") and d is None:
                raise InputError("option", part, "an option of this command (see --help)")
            if d is not None:
                out.append(d)
            else:
                snows.append(part)
    return snows, out


def _out_path(path: Path) -> Path:
    from ..viz._common import format_of
    format_of(path)  # refuse unknown suffixes before any solving
    return check_writable(path, "output")


def register(app: typer.Typer) -> None:
    plot = typer.Typer(name="plot", no_args_is_help=True, help="Figures (PNG, SVG or PDF by the -o suffix).")
    app.add_typer(plot, name="plot")

    @plot.command("contact", context_settings=MULTI)
    def plot_contact(
        snow: str = typer.Option("M1", "--snow", help="built-in snow type or snow TOML file"),
        depth: float = typer.Option(0.15, "--depth", help="initial snow depth, m (or e.g. '15 cm')", **DEPTH_OPT),
        pass_number: int = typer.Option(1, "--pass", help="pass to draw (1 = first)"),
        load: Optional[float] = typer.Option(None, "--load", help="wheel load, N (default: tyre's nominal)",
                                             **LOAD_OPT),
        speed: Optional[float] = typer.Option(None, "--speed", help="speed, m/s (default: tyre's nominal)",
                                              **SPEED_OPT),
        tyre: str = typer.Option("trelleborg-4.00-8", "--tyre", help="built-in tyre or tyre TOML file"),
        angle: Optional[float] = typer.Option(None, "--angle",
                                              help="rotation angle (rad) of the tread cross-section; "
                                                   "default: middle of the compressive sector"),
        output: Path = typer.Option(Path("contact.svg"), "-o", "--output", help="output file (.png .svg .pdf)"),
        ctx: typer.Context = typer.Option(None, hidden=True),
        snowpack: Optional[Path] = typer.Option(None, "--snowpack", help="layered snow cover (a snowpack TOML "
                                                "file) instead of --snow and --depth; the figure colours its layers"),
    ):
        """Side view of the wheel in the snow (contact arc, sectors, rim path, pressure) and the tread section."""
        from ..report.cases import Case
        from ..viz import contact_figure, save_figure
        if ctx is not None and ctx.args:
            raise InputError("argument", " ".join(ctx.args), "one snow and one depth for a contact figure")
        _out_path(output)
        if pass_number < 1:
            raise InputError("pass", pass_number, "an integer ≥ 1")
        if snowpack is not None:
            from ..passes.run import solve_passes
            res = solve_passes(snowpack=snowpack, passes=pass_number, load=load, speed=speed, tyre=tyre)
        else:
            res = Case(snow=snow, depth=depth, passes=pass_number, load=load, speed=speed, tyre=tyre).solve()
        p = save_figure(contact_figure(res, pass_number, section_angle=angle), output)
        typer.echo(str(p))

    @plot.command("passes", context_settings=MULTI)
    def plot_passes(
        ctx: typer.Context,
        snow: List[str] = typer.Option(["M1"], "--snow", help="snow types or files (one or more)"),
        depth: List[str] = typer.Option(["0.15"], "--depth", help="initial snow depths, m or e.g. '15 cm' "
                                        "(one or more)"),
        passes: int = typer.Option(6, "--passes", help="number of passes"),
        load: Optional[float] = typer.Option(None, "--load", help="wheel load, N (or e.g. '1.3 kN')", **LOAD_OPT),
        speed: Optional[float] = typer.Option(None, "--speed", help="speed, m/s", **SPEED_OPT),
        tyre: str = typer.Option("trelleborg-4.00-8", "--tyre", help="built-in tyre or tyre TOML file"),
        output: Path = typer.Option(Path("passes.png"), "-o", "--output", help="output file (.png .svg .pdf)"),
    ):
        """Sinkage, final length of compressed snow, mu_r and slip against pass number (Fig. 11, 13, 15-17)."""
        from ..report.cases import cross_cases
        from ..viz import passes_figure, save_figure
        snows, depths = _split_extras(ctx.args, snow, depth)
        _out_path(output)
        cases = cross_cases(snows, depths, passes=passes, load=load, speed=speed, tyre=tyre)
        results = [c.solve() for c in cases]
        p = save_figure(passes_figure(results), output)
        typer.echo(str(p))

    _register_sensitivity(plot)

    @app.command("report", context_settings=MULTI)
    def report(
        ctx: typer.Context,
        output: Path = typer.Option(Path("report.html"), "-o", "--output", help="HTML file to write"),
        snow: Optional[List[str]] = typer.Option(None, "--snow", help="snow types or files; default: the "
                                                 "dissertation's cases (M1-M6 at 0.15 m, M1 at 0.10, 0.05 m)"),
        depth: Optional[List[str]] = typer.Option(None, "--depth", help="initial snow depths, m or e.g. '15 cm'"),
        scenario: Optional[List[Path]] = typer.Option(None, "--scenario",
                                                      help="scenario file (snowwheel run's TOML); repeat for "
                                                           "more cases"),
        passes: int = typer.Option(6, "--passes", help="number of passes"),
        load: Optional[float] = typer.Option(None, "--load", help="wheel load, N (or e.g. '1.3 kN')", **LOAD_OPT),
        speed: Optional[float] = typer.Option(None, "--speed", help="speed, m/s", **SPEED_OPT),
        tyre: str = typer.Option("trelleborg-4.00-8", "--tyre", help="built-in tyre or tyre TOML file"),
        title: Optional[str] = typer.Option(None, "--title", help="report title"),
    ):
        """One self-contained HTML report: inputs, per-pass tables, figures, validation against the dissertation."""
        from ..report import builtin_cases, cross_cases, load_scenario, solve_for_report, write_report
        check_writable(output, "output")
        snows, depths = _split_extras(ctx.args, snow or [], depth or [])
        if scenario:
            if snows or depths:
                raise InputError("scenario", str(scenario[0]), "either --scenario or --snow/--depth, not both")
            cases = [load_scenario(p) for p in scenario]
            title = title or "snowwheel report: " + ", ".join(c.name or "scenario" for c in cases)
        elif snows or depths:
            cases = cross_cases(snows or ["M1"], depths or [0.15], passes=passes, load=load, speed=speed, tyre=tyre)
        else:
            cases = builtin_cases(passes)
            title = title or "snowwheel: the dissertation's cases (M1-M6 at 0.15 m, M1 at 0.10 and 0.05 m)"
        results, failures = solve_for_report(cases)
        p = write_report(output, results, failures=failures, title=title)
        for case, msg in failures:
            typer.echo(f"snowwheel: warning: {case}: {msg}", err=True)
        typer.echo(str(p))

    @app.command("serve")
    def serve(
        port: int = typer.Option(8000, "--port", min=1, max=65535, help="TCP port"),
        host: str = typer.Option("127.0.0.1", "--host", help="address to listen on (default: loopback only)"),
        solve_timeout: float = typer.Option(30.0, "--solve-timeout", min=0.1, max=600.0,
                                            help="seconds one solve may take"),
        maps: Optional[List[Path]] = typer.Option(None, "--maps", help="a map store (snowwheel map -o X.zarr) or "
                                                  "a folder of them, for the page's Map tab; repeatable"),
        base_layer: Optional[str] = typer.Option(None, "--base-layer", help="an XYZ tile URL with {z}, {x}, {y} "
                                                 "(e.g. https://tile.openstreetmap.org/{z}/{x}/{y}.png) drawn "
                                                 "under latitude/longitude maps where reachable; default none"),
        attribution: str = typer.Option("", "--base-layer-attribution", help="the base layer's attribution, "
                                        "shown beside the map (e.g. '© OpenStreetMap contributors')"),
    ):
        """Start the planner's web page and its JSON API (OpenAPI at /openapi.json)."""
        from ..web.app import check_base_layer
        from ..web.app import serve as run
        from ..web.mapstores import find_stores
        find_stores(maps or ())            # a path that holds no map store: one line, exit 2, before the server
        check_base_layer(base_layer)
        run(host=host, port=port, solve_timeout=solve_timeout, maps=tuple(maps or ()), base_layer=base_layer,
            base_layer_attribution=attribution)


def _register_sensitivity(plot: typer.Typer) -> None:
    """``plot sensitivity`` only where the sensitivity module is installed."""
    try:
        from ..viz import tornado  # noqa: F401  (imports snowwheel.sensitivity)
    except ImportError:
        return
    tornado.register_cli(plot)
