"""Adversarial inputs on snowwheel's surfaces (issue 26): malformed, borderline and contradictory inputs, each run
as ``snowwheel ...`` would run it, and a table of what happened.

    .venv/bin/python scripts/adversarial_inputs.py [--only SURFACE] [--timeout 60] [--memory-gib 2] [--list]
        [--surface NAME ...] [--not-surface NAME ...]

Every input is made here (in a temporary folder), none is a fixture. Each case runs in a forked child (after
one warm-up of the compiled kernels in the parent) with an address-space limit of ``--memory-gib`` above the
parent's and a wall-clock limit of ``--timeout`` seconds, and is classed:

- ``refused``: exit code 2 and one line on stderr, naming what the case says it must name;
- ``answered``: exit code 0 where the case is valid (a borderline input with an answer; where the case names
  text, with a warning line holding it);
- ``traceback``: an exception past the CLI, or another exit code;
- ``hang``: still running at the limit (killed);
- ``blow-up``: MemoryError, or killed past the memory limit;
- ``accepted``: a bad input answered (exit 0), a refusal in more than one line or not naming the field, or a map
  whose cells the case says must be ``bad`` that are not.

Exit code 0 when every case is refused or answered as it should be, 1 otherwise. Not a timed test: the
suite's tests/test_bad_input.py holds one parametrised test per class.
"""
from __future__ import annotations

import argparse
import io
import json
import os
import resource
import signal
import struct
import sys
import tempfile
import time
import traceback
import zlib
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

SYN = "snowwheel.maps.synthetic:cell"


@dataclass
class Case:
    surface: str
    name: str
    argv: list | Callable
    expect: str = "refuse"            # refuse | answer
    names: tuple = ()                 # what the refusal line must hold (field, value)
    check: Callable | None = None     # after an answer: None if right, else what is wrong
    setup: Callable | None = None     # in the child, before the run (e.g. a FIFO's writer)


CLASSES = ("refused", "answered", "traceback", "hang", "blow-up", "accepted")


# ------------------------------------------------------------------ inputs
def grid(path, *, nlat=4, nlon=3, nt=2, depth=None, density=None, temp=None, lat=None, lon=None, times=None,
         tunits="K", dunits="kg m**-3", depth_var=None, extra=None):
    """A small ERA5-Land-like NetCDF grid (sde depth m, rsn density, tsn temperature)."""
    import pandas as pd
    import xarray as xr
    shape = (nt, nlat, nlon)
    d = np.full(shape, 0.3) if depth is None else np.broadcast_to(np.asarray(depth, dtype=float), shape)
    r = np.full(shape, 250.0) if density is None else np.broadcast_to(np.asarray(density, dtype=float), shape)
    t = np.full(shape, 265.0) if temp is None else np.broadcast_to(np.asarray(temp, dtype=float), shape)
    lat = np.linspace(62.0, 62.3, nlat) if lat is None else np.asarray(lat, dtype=float)
    lon = np.linspace(25.0, 25.2, nlon) if lon is None else np.asarray(lon, dtype=float)
    times = pd.date_range("2024-01-01", periods=nt) if times is None else times
    dims = ("time", "latitude", "longitude")
    v = {"sde": depth_var if depth_var is not None else (dims, d, {"units": "m", "standard_name": "surface_snow_thickness"}),
         "rsn": (dims, r, {"units": dunits}), "tsn": (dims, t, {"units": tunits})}
    v.update(extra or {})
    ds = xr.Dataset(v, coords={"time": ("time", times), "latitude": ("latitude", lat, {"units": "degrees_north"}),
                               "longitude": ("longitude", lon, {"units": "degrees_east"})})
    ds.to_netcdf(path)
    return path


def write_tiff(path, arr, *, tags=(), scale=(0.1, 0.1), tie=(24.9, 62.45), keys=None, units="percent",
               compression=1, drop=(), payload=None):
    """A one-band GeoTIFF written with struct (classic TIFF, little-endian, one strip); ``tags`` override or add
    entries {tag: (type, values)}; ``drop`` leaves tags out."""
    arr = np.asarray(arr)
    h, w = arr.shape
    raw = arr.astype(arr.dtype.newbyteorder("<")).tobytes()
    if compression == 8:
        raw = zlib.compress(raw)
    if payload is not None:
        raw = payload
    data = bytearray(8) + raw
    fmt = {"u": 1, "i": 2, "f": 3}[arr.dtype.kind]
    keys = keys if keys is not None else [1, 1, 0, 3, 1024, 0, 1, 2, 1025, 0, 1, 1, 2048, 0, 1, 4326]
    entries = {256: (4, [w]), 257: (4, [h]), 258: (3, [arr.dtype.itemsize * 8]), 259: (3, [compression]),
               262: (3, [1]), 273: (4, [8]), 277: (3, [1]), 278: (4, [h]), 279: (4, [len(raw)]), 339: (3, [fmt]),
               34735: (3, keys)}
    if scale is not None:
        entries[33550] = (12, [scale[0], scale[1], 0.0])
        entries[33922] = (12, [0.0, 0.0, 0.0, tie[0], tie[1], 0.0])
    if units:
        entries[42112] = (2, f'<GDALMetadata><Item name="UNITTYPE" sample="0" role="unittype">{units}</Item>'
                             '</GDALMetadata>')
    entries.update(dict(tags))
    for t in drop:
        entries.pop(t, None)
    codes = {1: "B", 2: "s", 3: "H", 4: "I", 8: "h", 9: "i", 11: "f", 12: "d", 16: "Q"}
    while len(data) % 2:
        data += b"\0"
    ifd = len(data)
    n = len(entries)
    extra_at = ifd + 2 + n * 12 + 4
    table, extra = bytearray(struct.pack("<H", n)), bytearray()
    for tag in sorted(entries):
        typ, vals = entries[tag]
        payload = (vals.encode("latin-1") + b"\0") if typ == 2 else struct.pack("<" + codes[typ] * len(vals), *vals)
        count = len(payload) if typ == 2 else len(vals)
        table += struct.pack("<HHI", tag, typ, count)
        if len(payload) <= 4:
            table += payload.ljust(4, b"\0")
        else:
            table += struct.pack("<I", extra_at + len(extra))
            extra += payload + (b"\0" if len(payload) % 2 else b"")
    table += b"\0" * 4
    data += table + extra
    data[:8] = b"II" + struct.pack("<HI", 42, ifd)
    Path(path).write_bytes(bytes(data))
    return path


def caaml(layers: str, temps: str = "", density_uom: str = "kgm-3") -> str:
    return ('<?xml version="1.0"?><caaml:SnowProfile xmlns:caaml="http://caaml.org/Schemas/SnowProfileIACS/v6.0.3">'
            f'<caaml:snowProfileResultsOf><caaml:SnowProfileMeasurements><caaml:stratProfile>{layers}'
            f'</caaml:stratProfile>{temps}</caaml:SnowProfileMeasurements></caaml:snowProfileResultsOf>'
            '</caaml:SnowProfile>')


def clayer(top="0", thick="30", grain="RG", density="250", wet="D", wet_tag="wetness", wet_uom=None):
    uom = f' uom="{wet_uom}"' if wet_uom else ""
    return (f'<caaml:Layer><caaml:depthTop uom="cm">{top}</caaml:depthTop><caaml:thickness uom="cm">{thick}'
            f'</caaml:thickness><caaml:grainFormPrimary>{grain}</caaml:grainFormPrimary><caaml:density uom="kgm-3">'
            f'{density}</caaml:density><caaml:{wet_tag}{uom}>{wet}</caaml:{wet_tag}></caaml:Layer>')


def ctemps(*obs, uom="degC"):
    inner = "".join(f'<caaml:Obs><caaml:depth uom="cm">{d}</caaml:depth><caaml:snowTemp uom="{uom}">{t}'
                    '</caaml:snowTemp></caaml:Obs>' for d, t in obs)
    return f"<caaml:tempProfile>{inner}</caaml:tempProfile>"


PIT_HEAD = "top_cm,bottom_cm,density,grain_type,wetness\n"


def map_bad_cells(out, want: int):
    """A check: the map store ``out`` has at least ``want`` cells of class bad, each with a reason."""
    def check(_tmp):
        import xarray as xr
        ds = xr.open_zarr(out)
        v = np.asarray(ds.verdict.values).astype(str)
        reasons = np.asarray(ds.reason.values).astype(str)
        n = int((v == "bad").sum())
        if n < want:
            return f"{n} bad cells, {want} expected (verdicts {dict(Counter(v.ravel()))})"
        if any(not r.startswith("bad") for r in reasons[v == "bad"]):
            return "a bad cell without its reason"
        return None
    return check


def cases(tmp: Path) -> list[Case]:
    """Every case (inputs written under ``tmp``)."""
    out: list[Case] = []
    add = out.append
    T = tmp

    def f(name, text, mode="w"):
        p = T / name
        (p.write_bytes if mode == "wb" else p.write_text)(text)
        return str(p)

    def fifo(name):
        p = T / name
        if not p.exists():
            os.mkfifo(p)
        return str(p)

    # ---------------------------------------------------------------- snow estimate
    est = ["snow", "estimate", "--grain-type", "RG"]
    for name, extra, names in [
        ("wet snow at -5 C", ["--density", "300", "--wetness", "W", "--temperature", "-5C"], ("temperature",)),
        ("moist snow at -1.5 C", ["--density", "300", "--wetness", "M", "--temperature", "-1.5C"], ("temperature",)),

        ("density NaN", ["--density", "nan", "--wetness", "D"], ("density",)),
        ("density inf", ["--density", "inf", "--wetness", "D"], ("density",)),
        ("density 1e400", ["--density", "1e400", "--wetness", "D"], ("density",)),
        ("density negative", ["--density", "-250", "--wetness", "D"], ("density",)),
        ("density above ice", ["--density", "950", "--wetness", "D"], ("density",)),
        ("temperature above melting", ["--density", "300", "--wetness", "D", "--temperature", "5C"],
         ("temperature",)),
        ("temperature 0 K", ["--density", "300", "--wetness", "D", "--temperature", "0"], ("temperature",)),
        ("liquid water 150 %", ["--density", "300", "--liquid-water", "1.5"], ("liquid_water",)),
        ("unknown grain", ["--density", "300", "--wetness", "D", "--grain-type", "XX"], ("grain",)),
        ("grain size negative", ["--density", "300", "--wetness", "D", "--grain-size", "-1mm"], ("grain_size",)),
        ("wetness and liquid water", ["--density", "300", "--wetness", "D", "--liquid-water", "0.05"], ()),
    ]:
        add(Case("snow estimate", name, est + extra, names=names))
    # a measured liquid water below -1 C: an answer with a warning line (the dissertation's Snow Fork readings hold
    # some), never silent
    add(Case("snow estimate", "liquid water 5 % at -5 C", est + ["--density", "300", "--liquid-water", "0.05",
                                                                  "--temperature", "-5C"], expect="answer",
             names=("at -5.0 C, below -1 C",)))
    add(Case("snow estimate", "dry snow at -5 C", est + ["--density", "300", "--wetness", "D", "--temperature",
                                                          "-5C"], expect="answer"))

    # ---------------------------------------------------------------- snow pits
    rows = "".join(f"{100 - 10 * k},{90 - 10 * k},250,RG,D\n" for k in range(10))
    add(Case("snow pit", "valid CSV", ["snow", "pit", f("ok.csv", PIT_HEAD + rows)], expect="answer"))
    add(Case("snow pit", "field over 131072 characters",
             ["snow", "pit", f("longfield.csv", PIT_HEAD + "30,0,250,RG," + "D" * 200_000 + "\n")], names=("line",)))
    add(Case("snow pit", "quoted field over 131072 characters",
             ["snow", "pit", f("longquoted.csv", PIT_HEAD + '30,0,250,RG,"' + "x" * 300_000 + '"\n')],
             names=("line",)))
    many = "".join(f"{20000 - k},{19999 - k},250,RG,D\n" for k in range(20000))
    add(Case("snow pit", "20,000 layers", ["snow", "pit", f("many.csv", "top_mm,bottom_mm,density,grain_type,"
                                                                        "wetness\n" + many)], names=("layers",)))
    add(Case("snow pit", "2,000 layers of 1 mm", ["snow", "pit", f("many2.csv", "top_mm,bottom_mm,density,"
                                                                                 "grain_type,wetness\n" + many[:2000 * 22])],
             names=("layers",)))
    add(Case("snow pit", "FIFO as a pit CSV", ["snow", "pit", fifo("pit.csv")], names=("pit",)))
    add(Case("snow pit", "FIFO as a CAAML file", ["snow", "pit", fifo("pit.xml")], names=("CAAML",)))
    add(Case("snow pit", "a folder named .csv", ["snow", "pit", str(T / "dir.csv")],
             setup=lambda: (T / "dir.csv").mkdir(exist_ok=True), names=("pit",)))
    add(Case("snow pit", "two density columns", ["snow", "pit", f("twodens.csv", "top_cm,bottom_cm,density,"
                                                                                 "density_g_cm3,grain_type,wetness\n"
                                                                                 "30,0,250,0.3,RG,D\n")],
             names=("density",)))
    add(Case("snow pit", "two equal density columns", ["snow", "pit", f("twodens2.csv", "top_cm,bottom_cm,density,"
                                                                                       "density_kg_m3,grain_type,"
                                                                                       "wetness\n30,0,250,250,RG,D\n")],
             names=("density",)))
    add(Case("snow pit", "top beside top_cm", ["snow", "pit", f("toptop.csv", "top,top_cm,bottom_cm,density,"
                                                                              "grain_type,wetness\n0.3,30,0,250,RG,D\n")],
             names=("top",)))
    add(Case("snow pit", "one column twice", ["snow", "pit", f("dup.csv", "top_cm,bottom_cm,density,grain_type,"
                                                                          "wetness,wetness\n30,0,250,RG,D,M\n")],
             names=("wetness",)))
    add(Case("snow pit", "wetness beside liquid_water", ["snow", "pit", f("wl.csv", "top_cm,bottom_cm,density,"
                                                                                    "grain_type,wetness,liquid_water\n"
                                                                                    "30,0,250,RG,D,0.05\n")],
             names=("liquid_water",)))
    add(Case("snow pit", "NaN density", ["snow", "pit", f("nan.csv", PIT_HEAD + "30,0,nan,RG,D\n")],
             names=("density",)))
    add(Case("snow pit", "inf top", ["snow", "pit", f("inf.csv", PIT_HEAD + "inf,0,250,RG,D\n")], names=("top",)))
    add(Case("snow pit", "NaN temperature", ["snow", "pit", f("nant.csv", "top_cm,bottom_cm,density,grain_type,"
                                                                          "wetness,temperature_C\n30,0,250,RG,D,nan\n")],
             names=("temperature",)))
    add(Case("snow pit", "1e400 top", ["snow", "pit", f("big.csv", PIT_HEAD + "1e400,0,250,RG,D\n")],
             names=("top",)))
    add(Case("snow pit", "a 60 m pit", ["snow", "pit", f("deep.csv", PIT_HEAD + "6000,0,250,RG,D\n")],
             names=("top",)))
    add(Case("snow pit", "binary CSV", ["snow", "pit", f("bin.csv", b"\x00\x01\x02" * 100, "wb")], names=("pit",)))
    add(Case("snow pit", "Latin-1 CSV", ["snow", "pit", f("latin.csv", PIT_HEAD.encode() + b"30,0,250,RG,D\xe9\n",
                                                          "wb")], names=("pit",)))
    add(Case("snow pit", "CSV over the size limit", ["snow", "pit", str(T / "huge.csv")], names=("pit",),
             setup=lambda: (T / "huge.csv").write_bytes(PIT_HEAD.encode() + b"#" * 6_000_000)))
    add(Case("snow pit", "no rows", ["snow", "pit", f("empty.csv", "")], names=("pit",)))
    add(Case("snow pit", "gap between layers", ["snow", "pit", f("gap.csv", PIT_HEAD + "30,20,250,RG,D\n"
                                                                                       "10,0,250,RG,D\n")],
             names=("top",)))
    okpit = f("okpit.csv", PIT_HEAD + "30,0,250,RG,D\n")
    add(Case("snow pit", "output is the pit file", ["snow", "pit", okpit, "-o", okpit], names=("output",)))
    ok_layer = clayer()
    add(Case("snow pit", "valid CAAML", ["snow", "pit", f("ok.xml", caaml(ok_layer))], expect="answer"))
    add(Case("snow pit", "CAAML negative depthTop", ["snow", "pit", f("negtop.xml", caaml(clayer(top="-10")))],
             names=("depthTop",)))
    add(Case("snow pit", "CAAML NaN depthTop", ["snow", "pit", f("nantop.xml", caaml(clayer(top="NaN")))],
             names=("depthTop",)))
    add(Case("snow pit", "CAAML inf thickness", ["snow", "pit", f("infth.xml", caaml(clayer(thick="inf")))],
             names=("thickness",)))
    add(Case("snow pit", "CAAML NaN density", ["snow", "pit", f("nand.xml", caaml(clayer(density="nan")))],
             names=("density",)))
    add(Case("snow pit", "CAAML lwc in % by Vol", ["snow", "pit", f("lwc.xml", caaml(clayer(wet="3", wet_tag="lwc",
                                                                                         wet_uom="% by Vol")))],
             expect="answer", check=lambda _t: None))
    add(Case("snow pit", "CAAML lwc in % by mass", ["snow", "pit", f("lwcm.xml", caaml(clayer(
        wet="3", wet_tag="lwc", wet_uom="% by mass")))], names=("lwc",)))
    add(Case("snow pit", "CAAML lwc 300 %", ["snow", "pit", f("lwc300.xml", caaml(clayer(wet="300", wet_tag="lwc",
                                                                                      wet_uom="%")))],
             names=("liquid",)))
    add(Case("snow pit", "CAAML temperatures in degF", ["snow", "pit", f("degf.xml", caaml(
        ok_layer, ctemps(("0", "20"), ("30", "25"), uom="degF")))], expect="answer"))
    add(Case("snow pit", "CAAML temperatures in an unknown unit", ["snow", "pit", f("degx.xml", caaml(
        ok_layer, ctemps(("0", "-5"), ("30", "-2"), uom="degR")))], names=("snowTemp",)))
    add(Case("snow pit", "CAAML NaN temperature depth", ["snow", "pit", f("nandepth.xml", caaml(
        ok_layer, ctemps(("NaN", "-5"), ("30", "-2"))))], names=("depth",)))
    add(Case("snow pit", "CAAML NaN temperature", ["snow", "pit", f("nantemp.xml", caaml(
        ok_layer, ctemps(("0", "nan"), ("30", "-2"))))], names=("snowTemp",)))
    add(Case("snow pit", "CAAML temperature +20 C", ["snow", "pit", f("warm.xml", caaml(
        ok_layer, ctemps(("0", "20"), ("30", "-2"))))], names=("snowTemp",)))
    add(Case("snow pit", "CAAML with a DTD", ["snow", "pit", f("dtd.xml", '<?xml version="1.0"?><!DOCTYPE x [<!ENTITY'
                                                                          ' a "b">]><x>&a;</x>')], names=("CAAML",)))
    add(Case("snow pit", "CAAML 20,000 layers (past the size limit)", ["snow", "pit", f("manyc.xml", caaml("".join(
        clayer(top=str(k * 0.1), thick="0.1") for k in range(20000))))], names=("CAAML",)))
    add(Case("snow pit", "CAAML 1,000 layers", ["snow", "pit", f("manyc2.xml", caaml("".join(
        clayer(top=str(k * 0.1), thick="0.1") for k in range(1000))))], names=("layers",)))
    add(Case("snow pit", "CAAML truncated", ["snow", "pit", f("trunc.xml", caaml(ok_layer)[:150])], names=("CAAML",)))

    # ---------------------------------------------------------------- tyres, machines, drive, traction
    fs = ["tyre", "from-size"]
    for mk in ("0.00-0", "600/55-0", "000/55-26.5", "1.0-99.9", "99.99-1", "600/55-99.9", "0.01-8"):
        add(Case("tyre / machine / drive", f"tyre from-size {mk}", fs + [mk, "--inflation", "250kPa", "--load",
                                                                         "10kN"], names=("size marking",)))
    add(Case("tyre / machine / drive", "tyre from-size 600/55-26.5", fs + ["600/55-26.5", "--inflation", "250kPa",
                                                                            "--load", "40kN"], expect="answer"))
    add(Case("tyre / machine / drive", "tyre from-size load past the section height",
             fs + ["4.00-8", "--inflation", "30kPa", "--load", "30kN"], names=("load",)))
    add(Case("tyre / machine / drive", "tyre show 0.00-0@250kPa,10kN", ["tyre", "show", "0.00-0@250kPa,10kN"],
             names=("size marking",)))
    dr = ["drive", "--machine", "forwarder-8w", "--snow", "M3", "--depth", "0.3"]
    for s in ("-101%", "101%", "-46deg", "1e400%", "nan%", "-1.5"):
        add(Case("tyre / machine / drive", f"drive slope {s}", dr + ["--slope", s], names=("slope",)))
    add(Case("tyre / machine / drive", "drive --passes 0", dr + ["--passes", "0"], names=("passes",)))
    add(Case("tyre / machine / drive", "drive depth -1", ["drive", "--machine", "forwarder-8w", "--snow", "M3",
                                                          "--depth", "-1"], names=("depth",)))
    add(Case("tyre / machine / drive", "drive machine /dev/zero", ["drive", "--machine", "/dev/zero", "--snow", "M3",
                                                                   "--depth", "0.3"], names=("machine",)))
    add(Case("tyre / machine / drive", "drive machine FIFO", ["drive", "--machine", fifo("m.toml"), "--snow", "M3",
                                                              "--depth", "0.3"], names=("machine",)))
    tr = ["traction", "--snow", "M1", "--depth", "0.15"]
    add(Case("tyre / machine / drive", "traction --shear-k with tread shear none", tr + ["--shear-k", "0.02"],
             names=("shear-k",)))
    add(Case("tyre / machine / drive", "traction --shear-kr with tread shear none", tr + ["--shear-kr", "0.5"],
             names=("shear-kr",)))
    add(Case("tyre / machine / drive", "traction --shear-kr with janosi", tr + ["--tread-shear", "janosi-hanamoto",
                                                                                 "--shear-k", "0.02",
                                                                                 "--shear-kr", "0.5"],
             names=("shear-kr",)))
    add(Case("tyre / machine / drive", "traction snow FIFO", ["traction", "--snow", fifo("s.toml"), "--depth",
                                                              "0.15"], names=("snow",)))
    add(Case("tyre / machine / drive", "traction tyre /dev/zero", tr + ["--tyre", "/dev/zero"], names=("tyre",)))

    # ---------------------------------------------------------------- snowpack TOML
    add(Case("snowpack TOML", "snowpack /dev/zero", ["drive", "--machine", "forwarder-8w", "--snowpack",
                                                     "/dev/zero"], names=("snowpack",)))
    add(Case("snowpack TOML", "snowpack FIFO", ["drive", "--machine", "forwarder-8w", "--snowpack",
                                                fifo("pack.toml")], names=("snowpack",)))
    add(Case("snowpack TOML", "snowpack negative thickness", ["drive", "--machine", "forwarder-8w", "--snowpack",
                                                              f("neg.toml", '[[layers]]\nthickness = -0.1\n'
                                                                            'snow = "M1"\n')], names=("thickness",)))

    # ---------------------------------------------------------------- maps
    mp = lambda src, dst, *extra: ["map", str(src), "--machine", "forwarder-8w", "--model", SYN, "--check", "0",
                                   "-o", str(dst), *extra]
    ok = grid(T / "ok.nc")
    add(Case("map", "valid grid", mp(ok, T / "ok.zarr"), expect="answer"))
    same = grid(T / "same.nc")            # a map that overwrote its input must not spoil the other cases
    add(Case("map", "output is the input (--overwrite)", mp(same, same, "--overwrite"), names=("output",)))
    add(Case("map", "output is the input (another name for it)", mp(same, T / "sub" / ".." / "same.nc",
                                                                    "--overwrite"), names=("output",),
             setup=lambda: (T / "sub").mkdir(exist_ok=True)))
    add(Case("map", "output the input's work store", mp(T / "ok.zarr", T / "ok.zarr", "--overwrite"),
             names=("output",)))
    for n in ("0", "-1"):
        add(Case("map", f"--max-solves {n}", mp(ok, T / f"ms{n}.zarr", "--max-solves", n), names=("max_solves",)))
    add(Case("map", "--chunk-cells 0", mp(ok, T / "cc.zarr", "--chunk-cells", "0"), names=("chunk_cells",)))
    add(Case("map", "--check -1", mp(ok, T / "ck.zarr", "--check", "-1"), names=("check",)))
    add(Case("map", "--slope -101%", mp(ok, T / "s101.zarr", "--slope", "-101%"), names=("slope",)))
    add(Case("map", "--slope-units without a raster", mp(ok, T / "su.zarr", "--slope-units", "percent"),
             names=("slope_units",)))
    add(Case("map", "--table with --exact", mp(ok, T / "te.zarr", "--exact", "--table", str(T / "ok.zarr")),
             names=("table",)))
    add(Case("map", "time of length 0", mp(grid(T / "t0.nc", nt=0), T / "t0.zarr"), names=("time",)))
    add(Case("map", "latitude of length 0", mp(grid(T / "lat0.nc", nlat=0), T / "lat0.zarr"), names=("latitude",)))
    add(Case("map", "depth a string variable", mp(grid(T / "str.nc", depth_var=(
        ("time", "latitude", "longitude"), np.full((2, 4, 3), "deep"), {"units": "m",
                                                                       "standard_name": "surface_snow_thickness"})),
        T / "str.zarr"), names=("sde",)))
    for name, dens in (("-inf densities", -np.inf), ("1e30 densities", 1e30), ("NaN densities", np.nan),
                       ("densities of 5 kg/m3", 5.0), ("densities of 1000 kg/m3", 1000.0)):
        dpath = grid(T / f"d{len(out)}.nc", density=np.array([[250.0, 250.0, dens]] * 4))
        add(Case("map", name, mp(dpath, T / f"d{len(out)}.zarr"), expect="answer",
                 check=map_bad_cells(T / f"d{len(out)}.zarr", 8)))
    for name, temp in (("snow temperatures of 0 K", 0.0), ("snow temperatures of 400 K", 400.0),
                       ("negative snow temperatures (K)", -5.0), ("snow temperature 280 K", 280.0),
                       ("snow temperature NaN", np.nan)):
        tpath = grid(T / f"t{len(out)}.nc", temp=np.array([[265.0, 265.0, temp]] * 4))
        add(Case("map", name, mp(tpath, T / f"t{len(out)}.zarr"), expect="answer",
                 check=map_bad_cells(T / f"t{len(out)}.zarr", 8)))
    add(Case("map", "degC values labelled K", mp(grid(T / "ck.nc", temp=np.linspace(-20, -1, 24).reshape(2, 4, 3)),
                                                 T / "ckk.zarr"), names=("tsn",)))
    add(Case("map", "negative depths", mp(grid(T / "nd.nc", depth=np.array([[0.3, 0.3, -0.5]] * 4)),
                                          T / "nd.zarr"), expect="answer", check=map_bad_cells(T / "nd.zarr", 8)))
    add(Case("map", "duplicate latitudes", mp(grid(T / "dl.nc", lat=[62.0, 62.1, 62.1, 62.3]), T / "dl.zarr"),
             names=("latitude",)))
    add(Case("map", "NaN latitude", mp(grid(T / "nl.nc", lat=[62.0, np.nan, 62.2, 62.3]), T / "nl.zarr"),
             names=("latitude",)))
    add(Case("map", "non-monotone longitudes", mp(grid(T / "nm.nc", lon=[25.0, 25.2, 25.1]), T / "nm.zarr"),
             names=("longitude",)))
    import pandas as pd
    add(Case("map", "duplicate times", mp(grid(T / "dt.nc", nt=3, times=pd.to_datetime(
        ["2024-01-01", "2024-01-02", "2024-01-02"])), T / "dt.zarr"), names=("time",)))
    add(Case("map", "grid /dev/zero", mp("/dev/zero", T / "z.zarr"), names=("FILE",)))
    add(Case("map", "grid FIFO", mp(fifo("grid.nc"), T / "fifo.zarr"), names=("FILE",)))
    gr = T / "trunc.grib"
    gr.write_bytes(b"GRIB" + b"\x00\x00\x00\x02" + b"\x00" * 8 + b"\x00\x00\x00\x15" + b"\x01" * 20)
    add(Case("map", "truncated GRIB", mp(gr, T / "grib.zarr"), names=("FILE",)))
    add(Case("map", "text file as a grid", mp(f("notgrid.nc", "hello"), T / "ng.zarr"), names=("FILE",)))
    add(Case("map", "grid past the cell-day limit", mp(T / "huge.nc", T / "huge.zarr"), names=("cell",),
             setup=lambda: _huge_grid(T / "huge.nc")))
    add(Case("map", "mapping /dev/zero", mp(ok, T / "mz.zarr", "--mapping", "/dev/zero"), names=("mapping",)))
    add(Case("map", "mapping FIFO", mp(ok, T / "mf.zarr", "--mapping", fifo("map.toml")), names=("mapping",)))
    add(Case("map", "slope grid /dev/zero", mp(ok, T / "sz.zarr", "--slope", "/dev/zero"), names=("slope",)))
    add(Case("map-plot", "map-plot of a text file", ["map-plot", f("plot.zarr", "x"), "-o", str(T / "p.png")],
             names=("STORE",)))

    # ---------------------------------------------------------------- GeoTIFF slope
    a = np.ones((6, 5), dtype="float32")
    gt = lambda name, **kw: mp(ok, T / f"{name}.zarr", "--slope", str(write_tiff(T / f"{name}.tif", a, **kw)))
    add(Case("GeoTIFF slope", "valid GeoTIFF", gt("gok"), expect="answer"))
    for name, kw in [
        ("RowsPerStrip 0", {"tags": {278: (4, [0])}}),
        ("TileWidth 0", {"tags": {322: (3, [0]), 323: (3, [16]), 324: (4, [8]), 325: (4, [120])}, "drop": (273, 278, 279)}),
        ("width stored as ASCII", {"tags": {256: (2, "5")}}),
        ("width stored as DOUBLE", {"tags": {256: (12, [5.0])}}),
        ("negative width", {"tags": {256: (9, [-5])}}),
        ("LZW garbage", {"tags": {259: (3, [5])}}),
        ("GeoKey count past the directory", {"keys": [1, 1, 0, 40, 1024, 0, 1, 2]}),
        ("ModelPixelScale with one value", {"tags": {33550: (12, [0.1])}}),
        ("ModelPixelScale NaN", {"tags": {33550: (12, [float("nan"), 0.1, 0.0])}}),
        ("short ModelTransformation", {"scale": None, "tags": {34264: (12, [0.1, 0.0, 24.9])}}),
        ("declared 4e9 pixels", {"tags": {256: (4, [65536]), 257: (4, [65536])}}),
        ("no georeferencing", {"scale": None}),
        ("no GeoKeys", {"drop": (34735,)}),
        ("projected CRS on a lat/lon map", {"keys": [1, 1, 0, 3, 1024, 0, 1, 1, 1025, 0, 1, 1, 3072, 0, 1, 3067]}),
        ("units metres", {"units": "m"}),
        ("three bands", {"tags": {277: (3, [3])}}),
        ("strip offset past the end", {"tags": {273: (4, [10 ** 9])}}),
        ("does not cover the map", {"tie": (10.0, 10.0)}),
    ]:
        add(Case("GeoTIFF slope", name, gt(name.replace(" ", "_").replace("/", "-"), **kw), names=("slope",)))
    # another CRS with an EPSG code is sampled at the map's cells through pyproj (docs/maps.md): NAD83 is answered
    add(Case("GeoTIFF slope", "NAD83 lat/lon", gt("NAD83_lat-lon", keys=[1, 1, 0, 3, 1024, 0, 1, 2, 1025, 0, 1, 1,
                                                                          2048, 0, 1, 4269]), expect="answer"))
    # GDAL reads a strip only to the raster's declared size, and recounts a bogus StripByteCounts from the image's
    # size (as libtiff does): both are read as the rasters they declare, without a blow-up
    add(Case("GeoTIFF slope", "Deflate bomb (600 MB from 5 x 5)", mp(ok, T / "bomb.zarr", "--slope",
                                                                    str(T / "bomb.tif")), expect="answer",
             setup=lambda: _bomb(T / "bomb.tif")))
    add(Case("GeoTIFF slope", "strip byte count past the end", gt("sbc", tags={279: (4, [10 ** 9])}),
             expect="answer"))
    add(Case("GeoTIFF slope", "GeoTIFF /dev/zero (a .tif link)", mp(ok, T / "dz.zarr", "--slope", str(T / "zero.tif")),
             names=("slope",), setup=lambda: (T / "zero.tif").exists() or os.symlink("/dev/zero", T / "zero.tif")))
    add(Case("GeoTIFF slope", "GeoTIFF FIFO", mp(ok, T / "gf.zarr", "--slope", fifo("slope.tif")), names=("slope",)))
    add(Case("GeoTIFF slope", "truncated GeoTIFF", mp(ok, T / "tt.zarr", "--slope", str(T / "trunc.tif")),
             names=("slope",), setup=lambda: (T / "trunc.tif").write_bytes(
                 write_tiff(T / "full.tif", a).read_bytes()[:60])))
    add(Case("GeoTIFF slope", "slope 200 % in a cell", mp(ok, T / "s200.zarr", "--slope", str(write_tiff(
        T / "s200.tif", np.full((6, 5), 200.0, dtype="float32")))), expect="answer",
        check=map_bad_cells(T / "s200.zarr", 24)))

    # ---------------------------------------------------------------- sweeps
    sw = f("sw.toml", '[axes]\nsnow = ["M1"]\ndepth = [0.1, 0.2]\n')
    add(Case("sweep", "output is the sweep file", ["sweep", sw, "-o", sw, "--solver", "synthetic", "--workers", "0"],
             names=("output",)))
    add(Case("sweep", "valid sweep", ["sweep", sw, "-o", str(T / "sw.zarr"), "--solver", "synthetic", "--workers",
                                      "0"], expect="answer"))
    add(Case("sweep", "sweep-plot output is the results", ["sweep-plot", str(T / "sw.zarr"), "-o",
                                                            str(T / "sw.zarr" / "x.png")], names=("output",)))

    # ---------------------------------------------------------------- readers fed /dev/zero
    for name, argv, names in [
        ("snow file", ["passes", "--snow", "/dev/zero", "--depth", "0.15"], ("snow",)),
        ("tyre file", ["passes", "--snow", "M1", "--depth", "0.15", "--tyre", "/dev/zero"], ("tyre",)),
        ("machine show", ["machine", "show", "/dev/zero"], ("machine",)),
        ("pit CSV (link)", ["snow", "pit", str(T / "zero.csv")], ("pit",)),
        ("CAAML (link)", ["snow", "pit", str(T / "zero.xml")], ("CAAML",)),
        ("sweep spec", ["sweep", "/dev/zero", "-o", str(T / "sw.zarr")], ("sweep",)),
        ("map-plot store", ["map-plot", "/dev/zero", "-o", str(T / "z.png")], ("STORE",)),
        ("tyre show", ["tyre", "show", "/dev/zero"], ("tyre",)),
        ("map grid (.nc link)", mp(T / "zero.nc", T / "zn.zarr"), ("FILE",)),
        ("lab data", ["lab", "fit", "/dev/zero"], ()),
    ]:
        add(Case("readers fed /dev/zero", name, argv, names=names, setup=_zero_links(T)))
    return out


def _zero_links(T):
    def make():
        for n in ("zero.csv", "zero.xml", "zero.nc"):
            if not os.path.lexists(T / n):
                os.symlink("/dev/zero", T / n)
    return make


def _bomb(path):
    """A 5 x 5 float32 GeoTIFF whose one Deflate strip inflates to 600 MB."""
    comp = zlib.compressobj(9)
    chunk = b"\0" * (1 << 20)
    raw = b"".join(comp.compress(chunk) for _ in range(600)) + comp.flush()
    write_tiff(path, np.ones((5, 5), dtype="float32"), compression=8, payload=raw)


def _huge_grid(path):
    """A grid of 10^5 x 10^4 cells x 400 times declared (NetCDF, unlimited data never written)."""
    import netCDF4
    with netCDF4.Dataset(path, "w") as nc:
        nc.createDimension("time", 400)
        nc.createDimension("latitude", 100_000)
        nc.createDimension("longitude", 10_000)
        t = nc.createVariable("time", "f8", ("time",))
        t.units = "days since 2024-01-01"
        t[:] = np.arange(400)
        la = nc.createVariable("latitude", "f8", ("latitude",))
        la.units = "degrees_north"
        la[:] = np.linspace(60, 70, 100_000)
        lo = nc.createVariable("longitude", "f8", ("longitude",))
        lo.units = "degrees_east"
        lo[:] = np.linspace(20, 30, 10_000)
        for name, units in (("sde", "m"), ("rsn", "kg m**-3"), ("tsn", "K")):
            v = nc.createVariable(name, "f4", ("time", "latitude", "longitude"), fill_value=np.float32(300.0))
            v.units = units


# ------------------------------------------------------------------ running
def _child(case: Case, tmp: Path, timeout: float) -> int:
    """Run one case in this (forked) process; the exit status is the class code."""
    from snowwheel.cli.main import run
    signal.alarm(int(timeout))
    err = io.StringIO()
    try:
        if case.setup is not None:
            case.setup()
        saved = sys.stderr
        sys.stderr = err
        try:
            rc = case.argv() if callable(case.argv) else run([str(a) for a in case.argv])
        finally:
            sys.stderr = saved
    except MemoryError:
        print("MemoryError", file=sys.__stderr__)
        return 4
    except _Alarm:
        return 3
    except BaseException:  # noqa: BLE001
        print(traceback.format_exc()[-600:], file=sys.__stderr__)
        return 2
    text = err.getvalue()
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.startswith(("snowwheel: warning:",
                                                                                "snowwheel: compiling"))]
    print(text.strip()[-800:], file=sys.__stderr__)
    if case.expect == "answer":
        if rc != 0:
            return 2 if rc not in (2, 3) else 5
        warned = [ln for ln in text.splitlines() if ln.startswith("snowwheel: warning:")]
        if case.names and not any(all(n in ln for n in case.names) for ln in warned):
            print(f"NO WARNING NAMING {case.names}", file=sys.__stderr__)
            return 5
        if case.check is not None:
            problem = case.check(tmp)
            if problem:
                print("CHECK: " + problem, file=sys.__stderr__)
                return 5
        return 1
    if rc == 0:
        return 5
    if rc != 2:
        return 2
    if "Traceback" in text:
        return 2
    if len(lines) != 1 or not all(n.lower() in lines[0].lower() for n in case.names):
        print(f"NOT ONE LINE NAMING {case.names}", file=sys.__stderr__)
        return 5
    return 0


class _Alarm(BaseException):
    pass


def _on_alarm(signum, frame):
    raise _Alarm()


def run_case(case: Case, tmp: Path, timeout: float, memory: int) -> tuple[str, str, float]:
    r, w = os.pipe()
    t0 = time.perf_counter()
    pid = os.fork()
    if pid == 0:
        os.close(r)
        os.dup2(w, 2)
        os.dup2(os.open(os.devnull, os.O_WRONLY), 1)
        signal.signal(signal.SIGALRM, _on_alarm)
        resource.setrlimit(resource.RLIMIT_AS, (memory, memory))
        code = 2
        try:
            code = _child(case, tmp, timeout)
        finally:
            sys.stderr.flush()
            os._exit(code)
    os.close(w)
    buf = bytearray()
    deadline = t0 + timeout + 10
    os.set_blocking(r, False)
    status = None
    while True:
        try:
            chunk = os.read(r, 65536)
            if chunk:
                buf += chunk
        except BlockingIOError:
            pass
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            break
        if time.perf_counter() > deadline:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
            status = None
            break
        time.sleep(0.02)
    try:
        while chunk := os.read(r, 65536):
            buf += chunk
    except (BlockingIOError, OSError):
        pass
    os.close(r)
    wall = time.perf_counter() - t0
    text = buf.decode(errors="replace")
    if status is None:
        return "hang", text, wall
    if os.WIFSIGNALED(status):
        sig = os.WTERMSIG(status)
        return ("blow-up" if sig in (signal.SIGKILL, signal.SIGSEGV, signal.SIGABRT) else "traceback"), \
            text + f" [signal {sig}]", wall
    code = os.WEXITSTATUS(status)
    return {0: "refused", 1: "answered", 2: "traceback", 3: "hang", 4: "blow-up", 5: "accepted"}.get(
        code, "traceback"), text, wall


def _vm_size() -> int:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmSize:"):
            return int(line.split()[1]) * 1024
    return 0


def warm_up(tmp: Path) -> None:
    """Compile the kernels and import every surface once, in the parent (the children fork from it)."""
    from snowwheel.cli.main import run
    import snowwheel.maps  # noqa: F401
    saved = sys.stdout, sys.stderr
    sys.stdout = sys.stderr = io.StringIO()
    try:
        run(["drive", "--machine", "forwarder-8w", "--snow", "M3", "--depth", "0.3"])
        run(["traction", "--snow", "M1", "--depth", "0.15"])
        run(["passes", "--snow", "M1", "--depth", "0.15"])
        run(["snow", "estimate", "--density", "300", "--wetness", "D", "--grain-type", "RG"])
    finally:
        sys.stdout, sys.stderr = saved


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--only", help="one surface (or a part of its name)")
    ap.add_argument("--case", help="cases whose name holds this text")
    ap.add_argument("--surface", action="append", default=[], help="the cases of this surface (its whole name; "
                    "repeatable): the suite runs the surfaces in parts, each part in its own interpreter")
    ap.add_argument("--not-surface", action="append", default=[], help="all cases but those of this surface "
                    "(its whole name; repeatable)")
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--memory-gib", type=float, default=2.0, help="address space allowed above the parent's")
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--verbose", "-v", action="store_true", help="every case's stderr")
    ap.add_argument("--json", help="write each case's class to this file")
    a = ap.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="snowwheel-adversarial-") as d:
        tmp = Path(d)
        all_cases = cases(tmp)
        sel = [c for c in all_cases if (not a.only or a.only.lower() in c.surface.lower())
               and (not a.case or a.case.lower() in c.name.lower())
               and (not a.surface or c.surface in a.surface) and c.surface not in a.not_surface]
        if a.list:
            for c in sel:
                print(f"{c.surface:28s} {c.name}")
            return 0
        warm_up(tmp)
        memory = _vm_size() + int(a.memory_gib * 2 ** 30)
        table: dict[str, Counter] = {}
        bad, records = [], []
        for c in sel:
            cls, text, wall = run_case(c, tmp, a.timeout, memory)
            ok = cls == ("answered" if c.expect == "answer" else "refused")
            table.setdefault(c.surface, Counter())[cls] += 1
            records.append({"surface": c.surface, "case": c.name, "expect": c.expect, "class": cls,
                            "wall_s": round(wall, 2),
                            "stderr": text.strip()[-400:]})
            last = text.strip().splitlines()[-1] if text.strip() else ""
            if not ok:
                bad.append((c, cls, text))
            if a.verbose or not ok:
                print(f"[{cls:9s}] {c.surface}: {c.name} ({wall:.1f} s): {last[:300]}", flush=True)
        head = "| surface | tried | clean refusal | answered (valid) | traceback | hang | blow-up | accepted silently |"
        print("\n" + head + "\n|" + "---|" * 8)
        tot = Counter()
        for s, cnt in table.items():
            n = sum(cnt.values())
            tot.update(cnt)
            tot["tried"] += n
            print(f"| {s} | {n} | " + " | ".join(str(cnt[k]) for k in CLASSES) + " |")
        print(f"| **total** | **{tot['tried']}** | " + " | ".join(f"**{tot[k]}**" for k in CLASSES) + " |")
        if a.json:
            Path(a.json).write_text(json.dumps(records, indent=1))
        return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
