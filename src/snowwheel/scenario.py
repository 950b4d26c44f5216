"""A scenario file: snow, tyre, load, speed, depth and passes (TOML, units allowed), validated."""
from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from .errors import InputError
from .forces.quadrature import DEFAULT_ORDER, FIRST_PASS_ORDER
from .materials.snow import SnowType
from .units import suffixed

_KNOWN = ("snow", "tyre", "load", "speed", "depth", "passes", "solver", "name")


class SolverSection(BaseModel):
    """[solver] table of a scenario."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    rtol: float = Field(1e-6, ge=1e-12, le=1e-2, description="relative tolerance of the equilibrium")
    quadrature_order: int = Field(DEFAULT_ORDER, ge=2, le=64,
                                  description="Gauss-Legendre points per segment on later passes")
    first_pass_order: int = Field(FIRST_PASS_ORDER, ge=2, le=64,
                                  description="Gauss-Legendre points per segment on the first pass")


class Scenario(BaseModel):
    """One case of the model, in SI."""

    model_config = ConfigDict(extra="forbid", frozen=True, arbitrary_types_allowed=True)
    name: str = "scenario"
    snow: str | SnowType = Field(description="built-in name, snow-file path, or an inline snow table")
    tyre: str = "trelleborg-4.00-8"
    load: float | None = Field(None, gt=0, le=1e6, description="wheel load, N")
    speed: float | None = Field(None, gt=0, le=30, description="forward speed, m/s")
    depth: float = Field(gt=0, le=5, description="initial snow depth, m")
    passes: int = Field(6, ge=1, le=100, description="number of passes")
    solver: SolverSection = SolverSection()

    @classmethod
    def from_toml(cls, path: str | Path) -> "Scenario":
        p = Path(path)
        src = str(p)
        try:
            raw = tomllib.loads(p.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise InputError("scenario", src, "an existing TOML file") from None
        except tomllib.TOMLDecodeError as exc:
            raise InputError("scenario", src, f"valid TOML ({exc})") from None
        return cls.from_dict(raw, source=src, base=p.parent)

    @classmethod
    def from_dict(cls, raw: dict[str, Any], source: str | None = None, base: Path | None = None) -> "Scenario":
        for key in raw:
            if not any(key == k or key.startswith(k + "_") for k in _KNOWN):
                raise InputError(key, raw[key], "one of the scenario fields " + ", ".join(_KNOWN), source)
        d: dict[str, Any] = {"name": raw.get("name", Path(source).stem if source else "scenario")}
        snow = raw.get("snow")
        if isinstance(snow, dict):
            d["snow"] = SnowType.from_dict(snow.get("name", "snow"), snow, source)
        elif isinstance(snow, str) and base is not None and snow.endswith(".toml") and not Path(snow).is_absolute():
            d["snow"] = str((base / snow))
        elif snow is not None:
            d["snow"] = snow
        if "tyre" in raw:
            d["tyre"] = raw["tyre"]
        for fld, dim in (("load", "force"), ("speed", "speed"), ("depth", "length")):
            v = suffixed(raw, fld, dim, source)
            if v is not None:
                d[fld] = v
        if "passes" in raw:
            d["passes"] = raw["passes"]
        if "solver" in raw:
            d["solver"] = raw["solver"]
        try:
            return cls(**d)
        except ValidationError as exc:
            err = exc.errors()[0]
            loc = ".".join(str(x) for x in err["loc"]) or "scenario"
            raise InputError(loc, err.get("input"), err["msg"], source) from None
