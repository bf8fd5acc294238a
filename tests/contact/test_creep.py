"""Tier C checks of railmj.contact against the reference formulas and tables.

Each tolerance says where it comes from: the number of figures a reference value is
quoted to, or the leading term of a series expansion of the law being tested.
"""

from __future__ import annotations

import numpy as np
import pytest

from railmj.contact import (
    CREEP_LAWS,
    G_STEEL,
    JohnsonVermeulen,
    LinearCreep,
    Polach,
    contact_angle_parameter,
    flange_force,
    gravitational_stiffness,
    hertz_coefficients,
    hertz_ellipse,
    kalker_coefficients,
    kalker_creep_coefficients,
    kinematic_wavelength,
    make_creep_law,
    rcf_damage,
    seed_creep_coefficients,
    tgamma,
    usfd_wear_rate,
)
from railmj.core.errors import ConfigError, ParameterError

# Seed two-axle model (vehicles.md section C)
N_SEED = 7.971e4  # N
R0_SEED = 0.45  # m
LWY = 0.7  # m

# Kalker table columns exactly as printed in wheel-rail.md (a/b = 0.1..1.0, b/a = 0.9..0.1)
# fmt: off
C11_TABLE = [3.618, 3.658, 3.712, 3.788, 3.862, 3.958, 4.042, 4.138, 4.232, 4.336,
             4.436, 4.572, 4.748, 4.984, 5.302, 5.77, 6.54, 7.988, 11.94]
C33_TABLE = [8.964, 4.548, 3.112, 2.41, 1.988, 1.716, 1.52, 1.38, 1.27, 1.184,
             1.10, 1.023, 0.9424, 0.8638, 0.7852, 0.7074, 0.6284, 0.549, 0.4664]
# fmt: on
A_OVER_B_NODES = [0.1 * k for k in range(1, 11)] + [1.0 / (0.1 * k) for k in range(9, 0, -1)]


@pytest.fixture
def seed_linear() -> LinearCreep:
    return LinearCreep.from_seed(N_SEED, R0_SEED)


@pytest.fixture
def polach_circle() -> Polach:
    # A 6 mm x 4 mm patch: realistic size, a != b so C11 != C22 matters.
    return Polach(6e-3, 4e-3, mu=0.4)


# ---------------------------------------------------------------------------------------
# Creep coefficients
# ---------------------------------------------------------------------------------------


def test_seed_coefficients_match_quoted_values():
    f11, f22, f23 = seed_creep_coefficients(N_SEED, R0_SEED)
    # Quoted to 4 significant figures, so they are exact to half a unit in the 4th figure.
    np.testing.assert_allclose(f11, 1.291e7, rtol=0, atol=0.0005e7, err_msg="f11 [N]")
    np.testing.assert_allclose(f22, 1.119e7, rtol=0, atol=0.0005e7, err_msg="f22 [N]")
    np.testing.assert_allclose(f23, 2.835e4, rtol=0, atol=0.0005e4, err_msg="f23 [N m]")


def test_seed_patch_is_the_hertz_circle():
    # The seed's ab is Hertz for A = B = 1/(2 r0); same formula, so agreement to rounding.
    a, b = hertz_ellipse(N_SEED, 0.5 / R0_SEED, 0.5 / R0_SEED)
    ab_seed = (1.5 * (1 - 0.3**2) * N_SEED * R0_SEED / 2e11) ** (2 / 3)
    np.testing.assert_allclose(a * b, ab_seed, rtol=1e-12)
    assert a == b


def test_kalker_table_values_at_nodes():
    C11, C22, C23, C33 = kalker_coefficients(np.array(A_OVER_B_NODES))
    # Node positions are computed in floating point (1/(0.1 k)), so allow a few ulps.
    np.testing.assert_allclose(C11, C11_TABLE, rtol=1e-12, err_msg="C11")
    np.testing.assert_allclose(C33, C33_TABLE, rtol=1e-12, err_msg="C33")
    assert C22[9] == pytest.approx(3.732, rel=1e-12)
    assert C23[18] == pytest.approx(15.28, rel=1e-12)


def test_kalker_interpolation_is_continuous_at_one():
    h = 1e-9
    below = np.array(kalker_coefficients(1.0 - h))
    at = np.array(kalker_coefficients(1.0))
    above = np.array(kalker_coefficients(1.0 + h))
    # Table slopes are O(1) per 0.1 of a/b, so a step of 1e-9 moves the values by ~1e-8.
    np.testing.assert_allclose(below, at, atol=1e-7)
    np.testing.assert_allclose(above, at, atol=1e-7)


def test_kalker_interpolation_between_nodes_is_linear():
    # Half way between a/b = 0.1 and 0.2 -> mean of the first two columns.
    assert kalker_coefficients(0.15)[0] == pytest.approx((3.618 + 3.658) / 2, rel=1e-12)
    # Half way between b/a = 0.2 and 0.1 (a/b = 5 and 10): interpolation is in b/a.
    assert kalker_coefficients(1 / 0.15)[0] == pytest.approx((7.988 + 11.94) / 2, rel=1e-12)


def test_kalker_creep_coefficients_g_form():
    a, b = 5e-3, 5e-3
    f11, f22, f23, f33 = kalker_creep_coefficients(a, b)
    ab = a * b
    assert f11 == pytest.approx(G_STEEL * ab * 4.336, rel=1e-12)
    assert f22 == pytest.approx(G_STEEL * ab * 3.732, rel=1e-12)
    assert f23 == pytest.approx(G_STEEL * ab**1.5 * 1.502, rel=1e-12)
    assert f33 == pytest.approx(G_STEEL * ab**2 * 1.184, rel=1e-12)


def test_hertz_circle_at_90_degrees():
    assert hertz_coefficients(90.0) == (1.0, 1.0)
    a, b = hertz_ellipse(1e5, 2.0, 2.0)
    k = (1.5 * 1e5 * (1 - 0.3**2) / (2e11 * 4.0)) ** (1 / 3)
    assert a == pytest.approx(k, rel=1e-14)
    assert b == pytest.approx(k, rel=1e-14)


def test_hertz_ellipse_at_a_table_node_and_orientation():
    # cos(theta) = 0.5 (theta = 60 deg) for B = 3A: m = 1.486, n = 0.717.
    A, B = 1.0, 3.0
    k = (1.5 * 1e5 * (1 - 0.3**2) / (2e11 * (A + B))) ** (1 / 3)
    a, b = hertz_ellipse(1e5, A, B)
    assert a == pytest.approx(1.486 * k, rel=1e-12)  # long axis along the flatter x
    assert b == pytest.approx(0.717 * k, rel=1e-12)
    a2, b2 = hertz_ellipse(1e5, B, A)
    assert (a2, b2) == pytest.approx((b, a), rel=1e-12)


def test_hertz_refuses_extrapolation():
    with pytest.raises(ParameterError, match="theta"):
        hertz_ellipse(1e5, 1.0, 1000.0)


# ---------------------------------------------------------------------------------------
# Linear and half creep
# ---------------------------------------------------------------------------------------


def test_linear_sign_convention_matches_vehicle_equations(seed_linear):
    # the two-axle equations of motion: lateral creep force on the wheelset
    # = -(2 f22/V) ydot + 2 f22 psi, the sum of the two wheels' Fy (forces of the rail on
    # the wheel). Check with V = 30, ydot = 0.1, psi = 1e-3.
    V, ydot, psi = 30.0, 0.1, 1e-3
    xi_y = np.full(2, ydot / V - psi)
    _, fy, _ = seed_linear.forces(np.zeros(2), xi_y, np.zeros(2), np.full(2, N_SEED))
    on_wheelset = fy.sum()
    expected = -(2 * seed_linear.f22 / V) * ydot + 2 * seed_linear.f22 * psi
    assert on_wheelset == pytest.approx(expected, rel=1e-12)


def test_linear_is_kalker_on_wheel():
    f11, f22, f23, f33 = 1e7, 9e6, 3e4, 50.0
    law = LinearCreep(f11, f22, f23, f33)
    xi_x, xi_y, phi = np.array([1e-3]), np.array([-2e-3]), np.array([0.05])
    fx, fy, mz = law.forces(xi_x, xi_y, phi, None)
    # Kalker (force of the rail on the wheel): Fx = -f11 xi_x, Fy = -f22 xi_y - f23 phi,
    # Mz = f23 xi_y - f33 phi.
    np.testing.assert_allclose(fx, -f11 * xi_x, rtol=1e-15)
    np.testing.assert_allclose(fy, -f22 * xi_y - f23 * phi, rtol=1e-15)
    np.testing.assert_allclose(mz, f23 * xi_y - f33 * phi, rtol=1e-15)


def test_half_creep_is_half(seed_linear):
    half = make_creep_law({"law": "half", "normal_load": N_SEED, "r0": R0_SEED})
    rng = np.random.default_rng(0)
    xi = rng.normal(scale=1e-3, size=(3, 8))
    full = seed_linear.forces(*xi, np.full(8, N_SEED))
    halved = half.forces(*xi, np.full(8, N_SEED))
    for f, h in zip(full, halved, strict=True):
        np.testing.assert_allclose(h, 0.5 * f, rtol=1e-15)


# ---------------------------------------------------------------------------------------
# Johnson-Vermeulen
# ---------------------------------------------------------------------------------------


def test_jv_small_creep_follows_linear(seed_linear):
    jv = JohnsonVermeulen(seed_linear, mu=0.6)
    N = np.full(2, N_SEED)
    xi_x = np.array([1e-6, 0.0])
    xi_y = np.array([0.0, -1e-6])
    fx_l, fy_l, _ = seed_linear.forces(xi_x, xi_y, 0.0)
    fx, fy, _ = jv.forces(xi_x, xi_y, 0.0, N)
    u = np.hypot(fx_l, fy_l) / (0.6 * N)
    # F_R/F0 = 1 - u/3 + u²/27: relative deviation u/3 to first order, error < u²/27.
    dev = 1 - np.hypot(fx, fy) / np.hypot(fx_l, fy_l)
    np.testing.assert_allclose(dev, u / 3, atol=float(np.max(u**2)) / 27 + 1e-15)
    assert np.all(u < 1e-3)  # so this really is the small-creep range


def test_jv_saturates_never_exceeds_and_keeps_direction(seed_linear):
    mu = 0.6
    jv = JohnsonVermeulen(seed_linear, mu=mu)
    xi = np.geomspace(1e-6, 1.0, 200)
    angle = 0.7
    N = np.full_like(xi, N_SEED)
    fx, fy, _ = jv.forces(xi * np.cos(angle), xi * np.sin(angle), 0.0, N)
    F = np.hypot(fx, fy)
    # F_R = mu N (u - u²/3 + u³/27) peaks at exactly mu N; 1 ulp-ish margin.
    assert np.all(F <= mu * N * (1 + 1e-12))
    assert np.all(np.diff(F) >= -1e-9 * mu * N_SEED)  # monotone in creepage
    assert F[-1] == pytest.approx(mu * N_SEED, rel=1e-12)  # u >> 3: exactly mu N
    # direction kept: Fx/Fy has the ratio of the linear forces
    fx_l, fy_l, _ = seed_linear.forces(np.cos(angle), np.sin(angle), 0.0)
    np.testing.assert_allclose(np.arctan2(fy, fx), np.arctan2(fy_l, fx_l), rtol=1e-12)


def test_jv_saturation_point_at_u_equal_3(seed_linear):
    mu = 0.6
    jv = JohnsonVermeulen(seed_linear, mu=mu)
    xi_x = 3 * mu * N_SEED / seed_linear.f11  # u = 3 exactly
    fx, _, _ = jv.forces(np.array([xi_x]), np.zeros(1), np.zeros(1), np.full(1, N_SEED))
    assert fx[0] == pytest.approx(-mu * N_SEED, rel=1e-12)  # opposes the creepage


def test_jv_scales_spin_moment_with_the_same_ratio():
    lin = LinearCreep(1e7, 9e6, 3e4, 50.0)
    jv = JohnsonVermeulen(lin, mu=0.3)
    args = (np.array([2e-3]), np.array([1e-3]), np.array([0.1]))
    fx_l, fy_l, mz_l = lin.forces(*args)
    fx, fy, mz = jv.forces(*args, np.array([5e4]))
    assert mz[0] / mz_l[0] == pytest.approx(fx[0] / fx_l[0], rel=1e-12)
    assert fy[0] / fy_l[0] == pytest.approx(fx[0] / fx_l[0], rel=1e-12)


def test_jv_zero_creep_and_lifted_wheel_give_zero_without_nan(seed_linear):
    jv = JohnsonVermeulen(seed_linear, mu=0.6)
    with np.errstate(all="raise"):  # any 0/0 or overflow would raise here
        out = jv.forces(np.zeros(4), np.zeros(4), np.zeros(4), np.full(4, N_SEED))
        for f in out:
            np.testing.assert_array_equal(f, 0.0)
        lifted = jv.forces(np.full(2, 1e-3), np.full(2, 1e-3), 0.0, np.array([0.0, -5.0]))
    for f in lifted:
        assert np.all(np.isfinite(f))
        assert np.all(np.abs(f) < 1e-9)  # mu N with N ~ 0


# ---------------------------------------------------------------------------------------
# Polach
# ---------------------------------------------------------------------------------------


def _linear_of(p: Polach) -> LinearCreep:
    ab = p.a * p.b
    return LinearCreep(p.G * ab * p.C11, p.G * ab * p.C22, p.G * ab**1.5 * p.C23)


def test_polach_small_creep_is_kalker_linear(polach_circle):
    p = polach_circle
    lin = _linear_of(p)
    Q = np.full(3, 6e4)
    xi_x = np.array([1e-7, 0.0, 0.0])
    xi_y = np.array([0.0, 1e-7, 0.0])
    phi = np.array([0.0, 0.0, 1e-5])
    fx, fy, mz = p.forces(xi_x, xi_y, phi, Q)
    fx_l, fy_l, _ = lin.forces(xi_x, xi_y, phi)
    # (2/pi)(e/(1+e²) + atan e) = (4/pi)(e - e³/3 + ...): relative error (2/3) eps² for
    # the creep force; the spin bracket is (2/3) eps_M (1 - 2 eps_M²): error 2 eps_M².
    eps = np.pi * p.G * p.a * p.b * p.C11 * 1e-7 / (4 * 6e4 * p.mu)
    assert eps < 1e-2
    assert fx[0] == pytest.approx(fx_l[0], rel=(2 / 3) * eps**2 + 1e-12)
    assert fy[1] == pytest.approx(fy_l[1], rel=(2 / 3) * eps**2 + 1e-12)
    # pure spin: Kalker's f23 phi
    eps_m = 8 * p.b * np.sqrt(p.a * p.b) * p.G * p.C23 * abs(p.a * 1e-5)
    eps_m /= 3 * (1 + 6.3 * (1 - np.exp(-p.a / p.b))) * 6e4 * p.mu
    assert fy[2] == pytest.approx(fy_l[2], rel=2 * eps_m**2 + 1e-12)
    assert fx[2] == 0.0 and fy[0] == 0.0 and fx[1] == 0.0
    np.testing.assert_array_equal(mz, 0.0)


def test_polach_large_creep_saturates_to_mu_n(polach_circle):
    p = polach_circle
    Q = 6e4
    angles = np.linspace(0, 2 * np.pi, 9)
    xi = 0.5
    fx, fy, _ = p.forces(xi * np.cos(angles), xi * np.sin(angles), 0.0, np.full(9, Q))
    # F/(mu Q) = (2/pi)(e/(1+e²) + atan e) = 1 - (4/(3 pi)) e^-3 (1 + O(e^-2)); e is
    # smallest along y (C22 < C11). 10 % margin for the O(e^-2) term.
    eps_min = np.pi * p.G * p.a * p.b * min(p.C11, p.C22) * xi / (4 * Q * p.mu)
    assert eps_min > 100
    np.testing.assert_allclose(np.hypot(fx, fy), p.mu * Q, rtol=1.1 * 4 / (3 * np.pi) / eps_min**3)
    # force against the creepage (no spin): the rail's force on the wheel
    np.testing.assert_allclose(fx, -p.mu * Q * np.cos(angles), atol=1e-6 * p.mu * Q)
    np.testing.assert_allclose(fy, -p.mu * Q * np.sin(angles), atol=1e-6 * p.mu * Q)


def test_polach_large_spin_gives_vanishing_lateral_force(polach_circle):
    # Full sliding under pure spin is a rotation field: no net force.
    p = polach_circle
    _, fy_small, _ = p.forces(0.0, 0.0, np.array([1e-3]), np.array([6e4]))
    _, fy_big, _ = p.forces(0.0, 0.0, np.array([1e3]), np.array([6e4]))
    assert abs(fy_big[0]) < 1e-3 * abs(fy_small[0])


def test_polach_2005_slope_and_falling_friction():
    Q = 6e4
    p = Polach(6e-3, 4e-3, mu=0.55, k_A=1.0, k_S=0.4, mu_ratio_inf=0.4, mu_decay=0.6)
    lin = _linear_of(p)
    xi = np.array([1e-8])
    fx, _, _ = p.forces(xi, 0.0, 0.0, np.array([Q]), speed=30.0)
    # small creep: slope (k_A + k_S)/2 of Kalker's; series error ~eps², eps ~ 2e-6 here
    assert fx[0] == pytest.approx(0.7 * lin.forces(xi, 0, 0)[0][0], rel=1e-9)
    # large slip speed w = V xi = 100 m/s: mu -> mu0 A (exp(-60) ~ 1e-26 left over).
    # Since atan x >= pi/2 - 1/x and 0 <= x/(1+x²) <= 1/x, |F/(mu Q) - 1| is at most
    # (2/pi) / (min(k_A, k_S) eps).
    fx, _, _ = p.forces(np.array([1.0]), 0.0, 0.0, np.array([Q]), speed=100.0)
    mu_inf = 0.55 * 0.4
    eps = np.pi * p.G * p.a * p.b * p.C11 * 1.0 / (4 * Q * mu_inf)
    assert -fx[0] == pytest.approx(mu_inf * Q, rel=2 / np.pi / (0.4 * eps))
    assert -fx[0] <= mu_inf * Q
    with pytest.raises(ParameterError, match="speed"):
        p.forces(xi, 0.0, 0.0, np.array([Q]))


def test_polach_zero_creep_no_nan(polach_circle):
    with np.errstate(all="raise"):
        out = polach_circle.forces(np.zeros(4), np.zeros(4), np.zeros(4), np.full(4, 6e4))
    for f in out:
        np.testing.assert_array_equal(f, 0.0)


def test_make_polach_from_seed_matches_seed_linear_range(seed_linear):
    p = make_creep_law({"law": "polach", "mu": 0.6, "normal_load": N_SEED, "r0": R0_SEED})
    assert isinstance(p, Polach)
    fx, _, _ = p.forces(np.array([1e-8]), 0.0, 0.0, np.array([N_SEED]))
    assert fx[0] == pytest.approx(-seed_linear.f11 * 1e-8, rel=1e-6)


# ---------------------------------------------------------------------------------------
# make_creep_law and bad inputs
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("law", CREEP_LAWS)
def test_make_creep_law_builds_every_law(law):
    cfg = {"law": law, "mu": 0.32, "a": 6e-3, "b": 4e-3}
    obj = make_creep_law(cfg)
    fx, fy, mz = obj.forces(np.full(4, 1e-3), np.zeros(4), np.zeros(4), np.full(4, 6e4))
    assert fx.shape == (4,) and np.all(fx < 0)  # opposes the creepage


def test_unknown_law_lists_known_ones():
    with pytest.raises(ParameterError, match="law") as info:
        make_creep_law({"law": "fastsim", "mu": 0.3, "a": 6e-3, "b": 4e-3})
    for name in CREEP_LAWS:
        assert name in str(info.value)


@pytest.mark.parametrize("mu", [0.0, -0.1, 1.6, float("nan")])
def test_bad_mu_is_refused_with_field_name(mu, seed_linear):
    with pytest.raises(ParameterError, match="mu"):
        cfg = {"law": "johnson-vermeulen", "mu": mu, "f11": 1e7, "f22": 1e7, "f23": 1e4}
        make_creep_law(cfg)
    with pytest.raises(ParameterError, match="mu"):
        JohnsonVermeulen(seed_linear, mu)


def test_negative_load_is_refused():
    with pytest.raises(ParameterError, match="N") as info:
        seed_creep_coefficients(-1.0, R0_SEED)
    assert "-1.0" in str(info.value)
    with pytest.raises(ParameterError, match="normal_load|N "):
        make_creep_law({"law": "linear", "normal_load": -5.0, "r0": 0.45})


def test_config_key_errors():
    with pytest.raises(ConfigError, match="unknown key"):
        make_creep_law({"law": "linear", "a": 6e-3, "b": 4e-3, "muu": 0.3})
    with pytest.raises(ConfigError, match="mu"):
        make_creep_law({"law": "polach", "a": 6e-3, "b": 4e-3})
    with pytest.raises(ConfigError, match="r0"):
        make_creep_law({"law": "linear", "normal_load": 8e4})
    with pytest.raises(ConfigError, match="contact"):
        make_creep_law({"law": "linear", "a": 6e-3, "b": 4e-3, "normal_load": 8e4})


def test_linear_coefficients_checked():
    with pytest.raises(ParameterError, match="f22"):
        LinearCreep(1e7, -1.0, 1e4)
    with pytest.raises(ParameterError, match="scale"):
        LinearCreep(1e7, 1e7, 1e4, scale=0.0)


# ---------------------------------------------------------------------------------------
# Energy, damage, wear
# ---------------------------------------------------------------------------------------


def test_tgamma():
    fx, fy, mz = np.array([100.0, -200.0]), np.array([-50.0, 10.0]), np.array([1.0, 2.0])
    xx, xy, ph = np.array([-1e-2, -1e-3]), np.array([2e-2, 3e-3]), np.array([0.5, -1.0])
    np.testing.assert_allclose(tgamma(fx, fy, xx, xy), [1.0 + 1.0, 0.2 + 0.03])
    np.testing.assert_allclose(tgamma(fx, fy, xx, xy, mz, ph), [2.5, 0.23 + 2.0])
    with pytest.raises(ParameterError, match="phi"):
        tgamma(fx, fy, xx, xy, Mz=mz)


def test_rcf_damage_values_and_continuity():
    assert rcf_damage(19.999) == 0.0
    assert rcf_damage(20.0) == pytest.approx(0.0, abs=1e-20)
    assert rcf_damage(65.0) == pytest.approx(2.22e-7 * 65 - 4.44e-6, rel=1e-12)
    assert rcf_damage(65.0) == pytest.approx(1.0e-5, rel=2e-3)  # "peak 1.0e-5 at 65 N"
    assert rcf_damage(175.0) == 0.0  # -7.5e-9 from rounding, clipped
    assert rcf_damage(176.0) == 0.0
    # Coefficients are quoted to 3 significant figures: each branch is uncertain by
    # ~0.5 % of the 1e-5 peak, so the branches must meet to within 5e-8 at the joints.
    h = 1e-9
    for t in (20.0, 65.0, 175.0):
        assert abs(rcf_damage(t + h) - rcf_damage(t - h)) < 5e-8
    t = np.linspace(0, 300, 3001)
    d = rcf_damage(t)
    assert d.shape == t.shape and np.all(d >= 0) and d.max() <= 1.0e-5


def test_usfd_wear_rate_regimes():
    np.testing.assert_allclose(usfd_wear_rate([5.0, 30.0, 100.0]), [26.5, 55.0, 1467.0])
    # Regime joints agree to the 3 figures quoted (55.12 vs 55.0; 55.68 vs 55.0).
    assert abs(usfd_wear_rate(10.4 - 1e-9) - 55.0) < 0.2
    assert abs(usfd_wear_rate(77.2 + 1e-9) - 55.0) < 0.7


# ---------------------------------------------------------------------------------------
# Flange contact and geometry
# ---------------------------------------------------------------------------------------


def test_flange_force_dead_band():
    y = np.array([-0.012, -0.005, 0.0, 0.009, 0.0101])
    f = flange_force(y)
    np.testing.assert_allclose(f, [14.6e6 * 2.9e-3, 0, 0, 0, -14.6e6 * 1.0e-3], atol=1e-6)


def test_geometry_helpers():
    lam = kinematic_wavelength(R0_SEED, LWY, 0.2)
    assert lam == pytest.approx(2 * np.pi * np.sqrt(0.45 * 0.7 / 0.2), rel=1e-15)
    # quadrupling conicity halves the wavelength
    assert kinematic_wavelength(R0_SEED, LWY, 0.8) == pytest.approx(lam / 2, rel=1e-14)
    eps = contact_angle_parameter(50.7, 0.2, 0.05)
    assert eps == pytest.approx(7.605, rel=1e-14)
    _, _, f23 = seed_creep_coefficients(N_SEED, R0_SEED)
    k = gravitational_stiffness(eps, LWY, N_SEED, f23, R0_SEED)
    assert k == pytest.approx(2 * 7.605 / 0.7 * (N_SEED - f23 / 0.45), rel=1e-14)
    assert k > 0
    with pytest.raises(ParameterError, match="conicity"):
        kinematic_wavelength(R0_SEED, LWY, 0.0)
