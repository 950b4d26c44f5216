"""Raw-data files of a lab folder: CSV tables with the unit in each column name, and snow.toml.

Every value is converted to SI here, at the boundary; the fitting code sees SI only. Errors name
the file, the line (1-based, as an editor shows it) or the column, and the problem.
Layouts: docs/measurements.md.
"""
from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._files import read_text, read_toml
from ..errors import InputError

# dimension -> unit suffix -> factor to SI
UNITS: dict[str, dict[str, float]] = {
    "length": {"m": 1.0, "cm": 1e-2, "mm": 1e-3},
    "pressure": {"Pa": 1.0, "kPa": 1e3, "MPa": 1e6},
    "force": {"N": 1.0, "kN": 1e3},
    "velocity": {"m_s": 1.0, "km_h": 1.0 / 3.6},
    "density": {"kg_m3": 1.0, "g_cm3": 1e3},
    "frequency": {"MHz": 1.0, "GHz": 1e3},   # the Snow Fork equations take MHz (snowfork.py)
    "mass": {"g": 1e-3, "kg": 1.0},
    "volume": {"dm3": 1e-3, "l": 1e-3, "m3": 1.0, "cm3": 1e-6},
    "ratio": {"": 1.0},
}


@dataclass(frozen=True)
class Column:
    """A quantity a file must (or may) carry and its dimension."""

    quantity: str
    dimension: str
    required: bool = True

    def forms(self) -> list[str]:
        return [self.quantity if u == "" else f"{self.quantity}_{u}" for u in UNITS[self.dimension]]


@dataclass(frozen=True, kw_only=True)
class Table:
    """One CSV file read and converted to SI."""

    path: Path
    """The file."""
    columns: dict[str, np.ndarray]
    """quantity -> values in SI."""
    lines: np.ndarray
    """1-based line number in the file of each row."""
    headers: dict[str, str]
    """quantity -> the column name as written (for messages)."""

    def __len__(self) -> int:
        return len(self.lines)

    def where(self, i: int, quantity: str) -> str:
        """'line L, column NAME' of row i."""
        return f"line {int(self.lines[i])}, column {self.headers[quantity]}"


def rel(path: Path, root: Path | None) -> str:
    """Path for messages: relative to the lab folder where possible."""
    if root is not None:
        try:
            return str(Path(path).relative_to(root))
        except ValueError:
            pass
    return str(path)


def csv_rows(text: str) -> list[tuple[int, list[str]]]:
    """(1-based line number, cells) of every CSV line that is neither blank nor a '#' comment."""
    return [(ln, r) for ln, r in enumerate(csv.reader(text.splitlines()), start=1)
            if r and not r[0].lstrip().startswith("#") and any(c.strip() for c in r)]


def number_cell(row: list[str], i: int, line: int, header: str, src: str) -> float:
    """Cell ``i`` of a CSV row as a finite float; InputError naming the line and the column otherwise."""
    cell = row[i].strip() if i < len(row) else ""
    try:
        v = float(cell)
    except ValueError:
        raise InputError(f"line {line}, column {header}", cell, "a number", src) from None
    if not math.isfinite(v):
        raise InputError(f"line {line}, column {header}", cell, "a finite number (no NaN or inf)", src)
    return v


def read_table(path: Path, columns: list[Column], *, root: Path | None = None, min_rows: int = 1) -> Table:
    """Read a CSV (comment lines start with '#'), match the columns, convert to SI, reject bad cells."""
    src = rel(path, root)
    text = read_text(path, "CSV", encoding="utf-8-sig")   # snowwheel._files: one line for any unreadable file
    rows = csv_rows(text)
    if not rows:
        raise InputError("header", None, "a header line naming the columns", src)
    header_line, header = rows[0]
    header = [h.strip() for h in header]
    data = rows[1:]
    found: dict[str, tuple[int, str, float]] = {}
    for col in columns:
        hits = [(i, h) for i, h in enumerate(header) if h in col.forms()]
        if len(hits) > 1:
            raise InputError(f"column {col.quantity}", [h for _, h in hits], "one column per quantity", src)
        if not hits:
            if col.required:
                raise InputError(f"column {col.quantity}", None, "a column named one of " + ", ".join(col.forms())
                                 + f" (found: {', '.join(header)})", src)
            continue
        i, h = hits[0]
        unit = h[len(col.quantity) + 1:] if h != col.quantity else ""
        found[col.quantity] = (i, h, UNITS[col.dimension][unit])
    if len(data) < min_rows:
        raise InputError("rows", len(data), f"at least {min_rows} data rows", src)
    out: dict[str, np.ndarray] = {}
    for q, (i, h, factor) in found.items():
        vals = np.empty(len(data))
        for k, (ln, r) in enumerate(data):
            vals[k] = number_cell(r, i, ln, h, src) * factor
        out[q] = vals
    return Table(path=Path(path), columns=out, lines=np.array([ln for ln, _ in data]),
                 headers={q: h for q, (_, h, _) in found.items()})


def check_not_negative(t: Table, quantity: str, *, tolerance_share: float = 0.0, root: Path | None = None) -> None:
    """Reject values below -tolerance_share * max(values) (zero-offset noise of a load cell is kept)."""
    v = t.columns[quantity]
    tol = tolerance_share * max(float(np.max(v)), 0.0)
    bad = np.nonzero(v < -tol)[0]
    if bad.size:
        i = int(bad[0])
        allowed = ">= 0" if tol == 0 else f">= -{tolerance_share:.0%} of the file's largest value ({-tol:g} SI)"
        raise InputError(t.where(i, quantity), float(v[i]), f"a value {allowed}", rel(t.path, root))


# ---------------------------------------------------------------- snow.toml
@dataclass(frozen=True)
class Key:
    """One snow.toml key: name (with its unit), factor to SI, allowed range in the written unit."""

    name: str
    factor: float
    lo: float | None
    hi: float | None
    kind: type = float


SNOW_TOML_KEYS: dict[str, Key] = {k.name: k for k in [
    Key("name", 1.0, None, None, str),
    Key("description", 1.0, None, None, str),
    Key("density_kg_m3", 1.0, 20.0, 917.0),
    Key("density_sd_kg_m3", 1.0, 0.0, 917.0),
    Key("water_content_pct_wgt", 1e-2, 0.0, 30.0),
    Key("water_content_sd_pct_wgt", 1e-2, 0.0, 30.0),
    Key("temperature_C", 1.0, -100.0, 10.0),
    Key("grain_size_mm", 1e-3, 0.0, 50.0),
    Key("grain_size_sd_mm", 1e-3, 0.0, 50.0),
    Key("greatest_grain_mm", 1e-3, 0.0, 50.0),
    Key("smallest_grain_mm", 1e-3, 0.0, 50.0),
    Key("heterogeneity_pct", 1.0, 0.0, 1000.0),
    Key("length_to_width", 1.0, 0.0, 100.0),
    Key("plate_test_depth_m", 1.0, 0.0, 5.0),
    Key("scale_box_volume_dm3", 1e-3, 0.0, 1000.0),
    Key("fork_density_for_wetness", 1.0, None, None, str),
    Key("shear_model", 1.0, None, None, str),
    Key("friction_fix_a_mu", 1.0, None, None, bool),
    Key("outlier_limit", 1.0, 1.0, 100.0),
    Key("exclude_outliers", 1.0, None, None, bool),
    Key("exclude", 1.0, None, None, list),
]}

CHOICES = {"fork_density_for_wetness": ("scale", "fork"), "shear_model": ("auto", "coulomb", "exponential")}


def read_snow_toml(path: Path, root: Path | None = None) -> dict:
    """snow.toml -> dict of SI values keyed by the SI field (unit suffix kept in the key)."""
    src = rel(path, root)
    if not Path(path).exists():
        raise InputError("snow.toml", str(path), "a snow.toml in the lab folder (docs/measurements.md)")
    raw = read_toml(path, "snow.toml")   # snowwheel._files: one line for any unreadable file
    out: dict = {}
    for k, v in raw.items():
        if k not in SNOW_TOML_KEYS:
            raise InputError(k, v, "one of the snow.toml keys " + ", ".join(SNOW_TOML_KEYS), src)
        key = SNOW_TOML_KEYS[k]
        if key.kind is float:
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise InputError(k, v, "a finite number", src)
            if (key.lo is not None and v < key.lo) or (key.hi is not None and v > key.hi):
                raise InputError(k, v, f"[{key.lo:g}, {key.hi:g}]", src)
            out[k] = float(v) * key.factor
        else:
            if not isinstance(v, key.kind):
                raise InputError(k, v, f"a {key.kind.__name__}", src)
            if k in CHOICES and v not in CHOICES[k]:
                raise InputError(k, v, "one of " + ", ".join(CHOICES[k]), src)
            if k == "exclude" and not all(isinstance(x, str) for x in v):
                raise InputError(k, v, "a list of file names relative to the lab folder", src)
            out[k] = v
    return out


_PLATE_RE = re.compile(r"^d(\d+(?:\.\d+)?)mm[_-](.+)\.csv$")
_SHEAR_RE = re.compile(r"^p(\d+(?:\.\d+)?)kPa[_-](.+)\.csv$")


def plate_diameter(path: Path, root: Path | None = None) -> float:
    """Plate diameter (m) from a file name 'd<diameter>mm_<replication>.csv'."""
    m = _PLATE_RE.match(path.name)
    if not m:
        raise InputError("file name", rel(path, root), "plate/d<diameter>mm_<replication>.csv, e.g. plate/d70mm_1.csv")
    return float(m.group(1)) * 1e-3


def shear_normal_pressure(path: Path, root: Path | None = None) -> float:
    """Nominal normal pressure (Pa) from a file name 'p<pressure>kPa_<replication>.csv'."""
    m = _SHEAR_RE.match(path.name)
    if not m:
        raise InputError("file name", rel(path, root), "shear/p<normal pressure>kPa_<replication>.csv, e.g. shear/p70kPa_1.csv")
    return float(m.group(1)) * 1e3
