"""Strip roads on a map (docs/maps.md, "Strip roads"): lines in, per-segment verdicts out, opened with geopandas.

The map is the example grid mapped with maps.synthetic (a closed form) so that it takes seconds; the expected
segment verdicts are computed here from the store and the segment's extent in longitude (a road along a cell row),
not by the module's sampling."""
import math
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from snowwheel.cli.main import run as cli
from snowwheel.maps.classes import WARNING_FLAGS

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples" / "roads"))
SEVERITY = ("no-go", "failed", "bad", "go", "no-snow")


@pytest.fixture(scope="module")
def mapped(synthetic_map):
    import make_roads
    d, _nc, store = synthetic_map
    roads = d / "roads.gpkg"
    make_roads.main(["-o", str(roads)])
    return d, store, roads


def test_segments_carry_the_worst_cell_of_the_map(mapped):
    import geopandas as gpd
    d, store, roads = mapped
    out = d / "roads-verdict.gpkg"
    assert cli(["roads", str(roads), "--map", str(store), "--segment", "2000", "--time", "2024-01-02",
                "-o", str(out)]) == 0
    g = gpd.read_file(out)
    src = gpd.read_file(roads)
    assert g.crs == src.crs and set(g["name"]) == set(src["name"])
    utm = src.estimate_utm_crs()
    for i, length in enumerate(src.to_crs(utm).length):
        segs = g[g["road"] == i]
        assert segs["length_m"].sum() == pytest.approx(length, rel=1e-6)
        parts = src.geometry.iloc[i]
        n_parts = len(parts.geoms) if parts.geom_type == "MultiLineString" else 1
        assert len(segs) >= math.ceil(length / 2000.0) and len(segs) <= math.ceil(length / 2000.0) + n_parts
    # the road along the row 62.3 N: each segment's cells are the row's cells within half a cell of its extent
    ds = xr.open_zarr(store, mask_and_scale=False).sel(time="2024-01-02")
    row = ds.sel(latitude=62.3, method="nearest")
    lon = row.longitude.values
    verdict, spare = row.verdict.values.astype(str), row.spare_drawbar_pull_N.values
    for _, s in g[g["road"] == 0].iterrows():
        x0, x1 = s.geometry.bounds[0], s.geometry.bounds[2]
        under = np.flatnonzero((lon >= x0 - 0.05 - 1e-9) & (lon <= x1 + 0.05 + 1e-9))
        worst = min(under, key=lambda k: (SEVERITY.index(verdict[k]),
                                          spare[k] if np.isfinite(spare[k]) else -np.inf))
        assert s["verdict"] == verdict[worst] and s["cells"] == len(under)
        assert s["worst_cell_x"] == pytest.approx(lon[worst]) and s["worst_cell_y"] == pytest.approx(62.3)
        assert s["reason"] == str(row.reason.values[worst])
        assert s["verdict_class"] == int(row.verdict_class.values[worst])
        # warnings travel: the OR of the flags of the cells under it, and their texts
        flags = int(np.bitwise_or.reduce(row.warning_flags.values[under].astype(int)))
        assert s["warning_flags"] == flags
        assert s["warnings"] == "; ".join(t for b, _m, t in WARNING_FLAGS if flags & b)
    assert (g["verdict"] == "no-go").any() and (g["verdict"] == "go").any()   # the example has both
    assert (g["warning_flags"] > 0).any(), "the example's dry cells carry the liquid-water flag (bit 8)"
    # the map's own warnings (a synthetic input) in the GeoPackage layer's metadata
    import json

    import pyogrio
    meta = json.loads(pyogrio.read_info(out, layer="segments")["layer_metadata"]["warnings"])
    assert any("synthetic" in w for w in meta)


def test_geojson_out_and_bad_input_is_one_line(mapped, capsys):
    import geopandas as gpd
    d, store, roads = mapped
    out = d / "r.geojson"
    assert cli(["roads", str(roads), "--map", str(store), "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert "warning: the input grid is synthetic" in err and "segments cross cells whose snow lies outside" in err
    g = gpd.read_file(out)
    assert (g["length_m"] <= 100.0 + 1e-6).all() and len(g) > 100
    assert cli(["roads", str(roads), "--map", str(store), "--segment", "0", "-o", str(d / "x.gpkg")]) == 2
    assert "segment_length" in capsys.readouterr().err and not (d / "x.gpkg").exists()
    nocrs = d / "nocrs.geojson"
    nocrs.write_text('{"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {}, '
                     '"geometry": {"type": "Point", "coordinates": [25.1, 62.3]}}]}', encoding="utf-8")
    assert cli(["roads", str(nocrs), "--map", str(store), "-o", str(d / "y.gpkg")]) == 2
    assert "lines" in capsys.readouterr().err


@pytest.fixture(scope="module")
def ensemble_mapped(tmp_path_factory):
    """The example grid as a synthetic ensemble forecast (8 x 5 cells, 2 days, 2 leads, 7 members) mapped with
    maps.synthetic on a 10 % slope, and the example roads."""
    import make_era5land_like
    import make_roads

    from snowwheel.maps import run_map
    d = tmp_path_factory.mktemp("ensemble-roads")
    nc = d / "ens.nc"
    make_era5land_like.main(["-o", str(nc), "--lat", "8", "--lon", "5", "--days", "2", "--members", "7",
                             "--steps", "2"])
    store = d / "ens.zarr"
    run_map(nc, store, machine="forwarder-8w", model="snowwheel.maps.synthetic:cell", slope="10%", check_sample=0)
    roads = d / "roads.gpkg"
    make_roads.main(["-o", str(roads)])
    return d, store, roads


def test_on_an_ensemble_map_a_segment_s_probability_is_every_cell_go_in_a_member(ensemble_mapped, capsys):
    """Independent count: for each segment of the road along 62.3 N, the members in which every cell of the row
    within half a cell of the segment is go, over the members whose most severe such cell the model solved."""
    import geopandas as gpd
    d, store, roads = ensemble_mapped
    out = d / "ens-roads.gpkg"
    assert cli(["roads", str(roads), "--map", str(store), "--segment", "2000", "--time", "2024-01-02",
                "--lead", "24h", "-o", str(out)]) == 0
    assert "7 members, rule 'probability >= 0.9'" in capsys.readouterr().out
    g = gpd.read_file(out)
    ds = xr.open_zarr(store, mask_and_scale=False).sel(time="2024-01-02")
    ds = ds.sel(step=np.timedelta64(24, "h"), method="nearest").sel(latitude=62.3, method="nearest")
    lon = ds.longitude.values
    verdict = ds.verdict.transpose("number", "longitude").values.astype(str)     # (members, cells)
    cell_p = ds.probability_of_go.values
    seen_below = 0
    for _, s in g[g["road"] == 0].iterrows():
        x0, x1 = s.geometry.bounds[0], s.geometry.bounds[2]
        under = np.flatnonzero((lon >= x0 - 0.05 - 1e-9) & (lon <= x1 + 0.05 + 1e-9))
        worst_member = [min(verdict[m, under], key=SEVERITY.index) for m in range(verdict.shape[0])]
        solved = [w for w in worst_member if w in ("go", "no-go", "failed")]
        if not solved:
            assert math.isnan(s["probability_of_go"]) and s["members_solved"] == 0
            continue
        p = solved.count("go") / len(solved)
        assert s["probability_of_go"] == pytest.approx(p, abs=1e-12) and s["members_solved"] == len(solved)
        assert s["probability_of_go_standard_error"] == pytest.approx(math.sqrt(p * (1 - p) / len(solved)))
        # never more passable than its worst cell; the verdict by the map's rule
        assert s["probability_of_go"] <= np.nanmin(cell_p[under]) + 1e-12
        assert s["worst_cell_probability_of_go"] == pytest.approx(np.nanmin(cell_p[under]))
        assert s["verdict"] == ("go" if p >= 0.9 else "no-go") and s["go_rule"] == "probability >= 0.9"
        seen_below += s["probability_of_go"] < np.nanmin(cell_p[under]) - 1e-12
        flags = ds.warning_flags.transpose("number", "longitude").values[:, under].astype(int)
        assert s["warning_flags"] == int(np.bitwise_or.reduce(flags[flags != 255], initial=0))
    assert seen_below >= 1, "no segment where members failing in different cells add up (the example has them)"
    assert (g["verdict"] == "go").any() and (g["verdict"] == "no-go").any()


def test_the_lead_is_refused_in_one_line_where_it_cannot_apply(ensemble_mapped, mapped, capsys):
    d, store, roads = ensemble_mapped
    assert cli(["roads", str(roads), "--map", str(store), "--lead", "soon", "-o", str(d / "x.gpkg")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "lead = 'soon' is invalid" in err and not (d / "x.gpkg").exists()
    d2, plain, roads2 = mapped
    assert cli(["roads", str(roads2), "--map", str(plain), "--lead", "24h", "-o", str(d2 / "y.gpkg")]) == 2
    assert "none on a map without forecast leads" in capsys.readouterr().err and not (d2 / "y.gpkg").exists()


@pytest.fixture(scope="module")
def plane_dem(mapped):
    """A DEM in ETRS-TM35FIN (EPSG:3067, the UTM zone 35 projection) over the example: a plane rising 8 m per km
    eastward, 200 m pixels."""
    import rioxarray  # noqa: F401  (the .rio accessor)
    from pyproj import Transformer
    d, _store, _roads = mapped
    t = Transformer.from_crs(4326, 3067, always_xy=True)
    x0, y0 = t.transform(24.9, 61.9)
    x1, y1 = t.transform(25.5, 62.8)
    xs, ys = np.arange(x0, x1, 200.0), np.arange(y1, y0, -200.0)
    z = 100.0 + 0.008 * (xs[None, :] - xs[0]) + 0.0 * ys[:, None]
    path = d / "dem.tif"
    xr.DataArray(z, dims=("y", "x"), coords={"x": xs, "y": ys}).rio.write_crs(3067).rio.to_raster(path)
    return path


def test_a_dem_gives_each_segment_its_grade_and_exact_solves_it_both_ways(mapped, plane_dem, capsys):
    """On the eastward road along 62.3 N over a plane rising 0.8 % eastward every segment's grade is 0.8 % (the
    meridian convergence of TM35FIN at 25.2 E, about 1.6 degrees, takes 0.04 % of it off); the exact columns are
    machines.drive on the worst cell's stored inputs at +grade and -grade, solved again here."""
    import geopandas as gpd

    from snowwheel.machines import resolve_machine
    from snowwheel.maps.cells import CellInput, machine_cell
    d, store, roads = mapped
    out = d / "dem-roads.gpkg"
    assert cli(["roads", str(roads), "--map", str(store), "--segment", "8000", "--time", "2024-01-02",
                "--dem", str(plane_dem), "--exact", "-o", str(out)]) == 0
    assert "exact at each segment's grade" in capsys.readouterr().out
    g = gpd.read_file(out)
    row0 = g[g["road"] == 0]
    assert len(row0) >= 2 and np.allclose(row0["slope_pct"], 0.8, rtol=2e-3), row0["slope_pct"].tolist()
    assert (row0["elevation_end_m"] > row0["elevation_start_m"]).all() and (row0["dem_note"] == "").all()
    ds = xr.open_zarr(store, mask_and_scale=False).sel(time="2024-01-02")
    m = resolve_machine("forwarder-8w")
    for _, s in row0.head(2).iterrows():
        cell = ds.sel(longitude=s["worst_cell_x"], latitude=s["worst_cell_y"])
        ins = dict(depth=float(cell.snow_depth_m), density=float(cell.snow_density_kg_m3),
                   liquid_water=float(cell.liquid_water))
        for tag, sign in (("", 1.0), ("_reverse", -1.0)):
            ref = machine_cell(m, CellInput(**ins, slope=sign * s["slope_pct"] / 100.0))
            assert s[f"exact_verdict{tag}"] == ref["verdict"] and s[f"exact_reason{tag}"] == ref["reason"]
            assert s[f"exact_spare_drawbar_pull_N{tag}"] == pytest.approx(ref["spare_drawbar_pull_N"], rel=1e-9)
    bad_or_none = g[g["verdict"].isin(["bad", "no-snow", "off-map"])]
    assert (bad_or_none["exact_verdict"] == "not-solved").all()


def test_exact_without_a_dem_and_a_dem_in_feet_are_one_line(mapped, capsys):
    import warnings
    d, store, roads = mapped
    assert cli(["roads", str(roads), "--map", str(store), "--exact", "-o", str(d / "e.gpkg")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "exact = True is invalid; allowed: with --dem" in err
    import rioxarray  # noqa: F401
    ft = d / "feet.tif"
    da = xr.DataArray(np.ones((3, 3)), dims=("y", "x"), coords={"x": [0.0, 1.0, 2.0], "y": [2.0, 1.0, 0.0]})
    da.attrs["units"] = "ft"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")      # affine's own deprecation notes while writing the test's file
        da.rio.write_crs(3067).rio.to_raster(ft)
    capsys.readouterr()
    assert cli(["roads", str(roads), "--map", str(store), "--dem", str(ft), "-o", str(d / "f.gpkg")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "dem = " in err and "elevations in metres" in err
    assert cli(["roads", str(roads), "--map", str(store), "--dem", str(roads), "-o", str(d / "g.gpkg")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("snowwheel: error: dem = ")
    assert not any((d / n).exists() for n in ("e.gpkg", "f.gpkg", "g.gpkg"))
