"""Grain size and shape from photographs (Ala-Ilomaki 2000, 3.3 and 5.1), automated with scikit-image.

3.3: grains on a plain background were photographed with a millimetre scale and measured by hand "along the main
axis (largest dimension), in the direction perpendicular to it, and twice crosswise at an angle of +-pi/4 rad to the
main axis"; "only grains with reliably definable borderlines were selected". 5.1: the method "would gain from
automating the image analysis". Here: Otsu threshold, a watershed on the distance transform to split touching
grains, rejection of regions whose border is not reliable (touching the image edge, too small, or not convex
enough to be one grain), and the four dimensions of 3.3 measured on each grain's sub-pixel outline.

Per grain: the main axis is the greatest extent (the Feret diameter), its direction the main direction; the other
three are the chords through the grain's centroid perpendicular to it and at +-pi/4. The distribution (3.3, Table 4):
the average dimension (mean of the four), its spread over the four (heterogeneity, SD / mean), greatest and smallest
dimensions, length-to-width (main / perpendicular), the shape index smallest / greatest, and the ICSSG grain size,
the average greatest extent of the grains (Fierz et al. 2009, The International Classification for Seasonal Snow on
the Ground, IHP-VII Technical Documents in Hydrology No. 83). Nothing here prints or plots (viz.rig.grains_figure).
"""
from __future__ import annotations

import csv
import io
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._files import json_safe, read_text, write_atomic
from ..errors import InputError
from ..units import unit_factor

DIRECTIONS = (0.0, math.pi / 2, math.pi / 4, -math.pi / 4)
"""Angles to the main axis of the four measured dimensions (3.3)."""


@dataclass(frozen=True, kw_only=True)
class Grain:
    """One measured grain, lengths in m (and the pixel geometry for the figure)."""

    photo: str
    label: int
    centroid: tuple
    """(row, column), px."""
    area: float
    """m²."""
    main: float
    """Greatest extent (Feret diameter) along the main axis, m."""
    perpendicular: float
    diagonal_plus: float
    """Chord through the centroid at +pi/4 to the main axis, m."""
    diagonal_minus: float
    orientation: float
    """Main axis angle to the image's column axis, rad."""
    contour: np.ndarray = field(repr=False, compare=False)
    directions: tuple = field(default=(), repr=False, compare=False)
    chord_ends: tuple = field(default=(), repr=False, compare=False)

    @property
    def dimensions(self) -> tuple:
        return (self.main, self.perpendicular, self.diagonal_plus, self.diagonal_minus)

    @property
    def greatest(self) -> float:
        return max(self.dimensions)

    @property
    def smallest(self) -> float:
        return min(self.dimensions)

    @property
    def average(self) -> float:
        """Average dimension (3.3), m."""
        return float(np.mean(self.dimensions))

    @property
    def heterogeneity(self) -> float:
        """SD of the four dimensions / their mean (3.3: 'inverse of roundness'), -."""
        return float(np.std(self.dimensions, ddof=1) / np.mean(self.dimensions))

    @property
    def length_to_width(self) -> float:
        return self.main / self.perpendicular

    @property
    def shape_index(self) -> float:
        """Smallest / greatest dimension, -."""
        return self.smallest / self.greatest


@dataclass(frozen=True, kw_only=True)
class Rejected:
    photo: str
    label: int
    reason: str
    """'edge' (touches the image border), 'small' (below the smallest area) or 'concave' (solidity below the
    limit: an aggregate the watershed did not split, or a ragged border)."""
    area_px: float
    contour: np.ndarray = field(repr=False, compare=False)


GRAIN_COLUMNS = (("photo", "photo", None), ("grain", "label", None), ("row_px", None, None), ("col_px", None, None),
                 ("area_mm2", "area", 1e6), ("main_mm", "main", 1e3), ("perpendicular_mm", "perpendicular", 1e3),
                 ("diagonal_plus_mm", "diagonal_plus", 1e3), ("diagonal_minus_mm", "diagonal_minus", 1e3),
                 ("greatest_mm", "greatest", 1e3), ("smallest_mm", "smallest", 1e3), ("average_mm", "average", 1e3),
                 ("length_to_width", "length_to_width", 1.0), ("shape_index", "shape_index", 1.0),
                 ("heterogeneity_pct", "heterogeneity", 100.0))


@dataclass(frozen=True, kw_only=True)
class GrainMeasurement:
    """The grains of one or more photos and their distribution."""

    grains: tuple
    rejected: tuple
    scale: float
    """px per m."""
    photos: tuple
    warnings: tuple = ()

    def summary(self) -> dict:
        """Mean and SD over the grains (SI), counts and the ICSSG grain size."""
        def ms(vals):
            a = np.asarray(vals, float)
            return float(a.mean()), float(a.std(ddof=1)) if a.size > 1 else math.nan
        g = self.grains
        out: dict = {"n_grains": len(g), "n_rejected": len(self.rejected),
                     "rejected_by_reason": {r: sum(1 for x in self.rejected if x.reason == r)
                                            for r in ("edge", "small", "concave")},
                     "scale_px_per_mm": self.scale / 1e3}
        for key, attr, unit in (("average_grain_dimension", "average", "m"), ("main", "main", "m"),
                                ("perpendicular", "perpendicular", "m"), ("diagonal_plus", "diagonal_plus", "m"),
                                ("diagonal_minus", "diagonal_minus", "m"), ("greatest", "greatest", "m"),
                                ("smallest", "smallest", "m"), ("length_to_width", "length_to_width", ""),
                                ("shape_index", "shape_index", ""), ("heterogeneity", "heterogeneity", "")):
            m, s = ms([getattr(x, attr) for x in g])
            suffix = f"_{unit}" if unit else ""
            out[f"{key}{suffix}"] = m
            out[f"{key}_sd{suffix}"] = s
        out["icssg_grain_size_m"] = out["greatest_m"]
        return out

    def to_dict(self) -> dict:
        return json_safe({"photos": list(self.photos), "warnings": list(self.warnings), "summary": self.summary(),
                          "grains": self.rows()})

    def rows(self) -> list[dict]:
        out = []
        for g in self.grains:
            d = {}
            for col, attr, k in GRAIN_COLUMNS:
                if col == "row_px":
                    d[col] = round(float(g.centroid[0]), 2)
                elif col == "col_px":
                    d[col] = round(float(g.centroid[1]), 2)
                elif k is None:
                    d[col] = getattr(g, attr)
                else:
                    d[col] = round(float(getattr(g, attr)) * k, 5)
            out.append(d)
        return out

    def to_csv(self, path) -> Path:
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=[c for c, _, _ in GRAIN_COLUMNS], lineterminator="\n")
        buf.write(f"# snowwheel lab grains: {', '.join(self.photos)}; scale {self.scale / 1e3:.6g} px/mm\n")
        w.writeheader()
        w.writerows(self.rows())
        return write_atomic(path, buf.getvalue(), "--csv")

    def to_json(self, path) -> Path:
        return write_atomic(path, json.dumps(self.to_dict(), indent=2), "--output")


# --------------------------------------------------------------------------------------------- steps
_SCALE = re.compile(r"^\s*([0-9.eE+-]+)\s*([A-Za-zµ]+)\s*=\s*([0-9.eE+-]+)\s*px\s*$")


def parse_scale(text: str) -> float:
    """'1mm=85px' (a length = a number of pixels) -> px per m."""
    m = _SCALE.match(str(text))
    if not m:
        raise InputError("--scale", text, "LENGTH=N px, e.g. 1mm=85px")
    try:
        length = float(m.group(1)) * unit_factor(m.group(2), "m", "--scale")
        px = float(m.group(3))
    except ValueError:
        raise InputError("--scale", text, "LENGTH=N px, e.g. 1mm=85px") from None
    if not (math.isfinite(length) and math.isfinite(px) and length > 0 and px > 0):
        raise InputError("--scale", text, "a positive length and a positive number of pixels")
    return px / length


def read_photo(path) -> np.ndarray:
    """A photo as a grey image in [0, 1] (colour averaged to luminance, alpha dropped)."""
    from skimage import io as skio
    from skimage.color import rgb2gray
    from skimage.util import img_as_float
    p = Path(path)
    if not p.is_file():
        raise InputError("photo", str(p), "an existing image file (PNG, JPEG, TIFF)")
    try:
        img = skio.imread(str(p))
    except Exception as exc:   # any decoder's error: one line
        raise InputError("photo", str(p), f"an image file scikit-image can read ({type(exc).__name__})") from None
    img = np.asarray(img)
    if img.ndim == 3 and img.shape[2] == 4:
        img = img[..., :3]
    if img.ndim == 3 and img.shape[2] == 3:
        img = rgb2gray(img)
    elif img.ndim != 2:
        raise InputError("photo", str(p), "a grey or RGB image")
    img = img_as_float(img)
    if min(img.shape) < 16:
        raise InputError("photo", str(p), "an image of at least 16 x 16 pixels")
    return img


def threshold(image: np.ndarray) -> np.ndarray:
    """Otsu's threshold; the grains are the smaller of the two classes (a plain background fills most of the
    photo, 3.3: 'a uniform one-layer sample'). Holes filled. Returns the foreground mask."""
    from scipy.ndimage import binary_fill_holes
    from skimage.filters import threshold_otsu
    if float(image.max() - image.min()) < 1e-6:
        return np.zeros(image.shape, bool)
    t = threshold_otsu(image)
    fg = image > t
    if fg.mean() > 0.5:
        fg = ~fg
    return binary_fill_holes(fg)


def scale_bar(mask: np.ndarray, length: float) -> tuple[float, np.ndarray]:
    """The most elongated region of the mask (elongation >= 6) is the scale bar of ``length`` m: returns
    (px per m, mask without the bar). Its pixel extent along its own axis is the length."""
    from skimage.measure import label, regionprops
    lab = label(mask)
    best, best_e = None, 6.0
    for r in regionprops(lab):
        if r.area < 20 or r.axis_minor_length <= 0:
            continue
        e = r.axis_major_length / r.axis_minor_length
        if e >= best_e:
            best, best_e = r, e
    if best is None:
        raise InputError("--scale-bar", f"{length * 1e3:g} mm", "a photo holding a scale bar (a straight strip at least"
                         " 6 times longer than wide, in the grains' colour); or give --scale")
    coords = best.coords.astype(float)
    ang = best.orientation   # angle between the row axis and the major axis
    u = np.array([math.cos(ang), math.sin(ang)])
    proj = coords @ u
    px = float(proj.max() - proj.min() + 1.0)
    out = mask.copy()
    out[lab == best.label] = False
    return px / length, out


def split_grains(mask: np.ndarray, h: float = 1.5) -> np.ndarray:
    """Watershed of the negative distance transform, one marker per h-dome (the regional maxima, plateaus whole,
    of the distance reconstructed from distance - h: maxima joined by a saddle less than h px below them are one
    marker), inside the mask: touching grains get one label each."""
    from scipy.ndimage import distance_transform_edt
    from skimage.measure import label
    from skimage.morphology import local_maxima, reconstruction
    from skimage.segmentation import watershed
    dist = distance_transform_edt(mask)
    rec = reconstruction(np.maximum(dist - h, 0.0), dist, method="dilation")
    markers = label(local_maxima(rec, connectivity=2) & mask, connectivity=2)
    return watershed(-dist, markers, mask=mask)


def outline(region_mask: np.ndarray, offset: tuple) -> np.ndarray:
    """The sub-pixel outline (row, col) of one region: marching squares at level 0.5 of its mask."""
    from skimage.measure import find_contours
    padded = np.pad(region_mask.astype(float), 1)
    cs = find_contours(padded, 0.5)
    c = max(cs, key=len)
    return c - 1.0 + np.asarray(offset, float)


def feret(contour: np.ndarray) -> tuple[float, float]:
    """Greatest extent of an outline and its direction (angle of the (d_row, d_col) vector to the column axis)."""
    from scipy.spatial import ConvexHull
    pts = contour
    try:
        pts = contour[ConvexHull(contour).vertices]
    except Exception:   # a degenerate (flat) outline: use every point
        pass
    d = pts[:, None, :] - pts[None, :, :]
    dist = np.hypot(d[..., 0], d[..., 1])
    i, j = np.unravel_index(int(np.argmax(dist)), dist.shape)
    v = pts[i] - pts[j]
    return float(dist[i, j]), math.atan2(v[0], v[1])


def chord(contour: np.ndarray, centre: np.ndarray, angle: float) -> tuple[float, tuple]:
    """Length of the grain along the line through ``centre`` at ``angle`` (to the column axis): the outermost
    crossings of the line with the outline on either side, px; and the two end points (row, col)."""
    d = np.array([math.sin(angle), math.cos(angle)])   # (row, col)
    p = contour
    q = np.roll(contour, -1, axis=0)
    e = q - p
    # centre + s d = p + t e  ->  solve for s, t
    den = d[0] * e[:, 1] - d[1] * e[:, 0]
    ok = np.abs(den) > 1e-12
    w = p - centre
    s = np.where(ok, (w[:, 0] * e[:, 1] - w[:, 1] * e[:, 0]) / np.where(ok, den, 1.0), np.nan)
    t = np.where(ok, (w[:, 0] * d[1] - w[:, 1] * d[0]) / np.where(ok, den, 1.0), np.nan)
    hit = ok & (t >= 0.0) & (t <= 1.0)
    s = s[hit]
    if s.size < 2 or s.max() <= 0 or s.min() >= 0:
        return 0.0, (tuple(centre), tuple(centre))
    a, b = float(s.min()), float(s.max())
    return b - a, (tuple(centre + a * d), tuple(centre + b * d))


def measure_region(photo: str, label: int, region_mask: np.ndarray, offset: tuple, centroid: np.ndarray,
                   area_px: float, scale: float) -> Grain:
    """The four dimensions of 3.3 of one grain, m."""
    c = outline(region_mask, offset)
    length, ang = feret(c)
    dims, ends = [], []
    for k, rel in enumerate(DIRECTIONS):
        lk, ek = chord(c, centroid, ang + rel)
        dims.append(length if k == 0 else lk)
        ends.append(ek)
    return Grain(photo=photo, label=label, centroid=(float(centroid[0]), float(centroid[1])),
                 area=area_px / scale ** 2, main=dims[0] / scale, perpendicular=dims[1] / scale,
                 diagonal_plus=dims[2] / scale, diagonal_minus=dims[3] / scale, orientation=ang, contour=c,
                 directions=tuple(ang + r for r in DIRECTIONS), chord_ends=tuple(ends))


def grains_in_image(image: np.ndarray, *, photo: str, scale: float | None = None, scale_bar_length: float | None = None,
                    min_area: float = 20.0, min_solidity: float = 0.9, h: float = 1.5):
    """Segment and measure one image: (grains, rejected, px per m). ``min_area`` px, ``min_solidity`` area / convex
    area below which a region is not one grain with a reliable border."""
    from skimage.measure import regionprops
    mask = threshold(image)
    if scale_bar_length is not None:
        scale, mask = scale_bar(mask, scale_bar_length)
    labels = split_grains(mask, h)
    H, W = labels.shape
    grains, rejected = [], []
    for r in regionprops(labels):
        r0, c0, r1, c1 = r.bbox
        sub = r.image
        if r0 == 0 or c0 == 0 or r1 == H or c1 == W:
            reason = "edge"
        elif r.area < min_area:
            reason = "small"
        elif r.solidity < min_solidity:
            reason = "concave"
        else:
            grains.append(measure_region(photo, int(r.label), sub, (r0, c0), np.asarray(r.centroid), float(r.area),
                                         scale))
            continue
        rejected.append(Rejected(photo=photo, label=int(r.label), reason=reason, area_px=float(r.area),
                                 contour=outline(sub, (r0, c0))))
    return grains, rejected, scale


def measure_grains(photos, *, scale: float | str | None = None, scale_bar: float | str | None = None,
                   min_area: float = 20.0, min_solidity: float = 0.9) -> GrainMeasurement:
    """Measure the grains of one or more photos (3.3, automated as 5.1 proposes).

    ``scale``: px per m, or '1mm=85px'; ``scale_bar``: the length of a scale bar in each photo (m or '5 mm'),
    found as its most elongated region. Exactly one of the two. ``min_area`` px and ``min_solidity`` (area / convex
    hull area) reject regions whose border is not reliable; so does touching the image edge."""
    from .._extras import require
    require("lab", "skimage")
    if (scale is None) == (scale_bar is None):
        raise InputError("scale", scale if scale is not None else scale_bar,
                         "exactly one of --scale (e.g. 1mm=85px) and --scale-bar (its length, e.g. 5mm)")
    px_per_m = None
    bar = None
    if scale is not None:
        px_per_m = parse_scale(scale) if isinstance(scale, str) else float(scale)
        if not (math.isfinite(px_per_m) and px_per_m > 0):
            raise InputError("scale", scale, "a positive number of pixels per metre")
    else:
        from ..units import to_si
        bar = to_si(scale_bar, "length", "--scale-bar")
        if not (math.isfinite(bar) and bar > 0):
            raise InputError("--scale-bar", scale_bar, "a positive length, e.g. 5mm")
    if not (math.isfinite(min_area) and min_area >= 1):
        raise InputError("min_area", min_area, "a number of pixels >= 1")
    if not (math.isfinite(min_solidity) and 0 < min_solidity <= 1):
        raise InputError("min_solidity", min_solidity, "(0, 1]")
    if isinstance(photos, (str, Path)):
        photos = [photos]
    if not photos:
        raise InputError("photo", None, "at least one photo")
    grains, rejected, scales, notes = [], [], [], []
    for p in photos:
        img = read_photo(p)
        g, r, s = grains_in_image(img, photo=str(p), scale=px_per_m, scale_bar_length=bar, min_area=min_area,
                                  min_solidity=min_solidity)
        grains += g
        rejected += r
        scales.append(s)
        if not g:
            notes.append(f"{p}: no grain with a reliable border ({len(r)} regions rejected)")
    if not grains:
        raise InputError("photo", ", ".join(str(p) for p in photos),
                         "photos with at least one grain clear of the edge, of at least "
                         f"{min_area:g} px and solidity >= {min_solidity:g}")
    if len(set(round(s, 6) for s in scales)) > 1:
        notes.append("the photos' scale bars give different scales: each photo is measured with its own")
    return GrainMeasurement(grains=tuple(grains), rejected=tuple(rejected), scale=float(np.mean(scales)),
                            photos=tuple(str(p) for p in photos), warnings=tuple(notes))


def grain_size_from_json(path) -> float:
    """The average grain dimension (the quantity of Table 4 that snow estimate's relations take), m, from a
    grains.json written by ``snowwheel lab grains``."""
    src = str(path)
    text = read_text(path, "grains JSON")
    try:
        d = json.loads(text)
        v = d["summary"]["average_grain_dimension_m"]
    except (json.JSONDecodeError, KeyError, TypeError):
        raise InputError("--grains", src, "a grains.json written by snowwheel lab grains (summary."
                         "average_grain_dimension_m)") from None
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and v > 0):
        raise InputError("--grains: summary.average_grain_dimension_m", v, "a positive length in m", src)
    return float(v)
