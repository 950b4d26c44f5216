"""One variable of a map store at one time as a Cloud-Optimised GeoTIFF (docs/maps.md, "GIS export"): written
through rioxarray, the grid's CRS from the store's grid mapping (EPSG:4326 for latitude/longitude), a class
variable (verdict_class, reason_class) as an 8-bit band with its flag values and meanings as band metadata and a
colour table, a number as a 64-bit float band with NaN its nodata. The GeoTIFF is written to a temporary file
and renamed into place (never a half-written file).
"""
from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import numpy as np

from ..errors import InputError
from .classes import CLASS_FILL

TIFF_SUFFIXES = (".tif", ".tiff")


def open_store(store):
    """A map store as an xarray Dataset (an InputError naming ``STORE`` where it is none)."""
    import xarray as xr
    try:
        ds = xr.open_zarr(store, consolidated=True, mask_and_scale=False)
    except (OSError, ValueError, KeyError) as exc:
        raise InputError("STORE", str(store), f"a map store written by snowwheel map ({exc})") from None
    if "verdict" not in ds:
        raise InputError("STORE", str(store), "a map store written by snowwheel map (it has no verdict)")
    return ds


def pick_time(da, time: str | None, keep: tuple = ()):
    """``da`` at ``time`` (the nearest step; None: the first) where it has a time dimension; (da, label). A
    variable of an ensemble or forecast map that keeps a member or lead dimension is one line (not read here),
    but for the dimensions in ``keep``, which stay."""
    tdims = [d for d in da.dims if np.issubdtype(da[d].dtype, np.datetime64)] if da.dims else []
    extra = [d for d in da.dims[:-2] if d not in tdims and d not in keep]
    if extra:
        raise InputError("var", f"{da.name} on {tuple(da.dims)}", f"a variable on time and the map's two spatial "
                         f"dimensions: its {', '.join(map(str, extra))} dimension(s) of an ensemble or forecast map "
                         "are not read here yet (select one first, e.g. xarray ds.isel(number=0, step=0), or use "
                         "probability_of_go / go_class of a map without leads)")
    if not tdims:
        return da, ""
    td = tdims[0]
    if time is None:
        da = da.isel({td: 0})
    else:
        try:
            da = da.sel({td: np.datetime64(time)}, method="nearest")
        except ValueError:
            raise InputError("time", time, "a date such as 2024-01-15") from None
    return da, str(np.datetime_as_string(da[td].values, unit="D"))


def store_epsg(ds) -> int | None:
    """The EPSG code of a map store's grid mapping, or None."""
    from .crs import epsg_code
    for v in ds.data_vars:
        gm = str(ds[v].attrs.get("grid_mapping", ""))
        if gm and gm in ds.variables:
            return epsg_code(ds[gm].attrs)
    return None


def store_warnings(attrs: dict) -> list[str]:
    """What a reader of a map store must know, from its attributes: the machine model's validation status (its
    references), an emulator check that misses its target, the emulator's notes, a synthetic input, an input
    taken dry, and a ``warnings`` attribute where the store has one."""
    out = []
    if "NOT validated" in str(attrs.get("references", "")):
        out.append("the machine model is NOT validated against measured machine performance in snow, and neither "
                   "is this map (the store's references)")
    try:
        check = json.loads(attrs.get("emulator_error", ""))
    except (TypeError, ValueError):
        check = None
    if isinstance(check, dict) and check.get("meets_target") is False:
        out.append("the emulator misses its target on this map's check (verdict agreement "
                   f"{check.get('verdict_agreement')}, largest spare-pull error "
                   f"{check.get('max_spare_error_of_load')} of the weight): read the store's emulator_error")
    try:
        notes = json.loads(attrs.get("emulator_notes", "[]"))
    except (TypeError, ValueError):
        notes = [str(attrs.get("emulator_notes"))]
    out += [f"emulator: {n}" for n in (notes if isinstance(notes, list) else [notes])]
    title = f"{attrs.get('input_title', '')} {attrs.get('input_source', '')}"
    if "synthetic" in title.lower():
        out.append(f"the input grid is synthetic: {str(attrs.get('input_title', '')).strip() or title.strip()}")
    try:
        desc = json.loads(attrs.get("input_variables", "{}"))
    except (TypeError, ValueError):
        desc = {}
    if isinstance(desc, dict) and "taken dry" in str(desc.get("wetness_rule", "")):
        out.append(f"liquid water: {desc['wetness_rule']}")
    extra = attrs.get("warnings")
    if extra is not None:
        try:
            extra = json.loads(extra) if isinstance(extra, str) else extra
        except ValueError:
            pass
        out += [str(w) for w in (extra if isinstance(extra, (list, tuple)) else [extra])]
    return out


def _spatial(da):
    from .crs import axis_kind
    kinds = {d: axis_kind(d, da[d].attrs if d in da.coords else {}) for d in da.dims}
    x = [d for d, k in kinds.items() if k in ("lon", "x")]
    y = [d for d, k in kinds.items() if k in ("lat", "y")]
    if len(x) != 1 or len(y) != 1:
        raise InputError("STORE", str(tuple(da.dims)), "a map with one x (longitude) and one y (latitude) axis")
    return x[0], y[0]


def export_geotiff(store, var: str, out, time: str | None = None) -> dict:
    """Write ``var`` of the map store ``store`` at ``time`` to the Cloud-Optimised GeoTIFF ``out``; returns what
    was written (path, var, time, dtype, crs, classes)."""
    import rasterio
    import rasterio.shutil
    import rioxarray  # noqa: F401  (the .rio accessor)

    out = Path(out)
    if out.suffix.lower() not in TIFF_SUFFIXES:
        raise InputError("output", str(out), "a GeoTIFF path ending in .tif or .tiff")
    ds = open_store(store)
    exportable = [v for v in ds.data_vars if ds[v].dims[-2:] == ds.verdict.dims[-2:]     # an ensemble's go_class too
                  and set(ds[v].dims) <= set(ds.verdict.dims) and ds[v].dtype.kind in "uif"]
    if var not in exportable:
        raise InputError("var", var, "one of " + ", ".join(exportable))
    da, label = pick_time(ds[var], time)
    xd, yd = _spatial(da)
    da = da.transpose(yd, xd).sortby(yd, ascending=False).sortby(xd).load()   # north up, west left
    classes = "flag_values" in da.attrs
    epsg = store_epsg(ds)
    crs = f"EPSG:{epsg}" if epsg else None
    band = da.copy(data=np.asarray(da.values, dtype=np.uint8 if classes else np.float64))
    band.attrs = {}
    band = band.rio.set_spatial_dims(x_dim=xd, y_dim=yd)
    if crs:
        band = band.rio.write_crs(crs)
    nodata = CLASS_FILL if classes else np.nan
    band = band.rio.write_nodata(nodata, encoded=False)
    tags = {"snowwheel_var": var, "snowwheel_time": label, "long_name": str(ds[var].attrs.get("long_name", "")),
            "units": str(ds[var].attrs.get("units", "1" if classes else "")),
            "machine": str(ds.attrs.get("machine", ""))}
    if classes:
        tags.update(flag_values=" ".join(str(int(v)) for v in np.atleast_1d(ds[var].attrs["flag_values"])),
                    flag_meanings=str(ds[var].attrs["flag_meanings"]),
                    flag_texts=str(ds[var].attrs.get("flag_texts", "")))
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, plain = tempfile.mkstemp(dir=out.parent, prefix=f".{out.name}.", suffix=".plain.tif")
    os.close(fd)
    fd, cog = tempfile.mkstemp(dir=out.parent, prefix=f".{out.name}.", suffix=".cog.tif")
    os.close(fd)
    try:
        band.rio.to_raster(plain, driver="GTiff", tiled=False)
        with rasterio.open(plain, "r+") as dst:   # band metadata and colours (the COG copy keeps both)
            dst.update_tags(1, **tags)
            dst.set_band_description(1, var)
            if classes:
                colours = str(ds[var].attrs.get("flag_colors", "")).split()
                cmap = {k: (0, 0, 0, 0) for k in range(256)}
                for k, c in enumerate(colours):
                    cmap[k] = tuple(int(c[i:i + 2], 16) for i in (1, 3, 5)) + (255,)
                dst.write_colormap(1, cmap)
        rasterio.shutil.copy(plain, cog, driver="COG", COMPRESS="DEFLATE",
                             RESAMPLING="NEAREST" if classes else "AVERAGE")
        os.replace(cog, out)
    finally:
        for p in (plain, cog):
            Path(p).unlink(missing_ok=True)
    return {"output": str(out), "var": var, "time": label, "dtype": str(band.dtype), "crs": crs,
            "shape": list(band.shape), "classes": tags.get("flag_meanings", "").split()}
