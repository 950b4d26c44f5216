"""Shared figure plumbing: an Agg figure that never touches pyplot's global state, and saving."""
from __future__ import annotations

import io
import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg", force=False)

from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from .._files import write_figure  # noqa: E402
from ..errors import InputError  # noqa: E402

FORMATS = ("png", "svg", "pdf")


def new_figure(width: float, height: float) -> Figure:
    """A figure with its own Agg canvas (thread-safe enough for the web server: no pyplot)."""
    fig = Figure(figsize=(width, height), dpi=110, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def format_of(path: str | os.PathLike, fmt: str | None = None) -> str:
    """The output format from ``fmt`` or the file suffix; InputError for anything but png/svg/pdf."""
    f = (fmt or Path(path).suffix.lstrip(".") or "png").lower()
    if f not in FORMATS:
        raise InputError("format", f, "one of " + ", ".join(FORMATS) + " (from the -o suffix)")
    return f


def save_figure(fig: Figure, path: str | os.PathLike, fmt: str | None = None) -> Path:
    """Write ``fig`` to ``path`` (format from the suffix unless given); returns the path."""
    f = format_of(path, fmt)
    p = Path(path)
    if p.parent and not p.parent.exists():
        p.parent.mkdir(parents=True, exist_ok=True)
    return write_figure(p, fig, f)


def figure_bytes(fig: Figure, fmt: str = "svg") -> bytes:
    """The figure rendered in memory (``svg`` or ``png``)."""
    buf = io.BytesIO()
    fig.savefig(buf, format=format_of("x." + fmt))
    return buf.getvalue()


def case_label(res) -> str:
    """'M1, 0.15 m, 1300 N' for a PassesResult ('M1 over M5' for a layered cover's snowpack)."""
    pack = getattr(res, "snowpack", None)
    if pack is not None and len(pack.layers) > 1:
        return f"{pack.name or ' over '.join(s.name for s in pack.snows)}, {res.depth:.2f} m, {res.load:.0f} N"
    return f"{res.snow.name}, {res.depth:.2f} m, {res.load:.0f} N"
