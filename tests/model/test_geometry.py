"""Eq. 6-10, 15-16: geometry of the deflected wheel, checked against independent constructions."""
import math

import numpy as np
import pytest

from snowwheel.tyre import geometry as G
from snowwheel.tyre import tyres

TYRE = tyres["trelleborg-4.00-8"]
R_, RD = TYRE.radius, TYRE.deflected_radius


def test_lug_weighted_radius_from_mean_trailing_angle():
    # 4.3.4: theta_max = 6.583 rad on average; Eq. 7 then fixes r = r_d / cos(theta_max - 2 pi)
    assert R_ == pytest.approx(0.1946 / math.cos(6.583 - 2 * math.pi), rel=1e-12)
    assert R_ == pytest.approx(0.2037, abs=5e-5)
    # the weighted radius lies between the carcass (0.2125 - 0.012) and the lugs (0.2125): a share s_c in (0, 1)
    assert 0.2005 < R_ < 0.2125
    assert TYRE.carcass_share == pytest.approx((0.2125 - R_) / 0.012, rel=1e-12)
    assert TYRE.trailing_angle == pytest.approx(6.583, abs=1e-12)


@pytest.mark.parametrize("z", [0.01, 0.05, 0.1366, 0.19])
def test_contact_circle_passes_both_ends_level_at_trailing_end(z):
    a1 = G.leading_contact_angle(z, R_, RD)
    a2 = G.trailing_contact_angle(R_, RD)
    R = G.contact_circle_radius(z, a1, a2)
    # independent construction: entry E and trailing T on the undeformed circle, circle level (centre above) at T
    E = np.array([R_ * math.sin(a1), -R_ * math.cos(a1)])
    T = np.array([-R_ * math.sin(a2), -R_ * math.cos(a2)])
    C = T + np.array([0.0, R])
    assert np.hypot(*(E - C)) == pytest.approx(R, rel=1e-12)
    assert T[1] == pytest.approx(-RD, rel=1e-12)
    assert E[1] - T[1] == pytest.approx(z, rel=1e-12)
    # l_rR is the distance from the axle to that centre
    l = G.contact_centre_distance(R, R_, a1, a2)
    assert l == pytest.approx(np.hypot(*C), rel=1e-10)


def _contact(z):
    """Eq. 6-9 constants at sinkage z: (R, l, theta_e, theta_max, bisector angle)."""
    a1 = G.leading_contact_angle(z, R_, RD)
    a2 = G.trailing_contact_angle(R_, RD)
    R = G.contact_circle_radius(z, a1, a2)
    l = G.contact_centre_distance(R, R_, a1, a2)
    return R, l, 2 * math.pi - a1, 2 * math.pi + a2, 2 * math.pi + 0.5 * (a2 - a1)


def test_deformed_radius_ends_and_inside():
    z = 0.13
    R, l, te, tm, tb = _contact(z)
    eps = 1e-9
    assert G.deformed_radius(te + eps, te, tm, tb, R_, R, l) == pytest.approx(R_, abs=1e-8)
    assert G.deformed_radius(tm - eps, te, tm, tb, R_, R, l) == pytest.approx(R_, abs=1e-8)
    inside = [G.deformed_radius(t, te, tm, tb, R_, R, l) for t in np.linspace(te + 0.01, tm - 0.01, 50)]
    assert max(inside) < R_
    # the lowest point of the deformed wheel is the trailing end, r_d below the axle (Eq. 12: z_iR >= 0)
    heights = [RD - G.deformed_radius(t, te, tm, tb, R_, R, l) * math.cos(t) for t in np.linspace(te, tm, 400)]
    assert min(heights) >= -1e-12
    assert heights[0] == pytest.approx(z, abs=1e-12)


def test_deformed_radius_derivative_matches_finite_difference():
    R, l, te, tm, tb = _contact(0.1)
    h = 1e-6
    for t in np.linspace(te + 0.05, tm - 0.05, 9):
        fd = (G.deformed_radius(t + h, te, tm, tb, R_, R, l) - G.deformed_radius(t - h, te, tm, tb, R_, R, l)) / (2 * h)
        assert G.deformed_radius_derivative(t, te, tm, tb, R_, R, l) == pytest.approx(fd, abs=1e-8)


def test_ellipse_axes_eq15_16():
    assert G.deformed_a_axis(0.06, 0.37, 0.01) == pytest.approx(0.0637)
    assert G.deformed_b_axis(0.035, 0.75, 0.01) == pytest.approx(0.0275)
    assert G.wheel_deformation(0.2, 0.19) == pytest.approx(0.01)


def test_the_deformed_b_axis_stops_at_zero():
    """Eq. 16 past b / p_db (docs/tyres.md): the 600/55-26.5 (b = 121.6 mm, p_db 0.75) deflected by d_R = 177 mm
    deep in M1 gives b - p_db d_R = -11.2 mm; the section is flat there (0), not an ellipse of b = 11 mm that
    widens its contact again as the wheel deflects further."""
    assert G.deformed_b_axis(0.12158, 0.75, 0.177) == 0.0
    assert G.deformed_b_axis(0.12158, 0.75, 0.162) == pytest.approx(0.12158 - 0.75 * 0.162, abs=1e-12)
