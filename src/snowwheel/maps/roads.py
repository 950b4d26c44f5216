"""Strip roads on a map (docs/maps.md, "Strip roads"): each line of a GeoPackage or GeoJSON cut into segments of a
stated length, the map's cells under each segment found, and the segment given the verdict of its worst cell, the
limiting reason and where that cell is (geopandas, pyproj).

A segment's cells are those nearest to points along it at most a quarter of a cell apart (and never more than a
tenth of the segment), taken in the map's CRS; its worst cell is the one of the most severe verdict (no-go, then
failed, bad, go, no-snow) and among those the least spare drawbar pull. Segment lengths are measured in the
local UTM zone of the roads (pyproj), so they are metres whatever the roads' CRS.

On an ensemble map (a member dimension, CF ``realization``) a segment gets its probability of go: a machine gets
through a segment in a member only where every cell under it is go in that member, so the probability is the
share of the members whose most severe cell along the segment is go, among the members the model solved there
(go, no-go or failed, as the map's own ``probability_of_go``). It is at most the probability of its worst cell
(the members that fail in different cells add up), and its verdict is go where the map's rule (``--go-if``)
holds on it. The worst cell is the cell of the least probability, its reason the most frequent among its
members' no-go. A forecast map's lead (CF ``forecast_period``) is chosen by ``lead`` (nearest; the first by
default).

With a DEM (a GeoTIFF of elevations in metres, any CRS) each segment gets its own grade along the line, the rise
from its start to its end over its length (elevations bilinear between the DEM's pixel centres), and with
``exact`` the full model (machines.drive) on its worst cell's stored inputs at that grade, driven both ways: in
the line's direction and against it (a strip road is driven out empty and back loaded, or the other way).

Warnings travel with the segments: each carries the OR of the ``warning_flags`` of the cells under it (every
member's, on an ensemble map) and their texts, and the map's own warnings (maps.export.store_warnings) are in
the summary and, in a GeoPackage, the layer's metadata.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ..errors import InputError
from .cells import SOLVED, VERDICTS
from .classes import CLASS_FILL, REASON_MEANINGS, warning_texts

SEVERITY = ("no-go", "failed", "bad", "go", "no-snow")
"""Verdicts from the most severe: a segment's verdict is that of its most severe cell."""
ROAD_SUFFIXES = (".gpkg", ".geojson", ".json")


def _cut(line, length: float):
    """(start m, end m, piece) of ``line`` (metric CRS) cut into pieces of ``length`` (the last the rest)."""
    from shapely.ops import substring
    total = line.length
    n = max(1, math.ceil(total / length - 1e-9))
    return [(k * length, min((k + 1) * length, total), substring(line, k * length, min((k + 1) * length, total)))
            for k in range(n)]


def _nearest(coord: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Index of the nearest of the (monotonic) cell centres ``coord`` to each value, and whether the value lies
    on the grid (within half a cell of a centre)."""
    step = np.abs(np.diff(coord)).mean() if coord.size > 1 else 1.0
    idx = np.abs(values[:, None] - coord[None, :]).argmin(axis=1)
    return idx, np.abs(values - coord[idx]) <= 0.5 * step + 1e-9


def _pick_lead(da, lead_dim: str | None, lead: str | None):
    """``da`` at the forecast lead nearest to ``lead`` (a duration: '24h', '2 days'; None: the first); (da, label)."""
    import pandas as pd
    if lead_dim is None or lead_dim not in da.dims:
        if lead is not None and lead_dim is None:
            raise InputError("lead", lead, "none on a map without forecast leads")
        return da, ""
    if lead is None:
        da = da.isel({lead_dim: 0})
    else:
        try:
            want = pd.Timedelta(lead)
        except (ValueError, TypeError):
            raise InputError("lead", lead, "a duration such as 24h or '2 days'") from None
        da = da.sel({lead_dim: np.timedelta64(want.value, "ns")}, method="nearest")
    return da, f"+{pd.Timedelta(da[lead_dim].values)}"


def _ensemble_segment(cells, arr, rule, severity_rank) -> dict:
    """The columns of a segment on an ensemble map from its ``cells`` (arrays member-first): the probability that
    every cell under it is go in a member, its standard error, the members solved, the verdict by ``rule`` and the
    worst cell (least probability) with its most frequent no-go reason."""
    from collections import Counter
    v = np.stack([arr["verdict"][(slice(None), *c)] for c in cells], axis=1).astype(str)   # (members, cells)
    rank = np.vectorize(lambda x: severity_rank.get(x, 0))(v)
    seg = v[np.arange(v.shape[0]), rank.argmin(axis=1)]          # each member's most severe cell verdict
    n = int(np.isin(seg, SOLVED).sum())
    go = int((seg == "go").sum())
    p = go / n if n else math.nan
    cell_p = np.array([float(arr["probability_of_go"][c]) for c in cells])
    worst = int(np.nanargmin(cell_p)) if np.isfinite(cell_p).any() else int(rank.min(axis=0).argmin())
    c = cells[worst]
    member_v = v[:, worst]
    pool = [m for m in range(v.shape[0]) if member_v[m] != "go"] or list(range(v.shape[0]))
    reason = {m: int(arr["reason_class"][(m, *c)]) for m in pool}
    rc = Counter(reason.values()).most_common(1)[0][0]
    first = next(m for m in pool if reason[m] == rc)
    spare = np.array([float(arr["spare_drawbar_pull_N"][(m, *c)]) for m in range(v.shape[0])])
    solved = np.isin(member_v, SOLVED) & np.isfinite(spare)
    verdict = ("go" if bool(rule.holds(p)) else "no-go") if n else min(set(seg), key=lambda x: severity_rank.get(x, 0))
    return {"verdict": verdict, "reason_class": rc, "reason_name": REASON_MEANINGS[rc] if rc < len(REASON_MEANINGS)
            else "", "reason": f"member {first}: {arr['reason'][(first, *c)]}",
            "probability_of_go": p, "probability_of_go_standard_error": math.sqrt(p * (1 - p) / n) if n else math.nan,
            "members_solved": n, "members": int(v.shape[0]), "go_rule": rule.text,
            "worst_cell_probability_of_go": float(cell_p[worst]),
            "spare_drawbar_pull_N": float(np.median(spare[solved])) if solved.any() else math.nan,
            "go_cells": int(np.sum(rule.holds(cell_p))),
            "no_go_cells": int(np.sum(np.isfinite(cell_p) & ~rule.holds(cell_p))), "worst": c}


DEM_UNITS = ("", "m", "metre", "meter", "metres", "meters")
"""Elevation units a DEM may declare (its band's unit type); none declared is taken as metres."""


def segment_flags(flags: np.ndarray, cells) -> int:
    """The OR of the ``warning_flags`` of ``cells`` (member-first arrays: every member), cells not written (255)
    left out: every warning of the chain on some cell under a segment."""
    v = np.stack([flags[(Ellipsis, *c)] for c in cells], axis=-1).astype(np.uint8).ravel()
    return int(np.bitwise_or.reduce(v[v != CLASS_FILL], initial=0))


def _dem_sampler(path):
    """elevation(x, y in the DEM's CRS) -> m (bilinear between pixel centres, NaN off the DEM), and the DEM's EPSG."""
    from scipy.interpolate import RegularGridInterpolator

    from .geotiff import read_geotiff
    g = read_geotiff(path, field="dem")
    if g.units.lower() not in DEM_UNITS:
        raise InputError("dem", str(path), f"elevations in metres (its band's unit is {g.units!r})")
    if g.epsg is None:
        raise InputError("dem", str(path), "a DEM whose CRS has an EPSG code")
    y, vals = (g.y[::-1], g.values[::-1]) if g.y[0] > g.y[-1] else (g.y, g.values)
    f = RegularGridInterpolator((y, g.x), vals, bounds_error=False, fill_value=np.nan)
    return (lambda x, yy: f(np.c_[np.asarray(yy, dtype=float), np.asarray(x, dtype=float)])), g.epsg


def store_machine(ds, store):
    """The Machine a map store was made with: its built-in machine, where the built-in still has the stored
    definition; else one InputError line."""
    import json

    from ..machines import builtin_names, resolve_machine
    name = str(ds.attrs.get("machine", ""))
    if name not in builtin_names():
        raise InputError("exact", str(store), f"a map of a built-in machine (this one's is {name!r})")
    m = resolve_machine(name)
    try:
        stored = json.loads(ds.attrs.get("machine_definition", "null"))
    except (TypeError, ValueError):
        stored = None
    if stored is not None and json.loads(json.dumps(m.to_dict())) != stored:
        raise InputError("exact", str(store), f"a map whose machine {name} is today's (the built-in has changed "
                         "since the map was made: map it again)")
    return m


def _exact(machine, arr, c, grade: float, passes: int) -> dict:
    """The full model on cell ``c``'s stored inputs at ``grade`` and at ``-grade``: the exact_* columns."""
    from .cells import CellInput, machine_cell
    out = {}
    for tag, g in (("", grade), ("_reverse", -grade)):
        r = machine_cell(machine, CellInput(depth=float(arr["snow_depth_m"][c]),
                                            density=float(arr["snow_density_kg_m3"][c]),
                                            liquid_water=float(arr["liquid_water"][c]), slope=g, passes=passes))
        out.update({f"exact_verdict{tag}": r["verdict"], f"exact_reason{tag}": r["reason"],
                    f"exact_spare_drawbar_pull_N{tag}": float(r["spare_drawbar_pull_N"])})
    return out


def road_verdicts(roads, store, output, *, segment_length: float = 100.0, time: str | None = None,
                  lead: str | None = None, dem=None, exact: bool = False) -> dict:
    """Per segment of ``segment_length`` metres of each line in the file ``roads``: the verdict, the limiting
    reason and the worst cell of the map store ``store`` at ``time`` (nearest step; None: the first) and, on a
    forecast map, ``lead`` (nearest; None: the first), written to ``output`` (.gpkg or .geojson, temporary file
    and rename); on an ensemble map also the segment's probability of go; with ``dem`` each segment's grade and,
    with ``exact``, the full model at it both ways (module docstring); returns a summary."""
    import geopandas as gpd
    import pandas as pd
    from pyproj import Transformer
    from shapely.geometry import LineString, MultiLineString

    from .crs import axis_kind
    from .export import open_store, pick_time, store_epsg, store_warnings

    output = Path(output)
    if output.suffix.lower() not in ROAD_SUFFIXES or Path(roads).suffix.lower() not in ROAD_SUFFIXES:
        raise InputError("roads", f"{roads} -> {output}", "GeoPackage (.gpkg) or GeoJSON (.geojson) files")
    if not (isinstance(segment_length, (int, float)) and 1.0 <= segment_length <= 1e5):
        raise InputError("segment_length", segment_length, "1 to 100000 m")
    try:
        gdf = gpd.read_file(roads)
    except Exception as exc:  # noqa: BLE001  (pyogrio's errors: a file that is not a vector layer)
        raise InputError("roads", str(roads), f"a GeoPackage or GeoJSON of lines ({exc})") from None
    if gdf.crs is None:
        raise InputError("roads", str(roads), "lines in a stated CRS (the file names none)")
    ds = open_store(store)
    epsg = store_epsg(ds)
    if epsg is None:
        raise InputError("STORE", str(store), "a map store that names its CRS (a grid mapping with an EPSG code)")
    from .ensemble import LEAD_STANDARD_NAME, MEMBER_STANDARD_NAME, parse_go_rule, store_dim
    member = store_dim(ds, ds["verdict"].dims, MEMBER_STANDARD_NAME) if "verdict" in ds else None
    lead_dim = store_dim(ds, ds["verdict"].dims, LEAD_STANDARD_NAME) if "verdict" in ds else None
    if exact and dem is None:
        raise InputError("exact", True, "with --dem (the full model at each segment's own grade)")
    if exact and member:
        raise InputError("exact", str(store), "a map without ensemble members (solve a member's map exactly)")
    names = ["verdict", "reason", "verdict_class", "reason_class", "spare_drawbar_pull_N", "warning_flags"]
    if member is not None:
        names += ["probability_of_go", "go_class"]
    if exact:
        names += ["snow_depth_m", "snow_density_kg_m3", "liquid_water"]   # the worst cell's inputs, solved again
    layers = {}
    for v in names:
        if v not in ds:
            raise InputError("STORE", str(store), f"a map store of today's layout (it has no {v}: map it again)")
        da, lead_label = _pick_lead(ds[v], lead_dim, lead)
        layers[v], label = pick_time(da, time, keep=(member,) if member else ())
        if member in layers[v].dims:
            layers[v] = layers[v].transpose(member, ...)
    label = f"{label} {lead_label}".strip()
    rule = parse_go_rule(str(ds["go_class"].attrs.get("go_rule", "probability >= 0.9"))) if member else None
    machine = store_machine(ds, store) if exact else None
    elevation, dem_epsg = _dem_sampler(dem) if dem is not None else (None, None)
    dims = [d for d in layers["verdict"].dims if d != member]
    kinds = {d: axis_kind(d, ds[d].attrs if d in ds.coords else {}) for d in dims}
    xd = next(d for d in dims if kinds[d] in ("lon", "x"))
    yd = next(d for d in dims if kinds[d] in ("lat", "y"))
    arr = {k: (a.transpose(member, yd, xd) if member in a.dims else a.transpose(yd, xd)).values
           for k, a in layers.items()}
    xs, ys = ds[xd].values.astype(float), ds[yd].values.astype(float)
    lonlat = kinds[xd] == "lon"
    step_cell = min(np.abs(np.diff(xs)).mean() if xs.size > 1 else 1.0,
                    np.abs(np.diff(ys)).mean() if ys.size > 1 else 1.0)
    utm = gdf.estimate_utm_crs()
    metric = gdf.to_crs(utm)
    to_map = Transformer.from_crs(utm, f"EPSG:{epsg}", always_xy=True)
    to_dem = Transformer.from_crs(utm, f"EPSG:{dem_epsg}", always_xy=True) if dem_epsg else None
    back = Transformer.from_crs(utm, gdf.crs, always_xy=True)
    # the smaller cell side in metres (a degree of latitude is about 111 km, of longitude that times cos(lat))
    cell_m = step_cell * (111_000.0 * math.cos(math.radians(float(np.mean(ys)))) if lonlat else 1.0)
    rank = {v: SEVERITY.index(v) for v in SEVERITY}
    rows, geoms = [], []
    keep = [c for c in gdf.columns if c != gdf.geometry.name]
    for i, geom in enumerate(metric.geometry):
        parts = list(geom.geoms) if isinstance(geom, MultiLineString) else [geom]
        if not all(isinstance(p, LineString) for p in parts):
            raise InputError("roads", f"feature {i}: {geom.geom_type}", "lines (LineString or MultiLineString)")
        for part_no, line in enumerate(parts):
            for seg_no, (a, b, piece) in enumerate(_cut(line, float(segment_length))):
                n_pts = max(2, math.ceil(piece.length / max(min(0.25 * cell_m, 0.1 * segment_length), 1e-6)) + 1)
                pts = [piece.interpolate(t, normalized=True) for t in np.linspace(0.0, 1.0, n_pts)]
                px, py = to_map.transform(np.array([p.x for p in pts]), np.array([p.y for p in pts]))
                px = np.asarray(px, dtype=float)
                if lonlat and xs.max() > 180.0:           # a map on 0-360 longitudes
                    px = np.mod(px, 360.0)
                elif lonlat:
                    px = (px + 180.0) % 360.0 - 180.0
                ix, okx = _nearest(xs, px)
                iy, oky = _nearest(ys, np.asarray(py, dtype=float))
                on = okx & oky
                cells = sorted(set(zip(iy[on].tolist(), ix[on].tolist())))
                base = {c: gdf.iloc[i][c] for c in keep}
                row = {**base, "road": i, "part": part_no, "segment": seg_no, "start_m": a, "end_m": b,
                       "length_m": b - a, "time": label, "cells": len(cells),
                       "off_map_share": float(1.0 - on.mean())}
                if not cells:
                    row.update(verdict="off-map", verdict_class=CLASS_FILL, reason_class=CLASS_FILL,
                               reason_name="off_map", reason="no map cell under this segment",
                               worst_cell_x=math.nan, worst_cell_y=math.nan, spare_drawbar_pull_N=math.nan,
                               go_cells=0, no_go_cells=0, warning_flags=0, warnings="")
                    if member:
                        row.update(probability_of_go=math.nan, probability_of_go_standard_error=math.nan,
                                   members_solved=0, members=int(arr["verdict"].shape[0]), go_rule=rule.text,
                                   worst_cell_probability_of_go=math.nan)
                elif member:
                    e = _ensemble_segment(cells, arr, rule, rank)
                    c = e.pop("worst")
                    row.update(e, verdict_class=VERDICTS.index(e["verdict"]), worst_cell_x=float(xs[c[1]]),
                               worst_cell_y=float(ys[c[0]]))
                else:
                    vs = [str(arr["verdict"][c]) for c in cells]
                    spare = [float(arr["spare_drawbar_pull_N"][c]) for c in cells]
                    worst = min(range(len(cells)), key=lambda k: (rank.get(vs[k], 0),
                                                                   spare[k] if math.isfinite(spare[k]) else -math.inf))
                    c = cells[worst]
                    rc = int(arr["reason_class"][c])
                    row.update(verdict=vs[worst], verdict_class=int(arr["verdict_class"][c]), reason_class=rc,
                               reason_name=REASON_MEANINGS[rc] if rc < len(REASON_MEANINGS) else "",
                               reason=str(arr["reason"][c]), worst_cell_x=float(xs[c[1]]),
                               worst_cell_y=float(ys[c[0]]), spare_drawbar_pull_N=spare[worst],
                               go_cells=vs.count("go"), no_go_cells=vs.count("no-go"))
                if cells:
                    flags = segment_flags(arr["warning_flags"], cells)
                    row.update(warning_flags=flags, warnings="; ".join(warning_texts(flags)))
                if elevation is not None:
                    ends = np.asarray(piece.coords)[[0, -1]]
                    dx, dy = to_dem.transform(ends[:, 0], ends[:, 1])
                    z0, z1 = (float(v) for v in elevation(dx, dy))
                    grade = (z1 - z0) / (b - a) if b > a else math.nan
                    ok_dem = math.isfinite(grade)
                    row.update(elevation_start_m=z0, elevation_end_m=z1, slope_pct=100.0 * grade if ok_dem
                               else math.nan, dem_note="" if ok_dem else "the segment's ends are not both on the DEM")
                    if exact:
                        if ok_dem and row["verdict"] in SOLVED:
                            row.update(_exact(machine, arr, c, grade, int(ds.attrs.get("passes", 1))))
                        else:
                            why = ("off the DEM" if not ok_dem else f"the worst cell is {row['verdict']}")
                            row.update({f"exact_verdict{t}": "not-solved" for t in ("", "_reverse")},
                                       **{f"exact_reason{t}": f"not solved: {why}" for t in ("", "_reverse")},
                                       **{f"exact_spare_drawbar_pull_N{t}": math.nan for t in ("", "_reverse")})
                rows.append(row)
                gx, gy = back.transform(*np.asarray(piece.coords).T)
                geoms.append(LineString(np.c_[gx, gy]))
    out = gpd.GeoDataFrame(pd.DataFrame(rows), geometry=geoms, crs=gdf.crs)
    out.attrs = {}
    map_warnings = store_warnings(ds.attrs)
    output.parent.mkdir(parents=True, exist_ok=True)
    tmp = output.with_name(f".{output.stem}.writing{output.suffix}")
    tmp.unlink(missing_ok=True)
    try:
        if output.suffix.lower() == ".gpkg":
            out.to_file(tmp, driver="GPKG", layer="segments",
                        layer_metadata={"warnings": json.dumps(map_warnings), "map": str(store)})
        else:
            out.to_file(tmp, driver="GeoJSON")
        tmp.replace(output)
    finally:
        tmp.unlink(missing_ok=True)
    counts = {v: int((out["verdict"] == v).sum()) for v in (*VERDICTS, "off-map")}
    summary = {"output": str(output), "roads": int(len(gdf)), "segments": int(len(out)), "time": label,
               "segment_length_m": float(segment_length), "counts": counts,
               "length_m": {v: float(out.loc[out["verdict"] == v, "length_m"].sum()) for v in counts if counts[v]},
               "segments_with_warnings": int((out["warning_flags"] > 0).sum()), "warnings": map_warnings}
    if exact:
        summary["exact"] = {tag: {v: int((out[f"exact_verdict{tag}"] == v).sum()) for v in (*SOLVED, "not-solved")}
                            for tag in ("", "_reverse")}
    if member:
        p = out["probability_of_go"].to_numpy(dtype=float)
        summary.update(members=int(arr["verdict"].shape[0]), go_rule=rule.text,
                       probability_of_go={"min": float(np.nanmin(p)) if np.isfinite(p).any() else None,
                                          "length_weighted_mean": float(np.nansum(p * out["length_m"]) / out.loc[
                                              np.isfinite(p), "length_m"].sum()) if np.isfinite(p).any() else None})
    return summary
