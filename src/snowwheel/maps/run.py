"""The chunked map run: grid in, map out (docs/maps.md).

The cells are cut into chunks of whole latitude rows (all times); each chunk is computed as one task on the sweeps'
executors (this process, a process pool, a local Dask cluster or any Dask scheduler:
``snowwheel.sweeps.runner.executor``), which also encodes its Zarr (format 2) chunk files; this process alone writes
them and then marks the chunk done with a CRC-32 of every chunk file (the store's layout, creation, writing and
finishing: ``maps.store``); the store is held by ``sweeps.lock.StoreLock`` while written. ``resume=True`` verifies
every marked chunk against its checksums and computes the others, so a killed run resumed gives the same map.
"""
from __future__ import annotations

import collections
import functools
import hashlib
import importlib
import itertools
import json
import math
import os
import shutil
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import __version__
from .._files import check_not_input
from ..errors import InputError
from .cells import NEAR_BULK_DENSITY, NEAR_BULK_WATER, NUMBERS, VERDICTS, CellInput, cell_layers, \
    check_layers_method, check_passes, classify_codes, classify_input, machine_cell, near_bulk
from .classes import GIS_NAMES, class_lookup, gis_arrays, reason_classes, verdict_classes
from .emulator import MAX_SOLVES, REGIMES, Table, build_table, check_error, emulate_codes, parsed_table, table_axes, \
    utf8_cut
from ..sweeps.store import to_netcdf, work_path
from .crs import grid_epsg
from .ensemble import DEFAULT_RULE, ENSEMBLE_NAMES, check_probability, find_ensemble_dims, parse_go_rule, \
    probability_arrays
from .store import META, REASON_WIDTH, VERDICT_DTYPE, MapStore, check_store, chunk_bytes, create_store, \
    finish_store, read_manifest, reason_width
from .variables import LAYER, open_grid, read_slope, snow_inputs, snow_layers

MAX_SOLVES_LIMIT = 1_000_000
"""Most full-model solves a map's emulator table may be allowed (--max-solves)."""
CHECK_SAMPLE = 500
"""Cells of a map the emulator's error check solves with the full model by default (no disagreement in 500 bounds
the share of differing verdicts below 0.6 % at 95 %; 3,000 are needed to bound it below 0.1 %)."""
MAX_CHUNK_BYTES = 2 ** 27
"""A chunk is cut to fewer rows where its reasons would pass this many bytes (memory per chunk; the codecs take at
most 2 GiB)."""


@dataclass(frozen=True, kw_only=True)
class MapSummary:
    output: str
    cells: int
    """Cell-days in the map."""
    counts: dict
    """Cell-days per verdict class."""
    chunks: int
    computed_chunks: int
    """Chunks computed by this run (the others were verified and kept)."""
    exact: bool
    table_solves: int
    """Full-model calls that built the emulator's table (0 with exact, or on a resume that read it)."""
    error_check: dict | None
    seconds: dict
    """Wall time of the parts: table, chunks, check."""
    table_notes: tuple = ()
    """The emulator table's notes: where the refinement stopped, where the model jumps."""
    layers_method: str | None = None
    """A layered grid's method (cells.LAYERS_METHODS: hybrid, bulk, exact); None for a grid of bulk snow."""
    layer_cells: dict | None = None
    """A layered grid's valid cell-days by how the map solved them: {"emulated": on the bulk, "exact": the full
    model on the layers}; None for a grid of bulk snow."""
    members: int = 0
    """Ensemble members of the grid (0: none; its cell-days count every member)."""
    go_rule: str | None = None
    """An ensemble map's --go-if rule (None without members)."""
    go_counts: dict | None = None
    """An ensemble map's cell-days (members reduced) per go_class: go, no_go, no_member_solved."""


def resolve_model(model):
    """The per-cell model: None -> the full model (cells.machine_cell); a callable; or 'module:function'."""
    if model is None or model == "model":
        return machine_cell
    if callable(model):
        return model
    if isinstance(model, str) and ":" in model:
        mod, fn = model.split(":", 1)
        try:
            return getattr(importlib.import_module(mod), fn)
        except (ImportError, AttributeError):
            pass
    raise InputError("model", model, "'model' or module:function with the signature of maps.cells.machine_cell")


def _layout(da, skip=()):
    """(time dim or None, the two spatial dims) of a snow variable (``skip``: its member and lead dimensions)."""
    tdims = [d for d in da.dims if d in da.coords and np.issubdtype(da[d].dtype, np.datetime64) and d not in skip]
    space = [d for d in da.dims if d not in tdims and d not in skip]
    if len(tdims) > 1 or len(space) != 2:
        raise InputError("dims", str(da.dims), "a time dimension (optional), an ensemble member and a forecast lead "
                         "dimension (optional, docs/maps.md) and two spatial dimensions")
    return (tdims[0] if tdims else None), space


def _identity(path, machine, passes, exact, mapping, model_name, sample, seed, max_solves, slope,
              layers_method=None, go_rule=None) -> str:
    st = Path(path).stat()
    slope, *slope_options = slope            # (the slope, how a raster is regridded, its units where it has none)
    slope_key = slope
    if slope is not None and Path(str(slope)).exists():
        ss = Path(str(slope)).stat()
        slope_key = [str(Path(str(slope)).resolve()), ss.st_size, ss.st_mtime_ns, *slope_options]
    key = json.dumps({"input": str(Path(path).resolve()), "size": st.st_size, "mtime": st.st_mtime_ns,
                      "machine": machine.to_dict(), "passes": passes, "exact": exact, "mapping": mapping,
                      "model": model_name, "sample": sample, "seed": seed, "max_solves": max_solves,
                      "slope": slope_key, "layers_method": layers_method, "version": __version__,
                      **({"go_rule": go_rule} if go_rule is not None else {})},
                     sort_keys=True, default=str)
    return hashlib.sha256(key.encode()).hexdigest()


def table_classes(table, width: int) -> tuple[np.ndarray, np.ndarray]:
    """(verdict class, reason class) of every (regime, node) pair of an emulator table's cells, as
    (len(REGIMES), nodes) tables (classes.class_lookup; built once per table and reason width)."""
    cache = table.__dict__.setdefault("_classes", {})
    if width not in cache:
        cache[width] = class_lookup(np.array(REGIMES, dtype=VERDICT_DTYPE), table.node_reasons(width))
    return cache[width]


def compute_block(depth, density, water, slope=None, *, machine, model, table_json: str | None,
                  passes: int = 1, width: int = REASON_WIDTH, layers=None,
                  hybrid: bool = False) -> dict[str, np.ndarray]:
    """One chunk's arrays (any shape) from its SI inputs (slope rise over run, None: level; ``layers`` of a layered
    grid: shape + (layers, 3), thickness, density, liquid water, surface first, with depth, density and water
    their bulk): the bad and no-snow cells classified, the valid ones by the emulator (``table_json``, on the
    bulk; then also ``reason_node``, the table node whose reason a cell carries, -1 for none) or by the full
    ``model`` (on the layers); with ``hybrid`` (and a table), the layered cells that are not near their bulk
    (cells.near_bulk) by the full model on their layers, the others by the emulator; ``exact_cell`` (not stored)
    marks the cells the model solved. Verdict and reason as UTF-8 bytes (the reason cut to ``width`` bytes), as
    the store keeps them."""
    shape = np.shape(depth)
    slope = np.zeros(shape) if slope is None else np.broadcast_to(np.asarray(slope, dtype=float), shape)
    code, texts = classify_codes(depth, density, water, slope, layers)
    code = code.ravel()
    klass = np.array([b"", *(b"bad" if t.startswith("bad") else b"no-snow" for t in texts)], dtype=VERDICT_DTYPE)
    why = np.array([b"", *(utf8_cut(t, width) for t in texts)], dtype=f"S{width}")
    # empty texts (zero pages, not touched where the emulator or the model fills every valid cell), the bad and
    # no-snow cells' own
    out = {"verdict": np.zeros(code.size, dtype=VERDICT_DTYPE), "reason": np.zeros(code.size, dtype=f"S{width}")}
    bad = np.flatnonzero(code)
    out["verdict"][bad] = klass[code[bad]]
    out["reason"][bad] = why[code[bad]]
    # the GIS classes gathered from the codes (classes.class_lookup) where the cell's verdict and reason are one of
    # a few; the cells the full model solves are classed from their texts below
    vclass = verdict_classes(klass)[code]
    rclass = reason_classes(klass, why)[code]
    for k in NUMBERS:
        out[k] = np.full(code.size, np.nan)
    out["exact_cell"] = np.zeros(code.size, dtype=bool)
    ok = np.flatnonzero(code == 0)
    d, r, w, s = (np.asarray(a, dtype=float).ravel()[ok] for a in (depth, density, water, slope))
    lay = None if layers is None else np.asarray(layers, dtype=float).reshape(code.size, -1, 3)[ok]
    if table_json is None:
        solve = np.ones(ok.size, dtype=bool)
    else:
        out["reason_node"] = np.full(code.size, -1, dtype=np.int32)
        solve = ~near_bulk(lay, r, w) if hybrid and lay is not None else np.zeros(ok.size, dtype=bool)
        em = np.flatnonzero(~solve)
        if em.size:
            table = parsed_table(table_json)
            reg, vals, node = emulate_codes(table, d[em], r[em], w[em], s[em])
            regimes, reasons = np.array(REGIMES, dtype=VERDICT_DTYPE), table.node_reasons(width)
            vc_node, rc_node = table_classes(table, width)
            res = {"verdict": regimes[reg], "reason": reasons[node],
                   "reason_node": node.astype(np.int32), **{k: vals[:, j] for j, k in enumerate(NUMBERS)}}
            vclass[ok[em]] = vc_node[reg, node]
            rclass[ok[em]] = rc_node[reg, node]
            for k, v in res.items():
                if em.size == code.size:
                    out[k] = v
                else:
                    out[k][ok[em]] = v
    at = np.flatnonzero(solve)
    if at.size:
        rows = [model(machine, CellInput(depth=float(d[n]), density=float(r[n]), liquid_water=float(w[n]),
                                         slope=float(s[n]), passes=passes,
                                         layers=cell_layers(None if lay is None else lay[n])))
                for n in at]
        out["verdict"][ok[at]] = [x["verdict"].encode("utf-8") for x in rows]
        out["reason"][ok[at]] = [utf8_cut(x["reason"], width) for x in rows]
        for k in NUMBERS:
            out[k][ok[at]] = [x[k] for x in rows]
        out["exact_cell"][ok[at]] = True
        vclass[ok[at]] = verdict_classes(out["verdict"][ok[at]])
        rclass[ok[at]] = reason_classes(out["verdict"][ok[at]], out["reason"][ok[at]])
    out.update(gis_arrays(out["verdict"], out["reason"], depth, density, water, slope, classes=(vclass, rclass)))
    return {k: v.reshape(shape) for k, v in out.items()}


def _task(args):
    """A chunk's computation on a worker (picklable: the arguments only): its chunk files, their CRC-32, the
    counts per verdict and the number of cells the full model solved (``layout``: each variable's Zarr format-2
    metadata)."""
    depth, density, water, slope, machine, model, table_json, passes, width, layout, layers, hybrid, ens = args
    if not isinstance(depth, np.ndarray):          # lazy inputs (xarray): read here, in this process alone
        import dask
        with dask.config.set(scheduler="synchronous"):
            depth, density, water, slope, layers = (None if a is None else a.values
                                                    for a in (depth, density, water, slope, layers))
    blk = compute_block(depth, density, water, slope, machine=machine, model=model, table_json=table_json,
                        passes=passes, width=width, layers=layers, hybrid=hybrid)
    counts = {v: int((blk["verdict"] == v.encode()).sum()) for v in VERDICTS}
    if ens is not None:          # (member axis, go rule): the probability of go over the chunk's members
        blk.update(probability_arrays(blk["verdict"], *ens))
        counts["go_class"] = np.bincount(blk["go_class"].ravel(), minlength=3).tolist()
    files = {n: chunk_bytes(blk[n], layout[n]) for n in sorted(layout)}
    return files, {n: zlib.crc32(f) for n, f in files.items()}, counts, int(blk["exact_cell"].sum())


def _cell_call(model, machine, c):
    return model(machine, c)


def run_map(path, output, *, machine, passes: int = 1, exact: bool = False, mapping=None, model=None,
            slope=None,
            slope_regrid: str = "linear", slope_units: str | None = None,
            scheduler: str | None = None, workers: int | None = None, processes: int | None = None,
            resume: bool = False, overwrite: bool = False, check_sample: int | None = None, seed: int = 0,
            chunk_cells: int = 2000, max_solves: int | None = None, table=None, layers_method: str | None = None,
            go_if: str | None = None, progress=None) -> MapSummary:
    """Map ``machine``'s verdict over the grid at ``path`` into the Zarr store ``output`` (docs/maps.md);
    ``slope``: None (level), a grade ('10%', '5 deg', 0.1) or a grid file with a slope variable; ``table``: an
    emulator table to use instead of building one (a Table, or the path of a store's _snowwheel/emulator.json or
    of a map store), of this machine and passes and covering the map's cells. A slope raster on other coordinates
    that cover the map's is regridded to its cells (``slope_regrid``: 'linear', bilinear, or 'nearest');
    ``slope_units`` ('percent', 'degrees') are those of a raster that carries none (a GeoTIFF). Where it runs:
    this process (the emulator's default), ``processes`` (a local process pool of that many, for the table, the
    chunks and the check; the full model's default: one per core), ``workers`` (a local Dask cluster) or
    ``scheduler`` (a Dask scheduler). ``layers_method`` of a layered grid (cells.LAYERS_METHODS): 'hybrid' (the
    emulator's default: cells near their bulk emulated, the others solved on their layers), 'bulk' (every cell
    emulated on its bulk), 'exact' (with ``exact``, its default). A grid with ensemble members (and forecast
    leads; maps.ensemble) keeps them in the store beside ``probability_of_go`` over the members, classed by the
    rule ``go_if`` (default ensemble.DEFAULT_RULE; refused on a grid without members)."""
    import time as _time

    import xarray as xr

    from ..machines import resolve_machine
    from ..sweeps.lock import StoreLock
    from ..sweeps.runner import executor
    from .variables import read_mapping

    m = resolve_machine(machine)
    if not 1 <= chunk_cells <= 10 ** 7:
        raise InputError("chunk_cells", chunk_cells, "1 to 10^7")
    if exact and check_sample:
        raise InputError("check_sample", check_sample, "none with --exact (the check measures the emulator's "
                         "error; the full model in every cell has none)")
    check_sample = CHECK_SAMPLE if check_sample is None else check_sample
    if isinstance(check_sample, bool) or not 0 <= check_sample <= 10 ** 5:
        raise InputError("check_sample", check_sample, "0 to 100000")
    if exact and max_solves is not None:
        raise InputError("max_solves", max_solves, "none with --exact (it bounds the emulator's table; the full "
                         "model in every cell builds none)")
    max_solves = MAX_SOLVES if max_solves is None else max_solves
    if isinstance(max_solves, bool) or not 1 <= max_solves <= MAX_SOLVES_LIMIT:
        raise InputError("max_solves", max_solves, f"an integer 1 to {MAX_SOLVES_LIMIT:,} (full-model solves of "
                         "the emulator's table)")
    if exact and table is not None:
        raise InputError("table", str(table), "none with --exact (the full model in every cell uses no emulator "
                         "table)")
    check_not_input(output, {"grid": path, "mapping file": mapping, "slope raster": slope,
                             "emulator table": table if isinstance(table, (str, os.PathLike)) else None})
    check_not_input(work_path(Path(output)), {"grid": path, "mapping file": mapping, "slope raster": slope})
    if processes is not None and (isinstance(processes, bool) or not isinstance(processes, int)
                                  or not 1 <= processes <= 1024 or workers is not None or scheduler is not None):
        raise InputError("processes", processes, "an integer 1 to 1024, without workers or a scheduler")
    mapping_table = read_mapping(mapping) if mapping is not None else None
    model_fn = resolve_model(model)
    passes = check_passes(passes)
    model_name = model if isinstance(model, str) else getattr(model_fn, "__qualname__", "model")
    ds = open_grid(path)
    depth, rho, lw, desc = snow_inputs(ds, mapping_table)
    ens = find_ensemble_dims(ds, depth)
    tdim, space = _layout(depth, (ens.member, ens.lead))
    dims = ([ens.member] if ens.member else []) + ([tdim] if tdim else []) + ([ens.lead] if ens.lead else []) + space
    if ens.member is None and go_if is not None:
        raise InputError("--go-if", go_if, "none on a grid without ensemble members (the rule classes the "
                         "probability of go over members)")
    rule = parse_go_rule(DEFAULT_RULE if go_if is None else go_if) if ens.member else None
    if ens.how:
        desc["ensemble"] = ens.how
    depth, rho, lw = (a.transpose(*dims) for a in xr.broadcast(depth, rho, lw))
    grade, desc["slope"] = read_slope(slope, depth, space, regrid=slope_regrid, units=slope_units,
                                      crs=grid_epsg(ds, space))
    lay = _layers(ds, mapping_table, depth, dims)     # a layered grid's layers, None for bulk snow
    if lay is not None and ens.member:
        raise InputError("dims", str(depth.dims), "a layered grid without ensemble members, or an ensemble of bulk "
                         "snow (layered ensembles are not mapped yet)")
    method = check_layers_method(layers_method, bool(exact), lay is not None)
    if method is not None:
        desc["layers_method"] = LAYERS_METHOD[method]
    if grade is None:
        sl = None
    elif isinstance(grade, float):
        sl = xr.full_like(depth, grade, dtype=float)
    else:
        sl = xr.broadcast(grade, depth)[0].transpose(*dims)
    final = Path(output)
    out = work_path(final)            # a NetCDF output is written as a Zarr work store, converted when done
    given = None if table is None or exact else _given_table(table, m, passes)
    identity = _identity(path, m, passes, exact, mapping_table, model_name, check_sample, seed, max_solves,
                         (slope, slope_regrid, slope_units), method, None if rule is None else rule.text)
    if given is not None:
        identity = hashlib.sha256((identity + given.identity()).encode()).hexdigest()
    if final != out and final.exists() and not overwrite:
        raise InputError("output", str(final), "a new path (it exists: --overwrite)")
    if out.exists():
        mf = read_manifest(out)
        if mf is None:
            raise InputError("output", str(out), "a new path or a snowwheel map store (--resume/--overwrite)")
        if resume and mf.get("identity") != identity:
            raise InputError("output", str(out), "a store of this same map to --resume (it holds another input, "
                             "machine or option: --overwrite, or another output)")
        if not resume and not overwrite:
            raise InputError("output", str(out), "a new path (it holds a map: --resume or --overwrite)")
    ny, nx = depth.sizes[space[0]], depth.sizes[space[1]]
    nt = int(np.prod([depth.sizes[d] for d in dims if d not in space]))   # times x members x leads per cell
    rows = max(1, min(chunk_cells // max(1, nx), MAX_CHUNK_BYTES // (REASON_WIDTH * nx * nt)))
    starts = list(range(0, ny, rows))
    t0 = _time.perf_counter()
    secs = {"table": 0.0, "chunks": 0.0, "check": 0.0}
    serial = workers is None and processes is None and not exact
    with StoreLock(final, identity), executor(workers=0 if serial else workers, scheduler=scheduler,
                                              processes=processes) as (ex, _backend, n_workers):
        for stale in out.parent.glob(f".{out.name}.creating-*"):   # a store a killed run was creating
            shutil.rmtree(stale, ignore_errors=True)
        if out.exists() and not resume:
            shutil.rmtree(out)
        cell_fn = functools.partial(_cell_call, model_fn, m)
        table_json, solves, table_notes = None, 0, []
        if out.exists() and not exact:
            table_json = (out / META / "emulator.json").read_text(encoding="utf-8")
        elif given is not None:
            _covers(given, *_streamed_axes(depth, rho, lw, sl, space[0], starts, rows, ranges=True))
            table_json = given.to_json()
        elif not exact:
            dn, rn, wn, sn, exact_axes = _streamed_axes(depth, rho, lw, sl, space[0], starts, rows)
            table = build_table(m.name, cell_fn, m.weight, dn, rn, wn, sn, exact_axes=exact_axes, mapper=ex.map,
                                max_solves=max_solves, passes=passes)
            table_json, solves = table.to_json(), table.solves
        if table_json is not None:
            t = parsed_table(table_json)
            table_notes = t.notes + [f"jump: {j}" for j in t.jumps[:20]]
        secs["table"] = _time.perf_counter() - t0
        hybrid = method == "hybrid"      # the model's own reasons in an emulator map: their full width
        width = REASON_WIDTH if table_json is None or hybrid else reason_width(parsed_table(table_json))
        if not out.exists():
            create_store(out, ds, depth, dims, space, rows, m, passes, exact, desc, identity, table_json, width, method,
                         ens=ens if ens.member or ens.lead else None, rule=rule)
        t1 = _time.perf_counter()
        store = MapStore(out, dims, space[0], ("verdict", "reason", *NUMBERS, *GIS_NAMES)
                       + (("reason_node",) if table_json is not None else ()) + (ENSEMBLE_NAMES if rule else ()))
        todo = [k for k, a in enumerate(starts) if not store.verified(k, a, min(a + rows, ny))]
        sel = lambda a: {space[0]: slice(a, min(a + rows, ny))}  # noqa: E731
        lazy = _backend == "processes"    # a local pool's processes read their chunk's inputs from the file
        def submit(k):   # a chunk's inputs are read only when it is submitted (or by the worker)
            part = sel(starts[k])
            ins = [None if a is None else (a.isel(part) if lazy else a.isel(part).values)
                   for a in (depth, rho, lw, sl, lay)]
            return k, ex.submit(_task, (*ins[:4], m, model_fn, table_json, passes, width, store.layout, ins[4],
                                        hybrid, None if rule is None else (dims.index(ens.member), rule)))
        queue = iter(todo)
        pending = collections.deque(submit(k) for k in itertools.islice(queue, 2 * n_workers + 1))
        while pending:   # at most 2 x workers + 1 chunks in flight, written in order
            k, fut = pending.popleft()
            store.write(k, starts[k], min(starts[k] + rows, ny), fut.result())
            nxt = next(queue, None)
            if nxt is not None:
                pending.append(submit(nxt))
            if progress:
                progress(k, len(starts))
        secs["chunks"] = _time.perf_counter() - t1
        t2 = _time.perf_counter()
        check = None
        if not exact and check_sample:
            check = _error_check(parsed_table(table_json), cell_fn, m.weight, depth, rho, lw, sl, check_sample, seed,
                                 ex.map, passes, lay, hybrid).to_dict()
            if rule is not None:     # the probability of go: the full model on every member of sampled cell-days
                check["probability_of_go"] = check_probability(
                    parsed_table(table_json), cell_fn, m.weight, depth, rho, lw, sl, ens.member,
                    sample=max(1, -(-check_sample // depth.sizes[ens.member])), seed=seed, mapper=ex.map,
                    passes=passes, rule=rule)
        secs["check"] = _time.perf_counter() - t2
        counts, layer_cells, go_counts = finish_store(out, dims, check, table_notes, method, rule)
        if final != out:
            to_netcdf(out, final)
            shutil.rmtree(out)
    return MapSummary(output=str(final), cells=int(depth.size), counts=counts, chunks=len(starts),
                      computed_chunks=len(todo), exact=exact, table_solves=solves, error_check=check, seconds=secs,
                      table_notes=tuple(table_notes), layers_method=method, layer_cells=layer_cells,
                      members=depth.sizes[ens.member] if ens.member else 0, go_rule=None if rule is None else rule.text,
                      go_counts=go_counts)


LAYERS_METHOD = {
    "exact": "--exact: the full model on each cell's layered snowpack (each layer's snow from estimate_snow at its "
             "density and liquid water)",
    "bulk": "bulk (--layers bulk): the emulator on every cell, its table of bulk snow read at each cell's bulk "
            "depth and depth-weighted density and liquid water; its error check measures it against the full "
            "model on the cells' layered snowpacks",
    "hybrid": f"hybrid (the emulator's default): a cell whose every layer's density is within "
              f"{NEAR_BULK_DENSITY:.0%} of its bulk density and liquid water within {100 * NEAR_BULK_WATER:g} % by "
              f"volume of its bulk's is emulated on its bulk (the table is of bulk snow); every other cell is solved "
              f"by the full model on its layered snowpack; the error check counts the solved cells of its sample "
              f"as agreeing and measures the emulated ones against the full model on their layers"}
"""What a layered grid's map did, per cells.LAYERS_METHODS (the store's input_variables.layers_method)."""


def _layers(ds, mapping, depth, dims):
    """The layers of a layered grid as one lazy array over ``dims`` + (layer, 3): thickness, density, liquid
    water, surface first (variables.snow_layers); None for a grid of bulk snow."""
    import xarray as xr
    lay = snow_layers(ds, mapping)
    if lay is None:
        return None
    parts = [xr.broadcast(a, depth)[0].transpose(*dims, LAYER) for a in (lay.thickness, lay.density,
                                                                         lay.liquid_water)]
    return xr.concat(parts, dim="field", coords="minimal", compat="override").transpose(*dims, LAYER, "field")


def _given_table(table, m, passes) -> Table:
    """A table given to run_map: a Table, an emulator.json or a map store holding one; of this machine and passes."""
    if not isinstance(table, Table):
        p = Path(table)
        if p.is_dir():                   # a map store: checked before its table is trusted
            check_store(p, "table")
            p = p / META / "emulator.json"
        from .._files import read_text
        text = read_text(p, "table", limit=256 * 1024 * 1024)     # a regular file, not a FIFO or device
        try:
            table = Table.from_json(text)
        except (OSError, ValueError, KeyError, TypeError):
            raise InputError("table", str(p), "an emulator table (a map store's _snowwheel/emulator.json)") from None
    if table.machine != m.name or table.passes != passes:
        raise InputError("table", f"{table.machine}, {table.passes} pass(es)",
                         f"a table of this map's machine and passes ({m.name}, {passes})")
    return table


def _covers(t: Table, depth_min, depth_max, r_lo, r_hi, w_lo, w_hi, s_lo, s_hi):
    """A given table must span the map's valid cells (the lookup would hold its end values beyond)."""
    deepest = max(c["depth"][-1] for c in t.columns.values())
    shallowest = min(c["depth"][0] for c in t.columns.values())
    for name, lo, hi, a, b in (("depth", depth_min, depth_max, shallowest, deepest),
                               ("density", r_lo, r_hi, t.density[0], t.density[-1]),
                               ("liquid_water", w_lo, w_hi, t.liquid_water[0], t.liquid_water[-1]),
                               ("slope", s_lo, s_hi, t.slope[0], t.slope[-1])):
        if lo < a - 1e-9 or hi > b + 1e-9:
            raise InputError("table", f"{name} {a:g} to {b:g}", f"a table spanning the map's {name} {lo:g} to {hi:g}")


def _streamed_axes(depth, rho, lw, sl, row_dim, starts, rows, ranges=False):
    """The emulator's first node axes from the valid cells, read chunk by chunk (the range of depth and density and
    the liquid water and slope values are all the axes need); ``ranges``: (deepest, density, water and slope
    ranges) instead."""
    lo_hi = []
    waters: set = set()
    slopes: set = set()
    for a in starts:
        sel = {row_dim: slice(a, a + rows)}
        d, r, w = (x.isel(sel).values.ravel() for x in (depth, rho, lw))
        s = np.zeros_like(d) if sl is None else sl.isel(sel).values.ravel()
        ok = classify_codes(d, r, w, s)[0] == 0
        if ok.any():
            lo_hi.append((d[ok].max(), r[ok].min(), r[ok].max(), d[ok].min()))
            for vals, got in ((w[ok], waters), (s[ok], slopes)):
                if len(got) <= 3:
                    got |= set(np.round(vals, 6).tolist())
                else:
                    got |= {float(vals.min()), float(vals.max())}
    if ranges:
        if not lo_hi:
            return math.inf, 0.0, math.inf, -math.inf, math.inf, -math.inf, math.inf, -math.inf
        return (min(x[3] for x in lo_hi), max(x[0] for x in lo_hi), min(x[1] for x in lo_hi),
                max(x[2] for x in lo_hi), min(waters, default=0.0), max(waters, default=0.0),
                min(slopes, default=0.0), max(slopes, default=0.0))
    if not lo_hi:
        return table_axes(None, 0.0, 0.0, ())
    return table_axes(max(x[0] for x in lo_hi), min(x[1] for x in lo_hi), max(x[2] for x in lo_hi), waters,
                      slopes, depth_min=min(x[3] for x in lo_hi))


def _error_check(table, cell_fn, weight, depth, rho, lw, sl, sample, seed, mapper, passes, lay=None, hybrid=False):
    """The emulator's error on ``sample`` valid cell-days drawn at random (``seed``) from the whole map (only the
    drawn cells are read); on a layered grid (``lay``) the emulator reads the bulk and the model the layers; with
    ``hybrid`` the drawn cells that the map solved with the model (not near their bulk) agree by construction."""
    import xarray as xr
    rng = np.random.default_rng(seed + 1)
    n = depth.size
    cand = np.unique(rng.integers(0, n, size=min(n, 8 * sample + 16)))
    idx = np.unravel_index(cand, depth.shape)
    pick = {dim: xr.DataArray(i, dims="sample") for dim, i in zip(depth.dims, idx)}
    d, r, w = (a.isel(pick).values for a in (depth, rho, lw))
    s = np.zeros_like(d) if sl is None else sl.isel(pick).values
    layers = None if lay is None else lay.isel(pick).values
    ok = classify_input(d, r, w, s, layers) == ""
    layers = None if layers is None else layers[ok]
    solved = ~near_bulk(layers, r[ok], w[ok]) if hybrid and layers is not None else None
    return check_error(table, cell_fn, weight, d[ok], r[ok], w[ok], s[ok], sample=sample, seed=seed, mapper=mapper,
                       passes=passes, layers=layers, exact=solved)
