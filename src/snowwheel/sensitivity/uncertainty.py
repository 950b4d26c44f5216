"""Monte Carlo propagation of the dissertation's asymptotic standard errors to sinkage, mu_r and slip.

The fitted snow parameters are drawn independently from normal distributions with the
estimate as mean and the asymptotic standard error as standard deviation (Table 8: p_w, z_w of
both plates; Table 10: the shear pieces' a_tau, phi, b_tau, c_tau; Table 12: a_f, b_f, k_f,
n_f of the flow model; Table 11's a_mu, b_mu when the snow carries its own friction fit). The
reports give no covariances, so the draws are independent. A draw that the value objects
reject (e.g. n_f < 0, z_w beyond the test depth) is redrawn, so the distributions are normals
truncated to the valid ranges; redraws are counted. A draw for which the model finds no
equilibrium (EquilibriumError) is counted by kind and left out of the statistics.
"""
from __future__ import annotations

import dataclasses
from collections import Counter
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from .._validate import check_range
from ..errors import EquilibriumError, InputError, SnowwheelError
from ._progress import progress_bar
from .inputs import UncertainInput, apply_inputs, uncertain_inputs  # noqa: F401  (their home before)
from .oat import _case, near

OUTPUTS = ("sinkage", "mu_r", "slip")
MAX_REDRAWS = 1000


def all_passes(*, snow, tyre, load, depth, speed, passes, guess=None) -> list[tuple[float, float, float]]:
    """Default model: (sinkage m, mu_r, slip) of every pass from ``snowwheel.solve_passes``."""
    import snowwheel as sw
    res = sw.solve_passes(snow=snow, tyre=tyre, load=load, depth=depth, speed=speed, passes=passes,
                          guess=guess)
    return [(float(p.sinkage), float(p.motion_resistance_coefficient), float(p.slip)) for p in res.passes]


@dataclass
class UncertaintyResult:
    """Median and 90 % interval per pass and output, with the counts of what was left out."""

    rows: list[dict[str, Any]]
    samples: int
    successes: int
    failures: dict[str, int]
    redraws: int
    inputs: list[dict[str, Any]]
    se_scale: float
    notes: list[str] = field(default_factory=list)
    case: dict[str, Any] = field(default_factory=dict)
    draws: np.ndarray | None = field(default=None, repr=False)

    def to_dict(self) -> dict[str, Any]:
        return {"case": dict(self.case), "samples": self.samples, "successes": self.successes,
                "failures": dict(self.failures), "redraws": self.redraws, "se_scale": self.se_scale,
                "inputs": self.inputs, "notes": list(self.notes), "rows": [dict(r) for r in self.rows]}

    def to_frame(self):
        import pandas as pd
        return pd.DataFrame(self.rows, columns=["pass_number", "output", "median", "p05", "p95", "n"])

    def interval(self, pass_number: int, output: str) -> tuple[float, float, float]:
        for r in self.rows:
            if r["pass_number"] == pass_number and r["output"] == output:
                return r["p05"], r["median"], r["p95"]
        raise KeyError((pass_number, output))


def monte_carlo(snow, tyre="trelleborg-4.00-8", *, depth: float = 0.15, load: float | None = None,
                speed: float | None = None, passes: int = 6, samples: int = 2000, se_scale: float = 1.0,
                seed: int = 0, model: Callable | None = None, progress: bool = False,
                keep_draws: bool = False, tyre_scale: float = 1.0) -> UncertaintyResult:
    """Median and 5-95 % interval of sinkage, mu_r and slip per pass from the SEs (times ``se_scale``) and the
    tyre's carried-over uncertainties (Tyre.uncertainties, docs/tyres.md; times ``tyre_scale``, 0 holds it fixed)."""
    passes = int(check_range("passes", passes, 1, 50))
    samples = int(check_range("samples", samples, 1, 10_000_000))
    se_scale = check_range("se_scale", se_scale, 0.0, 10.0)
    snow, tyre, load, depth, speed, case = _case(snow, tyre, load, depth, speed, None,
                                                 {"passes": passes, "se_scale": se_scale})
    model = model or near(all_passes, snow=snow, tyre=tyre, load=load, depth=depth, speed=speed,
                          passes=passes)
    inputs = uncertain_inputs(snow)
    n_snow = len(inputs)
    tyre_scale = check_range("tyre_scale", tyre_scale, 0.0, 10.0)
    inputs += [UncertainInput(f"tyre.{k}", float(getattr(tyre, k)), float(v), tyre.sources.get(k, "docs/tyres.md"))
               for k, v in sorted(tyre.uncertainties.items())]
    rng = np.random.default_rng(seed)
    mean = np.array([u.value for u in inputs])
    sd = np.array([u.se for u in inputs]) * np.r_[np.full(n_snow, se_scale), np.full(len(inputs) - n_snow, tyre_scale)]
    results = np.full((samples, passes, len(OUTPUTS)), np.nan)
    ok = np.zeros(samples, dtype=bool)
    fails: Counter = Counter()
    redraws = 0
    with progress_bar(samples, "Monte Carlo", progress) as advance:
        for i in range(samples):
            for _ in range(MAX_REDRAWS):
                x = rng.normal(mean, sd)
                try:
                    s = apply_inputs(snow, {u.name: float(v) for u, v in zip(inputs[:n_snow], x[:n_snow])})
                    t = tyre.replace(**{u.name[5:]: float(v) for u, v in zip(inputs[n_snow:], x[n_snow:])})
                    break
                except InputError:
                    redraws += 1
            else:
                raise SnowwheelError(f"no valid parameter draw in {MAX_REDRAWS} tries; the standard errors "
                                     "leave the valid ranges almost always")
            try:
                out = model(snow=s, tyre=t, load=load, depth=depth, speed=speed, passes=passes)
            except EquilibriumError as exc:
                fails[exc.kind] += 1
            else:
                results[i] = np.asarray(out, dtype=float)[:passes]
                ok[i] = True
            advance()
    good = results[ok]
    rows = []
    for p in range(passes):
        for j, name in enumerate(OUTPUTS):
            if good.shape[0]:
                q05, q50, q95 = np.percentile(good[:, p, j], [5.0, 50.0, 95.0])
                rows.append({"pass_number": p + 1, "output": name, "median": float(q50), "p05": float(q05),
                             "p95": float(q95), "n": int(good.shape[0])})
            else:
                rows.append({"pass_number": p + 1, "output": name, "median": None, "p05": None, "p95": None,
                             "n": 0})
    notes = ["parameters drawn independently (no covariances are reported); invalid draws redrawn "
             "(normals truncated to the valid ranges)"]
    if snow.friction is None:
        notes.append("friction is the general Eq. 77-78 model, chosen without a statistical fit (4.2.3): "
                     "no standard error, held fixed")
    if len(inputs) > n_snow:
        notes.append(f"tyre values carried over by the scaling rule of docs/tyres.md drawn too ({len(inputs) - n_snow} "
                     f"inputs, sd times {tyre_scale:g}); tyre_scale=0 gives the spread without them")
    if fails:
        notes.append(f"{sum(fails.values())} of {samples} draws had no equilibrium and are left out: {dict(fails)}")
    return UncertaintyResult(rows=rows, samples=samples, successes=int(ok.sum()), failures=dict(fails),
                             redraws=redraws, inputs=[dataclasses.asdict(u) for u in inputs], se_scale=se_scale,
                             notes=notes, case=case, draws=good if keep_draws else None)
