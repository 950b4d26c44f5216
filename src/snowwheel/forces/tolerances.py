"""Tolerances and the small fixed rules that several modules of the force kernel share.

No equation of its own: ANGLE_TOL stops the bracket of theta_cs (Eq. 26) and keeps the scans just inside the
contact circle (its ends are kinks of r_R, Eq. 9); KINK_TOL places the breakpoints of the quadrature of
Eq. 55-57 / 62-64 (the delta = pi/2 crossings, theta_tau of Eq. 44, the flow sector's jumps); RX, RW are the
4-point rule for arc lengths (Eq. 28) inside one node interval while roots are refined, DX, DW, DQ the 8-point
rule for locating theta_tau and for the flow sector's integrals (Eq. 52-54). A constant one module uses alone
stays in that module.
"""
from __future__ import annotations

import numpy as np

from .quadrature import Rule

ANGLE_TOL = 1e-13  # rad, bracket width at which theta_cs stops (it is reported)
KINK_TOL = 1e-9    # rad, for breakpoints of the quadrature: a kink misplaced by 1e-9 rad costs ~1e-18
# 4-point rule for arc lengths inside one node interval while refining roots (the speed is smooth there)
_RX, _RW = np.polynomial.legendre.leggauss(4)
RX = _RX.astype(np.float64)
RW = _RW.astype(np.float64)
# 8-point rule (nodes, weights, cumulative matrix) for locating theta_tau: only the sign of Eq. 44 and s_co at
# the bracket are needed there, and the arc-length integrand is smooth
_DRULE = Rule(8)
DX = _DRULE.x
DW = _DRULE.w
DQ = _DRULE.q
