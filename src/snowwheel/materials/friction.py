"""Rubber-snow interface friction (Ala-Ilomaki 2000, 4.2.3, Eq. 76-78, Table 11)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validate import check_range

# Eq. 77-78 parameters, 4.2.3 p. 59. P_MU2 is printed +1e-5 but b_mu must be negative ("the rate of
# the friction coefficient decline"; Table 11 all negative; M6's assumed -9.0e-7): docs/model.md F1.
P_MU1 = -0.234          # 1/(%wgt)
P_MU2 = -1.0e-5         # 1/Pa
P_MU3 = -5.0e-4         # m3/(kg %wgt)


def friction_coefficient(p_n, a_mu, b_mu):
    """Eq. 76: mu = a_mu exp(b_mu p_n)."""
    return a_mu * np.exp(b_mu * np.asarray(p_n))


def friction_a_mu(water_content: float) -> float:
    """Eq. 77: a_mu = exp(p_mu1 w), w in %wgt (here given as mass fraction)."""
    return math.exp(P_MU1 * 100.0 * water_content)


def friction_b_mu(water_content: float, density: float) -> float:
    """Eq. 78: b_mu = p_mu2 exp(p_mu3 rho w), 1/Pa, w in %wgt (given as mass fraction)."""
    return P_MU2 * math.exp(P_MU3 * density * 100.0 * water_content)


def friction_a_mu_slope(water_content: float) -> float:
    """Eq. 77 differentiated: d a_mu / d w = a_mu p_mu1 100, per unit mass fraction (the estimate's spread)."""
    return friction_a_mu(water_content) * P_MU1 * 100.0


def friction_b_mu_slope(water_content: float, density: float) -> float:
    """Eq. 78 differentiated at fixed density: d b_mu / d w = b_mu p_mu3 rho 100, 1/Pa per unit mass fraction."""
    return friction_b_mu(water_content, density) * P_MU3 * density * 100.0


@dataclass(frozen=True, kw_only=True)
class ExponentialFriction:
    """Friction coefficient declining exponentially with normal pressure, Eq. 76."""

    a_mu: float
    """Friction coefficient at zero normal pressure mu_p0, -."""
    b_mu: float
    """Rate of decline with pressure, 1/Pa (negative or zero)."""
    a_mu_se: float | None = None
    """Standard error of a_mu, -."""
    b_mu_se: float | None = None
    """Standard error of b_mu, 1/Pa."""

    def __post_init__(self):
        check_range("a_mu", self.a_mu, 0.0, 2.0, lo_open=True)
        check_range("b_mu", self.b_mu, -1e-3, 0.0, unit="1/Pa")

    def mu(self, p_n):
        """Eq. 76."""
        return friction_coefficient(p_n, self.a_mu, self.b_mu)

    def kernel_params(self) -> tuple[float, float]:
        return self.a_mu, self.b_mu

    @classmethod
    def general(cls, *, water_content: float, density: float) -> "ExponentialFriction":
        """Eq. 77-78, the general model in free water content and density."""
        return cls(a_mu=friction_a_mu(water_content), b_mu=friction_b_mu(water_content, density))


@dataclass(frozen=True, kw_only=True)
class ConstantFriction:
    """A pressure-independent friction coefficient (Eq. 76 with b_mu = 0)."""

    mu0: float
    """Friction coefficient, -."""

    def __post_init__(self):
        check_range("mu0", self.mu0, 0.0, 2.0, lo_open=True)

    def mu(self, p_n):
        """Eq. 76 with b_mu = 0."""
        return friction_coefficient(p_n, self.mu0, 0.0)

    def kernel_params(self) -> tuple[float, float]:
        return self.mu0, 0.0
