"""Heat maps of a sweep: mu_r and sinkage over (depth, load) per snow type, with the traction-limit line; go / no-go
maps of a machine sweep, each reason its own colour, with the spare-pull-zero line."""
from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from .._files import write_figure
from ..errors import InputError
from .store import open_results

DEFAULT_TRACTION_LIMIT = 0.25
# cells without a value, one colour per class (the code is the index; 0: the cell has a value)
CLASSES = (("", None), ("immobilized: the wheel cannot get through", "#7f1d1d"),
           ("outside the valid range", "0.85"), ("no answer: not converged or crashed", "#f59e0b"),
           ("not computed yet", "white"))


def cell_classes(regime, error_kind, immobilized_reason) -> np.ndarray:
    """Class code (index into CLASSES) of each cell of one pass, from the decoded codes of the store."""
    regime, ek, why = (np.asarray(a, dtype=str) for a in (regime, error_kind, immobilized_reason))
    out = np.zeros(regime.shape, dtype=int)
    out[(regime == "immobilized") | ((regime == "") & (why != ""))] = 1
    out[ek == "invalid_input"] = 2
    out[(ek != "none") & (ek != "invalid_input") & (ek != "not_computed")] = 3
    out[ek == "not_computed"] = 4
    return out
LABELS = {"motion_resistance_coefficient": "motion resistance coefficient μ_r", "sinkage_m": "sinkage, m",
          "depth": "snow depth, m", "load": "wheel load, N", "speed": "speed, m/s",
          "compressive_strength_factor": "compressive-strength factor", "shear_strength_factor": "shear-strength factor",
          "slip": "slip", "final_length_m": "final snowpack length, m"}


def _pick(dims: list[str], wanted: str | None, prefer: Sequence[str], taken: set[str], what: str) -> str | None:
    if wanted is not None:
        if wanted not in dims:
            raise InputError(what, wanted, "a dimension of the sweep: " + ", ".join(dims))
        return wanted
    for d in list(prefer) + dims:
        if d in dims and d not in taken:
            return d
    return None


def _choose_axes(dims: list[str], x, y, facet, y_prefer: Sequence[str], facet_prefer: Sequence[str], results,
                 what: str) -> tuple[str, str, str | None, set[str]]:
    """(x, y, facet or None, the three taken) dimensions of a map: as asked, else the first preferred free one
    (x: depth); ``facet=""`` draws one panel."""
    taken: set[str] = set()
    xd = _pick(dims, x, ("depth",), taken, "x")
    taken.add(xd)
    yd = _pick(dims, y, y_prefer, taken, "y")
    if xd is None or yd is None:
        raise InputError("results", str(results), f"a sweep with at least two axes for {what}")
    taken.add(yd)
    fd = _pick(dims, facet, facet_prefer, taken, "facet") if facet != "" else None
    if fd is not None:
        taken.add(fd)
    return xd, yd, fd, taken


def plot_sweep(results: Any, output: str | os.PathLike, *, traction_limit: float = DEFAULT_TRACTION_LIMIT,
               variables: Sequence[str] = ("motion_resistance_coefficient", "sinkage_m"),
               passes: Sequence[int] | None = None, x: str | None = None, y: str | None = None,
               facet: str | None = None, select: dict[str, Any] | None = None, dpi: int = 110) -> Path:
    """Draw heat maps of ``variables`` (rows, one per pass in ``passes``) over ``x`` x ``y``, one column per
    ``facet`` value; the black line is mu_r = ``traction_limit`` of the same pass; cells without a value are
    coloured by their class (CLASSES: immobilized, outside the valid range, no answer, not computed).

    ``results`` is a path to a sweep store / NetCDF or an opened Dataset. Other dimensions are held at
    ``select`` (default: their first value), stated in the title.
    """
    from matplotlib import colormaps
    from matplotlib.colors import ListedColormap
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    if not (isinstance(traction_limit, (int, float)) and 0 < traction_limit < 10):
        raise InputError("traction_limit", traction_limit, "a motion resistance coefficient in (0, 10)")
    ds = open_results(results) if isinstance(results, (str, os.PathLike)) else results
    dims = [d for d in ds["error_kind"].dims]
    if dims == ["case"] or "case" in dims:
        raise InputError("results", str(results), "a grid sweep (explicit CSV cases have no axes to map)")
    for v in variables:
        if v not in ds:
            raise InputError("variable", v, "a variable of the sweep: " + ", ".join(sorted(ds.data_vars)))
    xd, yd, fd, taken = _choose_axes(dims, x, y, facet, ("load", "speed", "compressive_strength_factor",
                                                         "shear_strength_factor"), ("snow", "tyre"), results,
                                     "a heat map")
    sel: dict[str, Any] = {}
    for d in dims:
        if d in taken:
            continue
        sel[d] = (select or {}).get(d, ds[d].values[0])
    all_passes = [int(p) for p in ds["pass"].values]
    passes = list(passes) if passes else sorted({all_passes[0], all_passes[-1]})
    for p in passes:
        if p not in all_passes:
            raise InputError("pass", p, f"a pass of the sweep: {all_passes[0]}..{all_passes[-1]}")
    sub = ds.sel(sel) if sel else ds
    fvals = list(sub[fd].values) if fd else [None]
    rows = [(v, p) for v in variables for p in passes]
    ncol, nrow = len(fvals), len(rows)
    fig = Figure(figsize=(2.9 * ncol + 1.2, 2.5 * nrow + 1.0), layout="constrained")
    axes = fig.subplots(nrow, ncol, squeeze=False, sharex=True, sharey=True)
    xv, yv = np.asarray(sub[xd].values, float), np.asarray(sub[yd].values, float)
    mu_all = sub["motion_resistance_coefficient"]
    order = ([fd] if fd else []) + [yd, xd]
    class_cmap = ListedColormap([c for _, c in CLASSES[1:]])
    seen_classes: set[int] = set()
    for r, (var, p) in enumerate(rows):
        at = sub.sel({"pass": p})
        classes = cell_classes(at["regime"].transpose(*order).values, at["error_kind"].transpose(*order).values,
                               at["immobilized_reason"].transpose(*order).values)
        if not fd:
            classes = classes[None]
        da = sub[var].sel({"pass": p})
        vals = np.asarray(da.transpose(*([fd] if fd else []), yd, xd).values, dtype=float)
        mu = np.asarray(mu_all.sel({"pass": p}).transpose(*([fd] if fd else []), yd, xd).values, dtype=float)
        if not fd:
            vals, mu = vals[None], mu[None]
        finite = vals[np.isfinite(vals)]
        vmin, vmax = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
        cmap = colormaps["viridis"].with_extremes(bad="0.8")
        for c in range(ncol):
            ax = axes[r, c]
            m = ax.pcolormesh(xv, yv, np.ma.masked_invalid(vals[c]), shading="nearest", cmap=cmap,
                              vmin=vmin, vmax=vmax)
            cls = np.ma.masked_equal(classes[c], 0)
            if cls.count():
                ax.pcolormesh(xv, yv, cls, shading="nearest", cmap=class_cmap, vmin=0.5, vmax=len(CLASSES) - 0.5)
                seen_classes.update(int(v) for v in np.unique(cls.compressed()))
            mu_c = np.ma.masked_invalid(mu[c])
            if len(xv) > 1 and len(yv) > 1 and mu_c.count() >= 4 and mu_c.min() < traction_limit < mu_c.max():
                ax.contour(xv, yv, mu_c, levels=[traction_limit], colors="k", linewidths=1.6)
            if r == 0 and fd:
                ax.set_title(f"{fd} {fvals[c]}", fontsize=10)
            if c == 0:
                ax.set_ylabel(LABELS.get(yd, yd))
            if r == nrow - 1:
                ax.set_xlabel(LABELS.get(xd, xd))
        cb = fig.colorbar(m, ax=list(axes[r, :]), shrink=0.9)
        cb.set_label(f"{LABELS.get(var, var)}\npass {p}", fontsize=9)
    held = ", ".join(f"{k} = {v}" for k, v in sel.items())
    fig.suptitle(f"{ds.attrs.get('title', 'snowwheel sweep')}\nblack line: μ_r = {traction_limit:g} (traction limit:"
                 f" on its deep/heavy side μ_r exceeds the available traction)" + (f"; {held}" if held else ""),
                 fontsize=10)
    if seen_classes:
        fig.legend(handles=[Patch(facecolor=CLASSES[k][1], edgecolor="0.5", label=CLASSES[k][0])
                            for k in sorted(seen_classes)], loc="outside lower center", ncols=len(seen_classes),
                   fontsize=9, frameon=False)
    out = Path(output)
    out.parent.mkdir(parents=True, exist_ok=True)
    return write_figure(out, fig, dpi=dpi)


# -- go / no-go maps of a machine sweep ------------------------------------------------------------------------
GO_CLASSES = (("not computed yet", "white"), ("go", "#2e7d32"), ("no-go: immobilized", "#7f1d1d"),
              ("no-go: the belly ploughs", "#f59e0b"), ("no-go: no slip balances", "#6a3d9a"),
              ("failed: no verdict (not converged, outside the valid range or crashed)", "0.6"))
"""Colour of each class of a go / no-go map; the index is the stored reason-class code
(fields.REASON_CLASSES: not computed, go, immobilized, belly_ploughs, no_slip_balances, failed)."""
GO_LABELS = {"depth": "snow depth, m", "slope_pct": "slope, %", "drawbar_load": "drawbar load, N",
             "speed": "speed, m/s", "compressive_strength_factor": "compressive-strength factor",
             "shear_strength_factor": "shear-strength factor"}


def go_classes(reason_class) -> np.ndarray:
    """Class code (index into GO_CLASSES) of each case from the decoded ``reason_class`` of a machine sweep."""
    from .fields import REASON_CLASSES
    rc = np.asarray(reason_class, dtype=str)
    out = np.zeros(rc.shape, dtype=int)
    for code, name in enumerate(REASON_CLASSES):
        if name:
            out[rc == name] = code
    return out


def go_no_go_figure(results: Any, *, x: str | None = None, y: str | None = None, facet: str | None = None,
                    select: dict[str, Any] | None = None):
    """The go / no-go map of a machine sweep as a matplotlib Figure: the verdict over ``x`` x ``y`` (default
    depth x slope), one panel per ``facet`` value (default snow, then machine), each reason class its own
    colour (GO_CLASSES) with a legend in words, and the black line where the spare drawbar pull is zero.
    Other dimensions are held at ``select`` (default: their first value), stated in the title."""
    from matplotlib.colors import ListedColormap
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    ds = open_results(results) if isinstance(results, (str, os.PathLike)) else results
    if "reason_class" not in ds:
        raise InputError("results", str(results), "a machine sweep (a sweep with machine = ...) for a go/no-go map")
    dims = list(ds["reason_class"].dims)
    if "case" in dims:
        raise InputError("results", str(results), "a grid sweep (explicit CSV cases have no axes to map)")
    xd, yd, fd, taken = _choose_axes(dims, x, y, facet, ("slope_pct", "drawbar_load", "speed",
                                                         "compressive_strength_factor", "shear_strength_factor"),
                                     ("snow", "machine"), results, "a go/no-go map")
    sel = {d: (select or {}).get(d, ds[d].values[0]) for d in dims if d not in taken}
    for d, v in (select or {}).items():
        if d not in dims:
            raise InputError("select", d, "a dimension of the sweep: " + ", ".join(dims))
    sub = ds.sel(sel) if sel else ds
    order = ([fd] if fd else []) + [yd, xd]
    classes = go_classes(sub["reason_class"].transpose(*order).values)
    spare = np.asarray(sub["spare_drawbar_pull_N"].transpose(*order).values, dtype=float)
    if not fd:
        classes, spare = classes[None], spare[None]
    fvals = list(sub[fd].values) if fd else [None]
    xv, yv = np.asarray(sub[xd].values, float), np.asarray(sub[yd].values, float)
    ncol = len(fvals)
    fig = Figure(figsize=(3.2 * ncol + 0.8, 3.4), layout="constrained")
    axes = fig.subplots(1, ncol, squeeze=False, sharex=True, sharey=True)[0]
    cmap = ListedColormap([c for _, c in GO_CLASSES])
    seen: set[int] = set()
    for c, ax in enumerate(axes):
        ax.pcolormesh(xv, yv, classes[c], shading="nearest", cmap=cmap, vmin=-0.5, vmax=len(GO_CLASSES) - 0.5,
                      edgecolors="0.9", linewidth=0.3)
        seen.update(int(v) for v in np.unique(classes[c]))
        sp = np.ma.masked_invalid(spare[c])
        if len(xv) > 1 and len(yv) > 1 and sp.count() >= 4 and sp.min() < 0.0 < sp.max():
            ax.contour(xv, yv, sp, levels=[0.0], colors="k", linewidths=1.6)
        if fd:
            ax.set_title(f"{fd} {fvals[c]}", fontsize=10)
        ax.set_xlabel(GO_LABELS.get(xd, xd))
        if c == 0:
            ax.set_ylabel(GO_LABELS.get(yd, yd))
    machine = f"machine {ds['machine'].values}" if "machine" in ds.coords and ds["machine"].ndim == 0 else ""
    held = ", ".join([machine] * bool(machine) + [f"{k} = {v}" for k, v in sel.items()])
    fig.suptitle(f"{ds.attrs.get('title', 'snowwheel sweep')}: go / no-go\nblack line: spare drawbar pull = 0 N"
                 + (f"; {held}" if held else ""), fontsize=10)
    fig.legend(handles=[Patch(facecolor=GO_CLASSES[k][1], edgecolor="0.5", label=GO_CLASSES[k][0])
                        for k in sorted(seen)], loc="outside lower center", ncols=min(3, len(seen)), fontsize=9,
               frameon=False)
    return fig


def plot_go_no_go(results: Any, output: str | os.PathLike, *, x: str | None = None, y: str | None = None,
                  facet: str | None = None, select: dict[str, Any] | None = None, dpi: int = 110) -> Path:
    """Draw the go / no-go map of a machine sweep (go_no_go_figure) to ``output`` (.png, .svg, .pdf)."""
    fig = go_no_go_figure(results, x=x, y=y, facet=facet, select=select)
    out = Path(output)
    out.parent.mkdir(parents=True, exist_ok=True)
    return write_figure(out, fig, dpi=dpi)
