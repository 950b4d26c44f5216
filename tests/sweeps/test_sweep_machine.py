"""Machine sweeps: each case is what snowwheel.machines.drive gives it, stored per case with the same chunks,
markers, checksums and resume as the towed sweeps; the go / no-go map draws the stored classes."""
from __future__ import annotations

import functools
import json
import math
import shutil
from importlib import resources

import numpy as np
import pytest
from conftest import assert_same_results, write_sweep

from snowwheel.errors import InputError
from snowwheel.machines import drive
from snowwheel.sweeps import load_sweep, open_results, run_sweep

GRID = """
    title = "machines"
    chunk_cases = 4
    snow = "M1"
    [axes]
    machine = ["light-4x4", "forwarder-8w"]
    depth = ["5 cm", "30 cm", "80 cm"]
    slope = ["0%", "90%"]
    """
# the reason's wording (machines.drive's text) against the class the sweep derives from the result's structure
WORDING = {"go": "runs at slip", "immobilized": "axle 1 ", "belly_ploughs": "belly:",
           "no_slip_balances": ("no slip balances", "stops on the way up", "no braking balance")}


def _cases(ds):
    for i, m in enumerate(ds["machine"].values):
        for j, d in enumerate(ds["depth"].values):
            for k, s in enumerate(ds["slope_pct"].values):
                yield (i, j, k), str(m), float(d), float(s)


@pytest.fixture(scope="module")
def grid(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("machine")
    sweep = write_sweep(tmp, GRID)
    out = tmp / "go.zarr"
    summary = run_sweep(sweep, out, workers=0)
    return sweep, out, summary, open_results(out)


def test_each_case_is_drive(grid):
    _, _, summary, ds = grid
    assert ds.attrs["solver"] == "snowwheel.machines:drive" and "pass" not in ds.dims
    assert ds["slope_pct"].attrs["units"] == "percent" and list(ds["slope_pct"].values) == [0.0, 90.0]
    seen = set()
    for at, m, depth, slope_pct in _cases(ds):
        r = drive(m, snow="M1", depth=depth, slope=slope_pct / 100.0)
        assert str(ds["verdict"].values[at]) == r.verdict
        assert str(ds["reason"].values[at]) == r.reason
        cls = str(ds["reason_class"].values[at])
        assert r.reason.startswith(WORDING[cls]), (m, depth, slope_pct, cls, r.reason)
        seen.add(cls)
        for var, want in (("spare_drawbar_pull_N", r.spare_drawbar_pull), ("max_slope_pct", 100.0 * r.max_slope),
                          ("slip", r.slip), ("motion_resistance_N", r.motion_resistance),
                          ("clearance_margin_m", r.clearance_margin)):
            got = float(ds[var].values[at])
            assert (math.isnan(got) and math.isnan(want)) or got == pytest.approx(want, rel=1e-12), var
        ruts = [a.rut_depth for a in r.axles if math.isfinite(a.rut_depth)]
        rut = float(ds["rut_depth_m"].values[at])
        if cls == "immobilized":
            assert math.isnan(rut)
        else:
            assert rut == pytest.approx(max(ruts), rel=1e-12) and 0.0 < rut <= depth
    # the light-4x4 in 0.30 m of M1 was "the belly ploughs"; with the undercarriage drag in the force balance it
    # goes, ploughing 0.08 m of snow with 662 N of drag (docs/machines.md, "Undercarriage drag")
    assert seen == {"go", "immobilized", "no_slip_balances"}
    assert summary.kind == "machine" and summary.cases == 12 and summary.errors == {}
    assert summary.verdicts["go"] + summary.verdicts["no-go"] == 12
    assert sum(summary.no_go.values()) == summary.verdicts["no-go"]


def test_verdict_flips_with_depth_and_slope(grid):
    ds = grid[3]
    fw = ds.sel(machine="forwarder-8w")
    assert str(fw["verdict"].sel(depth=0.05, slope_pct=0.0).values) == "go"
    assert str(fw["verdict"].sel(depth=0.05, slope_pct=90.0).values) == "no-go"    # steeper: no slip balances
    assert str(fw["reason_class"].sel(depth=0.8, slope_pct=0.0).values) == "immobilized"  # deeper: stuck
    # the steepest slope sits between the go and the no-go slope of the same depth
    assert 0.0 < float(fw["max_slope_pct"].sel(depth=0.05, slope_pct=0.0).values) < 90.0


def test_resume_after_a_failure_matches(grid, tmp_path):
    sweep, ref, _, _ = grid
    out = tmp_path / "part.zarr"

    def stop(cid, info):
        if cid == 1:
            raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt):
        run_sweep(sweep, out, workers=0, on_chunk=stop, max_in_flight=1)
    done = len(list((out / "_snowwheel" / "done").iterdir()))
    assert done == 2
    marker = json.loads((out / "_snowwheel" / "done" / "c000000000.json").read_text())
    assert set(marker["checksums"]) >= {"verdict", "reason_class", "reason", "spare_drawbar_pull_N"}
    s = run_sweep(sweep, out, workers=0, resume=True)
    assert s.chunks_total == 4 and s.chunks_skipped == 2 and s.chunks_computed == 2
    assert_same_results(open_results(ref), open_results(out))


def test_damaged_chunk_is_computed_again(grid, tmp_path):
    sweep, ref, _, _ = grid
    out = tmp_path / "copy.zarr"
    shutil.copytree(ref, out)
    chunk = next(p for p in (out / "verdict").iterdir() if not p.name.startswith("."))
    chunk.write_bytes(b"\0" * chunk.stat().st_size)
    s = run_sweep(sweep, out, workers=0, resume=True)
    assert s.chunks_repaired == 1 and s.chunks_computed == 1
    assert_same_results(open_results(ref), open_results(out))


def _crashing_drive(machine, *, crash_depth, **kw):
    if kw["depth"] == crash_depth:
        raise ZeroDivisionError("injected")
    return drive(machine, **kw)


def test_crash_is_its_own_class(tmp_path):
    sweep = write_sweep(tmp_path, """
        machine = "forwarder-8w"
        snow = "M1"
        [axes]
        depth = ["5 cm", "80 cm"]
        """)
    out = tmp_path / "c.nc"
    s = run_sweep(sweep, out, workers=0, solver=functools.partial(_crashing_drive, crash_depth=0.05))
    assert s.errors == {"crashed": 1} and s.crashes[0]["error"] == "ZeroDivisionError: injected"
    ds = open_results(out)   # a NetCDF result: the reason text survives the conversion
    assert list(ds["error_kind"].values) == ["crashed", "none"]
    assert list(ds["reason_class"].values) == ["failed", "immobilized"]
    assert list(ds["verdict"].values) == ["", "no-go"]
    assert str(ds["reason"].values[0]) == "crashed: ZeroDivisionError: injected"
    assert str(ds["reason"].values[1]).startswith("axle 1 sinks to the axle")


def test_machine_file_relative_to_the_sweep(tmp_path):
    text = resources.files("snowwheel.machines").joinpath("data", "light-4x4.toml").read_text(encoding="utf-8")
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "car.toml").write_text(text, encoding="utf-8")
    sweep = write_sweep(tmp_path, """
        machine = "mine/car.toml"
        snow = "M1"
        depth = 0.05
        [axes]
        slope = { start = "0%", stop = "100%", num = 2 }
        """)
    spec = load_sweep(sweep)
    ident = spec.identity()
    s = run_sweep(spec, tmp_path / "r.zarr", workers=0)
    ds = open_results(tmp_path / "r.zarr")
    want = drive("light-4x4", snow="M1", depth=0.05)
    steep = drive("light-4x4", snow="M1", depth=0.05, slope="100%")
    assert want.verdict == "go" and steep.verdict == "no-go"
    assert s.verdicts == {"go": 1, "no-go": 1}
    assert float(ds["spare_drawbar_pull_N"].values[0]) == pytest.approx(want.spare_drawbar_pull, rel=1e-12)
    (tmp_path / "mine" / "car.toml").write_text(text.replace('mass = ', 'mass = "0.5 kg" #', 1), encoding="utf-8")
    with pytest.raises(InputError, match="machine"):
        load_sweep(sweep)   # the edited file is refused before any work, field by field
    (tmp_path / "mine" / "car.toml").write_text(text + "\n# edited\n", encoding="utf-8")
    assert load_sweep(sweep).identity() != ident   # another machine file is another sweep for --resume


def test_slope_units_and_ranges(tmp_path):
    sweep = write_sweep(tmp_path, """
        machine = "light-4x4"
        snow = "M1"
        depth = 0.05
        drawbar_load = "0 kN"
        [axes]
        slope = ["10%", "5 deg", 0.2, "-10%"]
        """)
    (ax,) = load_sweep(sweep).axes
    assert ax.values == pytest.approx((0.10, math.tan(math.radians(5.0)), 0.2, -0.10), rel=1e-15)
    sweep = write_sweep(tmp_path, """
        machine = "light-4x4"
        snow = "M1"
        depth = 0.05
        [axes]
        slope = { start = "0%", stop = "30%", step = "10%" }
        """)
    assert load_sweep(sweep).axes[0].values == pytest.approx((0.0, 0.1, 0.2, 0.3), abs=1e-15)


@pytest.mark.parametrize("body, field", [
    ('machine = "light-4x4"\nsnow = "M1"\ndepth = 0.1\ntyre = "trelleborg-4.00-8"', "tyre"),
    ('machine = "light-4x4"\nsnow = "M1"\ndepth = 0.1\nload = 1000.0', "load"),
    ('machine = "light-4x4"\nsnow = "M1"\ndepth = 0.1\npasses = 3', "passes"),
    ('machine = "light-4x4"\nsnowpack = "p.toml"', "snowpack"),
    ('machine = "no-such-machine"\nsnow = "M1"\ndepth = 0.1', "machine"),
    ('machine = "light-4x4"\nsnow = "M1"\ndepth = 0.1\nslope = "10 furlongs"', "slope"),
    ('machine = "light-4x4"\nsnow = "M1"\ndepth = 0.1\nslope = "120%"', "slope"),
    ('machine = "light-4x4"\nsnow = "M1"\ndepth = 0.1\ndrawbar_load = -5.0', "drawbar_load"),
    ('machine = "light-4x4"\nsnow = "M1"\ndepth = 0.1\n[axes]\nslope = { start = "0%", stop = "x", num = 2 }',
     "axes.slope.stop"),
    ('snow = "M1"\ndepth = 0.1\nslope = "10%"', "slope"),
    ('snow = "M1"\ndepth = 0.1\ndrawbar_load = 100.0', "drawbar_load"),
])
def test_bad_machine_sweeps_named(tmp_path, body, field):
    with pytest.raises(InputError) as exc:
        load_sweep(write_sweep(tmp_path, body))
    assert exc.value.field == field


def test_go_map_classes_match_the_store(grid, tmp_path):
    from matplotlib.collections import QuadMesh
    from matplotlib.colors import to_rgba

    from snowwheel.sweeps.plots import GO_CLASSES, go_no_go_figure, plot_go_no_go
    ds = grid[3]
    fig = go_no_go_figure(ds, x="depth", y="slope_pct", facet="machine")
    panels = [ax for ax in fig.axes if any(isinstance(c, QuadMesh) for c in ax.collections)]
    assert [ax.get_title() for ax in panels] == ["machine light-4x4", "machine forwarder-8w"]
    code = {name: i for i, name in enumerate(("", "go", "immobilized", "belly_ploughs", "no_slip_balances",
                                              "failed"))}
    for c, ax in enumerate(panels):
        mesh = next(m for m in ax.collections if isinstance(m, QuadMesh))
        colours = mesh.to_rgba(np.asarray(mesh.get_array()).reshape(2, 3))   # slope x depth cells
        stored = ds["reason_class"].isel(machine=c).transpose("slope_pct", "depth").values
        for (k, j), cls in np.ndenumerate(stored):
            assert tuple(colours[k, j]) == pytest.approx(to_rgba(GO_CLASSES[code[str(cls)]][1])), (c, k, j, cls)
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert legend == ["go", "no-go: immobilized", "no-go: no slip balances"]
    png = plot_go_no_go(grid[1], tmp_path / "go.png", facet="machine")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000


def test_cli_machine_sweep_and_map(grid, tmp_path, capsys):
    from snowwheel.cli.main import main
    sweep = grid[0]
    out, fig = tmp_path / "cli.zarr", tmp_path / "cli.png"
    main(["sweep", str(sweep), "-o", str(out), "--workers", "0", "--json"])
    d = json.loads(capsys.readouterr().out)
    assert d["kind"] == "machine" and d["verdicts"] == grid[2].verdicts and d["no_go"] == grid[2].no_go
    main(["sweep-plot", str(out), "-o", str(fig), "--facet", "machine"])
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(SystemExit) as exc:
        main(["sweep-plot", str(out), "-o", str(fig), "--pass", "1"])
    assert exc.value.code == 2 and "--pass" in capsys.readouterr().err


def test_explicit_cases_with_a_machine_column(tmp_path):
    (tmp_path / "cases.csv").write_text("machine,depth,slope\nforwarder-8w,0.8,10%\nlight-4x4,0.05,5 deg\n",
                                        encoding="utf-8")
    sweep = write_sweep(tmp_path, 'snow = "M1"\ncases = "cases.csv"\n')
    run_sweep(sweep, tmp_path / "c.zarr", workers=0)
    ds = open_results(tmp_path / "c.zarr")
    assert list(ds["machine"].values) == ["forwarder-8w", "light-4x4"]
    assert ds["slope_pct"].values == pytest.approx([10.0, 100.0 * math.tan(math.radians(5.0))], rel=1e-12)
    assert list(ds["reason_class"].values) == ["immobilized", "go"]
    want = drive("light-4x4", snow="M1", depth=0.05, slope="5 deg")
    assert float(ds["spare_drawbar_pull_N"].values[1]) == pytest.approx(want.spare_drawbar_pull, rel=1e-12)


def test_snowpack_axis(tmp_path):
    """A machine sweep over snowpack files: each case drive(snowpack=that file)."""
    (tmp_path / "thin.toml").write_text('[[layer]]\nthickness = "3 cm"\nsnow = "M1"\n[[layer]]\nthickness = "2 cm"\n'
                                        'snow = "M4"\n', encoding="utf-8")
    (tmp_path / "deep.toml").write_text('[[layer]]\nthickness = "40 cm"\nsnow = "M1"\n[[layer]]\n'
                                        'thickness = "40 cm"\nsnow = "M4"\n', encoding="utf-8")
    sweep = write_sweep(tmp_path, 'machine = "forwarder-8w"\n[axes]\nsnowpack = ["thin.toml", "deep.toml"]\n')
    run_sweep(sweep, tmp_path / "p.zarr", workers=0)
    ds = open_results(tmp_path / "p.zarr")
    for i, name in enumerate(("thin.toml", "deep.toml")):
        want = drive("forwarder-8w", snowpack=tmp_path / name)
        assert str(ds["verdict"].values[i]) == want.verdict and str(ds["reason"].values[i]) == want.reason
        got = float(ds["spare_drawbar_pull_N"].values[i])
        assert (math.isnan(got) and math.isnan(want.spare_drawbar_pull)) or got == pytest.approx(
            want.spare_drawbar_pull, rel=1e-12)
