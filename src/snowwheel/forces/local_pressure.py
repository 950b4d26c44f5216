"""The pressure and the stresses on the tread at one angle: Eq. 27, 29, 39 for the pressure, Eq. 40-44 and 74/75
for its components and the shear limit, the driven wheel's tread shear (Eq. 73) and lug hold.

pressure_from_state and pressure_at take local_state's angles (the reference), pressure_fast and
pressure_fast_at fast_state's sines and cosines (the kernel); shear_residual_fast is Eq. 44's residual,
bounded_components Eq. 40-43 with the Mohr-Coulomb bound of Eq. 74/75, tread_shear_ratio and held_ratio the
tangential stress of docs/traction.md's "Tread shear" and "Lug hold". They are a module of their own, not
part of forces.state, because they need the snow (the pressure law in prm, the shear strength table) where
forces.state is the tyre's geometry and motion alone, and both forces.breakpoints (the theta_tau scan) and
forces.switches and forces.resultants (the integrands) evaluate them.
"""
from __future__ import annotations

import math

from .._jit import kernel, leaf_kernel
from .compression import compression_pressure, initial_pack_length, shear_strength, tangential_pack_length
from .layered import is_layered, layered_pressure
from .layout import P_DEPTH, P_PW, P_ZR
from .state import HALF_PI, fast_state, local_state

COS_HALF_PI = math.cos(HALF_PI)  # 6.1e-17


@kernel
def pressure_from_state(alpha, z_iR, s_co, prm, geo):
    """Eq. 27, 29, 39 for a local state (alpha, z_iR) and compressed length s_co, Pa."""
    z_t = z_iR + (prm[P_DEPTH] - geo[5])
    if z_t < 0.0:
        z_t = 0.0
    s_tg = tangential_pack_length(z_t, alpha)
    s_coi = initial_pack_length(s_co, s_tg)
    if is_layered(prm):
        return layered_pressure(s_co, s_coi, prm)
    return compression_pressure(s_co, s_coi, prm[P_PW], prm[P_ZR])


@leaf_kernel
def pressure_fast(cos_alpha, z_iR, s_co, prm, geo):
    """Eq. 27, 29, 39 with cos(alpha) known (fast_state), Pa."""
    z_t = z_iR + (prm[P_DEPTH] - geo[5])
    if z_t < 0.0:
        z_t = 0.0
    # alpha = pi/2 (level trailing end, dz_iR = 0) has cos(alpha) = COS_HALF_PI in floating point, as in Eq. 27
    s_coi = initial_pack_length(s_co, z_t / max(cos_alpha, COS_HALF_PI))
    if is_layered(prm):
        return layered_pressure(s_co, s_coi, prm)
    return compression_pressure(s_co, s_coi, prm[P_PW], prm[P_ZR])


@leaf_kernel
def shear_residual_fast(p, sin_delta, cos_delta, table):
    """Eq. 44 from sin and cos of delta: tau_max(p sin delta) - |p cos delta|, Pa."""
    return shear_strength(p * sin_delta, table) - abs(p * cos_delta)


@leaf_kernel
def bounded_components(p, sin_delta, cos_delta, cos_beta, sin_beta, table, limit):
    """Eq. 40-43 with Eq. 74/75 as a Mohr-Coulomb bound: (p_z, p_y) of the pressure p on the tread with its
    tangential part p cos(delta) limited to tau_max(p sin(delta)) where ``limit`` (docs/traction.md,
    "Traction limit"), Pa.

    The pressure in the direction alpha is p sin(delta) along the surface normal (-sin beta, cos beta) plus
    p cos(delta) along the forward-up tangent (cos beta, sin beta); unbounded this is (p cos alpha, p sin alpha).
    """
    p_n = p * sin_delta
    p_t = p * cos_delta
    if limit:
        tau = shear_strength(p_n, table)
        if p_t > tau:
            p_t = tau
        elif p_t < -tau:
            p_t = -tau
    return p_n * cos_beta + p_t * sin_beta, p_t * cos_beta - p_n * sin_beta


@leaf_kernel
def tread_shear_ratio(j, model, k, k_r):
    """tau / tau_max at shear displacement j (signed: the shear opposes the tread's sliding, docs/traction.md
    "Tread shear"): model 1 Janosi-Hanamoto 1 - exp(-|j|/K); model 2 Oida's Eq. 73 with K_w = k and K_r, -."""
    a = abs(j)
    if model < 1.5:
        f = 1.0 - math.exp(-a / k)
    else:
        sq = math.sqrt(1.0 - k_r)
        b = 1.0 + (sq - 1.0) / k_r
        c = sq / (sq * (1.0 - 2.0 / k_r) + 2.0 / k_r - 2.0)
        x = b ** (a / k)
        f = k_r * (1.0 - c * x) * (1.0 - x)
    return f if j >= 0.0 else -f


@leaf_kernel
def held_ratio(sin_delta0, st):
    """Lug hold (docs/traction.md): the tangential stress over p for a normal stress p sin(delta_0) of the
    compaction at zero slip and the stress ratio cot(delta) of the slipping cycloid (fast_state ``st``):
    sin(delta_0) cos(delta) / sin(delta), capped at 10^6 where delta reaches 0."""
    sd = st[6]
    cd = st[7]
    big = 1e6 * sin_delta0
    if sd * big <= abs(cd * sin_delta0):
        return big if cd > 0.0 else -big
    return sin_delta0 * cd / sd


@leaf_kernel
def pressure_fast_at(theta, s_co, slip, prm, geo):
    """Eq. 27, 29, 39 at theta for compressed length s_co: (p, sin delta, cos delta)."""
    st = fast_state(theta, slip, prm, geo)
    return pressure_fast(st[2], st[8], s_co, prm, geo), st[6], st[7]


@kernel
def pressure_at(theta, s_co, slip, prm, geo):
    """Eq. 27, 29, 39 at theta for compressed length s_co: (p, delta, alpha)."""
    st = local_state(theta, slip, prm, geo)
    return pressure_from_state(st[4], st[7], s_co, prm, geo), st[6], st[4]
