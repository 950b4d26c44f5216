"""Fixed Gauss-Legendre rules and the spectral integration matrix used by the force kernel."""
from __future__ import annotations

import numpy as np
from numpy.polynomial import legendre as L


def gauss_legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights of the n-point Gauss-Legendre rule on [-1, 1]."""
    x, w = L.leggauss(n)
    return x.astype(np.float64), w.astype(np.float64)


def cumulative_matrix(n: int) -> np.ndarray:
    """Q with (Q f)_k = int_{-1}^{x_k} p(x) dx, p the interpolant of f at the n Gauss nodes x_k."""
    x, _ = L.leggauss(n)
    V = np.stack([L.legval(x, np.eye(n)[m]) for m in range(n)], axis=1)  # V[k, m] = P_m(x_k)
    Vi = np.zeros((n, n))
    for m in range(n):
        c = np.zeros(n + 1)
        c[m] = 1.0
        ci = L.legint(c, lbnd=-1.0)
        Vi[:, m] = L.legval(x, ci)
    return (Vi @ np.linalg.inv(V)).astype(np.float64)


class Rule:
    """An n-point rule: nodes x, weights w, cumulative matrix q (all on [-1, 1])."""

    def __init__(self, n: int):
        self.n = n
        self.x, self.w = gauss_legendre(n)
        self.q = cumulative_matrix(n)


DEFAULT_ORDER = 24
"""Points per segment on later passes (constant width b_coc; the compacted snow's pressure log nears its
singularity there: tests/model/test_solver.py sizes it)."""
FIRST_PASS_ORDER = 12
"""Points per segment on the first pass (Eq. 45-48 widths; converges faster: the same study, 1e-9 W)."""
