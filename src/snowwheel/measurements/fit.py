"""A lab folder of raw measurements -> every fit -> one SnowType (the snow file the model runs on).

Folder layout and units: docs/measurements.md. Nothing here prints or plots; the CLI
(cli/cmd_lab.py) prints the tables and viz/lab.py draws the figures.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..materials.flow import GeneralFlowResistance
from ..materials.snow import SnowType
from ._fitting import FitResult
from .flow import FlowFit, fit_flow, read_flow
from .friction import FrictionData, fit_friction, friction_model, read_friction
from .io import Column, read_snow_toml, read_table, rel
from .plate import OUTLIER_LIMIT, PressureSinkageFit, combine_plates, fit_plate, read_plate
from .shear import ShearStrengthFit, fit_levels, fit_strength, read_shear
from .snowfork import ForkReading, fork_reading

DEFAULT_BOX_VOLUME = 1.0e-3  # m3: the snow-scale box of 3.3 (1.0 dm3)


@dataclass(frozen=True, kw_only=True)
class Summary:
    """Mean, standard deviation and count of repeated readings (Table 4 style)."""

    mean: float
    """Mean, SI."""
    sd: float | None
    """Standard deviation (n - 1), SI; None for one reading."""
    n: int
    """Number of readings."""

    @classmethod
    def of(cls, values) -> "Summary":
        v = np.asarray(values, float)
        return cls(mean=float(np.mean(v)), sd=float(np.std(v, ddof=1)) if v.size > 1 else None, n=int(v.size))

    def as_dict(self) -> dict:
        return {"mean": self.mean, "sd": self.sd, "n": self.n}


@dataclass(frozen=True, kw_only=True)
class LabFit:
    """Everything fitted from one lab folder."""

    snow: SnowType
    """The snow file's content."""
    folder: Path
    """The lab folder."""
    pressure_sinkage: PressureSinkageFit
    """Table 8 and the derived k's."""
    shear: ShearStrengthFit
    """Tables 9 and 10."""
    friction: FitResult | None
    """Table 11 row, or None (the general Eq. 77-78 model is used)."""
    friction_data: tuple[FrictionData, ...]
    """The friction data read."""
    flow: FlowFit | None
    """Table 12, or None (Table 12's general model is used)."""
    fork: tuple[ForkReading, ...]
    """Snow Fork readings evaluated."""
    scale_density: Summary | None
    """Snow-scale densities, kg/m3."""
    notes: tuple[str, ...] = field(default=())
    """Things the user should know (outliers, choices, defaults used)."""


def _files(root: Path, name: str) -> list[Path]:
    out = []
    single = root / f"{name}.csv"
    if single.is_file():
        out.append(single)
    sub = root / name
    if sub.is_dir():
        out.extend(sorted(p for p in sub.glob("*.csv") if p.is_file()))
    return out


def _read_fork(root: Path, scale_rho: float | None, use_scale: bool) -> list[ForkReading]:
    out = []
    for path in _files(root, "fork"):
        t = read_table(path, [Column("f", "frequency"), Column("f_air", "frequency"),
                              Column("bandwidth", "frequency"), Column("bandwidth_air", "frequency", False)], root=root)
        for i in range(len(t)):
            out.append(fork_reading(f=t.columns["f"][i], f_air=t.columns["f_air"][i],
                                    bandwidth=t.columns["bandwidth"][i],
                                    bandwidth_air_measured=t.columns["bandwidth_air"][i] if "bandwidth_air" in t.columns
                                    else None, density_scale=scale_rho if use_scale else None,
                                    source=f"{rel(path, root)}, line {int(t.lines[i])}"))
    return out


def _read_scale(root: Path, box_volume: float) -> Summary | None:
    vals = []
    for path in _files(root, "scale"):
        t = read_table(path, [Column("mass", "mass", False), Column("volume", "volume", False),
                              Column("density", "density", False)], root=root)
        src = rel(path, root)
        if "density" in t.columns:
            rho = t.columns["density"]
        elif "mass" in t.columns:
            vol = t.columns.get("volume", np.full(len(t), box_volume))
            if np.any(vol <= 0):
                i = int(np.nonzero(vol <= 0)[0][0])
                raise InputError(t.where(i, "volume"), float(vol[i]), "> 0", src)
            rho = t.columns["mass"] / vol
        else:
            raise InputError("column mass", None, "mass_g (net snow mass; volume_dm3 optional) or density_kg_m3", src)
        for i, r in enumerate(rho):
            if not 20.0 <= r <= 917.0:
                q = "density" if "density" in t.columns else "mass"
                raise InputError(t.where(i, q), float(r), "a snow density in [20, 917] kg/m3", src)
        vals.extend(rho.tolist())
    return Summary.of(vals) if vals else None


def fit_folder(folder: str | Path, *, exclude_outliers: bool | None = None, outlier_limit: float | None = None,
               shear_model: str | None = None, fix_a_mu: bool | None = None, name: str | None = None) -> LabFit:
    """Read and fit a lab folder (docs/measurements.md); keyword arguments override snow.toml."""
    root = Path(folder)
    if not root.is_dir():
        raise InputError("lab folder", str(root), "an existing folder with snow.toml, plate/ and shear/")
    meta = read_snow_toml(root / "snow.toml", root)
    notes: list[str] = []
    exclude_outliers = meta.get("exclude_outliers", False) if exclude_outliers is None else exclude_outliers
    outlier_limit = meta.get("outlier_limit", OUTLIER_LIMIT) if outlier_limit is None else outlier_limit
    shear_model = meta.get("shear_model", "auto") if shear_model is None else shear_model
    fix_a_mu = meta.get("friction_fix_a_mu", False) if fix_a_mu is None else fix_a_mu
    exclude = set(meta.get("exclude", []))
    for e in sorted(exclude):
        if not (root / e).is_file():
            raise InputError("exclude", e, "files of the lab folder (relative paths, e.g. plate/d70mm_3.csv)",
                             rel(root / "snow.toml", root))
    test_depth = meta.get("plate_test_depth_m", 0.15)

    # ---- physical properties: scale, fork (3.3, Eq. 65-72)
    scale = _read_scale(root, meta.get("scale_box_volume_dm3", DEFAULT_BOX_VOLUME))
    use_scale = meta.get("fork_density_for_wetness", "scale") == "scale"
    scale_rho = meta.get("density_kg_m3", scale.mean if scale else None)
    fork = _read_fork(root, scale_rho, use_scale and scale_rho is not None)
    prov: dict = {"source": f"snowwheel lab fit {root}", "method": "docs/measurements.md"}
    if "density_kg_m3" in meta:
        density = meta["density_kg_m3"]
        prov["density"] = {"value": density, "from": "snow.toml density_kg_m3"}
    elif scale is not None:
        density = scale.mean
        prov["density"] = {"value": density, "from": "scale (snow-scale box, mean)", **scale.as_dict()}
    elif fork:
        s = Summary.of([r.density_corrected for r in fork])
        density = s.mean
        prov["density"] = {"value": density, "from": "fork, corrected to scale by Eq. 72 (Table 5)", **s.as_dict()}
        notes.append("density from the Snow Fork corrected by Eq. 72: no scale weighings in the folder")
    else:
        raise InputError("density", None, "density_kg_m3 in snow.toml, a scale.csv or a fork.csv", str(root))
    if fork:
        rf = Summary.of([r.density_fork for r in fork])
        wf = Summary.of([r.wetness_wgt for r in fork])
        prov["fork"] = {"density_fork": rf.as_dict(), "water_content": wf.as_dict(),
                        "wetness_density": fork[0].density_source,
                        "dry_readings": int(sum(r.dry_clipped for r in fork))}
        if any(r.dry_clipped for r in fork):
            notes.append(f"{sum(r.dry_clipped for r in fork)} fork reading(s) had B <= B_air (Eq. 66): wetness 0")
    if "water_content_pct_wgt" in meta:
        water = meta["water_content_pct_wgt"]
        prov["water_content"] = {"value": water, "from": "snow.toml water_content_pct_wgt"}
    elif fork:
        water = wf.mean
        prov["water_content"] = {"value": water, "from": f"fork, Eq. 65-70 with the {fork[0].density_source}"
                                 " density in Eq. 70", **wf.as_dict()}
    else:
        raise InputError("water_content", None, "water_content_pct_wgt in snow.toml or a fork.csv", str(root))

    # ---- plate-load tests (Eq. 30-37, Table 8)
    plates: dict[float, list] = {}
    for path in _files(root, "plate"):
        r = read_plate(path, root)
        plates.setdefault(r.diameter, []).append(r)
    if len(plates) != 2:
        raise InputError("plate diameters", sorted(d * 1e3 for d in plates) if plates else None,
                         "plate tests with exactly two plate diameters (plate/d<mm>mm_<rep>.csv)", str(root))
    pfits = [fit_plate(plates[d], exclude=[e for e in exclude if e.startswith("plate")],
                       exclude_outliers=exclude_outliers, outlier_limit=outlier_limit) for d in sorted(plates)]
    for pf in pfits:
        for lab, ratio in pf.outliers.items():
            act = "excluded" if lab in pf.excluded else "kept (use --exclude-outliers to leave it out)"
            notes.append(f"plate replication {lab} is outlying: RMS residual {ratio:.2f} x the RMSE of the"
                         f" fit to the other replications (limit {outlier_limit:g}); {act}")
        for lab in pf.excluded:
            if lab not in pf.outliers:
                notes.append(f"plate replication {lab} excluded (snow.toml exclude)")
    try:
        ps = combine_plates(pfits[0], pfits[1], test_depth=test_depth)
    except InputError as exc:
        raise InputError(exc.field, exc.value, exc.allowed + " -- check the plate data and their fits",
                         ", ".join(f"d{p.diameter * 1e3:g}mm p_w={p.p_w / 1e3:.2f} kPa z_w={p.z_w:.4f} m"
                                   for p in pfits)) from None

    # ---- shear (Eq. 73-75, Tables 9-10)
    tests = [read_shear(p, root) for p in _files(root, "shear") if rel(p, root) not in exclude]
    if not tests:
        raise InputError("shear", None, "shear tests shear/p<kPa>kPa_<rep>.csv", str(root))
    shear = fit_strength(fit_levels(tests), model=shear_model)
    notes.append(f"shear: {shear.reason}")

    # ---- friction (Eq. 76, Table 11)
    fdata = tuple(read_friction(p, root) for p in _files(root, "friction") if rel(p, root) not in exclude)
    friction_fit = None
    friction = None
    if fdata:
        pn = np.concatenate([d.normal_pressure for d in fdata])
        mu = np.concatenate([d.mu for d in fdata])
        friction_fit = fit_friction(pn, mu, fix_a_mu=1.0 if fix_a_mu else None,
                                    source=", ".join(d.label for d in fdata))
        friction = friction_model(friction_fit)
    else:
        notes.append("friction: no friction data; the general model of Eq. 77-78 (from w and rho) applies")

    # ---- flow (Eq. 79, Table 12)
    ftests = [read_flow(p, root) for p in _files(root, "flow") if rel(p, root) not in exclude]
    flow_fit = fit_flow(ftests) if ftests else None
    flow = flow_fit.model if flow_fit else GeneralFlowResistance()
    if flow_fit is None:
        notes.append("flow: no flow data; Table 12's general model applies")

    # ---- provenance
    prov["p_w_se"] = [pf.fit.se_of("p_w") or 0.0 for pf in pfits]
    prov["z_w_se"] = [pf.fit.se_of("z_w") or 0.0 for pf in pfits]
    prov["plate"] = {f"d{pf.diameter * 1e3:g}mm": {**pf.fit.as_dict(), "replications": list(pf.used),
                                                   "excluded": list(pf.excluded),
                                                   "outlying": {k: (v if math.isfinite(v) else "inf")
                                                                for k, v in pf.outliers.items()}}
                     for pf in pfits}
    prov["plate"]["derived"] = {k: v for k, v in ps.derived.items() if v is not None}
    prov["plate"]["from"] = "Eq. 30 fitted per plate diameter (Table 8); Eq. 33-37 derived"
    prov["shear"] = {"levels": [{"normal_pressure": lv.normal_pressure, **lv.fit.as_dict(),
                                 "replications": [t.label for t in lv.tests]} for lv in shear.levels],
                     "chosen": shear.chosen, "reason": shear.reason,
                     "fits": {k: v.as_dict() for k, v in shear.candidates.items()}}
    prov["friction"] = ({**friction_fit.as_dict(), "from": "Eq. 76 fitted (Table 11)",
                         "files": [d.label for d in fdata]} if friction_fit else
                        {"from": "general model Eq. 77-78 from water content and density"})
    prov["flow"] = ({"from": "two-stage fit of Eq. 79 (4.2.4, Table 12)", "stage1": flow_fit.static.as_dict(),
                     "stage2": flow_fit.dynamic.as_dict(),
                     "snow_types": {g: {"density": v[0], "mean_pressure_low_speed": v[1], "se": v[2], "n": v[3]}
                                    for g, v in flow_fit.groups.items()}}
                    if flow_fit else {"from": "Table 12 general model (defaults)"})
    if "temperature_C" in meta:
        prov["temperature"] = {"from": "snow.toml temperature_C"}
    grain = {k: meta[k] for k in ("grain_size_sd_mm", "greatest_grain_mm", "smallest_grain_mm",
                                  "heterogeneity_pct", "length_to_width") if k in meta}
    if grain:
        prov["grains"] = {k.replace("_mm", "_m"): v for k, v in grain.items()}
    for k in ("density_sd_kg_m3", "water_content_sd_pct_wgt"):
        if k in meta:
            prov.setdefault("spread", {})[k.replace("_pct_wgt", "").replace("_kg_m3", "")] = meta[k]
    prov["notes"] = notes
    snow_name = name or meta.get("name", root.name)
    temp = meta.get("temperature_C")
    snow = SnowType(name=snow_name, density=density, water_content=water, pressure_sinkage=ps.model,
                    shear=shear.model, friction=friction, flow=flow,
                    temperature=None if temp is None else temp + 273.15, grain_size=meta.get("grain_size_mm"),
                    description=meta.get("description", f"fitted from the lab folder {root.name}"), provenance=prov)
    return LabFit(snow=snow, folder=root, pressure_sinkage=ps, shear=shear, friction=friction_fit,
                  friction_data=fdata, flow=flow_fit, fork=tuple(fork), scale_density=scale, notes=tuple(notes))
