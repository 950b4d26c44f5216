"""Figures of the rig tools: the model beside the measured passes (as Figures 13, 15 and 18 of the dissertation
set them) and the grains found in a photograph. matplotlib's object API, no pyplot state."""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from .._files import write_atomic

LABELS = {"slip": ("wheel slip i", "-", 1.0), "final_length": ("final length s_sf", "mm", 1e3),
          "sinkage": ("sinkage (pass 1: z; later: rut depth)", "mm", 1e3),
          "motion_resistance_coefficient": ("motion resistance coefficient mu_r", "-", 1.0)}


def comparison_figure(comparison, title: str = "") -> Figure:
    """Measured (filled markers, propagated uncertainty as bars) and modelled (empty markers, dashed) per pass."""
    fig = Figure(figsize=(10, 7), layout="constrained")
    axes = fig.subplots(2, 2).ravel()
    for ax, (q, (label, unit, k)) in zip(axes, LABELS.items()):
        rows = [r for r in comparison.rows if r.quantity == q]
        n = np.array([r.pass_number for r in rows])
        ax.errorbar(n, [r.measured * k for r in rows], yerr=[r.uncertainty * k for r in rows], fmt="ks-", ms=5,
                    capsize=3, label="measured (rig reduce, Table 1 RSS)")
        model = np.array([r.model * k for r in rows])
        ok = np.isfinite(model)
        ax.plot(n[ok], model[ok], "o--", mfc="none", color="C0", zorder=3, label="model (solve_passes)")
        ax.set(xlabel="pass", ylabel=f"{label}, {unit}", xticks=n)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    if title:
        fig.suptitle(title)
    return fig


def grains_figure(image: np.ndarray, grains, rejected, title: str = "") -> Figure:
    """The photo with each measured grain's outline (green) and its main, perpendicular and diagonal axes, and each
    rejected region's outline (red, with the reason's letter: e = image edge, s = small, c = not convex)."""
    h, w = image.shape[:2]
    fig = Figure(figsize=(8, 8 * h / max(w, 1)), layout="constrained")
    ax = fig.subplots()
    ax.imshow(image, cmap="gray" if image.ndim == 2 else None)
    for g in grains:
        c = g.contour
        ax.plot(c[:, 1], c[:, 0], "-", color="lime", lw=0.8)
        for ang, half in zip(g.directions, g.chord_ends):
            (r0, c0), (r1, c1) = half
            ax.plot([c0, c1], [r0, r1], "-", color="yellow", lw=0.5)
    for r in rejected:
        c = r.contour
        ax.plot(c[:, 1], c[:, 0], "-", color="red", lw=0.8)
        ax.text(float(np.mean(c[:, 1])), float(np.mean(c[:, 0])), r.reason[0], color="red", fontsize=7,
                ha="center", va="center")
    ax.set(title=title or f"{len(grains)} grains measured, {len(rejected)} rejected", xticks=[], yticks=[])
    return fig


def save_figure(fig: Figure, path) -> Path:
    """Write a figure atomically; the format from the suffix (png or svg)."""
    import io
    p = Path(path)
    fmt = p.suffix.lstrip(".").lower() or "png"
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=120)
    return write_atomic(p, buf.getvalue(), "figure")
