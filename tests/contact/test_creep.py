"""railmj.contact.creep: the creep laws (linear, half, Johnson-Vermeulen, Polach) and
their construction from a config, against the reference formulas.

Each tolerance says where it comes from: the number of figures a reference value is
quoted to, or the leading term of a series expansion of the law being tested.
"""

from __future__ import annotations

import numpy as np
import pytest

from railmj.contact import (
    CREEP_LAWS,
    JohnsonVermeulen,
    LinearCreep,
    Polach,
    make_creep_law,
    seed_creep_coefficients,
)
from railmj.core.errors import ConfigError, ParameterError
from tests.contact.seed import N_SEED, R0_SEED


@pytest.fixture
def seed_linear() -> LinearCreep:
    return LinearCreep.from_seed(N_SEED, R0_SEED)


@pytest.fixture
def polach_circle() -> Polach:
    # A 6 mm x 4 mm patch: realistic size, a != b so C11 != C22 matters.
    return Polach(6e-3, 4e-3, mu=0.4)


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
