"""Motion resistance against independent numbers where the dissertation prints no mu_r value (its Figures 15-16
are plots): a quadrature of Eq. 55-57 at the solved contact state, and the trends that 4.3.4 states."""
import pytest

import snowwheel as sw
from snowwheel.bench import adaptive_reference
from snowwheel.forces.flow_region import flow_resistance_force
from snowwheel.solver.pack import pack_parameters

SNOWS = ("M1", "M2", "M3", "M4", "M5", "M6")


@pytest.fixture(scope="module")
def matrix():
    return {name: sw.solve_passes(snow=name, depth=0.15, passes=6) for name in SNOWS}


@pytest.mark.parametrize("name", ["M1", "M3", "M6"])
def test_first_pass_mu_r_is_the_quadrature_of_eq_55_57(name):
    """mu_r = -F_y / W, F_y = F_yc + F_f + F_tau_y + F_r0 at the pass's entry angle and slip. F_yc and F_zc by
    adaptive quadrature (scipy.integrate.quad, nested for s_co, Eq. 28) of Eq. 55-56 built from the
    equation-by-equation functions (bench.adaptive_reference), not the kernel's fixed Gauss-Legendre rules on
    the sine-cosine forms; F_f by Eq. 49 with p_f of Eq. 79 from the snow's Table 12 law; F_r0 = -0.04 W
    (4.3.4: the bare track's measured 0.04). The flow shear F_tau_y is the kernel's (Eq. 52): 4.3.4's flow
    shares show the compression carries 97 % of the snow-induced resistance in M1 and M3, 33 % in M6."""
    res = sw.solve_passes(snow=name, depth=0.15, passes=1)
    p = res.passes[0]
    prm, table = pack_parameters(snow=res.snow, tyre=res.tyre, load=res.load, speed=res.speed, depth=0.15,
                                 carried_compression=0.0, first_pass=True)
    fz_c, fy_c, _ = adaptive_reference(prm, table, p.entry_angle, p.slip, p.compression_start_angle,
                                       p.shear_limit_angle)
    c = p.components
    p_f = res.snow.flow_pressure(res.speed)
    assert c["flow_pressure_Pa"] == pytest.approx(p_f, rel=1e-12)
    f_f = flow_resistance_force(p_f, c["flow_area_m2"])
    assert c["flow_Fy_N"] == pytest.approx(f_f, rel=1e-12)
    f_r0 = -0.04 * res.load
    assert c["internal_Fy_N"] == pytest.approx(f_r0, rel=1e-12)
    mu = -(fy_c + f_f + c["flow_shear_Fy_N"] + f_r0) / res.load
    # the kernel's rules agree with the quadrature to 1e-6 relative (docs/model.md, Quadrature)
    assert p.motion_resistance_coefficient == pytest.approx(mu, rel=1e-5)
    # the vertical balance of the same quadrature: F_zc + F_tau_z = W to the solver's rtol
    assert fz_c + c["flow_shear_Fz_N"] == pytest.approx(res.load, rel=1e-5)


def test_the_first_pass_resists_most_and_later_passes_decline(matrix):
    """4.3.4, Figure 15: "The motion resistance on the first pass was clearly higher than on following passes,
    the resistance on passes 2 to 6 declined gradually towards an asymptote", for every snow M1-M6 at 0.15 m;
    and it is never below the bare track's 0.04."""
    for name, res in matrix.items():
        mu = [p.motion_resistance_coefficient for p in res.passes]
        assert len(mu) == 6, name
        assert mu[0] > 1.5 * mu[1], (name, mu)           # clearly higher: by half again at least
        assert all(b <= a + 1e-9 for a, b in zip(mu[1:], mu[2:])), (name, mu)   # passes 2-6 do not rise
        assert min(mu) >= 0.04
        # towards an asymptote: the last step is smaller than the first step after pass 2
        assert mu[4] - mu[5] <= mu[1] - mu[2] + 1e-9, (name, mu)


def test_thin_m1_reaches_its_asymptote_early_and_stays_below_the_deeper_snow():
    """4.3.4, Figure 16 (M1 at 0.05, 0.10 and 0.15 m): "The asymptote value in snow depths 0.05 and 0.10 m was
    also achieved earlier", the resistance in 0.15 m "consistently higher" after pass 1, and "motion resistance
    was not directly proportional to snow depth".

    Known gap, labelled (docs/validation.md, gap 2): 4.3.4 says the late passes in 0.05 and 0.10 m resist by
    the tyre alone (0.04); here the thin fully compressed layer left in the ground regime gives 0.072-0.073."""
    mu = {d: [p.motion_resistance_coefficient for p in sw.solve_passes(snow="M1", depth=d, passes=6).passes]
          for d in (0.05, 0.10, 0.15)}
    # the asymptote: reached by pass 2 in 0.05 m and by pass 4 in 0.10 m, still falling on pass 6 in 0.15 m
    assert max(mu[0.05][1:]) - min(mu[0.05][1:]) < 1e-3
    assert max(mu[0.10][3:]) - min(mu[0.10][3:]) < 3e-3
    assert mu[0.15][4] - mu[0.15][5] > 5e-3
    # 0.15 m resists more than 0.05 and 0.10 m on every later pass
    assert all(c > max(a, b) for a, b, c in zip(mu[0.05][1:], mu[0.10][1:], mu[0.15][1:]))
    # not proportional: three times the snow does not give three times the snow-induced first-pass resistance
    ratio = (mu[0.15][0] - 0.04) / (mu[0.05][0] - 0.04)
    assert not ratio == pytest.approx(3.0, rel=0.2), ratio
    # the gap, pinned: the ground regime's late passes at 0.072-0.074 instead of 0.04
    assert mu[0.05][1:] == pytest.approx([0.073] * 5, abs=1.5e-3)
    assert mu[0.10][4:] == pytest.approx([0.072] * 2, abs=1.5e-3)
