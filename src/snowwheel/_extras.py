"""The optional parts of snowwheel and the pip extra that installs each (pyproject.toml)."""
from __future__ import annotations

EXTRAS = {"xarray": "sweeps", "dask": "sweeps", "distributed": "sweeps", "zarr": "sweeps", "netCDF4": "sweeps",
          "fastapi": "web", "uvicorn": "web", "starlette": "web", "SALib": "lab", "skimage": "lab", "cfgrib": "maps"}


def missing_extra(exc: ImportError) -> str | None:
    """One line naming the extra that provides the module ``exc`` misses, or None if it is not optional."""
    top = (getattr(exc, "name", None) or "").split(".")[0]
    extra = EXTRAS.get(top)
    if extra is None:
        return None
    return f"this needs the optional package {top!r}: pip install 'snowwheel[{extra}]' (or 'snowwheel[all]')"


def require(extra: str, *modules: str) -> None:
    """ImportError with that one line where one of ``modules`` (parts of ``extra``) is not installed."""
    import importlib.util
    for m in modules:
        try:
            missing = importlib.util.find_spec(m) is None
        except (ValueError, ImportError):   # a module entry of None or without a spec
            missing = True
        if missing:
            err = ImportError(f"snowwheel's {extra} part needs {m!r}: pip install 'snowwheel[{extra}]'", name=m)
            raise err
