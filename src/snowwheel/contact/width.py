"""Width of the compressive surface of the tread (Eq. 45-48)."""
from __future__ import annotations

import math

from .._jit import kernel
from .friction_condition import limit_eccentric_angle, limit_slope_angle


@kernel
def friction_width(delta, mu, a_dR, b_dR):
    """Eq. 45: b_mu = -2 a_dR cos(sigma_lim), m (exactly 0 where sigma_lim = 3 pi/2)."""
    if limit_slope_angle(delta, mu) <= 0.0:
        return 0.0
    return -2.0 * a_dR * math.cos(limit_eccentric_angle(delta, mu, a_dR, b_dR))


@kernel
def friction_width_closed(sin_delta, mu, a_dR, b_dR):
    """Eq. 24, 25 and 45 in closed form, b_mu = 2 a^2 sqrt(m^2 - 1) / sqrt(a^2 (m^2 - 1) + b^2) with
    m = sin(delta) sqrt(1 + mu^2), 0 where m <= 1, m (the same as friction_width; docs/model.md Q1)."""
    m = sin_delta * math.sqrt(1.0 + mu * mu)
    if m <= 1.0:
        return 0.0
    k = m * m - 1.0
    return 2.0 * a_dR * a_dR * math.sqrt(k) / math.sqrt(a_dR * a_dR * k + b_dR * b_dR)


@kernel
def immersed_width(depth_below_surface, a_dR, b_dR):
    """b_max: width of the tread ellipse below the original snow surface at a radial depth, m (docs/model.md W2)."""
    if depth_below_surface <= 0.0:
        return 0.0
    if depth_below_surface >= b_dR:
        return 2.0 * a_dR
    u = 1.0 - depth_below_surface / b_dR
    return 2.0 * a_dR * math.sqrt(1.0 - u * u)


@kernel
def friction_width_limited(b_mu, b_max):
    """Eq. 46: b_co_mu = b_max if b_mu > b_max else b_mu, m."""
    if b_mu > b_max:
        return b_max
    return b_mu


@kernel
def width_2pi_region(theta, delta, b_2pi, b_max, a_dR):
    """Eq. 47: b_2pi_lim in the 2 pi region (theta > 2 pi or delta > pi/2), limited by depth and tyre width, m."""
    return width_2pi_limit(theta > 2.0 * math.pi or delta > 0.5 * math.pi, b_2pi, b_max, a_dR)


@kernel
def width_2pi_limit(in_region, b_2pi, b_max, a_dR):
    """Eq. 47 once the region is known: min(b_2pi, b_max, 2 a_dR) inside the 2 pi region, else 0, m."""
    if not in_region:
        return 0.0
    lim = b_2pi
    if b_max < lim:
        lim = b_max
    if 2.0 * a_dR < lim:
        lim = 2.0 * a_dR
    return lim


@kernel
def compressive_width(b_2pi, b_co_mu):
    """Eq. 48: b_co = b_2pi if b_2pi > b_co_mu else b_co_mu, m."""
    if b_2pi > b_co_mu:
        return b_2pi
    return b_co_mu
