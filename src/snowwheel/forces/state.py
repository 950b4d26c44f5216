"""Geometry and kinematics of the tyre surface at one angle of the contact (Eq. 6-9, 11-14).

contact_geometry gives Eq. 6-9 for one entry angle (the geo vector, N_GEO values of forces.layout);
local_state gives r_R and dr_R/dtheta (Eq. 9), the rates of the deforming cycloid (Eq. 11-12), its direction
alpha (Eq. 13), the tangent angle beta and delta (Eq. 14) and z_iR with inverse trigonometric calls (the
reference of bench.py and passes.profile); fast_state gives the same quantities in sine-cosine form
(docs/model.md Q1) for the force kernel's inner loops, and delta_at delta from it. TWO_PI and HALF_PI, the
angles that the modules above compare with, are defined here. Nothing here depends on the snow.
"""
from __future__ import annotations

import math

from .._jit import kernel, leaf_kernel
from ..kinematics.cycloid import (advance_per_radian, deforming_cycloid_rates, pressure_direction,
                                  pressure_tangent_angle, tangent_angle)
from ..tyre.geometry import (contact_centre_distance, contact_circle_radius, deformed_radius,
                             deformed_radius_derivative, trailing_contact_angle)
from .compression import cycloid_speed
from .layout import P_R, P_R0, P_RD

TWO_PI = 2.0 * math.pi
HALF_PI = 0.5 * math.pi


@leaf_kernel
def contact_geometry(theta_e, prm, geo):
    """Eq. 6-9 for one entry angle: geo = (theta_e, theta_max, theta_b, R, l, z, alpha1, alpha2, sin theta_b,
    cos theta_b) (N_GEO values); False if no contact."""
    r = prm[P_R]
    r_d = prm[P_RD]
    a2 = trailing_contact_angle(r, r_d)
    a1 = TWO_PI - theta_e
    z = r_d - r * math.cos(a1)
    geo[0] = theta_e
    geo[1] = TWO_PI + a2
    geo[5] = z
    geo[6] = a1
    geo[7] = a2
    if a1 <= a2 + 1e-12 or z <= 0.0:
        geo[2] = TWO_PI
        geo[3] = r
        geo[4] = 0.0
        geo[8] = 0.0
        geo[9] = 1.0
        return False
    R = contact_circle_radius(z, a1, a2)
    geo[2] = TWO_PI + 0.5 * (a2 - a1)
    geo[3] = R
    geo[4] = contact_centre_distance(R, r, a1, a2)
    geo[8] = math.sin(geo[2])
    geo[9] = math.cos(geo[2])
    return True


@kernel
def local_state(theta, slip, prm, geo):
    """Geometry and kinematics at theta: (r_R, dr_R, dy, dz, alpha, beta, delta, z_iR)."""
    r = prm[P_R]
    r_R = deformed_radius(theta, geo[0], geo[1], geo[2], r, geo[3], geo[4])
    dr = deformed_radius_derivative(theta, geo[0], geo[1], geo[2], r, geo[3], geo[4])
    dy, dz = deforming_cycloid_rates(theta, prm[P_R0], slip, r_R, dr)
    alpha = pressure_direction(dy, dz)
    beta = tangent_angle(theta, r_R, dr)
    delta = pressure_tangent_angle(alpha, beta)
    z_iR = prm[P_RD] - r_R * math.cos(theta)
    return r_R, dr, dy, dz, alpha, beta, delta, z_iR


@leaf_kernel
def fast_state(theta, slip, prm, geo):
    """Eq. 9, 11-14 at theta in sine-cosine form (docs/model.md Q1): (r_R, ds/dtheta, cos alpha, sin alpha,
    cos beta, sin beta, sin delta, cos delta, z_iR, sin theta, cos theta).

    The quantities of local_state without an inverse trigonometric call: cos(atan(x)) = 1/sqrt(1 + x^2) and
    the angle-sum rules; sin(theta - theta_b) from the stored sine and cosine of theta_b.
    """
    st = math.sin(theta)
    ct = math.cos(theta)
    r_R = prm[P_R]
    dr = 0.0
    # on the contact circle (Eq. 9), its ends included: there every quantity is the one-sided limit from
    # inside the contact (the deformed surface the snow meets), not the undeformed rim's (docs/model.md E1)
    if geo[0] <= theta <= geo[1]:
        sdl = st * geo[9] - ct * geo[8]
        cdl = ct * geo[9] + st * geo[8]
        ll = geo[4]
        q = math.sqrt(geo[3] * geo[3] - ll * ll * sdl * sdl)
        r_R = -ll * cdl + q
        dr = ll * sdl - ll * ll * sdl * cdl / q
    ty = -dr * st - r_R * ct  # the wheel surface's tangent (beta)
    tz = -dr * ct + r_R * st
    dy = advance_per_radian(prm[P_R0], slip) + ty  # Eq. 11-12 rates (alpha, Eq. 13)
    dz = tz
    spd = cycloid_speed(dy, dz)
    if dz == 0.0:
        ca = 0.0
        sa = 1.0
    else:
        ca = abs(dz) / spd
        sa = dy / spd if dz > 0.0 else -dy / spd
    if ty == 0.0:
        cb = 0.0
        sb = 1.0
    else:
        h = math.sqrt(ty * ty + tz * tz)
        cb = abs(ty) / h
        sb = abs(tz) / h
    # Eq. 14: delta = pi/2 - alpha - beta
    sd = ca * cb - sa * sb
    cd = sa * cb + ca * sb
    return r_R, spd, ca, sa, cb, sb, sd, cd, prm[P_RD] - r_R * ct, st, ct


@leaf_kernel
def delta_at(theta, slip, prm, geo):
    """delta (Eq. 14) at theta, rad, in (-pi/2, pi)."""
    st = fast_state(theta, slip, prm, geo)
    return math.atan2(st[6], st[7])
