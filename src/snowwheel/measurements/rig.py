"""Mobility-rig data reduction (Ala-Ilomaki 2000, 3.4-3.7): the logged channels of a run and of the bare-track
run -> per pass wheel slip, sinkage, the final length of compressed snow s_sf and the motion resistance per wheel,
each with its uncertainty from Table 1's accuracies, propagated as root-sum-square (Doebelin 1990, pp. 58-67, the
method of 3.5).

Every step is a named pure function on SI arrays; :func:`reduce_rig_run` only orders them. Coordinates: heights
up-positive from one fixed datum on the levelled support frame (3.4: "the reference of all the vertical position
measurements"), the same datum in the run and in the bare-track run; x along the track in the direction of travel.
Layout of the files and the geometry: docs/measurements.md, "Mobility rig". Nothing here prints or plots.
"""
from __future__ import annotations

import csv
import math
import re
import warnings
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from .._files import parse_toml, read_text, read_toml, write_atomic
from ..errors import InputError
from ..kinematics.cycloid import slip_from_velocities
from ..units import to_si, unit_factor
from .io import csv_rows, number_cell


class RigWarning(UserWarning):
    """A reduction that ran on a stand-in value or an unfiltered record: the same text is in ``.warnings``."""


# ------------------------------------------------------------------------------------------- geometry
@dataclass(frozen=True, kw_only=True)
class RigGeometry:
    """The rig's geometry, scales and Table 1 accuracies, SI. Defaults: the dissertation's rig
    (measurements/data/rig.toml, each value cited there)."""

    towbar_length: float
    """Tow-bar pivot (guide car) to the axle along the bar, m."""
    towbar_offset: float
    """Height of the bar's line above the axle centre at the cart end, m."""
    deflected_radius_snow: float
    """Axle to the wheel's lowest point in snow (r_d), m."""
    deflected_radius_bare: float
    """Axle to the track surface on the bare track, m."""
    rolling_radius: float
    """r_0, the slip scale, m."""
    pulses_per_revolution: int
    """Rotation pulses per wheel revolution, -."""
    axle_load: float
    """Weight on the axle W, N."""
    wheels: int
    """Wheels on the axle, -."""
    measured_length: float
    """Track length between the start and stop points of a run, m."""
    filter_cutoff: float
    """Low-pass cut-off of the axle-height records, Hz."""
    filter_order: int
    """Order of the Butterworth low-pass, -."""
    accuracy_force_snow: float
    """Table 1, motion resistance in snow, N per wheel."""
    accuracy_force_bare: float
    """Table 1, motion resistance on the bare track, N per wheel."""
    accuracy_rotation_angle: float
    """Table 1, axle rotation angle, rad."""
    accuracy_axle_height: float
    """Table 1, axle height, m."""
    accuracy_towbar_height: float
    """Table 1, tow-bar height, m."""
    placeholders: tuple = ()
    """Keys still at a stand-in value (no number in the dissertation): each gives a warning."""
    source: str = "dissertation rig (measurements/data/rig.toml)"
    """Where the values came from."""

    @property
    def wheel_load(self) -> float:
        """W per wheel, N."""
        return self.axle_load / self.wheels


# key in the TOML -> (field, dimension: a units._FACTORS dimension, a pint SI unit, or 'int', lo, hi)
_GEOMETRY_KEYS = {
    "towbar_length": ("towbar_length", "length", 0.05, 20.0),
    "towbar_offset": ("towbar_offset", "length", -2.0, 2.0),
    "deflected_radius_snow": ("deflected_radius_snow", "length", 0.01, 5.0),
    "deflected_radius_bare": ("deflected_radius_bare", "length", 0.01, 5.0),
    "rolling_radius": ("rolling_radius", "length", 0.01, 5.0),
    "pulses_per_revolution": ("pulses_per_revolution", "int", 1, 100000),
    "axle_load": ("axle_load", "force", 1.0, 1e7),
    "wheels": ("wheels", "int", 1, 100),
    "measured_length": ("measured_length", "length", 0.01, 1000.0),
    "filter_cutoff": ("filter_cutoff", "Hz", 1e-3, 1e6),
    "filter_order": ("filter_order", "int", 1, 10),
    "accuracy_force_snow": ("accuracy_force_snow", "force", 0.0, 1e6),
    "accuracy_force_bare": ("accuracy_force_bare", "force", 0.0, 1e6),
    "accuracy_rotation_angle": ("accuracy_rotation_angle", "angle", 0.0, 2 * math.pi),
    "accuracy_axle_height": ("accuracy_axle_height", "length", 0.0, 1.0),
    "accuracy_towbar_height": ("accuracy_towbar_height", "length", 0.0, 1.0),
}


def _geometry_value(key: str, raw, dim: str, lo: float, hi: float, source: str):
    base = _base(key)
    if base is None:
        raise InputError(key, raw, "one of the rig keys " + ", ".join(_GEOMETRY_KEYS) + " (with a unit suffix)",
                         source)
    unit = key[len(base) + 1:] if key != base else ""
    if isinstance(raw, bool) or not isinstance(raw, (int, float, str)):
        raise InputError(key, raw, "a number or a quantity string", source)
    if dim == "int":
        if unit or not isinstance(raw, int) or not lo <= raw <= hi:
            raise InputError(key, raw, f"an integer in [{lo}, {hi}]", source)
        return base, int(raw)
    if isinstance(raw, str):
        if unit:
            raise InputError(key, raw, f"a number in {unit}", source)
        if dim == "Hz":
            value = frequency(raw, key, source)
        else:
            value = to_si(raw, dim, key, source)
    elif unit:
        si = {"length": "m", "force": "N", "angle": "rad", "Hz": "Hz"}[dim]
        value = float(raw) * unit_factor(unit.replace("_", "/"), si, key, source)
    else:
        value = float(raw)
    if not (math.isfinite(value) and lo <= value <= hi):
        raise InputError(key, raw, f"[{lo:g}, {hi:g}] in SI", source)
    return base, value


def frequency(text: str, field: str, source: str | None = None) -> float:
    """'10 Hz', '10' (Hz) or '600 1/min' -> Hz; InputError naming ``field`` otherwise."""
    m = re.match(r"^\s*([-+]?[0-9.]+(?:[eE][-+]?\d+)?)\s*(.*)$", str(text))
    try:
        if not m:
            raise ValueError
        return float(m.group(1)) * unit_factor(m.group(2) or "Hz", "Hz", field, source)
    except ValueError:
        raise InputError(field, text, "a frequency such as '10 Hz'", source) from None


def default_geometry_table() -> dict:
    """The bundled rig.toml (the dissertation's rig) as a dict."""
    text = resources.files("snowwheel.measurements").joinpath("data/rig.toml").read_text(encoding="utf-8")
    return parse_toml(text, "rig geometry", "measurements/data/rig.toml")


def rig_geometry(path_or_table=None) -> RigGeometry:
    """RigGeometry from a TOML file (or dict) whose keys override the dissertation's rig; None = the defaults.

    Keys of ``[placeholders]`` in the defaults that the file does not set stay listed in ``.placeholders``.
    """
    if isinstance(path_or_table, RigGeometry):
        return path_or_table
    defaults = default_geometry_table()
    pending = tuple(defaults.get("placeholders", {}))
    values: dict = {}
    for key, raw in defaults.items():
        if key in ("sources", "placeholders"):
            continue
        base, v = _geometry_value(key, raw, *_GEOMETRY_KEYS[_base(key)][1:], "measurements/data/rig.toml")
        values[base] = v
    source = "dissertation rig (measurements/data/rig.toml)"
    if path_or_table is not None:
        if isinstance(path_or_table, dict):
            table, src = path_or_table, "geometry"
        else:
            table, src = read_toml(path_or_table, "rig geometry"), str(path_or_table)
        set_bases = set()
        for key, raw in table.items():
            if key in ("sources", "placeholders", "description", "name"):
                continue
            b = _base(key)
            if b is None:
                raise InputError(key, raw, "one of the rig keys " + ", ".join(_GEOMETRY_KEYS)
                                 + " (with a unit suffix)", src)
            base, v = _geometry_value(key, raw, *_GEOMETRY_KEYS[b][1:], src)
            values[base] = v
            set_bases.add(base)
        pending = tuple(k for k in pending if _base(k) not in set_bases)
        source = f"{src} over the dissertation rig"
    return RigGeometry(**{_GEOMETRY_KEYS[b][0]: v for b, v in values.items()},
                       placeholders=tuple(_base(k) for k in pending), source=source)


def _base(key: str) -> str | None:
    return next((b for b in sorted(_GEOMETRY_KEYS, key=len, reverse=True) if key == b or key.startswith(b + "_")),
                None)


# ------------------------------------------------------------------------------------------- records
@dataclass(frozen=True, kw_only=True)
class RigRecord:
    """The logged channels of one rig file, SI; rows in time order within each pass."""

    time: np.ndarray
    """s."""
    pass_number: np.ndarray
    """Pass of each row (1-based; 1 everywhere where the file has no pass column)."""
    axle_height: np.ndarray
    """Axle centre above the frame datum, m."""
    towbar_height: np.ndarray
    """Tow-bar pivot above the frame datum, m (rows the slower channel left empty: interpolated in time)."""
    tow_force: np.ndarray
    """Force along the tow bar (load cell), N."""
    pulses: np.ndarray
    """Rotation pulses counted in each row's sample interval, -."""
    source: str = ""
    """The file."""

    def passes(self) -> list[int]:
        return sorted(int(p) for p in np.unique(self.pass_number))

    def select(self, p: int) -> "RigRecord":
        k = self.pass_number == p
        return RigRecord(time=self.time[k], pass_number=self.pass_number[k], axle_height=self.axle_height[k],
                         towbar_height=self.towbar_height[k], tow_force=self.tow_force[k], pulses=self.pulses[k],
                         source=self.source)


# quantity -> (SI unit for pint, required, may have empty cells)
RIG_COLUMNS = {
    "time": ("s", True, False),
    "pass": ("", False, False),
    "axle_height": ("m", True, False),
    "towbar_height": ("m", True, True),
    "tow_force": ("N", True, False),
    "pulses": ("", True, False),
}
_HEADER = re.compile(r"^(?P<q>[a-z_]+?)(?:_(?P<u>[A-Za-z][A-Za-z0-9_/*^]*)|\s*[\[(](?P<b>[^\])]*)[\])])?$")
MIN_SAMPLES = 8
"""Fewest rows in a pass (a speed, a mean and a filter need a few)."""


def _match_header(h: str) -> tuple[str, str] | None:
    """(quantity, unit text) of a column name 'axle_height_mm', 'axle_height [mm]' or 'pulses'; None if none."""
    for q in sorted(RIG_COLUMNS, key=len, reverse=True):
        if h == q:
            return q, ""
        if h.startswith(q):
            rest = h[len(q):]
            m = re.match(r"^_(?P<u>[A-Za-z][A-Za-z0-9_/*^]*)$|^\s*[\[(](?P<b>[^\])]*)[\])]$", rest)
            if m:
                return q, (m.group("u") or m.group("b") or "").strip()
    return None


def read_rig_csv(path, *, bare: bool = False) -> RigRecord:
    """A rig CSV -> RigRecord in SI. Header: one column per channel, each name carrying its unit
    (``time_s``, ``axle_height_mm``, ``towbar_height [mm]``, ``tow_force_kN``, ``pulses``, ``pass``; units
    parsed by pint). Comment lines start with '#'. InputError (one line) for a missing or doubled column, a
    unit of the wrong dimension, a cell that is not a number, a pass number that is not a positive integer,
    time that does not increase within a pass."""
    src = str(path)
    text = read_text(path, "rig CSV", encoding="utf-8-sig")
    rows = csv_rows(text)
    if not rows:
        raise InputError("header", None, "a header line naming the columns (docs/measurements.md, Mobility rig)", src)
    header = [h.strip() for h in rows[0][1]]
    data = rows[1:]
    cols: dict[str, tuple[int, str, float]] = {}
    for i, h in enumerate(header):
        m = _match_header(h)
        if m is None:
            continue
        q, unit = m
        if q in cols:
            raise InputError(f"column {q}", [cols[q][1], h], "one column per channel", src)
        si, _, _ = RIG_COLUMNS[q]
        if si == "":
            if unit not in ("", "1", "count", "counts", "-"):
                raise InputError(f"column {h}", unit, "no unit (a count)", src)
            factor = 1.0
        else:
            if unit == "":
                raise InputError(f"column {h}", h, f"a name carrying its unit, e.g. {q}_{'mm' if si == 'm' else si}",
                                 src)
            factor = unit_factor(unit.replace("_", "/"), si, f"column {h}", src)
        cols[q] = (i, h, factor)
    for q, (si, required, _) in RIG_COLUMNS.items():
        if required and q not in cols:
            example = q if si == "" else f"{q}_{'mm' if si == 'm' else si}"
            raise InputError(f"column {q}", None, f"a column {example} (or {q} [unit]); found: {', '.join(header)}",
                             src)
    if len(data) < MIN_SAMPLES:
        raise InputError("rows", len(data), f"at least {MIN_SAMPLES} data rows", src)
    out: dict[str, np.ndarray] = {}
    for q, (i, h, factor) in cols.items():
        empty_ok = RIG_COLUMNS[q][2]
        vals = np.empty(len(data))
        for k, (ln, r) in enumerate(data):
            if empty_ok and (r[i].strip() if i < len(r) else "") == "":
                vals[k] = np.nan
                continue
            vals[k] = number_cell(r, i, ln, h, src) * factor
        out[q] = vals
    lines = np.array([ln for ln, _ in data])
    pn = out.get("pass", np.ones(len(data)))
    bad = np.nonzero((pn < 1) | (pn != np.round(pn)))[0]
    if bad.size:
        k = int(bad[0])
        raise InputError(f"line {lines[k]}, column {cols['pass'][1]}", pn[k], "a positive integer pass number", src)
    pu = out["pulses"]
    bad = np.nonzero((pu < 0) | (pu != np.round(pu)))[0]
    if bad.size:
        k = int(bad[0])
        raise InputError(f"line {lines[k]}, column {cols['pulses'][1]}", pu[k],
                         "a whole number of pulses counted in the sample interval (>= 0)", src)
    if bare and len(np.unique(pn)) > 1:
        raise InputError("column pass", sorted(int(p) for p in np.unique(pn)), "one bare-track run per file", src)
    th = out["towbar_height"]
    for p in np.unique(pn):
        k = np.nonzero(pn == p)[0]
        t = out["time"][k]
        dt = np.diff(t)
        if np.any(dt <= 0):
            j = int(k[int(np.nonzero(dt <= 0)[0][0]) + 1])
            raise InputError(f"line {lines[j]}, column {cols['time'][1]}", out["time"][j] / cols["time"][2],
                             f"a time later than the row before it (pass {int(p)})", src)
        if len(k) < MIN_SAMPLES:
            raise InputError(f"pass {int(p)}: rows", len(k), f"at least {MIN_SAMPLES} rows per pass", src)
        have = ~np.isnan(th[k])
        if not have.any():
            raise InputError(f"pass {int(p)}: column {cols['towbar_height'][1]}", "empty",
                             "at least one tow-bar height reading per pass", src)
        th[k] = np.interp(t, t[have], th[k][have])
    return RigRecord(time=out["time"], pass_number=pn.astype(int), axle_height=out["axle_height"],
                     towbar_height=th, tow_force=out["tow_force"], pulses=pu, source=src)


# ------------------------------------------------------------------------------------------- steps
def track_position(time: np.ndarray, measured_length: float) -> tuple[np.ndarray, float]:
    """3.4: the run starts and stops at pre-determined points, its speed is constant: v = length / elapsed
    time, x = v (t - t_start). Returns (x in m, v in m/s)."""
    elapsed = float(time[-1] - time[0])
    v = measured_length / elapsed
    return v * (time - time[0]), v


def sample_rate(time: np.ndarray) -> float:
    """Mean sampling rate of a record, Hz."""
    return (len(time) - 1) / float(time[-1] - time[0])


def lowpass(signal: np.ndarray, rate: float, cutoff: float, order: int = 4) -> tuple[np.ndarray, str]:
    """3.7: remove the variations above ``cutoff`` (the lug frequency and the small irregularities of the ground,
    10 Hz in the dissertation) with a zero-phase Butterworth low-pass (scipy.signal.sosfiltfilt).

    Returns (filtered signal, note): where the cut-off is at or above the record's Nyquist frequency there is
    nothing above it to remove; the record is returned as it is, with a note saying so."""
    from scipy.signal import butter, sosfiltfilt
    nyquist = 0.5 * rate
    if cutoff >= nyquist:
        return signal.copy(), (f"the {cutoff:g} Hz cut-off is at or above the Nyquist frequency {nyquist:.3g} Hz of a"
                               f" {rate:.3g} Hz record: the axle height is not filtered (a lug oscillation at the"
                               " cut-off would be aliased; log faster than twice the cut-off)")
    sos = butter(order, cutoff, fs=rate, output="sos")
    pad = 3 * (2 * len(sos) + 1)
    if len(signal) <= pad:
        raise InputError("samples in a pass", len(signal), f"more than {pad} for the order-{order} low-pass filter")
    return sosfiltfilt(sos, signal), ""


def towbar_angle(axle_height: np.ndarray, towbar_height: np.ndarray, g: RigGeometry) -> np.ndarray:
    """3.7: the tow bar's angle above the horizontal (the levelled frame) from the two cable-extension heights:
    sin(phi) = (h_pivot - h_axle - e) / L, rad. InputError where the heights cannot be joined by a bar of length L."""
    s = (towbar_height - axle_height - g.towbar_offset) / g.towbar_length
    if np.any(np.abs(s) >= 1.0):
        k = int(np.argmax(np.abs(s)))
        raise InputError("towbar_height - axle_height", float(towbar_height[k] - axle_height[k]),
                         f"less than the tow-bar length {g.towbar_length:g} m (check towbar_length in the geometry)")
    return np.arcsin(s)


def towbar_angle_uncertainty(phi: np.ndarray, g: RigGeometry) -> np.ndarray:
    """RSS of the two heights' Table 1 accuracies through sin(phi) = dh / L: d phi = sqrt(da^2 + dp^2) / (L cos phi)."""
    return math.hypot(g.accuracy_axle_height, g.accuracy_towbar_height) / (g.towbar_length * np.cos(phi))


@dataclass(frozen=True, kw_only=True)
class BareTrack:
    """What the bare-track run gives (3.4, 3.6): the track profile, its slope and the bare-track resistance."""

    x: np.ndarray
    """Position along the track, m."""
    surface: np.ndarray
    """Track surface height above the frame datum (filtered axle height - deflected radius on the bare track), m."""
    slope: float
    """Least-squares slope of the surface over the measured section, rise / run (-)."""
    slope_uncertainty: float
    """RSS of the axle-height accuracy at both ends over the section: sqrt(2) dh / length, -."""
    speed: float
    """m/s."""
    motion_resistance: float
    """Bare-track motion resistance per wheel, N."""
    motion_resistance_uncertainty: float
    """N."""
    motion_resistance_coefficient: float
    """Per wheel, / wheel load, -."""
    motion_resistance_coefficient_uncertainty: float
    """-."""
    filter_note: str = ""

    def surface_at(self, x: np.ndarray) -> np.ndarray:
        """Track surface height at ``x`` (linear interpolation of the profile), m."""
        return np.interp(x, self.x, self.surface)


def track_profile(rec: RigRecord, g: RigGeometry, cutoff: float) -> tuple[np.ndarray, np.ndarray, float, float, str]:
    """3.4 + 3.7: the bare-track run's filtered axle height less the bare-track deflected radius is the track
    surface. Returns (x, surface, slope, slope uncertainty, filter note)."""
    x, v = track_position(rec.time, g.measured_length)
    h, note = lowpass(rec.axle_height, sample_rate(rec.time), cutoff, g.filter_order)
    surface = h - g.deflected_radius_bare
    slope = float(np.polyfit(x, surface, 1)[0])
    return x, surface, slope, math.sqrt(2.0) * g.accuracy_axle_height / g.measured_length, note


def motion_resistance(tow_force: np.ndarray, phi: np.ndarray, slope: float, g: RigGeometry) -> np.ndarray:
    """3.7: motion resistance per wheel along the track from the tow-bar force, corrected for the bar's angle and
    the track slope psi = atan(slope): R = [F cos(phi - psi) - W sin(psi)] / n_wheels, N (the force balance of a
    cart moving at constant speed on a track rising at psi; 3.7 divides the axle's resistance by two)."""
    psi = math.atan(slope)
    return (tow_force * np.cos(phi - psi) - g.axle_load * math.sin(psi)) / g.wheels


def motion_resistance_uncertainty(force: float, phi: float, slope: float, slope_u: float, phi_u: float,
                                  force_accuracy: float, g: RigGeometry) -> float:
    """Doebelin's root-sum-square (1990, pp. 58-67) of R = [F cos(phi - psi) - W sin psi] / n over the force's
    accuracy (Table 1, per wheel), the bar angle's and the slope's, N per wheel."""
    psi = math.atan(slope)
    psi_u = slope_u / (1.0 + slope * slope)
    d_f = force_accuracy * math.cos(phi - psi)   # Table 1 gives the force accuracy per wheel already
    d_phi = force * math.sin(phi - psi) / g.wheels * phi_u
    d_psi = (force * math.sin(phi - psi) - g.axle_load * math.cos(psi)) / g.wheels * psi_u
    return math.sqrt(d_f ** 2 + d_phi ** 2 + d_psi ** 2)


def pulse_times(time: np.ndarray, pulses: np.ndarray) -> np.ndarray:
    """The time of every rotation pulse: the end of the sample interval it was counted in (a count of k gives k
    pulses at that time), s."""
    return np.repeat(time, pulses.astype(int))


def revolution_slips(times: np.ndarray, speed: float, g: RigGeometry) -> np.ndarray:
    """3.5: slip of every revolution of ``pulses_per_revolution`` consecutive pulses, the revolutions overlapping
    (one starts at each pulse): omega = 2 pi / T_rev, Eq. 3 with r_0. Empty where the pass has less than one
    revolution."""
    n = g.pulses_per_revolution
    if len(times) <= n:
        return np.empty(0)
    period = times[n:] - times[:-n]
    return np.array([slip_from_velocities(g.rolling_radius, 2.0 * math.pi / T, speed) for T in period])


def slip_uncertainty(slip: float, g: RigGeometry) -> float:
    """3.5 (Doebelin 1990, pp. 58-67): Eq. 3 over one revolution, i = r_0 theta / (v T) - 1 (skid) or
    1 - v T / (r_0 theta), with theta = 2 pi known to Table 1's +-0.33 rad: d i = (1 -+ i) d theta / (2 pi);
    about 0.05, as 3.5 states."""
    return (1.0 + slip if slip < 0 else 1.0 - slip) * g.accuracy_rotation_angle / (2 * math.pi)


def final_length(axle_height_filtered: np.ndarray, surface: np.ndarray, g: RigGeometry) -> np.ndarray:
    """3.4: s_sf = (axle height - r_d in snow) - track surface: the snow left under the wheel's lowest point, m."""
    return axle_height_filtered - g.deflected_radius_snow - surface


def final_length_uncertainty(g: RigGeometry) -> float:
    """RSS of the axle height's Table 1 accuracy in the run and in the bare-track run, m (the deflected radii are
    taken as exact)."""
    return math.sqrt(2.0) * g.accuracy_axle_height


def sinkage(depth: float, s_sf: float) -> float:
    """4.3.2: sinkage below the initial snow surface from the initial depth and the ride height, z = depth - s_sf
    (on pass 1 the model's z; later passes: the rut depth below the original surface), m."""
    return depth - s_sf


# ------------------------------------------------------------------------------------------- the reduction
@dataclass(frozen=True, kw_only=True)
class RigPass:
    """One pass reduced (3.4-3.7); each value with its propagated uncertainty (Table 1, RSS)."""

    pass_number: int
    samples: int
    speed: float
    """m/s."""
    revolutions: int
    """Overlapping revolutions averaged for the slip (4.3.4: 4 to 10)."""
    slip: float
    """-, Eq. 3 (negative = skid)."""
    slip_uncertainty: float
    final_length: float
    """s_sf, m."""
    final_length_uncertainty: float
    sinkage: float
    """Below the initial snow surface (depth - s_sf), m."""
    sinkage_uncertainty: float
    motion_resistance: float
    """Per wheel, N."""
    motion_resistance_uncertainty: float
    motion_resistance_coefficient: float
    """Per wheel / wheel load, -."""
    motion_resistance_coefficient_uncertainty: float
    towbar_angle: float
    """Mean tow-bar angle, rad."""


PASS_COLUMNS = (("pass", "pass_number", 1.0), ("samples", "samples", 1.0), ("speed_m_s", "speed", 1.0),
                ("revolutions", "revolutions", 1.0), ("slip", "slip", 1.0),
                ("slip_uncertainty", "slip_uncertainty", 1.0), ("final_length_mm", "final_length", 1e3),
                ("final_length_uncertainty_mm", "final_length_uncertainty", 1e3), ("sinkage_mm", "sinkage", 1e3),
                ("sinkage_uncertainty_mm", "sinkage_uncertainty", 1e3),
                ("motion_resistance_N", "motion_resistance", 1.0),
                ("motion_resistance_uncertainty_N", "motion_resistance_uncertainty", 1.0),
                ("motion_resistance_coefficient", "motion_resistance_coefficient", 1.0),
                ("motion_resistance_coefficient_uncertainty", "motion_resistance_coefficient_uncertainty", 1.0),
                ("towbar_angle_rad", "towbar_angle", 1.0))
"""passes.csv: (column, RigPass field, factor from SI)."""


@dataclass(frozen=True, kw_only=True)
class RigReduction:
    """A run reduced: one RigPass per pass, the bare track, the geometry and the warnings."""

    passes: tuple
    bare: BareTrack
    geometry: RigGeometry
    depth: float
    """Initial snow depth, m."""
    warnings: tuple = ()
    source: str = ""

    def to_frame(self):
        import pandas as pd
        return pd.DataFrame([{c: getattr(p, f) * k if k != 1.0 else getattr(p, f) for c, f, k in PASS_COLUMNS}
                             for p in self.passes])

    def to_dict(self) -> dict:
        from .._files import json_safe
        b = self.bare
        return json_safe({
            "source": self.source, "depth_m": self.depth, "geometry": self.geometry.source,
            "placeholders": list(self.geometry.placeholders), "warnings": list(self.warnings),
            "bare_track": {"slope": b.slope, "slope_uncertainty": b.slope_uncertainty, "speed_m_s": b.speed,
                           "motion_resistance_N": b.motion_resistance,
                           "motion_resistance_uncertainty_N": b.motion_resistance_uncertainty,
                           "motion_resistance_coefficient": b.motion_resistance_coefficient,
                           "motion_resistance_coefficient_uncertainty": b.motion_resistance_coefficient_uncertainty},
            "passes": self.to_frame().to_dict(orient="records")})

    def to_csv(self, path) -> Path:
        """passes.csv (PASS_COLUMNS, '#' lines with the depth, wheel load, bare track and warnings), atomically."""
        b = self.bare
        head = [f"# snowwheel rig reduce: {self.source}",
                f"# depth_m = {self.depth:.6g}",
                f"# wheel_load_N = {self.geometry.wheel_load:.6g}",
                f"# geometry = {self.geometry.source}",
                f"# track_slope = {b.slope:.6g} +- {b.slope_uncertainty:.2g}",
                f"# bare_track_motion_resistance_N = {b.motion_resistance:.6g} +- {b.motion_resistance_uncertainty:.2g}"
                f" (coefficient {b.motion_resistance_coefficient:.4g} +- "
                f"{b.motion_resistance_coefficient_uncertainty:.2g})"]
        head += [f"# warning: {w}" for w in self.warnings]
        body = self.to_frame().to_csv(index=False, float_format="%.6g")
        return write_atomic(path, "\n".join(head) + "\n" + body, "--output")


def reduce_bare_track(bare: RigRecord, g: RigGeometry, cutoff: float | None = None) -> BareTrack:
    """3.4, 3.6: the bare-track run -> track profile, slope and bare-track motion resistance per wheel (Table 1's
    +-9 N accuracy)."""
    cutoff = g.filter_cutoff if cutoff is None else cutoff
    x, surface, slope, slope_u, note = track_profile(bare, g, cutoff)
    _, v = track_position(bare.time, g.measured_length)
    h, _ = lowpass(bare.axle_height, sample_rate(bare.time), cutoff, g.filter_order)
    phi = towbar_angle(h, bare.towbar_height, g)
    r = float(np.mean(motion_resistance(bare.tow_force, phi, slope, g)))
    u = motion_resistance_uncertainty(float(np.mean(bare.tow_force)), float(np.mean(phi)), slope, slope_u,
                                      float(np.mean(towbar_angle_uncertainty(phi, g))), g.accuracy_force_bare, g)
    return BareTrack(x=x, surface=surface, slope=slope, slope_uncertainty=slope_u, speed=v, motion_resistance=r,
                     motion_resistance_uncertainty=u, motion_resistance_coefficient=r / g.wheel_load,
                     motion_resistance_coefficient_uncertainty=u / g.wheel_load, filter_note=note)


def reduce_pass(rec: RigRecord, bare: BareTrack, depth: float, g: RigGeometry, cutoff: float) -> RigPass:
    """One pass in snow: slip (3.5), s_sf and sinkage (3.4, 4.3.2), motion resistance (3.7), with uncertainties."""
    p = int(rec.pass_number[0])
    x, v = track_position(rec.time, g.measured_length)
    h, _ = lowpass(rec.axle_height, sample_rate(rec.time), cutoff, g.filter_order)
    s_sf = float(np.mean(final_length(h, bare.surface_at(x), g)))
    s_sf_u = final_length_uncertainty(g)
    phi = towbar_angle(h, rec.towbar_height, g)
    r = float(np.mean(motion_resistance(rec.tow_force, phi, bare.slope, g)))
    r_u = motion_resistance_uncertainty(float(np.mean(rec.tow_force)), float(np.mean(phi)), bare.slope,
                                        bare.slope_uncertainty, float(np.mean(towbar_angle_uncertainty(phi, g))),
                                        g.accuracy_force_snow, g)
    slips = revolution_slips(pulse_times(rec.time, rec.pulses), v, g)
    n_pulses = int(rec.pulses.sum())
    if slips.size == 0:
        raise InputError(f"{rec.source}: pass {p}: pulses", n_pulses,
                         f"at least {g.pulses_per_revolution + 1} rotation pulses (one revolution of"
                         f" {g.pulses_per_revolution} pulses, 3.5)")
    i = float(np.mean(slips))
    return RigPass(pass_number=p, samples=len(rec.time), speed=v, revolutions=int(slips.size), slip=i,
                   slip_uncertainty=slip_uncertainty(i, g), final_length=s_sf, final_length_uncertainty=s_sf_u,
                   sinkage=sinkage(depth, s_sf), sinkage_uncertainty=s_sf_u, motion_resistance=r,
                   motion_resistance_uncertainty=r_u, motion_resistance_coefficient=r / g.wheel_load,
                   motion_resistance_coefficient_uncertainty=r_u / g.wheel_load, towbar_angle=float(np.mean(phi)))


def reduce_rig_run(run, *, bare, depth, geometry=None, cutoff=None, warn: bool = True) -> RigReduction:
    """Reduce a mobility-rig run to slip, sinkage, s_sf and motion resistance per pass (3.4-3.7).

    ``run``, ``bare``: rig CSV paths (or RigRecords) of the run in snow and of the bare-track run on the same
    track. ``depth``: initial snow depth (SI, '15 cm' or a pint quantity). ``geometry``: a rig TOML path, a dict
    or a RigGeometry; None = the dissertation's rig. ``cutoff``: low-pass cut-off, Hz (default the geometry's,
    10 Hz as 3.7). Warnings (stand-in geometry, an unfiltered record) travel in ``.warnings`` and, with
    ``warn``, as RigWarning."""
    g = rig_geometry(geometry)
    depth = to_si(depth, "length", "depth")
    if not (math.isfinite(depth) and 0.0 < depth <= 5.0):
        raise InputError("depth", depth, "(0, 5] m")
    if cutoff is not None:
        if isinstance(cutoff, str):
            cutoff = frequency(cutoff, "cutoff")
        if not (math.isfinite(cutoff) and cutoff > 0):
            raise InputError("cutoff", cutoff, "a frequency > 0 Hz")
    cut = g.filter_cutoff if cutoff is None else float(cutoff)
    run_rec = run if isinstance(run, RigRecord) else read_rig_csv(run)
    bare_rec = bare if isinstance(bare, RigRecord) else read_rig_csv(bare, bare=True)
    notes = [f"{k} is a stand-in value (no number in the dissertation): set it in --geometry"
             for k in g.placeholders]
    bare_track = reduce_bare_track(bare_rec, g, cut)
    if bare_track.filter_note:
        notes.append("bare track: " + bare_track.filter_note)
    out = []
    for p in run_rec.passes():
        rec = run_rec.select(p)
        _, note = lowpass(rec.axle_height, sample_rate(rec.time), cut, g.filter_order)
        if note and not any(n.startswith("run: ") for n in notes):
            notes.append(f"run: {note}")
        rp = reduce_pass(rec, bare_track, depth, g, cut)
        if rp.final_length > depth + rp.final_length_uncertainty:
            notes.append(f"pass {p}: s_sf {rp.final_length * 1e3:.1f} mm exceeds the initial depth {depth * 1e3:.0f} mm"
                         " (negative sinkage): check --depth, the deflected radii and the bare-track file")
        out.append(rp)
    if warn:
        for n in notes:
            warnings.warn(f"rig reduce: {n}", RigWarning, stacklevel=2)
    return RigReduction(passes=tuple(out), bare=bare_track, geometry=g, depth=depth, warnings=tuple(notes),
                        source=run_rec.source)


# ------------------------------------------------------------------------------------------- passes.csv
def read_passes_csv(path) -> tuple[dict, list[dict]]:
    """A passes.csv written by :meth:`RigReduction.to_csv` -> (header values: depth_m, wheel_load_N; rows in SI)."""
    src = str(path)
    text = read_text(path, "passes CSV", encoding="utf-8-sig")
    meta: dict = {}
    lines = []
    for ln in text.splitlines():
        m = re.match(r"^#\s*(depth_m|wheel_load_N)\s*=\s*([-+0-9.eE]+)", ln)
        if m:
            meta[m.group(1)] = float(m.group(2))
        elif ln.strip() and not ln.lstrip().startswith("#"):
            lines.append(ln)
    if not lines:
        raise InputError("passes CSV", src, "a header and one row per pass (the output of snowwheel rig reduce)")
    rows = list(csv.DictReader(lines))
    need = [c for c, _, _ in PASS_COLUMNS]
    missing = [c for c in need if c not in rows[0].keys()] if rows else need
    if missing:
        raise InputError(f"column {missing[0]}", None, "the columns of snowwheel rig reduce: " + ", ".join(need), src)
    out = []
    for k, r in enumerate(rows, start=2):
        d = {}
        for c, f, fac in PASS_COLUMNS:
            try:
                v = float(r[c])
            except (TypeError, ValueError):
                raise InputError(f"row {k - 1}, column {c}", r[c], "a number", src) from None
            d[f] = v / fac
        out.append(d)
    return meta, out
