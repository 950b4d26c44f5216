"""Slope rasters on other grids, the output's CRS and coordinates, GeoTIFF slopes (docs/maps.md, "Input",
"The store")."""
import json

import numpy as np
import pytest
import xarray as xr

from snowwheel.errors import InputError
from snowwheel.maps import run_map
from snowwheel.maps.variables import read_slope

SYN = "snowwheel.maps.synthetic:cell"


def _plane_pct(lat, lon):
    """A planar slope field, percent: 2 % + 3 % per degree north of 62 N + 1 % per degree east of 25 E."""
    return 2.0 + 3.0 * (lat - 62.0) + 1.0 * (lon - 25.0)


def _raster(lat, lon, values=None, units="percent"):
    la, lo = np.meshgrid(lat, lon, indexing="ij")
    v = _plane_pct(la, lo) if values is None else values
    return xr.Dataset({"slope": (("latitude", "longitude"), v, {"units": units} if units else {})},
                      coords={"latitude": lat, "longitude": lon})


# a raster of another resolution and origin covering the example's 62.0-62.7 N, 25.0-25.4 E, latitude descending
RASTER_LAT = 62.78 - 0.065 * np.arange(14)          # 62.78 down to 61.935
RASTER_LON = 24.97 + 0.045 * np.arange(11)          # 24.97 to 25.42


def test_a_planar_slope_regridded_bilinearly_is_exact(example_nc, tmp_path):
    """Bilinear interpolation reproduces a plane exactly: the regridded grade at every map cell is the plane at the
    cell's own coordinates (to rounding); 'nearest' gives the plane at the nearest raster node."""
    src = xr.open_dataset(example_nc)
    like = src.rsn.isel(time=0)
    _raster(RASTER_LAT, RASTER_LON).to_netcdf(tmp_path / "slope.nc")
    grade, how = read_slope(tmp_path / "slope.nc", like, ["latitude", "longitude"])
    la, lo = np.meshgrid(src.latitude.values, src.longitude.values, indexing="ij")
    np.testing.assert_allclose(grade.values, _plane_pct(la, lo) / 100.0, rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(grade.latitude.values, src.latitude.values)
    assert "bilinear" in how and "latitude 61.935 to 62.78 (14 values)" in how
    near, how = read_slope(tmp_path / "slope.nc", like, ["latitude", "longitude"], regrid="nearest")
    nla = RASTER_LAT[np.abs(src.latitude.values[:, None] - RASTER_LAT[None, :]).argmin(axis=1)]
    nlo = RASTER_LON[np.abs(src.longitude.values[:, None] - RASTER_LON[None, :]).argmin(axis=1)]
    np.testing.assert_allclose(near.values, _plane_pct(*np.meshgrid(nla, nlo, indexing="ij")) / 100.0, rtol=1e-12)
    assert "nearest raster cell" in how
    deg = np.degrees(np.arctan(_plane_pct(*np.meshgrid(RASTER_LAT, RASTER_LON, indexing="ij")) / 100.0))
    _raster(RASTER_LAT, RASTER_LON, deg, units="degrees").to_netcdf(tmp_path / "deg.nc")
    gdeg, _ = read_slope(tmp_path / "deg.nc", like, ["latitude", "longitude"], regrid="nearest")
    np.testing.assert_allclose(gdeg.values, near.values, rtol=1e-12)      # nearest: the node's own angle


def map_on_the_plane(example_nc, tmp_path, slope_file):
    """The synthetic spare pull falls by 1e5 N per unit slope, its verdict does not depend on slope: the map on a
    raster of the plane, regridded, differs from the level map by 1e5 N x the plane at each cell (asserted).
    Returns (the level map, the store's slope provenance)."""
    kw = dict(machine="forwarder-8w", model=SYN, exact=True, workers=0, chunk_cells=40)
    flat = xr.open_zarr(run_map(example_nc, tmp_path / "flat.zarr", **kw).output)
    on = xr.open_zarr(run_map(example_nc, tmp_path / "on.zarr", slope=slope_file, **kw).output)
    la, lo = np.meshgrid(flat.latitude.values, flat.longitude.values, indexing="ij")
    ok = np.isfinite(flat.spare_drawbar_pull_N.values)
    assert ok.sum() > 100 and (flat.verdict.values == on.verdict.values).all()
    np.testing.assert_allclose((flat.spare_drawbar_pull_N - on.spare_drawbar_pull_N).values[ok],
                               np.broadcast_to(1.0e3 * _plane_pct(la, lo), ok.shape)[ok], rtol=1e-9)
    return flat, json.loads(on.attrs["input_variables"])["slope"]


def test_a_regridded_slope_in_the_map_and_its_provenance(example_nc, tmp_path):
    _raster(RASTER_LAT, RASTER_LON).to_netcdf(tmp_path / "slope.nc")
    _flat, prov = map_on_the_plane(example_nc, tmp_path, tmp_path / "slope.nc")
    assert prov.startswith("slope from slope.nc (percent), regridded to the map's cells by bilinear")


def test_a_raster_that_does_not_cover_the_map_is_refused(example_nc, tmp_path):
    src = xr.open_dataset(example_nc)
    like = src.rsn.isel(time=0)
    _raster(RASTER_LAT, RASTER_LON + 0.05).to_netcdf(tmp_path / "east.nc")
    with pytest.raises(InputError) as e:
        read_slope(tmp_path / "east.nc", like, ["latitude", "longitude"])
    assert str(e.value).endswith("a slope raster covering the map's cells (its longitude 25.02 to 25.47 does not "
                                 "cover the map's 25 to 25.4)") and "\n" not in str(e.value)
    _raster(RASTER_LAT, RASTER_LON, units=None).to_netcdf(tmp_path / "nounits.nc")
    with pytest.raises(InputError, match=r"slope.units = '' is invalid"):
        read_slope(tmp_path / "nounits.nc", like, ["latitude", "longitude"])
    g, how = read_slope(tmp_path / "nounits.nc", like, ["latitude", "longitude"], units="percent")
    assert "as given by slope_units" in how and float(g[0, 0]) == pytest.approx(0.02, rel=1e-12)
    with pytest.raises(InputError, match=r"slope_units = 'degrees' is invalid"):
        read_slope(tmp_path / "east.nc", like, ["latitude", "longitude"], units="degrees")
    with pytest.raises(InputError, match=r"slope_regrid = 'cubic' is invalid"):
        read_slope(tmp_path / "east.nc", like, ["latitude", "longitude"], regrid="cubic")


TM35FIN_WKT = ('PROJCS["ETRS89 / TM35FIN(E,N)",GEOGCS["ETRS89",DATUM["European_Terrestrial_Reference_System_1989",'
               'SPHEROID["GRS 1980",6378137,298.257222101,AUTHORITY["EPSG","7019"]],AUTHORITY["EPSG","6258"]],'
               'PRIMEM["Greenwich",0,AUTHORITY["EPSG","8901"]],UNIT["degree",0.0174532925199433,'
               'AUTHORITY["EPSG","9122"]],AUTHORITY["EPSG","4258"]],PROJECTION["Transverse_Mercator"],'
               'PARAMETER["latitude_of_origin",0],PARAMETER["central_meridian",27],PARAMETER["scale_factor",0.9996],'
               'PARAMETER["false_easting",500000],PARAMETER["false_northing",0],UNIT["metre",1,'
               'AUTHORITY["EPSG","9001"]],AXIS["Easting",EAST],AXIS["Northing",NORTH],AUTHORITY["EPSG","3067"]]')


def _projected(path, grid_mapping=True, x=None, y=None):
    """A small snow grid on ETRS-TM35FIN x / y (m): 2 days x 4 x 3 cells of 1 km, water equivalent and density,
    the grid mapping named by both (or none)."""
    x = 400500.0 + 1000.0 * np.arange(3) if x is None else x
    y = 7000500.0 + 1000.0 * np.arange(4) if y is None else y
    gm = {"grid_mapping": "tm35fin"} if grid_mapping else {}
    shape = (2, y.size, x.size)
    swe = {"units": "m", "standard_name": "lwe_thickness_of_surface_snow_amount", **gm}
    ds = xr.Dataset({"sd": (("time", "y", "x"), np.full(shape, 0.075), swe),
                     "rsn": (("time", "y", "x"), np.full(shape, 250.0), {"units": "kg m-3", **gm})},
                    coords={"time": np.array(["2024-01-01", "2024-01-02"], dtype="datetime64[ns]"), "y": y, "x": x})
    if grid_mapping:
        ds["tm35fin"] = xr.DataArray(np.int32(0), attrs={"grid_mapping_name": "transverse_mercator",
                                                         "longitude_of_central_meridian": 27.0,
                                                         "scale_factor_at_central_meridian": 0.9996,
                                                         "false_easting": 500000.0, "crs_wkt": TM35FIN_WKT})
    ds.to_netcdf(path)
    return path


def test_lat_lon_input_gets_a_wgs84_crs_and_cf_coordinates(example_nc, tmp_path):
    """ERA5-Land-like input on latitude/longitude without a grid mapping: the store (Zarr and NetCDF) has a CF
    latitude_longitude grid mapping on WGS 84 that every data variable names, and CF coordinate attributes."""
    from snowwheel.maps.crs import epsg_code
    for out in (tmp_path / "m.zarr", tmp_path / "m.nc"):
        run_map(example_nc, out, machine="forwarder-8w", model=SYN, chunk_cells=20, check_sample=0)
        ds = xr.open_zarr(out) if out.suffix == ".zarr" else xr.open_dataset(out)
        crs = ds["crs"].attrs
        assert crs["grid_mapping_name"] == "latitude_longitude"
        assert crs["semi_major_axis"] == 6378137.0 and crs["inverse_flattening"] == 298.257223563
        assert crs["longitude_of_prime_meridian"] == 0.0
        assert crs["crs_wkt"].endswith('AUTHORITY["EPSG","4326"]]') and epsg_code(crs) == 4326
        assert "WGS 84 datum" in crs["comment"]
        for v in ("verdict", "reason", "spare_drawbar_pull_N", "max_slope_pct", "motion_resistance_N",
                  "rut_depth_m", "clearance_margin_m"):
            assert ds[v].attrs["grid_mapping"] == "crs", v
        assert {k: ds.latitude.attrs[k] for k in ("standard_name", "units", "axis")} == \
            {"standard_name": "latitude", "units": "degrees_north", "axis": "Y"}
        assert {k: ds.longitude.attrs[k] for k in ("standard_name", "units", "axis")} == \
            {"standard_name": "longitude", "units": "degrees_east", "axis": "X"}
        assert ds.time.attrs["standard_name"] == "time" and ds.time.attrs["axis"] == "T"
        assert json.loads(ds.attrs["input_variables"])["crs"].startswith("EPSG:4326, latitude/longitude of the "
                                                                         "input taken on the WGS 84 datum")
        assert ds.cf["latitude"].name == "latitude"          # cf-xarray finds the coordinates by their attributes


def test_a_projected_input_keeps_its_grid_mapping(tmp_path):
    """A grid on ETRS-TM35FIN naming its grid mapping: the store copies it (its WKT's own EPSG code is 3067, not
    the datum's 4258 or the metre's 9001), every data variable names it, x and y get their CF standard names and
    axes and keep having no units where the input gives none; a grid with neither a grid mapping nor lat/lon gets
    no CRS, and says so."""
    from snowwheel.maps.crs import epsg_code
    run_map(_projected(tmp_path / "tm.nc"), tmp_path / "tm.zarr", machine="forwarder-8w", model=SYN,
            check_sample=0)
    ds = xr.open_zarr(tmp_path / "tm.zarr")
    assert ds["tm35fin"].attrs["grid_mapping_name"] == "transverse_mercator" and epsg_code(ds.tm35fin.attrs) == 3067
    assert all(ds[v].attrs["grid_mapping"] == "tm35fin" for v in ("verdict", "reason", "rut_depth_m"))
    assert ds.x.attrs == {"standard_name": "projection_x_coordinate", "axis": "X"}
    assert ds.y.attrs == {"standard_name": "projection_y_coordinate", "axis": "Y"}
    assert json.loads(ds.attrs["input_variables"])["crs"] == \
        "the input's grid mapping 'tm35fin' copied (EPSG:3067)"
    assert set(np.unique(ds.verdict.values)) <= {"go", "no-go"}            # 0.075 m w.e. at 250 kg/m3: 0.3 m
    run_map(_projected(tmp_path / "plain.nc", grid_mapping=False), tmp_path / "plain.zarr", machine="forwarder-8w",
            model=SYN, check_sample=0)
    ds = xr.open_zarr(tmp_path / "plain.zarr")
    assert "crs" not in ds.variables and "grid_mapping" not in ds.verdict.attrs
    assert json.loads(ds.attrs["input_variables"])["crs"].startswith("none: the input names no grid mapping")


def test_a_netcdf_slope_in_another_crs_is_sampled_through_pyproj(tmp_path):
    """A slope raster whose grid mapping names EPSG:3035 on a map in EPSG:3067 is taken to the map's cells
    through pyproj (tests/maps/test_geotiff.py checks the values): these TM35FIN-like coordinates labelled 3035
    lie far from the map in EPSG:3035, so it is refused in one line naming both extents; one naming 3067 (on
    500 m cells covering the map's 1 km cells) is regridded: a plane in x and y, exactly."""
    snow = xr.open_dataset(_projected(tmp_path / "tm.nc"))
    x, y = 400000.0 + 500.0 * np.arange(7), 7000000.0 + 500.0 * np.arange(9)
    plane = 1.0 + 0.002 * (x[None, :] - 400000.0) + 0.001 * (y[:, None] - 7000000.0)          # percent
    for code, wkt in ((3035, TM35FIN_WKT.replace('"3067"', '"3035"')), (3067, TM35FIN_WKT)):
        ds = xr.Dataset({"slope": (("y", "x"), plane, {"units": "percent", "grid_mapping": "gm"}),
                         "gm": ((), 0, {"crs_wkt": wkt})}, coords={"x": x, "y": y})
        ds.to_netcdf(tmp_path / f"s{code}.nc")
    crs = (3067, "grid mapping 'tm35fin': EPSG:3067")
    with pytest.raises(InputError) as e:
        read_slope(tmp_path / "s3035.nc", snow.rsn.isel(time=0), ["y", "x"], crs=crs)
    assert "a slope raster covering the map's cells (its pixel centres span x 400000 to 403000, y 7000000 to " \
           "7004000 in EPSG:3035; the map's cell centres there span x 5075441 to 5078155" in str(e.value)
    g, _ = read_slope(tmp_path / "s3067.nc", snow.rsn.isel(time=0), ["y", "x"], crs=crs)
    want = 1.0 + 0.002 * (snow.x.values[None, :] - 400000.0) + 0.001 * (snow.y.values[:, None] - 7000000.0)
    np.testing.assert_allclose(g.values, want / 100.0, rtol=1e-12)
