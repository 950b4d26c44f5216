"""The integer classes of a map store and the inputs it keeps beside the verdict (docs/maps.md, "GIS classes"):
``verdict_class`` and ``reason_class`` with CF ``flag_values`` / ``flag_meanings`` (the text variables verdict and
reason are kept beside them), a colour per class for GIS tools, and the cell's inputs as the model read them
(snow depth, bulk density, liquid water and the slope used).

A reason class is decided from the verdict and the reason's opening words, which machines.drive writes in fixed
forms ("runs at slip", "no slip balances", "the belly ploughs", "... before the driven wheels pull enough"), and
from the bad-cell texts of cells.classify_codes, one class each.
"""
from __future__ import annotations

import re

import numpy as np

from .cells import SOLVED, VERDICTS, classify_codes

CLASS_FILL = 255
"""Fill value of the class variables (a cell not yet written; GDAL's nodata on export)."""

VERDICT_COLOURS = {"go": "#2e7d32", "no-go": "#c62828", "bad": "#9e9e9e", "no-snow": "#fff8e1", "failed": "#ff8f00"}
"""A colour per verdict (the map-plot legend's)."""

_BAD_TEXTS = classify_codes(np.zeros(1), np.zeros(1), np.zeros(1))[1]
_MOVE = [("go_pull_to_spare", "go", "go: runs with drawbar pull to spare", ()),
         ("go_towed", "go", "go: no driven axle, it moves when towed", (b"no driven axle",)),
         ("no_go_short_of_pull", "no-go", "no-go: no slip balances, short of pull for grade and drawbar load",
          (b"no slip balances",)),
         ("no_go_belly_ploughs", "no-go", "no-go: the belly ploughs (wheels deeper than the ground clearance)",
          (b"the belly ploughs",)),
         ("no_go_immobilized", "no-go", "no-go: immobilized (a wheel sinks to its limit or cannot roll)", ()),
         ("failed", "failed", "no answer: numerical failure (diagnostics in reason)", ())]


def _slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "_", text.split(":", 1)[-1].lower()).strip("_")


_REST = [("no_snow", "no-snow", t, ()) if t.startswith("no-snow") else ("bad_" + _slug(t), "bad", t, ())
         for t in _BAD_TEXTS]
REASON_CLASSES = tuple(_MOVE + _REST)
"""(flag meaning, verdict, text, reason openings) of each reason class, its code the index: the model's reasons
first, then each bad-cell or no-snow text of cells.classify_codes."""
REASON_MEANINGS = tuple(c[0] for c in REASON_CLASSES)
REASON_TEXTS = tuple(c[2] for c in REASON_CLASSES)
VERDICT_MEANINGS = tuple(v.replace("-", "_") for v in VERDICTS)

INPUTS = {"snow_depth_m": ("m", "snow depth the model read (bulk of a layered cell)", "surface_snow_thickness"),
          "snow_density_kg_m3": ("kg m-3", "bulk snow density the model read", "snow_density"),
          "liquid_water": ("1", "liquid water of the snow the model read (volume fraction)", None),
          "slope_pct": ("percent", "terrain slope used (taken uphill; 0 on level ground)", None)}
"""The cell's inputs the store keeps: name -> (units, long name, CF standard name or None)."""


def flag_attrs(kind: str) -> dict:
    """CF flag attributes of ``verdict_class`` or ``reason_class`` (CF-1.10 section 3.5), with the texts and
    colours beside them (``flag_texts``, ``flag_colors``: '|'-separated, one per flag)."""
    if kind == "verdict":
        vals, means, texts = list(range(len(VERDICTS))), VERDICT_MEANINGS, VERDICTS
        colours = [VERDICT_COLOURS[v] for v in VERDICTS]
        long = "machine verdict class (text in verdict)"
    else:
        vals, means, texts = list(range(len(REASON_CLASSES))), REASON_MEANINGS, REASON_TEXTS
        colours = [VERDICT_COLOURS[c[1]] for c in REASON_CLASSES]
        long = "class of the verdict's reason (the full text, with the cell's numbers, in reason)"
    return {"long_name": long, "flag_values": np.array(vals, dtype=np.uint8), "flag_meanings": " ".join(means),
            "flag_texts": " | ".join(texts), "flag_colors": " ".join(colours),
            "comment": f"{CLASS_FILL}: not computed (fill value)"}


def verdict_classes(verdict) -> np.ndarray:
    """The verdict class (index in cells.VERDICTS) of each verdict (UTF-8 bytes or text); CLASS_FILL for none."""
    v = np.asarray(verdict)
    out = np.full(v.shape, CLASS_FILL, dtype=np.uint8)
    for k, name in enumerate(VERDICTS):
        out[v == (name.encode() if v.dtype.kind == "S" else name)] = k
    return out


def reason_classes(verdict, reason) -> np.ndarray:
    """The reason class (index in REASON_CLASSES) of each cell from its verdict and reason (UTF-8 bytes or text):
    a go or no-go by the reason's opening words (a no-go of none of them: immobilized), a bad or no-snow cell by
    its text, a failed cell failed; CLASS_FILL for a cell without a verdict."""
    v = np.asarray(verdict)
    r = np.asarray(reason)
    if v.dtype.kind != "S":
        v = np.char.encode(v.astype(str), "utf-8")
    if r.dtype.kind != "S":
        r = np.char.encode(r.astype(str), "utf-8")
    out = np.full(v.shape, CLASS_FILL, dtype=np.uint8)
    for verdict_name in ("go", "no-go"):   # the classes with openings first, the one without takes the rest
        here = v == verdict_name.encode()
        ks = [k for k, c in enumerate(REASON_CLASSES) if c[1] == verdict_name]
        for k in sorted(ks, key=lambda k: not REASON_CLASSES[k][3]):
            openings = REASON_CLASSES[k][3]
            hit = here & (out == CLASS_FILL)
            if openings:
                hit &= np.logical_or.reduce([np.char.startswith(r, o) for o in openings])
            out[hit] = k
    out[v == b"failed"] = REASON_MEANINGS.index("failed")
    for k, (_m, cls_verdict, text, _o) in enumerate(REASON_CLASSES):
        if cls_verdict in ("bad", "no-snow"):
            out[(v == cls_verdict.encode()) & (r == text.encode("utf-8")[:r.dtype.itemsize])] = k
    return out


def input_arrays(depth, density, water, slope) -> dict[str, np.ndarray]:
    """The stored inputs of a block (INPUTS) from its SI arrays (slope rise over run, None: level)."""
    shape = np.shape(depth)
    s = np.zeros(shape) if slope is None else np.broadcast_to(np.asarray(slope, dtype=float), shape)
    return {"snow_depth_m": np.asarray(depth, dtype=float), "snow_density_kg_m3": np.asarray(density, dtype=float),
            "liquid_water": np.asarray(water, dtype=float), "slope_pct": 100.0 * np.asarray(s, dtype=float)}


def input_attrs(name: str) -> dict:
    units, long, std = INPUTS[name]
    return {"units": units, "long_name": long, **({"standard_name": std} if std else {})}


GIS_NAMES = ("verdict_class", "reason_class", "warning_flags", *INPUTS)
"""The store's variables of this module, in its order."""


def _warning_meanings():
    from ..snowpack.estimate import OUTSIDE_FLAGS, RANGES
    out = []
    for key, bit in OUTSIDE_FLAGS:
        (lo, hi), unit, what = RANGES[key]
        quantity = "liquid_water" if key.startswith("water") else "density"
        rng = f"{100 * lo:g}-{100 * hi:g} %wgt" if unit == "mass fraction" else f"{lo:g}-{hi:g} {unit}"
        out.append((bit, f"{quantity}_outside_{key.split('_', 1)[1]}_data",
                    f"the snow estimate's {quantity.replace('_', ' ')} is outside the data of its {what}: {rng}"))
    return tuple(out)


WARNING_FLAGS = _warning_meanings()
"""(bit, flag meaning, text) of ``warning_flags``: the snow estimate's outside-the-data warnings of a solved cell
(snowpack.estimate.OUTSIDE_FLAGS), the per-cell form of the warning the CLI prints for one snow."""


def warning_flags(verdict, density, water, verdict_class=None) -> np.ndarray:
    """``warning_flags`` of a block, flat: for the cells the model solved (go, no-go, failed), the bits of the
    estimate ranges their snow (density, liquid water volume fraction) lies outside; 0 elsewhere
    (``verdict_class``: the verdicts' classes where known, else from ``verdict``)."""
    from ..snowpack.estimate import outside_flags
    from ..snowpack.icssg import mass_fraction_from_volume
    rho = np.asarray(density, dtype=float).ravel()
    with np.errstate(invalid="ignore", divide="ignore"):
        w = mass_fraction_from_volume(np.asarray(water, dtype=float).ravel(), rho)
    vc = verdict_classes(np.asarray(verdict).ravel()) if verdict_class is None else np.asarray(verdict_class).ravel()
    solved = np.isin(vc, [VERDICTS.index(v) for v in SOLVED])
    return np.where(solved, outside_flags(rho, w), 0).astype(np.uint8)


def warning_texts(flags: int) -> list[str]:
    """The texts of the bits set in one cell's ``warning_flags``."""
    return [text for bit, _m, text in WARNING_FLAGS if int(flags) & bit]


def gis_arrays(verdict, reason, depth, density, water, slope, classes=None) -> dict[str, np.ndarray]:
    """A block's GIS_NAMES arrays, flat: the classes of its verdicts and reasons, the warning bits of its solved
    cells, its inputs (SI; slope rise over run, None: level). ``classes``: (verdict_class, reason_class) where
    the caller knows them (maps.run.compute_block: from the emulator's codes), else from the texts."""
    ins = input_arrays(depth, density, water, slope)
    vc, rc = (verdict_classes(verdict), reason_classes(verdict, reason)) if classes is None else classes
    return {"verdict_class": vc, "reason_class": rc, "warning_flags": warning_flags(verdict, density, water, vc),
            **{k: a.ravel() for k, a in ins.items()}}


def class_lookup(verdicts, reasons) -> tuple[np.ndarray, np.ndarray]:
    """(verdict class, reason class) of every pair of ``verdicts`` (n,) and ``reasons`` (m,), as (n, m) tables:
    the classes of a block whose cells each take one verdict and one reason of a few, gathered instead of decided
    cell by cell (the same verdict_classes and reason_classes, on n x m pairs)."""
    v = np.asarray(verdicts)
    r = np.asarray(reasons)
    vv, rr = np.repeat(v, r.size), np.tile(r, v.size)
    shape = (v.size, r.size)
    return verdict_classes(vv).reshape(shape), reason_classes(vv, rr).reshape(shape)


def gis_variables(dims, shape, chunks) -> dict:
    """The empty GIS_NAMES variables of a new store (dask arrays), with their CF attributes."""
    import dask.array as da
    out = {f"{k}_class": (dims, da.full(shape, CLASS_FILL, dtype=np.uint8, chunks=chunks),
                          {**flag_attrs(k), "_FillValue": CLASS_FILL}) for k in ("verdict", "reason")}
    out["warning_flags"] = (dims, da.full(shape, CLASS_FILL, dtype=np.uint8, chunks=chunks), {
        "long_name": "warnings of the chain on this cell (bits): the snow estimate outside the data of a relation",
        "flag_masks": np.array([b for b, _m, _t in WARNING_FLAGS], dtype=np.uint8),
        "flag_meanings": " ".join(m for _b, m, _t in WARNING_FLAGS),
        "flag_texts": " | ".join(t for _b, _m, t in WARNING_FLAGS), "_FillValue": CLASS_FILL,
        "comment": "0: no warning (and every cell the model did not solve: bad, no-snow); 255: not written. The "
                   "warnings that hold for the whole map (the machine model is not validated; the emulator's "
                   "notes) are in the store's attributes"})
    for k in INPUTS:
        out[k] = (dims, da.full(shape, np.nan, dtype="float64", chunks=chunks), input_attrs(k))
    return out
