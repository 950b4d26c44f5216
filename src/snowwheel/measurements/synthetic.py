"""Synthetic raw data from known parameters (for the tests and examples/lab/make_example.py).

Noise is Gaussian, independent, with the spreads of the instruments in Table 1 unless told;
sampling steps follow the loading speeds of Table 2 and the 32 Hz logger rate of Table 1.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..materials.pressure_sinkage import wong_pressure
from .flow import flow_pressure
from .shear import oida_shear
from .snowfork import bandwidth_air


def plate_curve(rng: np.random.Generator, *, p_w: float, z_w: float, p_max: float, sigma: float,
                dz: float = 0.021 / 32) -> tuple[np.ndarray, np.ndarray]:
    """One plate test: sinkage every dz (m) up to where Eq. 30 reaches p_max (Pa); pressure + N(0, sigma)."""
    z_end = z_w * (1.0 - math.exp(-p_max / p_w))
    z = np.arange(0.0, z_end, dz)
    return z, wong_pressure(z, p_w, z_w) + rng.normal(0.0, sigma, z.size)


def shear_curve(rng: np.random.Generator, *, tau_max: float, k_w: float, k_r: float, sigma: float,
                j_max: float = 0.03, dj: float = 0.0024 / 32) -> tuple[np.ndarray, np.ndarray]:
    """One direct-shear test: displacement every dj (m) to j_max; Eq. 73 + N(0, sigma) Pa."""
    j = np.arange(0.0, j_max, dj)
    return j, oida_shear(j, tau_max, k_w, k_r) + rng.normal(0.0, sigma, j.size)


def friction_series(rng: np.random.Generator, *, a_mu: float, b_mu: float, pressures=(42e3, 65e3, 88e3),
                    reps: int = 5, sigma: float = 2.5e-3) -> tuple[np.ndarray, np.ndarray]:
    """Bevameter maxima at the normal pressures of 3.3 (Pa), ``reps`` each; Eq. 76 + N(0, sigma)."""
    p = np.repeat(np.asarray(pressures, float), reps)
    return p, a_mu * np.exp(b_mu * p) + rng.normal(0.0, sigma, p.size)


def flow_series(rng: np.random.Generator, *, density: float, a_f: float, b_f: float, k_f: float, n_f: float,
                v_max: float = 3.0, n: int = 300, sigma: float = 1000.0) -> tuple[np.ndarray, np.ndarray]:
    """One flow test: velocity falling from v_max to 0 (m/s) in n samples; Eq. 79 + N(0, sigma) Pa."""
    v = np.linspace(v_max, 0.0, n)
    return v, flow_pressure(density, v, a_f, b_f, k_f, n_f) + rng.normal(0.0, sigma, n)


def fork_inputs(*, density_fork: float, wetness_vol: float, f_air: float = 1000.0) -> tuple[float, float]:
    """Inverse of Eq. 65-69: (f, bandwidth) in MHz that a reading of wet density rho_f (kg/m3) and
    volumetric wetness (fraction) gives."""
    w = wetness_vol
    rho_d = density_fork / 1000.0 - w
    e1 = 1.0 + 1.7 * rho_d + 0.7 * rho_d ** 2 + 8.7 * w + 70.0 * w ** 2
    f = f_air / math.sqrt(e1)
    e2 = 0.0075 * f * (w * w + 0.12 * w)
    return f, bandwidth_air(f) + e2 * f / e1


def write_csv(path: Path, header: list[str], columns: list[np.ndarray], fmt: list[str], comment: str = "") -> None:
    """Write columns to a CSV with a '#' comment line."""
    path.parent.mkdir(parents=True, exist_ok=True)
    lines = [f"# {comment}"] if comment else []
    lines.append(",".join(header))
    for row in zip(*columns):
        lines.append(",".join(f % v for f, v in zip(fmt, row)))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


# ------------------------------------------------------------------------------- mobility rig (3.4-3.7)
RIG_HEADER = ["time_s", "pass", "axle_height_mm", "towbar_height_mm", "tow_force_N", "pulses"]
RIG_FORMATS = ["%.5f", "%d", "%.3f", "%s", "%.2f", "%d"]


def rig_ground(x: np.ndarray, *, level: float, slope: float, bumps: tuple) -> tuple[np.ndarray, np.ndarray]:
    """Track surface height (m) and its slope (-) at x: a line of ``slope`` plus sine bumps (amplitude m,
    wavelength m, phase rad): the small irregularities of the ground that 3.7 filters."""
    h = level + slope * x
    dh = np.full_like(x, slope)
    for a, lam, ph in bumps:
        h = h + a * np.sin(2 * np.pi * x / lam + ph)
        dh = dh + a * 2 * np.pi / lam * np.cos(2 * np.pi * x / lam + ph)
    return h, dh


def rig_channels(rng: np.random.Generator, *, geometry, slip: float, final_length: float, resistance: float,
                 snow: bool, rate: float, speed: float, ground: dict, pivot_height: float, lugs: int,
                 lug_height: float, lug_force: float, noise: float, pivot_every: int) -> dict:
    """One pass of the rig (or the bare-track run, ``snow=False``) generated forwards from known values.

    The pass covers ``geometry.measured_length`` at ``speed`` (3.4), sampled at ``rate``. Axle height = ground +
    deflected radius (+ s_sf in snow) + a lug-frequency oscillation (lugs x revolutions per second, 3.7); the
    tow-bar force is what the cart's balance on the local slope needs for ``resistance`` per wheel at the bar's
    angle (rig.motion_resistance inverted, on the local slope), plus the same oscillation; the rotation pulses
    come from the wheel's angle at ``slip`` (Eq. 3). Gaussian noise with SD = ``noise`` x Table 1's accuracy on
    every channel (the tow-bar height read every ``pivot_every`` rows, as its 0.5 Hz of Table 1 against 16 Hz)."""
    g = geometry
    n = int(round(g.measured_length / speed * rate))
    dt = 1.0 / rate
    v = g.measured_length / (n * dt)
    t = np.arange(n + 1) * dt
    x = v * t
    surf, dsurf = rig_ground(x, **ground)
    r0 = g.rolling_radius
    omega = v * (1.0 + slip) / r0 if slip < 0 else v / (r0 * (1.0 - slip))
    f_lug = lugs * omega / (2 * np.pi)
    osc = np.sin(2 * np.pi * f_lug * t + rng.uniform(0, 2 * np.pi))
    radius = g.deflected_radius_snow if snow else g.deflected_radius_bare
    axle = surf + radius + (final_length if snow else 0.0) + lug_height * osc
    pivot = np.full_like(t, pivot_height)
    phi = np.arcsin((pivot - axle - g.towbar_offset) / g.towbar_length)
    psi = np.arctan(dsurf)
    force = (g.wheels * resistance + g.axle_load * np.sin(psi)) / np.cos(phi - psi) + lug_force * osc
    acc_f = g.accuracy_force_snow if snow else g.accuracy_force_bare
    axle_m = axle + rng.normal(0.0, noise * g.accuracy_axle_height, t.size)
    pivot_m = pivot + rng.normal(0.0, noise * g.accuracy_towbar_height, t.size)
    force_m = force + rng.normal(0.0, noise * g.wheels * acc_f, t.size)
    theta0 = rng.uniform(0, 2 * np.pi / g.pulses_per_revolution)
    k = np.arange(int((omega * t[-1]) / (2 * np.pi) * g.pulses_per_revolution) + 2)
    t_pulse = (k * 2 * np.pi / g.pulses_per_revolution + theta0) / omega
    t_pulse = t_pulse + rng.normal(0.0, noise * g.accuracy_rotation_angle / omega, t_pulse.size)
    counts = np.histogram(t_pulse, bins=np.concatenate([[-dt], t]))[0]
    pivot_cells = np.where(np.arange(t.size) % pivot_every == 0, pivot_m, np.nan)
    return {"time": t, "axle_height": axle_m, "towbar_height": pivot_cells, "tow_force": force_m, "pulses": counts}


def rig_csv(path: Path, passes: list[dict], comment: str) -> Path:
    """Write rig passes (dicts from rig_channels, SI) as a rig CSV in mm and N; each pass's time runs on."""
    cols: list[list] = [[] for _ in RIG_HEADER]
    t0 = 0.0
    for p, ch in enumerate(passes, start=1):
        t = ch["time"] + t0
        t0 = t[-1] + 30.0   # the axle is lifted back to the start between passes (3.4)
        cols[0].extend(t)
        cols[1].extend([p] * t.size)
        cols[2].extend(ch["axle_height"] * 1e3)
        cols[3].extend("" if np.isnan(h) else f"{h * 1e3:.3f}" for h in ch["towbar_height"])
        cols[4].extend(ch["tow_force"])
        cols[5].extend(ch["pulses"])
    write_csv(path, RIG_HEADER, [np.asarray(c, dtype=object) for c in cols], RIG_FORMATS, comment)
    return path


RIG_CASE = {"rate": 64.0, "speed": 0.42, "lugs": 29, "lug_height": 1.5e-3, "lug_force": 40.0, "noise": 0.5,
            "pivot_every": 32, "pivot_height": -0.10,
            "ground": {"level": -0.45, "slope": 0.03, "bumps": ((1.5e-3, 0.37, 0.4), (1.0e-3, 0.9, 2.1))}}
"""The synthetic rig: 64 Hz logging (the 10 Hz cut-off needs more than 20 Hz), 0.42 m/s (3.4), 29 lugs (the lug
count that makes 3.7's 10 Hz at 0.42 m/s), a 3 % track slope with 1-1.5 mm bumps, noise SD = half Table 1's
accuracy (its +- figure read as two standard deviations)."""


def synthetic_rig_run(folder: Path, truths: list[dict], *, geometry=None, seed: int = 27, bare_coefficient: float = 0.04,
                      case: dict | None = None) -> tuple[Path, Path]:
    """Write run.csv (one pass per dict of ``truths``: slip, final_length m, motion_resistance N per wheel) and
    bare.csv (the bare-track run at ``bare_coefficient`` x wheel load, 4.3.4's 0.04) into ``folder``."""
    from .rig import rig_geometry
    g = rig_geometry(geometry)
    c = {**RIG_CASE, **(case or {})}
    rng = np.random.default_rng(seed)
    common = {k: c[k] for k in ("rate", "speed", "lugs", "lug_height", "lug_force", "noise", "pivot_every",
                                "pivot_height", "ground")}
    bare = rig_channels(rng, geometry=g, slip=0.0, final_length=0.0, resistance=bare_coefficient * g.wheel_load,
                        snow=False, **common)
    run = [rig_channels(rng, geometry=g, slip=tr["slip"], final_length=tr["final_length"],
                        resistance=tr["motion_resistance"], snow=True, **common) for tr in truths]
    folder = Path(folder)
    return (rig_csv(folder / "run.csv", run, f"synthetic rig run (seed {seed}): snowwheel.measurements.synthetic"),
            rig_csv(folder / "bare.csv", [bare], f"synthetic bare-track run (seed {seed})"))


# ------------------------------------------------------------------------------- grain photographs (3.3)
def ellipse_coverage(shape: tuple, ellipses: list[tuple], supersample: int = 4) -> np.ndarray:
    """Share of each pixel covered by the union of ellipses (row, col, a, b, angle to the column axis; px), by
    ``supersample``² sub-samples per pixel: the anti-aliased edges a camera gives."""
    H, W = shape
    cov = np.zeros(shape)
    o = (np.arange(supersample) + 0.5) / supersample - 0.5
    for (r, c, a, b, ang) in ellipses:
        r0, r1 = max(int(r - a - 2), 0), min(int(r + a + 3), H)
        c0, c1 = max(int(c - a - 2), 0), min(int(c + a + 3), W)
        rr = np.arange(r0, r1)[:, None, None, None] + o[None, None, :, None]
        cc = np.arange(c0, c1)[None, :, None, None] + o[None, None, None, :]
        dr, dc = rr - r, cc - c
        u = dc * math.cos(ang) + dr * math.sin(ang)
        v = -dc * math.sin(ang) + dr * math.cos(ang)
        inside = ((u / a) ** 2 + (v / b) ** 2 <= 1.0).mean(axis=(2, 3))
        cov[r0:r1, c0:c1] = np.minimum(cov[r0:r1, c0:c1] + inside, 1.0)   # union (overlaps are slivers)
    return cov


def grain_photo(seed: int = 5, *, px_per_mm: float = 40.0, size: tuple = (900, 1200), n_single: int = 24,
                n_pairs: int = 5, n_edge: int = 2, bar_mm: float = 5.0) -> tuple[np.ndarray, list[dict]]:
    """A synthetic grain photograph: bright ellipses on a dark plain background (3.3's lit one-layer sample), some
    in touching pairs (overlapping by 1-2 px), some cut by the image edge, and a scale bar of ``bar_mm``; grey
    levels 0.15 / 0.85 with N(0, 0.02) noise. Returns (image in [0, 1], the drawn ellipses: row, col px, semi-axes
    a >= b mm, angle rad, kind 'single' / 'pair' / 'edge')."""
    rng = np.random.default_rng(seed)
    H, W = size
    truth: list[dict] = []
    placed: list[tuple] = []

    def free(r, c, rad):
        return all(math.hypot(r - pr, c - pc) > rad + pra + 6 for pr, pc, pra in placed)

    def semi():
        a = rng.uniform(0.25, 0.75) * px_per_mm
        return a, a * rng.uniform(0.5, 0.95)

    bar = (H - 40, 60, bar_mm * px_per_mm, 8.0)
    placed.append((bar[0], bar[1] + bar[2] / 2, bar[2] / 2 + 10))
    tries = 0
    while sum(t["kind"] == "pair" for t in truth) < 2 * n_pairs and tries < 5000:
        tries += 1
        a1, b1 = semi()
        a2, b2 = semi()
        ang = rng.uniform(-math.pi, math.pi)
        r, c = rng.uniform(a1 + 10, H - 2 * a1 - 60), rng.uniform(2 * a1 + 10, W - 2 * a1 - 10)
        # second ellipse beside the first along the first's minor axis, overlapping by 0.5 px
        gap = b1 + b2 - 0.5
        r2, c2 = r + gap * math.cos(ang), c - gap * math.sin(ang)
        span = max(a1, a2) + gap
        if not (span + 5 < r < H - span - 60 and span + 5 < c < W - span - 5 and free((r + r2) / 2, (c + c2) / 2,
                                                                                      span)):
            continue
        placed.append(((r + r2) / 2, (c + c2) / 2, span))
        truth += [dict(row=r, col=c, a=a1, b=b1, angle=ang, kind="pair"),
                  dict(row=r2, col=c2, a=a2, b=b2, angle=ang, kind="pair")]
    while sum(t["kind"] == "single" for t in truth) < n_single and tries < 20000:
        tries += 1
        a, b = semi()
        r, c = rng.uniform(a + 5, H - a - 60), rng.uniform(a + 5, W - a - 5)
        if not free(r, c, a):
            continue
        placed.append((r, c, a))
        truth.append(dict(row=r, col=c, a=a, b=b, angle=rng.uniform(-math.pi, math.pi), kind="single"))
    for k in range(n_edge):
        a, b = semi()
        r = rng.uniform(2 * a, H - 2 * a - 60)
        c = 0.3 * a if k % 2 == 0 else W - 0.3 * a
        if free(r, c, a):
            placed.append((r, c, a))
            truth.append(dict(row=r, col=c, a=a, b=b, angle=rng.uniform(-math.pi, math.pi), kind="edge"))
    cov = ellipse_coverage((H, W), [(t["row"], t["col"], t["a"], t["b"], t["angle"]) for t in truth])
    br, bc, bl, bw = bar
    cov[int(br - bw / 2):int(br + bw / 2), int(bc):int(bc + bl)] = 1.0
    img = 0.15 + 0.70 * cov + rng.normal(0.0, 0.02, cov.shape)
    for t in truth:
        t["a_mm"], t["b_mm"] = t["a"] / px_per_mm, t["b"] / px_per_mm
    return np.clip(img, 0.0, 1.0), truth
