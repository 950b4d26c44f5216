"""Compression of the snowpack along the cycloid: lengths, pressure, shear limit (Eq. 27-29, 39-44, 74-76)."""
from __future__ import annotations

import math

import numpy as np

from .._jit import kernel, leaf_kernel
from ..materials.compaction import LAST_SLOPE, LIMIT_KNOTS, RHO_ICE, STIFFENING_KNOTS
from .layout import P_DEPTH, P_DRULE, P_FIRST, P_NATURAL, P_RHOIN

_LIMIT = np.array(LIMIT_KNOTS)          # (pressure Pa, density kg/m3) rows of materials.compaction
_STIFF = np.array(STIFFENING_KNOTS)


@kernel
def tangential_pack_length(z_t, alpha):
    """Eq. 27: s_tg = z_t / cos(alpha), snowpack length from tyre to ground along the cycloid tangent, m."""
    return z_t / math.cos(alpha)


@kernel
def initial_pack_length(s_co, s_tg):
    """Eq. 29: s_coi = s_co + s_tg, m."""
    return s_co + s_tg


@kernel
def cycloid_speed(dy, dz):
    """Integrand of Eq. 28: sqrt((dy_iR/dtheta)^2 + (dz_iR/dtheta)^2), m/rad."""
    return math.sqrt(dy * dy + dz * dz)


@kernel
def compression_pressure(s_co, s_coi, p_coef, z_ratio):
    """Eq. 39: p = p_w(r_pc) * -ln(1 - s_co / (k_z1 + k_z2/r_pc)), with k_z1 + k_z2/r_pc = z_ratio s_coi, Pa."""
    if s_co <= 0.0:
        return 0.0
    return -p_coef * math.log1p(-s_co / (z_ratio * s_coi))


@leaf_kernel
def column_stiffening(z_t, prm):
    """A natural snow's bound by its compaction limit (docs/model.md "Mass in the track", M5), Pa: the pressure
    that compacts the snow kept under a point of the tread, the column of rho_in s_s (1 - d_r) kg/m2 (the
    snow the pass found, less the share pushed out sideways on virgin snow) now z_t long, to its density
    (stiffening_pressure from the density it starts at); 0 for a lab snow (prm[P_NATURAL] = 0)."""
    if prm[P_NATURAL] <= 0.0:
        return 0.0
    depth = prm[P_DEPTH]
    base = prm[P_RHOIN] * (1.0 - prm[P_DRULE]) if prm[P_FIRST] > 0.5 else prm[P_RHOIN]
    rho = base * depth / z_t if z_t > 1e-12 * depth else base * 1e12
    return stiffening_pressure(rho, base)


@leaf_kernel
def bounded_pressure(p, z_t, prm):
    """Eq. 39's (or the held) pressure p, at least column_stiffening(z_t) for a natural snow, Pa."""
    q = column_stiffening(z_t, prm)
    return q if q > p else p


@leaf_kernel
def held_pressure(p_tau, z_iR, prm, geo):
    """The pressure past theta_tau (C3: p(theta_tau) held), Pa; a natural snow at least the pressure that
    compacts the snow kept under this point of the tread (column_stiffening at z_t = z_iR + (s_s - z)): the
    snow that fails in shear is pushed out, but what stays is never denser than its compaction limit."""
    return bounded_pressure(p_tau, z_iR + (prm[P_DEPTH] - geo[5]), prm)


@leaf_kernel
def stiffening_pressure(density, kept_density):
    """materials.compaction.stiffening_pressure compiled: the pressure that compacts a natural snow whose snow
    left starts at kept_density to density (Richmond 1995's final density, continuous), Pa."""
    if density <= kept_density:
        return 0.0
    pa = 0.0
    ra = kept_density
    for j in range(_STIFF.shape[0]):
        pb = _STIFF[j, 0]
        rb = _STIFF[j, 1]
        if rb <= kept_density:
            continue
        if density <= rb:
            return pa + (pb - pa) * (density - ra) / (rb - ra)
        pa = pb
        ra = rb
    return pa + LAST_SLOPE * (density - ra)


@leaf_kernel
def compaction_limit_at(pressure, density):
    """materials.compaction.compaction_limit compiled: the densest snow a pass at maximum contact pressure
    ``pressure`` leaves of a snow of ``density``, kg/m3 (Richmond 1995, continuous; at least density, at most
    ice)."""
    rho = _LIMIT[_LIMIT.shape[0] - 1, 1]
    if pressure <= _LIMIT[0, 0]:
        rho = _LIMIT[0, 1]
    else:
        for j in range(1, _LIMIT.shape[0]):
            if pressure <= _LIMIT[j, 0]:
                pa = _LIMIT[j - 1, 0]
                ra = _LIMIT[j - 1, 1]
                rho = ra + (_LIMIT[j, 1] - ra) * (pressure - pa) / (_LIMIT[j, 0] - pa)
                break
    return min(max(rho, density), RHO_ICE)


@kernel
def pressure_y(p, alpha):
    """Eq. 40: p_y = p sin(alpha), Pa (negative = backwards on the wheel)."""
    return p * math.sin(alpha)


@kernel
def pressure_z(p, alpha):
    """Eq. 41: p_z = p cos(alpha), Pa (positive = up on the wheel)."""
    return p * math.cos(alpha)


@kernel
def pressure_normal(p, delta):
    """Eq. 42: p_n = p sin(delta), Pa."""
    return p * math.sin(delta)


@kernel
def pressure_tangential(p, delta):
    """Eq. 43: p_tg = p cos(delta), Pa."""
    return p * math.cos(delta)


@leaf_kernel
def shear_strength(p_n, table):
    """Eq. 74/75 piecewise as Table 10: rows (p_min, kind 0 = Coulomb / 1 = exponential, c1, c2), Pa."""
    p = abs(p_n)
    k = 0
    for j in range(table.shape[0]):
        if p >= table[j, 0]:
            k = j
    if table[k, 1] == 0.0:
        t = table[k, 2] + p * table[k, 3]
        return t if t > 0.0 else 0.0
    return table[k, 2] * math.exp(table[k, 3] * p)


@kernel
def shear_limit_residual(p, delta, table):
    """Eq. 44: tau_max(p_n) - |p_tg|; negative where the snow fails in shear, Pa."""
    return shear_strength(pressure_normal(p, delta), table) - abs(pressure_tangential(p, delta))


@kernel
def friction_coefficient_at(p_n, a_mu, b_mu):
    """Eq. 76: mu = a_mu exp(b_mu p_n)."""
    return a_mu * math.exp(b_mu * p_n)
