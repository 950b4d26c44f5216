"""GIS-ready map stores (docs/maps.md, "GIS classes" and "GIS export"): integer verdict and reason classes with CF
flags, the inputs and the slope used in the store, and a Cloud-Optimised GeoTIFF read back with rasterio.

The map runs on maps.synthetic (a closed form, not the model) so that the store's machinery is checked in
seconds; the inputs are checked against the example grid's own file (depth = SWE rho_w / rho)."""
import numpy as np
import pytest
import xarray as xr

from snowwheel.cli.main import run as cli
from snowwheel.maps import VERDICTS, classify_input
from snowwheel.maps.classes import CLASS_FILL, REASON_CLASSES, REASON_MEANINGS, flag_attrs, reason_classes, \
    verdict_classes

@pytest.fixture(scope="module")
def store(synthetic_map):
    _d, nc, out = synthetic_map
    return nc, out


def test_reason_classes_of_the_model_s_reason_forms_and_the_bad_cells():
    """The reasons in the forms machines.drive writes them (its f-strings' openings) and every bad-cell text each
    fall in their own class; a verdict none of them fits stays the fill value."""
    verdict = np.array([b"go", b"go", b"no-go", b"no-go", b"no-go", b"failed", b"bad", b"no-snow", b""])
    reason = np.array([b"runs at slip 0.12 with 20 000 N of drawbar pull to spare and 0.4 m of ground clearance",
                       b"no driven axle: it moves when towed with 3 000 N",
                       b"no slip balances: at best (slip 0.5) all wheels together pull 1 N",
                       b"the belly ploughs: axle 2's wheels run 0.7 m below the snow surface",
                       b"axle 1 immobilized: the wheel sinks to its limit, before the driven wheels pull enough",
                       b"failed: not converged", b"bad: snow density missing", b"no-snow: less than 1 cm of snow", b""])
    got = [REASON_MEANINGS[k] if k != CLASS_FILL else None for k in reason_classes(verdict, reason)]
    assert got == ["go_pull_to_spare", "go_towed", "no_go_short_of_pull", "no_go_belly_ploughs", "no_go_immobilized",
                   "failed", "bad_snow_density_missing", "no_snow", None]
    bad = classify_input(np.array([np.nan, 0.3, 0.3, 0.3]), np.array([250.0, np.nan, 950.0, 250.0]),
                         np.array([0.0, 0.0, 0.0, 0.5]))
    codes = reason_classes(np.array(["bad"] * 4), bad)
    assert len(set(codes.tolist())) == 4 and all(REASON_CLASSES[k][2] == t for k, t in zip(codes, bad))
    assert list(verdict_classes(np.array(VERDICTS + ("",)))) == [0, 1, 2, 3, 4, CLASS_FILL]
    for kind in ("verdict", "reason"):
        a = flag_attrs(kind)
        n = len(a["flag_values"])
        assert n == len(a["flag_meanings"].split()) == len(a["flag_texts"].split(" | ")) == len(a["flag_colors"].split())
        assert len(set(a["flag_meanings"].split())) == n          # CF: one word per flag, no repeats


def test_store_holds_integer_classes_and_the_inputs_used(store):
    nc, out = store
    ds = xr.open_zarr(out, mask_and_scale=False)
    vc, rc = ds.verdict_class.values, ds.reason_class.values
    assert vc.dtype == np.uint8 and rc.dtype == np.uint8 and ds.verdict_class.attrs["grid_mapping"] == "crs"
    text = ds.verdict.values.astype(str)
    assert np.array_equal(vc, np.vectorize(VERDICTS.index)(text))       # every cell's class is its verdict's
    assert (rc != CLASS_FILL).all()
    # the classes gathered from the emulator's codes (maps.run.table_classes) are those of each cell's own texts
    assert np.array_equal(rc, reason_classes(ds.verdict.values, ds.reason.values))
    assert np.array_equal(vc, verdict_classes(ds.verdict.values))
    assert set(REASON_CLASSES[k][1] for k in np.unique(rc[text == "bad"])) == {"bad"}
    assert ds.verdict_class.attrs["flag_meanings"] == "go no_go bad no_snow failed"
    assert list(ds.verdict_class.attrs["flag_values"]) == [0, 1, 2, 3, 4]
    g = xr.open_dataset(nc)
    depth = (g.sd * 1000.0 / g.rsn).transpose(*ds.snow_depth_m.dims).values       # d = SWE rho_w / rho
    np.testing.assert_allclose(ds.snow_depth_m.values, depth, rtol=1e-6)
    np.testing.assert_allclose(ds.snow_density_kg_m3.values, g.rsn.transpose(*ds.snow_depth_m.dims).values,
                               rtol=1e-6)
    np.testing.assert_array_equal(ds.slope_pct.values, 10.0)
    assert ds.snow_depth_m.attrs["units"] == "m" and ds.slope_pct.attrs["units"] == "percent"


def test_cog_export_reads_back_with_classes_crs_and_colours(store, tmp_path):
    import rasterio
    _nc, out = store
    tif = tmp_path / "map.tif"
    assert cli(["map-export", str(out), "--var", "verdict_class", "--time", "2024-01-03", "-o", str(tif)]) == 0
    ds = xr.open_zarr(out, mask_and_scale=False)
    want = ds.verdict_class.sel(time="2024-01-03").transpose("latitude", "longitude").values[::-1]   # north up
    with rasterio.open(tif) as r:
        assert r.tags(ns="IMAGE_STRUCTURE")["LAYOUT"] == "COG"
        assert r.dtypes == ("uint8",) and r.crs.to_epsg() == 4326 and r.nodata == CLASS_FILL
        assert r.transform.e < 0 and r.transform.a == pytest.approx(0.1)
        assert r.transform.f == pytest.approx(62.7 + 0.05) and r.transform.c == pytest.approx(25.0 - 0.05)
        np.testing.assert_array_equal(r.read(1), want)
        tags = r.tags(1)
        assert tags["flag_meanings"] == "go no_go bad no_snow failed" and tags["flag_values"] == "0 1 2 3 4"
        assert r.colormap(1)[0] == (0x2e, 0x7d, 0x32, 255) and r.colormap(1)[1] == (0xc6, 0x28, 0x28, 255)
    num = tmp_path / "pull.tif"
    assert cli(["map-export", str(out), "--var", "spare_drawbar_pull_N", "-o", str(num)]) == 0
    with rasterio.open(num) as r:
        a = r.read(1)
        assert r.dtypes == ("float64",) and np.isnan(r.nodata)
        np.testing.assert_array_equal(a, ds.spare_drawbar_pull_N.isel(time=0).values[::-1])


def test_export_of_an_unknown_variable_or_a_non_tiff_path_is_one_line(store, tmp_path, capsys):
    _nc, out = store
    assert cli(["map-export", str(out), "--var", "reason", "-o", str(tmp_path / "a.tif")]) == 2
    assert "var" in capsys.readouterr().err
    assert cli(["map-export", str(out), "-o", str(tmp_path / "a.png")]) == 2
    assert not list(tmp_path.glob("*"))                         # nothing half-written


def test_warning_flags_carry_the_snow_estimate_s_outside_the_data_warnings_per_cell(store):
    """Each solved cell's bits, recomputed here from its stored density and liquid water against the data of the
    dissertation's relations (Tables 4, 6-9: pressure-sinkage and shear 230-491 kg/m3, friction 223-491 kg/m3
    and 1.0-9.8 %wgt, flow 120-470 kg/m3); 0 on bad and no-snow cells; for sampled cells the same warnings as
    estimate_snow gives that snow."""
    import warnings

    from snowwheel import estimate_snow
    from snowwheel.maps.classes import WARNING_FLAGS, warning_texts
    _nc, out = store
    ds = xr.open_zarr(out, mask_and_scale=False)
    flags = ds.warning_flags.values
    rho, theta = ds.snow_density_kg_m3.values, ds.liquid_water.values
    verdict = ds.verdict.values.astype(str)
    solved = np.isin(verdict, ("go", "no-go", "failed"))
    w = theta * 1000.0 / rho
    with np.errstate(invalid="ignore"):
        want = (((rho < 230) | (rho > 491)) * 1 + ((rho < 223) | (rho > 491)) * 2 + ((rho < 120) | (rho > 470)) * 4
                + ((w < 0.010) | (w > 0.098)) * 8)
    assert (flags[solved] == want[solved]).all() and (flags[~solved] == 0).all()
    assert (flags[solved] > 0).any() and list(ds.warning_flags.attrs["flag_masks"]) == [1, 2, 4, 8]
    assert ds.warning_flags.attrs["flag_meanings"].split() == [m for _b, m, _t in WARNING_FLAGS]
    idx = np.argwhere(solved)
    for k in idx[:: max(1, len(idx) // 6)]:
        k = tuple(k)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            snow = estimate_snow(density=float(rho[k]), liquid_water=float(theta[k]), grain_type="RG", warn=False)
        said = snow.provenance["estimate"]["outside_data"]
        assert len(said) == len(warning_texts(flags[k])) == bin(int(flags[k])).count("1"), (said, flags[k])
