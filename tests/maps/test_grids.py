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


def test_a_regridded_slope_in_the_map_and_its_provenance(example_nc, tmp_path):
    """The synthetic spare pull falls by 1e5 N per unit slope, its verdict does not depend on slope: the map on the
    regridded plane differs from the level map by 1e5 N x the plane at each cell."""
    _raster(RASTER_LAT, RASTER_LON).to_netcdf(tmp_path / "slope.nc")
    kw = dict(machine="forwarder-8w", model=SYN, exact=True, workers=0, chunk_cells=40)
    flat = xr.open_zarr(run_map(example_nc, tmp_path / "flat.zarr", **kw).output)
    on = xr.open_zarr(run_map(example_nc, tmp_path / "on.zarr", slope=tmp_path / "slope.nc", **kw).output)
    la, lo = np.meshgrid(flat.latitude.values, flat.longitude.values, indexing="ij")
    ok = np.isfinite(flat.spare_drawbar_pull_N.values)
    assert ok.sum() > 100 and (flat.verdict.values == on.verdict.values).all()
    np.testing.assert_allclose((flat.spare_drawbar_pull_N - on.spare_drawbar_pull_N).values[ok],
                               np.broadcast_to(1.0e3 * _plane_pct(la, lo), ok.shape)[ok], rtol=1e-9)
    prov = json.loads(on.attrs["input_variables"])["slope"]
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
