"""Tornado chart of a one-at-a-time result (the form of the dissertation's Figures 19-20)."""
from __future__ import annotations

from pathlib import Path

from .._files import write_figure

LABELS = {"compressive_strength": "p-z (compressive strength)", "shear_strength": "tau (shear strength)",
          "water_content": "w (free water content)", "density": "rho (density)",
          "rolling_radius": "r_0 (rolling radius)", "tyre_deflection": "d_t (tyre deflection)",
          "tyre_width": "b (tyre width, ellipse a)"}


def tornado_data(result, output: str = "sinkage") -> list[dict]:
    """Bars per parameter: relative change % at -step and +step, largest effect first."""
    key = "sinkage_change_pct" if output == "sinkage" else "mr_change_pct"
    bars: dict[str, dict] = {}
    for r in result.rows:
        b = bars.setdefault(r["parameter"], {"parameter": r["parameter"], "low": None, "high": None})
        b["low" if r["change"] < 0 else "high"] = r[key]
    return sorted(bars.values(), key=lambda b: -max(abs(b["low"] or 0.0), abs(b["high"] or 0.0)))


def tornado_chart(result, output: str = "sinkage", path: str | Path | None = None):
    """Draw the tornado chart (matplotlib, Agg); save to ``path`` if given; returns the Figure."""
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    data = tornado_data(result, output)
    step = max(abs(r["change"]) for r in result.rows)
    fig = Figure(figsize=(7.0, 0.55 * len(data) + 1.6))
    ax = fig.add_subplot(1, 1, 1)
    ys = list(range(len(data)))[::-1]
    for y, b in zip(ys, data):
        if b["low"] is not None:
            ax.barh(y, b["low"], color="tab:blue", height=0.6, label=f"-{step:.0%}" if y == ys[0] else None)
        if b["high"] is not None:
            ax.barh(y, b["high"], color="tab:orange", height=0.6, label=f"+{step:.0%}" if y == ys[0] else None)
    ax.set_yticks(ys)
    ax.set_yticklabels([LABELS.get(b["parameter"], b["parameter"]) for b in data])
    ax.axvline(0.0, color="black", linewidth=0.8)
    what = "sinkage z" if output == "sinkage" else "motion resistance coefficient mu_r"
    ax.set_xlabel(f"relative change of first-pass {what}, %")
    case = getattr(result, "case", {}) or {}
    ax.set_title(f"One at a time, {case.get('snow', '')} {case.get('depth_m', '')} m".strip())
    ax.legend(loc="lower right")
    fig.tight_layout()
    if path is not None:
        write_figure(Path(path), fig)
    return fig
