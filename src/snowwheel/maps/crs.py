"""The coordinate reference system of a map (docs/maps.md, "The store"): the input's CF grid mapping copied, or,
on latitude/longitude without one, a CF ``latitude_longitude`` grid mapping on WGS 84; the CF attributes of the
coordinates (standard_name, units, axis) where the input lacks them; the EPSG code of a grid where it names one.
"""
from __future__ import annotations

import re

import numpy as np

CRS_NAME = "crs"
"""Name of the grid mapping variable the store gets where the input has none."""
WGS84_WKT = ('GEOGCS["WGS 84",DATUM["WGS_1984",SPHEROID["WGS 84",6378137,298.257223563,AUTHORITY["EPSG","7030"]],'
             'AUTHORITY["EPSG","6326"]],PRIMEM["Greenwich",0,AUTHORITY["EPSG","8901"]],UNIT["degree",'
             '0.0174532925199433,AUTHORITY["EPSG","9122"]],AXIS["Latitude",NORTH],AXIS["Longitude",EAST],'
             'AUTHORITY["EPSG","4326"]]')
"""EPSG:4326 in OGC WKT 1 (as GDAL writes it)."""
DATUM_NOTE = ("latitude/longitude of the input taken on the WGS 84 datum (EPSG:4326): the input names no datum "
              "(ERA5-Land's grid is on the model's sphere; the datum shifts positions by well under its 0.1 degree "
              "cells)")
WGS84 = {"grid_mapping_name": "latitude_longitude", "semi_major_axis": 6378137.0,
         "inverse_flattening": 298.257223563, "longitude_of_prime_meridian": 0.0, "crs_wkt": WGS84_WKT,
         "spatial_ref": WGS84_WKT, "comment": DATUM_NOTE}
"""CF grid mapping attributes of WGS 84 latitude/longitude (CF-1.10 appendix F; spatial_ref for GDAL)."""

_LAT = {"standard_name": "latitude", "units": "degrees_north", "axis": "Y", "long_name": "latitude"}
_LON = {"standard_name": "longitude", "units": "degrees_east", "axis": "X", "long_name": "longitude"}
_LAT_UNITS = ("degrees_north", "degree_north", "degree_n", "degrees_n", "degreen", "degreesn")
_LON_UNITS = ("degrees_east", "degree_east", "degree_e", "degrees_e", "degreee", "degreese")


def axis_kind(name: str, attrs: dict) -> str | None:
    """'lat', 'lon', 'x', 'y' or None: what a spatial coordinate is, by its standard_name, units, axis or name."""
    sn = str(attrs.get("standard_name", "")).lower()
    units = str(attrs.get("units", "")).lower().replace(" ", "_")
    n = str(name).lower()
    if sn == "latitude" or units in _LAT_UNITS or (not sn and n in ("latitude", "lat")):
        return "lat"
    if sn == "longitude" or units in _LON_UNITS or (not sn and n in ("longitude", "lon")):
        return "lon"
    if sn == "projection_x_coordinate" or (not sn and (n == "x" or str(attrs.get("axis", "")).upper() == "X")):
        return "x"
    if sn == "projection_y_coordinate" or (not sn and (n == "y" or str(attrs.get("axis", "")).upper() == "Y")):
        return "y"
    return None


def cf_coordinates(ds, dims) -> dict:
    """The input's coordinates of ``dims`` with their attributes, and the CF ones they lack: standard_name and axis
    of time; standard_name, units and axis of latitude and longitude; standard_name and axis of projected x and
    y (their units are kept as the input gives them, or left out where it gives none)."""
    out = {}
    for d in dims:
        if d not in ds.coords:
            continue
        c = ds[d].copy()
        attrs = dict(c.attrs)
        if np.issubdtype(c.dtype, np.datetime64):
            add = {"standard_name": "time", "axis": "T"}
        else:
            add = {"lat": _LAT, "lon": _LON,
                   "x": {"standard_name": "projection_x_coordinate", "axis": "X"},
                   "y": {"standard_name": "projection_y_coordinate", "axis": "Y"}}.get(axis_kind(d, attrs), {})
        for k, v in add.items():
            attrs.setdefault(k, v)
        c.attrs = attrs
        out[d] = c
    return out


def input_grid_mapping(ds, space) -> str | None:
    """The name of the grid mapping variable the input's spatial variables name (CF ``grid_mapping``, its short
    form or the first of its extended form 'crs: x y'), where it is in the file."""
    for v in ds.data_vars:
        gm = str(ds[v].attrs.get("grid_mapping", "")).strip()
        if gm and set(space) <= set(ds[v].dims):
            name = gm.split(":")[0].split()[0]
            if name in ds.variables:
                return name
    return None


def output_grid_mapping(ds, space):
    """(name, DataArray, description) of the store's grid mapping: the input's copied; on latitude/longitude
    without one, WGS 84 (``WGS84``, the datum assumed and said); else (None, None, why none)."""
    import xarray as xr
    name = input_grid_mapping(ds, space)
    if name is not None:
        return name, ds[name], f"the input's grid mapping {name!r} copied ({describe(ds[name].attrs)})"
    kinds = sorted(axis_kind(d, ds[d].attrs if d in ds.coords else {}) or "?" for d in space)
    if kinds == ["lat", "lon"]:
        return CRS_NAME, xr.DataArray(np.int32(0), attrs=dict(WGS84)), f"EPSG:4326, {DATUM_NOTE}"
    return None, None, (f"none: the input names no grid mapping and its coordinates {tuple(space)} are not "
                        "latitude/longitude")


def describe(attrs: dict) -> str:
    """A grid mapping in a few words: its EPSG code where it names one, else its grid_mapping_name."""
    code = epsg_code(attrs)
    return f"EPSG:{code}" if code else str(attrs.get("grid_mapping_name", "no grid_mapping_name"))


def epsg_code(attrs: dict) -> int | None:
    """The EPSG code a CF grid mapping names: its ``epsg_code`` ('EPSG:3067'), the top-level AUTHORITY / ID of its
    ``crs_wkt`` or ``spatial_ref``, or 4326 for a latitude_longitude mapping on the WGS 84 ellipsoid; else None."""
    code = attrs.get("epsg_code")
    if code is not None:
        m = re.fullmatch(r"\s*(?:EPSG:)?(\d+)\s*", str(code), flags=re.IGNORECASE)
        if m:
            return int(m.group(1))
    for key in ("crs_wkt", "spatial_ref"):
        code = wkt_epsg(str(attrs.get(key, "")))
        if code is not None:
            return code
    if attrs.get("grid_mapping_name") == "latitude_longitude" and \
            np.isclose(float(attrs.get("semi_major_axis", np.nan)), 6378137.0) and \
            np.isclose(float(attrs.get("inverse_flattening", np.nan)), 298.257223563):
        return 4326
    return None


def wkt_epsg(wkt: str) -> int | None:
    """The EPSG code of a WKT (1 or 2) CRS: its own AUTHORITY["EPSG", N] or ID["EPSG", N], the one directly inside
    its outermost brackets (those of its datum, ellipsoid or units lie deeper); else None."""
    depth, quoted = 0, False
    for m in re.finditer(r'(?:AUTHORITY|ID)\[\s*"EPSG"\s*,\s*"?(\d+)"?\s*\]|[\[\]"]', wkt):
        tok = m.group(0)
        if tok == '"':
            quoted = not quoted          # a name in quotes may hold brackets ("" is a quote inside one)
        elif quoted:
            continue
        elif tok in "[]":
            depth += 1 if tok == "[" else -1
        elif depth == 1:
            return int(m.group(1))
    return None


def grid_epsg(ds, space) -> tuple[int | None, str]:
    """(EPSG code, what it is) of a grid's spatial coordinates: that of its grid mapping where it names one; 4326
    on latitude/longitude without a grid mapping (the datum assumed); else None."""
    name = input_grid_mapping(ds, space)
    if name is not None:
        code = epsg_code(ds[name].attrs)
        return code, f"grid mapping {name!r}: {describe(ds[name].attrs)}"
    if sorted(axis_kind(d, ds[d].attrs if d in ds.coords else {}) or "?" for d in space) == ["lat", "lon"]:
        return 4326, "latitude/longitude (WGS 84 assumed)"
    return None, "no grid mapping"
