"""Physical bounds on a driven wheel's traction in snow (docs/traction.md "Traction bounds").

Two bounds act on a driven wheel after the force kernel (and the ground term) have given its drawbar pull and
axle torque at a slip, on the compiled path of a machine (traction.compiled.machine_at_slip) and on the Python
path (traction.driven) alike:

* **Mohr-Coulomb on the area in contact**: the tangential force the snow and ground take, the gross traction
  H = M / r_0, is at most |H| <= c A + W tan(phi_max): c the snow's strength at zero normal pressure (Table 10,
  Eq. 74/75 at p_n = 0: what the bonded snow's shear tests show, never more), A = b r (theta_max - theta_e)
  the tread's contact area in the snow (b = 2 a), W the wheel load (F_z + G: the normal load the contact
  carries), phi_max = 32 degrees the largest angle of internal friction of trafficked snow that Diamond &
  Bader (1955, SIPRE TR 35 pt 1) measured from vehicles' drawbar pull.
* **Drawbar-pull coefficient**: DP / W <= tan(phi_max) = 0.625, the same measurement read as the drawbar
  coefficient of a cohesionless Coulomb snow (traction/data/bounds.toml).

What the bound removes from H is removed from the drawbar pull and from the axle torque (H r_0) alike: the
tread's thrust saturates, the motion resistance (H - DP) is unchanged. Braking (H < 0) is bounded by the
first bound only: a braked wheel's resistance adds to what holds it.
"""
from __future__ import annotations

import math
import tomllib
from pathlib import Path

from .._jit import leaf_kernel
from ..forces.compression import shear_strength

_DATA = Path(__file__).with_name("data") / "bounds.toml"
_d = tomllib.loads(_DATA.read_text())["trafficked_snow"]

FRICTION_ANGLE_MAX = math.radians(float(_d["friction_angle_max"]))
"""phi_max, rad: Diamond & Bader 1955 (SIPRE TR 35 pt 1), the largest of 26-32 degrees."""
TAN_PHI_MAX = math.tan(FRICTION_ANGLE_MAX)
DRAWBAR_COEFFICIENT_MAX = TAN_PHI_MAX
"""DP / W at most, -: tan(phi_max) = 0.6249."""

BOUND_SOURCE = ("Diamond & Bader 1955, SIPRE Technical Report 35 part 1: trafficked snow Coulomb-cohesionless, "
                "phi 26-32 deg; cohesion from the snow's Table 10 strength at zero normal pressure on the contact area")

NONE = 0
MOHR_COULOMB = 1
DRAWBAR_COEFFICIENT = 2
BOUND_NAMES = ("none", "mohr-coulomb", "drawbar-coefficient")
"""The JSON names of the bound that acts (``traction_bound``)."""


@leaf_kernel
def contact_area(theta_e, theta_max, r, a):
    """A = b r (theta_max - theta_e) with b = 2 a: the tread's contact area in the snow, m^2 (0 if none)."""
    arc = theta_max - theta_e
    if not arc > 0.0:
        return 0.0
    return 2.0 * a * r * arc


@leaf_kernel
def bounded_wheel(pull, torque, r0, load, area, table):
    """(DP, M, bound code): the wheel's drawbar pull and axle torque within the Mohr-Coulomb bound on the contact
    |M / r_0| <= c A + W tan(phi_max) (c = Eq. 74/75 at p_n = 0) and the drawbar coefficient DP <= tan(phi_max) W
    (Diamond & Bader 1955); code NONE, MOHR_COULOMB or DRAWBAR_COEFFICIENT, the last that acts."""
    code = NONE
    h = torque / r0
    cap = shear_strength(0.0, table) * area + load * TAN_PHI_MAX
    excess = 0.0
    if h > cap:
        excess = h - cap
        code = MOHR_COULOMB
    elif h < -cap:
        excess = h + cap
        code = MOHR_COULOMB
    p = pull - excess
    top = DRAWBAR_COEFFICIENT_MAX * load
    if p > top:
        excess += p - top
        p = top
        code = DRAWBAR_COEFFICIENT
    return p, torque - excess * r0, code
