"""Snow outside compression: flow resistance and shear in the flow region (Eq. 49-54)."""
from __future__ import annotations

from .._jit import kernel


@kernel
def flow_resistance_force(p_f, area):
    """Eq. 49: F_f = -p_f A_f, N (backwards)."""
    return -p_f * area


@kernel
def flow_shear_force_y(s_c, c_ftau, r_f, a, integral_tau_cos_beta):
    """Eq. 52: F_tau_y = 2 s_c c_ftau r_f a int tau_f cos(beta) dtheta, N."""
    return 2.0 * s_c * c_ftau * r_f * a * integral_tau_cos_beta


@kernel
def flow_shear_force_z(s_c, c_ftau, r_f, a, integral_tau_sin_beta):
    """Eq. 53: F_tau_z = 2 s_c c_ftau r_f a int tau_f sin(beta) dtheta, N."""
    return 2.0 * s_c * c_ftau * r_f * a * integral_tau_sin_beta


@kernel
def flow_shear_torque(s_c, c_ftau, r_f, a, integral_tau):
    """Eq. 54: T_tau = -2 s_c c_ftau r_f^2 a int tau_f dtheta, N m (braking)."""
    return -2.0 * s_c * c_ftau * r_f * r_f * a * integral_tau


@kernel
def flow_torque(p_f, area, lever):
    """T_f of Eq. 57: -F_f times the distance of the centre of the flow plane below the axle, N m (driving)."""
    return -flow_resistance_force(p_f, area) * lever
