"""Figures of the lab fits, each fit drawn over its data (like Appendices 2-4 of the dissertation).

Uses matplotlib's object API (``matplotlib.figure.Figure``, Agg rendering): no pyplot state, no
display needed. The physics modules never import this one.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from .._files import write_figure
from ..materials.pressure_sinkage import wong_pressure
from ..measurements.fit import LabFit
from ..measurements.flow import FlowFit, flow_pressure
from ..measurements.friction import friction_coefficient
from ..measurements.plate import PressureSinkageFit
from ..measurements.shear import ShearStrengthFit, oida_shear

FORMATS = ("png", "svg")


def plate_figure(ps: PressureSinkageFit) -> Figure:
    """Appendix 2: pressure vs plate sinkage per plate, fitted Eq. 30; excluded replications as circles."""
    fig = Figure(figsize=(9, 4), layout="constrained")
    for ax, pf in zip(fig.subplots(1, 2), ps.plates):
        for rep in pf.replications:
            if rep.label in pf.excluded:
                ax.plot(rep.sinkage * 1e3, rep.pressure / 1e3, "o", mfc="none", ms=3, color="0.6",
                        label=f"{rep.label} (excluded)")
            else:
                ax.plot(rep.sinkage * 1e3, rep.pressure / 1e3, ".", ms=2, alpha=0.5)
        zmax = max(float(np.max(r.sinkage)) for r in pf.replications)
        z = np.linspace(0.0, min(zmax, 0.999 * pf.z_w), 300)
        se = pf.fit.se_of("p_w")
        ax.plot(z * 1e3, wong_pressure(z, pf.p_w, pf.z_w) / 1e3, "k-", lw=1.5,
                label=f"Eq. 30: p_w = {pf.p_w / 1e3:.2f} kPa, z_w = {pf.z_w:.3f} m"
                      + (f"\nSE {se / 1e3:.2f} kPa, RMSE {pf.fit.rmse / 1e3:.2f} kPa, n = {pf.fit.n}" if se else ""))
        ax.set(title=f"plate {pf.diameter * 1e3:g} mm", xlabel="sinkage z, mm", ylabel="pressure p, kPa")
        ax.legend(fontsize=7, loc="upper left")
    return fig


def shear_figure(sh: ShearStrengthFit) -> Figure:
    """Appendix 3 and Figure 8: tau vs j with Eq. 73 per level; tau_max vs p_n with Eq. 74/75."""
    fig = Figure(figsize=(10, 4), layout="constrained")
    a1, a2 = fig.subplots(1, 2)
    for lv in sh.levels:
        line = None
        for t in lv.tests:
            (line,) = a1.plot(t.displacement * 1e3, t.stress / 1e3, ".", ms=1.5, alpha=0.4,
                              color=None if line is None else line.get_color())
        jmax = max(float(np.max(t.displacement)) for t in lv.tests)
        j = np.linspace(0.0, jmax, 300)
        a1.plot(j * 1e3, oida_shear(j, *[lv.fit[n] for n in ("tau_max", "K_w", "K_r")]) / 1e3, "-",
                color=line.get_color(), lw=1.5,
                label=f"{lv.normal_pressure / 1e3:g} kPa: tau_max = {lv.tau_max / 1e3:.1f} kPa")
    a1.set(title="Eq. 73 (Oida) per normal pressure", xlabel="shear displacement j, mm", ylabel="shear stress, kPa")
    a1.legend(fontsize=7)
    p = np.array([lv.normal_pressure for lv in sh.levels])
    t = np.array([lv.tau_max for lv in sh.levels])
    s = np.array([lv.fit.se_of("tau_max") or 0.0 for lv in sh.levels])
    a2.errorbar(p / 1e3, t / 1e3, yerr=s / 1e3, fmt="ks", ms=4, label="tau_max (Eq. 73)")
    pp = np.linspace(0.0, 1.15 * float(np.max(p)), 300)
    a2.plot(pp / 1e3, sh.model.tau_max(pp) / 1e3, "r-", lw=1.8, label=f"chosen: {sh.chosen}")
    for name, r in sh.candidates.items():
        if name == "exponential":
            y = r["b_tau"] * np.exp(r["c_tau"] * pp)
        else:
            y = r["a_tau"] + pp * np.tan(r["phi"])
        a2.plot(pp / 1e3, y / 1e3, ":", lw=1, label=f"{name} (RMSE {'-' if r.rmse is None else f'{r.rmse / 1e3:.1f}'} kPa)")
    a2.set(title="tau_max vs normal pressure (Eq. 74/75)", xlabel="normal pressure p_n, kPa",
           ylabel="tau_max, kPa", ylim=(0, None))
    a2.legend(fontsize=7)
    return fig


def friction_figure(p_n: np.ndarray, mu: np.ndarray, a_mu: float, b_mu: float) -> Figure:
    """Figure 9 style: static friction coefficient vs normal pressure with Eq. 76."""
    fig = Figure(figsize=(5, 4), layout="constrained")
    ax = fig.subplots()
    ax.plot(p_n / 1e3, mu, "ko", ms=4, label="data")
    pp = np.linspace(0.0, 1.2 * float(np.max(p_n)), 200)
    ax.plot(pp / 1e3, friction_coefficient(pp, a_mu, b_mu), "r-", label=f"Eq. 76: a = {a_mu:.3f}, b = {b_mu:.3g} 1/Pa")
    ax.set(xlabel="normal pressure p_n, kPa", ylabel="friction coefficient mu", ylim=(0, None))
    ax.legend(fontsize=8)
    return fig


def flow_figure(ff: FlowFit) -> Figure:
    """Appendix 4: flow resistance pressure vs velocity per snow type with Eq. 79."""
    fig = Figure(figsize=(6, 4.5), layout="constrained")
    ax = fig.subplots()
    m = ff.model
    for g, (rho, *_rest) in ff.groups.items():
        ts = [t for t in ff.tests if t.group == g]
        v = np.concatenate([t.velocity for t in ts])
        p = np.concatenate([t.pressure for t in ts])
        (line,) = ax.plot(v, p / 1e3, ".", ms=2, alpha=0.5)
        vv = np.linspace(0.0, float(np.max(v)), 200)
        ax.plot(vv, flow_pressure(rho, vv, m.a_f, m.b_f, m.k_f, m.n_f) / 1e3, "-", color=line.get_color(),
                label=f"{g}: {rho:.0f} kg/m3")
    ax.set(title="Eq. 79 (two-stage fit, 4.2.4)", xlabel="velocity v, m/s", ylabel="flow resistance p_f, kPa")
    ax.legend(fontsize=7)
    return fig


def save_figures(lab: LabFit, folder: str | Path, fmt: str = "png") -> list[Path]:
    """Write every figure of a lab fit into ``folder`` as PNG or SVG; returns the paths."""
    if fmt not in FORMATS:
        from ..errors import InputError
        raise InputError("plot format", fmt, "png or svg")
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    figs = {"plate": plate_figure(lab.pressure_sinkage), "shear": shear_figure(lab.shear)}
    if lab.friction is not None:
        pn = np.concatenate([d.normal_pressure for d in lab.friction_data])
        mu = np.concatenate([d.mu for d in lab.friction_data])
        figs["friction"] = friction_figure(pn, mu, lab.friction["a_mu"], lab.friction["b_mu"])
    if lab.flow is not None:
        figs["flow"] = flow_figure(lab.flow)
    paths = []
    for name, fig in figs.items():
        p = out / f"{lab.snow.name}-{name}.{fmt}"
        paths.append(write_figure(p, fig, fmt, dpi=130))
    return paths
