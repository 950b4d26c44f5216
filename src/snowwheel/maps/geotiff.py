"""A small reader of baseline GeoTIFF rasters for the map's slope (docs/maps.md, "Input"), in NumPy and the
standard library (no GDAL, rioxarray or tifffile).

Read: the first image of a classic or BigTIFF file, either byte order; one band (SamplesPerPixel 1); strips or
tiles; uncompressed, Deflate (zlib), LZW or PackBits; predictor 1 (none), 2 (horizontal differencing, integers)
or 3 (floating point); unsigned and signed integers of 8-64 bits and float32/64. Georeferencing: ModelPixelScale
with one ModelTiepoint, or a ModelTransformation without rotation, giving regular x / y coordinates of the pixel
centres (PixelIsArea or PixelIsPoint); the GeoKeyDirectory's model type and EPSG code; GDAL's nodata (tag 42113,
read as NaN) and band unit type, scale and offset (tag 42112). Anything else is one InputError line naming what it is.
Sources: TIFF Revision 6.0 (Adobe 1992) and its LZW and predictor sections; Adobe Photoshop TIFF Technical Note 3
(predictor 3); OGC GeoTIFF 1.1 (19-008r4).
"""
from __future__ import annotations

import struct
import xml.etree.ElementTree as ET
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError

COMPRESSION = {1: "none", 5: "LZW", 8: "Deflate", 32946: "Deflate", 32773: "PackBits"}
"""Compression codes read (TIFF tag 259)."""
COMPRESSION_NAMES = {2: "CCITT RLE", 3: "CCITT G3", 4: "CCITT G4", 6: "old JPEG", 7: "JPEG", 34712: "JPEG 2000",
                     34887: "LERC", 34925: "LZMA", 50000: "ZSTD", 50001: "WebP", 50002: "JPEG XL"}

_TYPES = {1: "B", 2: "s", 3: "H", 4: "I", 5: "II", 6: "b", 7: "B", 8: "h", 9: "i", 10: "ii", 11: "f", 12: "d",
          16: "Q", 17: "q", 18: "Q"}
_SIZES = {1: 1, 2: 1, 3: 2, 4: 4, 5: 8, 6: 1, 7: 1, 8: 2, 9: 4, 10: 8, 11: 4, 12: 8, 16: 8, 17: 8, 18: 8}
_DTYPES = {(1, 8): "u1", (1, 16): "u2", (1, 32): "u4", (1, 64): "u8", (2, 8): "i1", (2, 16): "i2", (2, 32): "i4",
           (2, 64): "i8", (3, 32): "f4", (3, 64): "f8"}


@dataclass(frozen=True, kw_only=True)
class GeoTiff:
    """One band of a GeoTIFF with its pixel-centre coordinates."""

    values: np.ndarray
    """The band, rows top down (float64; the nodata value as NaN; GDAL's offset + scale x stored, where given)."""
    x: np.ndarray
    """x (easting or longitude) of each column's pixel centres."""
    y: np.ndarray
    """y (northing or latitude) of each row's pixel centres."""
    epsg: int | None
    """EPSG code of the CRS (GeographicTypeGeoKey or ProjectedCSTypeGeoKey), None where user-defined."""
    geographic: bool
    """Whether the CRS is geographic (GTModelTypeGeoKey 2): x longitude, y latitude in degrees."""
    units: str
    """The band's unit type (GDAL metadata), '' where none."""
    nodata: float | None
    """GDAL's nodata value, where given."""
    linear_units: int | None
    """ProjLinearUnitsGeoKey (EPSG unit code, 9001 metre) of a projected CRS, where given."""


def _refuse(path, allowed: str):
    raise InputError("slope", str(path), allowed)


def read_tiff(path) -> tuple[np.ndarray, dict]:
    """The first image of a TIFF file as a 2-D array (its own dtype, native byte order) and its tags {tag: value
    tuple or str}; a file or a layout this reader does not read is one InputError line."""
    data = Path(path).read_bytes()
    if data[:2] not in (b"II", b"MM"):
        _refuse(path, "a TIFF file (it does not start with II or MM)")
    bo = "<" if data[:2] == b"II" else ">"
    magic = struct.unpack(bo + "H", data[2:4])[0]
    try:
        if magic == 42:
            big, (ifd,) = False, struct.unpack(bo + "I", data[4:8])
        elif magic == 43:
            big, (ifd,) = True, struct.unpack(bo + "Q", data[8:16])
        else:
            _refuse(path, f"a TIFF or BigTIFF file (version {magic})")
        tags = _ifd(data, bo, ifd, big)
    except struct.error:
        _refuse(path, "a TIFF file (it ends inside its header or directory)")
    return _image(path, data, bo, tags), tags


def _ifd(data: bytes, bo: str, offset: int, big: bool) -> dict:
    """The tags of the image file directory at ``offset``."""
    n = struct.unpack_from(bo + ("Q" if big else "H"), data, offset)[0]
    pos, size, inline = offset + (8 if big else 2), (20 if big else 12), (8 if big else 4)
    tags = {}
    for _ in range(n):
        if big:
            tag, typ, count = struct.unpack_from(bo + "HHQ", data, pos)
        else:
            tag, typ, count = struct.unpack_from(bo + "HHI", data, pos)
        pos += size
        if typ not in _TYPES:
            continue                                  # a type of no baseline tag: skipped, as TIFF readers do
        nbytes = _SIZES[typ] * count
        at = pos - inline
        if nbytes > inline:
            at = struct.unpack_from(bo + ("Q" if big else "I"), data, at)[0]
        raw = data[at:at + nbytes]
        if len(raw) < nbytes:
            raise struct.error("short tag")
        if typ == 2:
            tags[tag] = raw.split(b"\0")[0].decode("latin-1")
        elif typ in (5, 10):
            v = struct.unpack(bo + _TYPES[typ][0] * (2 * count), raw)
            tags[tag] = tuple(v[k] / v[k + 1] if v[k + 1] else float("nan") for k in range(0, len(v), 2))
        else:
            tags[tag] = struct.unpack(bo + _TYPES[typ] * count, raw)
    return tags


def _one(tags, tag, default=None):
    v = tags.get(tag)
    return default if v is None else v[0]


def _image(path, data: bytes, bo: str, tags: dict) -> np.ndarray:
    width, height = _one(tags, 256), _one(tags, 257)
    if not width or not height:
        _refuse(path, "a TIFF image with ImageWidth and ImageLength")
    spp = _one(tags, 277, 1)
    if spp != 1:
        _refuse(path, f"a single-band GeoTIFF (it has {spp} samples per pixel: extract the band first, e.g. "
                      "gdal_translate -b 1)")
    bps, fmt = _one(tags, 258, 1), _one(tags, 339, 1)
    dtype = _DTYPES.get((fmt, bps))
    if dtype is None:
        _refuse(path, f"a GeoTIFF of 8-64-bit integers or 32/64-bit floats (SampleFormat {fmt}, {bps} bits)")
    dt = np.dtype(dtype).newbyteorder(bo)
    comp = _one(tags, 259, 1)
    if comp not in COMPRESSION:
        _refuse(path, f"a GeoTIFF uncompressed or compressed with Deflate, LZW or PackBits (compression "
                      f"{COMPRESSION_NAMES.get(comp, comp)}: re-encode it, e.g. gdal_translate -co COMPRESS=DEFLATE)")
    pred = _one(tags, 317, 1)
    if pred not in (1, 2, 3) or (pred == 2 and fmt == 3) or (pred == 3 and fmt != 3):
        _refuse(path, f"a GeoTIFF with predictor 1, 2 (integers) or 3 (floats) (predictor {pred}, SampleFormat {fmt})")
    if 322 in tags:
        bw, bh = _one(tags, 322), _one(tags, 323)
        offsets, counts = tags.get(324), tags.get(325)
        across = -(-width // bw)
        places = [((k // across) * bh, (k % across) * bw) for k in range(len(offsets or ()))]
        if len(places) != across * -(-height // bh):
            _refuse(path, "a tiled TIFF with one offset per tile")
    else:
        bw, bh = width, min(_one(tags, 278, height), height)
        offsets, counts = tags.get(273), tags.get(279)
        places = [(k * bh, 0) for k in range(len(offsets or ()))]
        if len(places) != -(-height // bh):
            _refuse(path, "a TIFF with one offset per strip")
    if counts is None or len(counts) != len(offsets):
        _refuse(path, "a TIFF with the byte count of every strip or tile")
    out = np.empty((height, width), dtype=dt.newbyteorder("="))
    for (r0, c0), off, n in zip(places, offsets, counts):
        rows = bh if 322 in tags else min(bh, height - r0)
        need = rows * bw * dt.itemsize
        raw = _decode(path, data[off:off + n], comp, need)
        if len(raw) < need:
            _refuse(path, f"a TIFF whose strips and tiles hold their pixels (one holds {len(raw)} of {need} bytes)")
        block = _unpredict(np.frombuffer(raw[:need], dtype=np.uint8).reshape(rows, bw * dt.itemsize), pred, dt)
        h, w = min(rows, height - r0), min(bw, width - c0)
        out[r0:r0 + h, c0:c0 + w] = block[:h, :w]
    return out


def _decode(path, raw: bytes, comp: int, need: int) -> bytes:
    if comp == 1:
        return raw
    if comp in (8, 32946):
        try:
            return zlib.decompress(raw)
        except zlib.error as exc:
            _refuse(path, f"a GeoTIFF whose Deflate data decode ({exc})")
    if comp == 32773:
        return packbits_decode(raw)
    return lzw_decode(raw, need)


def _unpredict(rows_bytes: np.ndarray, pred: int, dt: np.dtype) -> np.ndarray:
    """A block's samples (rows x columns, native order) from its bytes, undoing the predictor."""
    if pred == 3:           # byte planes, most significant first, each differenced along the row (TN 3)
        acc = np.cumsum(rows_bytes, axis=1, dtype=np.uint8)
        n = dt.itemsize
        w = acc.shape[1] // n
        planes = acc.reshape(acc.shape[0], n, w).transpose(0, 2, 1)        # rows x columns x bytes, MSB first
        vals = np.ascontiguousarray(planes).view(dt.newbyteorder(">")).reshape(acc.shape[0], w)
        return vals.astype(dt.newbyteorder("="))
    vals = rows_bytes.view(dt).astype(dt.newbyteorder("="))
    if pred == 2:
        vals = np.cumsum(vals, axis=1, dtype=vals.dtype)                   # integers wrap as in the file
    return vals


def packbits_decode(raw: bytes) -> bytes:
    """PackBits run-length decoding (TIFF 6.0, section 9)."""
    out, i, n = bytearray(), 0, len(raw)
    while i < n:
        h = raw[i]
        i += 1
        if h < 128:
            out += raw[i:i + h + 1]
            i += h + 1
        elif h > 128:
            out += raw[i:i + 1] * (257 - h)
            i += 1
    return bytes(out)


def lzw_decode(raw: bytes, need: int | None = None) -> bytes:
    """TIFF LZW decoding (TIFF 6.0, section 13: codes read most significant bit first, 9 to 12 bits wide, the
    width growing one code early, at 511, 1023 and 2047 entries; 256 clears the table, 257 ends)."""
    table = [bytes([k]) for k in range(256)] + [b"", b""]
    out = bytearray()
    padded = raw + b"\0\0\0\0"
    nbits = 8 * len(raw)
    pos, width, prev = 0, 9, None
    while pos + width <= nbits:
        word = int.from_bytes(padded[pos >> 3:(pos >> 3) + 4], "big")     # the code lies within these 32 bits
        code = (word >> (32 - (pos & 7) - width)) & ((1 << width) - 1)
        pos += width
        if code == 257:
            break
        if code == 256:
            del table[258:]
            width, prev = 9, None
            continue
        if prev is None:
            entry = table[code]
        elif code < len(table):
            entry = table[code]
            table.append(prev + entry[:1])
        elif code == len(table):
            entry = prev + prev[:1]
            table.append(entry)
        else:
            raise InputError("slope", "LZW data", "TIFF LZW codes (a code beyond the table)")
        out += entry
        prev = entry
        if len(table) + 1 >= (1 << width) and width < 12:
            width += 1
        if need is not None and len(out) >= need:
            break
    return bytes(out)


def _geokeys(tags: dict) -> dict:
    """The GeoKeyDirectory (34735) as {key: value}, values from the directory itself, GeoDoubleParams (34736) or
    GeoAsciiParams (34737)."""
    d = tags.get(34735)
    if not d or len(d) < 4:
        return {}
    keys = {}
    for k in range(d[3]):
        key, loc, count, val = d[4 + 4 * k: 8 + 4 * k]
        if loc == 0:
            keys[key] = val
        elif loc == 34736:
            keys[key] = tags.get(34736, ())[val:val + count]
        elif loc == 34737:
            keys[key] = str(tags.get(34737, ""))[val:val + count].rstrip("|")
    return keys


def _gdal_metadata(path, tags: dict) -> tuple[str, float, float]:
    """(unit type, scale, offset) of the band from GDAL's metadata (tag 42112: the Items of role 'unittype', or
    one named units; 'scale' and 'offset', the values being offset + scale x stored); '', 1, 0 where absent."""
    text = tags.get(42112)
    units, scale, offset = "", 1.0, 0.0
    if not isinstance(text, str) or not text.strip():
        return units, scale, offset
    try:
        root = ET.fromstring(text)
    except ET.ParseError:
        return units, scale, offset
    for item in root.iter("Item"):
        role, value = item.get("role"), (item.text or "").strip()
        if role == "unittype" or (not units and str(item.get("name", "")).lower() == "units"):
            units = value
        elif role in ("scale", "offset"):
            try:
                v = float(value)
            except ValueError:
                _refuse(path, f"a GeoTIFF whose GDAL {role} is a number (it is {value!r})")
            scale, offset = (v, offset) if role == "scale" else (scale, v)
    return units, scale, offset


def read_geotiff(path) -> GeoTiff:
    """One band of a GeoTIFF with the coordinates of its pixel centres and its CRS (module docstring); a file
    without georeferencing, a rotated or irregular one, or one this reader does not read is one InputError line."""
    values, tags = read_tiff(path)
    h, w = values.shape
    keys = _geokeys(tags)
    model = keys.get(1024)
    if model not in (1, 2):
        _refuse(path, "a GeoTIFF in a projected or geographic CRS (GTModelTypeGeoKey 1 or 2; it has "
                      f"{'none' if model is None else model})")
    if 33550 in tags and 33922 in tags:
        if len(tags[33922]) != 6:
            _refuse(path, "a GeoTIFF on a regular grid (one ModelTiepoint with ModelPixelScale; it has "
                          f"{len(tags[33922]) // 6} tiepoints)")
        sx, sy = tags[33550][:2]
        i0, j0, _k, x0, y0, _z = tags[33922]
    elif 34264 in tags:
        m = tags[34264]
        if m[1] != 0.0 or m[4] != 0.0:
            _refuse(path, "a GeoTIFF on a north-up grid (its ModelTransformation rotates it: warp it first, e.g. "
                          "gdalwarp)")
        sx, sy, i0, j0, x0, y0 = m[0], -m[5], 0.0, 0.0, m[3], m[7]
    else:
        _refuse(path, "a georeferenced GeoTIFF (ModelPixelScale and ModelTiepoint, or ModelTransformation)")
    centre = 0.5 if keys.get(1025, 1) == 1 else 0.0          # PixelIsArea: the tiepoint is a pixel's corner
    x = x0 + (np.arange(w) + centre - i0) * sx
    y = y0 - (np.arange(h) + centre - j0) * sy
    code = keys.get(2048 if model == 2 else 3072)
    epsg = code if isinstance(code, int) and 1024 <= code < 32767 else None
    nodata = None
    if 42113 in tags:
        try:
            nodata = float(str(tags[42113]).strip())
        except ValueError:
            _refuse(path, f"a GeoTIFF whose GDAL nodata is a number (it is {tags[42113]!r})")
    vals = values.astype(float)
    if nodata is not None and not np.isnan(nodata):
        # a float band's nodata compared in its own precision (GDAL writes it with 17 digits)
        vals[(values == np.asarray(nodata, dtype=values.dtype)) if values.dtype.kind == "f" else vals == nodata] = \
            np.nan
    units, scale, offset = _gdal_metadata(path, tags)
    if (scale, offset) != (1.0, 0.0):
        vals = offset + scale * vals
    return GeoTiff(values=vals, x=x, y=y, epsg=epsg, geographic=model == 2, units=units, nodata=nodata,
                   linear_units=keys.get(3076) if model == 1 else None)
