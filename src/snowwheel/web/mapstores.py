"""The map stores a server was started with (``snowwheel serve --maps PATH``, docs/viz.md "The map tab"): listed, one
day's layer as compact JSON, one cell's inputs, numbers and the ``POST /api/drive`` body that solves them.

An ensemble or forecast store (a member dimension, CF ``realization``; a lead, CF ``forecast_period``) draws its
``go_class`` or ``probability_of_go`` at a chosen day and lead; a cell answers with the members' verdict counts,
its probability and one member's inputs, numbers and drive body (``member``; by default the first that is not
go, so the answer shows what stops the machine).

A store is checked when read (``maps.store.check_store``: every chunk against its marker's CRC-32, and finished);
the check is kept while none of the store's files changes (their sizes and modification times), and is run again
when one does. A damaged or unfinished store answers 409 with the check's one line; an unknown store 404; a day
or cell out of range 422 naming the field, the value and the allowed range.
"""
from __future__ import annotations

import base64
import json
import math
import os
import threading
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError

PROBABILITY = "probability_of_go"
"""The variable an ensemble map stores beside the verdict (0 to 1), drawn where the store has it."""
PROBABILITY_SCALE = 200
"""A probability layer is sent as uint8 ``round(p * 200)`` (half a percent), 255 where there is none."""
NO_VALUE = 255
MAX_LAYER_CELLS = 4_000_000
"""Most cells of one day's layer (a 2000 x 2000 grid: some 5.3 MB of base64)."""
PROBABILITY_RAMP = ((0.0, "#c62828"), (0.5, "#fdd835"), (1.0, "#2e7d32"))
"""Colour stops of the probability layer (no-go red, through yellow, to go green), linear between them."""
DRIVE_NOTE_LAYERED = ("a layered cell: the store keeps its bulk depth, density and liquid water, so the drive "
                      "answer is the bulk snow's, not the layered cover's")


class StoreError(Exception):
    """A map request that cannot be answered: HTTP ``status``, the field (``loc``) and one line."""

    def __init__(self, status: int, loc: list, msg: str, kind: str):
        super().__init__(msg)
        self.status, self.loc, self.msg, self.kind = status, loc, msg, kind


def find_stores(paths) -> dict[str, Path]:
    """name -> path of each map store under ``paths``: a path that is a map store (it has
    ``_snowwheel/manifest.json``), or a folder whose children are (each named by its folder name). A path that
    is neither, or two stores of one name, is one InputError line."""
    from ..maps.store import META
    out: dict[str, Path] = {}
    for raw in paths or ():
        p = Path(raw)
        if not p.is_dir():
            raise InputError("maps", str(p), "a map store (a Zarr folder written by snowwheel map) or a folder of "
                             "them")
        found = [p] if (p / META).is_dir() else sorted(c for c in p.iterdir() if (c / META).is_dir())
        if not found:
            raise InputError("maps", str(p), "a map store (a Zarr folder written by snowwheel map) or a folder "
                             "holding some (none found there)")
        for s in found:
            if s.name in out:
                raise InputError("maps", str(s), f"stores of distinct folder names ({s.name} is also "
                                 f"{out[s.name]})")
            out[s.name] = s.resolve()
    return out


def _signature(p: Path) -> tuple:
    """The sizes and modification times of every file in the store (changes when any is written)."""
    sig = []
    for root, dirs, files in os.walk(p):
        dirs.sort()
        for f in sorted(files):
            try:
                st = os.stat(os.path.join(root, f))
            except OSError:
                continue
            sig.append((root, f, st.st_size, st.st_mtime_ns))
    return tuple(sig)


def _ramp(p: float) -> str:
    """The probability ramp's colour at ``p`` (0 to 1)."""
    for (a, ca), (b, cb) in zip(PROBABILITY_RAMP, PROBABILITY_RAMP[1:]):
        if p <= b:
            t = (p - a) / (b - a)
            rgb = [round(int(ca[i:i + 2], 16) * (1 - t) + int(cb[i:i + 2], 16) * t) for i in (1, 3, 5)]
            return "#" + "".join(f"{c:02x}" for c in rgb)
    return PROBABILITY_RAMP[-1][1]


def _number(v) -> float | None:
    v = float(v)
    return v if math.isfinite(v) else None


def _text(v) -> str:
    return v.decode("utf-8", "replace") if isinstance(v, bytes) else str(v)


class _Opened:
    """One checked store: its dataset (classes undecoded), axes and warnings."""

    def __init__(self, name: str, path: Path):
        from ..maps.crs import axis_kind
        from ..maps.export import open_store, store_epsg, store_warnings
        self.name, self.path = name, path
        self.ds = ds = open_store(path)
        dims = list(ds["verdict_class"].dims if "verdict_class" in ds else ds["verdict"].dims)
        kinds = {d: axis_kind(d, ds[d].attrs if d in ds.coords else {}) for d in dims}
        xs = [d for d in dims if kinds[d] in ("lon", "x")]
        ys = [d for d in dims if kinds[d] in ("lat", "y")]
        if len(xs) != 1 or len(ys) != 1:
            raise InputError("store", name, "a map with one x (longitude) and one y (latitude) axis")
        self.xdim, self.ydim = xs[0], ys[0]
        from ..maps.ensemble import LEAD_STANDARD_NAME, MEMBER_STANDARD_NAME, store_dim
        self.mdim = store_dim(ds, dims, MEMBER_STANDARD_NAME)
        self.ldim = store_dim(ds, dims, LEAD_STANDARD_NAME)
        rest = [d for d in dims if d not in (self.xdim, self.ydim, self.mdim, self.ldim)]
        if len(rest) > 1:
            raise InputError("store", name, f"a map with one day axis (its verdicts have {', '.join(rest)})")
        self.tdim = rest[0] if rest else None
        self.dims = dims
        self.epsg = store_epsg(ds)
        self.times = ([str(np.datetime_as_string(t, unit="D")) if np.issubdtype(ds[self.tdim].dtype, np.datetime64)
                       else str(t) for t in ds[self.tdim].values] if self.tdim else [""])
        self.leads = ([_lead_label(v) for v in ds[self.ldim].values] if self.ldim else [])
        self.members = int(ds.sizes[self.mdim]) if self.mdim else 0
        if self.mdim:
            plain = [d for d in dims if d != self.mdim]
            self.variables = [v for v in ("go_class", PROBABILITY) if v in ds and list(ds[v].dims) == plain]
            if not self.variables:
                raise InputError("store", name, "an ensemble map with its go_class and probability_of_go (map "
                                 "it again)")
        else:
            self.variables = ["verdict_class"] + ([PROBABILITY] if PROBABILITY in ds and
                                                  list(ds[PROBABILITY].dims) == dims else [])
        self.warnings = store_warnings(ds.attrs)

    def axis(self, dim: str) -> dict:
        c = self.ds[dim]
        return {"name": dim, "units": str(c.attrs.get("units", "")),
                "values": [float(v) for v in np.asarray(c.values, dtype=float)]}

    def at(self, var: str, day: int, lead: int = 0, member: int | None = None, **cell):
        da = self.ds[var]
        if self.tdim:
            da = da.isel({self.tdim: day})
        if self.ldim and self.ldim in da.dims:
            da = da.isel({self.ldim: lead})
        if self.mdim and self.mdim in da.dims and member is not None:
            da = da.isel({self.mdim: member})
        if cell:
            da = da.isel(cell)
        return da.transpose(*[d for d in (self.mdim, self.ydim, self.xdim) if d in da.dims]).values


def _lead_label(v) -> str:
    """A forecast lead as the page shows it ('+1 day', '+36 h')."""
    td = np.timedelta64(v, "s").astype(int) if np.issubdtype(np.asarray(v).dtype, np.timedelta64) else None
    if td is None:
        return str(v)
    hours = td / 3600.0
    if hours % 24 == 0:
        d = int(hours // 24)
        return f"+{d} day{'s' if d != 1 else ''}"
    return f"+{hours:g} h"


class MapStores:
    """The stores of one server, each checked when read (and again after any of its files changes)."""

    def __init__(self, paths=()):
        self.paths = find_stores(paths)
        self._open: dict[str, tuple[tuple, _Opened]] = {}
        self._lock = threading.Lock()

    def names(self) -> list[str]:
        return sorted(self.paths)

    def get(self, name: str) -> _Opened:
        """The checked store ``name``; StoreError 404 where the server has none of that name, 409 where the
        check refuses it."""
        from ..maps.store import check_store
        if name not in self.paths:
            allowed = ", ".join(self.names()) or "none: the server was started without --maps"
            raise StoreError(404, ["path", "store"], str(InputError("store", name, f"one of {allowed}")),
                             "map_store.unknown")
        path = self.paths[name]
        sig = _signature(path)
        with self._lock:
            hit = self._open.get(name)
            if hit is not None and hit[0] == sig:
                return hit[1]
        try:
            check_store(path, what="store")
            opened = _Opened(name, path)
        except InputError as exc:
            with self._lock:
                self._open.pop(name, None)
            raise StoreError(409, ["path", "store"], str(exc), "map_store.unsound") from None
        with self._lock:
            self._open[name] = (sig, opened)
        return opened

    def listing(self) -> list[dict]:
        """Every store: its name, machine, days, shape and layers, or the one line that refuses it."""
        out = []
        for name in self.names():
            try:
                s = self.get(name)
            except StoreError as exc:
                out.append({"name": name, "ok": False, "error": exc.msg})
                continue
            a = s.ds.attrs
            out.append({"name": name, "ok": True, "title": str(a.get("title", "")),
                        "machine": str(a.get("machine", "")),
                        "method": str(a.get("method", "")), "passes": int(a.get("passes", 1)),
                        "days": s.times, "x": s.xdim, "y": s.ydim, "crs_epsg": s.epsg,
                        "shape": {s.ydim: int(s.ds.sizes[s.ydim]), s.xdim: int(s.ds.sizes[s.xdim])},
                        "variables": s.variables, "warnings": s.warnings, "leads": s.leads,
                        "members": s.members})
        return out

    @staticmethod
    def _day(s: _Opened, day: int) -> None:
        n = len(s.times)
        if not 0 <= day < n:
            span = f"{s.times[0]} to {s.times[-1]}" if s.tdim else "a store without a time axis"
            raise StoreError(422, ["query", "day"], str(InputError("day", day, f"0 to {n - 1} (the store's {n} "
                             f"day{'s' if n > 1 else ''}: {span})")), "map.day")

    @staticmethod
    def _index(s: _Opened, field: str, value: int | None, n: int, what: str) -> None:
        if value is None:
            return
        if n == 0 and value != 0:
            raise StoreError(422, ["query", field], str(InputError(field, value, f"0 or absent (the store has no "
                             f"{what})")), f"map.{field}")
        if n and not 0 <= value < n:
            raise StoreError(422, ["query", field], str(InputError(field, value, f"0 to {n - 1} (the store's {n} "
                             f"{what})")), f"map.{field}")

    def layer(self, name: str, day: int, var: str | None = None, lead: int = 0) -> dict:
        """One day's layer (at forecast ``lead``, an index): the axes, the class (or probability) of each cell
        as base64 uint8 in row-major (y, x) order, the legend and the store's warnings."""
        from ..maps.classes import CLASS_FILL
        s = self.get(name)
        self._day(s, day)
        self._index(s, "lead", lead, len(s.leads), "forecast leads")
        var = var or s.variables[-1]
        if var not in s.variables:
            raise StoreError(422, ["query", "var"], str(InputError("var", var, "one of " + ", ".join(s.variables))),
                             "map.var")
        ny, nx = int(s.ds.sizes[s.ydim]), int(s.ds.sizes[s.xdim])
        if ny * nx > MAX_LAYER_CELLS:
            raise StoreError(422, ["path", "store"], str(InputError("store", name, f"a map of at most "
                             f"{MAX_LAYER_CELLS} cells a day for the page (it has {ny * nx}: crop it)")),
                             "map.too_large")
        a = s.at(var, day, lead)
        out = {"store": name, "day": day, "date": s.times[day], "days": len(s.times), "var": var,
               "lead": lead if s.leads else None, "lead_label": s.leads[lead] if s.leads else "",
               "members": s.members,
               "x": s.axis(s.xdim), "y": s.axis(s.ydim), "crs_epsg": s.epsg,
               "encoding": "base64 of uint8, row-major (y, x): row k is y.values[k]; 255 = no value",
               "warnings": s.warnings}
        if var != PROBABILITY:   # a class with CF flags: verdict_class, or an ensemble's go_class
            codes = np.asarray(a).astype(np.uint8)
            attrs = s.ds[var].attrs
            means = str(attrs.get("flag_meanings", "")).split()
            texts = [t.strip() for t in str(attrs.get("flag_texts", "")).split("|")]
            colours = str(attrs.get("flag_colors", "")).split()
            values = [int(v) for v in np.atleast_1d(attrs.get("flag_values", range(len(means))))]
            out["legend"] = [{"value": v, "meaning": m, "text": texts[k] if k < len(texts) else m,
                              "colour": colours[k] if k < len(colours) else "#000000",
                              "cells": int((codes == v).sum())} for k, (v, m) in enumerate(zip(values, means))]
            out["no_value_cells"] = int((codes == CLASS_FILL).sum())
        else:
            p = np.asarray(a, dtype=float)
            ok = np.isfinite(p) & (p >= 0) & (p <= 1)
            codes = np.full(p.shape, NO_VALUE, dtype=np.uint8)
            codes[ok] = np.round(p[ok] * PROBABILITY_SCALE).astype(np.uint8)
            out["scale"] = 1.0 / PROBABILITY_SCALE
            out["units"] = str(s.ds[var].attrs.get("units", "1"))
            out["legend"] = [{"value": round(v * PROBABILITY_SCALE), "meaning": f"p = {v:g}",
                              "text": f"probability of go {v:.0%}", "colour": _ramp(v)}
                             for v in (0.0, 0.25, 0.5, 0.75, 1.0)]
            out["ramp"] = [{"p": q, "colour": c} for q, c in PROBABILITY_RAMP]
            out["no_value_cells"] = int((~ok).sum())
        out["classes"] = base64.b64encode(np.ascontiguousarray(codes).tobytes()).decode("ascii")
        return out

    def cell(self, name: str, day: int, x: int, y: int, lead: int = 0, member: int | None = None) -> dict:
        """One cell's verdict, reason, inputs and numbers, and the POST /api/drive body of its inputs (or why
        there is none); on an ensemble store those of one ``member`` (default: the first that is not go), with
        the members' verdict counts and the cell's probability of go."""
        from ..maps.cells import NUMBERS, UNITS
        from ..maps.classes import INPUTS
        s = self.get(name)
        self._day(s, day)
        self._index(s, "lead", lead, len(s.leads), "forecast leads")
        self._index(s, "member", member, s.members, "ensemble members")
        for field, val, dim in (("x", x, s.xdim), ("y", y, s.ydim)):
            n = int(s.ds.sizes[dim])
            if not 0 <= val < n:
                raise StoreError(422, ["query", field], str(InputError(field, val, f"0 to {n - 1} (the index "
                                 f"along {dim}, {n} cells)")), "map.cell")
        at = {s.xdim: x, s.ydim: y}
        ensemble: dict[str, Any] = {}
        if s.mdim:
            verdicts = [_text(v) for v in s.at("verdict", day, lead, None, **at)]
            if member is None:
                member = next((k for k, v in enumerate(verdicts) if v != "go"), 0)
            counts = {v: verdicts.count(v) for v in dict.fromkeys(verdicts)}
            ensemble = {"members": s.members, "member": {"index": member, "name": s.mdim,
                                                          "value": _number(s.ds[s.mdim].values[member])},
                        "member_verdicts": counts, "lead": lead, "lead_label": s.leads[lead] if s.leads else ""}
            for v in ("members_solved", "go_class"):
                if v in s.ds:
                    ensemble[v] = int(s.at(v, day, lead, **at).item())
            if "go_class" in s.ds:
                gtexts = [t.strip() for t in str(s.ds["go_class"].attrs.get("flag_texts", "")).split("|")]
                g = ensemble["go_class"]
                ensemble["go_class"] = {"value": g, "text": gtexts[g] if g < len(gtexts) else "",
                                        "rule": str(s.ds["go_class"].attrs.get("go_rule", ""))}
        pick = lambda v: s.at(v, day, lead, member, **at).item()  # noqa: E731
        verdict = _text(pick("verdict"))
        inputs = {k: {"value": _number(pick(k)), "units": INPUTS[k][0], "long_name": INPUTS[k][1]}
                  for k in INPUTS if k in s.ds}
        numbers = {k: {"value": _number(pick(k)), "units": UNITS[k]} for k in NUMBERS if k in s.ds}
        place = {f: {"name": d, "value": float(s.ds[d].values[k]), "units": str(s.ds[d].attrs.get("units", ""))}
                 for f, d, k in (("x", s.xdim, x), ("y", s.ydim, y))}
        out: dict[str, Any] = {
            "store": name, "day": day, "date": s.times[day], "x_index": x, "y_index": y, **place,
            "machine": str(s.ds.attrs.get("machine", "")), "passes": int(s.ds.attrs.get("passes", 1)),
            "method": str(s.ds.attrs.get("method", "")), "verdict": verdict, "reason": _text(pick("reason")),
            "inputs": inputs, "numbers": numbers, "warnings": s.warnings, **ensemble}
        if "warning_flags" in s.ds:
            from ..maps.classes import warning_texts
            flags = int(pick("warning_flags"))
            out["warning_flags"] = flags
            out["warnings"] = [f"this cell: {t}" for t in warning_texts(flags)] + list(s.warnings)
        if "reason_class" in s.ds:
            rc = int(pick("reason_class"))
            texts = [t.strip() for t in str(s.ds["reason_class"].attrs.get("flag_texts", "")).split("|")]
            out["reason_class"] = {"value": rc, "text": texts[rc] if rc < len(texts) else ""}
        if PROBABILITY in s.variables:
            out[PROBABILITY] = _number(pick(PROBABILITY))
        out["drive_request"], out["drive_note"] = drive_request(s, verdict, inputs)
        return out


def drive_request(s: _Opened, verdict: str, inputs: dict) -> tuple[dict | None, str]:
    """The POST /api/drive body that solves a cell's inputs with the full model (its machine by built-in name,
    the snow the map estimates from its density and liquid water, ``maps.cells.cell_snow``, as a snow file's
    text, its depth, slope and passes), and a note; (None, why) for a cell without valid inputs or a machine
    the API cannot name."""
    import tomli_w

    from ..machines import builtin_names
    from ..maps.cells import SOLVED, cell_snow
    from ..maps.roads import store_machine
    if verdict not in SOLVED:
        return None, f"no drive answer: the cell is {verdict} (no valid snow input to solve)"
    vals = {k: inputs.get(k, {}).get("value") for k in ("snow_depth_m", "snow_density_kg_m3", "liquid_water",
                                                         "slope_pct")}
    if any(v is None for v in vals.values()):
        missing = ", ".join(k for k, v in vals.items() if v is None)
        return None, f"no drive answer: the store keeps no {missing} for this cell"
    name = str(s.ds.attrs.get("machine", ""))
    if name not in builtin_names():
        return None, (f"no drive answer: the store's machine {name!r} is not a built-in one (POST /api/drive with "
                      "its machine file's text as machine_toml)")
    try:
        store_machine(s.ds, s.name)
    except InputError:
        return None, (f"no drive answer: the built-in {name} has changed since this map was made (its "
                      "machine_definition differs)")
    snow = cell_snow(vals["snow_density_kg_m3"], vals["liquid_water"])
    body = {"machine": name, "snow_toml": tomli_w.dumps(snow.to_dict()), "depth_m": vals["snow_depth_m"],
            "slope_pct": vals["slope_pct"], "passes": int(s.ds.attrs.get("passes", 1))}
    note = ("the full model (machines.drive) on the cell's inputs: the snow estimated from its density and liquid "
            "water as the map does (estimate_snow, grain RG)")
    try:
        desc = json.loads(s.ds.attrs.get("input_variables", "{}"))
    except (TypeError, ValueError):
        desc = {}
    if isinstance(desc, dict) and "layers_method" in desc:
        note += "; " + DRIVE_NOTE_LAYERED
    return body, note
