"""Finding the snow variables of a grid and converting them to SI once (docs/maps.md, "Input").

A variable is found, in this order: by the name a mapping file gives; by its CF ``standard_name`` (through
cf-xarray where it is installed, else the attributes); by its ERA5-Land short name. Its ``units`` attribute is
checked and converted with pint. Every failure is one InputError line naming the variable.
"""
from __future__ import annotations

import os
import re
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..errors import InputError
from .cells import BAD_TEMPERATURE, TEMPERATURE_VALID

RHO_WATER = 1000.0
"""Density of liquid water, kg/m3 (the water-equivalent conversion)."""

# role -> (CF standard names, ERA5-Land short names, SI unit of the role)
ROLES: dict[str, tuple[tuple[str, ...], tuple[str, ...], str]] = {
    "depth": (("surface_snow_thickness", "thickness_of_snowfall_amount"), ("sde",), "m"),
    "swe": (("lwe_thickness_of_surface_snow_amount",), ("sd",), "m"),
    "swe_mass": (("surface_snow_amount",), ("swe",), "kg/m^2"),
    "density": (("snow_density", "surface_snow_density"), ("rsn",), "kg/m^3"),
    "temperature": (("temperature_in_surface_snow", "surface_snow_temperature"), ("tsn",), "K"),
    "liquid_water": (("liquid_water_content_of_surface_snow",), (), "kg/m^2"),
}
# layered snow (per-layer variables on a layer dimension, as snow models write them): role -> (CF standard names,
# Crocus names, SI unit)
LAYER_ROLES: dict[str, tuple[tuple[str, ...], tuple[str, ...], str]] = {
    "layer_thickness": ((), ("SNOWDZ",), "m"),
    "layer_density": ((), ("SNOWRHO",), "kg/m^3"),
    "layer_temperature": ((), ("SNOWTEMP",), "K"),
    "layer_liquid_water": ((), ("SNOWLIQ",), "kg/m^2"),
}
MAPPING_KEYS = tuple(ROLES) + tuple(LAYER_ROLES)
LAYER_ORDERS = ("top-down", "bottom-up")
# units strings in ERA5-Land files that pint does not read as they stand
_UNIT_ALIASES = {"m of water equivalent": "m", "m of water equivalent ": "m", "kg m**-3": "kg/m^3",
                 "kg m-3": "kg/m^3", "kg m**-2": "kg/m^2", "kg m-2": "kg/m^2", "degC": "degC", "1": "dimensionless"}


@dataclass(frozen=True, kw_only=True)
class FoundVariable:
    """One snow variable of the grid, found and converted to SI."""

    role: str
    """What it is: depth, swe, swe_mass, density, temperature or liquid_water."""
    name: str
    """Its name in the file."""
    how: str
    """How it was found: 'mapping file', 'CF standard_name ...' or 'ERA5-Land name'."""
    units: str
    """Its units in the file."""
    data: object
    """The values in SI (an xarray DataArray; m, kg/m2, kg/m3 or K by role)."""


def read_mapping(path: str | os.PathLike) -> dict[str, str]:
    """A mapping file: a TOML table ``[variables]`` of role = variable name (roles: depth, swe, swe_mass, density,
    temperature, liquid_water, and for layered snow layer_thickness, layer_density, layer_temperature,
    layer_liquid_water), and for layered snow an optional table ``[layers]`` with ``order`` ('top-down' or
    'bottom-up') and ``dim`` (the layer dimension), returned as the keys layer_order and layer_dim."""
    from .._files import read_toml
    d = read_toml(path, "mapping")        # a regular file of at most 4 MB, valid TOML
    table = d.get("variables")
    layers = d.get("layers", {})
    if not isinstance(table, dict) or not isinstance(layers, dict) or set(d) - {"variables", "layers"}:
        raise InputError("mapping", str(path), "a TOML file with a table [variables] of role = variable name (and "
                         "for layered snow a table [layers])")
    for k, v in table.items():
        if k not in MAPPING_KEYS:
            raise InputError(f"mapping.variables.{k}", v, f"one of the roles {', '.join(MAPPING_KEYS)}", str(path))
        if not isinstance(v, str):
            raise InputError(f"mapping.variables.{k}", v, "the name of a variable in the grid", str(path))
    out = dict(table)
    for k, v in layers.items():
        if k == "order" and v in LAYER_ORDERS:
            out["layer_order"] = v
        elif k == "dim" and isinstance(v, str):
            out["layer_dim"] = v
        else:
            raise InputError(f"mapping.layers.{k}", v, "order = 'top-down' or 'bottom-up', dim = the layer "
                             "dimension's name", str(path))
    return out


def _by_standard_name(ds, names: tuple[str, ...]) -> tuple[str | None, str]:
    try:
        import cf_xarray  # noqa: F401  (registers the .cf accessor)
        found = []
        for sn in names:
            found += [v for v in ds.cf.standard_names.get(sn, []) if v in ds.data_vars]
        how = "CF standard_name (cf-xarray)"
    except ImportError:
        found = [v for v in ds.data_vars if ds[v].attrs.get("standard_name") in names]
        how = "CF standard_name (attributes)"
    found = list(dict.fromkeys(found))
    if len(found) > 1:
        raise InputError("standard_name", names[0], f"one variable with it, not {len(found)} ({', '.join(found)}): "
                         "name the one to use in a mapping file")
    return (found[0] if found else None), how


def _to_si(da, role: str, name: str):
    import pint
    ureg = _registry()
    units = str(da.attrs.get("units", "")).strip()
    si = {**ROLES, **LAYER_ROLES}[role][2]
    if not units:
        raise InputError(f"{name}.units", "", f"a units attribute convertible to {si} (variable {name!r}, {role})")
    try:
        u = _udunits(_UNIT_ALIASES.get(units, units))
        q = ureg.Quantity(1.0, u)
        if role == "temperature":
            off = ureg.Quantity(0.0, u).to("K").magnitude
            fac = q.to("K").magnitude - off
            return da * fac + off
        fac = q.to(si).magnitude
    except (pint.errors.PintError, ValueError, AttributeError, TypeError):
        raise InputError(f"{name}.units", units, f"units convertible to {si} (variable {name!r}, {role})") from None
    return da * fac if fac != 1.0 else da


_UREG = None


def _udunits(units: str) -> str:
    """UDUNITS exponents ('kg m-3', 'm2') in pint's notation ('kg m**-3')."""
    return re.sub(r"(?<=[A-Za-z])(-?\d+)", r"**\1", units) if "**" not in units and "^" not in units else units


def _registry():
    global _UREG
    if _UREG is None:
        import pint
        _UREG = pint.UnitRegistry()
    return _UREG


def find_variables(ds, mapping: dict[str, str] | None = None, roles=None) -> dict[str, FoundVariable]:
    """The snow variables of ``ds`` by role (``roles``: ROLES, or LAYER_ROLES), in SI; a role the grid lacks is
    absent. A mapped name that is not in the grid, a variable of the wrong units, two variables with one standard
    name: one InputError line."""
    mapping = mapping or {}
    roles = ROLES if roles is None else roles
    label = "Crocus name" if roles is LAYER_ROLES else "ERA5-Land name"
    out: dict[str, FoundVariable] = {}
    for role, (std, era5, _si) in roles.items():
        if role in mapping:
            name, how = mapping[role], "mapping file"
            if name not in ds.data_vars:
                raise InputError(f"variables.{role}", name,
                                 f"a variable of the grid ({', '.join(map(str, ds.data_vars))})")
        else:
            name, how = _by_standard_name(ds, std)
            if name is None:
                name = next((n for n in era5 if n in ds.data_vars), None)
                how = label
        if name is None:
            continue
        da = ds[name]
        check_grid(ds, da, name)
        out[role] = FoundVariable(role=role, name=name, how=how, units=str(da.attrs.get("units", "")),
                                  data=_to_si(da, role, name))
    return out


MAX_CELL_DAYS = 1_000_000_000
"""Most cells x times (x layers) of a snow variable a map reads (chosen: a 1 km grid over Europe for 100 days; the
map's throughput, docs/maps.md, makes a larger one days of work: cut it with ncks or xarray first)."""


def check_grid(ds, da, name: str) -> None:
    """A snow variable ``da`` (named ``name``) of the grid ``ds`` as a map reads it, checked before any value is
    read, each failure one InputError line: numbers (not text); every dimension at least one long; at most
    MAX_CELL_DAYS values; each dimension's coordinate (where it has one) finite, unique and monotone (a time
    axis increasing)."""
    if da.dtype.kind not in "fiu":
        raise InputError(name, f"a variable of {da.dtype} values", f"a numeric variable (variable {name!r})")
    for d, n in da.sizes.items():
        if n == 0:
            raise InputError(f"{d}", f"a dimension of length 0 (variable {name!r})", "at least one value")
    from .ensemble import find_ensemble_dims
    member = find_ensemble_dims(ds, da).member          # the limit is per ensemble member (ensemble.MAX_MEMBERS)
    n = int(np.prod([int(v) for d, v in da.sizes.items() if d != member], dtype=np.float64))
    if n > MAX_CELL_DAYS:
        raise InputError(name, f"{' x '.join(f'{v:,}' for v in da.sizes.values())} values",
                         f"at most {MAX_CELL_DAYS:,} cells x times (x leads, x layers) per ensemble member (cut the "
                         "grid first, e.g. ncks or xarray isel)")
    for d in da.dims:
        if d not in ds.coords or ds[d].ndim != 1:
            continue
        c = ds[d].values
        kind = c.dtype.kind
        if kind == "M":
            bad = np.isnat(c)
            v = c[~bad].astype("datetime64[ns]").astype(np.int64).astype(float)
        elif kind in "fiu":
            v = c.astype(float)
            bad = ~np.isfinite(v)
        else:
            continue                            # a label coordinate (e.g. layer names): nothing to order
        if bad.any():
            raise InputError(f"{d}", f"{'NaT' if kind == 'M' else 'NaN'} at index {int(np.argmax(bad))}",
                             f"finite coordinates (variable {name!r})")
        step = np.diff(v)
        if (step == 0).any():
            k = int(np.argmax(step == 0))
            raise InputError(f"{d}", f"{c[k]} twice (index {k} and {k + 1})", f"unique coordinates (variable "
                             f"{name!r})")
        if not ((step > 0).all() or ((step < 0).all() and kind != "M")):
            raise InputError(f"{d}", "not monotone", f"coordinates that only increase{'' if kind == 'M' else ' or only decrease'} "
                             f"(variable {name!r}: sort the grid first, e.g. xarray sortby)")


def depth_from_water_equivalent(swe_m, density):
    """Snow depth, m, from the water equivalent (m of water) and the bulk snow density (kg/m3): d = SWE rho_w / rho
    (mass per area rho_w SWE = rho d)."""
    return swe_m * RHO_WATER / density


def snow_inputs(ds, mapping: dict[str, str] | None = None):
    """(depth m, density kg/m3, liquid water volume fraction, description) as DataArrays of the grid, from
    whatever the grid gives (docs/maps.md, "Input"): the depth itself or the water equivalent with the density;
    the liquid water from a liquid-water variable or, failing one, from the snow temperature
    (``wetness_from_temperature``); a layered grid (``snow_layers``) gives its bulk snow: the depth the layers'
    sum, the density and the liquid water depth-weighted. What is missing is named in one line."""
    lay = snow_layers(ds, mapping)
    if lay is not None:
        return bulk_of_layers(lay)
    v = find_variables(ds, mapping)
    desc = {r: f"{f.name} ({f.how}, {f.units or 'no units'})" for r, f in v.items()}
    if "density" not in v:
        raise InputError("density", None, "a snow density variable in the grid (CF standard_name snow_density, "
                         "ERA5-Land 'rsn', or 'density = NAME' in a mapping file)")
    rho = v["density"].data
    if "depth" in v:
        depth = v["depth"].data
        rule = "depth as given"
    elif "swe" in v:
        depth = depth_from_water_equivalent(v["swe"].data, rho)
        rule = "depth = SWE x 1000 kg/m3 / density"
    elif "swe_mass" in v:
        depth = v["swe_mass"].data / rho
        rule = "depth = snow amount (kg/m2) / density"
    else:
        raise InputError("depth", None, "a snow depth or water-equivalent variable in the grid (CF "
                         "surface_snow_thickness or lwe_thickness_of_surface_snow_amount, ERA5-Land 'sde' or "
                         "'sd', or a mapping file)")
    if "liquid_water" in v:
        with np.errstate(divide="ignore", invalid="ignore"):
            lw = v["liquid_water"].data / (RHO_WATER * depth)
        wrule = "liquid water (kg/m2) / (1000 kg/m3 x depth)"
    elif "temperature" in v:
        lw = wetness_from_temperature(checked_temperature(v["temperature"]))
        wrule = (f"from the snow temperature: below {MELT_K - WET_BAND_K:.2f} K dry (0), else moist "
                 f"({MOIST_LIQUID_WATER:.1%} by volume) (Fierz et al. 2009, liquid water content classes); "
                 f"outside {TEMPERATURE_VALID[0]:g}-{TEMPERATURE_VALID[1]:g} K a bad cell")
    else:
        lw = rho * 0.0
        wrule = "no temperature or liquid water in the grid: taken dry (0)"
    desc["depth_rule"] = rule
    desc["wetness_rule"] = wrule
    return depth, rho, lw, desc


LAYER = "layer"
"""The layer dimension of ``snow_layers``'s arrays (last, top down)."""


@dataclass(frozen=True, kw_only=True)
class Layers:
    """A layered snow grid's layers in SI, each on the grid's dimensions and LAYER (last, surface first)."""

    thickness: object
    """Layer thickness, m (0 or NaN: no layer)."""
    density: object
    """Layer density, kg/m3."""
    liquid_water: object
    """Layer liquid water, volume fraction."""
    desc: dict
    """Which variable was found how, the order and the rules (the store's input_variables)."""


def snow_layers(ds, mapping: dict[str, str] | None = None) -> Layers | None:
    """The layers of a layered snow grid (per-layer thickness and density on a layer dimension, as SNOWPACK or
    Crocus write them; docs/maps.md, "Input"), or None where the grid has no layer thickness variable. The layer
    dimension is the one whose name holds 'layer', or the mapping file's [layers] dim; the order is the mapping
    file's [layers] order, or top-down for Crocus's names (layer 1 at the surface); liquid water per layer from a
    layer liquid-water variable (kg/m2 / (1000 kg/m3 x thickness)), else from the layer temperature, else dry.
    What is missing or ambiguous is one line."""
    mapping = mapping or {}
    v = find_variables(ds, mapping, LAYER_ROLES)
    if "layer_thickness" not in v:
        if v:
            raise InputError("layer_thickness", None, f"a layer thickness variable beside {', '.join(v)} (Crocus "
                             "'SNOWDZ', or 'layer_thickness = NAME' in a mapping file)")
        return None
    if "layer_density" not in v:
        raise InputError("layer_density", None, "a layer density variable beside the layer thickness (Crocus "
                         "'SNOWRHO', or 'layer_density = NAME' in a mapping file)")
    dz = v["layer_thickness"].data
    dim = mapping.get("layer_dim") or next((d for d in dz.dims if "layer" in str(d).lower()), None)
    if dim is None or dim not in dz.dims:
        raise InputError("layer_dim", dim, f"the layer dimension of {v['layer_thickness'].name} (one of "
                         f"{', '.join(map(str, dz.dims))}: [layers] dim = NAME in a mapping file)")
    order = mapping.get("layer_order")
    if order is None:
        if v["layer_thickness"].how != "Crocus name":
            raise InputError("layer_order", None, "top-down or bottom-up: [layers] order in a mapping file (the "
                             "grid does not say which layer is at the surface)")
        order = "top-down"
        order_rule = "top-down (Crocus numbers its layers from the surface)"
    else:
        order_rule = f"{order} (mapping file)"
    for role, f in v.items():
        if dim not in f.data.dims:
            raise InputError(f"{f.name}.dims", str(f.data.dims), f"the layer dimension {dim!r} ({role})")

    def top_down(a):
        a = a.rename({dim: LAYER})
        a = a.transpose(*[d for d in a.dims if d != LAYER], LAYER)
        return a if order == "top-down" else a.isel({LAYER: slice(None, None, -1)})
    thick, rho = top_down(dz), top_down(v["layer_density"].data)
    if "layer_liquid_water" in v:
        with np.errstate(divide="ignore", invalid="ignore"):
            lw = top_down(v["layer_liquid_water"].data) / (RHO_WATER * thick)
        wrule = "per layer: liquid water (kg/m2) / (1000 kg/m3 x layer thickness)"
    elif "layer_temperature" in v:
        lw = wetness_from_temperature(top_down(checked_temperature(v["layer_temperature"])))
        wrule = (f"per layer from its temperature: below {MELT_K - WET_BAND_K:.2f} K dry (0), else moist "
                 f"({MOIST_LIQUID_WATER:.1%} by volume) (Fierz et al. 2009, liquid water content classes)")
    else:
        lw = rho * 0.0
        wrule = "no layer temperature or liquid water in the grid: taken dry (0)"
    desc = {r: f"{f.name} ({f.how}, {f.units or 'no units'})" for r, f in v.items()}
    desc.update({"layers": f"{thick.sizes[LAYER]} layers on dimension {dim!r}, {order_rule}; empty where the "
                 "thickness is 0 or missing", "wetness_rule": wrule})
    return Layers(thickness=thick, density=rho, liquid_water=lw, desc=desc)


def bulk_of_layers(lay: Layers):
    """(depth, density, liquid water, description) of the bulk snow of ``lay``: the depth the sum of the layers'
    thickness (missing where every layer is), the density the depth-weighted mean (the mass per area over the
    depth: missing where a layer of snow has none), the liquid water the depth-weighted mean (the water's volume
    over the snow's)."""
    thick = lay.thickness
    snow = thick > 0
    dz = thick.where(snow, 0.0)
    depth = dz.sum(LAYER).where(thick.notnull().any(LAYER))
    some = depth.where(depth > 0)
    rho = (dz * lay.density.where(snow, 0.0)).sum(LAYER, skipna=False) / some
    lw = (dz * lay.liquid_water.where(snow, 0.0)).sum(LAYER, skipna=False) / some
    lw = lw.where(~(snow & (lay.liquid_water == BAD_TEMPERATURE)).any(LAYER), BAD_TEMPERATURE)
    desc = dict(lay.desc)
    desc["depth_rule"] = "bulk of the layers: depth = sum of the layer thicknesses"
    desc["density_rule"] = "bulk of the layers: depth-weighted mean density (mass per area / depth)"
    desc["wetness_rule"] += "; bulk: depth-weighted mean"
    return depth, rho, lw, desc


MELT_K = 273.15
WET_BAND_K = 0.1
"""Snow within this of 0 C is taken as at the melting point, K."""
MOIST_LIQUID_WATER = 0.015
"""Liquid water of 'moist' snow, volume fraction: the middle of the ICSSG class 0-3 % (Fierz et al. 2009)."""


def wetness_from_temperature(temperature_k):
    """Liquid water volume fraction from the snow temperature, K (Fierz et al. 2009, the liquid water content
    classes: dry snow is usually below 0 C, moist snow is at 0 C): 0 below 273.05 K, 0.015 (mid-'moist') above;
    a temperature outside cells.TEMPERATURE_VALID (or missing) gives cells.BAD_TEMPERATURE (NaN), which makes the
    cell bad with that reason."""
    wet = (temperature_k >= MELT_K - WET_BAND_K) * MOIST_LIQUID_WATER
    ok = (temperature_k >= TEMPERATURE_VALID[0]) & (temperature_k <= TEMPERATURE_VALID[1])
    if hasattr(wet, "where"):
        return wet.where(ok, BAD_TEMPERATURE).where(np.isfinite(temperature_k))
    return np.where(np.isfinite(temperature_k), np.where(ok, wet, BAD_TEMPERATURE), np.nan)


CELSIUS_LOOKING = (-100.0, 30.0)
"""Values of a temperature labelled K that read as degrees Celsius: every one below TEMPERATURE_VALID (no snow is
that cold in kelvin), all within the range snow and air have in Celsius."""
SAMPLE_VALUES = 1_000_000
"""Most values of a temperature variable read to check its units against its values (its first time, strided)."""


def checked_temperature(f: FoundVariable):
    """The temperature variable ``f`` (in K) after a check of its values against its units: a variable labelled K
    whose sampled values (the first step of every non-spatial dimension, strided to SAMPLE_VALUES) all lie in
    CELSIUS_LOOKING is refused in one line (degrees Celsius labelled K: no snow is colder than 173 K, so such values
    cannot be kelvin, and taking them as bad cells would hide a mislabelled file); values merely outside
    TEMPERATURE_VALID make their cells bad (wetness_from_temperature)."""
    da = f.data
    sample = da
    for d in da.dims:
        if (d in da.coords and da[d].dtype.kind == "M") or str(d).lower().startswith(("time", "valid_time", "step")):
            sample = sample.isel({d: 0})
    per = max(1, int(round((max(1, sample.size) / SAMPLE_VALUES) ** (1.0 / max(1, sample.ndim)))))
    sample = sample.isel({d: slice(None, None, per) for d in sample.dims})
    vals = np.asarray(sample.values, dtype=float).ravel()
    vals = vals[np.isfinite(vals)]
    raw_units = f.units.strip()
    if vals.size and raw_units in ("K", "kelvin", "Kelvin", "degK", "degrees_K") and \
            CELSIUS_LOOKING[0] <= vals.min() and vals.max() <= CELSIUS_LOOKING[1]:
        raise InputError(f"{f.name}.units", raw_units, f"the units of its values ({vals.min():.4g} to "
                         f"{vals.max():.4g}: degrees Celsius, as no snow is colder than 173 K): units = 'degC'")
    return da


GRIB_SUFFIXES = (".grib", ".grib1", ".grib2", ".grb", ".grb1", ".grb2")
GEOTIFF_SUFFIXES = (".tif", ".tiff", ".geotiff")
GEOGRAPHIC_EPSG = (4326, 4258)
"""Geographic CRSs (WGS 84, ETRS89) whose latitude/longitude are taken as the map's (they differ by under a
metre, far below a grid cell)."""


def open_grid(path, what: str = "FILE"):
    """Open any grid xarray opens (NetCDF, Zarr, GRIB through cfgrib), lazily; a missing file, a GRIB file without
    cfgrib or a file xarray cannot read is one line."""
    import xarray as xr

    from .._files import check_regular
    p = Path(path)
    if not p.exists():
        raise InputError(what, str(path), "an existing NetCDF, Zarr or GRIB file")
    check_regular(p, what, folder_ok=True, noun="grid file")      # a Zarr store is a folder; no FIFO or device
    if p.suffix.lower() in GEOTIFF_SUFFIXES:
        raise InputError(what, str(path), "a NetCDF, Zarr or GRIB grid (a GeoTIFF is read only as a --slope "
                         "raster: convert it first, e.g. gdal_translate -of netCDF in.tif out.nc)")
    try:
        if p.is_dir() or p.suffix == ".zarr":
            return xr.open_zarr(p)
        if p.suffix.lower() in GRIB_SUFFIXES:
            try:
                import cfgrib  # noqa: F401
            except ImportError:
                raise InputError(what, str(path), "a GRIB file read through cfgrib, which is not installed (pip "
                                 "install 'snowwheel[maps]')") from None
            import logging
            logging.getLogger("cfgrib").setLevel(logging.CRITICAL)   # it logs a traceback per bad message
            try:
                return xr.open_dataset(p, engine="cfgrib", chunks={}, backend_kwargs={"indexpath": ""})
            except Exception as exc:  # noqa: BLE001 - ecCodes raises its own kinds (a truncated message)
                raise InputError(what, str(path), f"a GRIB file cfgrib reads ({type(exc).__name__}: "
                                 f"{' '.join(str(exc).split())[:200]})") from None
        # lazy (Dask): chunks and samples read only what they need; "auto" splits a contiguous variable into
        # chunks of some 100 MB (with {} it would be one chunk, read whole for any part of it)
        try:
            return xr.open_dataset(p, chunks="auto")
        except (NotImplementedError, ValueError):   # text variables (a map written as NetCDF): their own chunks
            return xr.open_dataset(p, chunks={})
    except InputError:
        raise
    except (OSError, ValueError, RuntimeError) as exc:
        raise InputError(what, str(path), f"a grid xarray can open ({' '.join(str(exc).split())[:200]})") from None


SLOPE_NAMES = ("slope", "slope_pct", "slope_deg", "terrain_slope")
SLOPE_REGRID = {"linear": "bilinear interpolation", "nearest": "the nearest raster cell"}
"""How a slope raster on another grid is brought to the map's cells (xarray ``interp``, through SciPy)."""


def read_slope(spec, like, space: list[str], *, regrid: str = "linear", units: str | None = None, crs=None):
    """The terrain slope as rise over run, taken uphill: None -> None (level ground); a grade ('10%', '5 deg', 0.1)
    -> that constant; a grid file -> its slope variable (named slope, or its only variable) in percent or degrees
    (its units attribute, read with pint; ``units`` where it has none), on the map's spatial dimensions ``space``
    of ``like`` (a snow DataArray): on the map's own coordinates as it is, on other coordinates that cover the
    map's cells regridded to them (``regrid``: 'linear', bilinear, or 'nearest'), else one line; a GeoTIFF
    (``geotiff_slope``) likewise. ``crs``: (EPSG code or None, what it is) of the snow grid (``crs.grid_epsg``): a
    raster in another CRS is refused. Returns (grade: float or DataArray over ``space`` on ``like``'s
    coordinates, description)."""
    from ..machines.machine import parse_grade
    if regrid not in SLOPE_REGRID:
        raise InputError("slope_regrid", regrid, "linear (bilinear) or nearest")
    if spec is None or not Path(str(spec)).exists():
        if units is not None:
            raise InputError("slope_units", units, "none without a slope raster (they are the units of a raster "
                             "that names none; a grade carries its own: 10%, 5 deg)")
    if spec is None:
        return None, "level ground (no slope given)"
    p = Path(str(spec))
    if not p.exists():
        g = parse_grade(spec)
        return g, f"constant {100 * g:g} % (rise over run {g:g})"
    if p.suffix.lower() in GEOTIFF_SUFFIXES:
        da, name = geotiff_slope(p, like, space, crs, regrid), "slope"
        if not da.attrs.get("units") and not units:
            raise InputError("slope_units", None, f"percent or degrees: the GeoTIFF {p.name} names no units "
                             "(--slope-units)")
    else:
        da, name = _grid_slope(p, like, space, crs, regrid)
    if sorted(da.dims) != sorted(space):
        raise InputError("slope", str(spec), f"a slope on the map's dimensions {tuple(space)} (variable {name!r} "
                         f"has {tuple(da.dims)})")
    given = str(da.attrs.get("units", "")).strip()
    if given and units and _slope_units(given, name) != _slope_units(units, name):
        raise InputError("slope_units", units, f"the raster's own units {given!r} (variable {name!r}) or none")
    how_reprojected = da.attrs.pop(REPROJECTED, None)
    da, how = on_map_grid(da, like, space, regrid, str(spec))
    how = how_reprojected or how
    used = given or (units or "").strip()
    fac, angle = _slope_units(used, name)
    grade = np.tan(da * fac) if angle else da * fac
    return grade, f"{name} from {p.name} ({used}{'' if given else ', as given by slope_units'}), {how}, taken uphill"


def _grid_slope(p: Path, like, space, crs, regrid: str = "linear"):
    """The slope variable of a NetCDF / Zarr raster (named slope, or its only variable): on the map's dimensions
    where it is in the snow grid's CRS, else sampled at the map's cells through pyproj (``reprojected``) where its
    grid mapping names an EPSG code and its x / y are metres or degrees."""
    from .crs import grid_epsg
    ds = open_grid(p, "slope")
    names = [v for v in ds.data_vars if str(v).lower() in SLOPE_NAMES] or \
        [v for v in ds.data_vars if "slope" in str(v).lower() or "slope" in str(ds[v].attrs.get("long_name", ""))]
    if not names and len(ds.data_vars) == 1:
        names = list(ds.data_vars)
    if len(names) != 1:
        raise InputError("slope", str(p), f"a grid with one slope variable (named slope; found "
                         f"{', '.join(map(str, ds.data_vars)) or 'none'})")
    da = ds[names[0]].squeeze(drop=True)
    xy = _raster_axes(da)
    if crs is not None and crs[0] is not None and xy is not None:
        code, _what = grid_epsg(ds, list(xy))
        if code is not None and code != crs[0] and not {code, crs[0]} <= set(GEOGRAPHIC_EPSG):
            from pyproj import CRS
            y, x = xy
            geo = CRS.from_epsg(code).is_geographic
            r = da.rename({y: "y", x: "x"}).transpose("y", "x")
            if not geo:
                r = r.assign_coords(x=r.x / _length_scale(r.x.attrs.get("units", "m"), x),
                                    y=r.y / _length_scale(r.y.attrs.get("units", "m"), y))
            return reprojected(r, code, geo, like, space, crs[0], regrid, str(p)), names[0]
    return da, names[0]


def _raster_axes(da):
    """(y, x) dimension names of a 2-D raster by CF axis kinds (projected x / y or latitude / longitude), or None."""
    from .crs import axis_kind
    if da.ndim != 2:
        return None
    kinds = {axis_kind(d, da[d].attrs if d in da.coords else {}): d for d in da.dims}
    for y, x in (("y", "x"), ("lat", "lon")):
        if y in kinds and x in kinds:
            return kinds[y], kinds[x]
    return None


REPROJECTED = "_snowwheel_reprojected"
"""Attribute key of a slope sampled at the map's cells in another CRS: how (read_slope's description)."""


def reprojected(r, raster_epsg: int, geographic: bool, like, space, map_epsg: int | None, regrid: str, what: str):
    """A raster ``r`` (dims y, x: metres, or degrees of latitude / longitude, in EPSG ``raster_epsg``) at the map's
    cell centres (``like``'s ``space`` coordinates, in EPSG ``map_epsg``; None: WGS 84 latitude / longitude):
    each centre transformed to the raster's CRS by pyproj (always x, y order) and the raster interpolated there
    (``regrid``: bilinear, or the nearest raster cell); longitudes taken to the raster's own range (-180-180 or
    0-360). A map cell outside the raster's pixel centres is one line naming both extents. Returns a DataArray
    over ``space`` on the map's coordinates, with how in attrs[REPROJECTED]."""
    import xarray as xr
    from pyproj import Transformer

    from .crs import axis_kind
    kinds = {axis_kind(d, like[d].attrs): d for d in space}
    lonlat = set(kinds) == {"lat", "lon"}
    ydim, xdim = (kinds["lat"], kinds["lon"]) if lonlat else (kinds["y"], kinds["x"])
    src = map_epsg if map_epsg is not None else 4326
    X, Y = np.meshgrid(np.asarray(like[xdim].values, dtype=float), np.asarray(like[ydim].values, dtype=float))
    if not lonlat:
        X = X / _length_scale(like[xdim].attrs.get("units", "m"), xdim)
        Y = Y / _length_scale(like[ydim].attrs.get("units", "m"), ydim)
    rx, ry = Transformer.from_crs(f"EPSG:{src}", f"EPSG:{raster_epsg}", always_xy=True).transform(X, Y)
    rx, ry = np.asarray(rx, dtype=float), np.asarray(ry, dtype=float)
    r = r.sortby("x").sortby("y")
    xs, ys = np.asarray(r.x.values, dtype=float), np.asarray(r.y.values, dtype=float)
    if geographic:    # the longitude of each centre in the raster's range
        mid = 0.5 * (xs.min() + xs.max())
        rx = rx + 360.0 * np.round((mid - rx) / 360.0)
    tol = 1e-9 * max(1.0, float(np.abs(xs).max()), float(np.abs(ys).max()))
    if not (np.isfinite(rx).all() and np.isfinite(ry).all()) or rx.min() < xs.min() - tol or \
            rx.max() > xs.max() + tol or ry.min() < ys.min() - tol or ry.max() > ys.max() + tol:
        raise InputError("slope", what, f"a slope raster covering the map's cells (its pixel centres span x "
                         f"{xs.min():.7g} to {xs.max():.7g}, y {ys.min():.7g} to {ys.max():.7g} in EPSG:"
                         f"{raster_epsg}; the map's cell centres there span x {np.nanmin(rx):.7g} to "
                         f"{np.nanmax(rx):.7g}, y {np.nanmin(ry):.7g} to {np.nanmax(ry):.7g})")
    rx, ry = np.clip(rx, xs.min(), xs.max()), np.clip(ry, ys.min(), ys.max())
    i0, i1 = max(0, int(np.searchsorted(xs, rx.min(), "right")) - 1), int(np.searchsorted(xs, rx.max(), "left")) + 1
    j0, j1 = max(0, int(np.searchsorted(ys, ry.min(), "right")) - 1), int(np.searchsorted(ys, ry.max(), "left")) + 1
    part = r.isel(x=slice(i0, i1), y=slice(j0, j1)).load()     # only the part over the map is read
    vals = part.interp(x=xr.DataArray(rx, dims=(ydim, xdim)), y=xr.DataArray(ry, dims=(ydim, xdim)), method=regrid,
                       assume_sorted=True)
    out = xr.DataArray(np.asarray(vals.values, dtype=float), dims=(ydim, xdim),
                       coords={ydim: like[ydim].values, xdim: like[xdim].values}, name="slope",
                       attrs={k: v for k, v in r.attrs.items() if k == "units"})
    out.attrs[REPROJECTED] = (f"reprojected from EPSG:{raster_epsg} to the map's cells (EPSG:{src}; each cell centre "
                              f"transformed by pyproj and the raster sampled there by {SLOPE_REGRID[regrid]}, "
                              f"{part.sizes['y']} x {part.sizes['x']} raster cells read)")
    return out.transpose(*space)


def geotiff_slope(p: Path, like, space, crs, regrid: str = "linear"):
    """A GeoTIFF slope (``maps.geotiff``, through rasterio) as a DataArray on the map's spatial dimension names: in
    EPSG:4326 or 4258 latitude/longitude on a map on latitude/longitude (its longitudes moved by 360 degrees where
    that covers the map's: -180-180 against 0-360); in a projected CRS, the map's own EPSG code (its x / y in
    metres, scaled to the map's km where its coordinates are in km). In any other CRS with an EPSG code, sampled
    at the map's cell centres through pyproj (``reprojected``)."""
    import xarray as xr

    from .crs import axis_kind
    from .geotiff import read_geotiff
    g = read_geotiff(p)
    kinds = {axis_kind(d, like[d].attrs): d for d in space}
    epsg, what = crs if crs is not None else (None, "no grid mapping")
    target = f"EPSG:{epsg}" if epsg else "the map's CRS"
    its = f"EPSG:{g.epsg}" if g.epsg else "a user-defined CRS"

    def refuse(why):
        raise InputError("slope", str(p), f"a GeoTIFF in {target} or another CRS with an EPSG code ({why}: "
                         f"reproject it, e.g. gdalwarp -t_srs {target if epsg else 'EPSG:NNNN'})")
    if epsg is None and set(kinds) != {"lat", "lon"}:
        raise InputError("slope", str(p), f"a map grid with a known CRS to match a GeoTIFF to (the snow grid has "
                         f"{what}: convert the slope to NetCDF on the grid's coordinates)")
    same = (g.geographic and g.epsg in GEOGRAPHIC_EPSG and set(kinds) == {"lat", "lon"}
            and epsg in (None, *GEOGRAPHIC_EPSG)) or (not g.geographic and g.epsg == epsg and set(kinds) == {"x", "y"})
    if not same:
        if g.epsg is None:
            refuse(f"it is in {its}")
        if not g.geographic and g.linear_units not in (None, "metre", "meter", "m"):
            raise InputError("slope", str(p), f"a GeoTIFF with coordinates in metres (its CRS's linear unit is "
                             f"{g.linear_units})")
        r = xr.DataArray(g.values, dims=("y", "x"), coords={"y": g.y, "x": g.x},
                         attrs={"units": g.units} if g.units else {})
        return reprojected(r, g.epsg, g.geographic, like, space, epsg, regrid, str(p))
    if g.geographic:
        dims, scale = (kinds["lat"], kinds["lon"]), 1.0
        lon, a = np.asarray(g.x, dtype=float), np.asarray(like[kinds["lon"]].values, dtype=float)
        for shift in (360.0, -360.0):     # a raster on -180-180 under a map on 0-360, or the other way
            if not (lon.min() <= a.min() and lon.max() >= a.max()) and \
                    (lon.min() + shift <= a.min() and lon.max() + shift >= a.max()):
                g = replace(g, x=g.x + shift)
                break
    else:
        if g.epsg != epsg or set(kinds) != {"x", "y"}:
            refuse(f"it is in {its}")
        if g.linear_units not in (None, "metre", "meter", "m"):
            raise InputError("slope", str(p), f"a GeoTIFF with coordinates in metres (its CRS's linear unit is "
                             f"{g.linear_units})")
        dims = (kinds["y"], kinds["x"])
        scale = _length_scale(like[kinds["x"]].attrs.get("units", "m"), kinds["x"])
    return xr.DataArray(g.values, dims=dims, coords={dims[0]: g.y * scale, dims[1]: g.x * scale},
                        attrs={"units": g.units} if g.units else {}, name="slope")


def _length_scale(units: str, name: str) -> float:
    """Metres to the map's coordinate units (m, km; pint)."""
    import pint
    try:
        return float(_registry().Quantity(1.0, "m").to(str(units).strip() or "m").magnitude)
    except (pint.errors.PintError, ValueError, TypeError):
        raise InputError(f"{name}.units", units, "a length (the map's projected coordinates)") from None


def on_map_grid(da, like, space: list[str], method: str, what: str):
    """``da`` (dims ``space``) on ``like``'s coordinates, loaded: as it is where its coordinates are the map's
    (within 1e-6 of the largest), else regridded by xarray's ``interp`` (``method`` linear or nearest) where they
    cover the map's cells (within that tolerance); a raster that does not cover them is one line naming both
    extents. Returns (the DataArray over ``space``, how it was brought to the map's cells)."""
    moved = []
    for dim in space:
        if dim not in da.coords:
            raise InputError("slope", what, f"a slope raster with {dim} coordinates")
        a = np.asarray(like[dim].values, dtype=float)
        b = np.asarray(da[dim].values, dtype=float)
        tol = 1e-6 * max(1.0, float(np.abs(a).max()))
        if a.shape == b.shape:                   # the map's coordinates, in its order or another
            order = np.argsort(b, kind="stable")
            at = np.clip(np.searchsorted(b[order], a), 0, b.size - 1)
            near = np.where(np.abs(b[order][np.maximum(at - 1, 0)] - a) < np.abs(b[order][at] - a),
                            np.maximum(at - 1, 0), at)
            if np.allclose(b[order][near], a, rtol=0.0, atol=tol) and np.unique(near).size == a.size:
                da = da.isel({dim: order[near]})
                continue
        lo, hi = float(b.min()), float(b.max())
        if lo > a.min() + tol or hi < a.max() - tol:
            raise InputError("slope", what, f"a slope raster covering the map's cells (its {dim} {lo:.7g} to "
                             f"{hi:.7g} does not cover the map's {a.min():.7g} to {a.max():.7g})")
        da = da.sortby(dim)
        b = np.sort(b)
        i0 = max(0, int(np.searchsorted(b, a.min(), side="right")) - 1)
        i1 = min(b.size, int(np.searchsorted(b, a.max(), side="left")) + 1)
        da = da.isel({dim: slice(i0, i1)})           # only the part over the map is read
        moved.append((dim, np.clip(a, lo, hi), b.size, lo, hi))
    da = da.transpose(*space).load()
    if moved:
        shape = " x ".join(str(da.sizes[d]) for d in space)
        da = da.interp({dim: t for dim, t, *_ in moved}, method=method, assume_sorted=True)
        how = (f"regridded to the map's cells by {SLOPE_REGRID[method]} (xarray interp, SciPy) from its "
               + ", ".join(f"{dim} {lo:.7g} to {hi:.7g} ({n} values)" for dim, _t, n, lo, hi in moved)
               + f" ({shape} cells read)")
    else:
        how = "on the map's own grid"
    return da.assign_coords({d: like[d].values for d in space}), how


def _slope_units(units: str, name: str):
    """(factor to radians or to rise over run, whether it is an angle) of a slope's units."""
    import pint
    if units in ("%", "percent", "pct"):
        return 0.01, False
    ureg = _registry()
    try:
        q = ureg.Quantity(1.0, _udunits(units.replace("degrees", "degree"))) if units else None
        if q is None or not q.dimensionless:
            raise ValueError
        root = q.to_root_units()
        if "radian" in str(root.units):
            return float(root.magnitude), True
        if units in ("1", "m/m", "m m-1"):
            return 1.0, False
        raise ValueError
    except (pint.errors.PintError, ValueError, AttributeError, TypeError):
        raise InputError(f"{name}.units", units, f"percent or degrees (a slope; variable {name!r})") from None


