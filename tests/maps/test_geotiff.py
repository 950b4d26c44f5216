"""The GeoTIFF slope reader (maps.geotiff, through rioxarray / rasterio) on files written here byte by byte (struct,
zlib) and by Pillow's libtiff (LZW, Deflate, the predictors), and a GeoTIFF slope in a map (docs/maps.md,
"Input")."""
import json
import math
import struct
import zlib

import numpy as np
import pytest
import xarray as xr

from snowwheel.errors import InputError
from snowwheel.maps.geotiff import read_geotiff
from snowwheel.maps.variables import read_slope
from test_grids import _plane_pct, _projected, map_on_the_plane

SYN = "snowwheel.maps.synthetic:cell"
# x0, y0 and the pixel size are exact in binary, so the pixel centres are exact too
X0, Y0, STEP = 24.875, 62.875, 0.0625


def geokeys(model=2, epsg=4326, raster=1, extra=()):
    """A GeoKeyDirectory: GTModelType, GTRasterType, the Geographic or Projected CS type."""
    keys = [(1024, 0, 1, model), (1025, 0, 1, raster), (2048 if model == 2 else 3072, 0, 1, epsg), *extra]
    return [1, 1, 0, len(keys)] + [v for k in sorted(keys) for v in k]


def write_tiff(path, arr, *, compression=1, tile=None, rows_per_strip=None, bo="<", big=False, predictor=1,
               scale=(STEP, STEP), tie=(X0, Y0), keys=None, nodata=None, units=None, tags=()):
    """A baseline (Geo)TIFF of one band, written with struct: strips or tiles, uncompressed or Deflate, predictor
    1 or 2 (horizontal differencing of integers), classic or BigTIFF, either byte order."""
    arr = np.asarray(arr)
    h, w = arr.shape
    dt = arr.dtype.newbyteorder(bo)
    if tile:
        bw, bh = tile
        blocks = []
        for r in range(0, h, bh):
            for c in range(0, w, bw):
                b = np.zeros((bh, bw), arr.dtype)
                part = arr[r:r + bh, c:c + bw]
                b[:part.shape[0], :part.shape[1]] = part
                blocks.append(b)
    else:
        bh = rows_per_strip or h
        blocks = [arr[r:r + bh] for r in range(0, h, bh)]
    raws = []
    for b in blocks:
        if predictor == 2:
            b = b.copy()
            b[:, 1:] = b[:, 1:] - b[:, :-1]          # wraps in the integer type, as the predictor does
        raw = b.astype(dt).tobytes()
        raws.append(zlib.compress(raw) if compression == 8 else raw)
    head = 16 if big else 8
    data = bytearray(head)
    offsets = []
    for raw in raws:
        offsets.append(len(data))
        data += raw
    fmt = {"u": 1, "i": 2, "f": 3}[arr.dtype.kind]
    off_type = 16 if big else 4
    entries = {256: (4, [w]), 257: (4, [h]), 258: (3, [arr.dtype.itemsize * 8]), 259: (3, [compression]),
               262: (3, [1]), 277: (3, [1]), 339: (3, [fmt])}
    if predictor != 1:
        entries[317] = (3, [predictor])
    if tile:
        entries.update({322: (3, [tile[0]]), 323: (3, [tile[1]]), 324: (off_type, offsets),
                        325: (off_type, [len(r) for r in raws])})
    else:
        entries.update({273: (off_type, offsets), 278: (4, [bh]), 279: (off_type, [len(r) for r in raws])})
    if scale is not None:
        entries[33550] = (12, [scale[0], scale[1], 0.0])
        entries[33922] = (12, [0.0, 0.0, 0.0, tie[0], tie[1], 0.0])
    entries[34735] = (3, geokeys() if keys is None else keys)
    if nodata is not None:
        entries[42113] = (2, nodata)
    if units is not None:
        entries[42112] = (2, f'<GDALMetadata><Item name="UNITTYPE" sample="0" role="unittype">{units}</Item>'
                             '</GDALMetadata>')
    entries.update(dict(tags))
    codes = {1: "B", 2: "s", 3: "H", 4: "I", 12: "d", 16: "Q"}
    while len(data) % 2:
        data += b"\0"
    ifd = len(data)
    n = len(entries)
    size, inline = (20, 8) if big else (12, 4)
    extra_at = ifd + (8 if big else 2) + n * size + (8 if big else 4)
    table, extra = bytearray(struct.pack(bo + ("Q" if big else "H"), n)), bytearray()
    for tag in sorted(entries):
        typ, vals = entries[tag]
        payload = (vals.encode("latin-1") + b"\0") if typ == 2 else struct.pack(bo + codes[typ] * len(vals), *vals)
        count = len(payload) if typ == 2 else len(vals)
        table += struct.pack(bo + ("HHQ" if big else "HHI"), tag, typ, count)
        if len(payload) <= inline:
            table += payload.ljust(inline, b"\0")
        else:
            table += struct.pack(bo + ("Q" if big else "I"), extra_at + len(extra))
            extra += payload + (b"\0" if len(payload) % 2 else b"")
    table += b"\0" * (8 if big else 4)                  # no next directory
    data += table + extra
    mark = b"II" if bo == "<" else b"MM"
    data[:head] = mark + (struct.pack(bo + "HHHQ", 43, 8, 0, ifd) if big else struct.pack(bo + "HI", 42, ifd))
    path.write_bytes(bytes(data))
    return path


RNG = np.random.default_rng(7)
CASES = [  # dtype, compression, layout, byte order, BigTIFF, predictor
    ("float32", 1, {"rows_per_strip": 3}, "<", False, 1),
    ("float64", 8, {"tile": (16, 16)}, ">", False, 1),
    ("int16", 8, {"rows_per_strip": 4}, "<", False, 2),
    ("uint8", 1, {"tile": (16, 32)}, "<", True, 1),
    ("int32", 8, {"tile": (32, 16)}, ">", True, 2),
    ("uint16", 8, {}, ">", False, 2),
]


@pytest.mark.parametrize("dtype,compression,layout,bo,big,predictor", CASES)
def test_written_tiffs_read_back_exactly(tmp_path, dtype, compression, layout, bo, big, predictor):
    """Every value, and the pixel-centre coordinates x0 + (i + 1/2) step, y0 - (j + 1/2) step
    (PixelIsArea), exactly; a 37 x 21 band so that tiles and strips end part-way."""
    if np.dtype(dtype).kind == "f":
        arr = RNG.normal(5.0, 3.0, (37, 21)).astype(dtype)
    else:
        info = np.iinfo(dtype)
        arr = RNG.integers(info.min, info.max, (37, 21), endpoint=True).astype(dtype)
    p = write_tiff(tmp_path / "a.tif", arr, compression=compression, bo=bo, big=big, predictor=predictor, **layout)
    g = read_geotiff(p)
    np.testing.assert_array_equal(g.values, arr.astype(float))
    np.testing.assert_array_equal(g.x, X0 + STEP * (np.arange(21) + 0.5))
    np.testing.assert_array_equal(g.y, Y0 - STEP * (np.arange(37) + 0.5))
    assert g.epsg == 4326 and g.geographic and g.units == "" and g.nodata is None


def test_pixel_is_point_nodata_units_and_a_projected_crs(tmp_path):
    arr = np.arange(12, dtype="float32").reshape(3, 4)
    arr[1, 2] = -9999.0
    p = write_tiff(tmp_path / "p.tif", arr, scale=(1000.0, 1000.0), tie=(400000.0, 7004000.0),
                   keys=geokeys(model=1, epsg=3067, raster=2, extra=[(3076, 0, 1, 9001)]), nodata="-9999",
                   units="percent")
    g = read_geotiff(p)
    np.testing.assert_array_equal(g.x, [400000.0, 401000.0, 402000.0, 403000.0])     # PixelIsPoint: no half
    np.testing.assert_array_equal(g.y, [7004000.0, 7003000.0, 7002000.0])
    assert (g.epsg, g.geographic, g.units, g.nodata, g.linear_units) == (3067, False, "percent", -9999.0, "metre")
    assert np.isnan(g.values[1, 2]) and np.isfinite(g.values).sum() == 11 and g.values[2, 3] == 11.0
    packed = np.array([[0, 100], [-32768, 2000]], dtype="int16")        # GDAL's scale and offset: 1 + 0.01 x
    meta = ('<GDALMetadata><Item name="SCALE" sample="0" role="scale">0.01</Item><Item name="OFFSET" sample="0" '
            'role="offset">1</Item><Item name="UNITTYPE" sample="0" role="unittype">percent</Item></GDALMetadata>')
    g = read_geotiff(write_tiff(tmp_path / "i.tif", packed, nodata="-32768", tags={42112: (2, meta)}))
    np.testing.assert_allclose(g.values, [[1.0, 2.0], [np.nan, 21.0]], rtol=1e-15)
    assert g.units == "percent"


def test_libtiff_lzw_deflate_packbits_and_the_predictors(tmp_path):
    """Files written by Pillow through libtiff (an independent writer): LZW and Deflate with predictor 3 on
    random float32 (LZW's table fills and clears many times), LZW with predictor 2 on uint16, PackBits on
    int32; the values and the GeoTIFF tags set on them are read back."""
    pytest.importorskip("PIL")
    from PIL import Image, TiffImagePlugin, features
    if not features.check("libtiff"):
        pytest.skip("Pillow without libtiff")
    a = RNG.random((300, 257)).astype("float32")
    u = RNG.integers(0, 65535, (120, 99)).astype("uint16")
    i = RNG.integers(-300000, 300000, (50, 31)).astype("int32")
    for name, arr, comp, pred in (("lzw3", a, "tiff_lzw", 3), ("deflate3", a, "tiff_adobe_deflate", 3),
                                  ("lzw1", a, "tiff_lzw", 1), ("lzw2", u, "tiff_lzw", 2),
                                  ("packbits", i, "packbits", 1)):
        ifd = TiffImagePlugin.ImageFileDirectory_v2()
        for tag, typ, v in ((33550, 12, (STEP, STEP, 0.0)), (33922, 12, (0.0, 0.0, 0.0, X0, Y0, 0.0)),
                            (34735, 3, tuple(geokeys(epsg=4258))), (42113, 2, "-9999")):
            ifd[tag] = v
            ifd.tagtype[tag] = typ
        if pred != 1:
            ifd[317] = pred
        Image.fromarray(arr).save(tmp_path / f"{name}.tif", compression=comp, tiffinfo=ifd)
        g = read_geotiff(tmp_path / f"{name}.tif")
        np.testing.assert_array_equal(g.values, arr.astype(float), err_msg=name)
        # GDAL drops a nodata value its band type cannot hold (-9999 in uint16)
        assert g.epsg == 4258 and g.nodata == (None if arr.dtype.kind == "u" else -9999.0), name
        np.testing.assert_array_equal(g.x, X0 + STEP * (np.arange(arr.shape[1]) + 0.5))


def _refused(path, like, text, **kw):
    with pytest.raises(InputError) as e:
        read_slope(path, like, ["latitude", "longitude"], **kw)
    assert text in str(e.value) and "\n" not in str(e.value), str(e.value)


def test_what_the_reader_refuses_in_one_line(example_nc, tmp_path):
    like = xr.open_dataset(example_nc).rsn.isel(time=0)
    arr = np.ones((16, 12), dtype="float32")
    crs = (4326, "latitude/longitude (WGS 84 assumed)")
    _refused(write_tiff(tmp_path / "jpeg.tif", arr, tags={259: (3, [7])}), like,
             "a GeoTIFF GDAL reads (jpeg.tif, band 1: IReadBlock failed", crs=crs)
    _refused(write_tiff(tmp_path / "rgb.tif", arr, tags={277: (3, [3])}), like, "a single-band GeoTIFF", crs=crs)
    # another CRS is sampled through pyproj (test_a_slope_in_another_crs_is_reprojected), so a raster near the
    # origin of TM35FIN does not cover the map, in one line naming both extents
    _refused(write_tiff(tmp_path / "tm.tif", arr, keys=geokeys(model=1, epsg=3067)), like,
             "a slope raster covering the map's cells (its pixel centres span x 24.90625 to 25.59375, y 61.90625 to "
             "62.84375 in EPSG:3067; the map's cell centres there span x 395257.3 to 418131.5", crs=crs,
             units="percent")
    _refused(write_tiff(tmp_path / "bare.tif", arr, scale=None), like, "a georeferenced GeoTIFF", crs=crs)
    _refused(write_tiff(tmp_path / "nounits.tif", arr), like,
             "slope_units = None is invalid; allowed: percent or degrees: the GeoTIFF nounits.tif names no units",
             crs=crs)
    _refused(write_tiff(tmp_path / "small.tif", arr[:8]), like, "a slope raster covering the map's cells (its "
             "latitude 62.40625 to 62.84375 does not cover the map's 62 to 62.7)", crs=crs, units="degrees")


def test_a_geotiff_slope_in_a_map(example_nc, tmp_path):
    """A plane in percent on a 1/16-degree EPSG:4326 GeoTIFF (units in its GDAL metadata) regridded bilinearly to
    the example's 0.1-degree cells: exact, so the synthetic map differs from the level map by 1e5 N x the plane;
    the same plane given in degrees with --slope-units gives the same grades at the raster's own nodes."""
    lat = Y0 - STEP * (np.arange(16) + 0.5)
    lon = X0 + STEP * (np.arange(12) + 0.5)
    plane = _plane_pct(*np.meshgrid(lat, lon, indexing="ij"))
    write_tiff(tmp_path / "slope.tif", plane.astype("float64"), units="percent", compression=8, tile=(16, 16))
    flat, prov = map_on_the_plane(example_nc, tmp_path, tmp_path / "slope.tif")
    assert prov.startswith("slope from slope.tif (percent), regridded to the map's cells by bilinear")
    x1, y1 = X0 + 0.01, Y0 + 0.01                     # off the map's midpoints: no ties for 'nearest'
    lat, lon = y1 - STEP * (np.arange(16) + 0.5), x1 + STEP * (np.arange(12) + 0.5)
    plane = _plane_pct(*np.meshgrid(lat, lon, indexing="ij"))
    write_tiff(tmp_path / "deg.tif", np.degrees(np.arctan(plane / 100.0)).astype("float64"), tie=(x1, y1))
    crs = (4326, "latitude/longitude (WGS 84 assumed)")
    like = flat.rut_depth_m.isel(time=0)
    g, how = read_slope(tmp_path / "deg.tif", like, ["latitude", "longitude"], units="degrees", regrid="nearest",
                        crs=crs)
    near = lambda c, nodes: nodes[np.abs(c[:, None] - nodes[None, :]).argmin(axis=1)]   # noqa: E731
    want = _plane_pct(*np.meshgrid(near(flat.latitude.values, lat), near(flat.longitude.values, lon),
                                   indexing="ij")) / 100.0
    np.testing.assert_allclose(g.values, want, rtol=1e-12)
    assert "(degrees, as given by slope_units)" in how


def test_a_projected_geotiff_on_a_projected_map(tmp_path):
    """An ETRS-TM35FIN (EPSG:3067) GeoTIFF on a map of that CRS (its grid mapping's WKT names 3067) whose pixel
    centres are the map's x / y is used as it is; on a map in kilometres it is scaled to them."""
    snow = _projected(tmp_path / "tm.nc")
    ds = xr.open_dataset(snow)
    arr = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 9.0], [10.0, 11.0, 12.0]])
    # rows top down: northing 7003500 first, so row j is the map's y index 3 - j
    write_tiff(tmp_path / "s.tif", arr, scale=(1000.0, 1000.0), tie=(400000.0, 7004000.0),
               keys=geokeys(model=1, epsg=3067), units="percent")
    crs = (3067, "grid mapping 'tm35fin': EPSG:3067")
    g, how = read_slope(tmp_path / "s.tif", ds.rsn.isel(time=0), ["y", "x"], crs=crs)
    np.testing.assert_array_equal(g.values, arr[::-1] / 100.0)
    assert "on the map's own grid" in how
    km = ds.assign_coords(x=ds.x / 1000.0, y=ds.y / 1000.0)
    km.x.attrs["units"] = km.y.attrs["units"] = "km"
    g, how = read_slope(tmp_path / "s.tif", km.rsn.isel(time=0), ["y", "x"], crs=crs)
    np.testing.assert_allclose(g.values, arr[::-1] / 100.0, rtol=1e-12)
    write_tiff(tmp_path / "laea.tif", arr, keys=geokeys(model=1, epsg=3035), units="percent")
    with pytest.raises(InputError, match=r"a slope raster covering the map's cells \(its pixel centres span x "
                                         r"24.90625 to 25.03125, y 62.65625 to 62.84375 in EPSG:3035"):
        read_slope(tmp_path / "laea.tif", ds.rsn.isel(time=0), ["y", "x"], crs=crs)


def _plane_en(e, n):
    """A slope plane in percent over TM35FIN easting and northing (m): bilinear interpolation is exact on it."""
    return 8.0 + 2e-4 * (e - 400_000.0) - 1e-4 * (n - 6_900_000.0)


def test_a_slope_in_another_crs_is_reprojected(example_nc, tmp_path):
    """A TM35FIN (EPSG:3067) slope, as a GeoTIFF and as a CF NetCDF with a grid mapping, under the example's
    latitude/longitude map: each cell centre is transformed to TM35FIN (pyproj, in this test too) and the raster
    sampled there, exact on a plane; an NAD83 (EPSG:4269) GeoTIFF is taken through pyproj too; a lat/lon raster on
    -180-180 under a map on 0-360 longitudes is moved by 360 degrees."""
    from pyproj import CRS, Transformer
    like = xr.open_dataset(example_nc).rsn.isel(time=0)
    crs = (4326, "latitude/longitude (WGS 84 assumed)")
    lon, lat = np.meshgrid(like.longitude.values, like.latitude.values)
    e, n = Transformer.from_crs("EPSG:4326", "EPSG:3067", always_xy=True).transform(lon, lat)
    want = _plane_en(e, n) / 100.0                                     # (latitude, longitude), rise over run
    step = 1000.0
    e0, n1 = math.floor(e.min() / step) * step - 3 * step, math.ceil(n.max() / step) * step + 3 * step
    ny, nx = int((n1 - n.min()) / step) + 6, int((e.max() - e0) / step) + 6
    ce, cn = e0 + step * (np.arange(nx) + 0.5), n1 - step * (np.arange(ny) + 0.5)
    plane = _plane_en(*np.meshgrid(ce, cn))
    write_tiff(tmp_path / "tm.tif", plane, scale=(step, step), tie=(e0, n1), keys=geokeys(model=1, epsg=3067),
               units="percent")
    g, how = read_slope(tmp_path / "tm.tif", like, ["latitude", "longitude"], crs=crs)
    np.testing.assert_allclose(g.transpose("latitude", "longitude").values, want, rtol=0, atol=1e-10)
    assert how.startswith("slope from tm.tif (percent), reprojected from EPSG:3067 to the map's cells (EPSG:4326; "
                          "each cell centre transformed by pyproj and the raster sampled there by bilinear")
    nc = xr.Dataset({"slope": (("y", "x"), plane, {"units": "percent", "grid_mapping": "tm35fin"}),
                     "tm35fin": ((), np.int32(0), {"crs_wkt": CRS.from_epsg(3067).to_wkt()})},
                    coords={"y": ("y", cn, {"standard_name": "projection_y_coordinate", "units": "m"}),
                            "x": ("x", ce, {"standard_name": "projection_x_coordinate", "units": "m"})})
    nc.to_netcdf(tmp_path / "tm.nc")
    g2, how2 = read_slope(tmp_path / "tm.nc", like, ["latitude", "longitude"], crs=crs)
    np.testing.assert_allclose(g2.transpose("latitude", "longitude").values, want, rtol=0, atol=1e-10)
    assert "reprojected from EPSG:3067" in how2
    # NAD83 latitude/longitude: a plane in degrees, sampled at the centres pyproj gives in EPSG:4269
    la = Y0 - STEP * (np.arange(16) + 0.5)
    lo = X0 + STEP * (np.arange(12) + 0.5)
    deg = lambda la_, lo_: 3.0 + 2.0 * (la_ - 62.0) + 1.5 * (lo_ - 25.0)   # noqa: E731  (percent)
    write_tiff(tmp_path / "nad.tif", deg(*np.meshgrid(la, lo, indexing="ij")), keys=geokeys(epsg=4269),
               units="percent")
    g3, how3 = read_slope(tmp_path / "nad.tif", like, ["latitude", "longitude"], crs=crs)
    x83, y83 = Transformer.from_crs("EPSG:4326", "EPSG:4269", always_xy=True).transform(lon, lat)
    np.testing.assert_allclose(g3.transpose("latitude", "longitude").values, deg(y83, x83) / 100.0, atol=1e-10)
    assert "reprojected from EPSG:4269" in how3
    # longitudes: the same WGS 84 raster moved to -180-180 under a map on 0-360
    west = like.assign_coords(longitude=like.longitude + 330.0)              # 355-355.4 degrees east
    write_tiff(tmp_path / "west.tif", deg(*np.meshgrid(la, lo, indexing="ij")), tie=(X0 + 330.0 - 360.0, Y0),
               units="percent")
    g4, _how4 = read_slope(tmp_path / "west.tif", west, ["latitude", "longitude"], crs=crs)
    np.testing.assert_allclose(g4.transpose("latitude", "longitude").values, deg(lat, lon) / 100.0, atol=1e-10)


def test_cli_geotiff_slope_options(example_nc, tmp_path, capsys):
    """--slope-units and --slope-regrid reach the map; a GeoTIFF without units and without --slope-units is exit
    code 2 in one line."""
    from snowwheel.cli.main import run as cli
    lat = Y0 - STEP * (np.arange(16) + 0.5)
    lon = X0 + STEP * (np.arange(12) + 0.5)
    write_tiff(tmp_path / "s.tif", _plane_pct(*np.meshgrid(lat, lon, indexing="ij")), compression=8)
    base = ["map", str(example_nc), "--machine", "forwarder-8w", "--model", SYN, "--check", "0", "--slope",
            str(tmp_path / "s.tif")]
    assert cli(base + ["-o", str(tmp_path / "a.zarr")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "names no units (--slope-units)" in err
    assert cli(base + ["-o", str(tmp_path / "b.zarr"), "--slope-units", "percent", "--slope-regrid", "nearest"]) == 0
    prov = json.loads(xr.open_zarr(tmp_path / "b.zarr").attrs["input_variables"])["slope"]
    assert prov.startswith("slope from s.tif (percent, as given by slope_units), regridded to the map's cells by "
                           "the nearest raster cell")
