"""CLI: ``snowwheel lab fit`` (raw measurements -> snow file), ``snowwheel lab example``, ``snowwheel fork``."""
from __future__ import annotations

import json
import math
import shutil
from importlib import resources
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console
from rich.table import Table

from .._files import check_folder_writable, check_writable
from ..errors import InputError

lab_app = typer.Typer(name="lab", no_args_is_help=True,
                      help="From raw snow measurements (Snow Fork, scale, plate, shear, friction, flow) to a snow file.")


def _pm(value: float | None, se: float | None, scale: float = 1.0, digits: int = 3) -> str:
    if value is None:
        return "-"
    s = f"{value * scale:.{digits}g}"
    return s + (f" ± {se * scale:.2g}" if se is not None else "")


def _fmt(v: float | None, scale: float = 1.0, digits: int = 4) -> str:
    return "-" if v is None else f"{v * scale:.{digits}g}"


def _table(title: str, columns: tuple[str, ...]) -> Table:
    t = Table(title=title)
    for c in columns:
        t.add_column(c)
    return t


def _check_choice(name: str, value: str, choices: tuple[str, ...]) -> str:
    if value not in choices:
        raise InputError(name, value, "one of " + ", ".join(choices))
    return value


def _print_lab(lab, console: Console) -> None:
    s = lab.snow
    t = _table(f"{s.name}: physical properties (Table 4)", ("property", "value", "from"))
    prov = s.provenance
    t.add_row("density, kg/m3", _fmt(s.density), prov["density"]["from"])
    t.add_row("free water content, %wgt", _fmt(s.water_content, 100.0), prov["water_content"]["from"])
    if "fork" in prov:
        rf = prov["fork"]["density_fork"]
        t.add_row("density (fork, Eq. 69), kg/m3", _pm(rf["mean"], rf["sd"]) + f" (sd, n = {rf['n']})", "fork")
    t.add_row("temperature, °C", _fmt(None if s.temperature is None else s.temperature - 273.15), "snow.toml")
    t.add_row("average grain dimension, mm", _fmt(s.grain_size, 1e3), "snow.toml")
    console.print(t)

    ps = lab.pressure_sinkage
    t = _table("Pressure-sinkage, Eq. 30 (Table 8): estimate ± asymptotic SE",
               ("plate diam., m", "replications", "p_w, kPa", "z_w, m", "RMSE, kPa", "n", "excluded"))
    for pf in ps.plates:
        t.add_row(f"{pf.diameter:g}", str(len(pf.used)), _pm(pf.p_w, pf.fit.se_of("p_w"), 1e-3, 4),
                  _pm(pf.z_w, pf.fit.se_of("z_w"), 1.0, 4), _fmt(pf.fit.rmse, 1e-3), str(pf.fit.n),
                  ", ".join(pf.excluded) or "-")
    console.print(t)
    d = ps.derived
    t = _table("Derived (Eq. 31-37, Eq. 33)", ("k_p1, kPa", "k_p2, kPa/m", "k_z1, m", "k_z2, m²", "rel_r1", "rel_r2"))
    t.add_row(_pm(d["k_p1"], d["k_p1_se"], 1e-3), _pm(d["k_p2"], d["k_p2_se"], 1e-3), _pm(d["k_z1"], d["k_z1_se"]),
              _pm(d["k_z2"], d["k_z2_se"]), _pm(d["rel_r1"], d["rel_r1_se"]), _pm(d["rel_r2"], d["rel_r2_se"]))
    console.print(t)

    sh = lab.shear
    t = _table("Shear, Eq. 73 per normal pressure (Table 9)",
               ("normal pressure, kPa", "replications", "tau_max, kPa", "K_w, mm", "K_r", "RMSE, kPa", "n"))
    for lv in sh.levels:
        f = lv.fit
        t.add_row(f"{lv.normal_pressure / 1e3:g}", str(len(lv.tests)), _pm(f["tau_max"], f.se_of("tau_max"), 1e-3, 4),
                  _pm(f["K_w"], f.se_of("K_w"), 1e3), _pm(f["K_r"], f.se_of("K_r")), _fmt(f.rmse, 1e-3), str(f.n))
    console.print(t)
    t = _table(f"tau_max vs normal pressure (Table 10): chosen {sh.chosen}",
               ("model", "p_n range, kPa", "phi, rad", "a_tau, kPa", "b_tau, kPa", "c_tau, 1/kPa", "RMSE, kPa", "n"))
    bounds = list(sh.model.p_min) + [None]
    for k, pc in enumerate(sh.model.pieces):
        rng = f"{bounds[k] / 1e3:g} .. " + ("" if bounds[k + 1] is None else f"{bounds[k + 1] / 1e3:g}")
        fit = sh.fit if k == len(sh.model.pieces) - 1 else None
        if hasattr(pc, "phi"):
            t.add_row("Eq. 74", rng, _pm(pc.phi, pc.phi_se), _pm(pc.cohesion, pc.cohesion_se, 1e-3) if pc.cohesion else "-",
                      "-", "-", _fmt(fit.rmse if fit else None, 1e-3), str(fit.n) if fit else "-")
        else:
            t.add_row("Eq. 75", rng, "-", "-", _pm(pc.b, pc.b_se, 1e-3), _pm(pc.c, pc.c_se, 1e3),
                      _fmt(fit.rmse if fit else None, 1e-3), str(fit.n) if fit else "-")
    console.print(t)
    console.print(f"[bold]why:[/bold] {sh.reason}")

    t = _table("Rubber-snow friction, Eq. 76 (Table 11)", ("a_mu", "b_mu, 1/Pa", "RMSE", "n", "from"))
    fm = s.friction_model
    if lab.friction is not None:
        fr = lab.friction
        t.add_row(_pm(fr["a_mu"], fr.se_of("a_mu")) + (" (fixed)" if "a_mu" in fr.fixed else ""),
                  _pm(fr["b_mu"], fr.se_of("b_mu")), _fmt(fr.rmse), str(fr.n), "fitted")
    else:
        t.add_row(_fmt(fm.kernel_params()[0]), _fmt(fm.kernel_params()[1]), "-", "-", "general model Eq. 77-78")
    console.print(t)

    t = _table("Flow resistance, Eq. 79 (Table 12)",
               ("a_f, Pa", "b_f, m³/kg", "k_f", "n_f", "RMSE stage 1 / 2, kPa", "n stage 1 / 2", "from"))
    fl = s.flow
    if lab.flow is not None:
        st, dy = lab.flow.static, lab.flow.dynamic
        t.add_row(_pm(fl.a_f, fl.a_f_se), _pm(fl.b_f, fl.b_f_se), _pm(fl.k_f, fl.k_f_se), _pm(fl.n_f, fl.n_f_se),
                  f"{_fmt(st.rmse, 1e-3)} / {_fmt(dy.rmse, 1e-3)}", f"{st.n} / {dy.n}", "two-stage fit (4.2.4)")
    else:
        t.add_row(_fmt(fl.a_f), _fmt(fl.b_f), _fmt(fl.k_f), _fmt(fl.n_f), "-", "-", "Table 12 (default)")
    console.print(t)
    for n in lab.notes:
        if not n.startswith("shear:"):
            console.print(f"note: {n}")


@lab_app.command("fit")
def fit_cmd(folder: Path = typer.Argument(..., help="Lab folder: snow.toml, plate/, shear/ (+ fork, scale, friction, flow)."),
            output: Optional[Path] = typer.Option(None, "-o", "--output", help="Write the fitted snow file (TOML)."),
            plots: Optional[Path] = typer.Option(None, "--plots", help="Write the figures into this folder."),
            plot_format: str = typer.Option("png", "--plot-format", help="png or svg."),
            exclude_outliers: Optional[bool] = typer.Option(None, "--exclude-outliers/--keep-outliers",
                                                            help="Leave out outlying plate replications (3.7)."),
            outlier_limit: Optional[float] = typer.Option(None, "--outlier-limit",
                                                          help="RMS ratio above which a replication is outlying (default 2)."),
            shear_model: Optional[str] = typer.Option(None, "--shear-model", help="auto, coulomb or exponential."),
            fix_a_mu: Optional[bool] = typer.Option(None, "--fix-a-mu/--free-a-mu", help="Hold a_mu at 1 (Table 11)."),
            name: Optional[str] = typer.Option(None, "--name", help="Name of the fitted snow (default: snow.toml's)."),
            fmt: str = typer.Option("table", "--format", help="table or json.")) -> None:
    """Fit every model to a lab folder, print the parameter tables, optionally write the snow file and figures."""
    from ..measurements.fit import fit_folder
    _check_choice("--format", fmt, ("table", "json"))
    _check_choice("--plot-format", plot_format, ("png", "svg"))
    if shear_model is not None:
        _check_choice("--shear-model", shear_model, ("auto", "coulomb", "exponential"))
    if outlier_limit is not None and not (math.isfinite(outlier_limit) and outlier_limit >= 1.0):
        raise InputError("--outlier-limit", outlier_limit, "a number >= 1")
    if output is not None:
        check_writable(output, "--output")
    if plots is not None:
        check_folder_writable(plots, "--plots")
    lab = fit_folder(folder, exclude_outliers=exclude_outliers, outlier_limit=outlier_limit, shear_model=shear_model,
                     fix_a_mu=fix_a_mu, name=name)
    written = []
    if output is not None:
        written.append(lab.snow.to_toml(output))
    if plots is not None:
        from ..viz.lab import save_figures
        written.extend(save_figures(lab, plots, plot_format))
    if fmt == "json":
        typer.echo(json.dumps({"snow": lab.snow.to_dict(), "notes": list(lab.notes),
                               "written": [str(p) for p in written]}, indent=2, default=float))
        return
    console = Console()
    _print_lab(lab, console)
    for p in written:
        console.print(f"wrote {p}")


@lab_app.command("example")
def example_cmd(dest: Path = typer.Argument(..., help="Folder to create with the worked example (M1-like raw data).")) -> None:
    """Copy the worked example lab folder shipped with snowwheel."""
    if dest.exists() and any(dest.iterdir()):
        raise InputError("dest", str(dest), "a new or empty folder")
    src = resources.files("snowwheel.measurements").joinpath("examples/lab")
    with resources.as_file(src) as p:
        shutil.copytree(p, dest, dirs_exist_ok=True)
    typer.echo(f"wrote {dest} (try: snowwheel lab fit {dest} -o {dest}/snow-fitted.toml --plots {dest}/figures)")


@lab_app.command("grains")
def grains_cmd(photos: list[Path] = typer.Argument(..., help="grain photographs (PNG, JPEG, TIFF) on a plain background"),
               scale: Optional[str] = typer.Option(None, "--scale", help="pixels per length, e.g. 1mm=85px"),
               scale_bar: Optional[str] = typer.Option(None, "--scale-bar",
                                                       help="length of the scale bar in each photo, e.g. 5mm"),
               min_area: float = typer.Option(20.0, "--min-area", help="smallest grain area, px"),
               min_solidity: float = typer.Option(0.9, "--min-solidity",
                                                  help="smallest area / convex-hull area of one grain"),
               output: Optional[Path] = typer.Option(None, "-o", "--output", help="write grains.json"),
               csv_out: Optional[Path] = typer.Option(None, "--csv", help="write one row per grain (CSV)"),
               figure: Optional[Path] = typer.Option(None, "--figure", help="write the outlines over the photo (.png)"),
               fmt: str = typer.Option("table", "--format", help="table or json")) -> None:
    """Measure grains automatically (3.3, 5.1): main axis, perpendicular and the two diagonals of each grain."""
    from ..measurements.grains import measure_grains, read_photo
    _check_choice("--format", fmt, ("table", "json"))
    for p, name in ((output, "--output"), (csv_out, "--csv"), (figure, "--figure")):
        if p is not None:
            check_writable(p, name)
    if figure is not None and figure.suffix.lower() not in (".png", ".svg"):
        raise InputError("--figure", str(figure), "a .png or .svg file")
    m = measure_grains(photos, scale=scale, scale_bar=scale_bar, min_area=min_area, min_solidity=min_solidity)
    for w in m.warnings:
        typer.echo(f"snowwheel: warning: {w}", err=True)
    written = []
    if output is not None:
        written.append(m.to_json(output))
    if csv_out is not None:
        written.append(m.to_csv(csv_out))
    if figure is not None:
        from ..viz.rig import grains_figure, save_figure
        first = str(photos[0])
        written.append(save_figure(grains_figure(read_photo(photos[0]), [g for g in m.grains if g.photo == first],
                                                 [r for r in m.rejected if r.photo == first]), figure))
    s = m.summary()
    if fmt == "json":
        d = m.to_dict()
        d["written"] = [str(p) for p in written]
        typer.echo(json.dumps(d, indent=2))
        return
    t = _table(f"{s['n_grains']} grains measured, {s['n_rejected']} rejected "
               f"({', '.join(f'{k} {v}' for k, v in s['rejected_by_reason'].items())}); "
               f"{s['scale_px_per_mm']:.4g} px/mm", ("quantity", "mean", "SD"))
    for key, label, k in (("average_grain_dimension", "average grain dimension, mm (Table 4)", 1e3),
                          ("greatest", "greatest dimension = ICSSG grain size, mm", 1e3),
                          ("smallest", "smallest dimension, mm", 1e3), ("main", "main axis, mm", 1e3),
                          ("perpendicular", "perpendicular, mm", 1e3), ("diagonal_plus", "diagonal +pi/4, mm", 1e3),
                          ("diagonal_minus", "diagonal -pi/4, mm", 1e3)):
        t.add_row(label, _fmt(s[f"{key}_m"], k), _fmt(s[f"{key}_sd_m"], k))
    for key, label, k in (("shape_index", "shape index smallest / greatest", 1.0),
                          ("length_to_width", "length-to-width", 1.0), ("heterogeneity", "heterogeneity, %", 100.0)):
        t.add_row(label, _fmt(s[key], k), _fmt(s[f"{key}_sd"], k))
    console = Console()
    console.print(t)
    for p in written:
        console.print(f"wrote {p}")


def fork_cmd(f: float = typer.Option(..., "--f", help="Resonant frequency in snow, MHz."),
             f_air: float = typer.Option(..., "--f-air", help="Resonant frequency in air, MHz."),
             bandwidth: float = typer.Option(..., "--bandwidth", help="Bandwidth in snow, MHz."),
             bandwidth_air: Optional[float] = typer.Option(None, "--bandwidth-air",
                                                           help="Measured bandwidth in air, MHz (default Eq. 66)."),
             density_scale: Optional[float] = typer.Option(None, "--density-scale",
                                                           help="Snow-scale density for Eq. 70, kg/m3 (as in 3.3)."),
             fmt: str = typer.Option("table", "--format", help="table or json.")) -> None:
    """Evaluate one Snow Fork reading (Eq. 65-70, Eq. 72)."""
    from ..measurements.snowfork import fork_reading
    _check_choice("--format", fmt, ("table", "json"))
    r = fork_reading(f=f, f_air=f_air, bandwidth=bandwidth, density_scale=density_scale,
                     bandwidth_air_measured=bandwidth_air)
    d = r.to_dict()
    if fmt == "json":
        typer.echo(json.dumps(d, indent=2))
        return
    t = Table(title="Snow Fork reading (Eq. 65-70)")
    t.add_column("quantity")
    t.add_column("value", justify="right")
    for label, key, dig in (("eps' (Eq. 65)", "eps_real", 5), ("B_air, MHz (Eq. 66)", "bandwidth_air_MHz", 4),
                            ("eps'' (Eq. 67)", "eps_imag", 4), ("free water, %vol (Eq. 68)", "wetness_vol_pct", 3),
                            ("density rho_f, kg/m3 (Eq. 69)", "density_kg_m3", 4),
                            ("scale-equivalent density, kg/m3 (Eq. 72)", "density_corrected_kg_m3", 4),
                            (f"free water, %wgt (Eq. 70, {r.density_source} density)", "wetness_wgt_pct", 3)):
        t.add_row(label, f"{d[key]:.{dig}g}")
    console = Console()
    console.print(t)
    if r.dry_clipped:
        console.print(f"note: bandwidth {bandwidth:g} MHz <= B_air {r.bandwidth_air:.3g} MHz: eps'' <= 0, read as dry"
                      " snow (wetness 0)")


def register(app: typer.Typer) -> None:
    app.add_typer(lab_app, name="lab")
    app.command("fork")(fork_cmd)
