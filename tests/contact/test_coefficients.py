"""railmj.contact.coefficients: the seed model's creep coefficients, Hertz's contact
ellipse and Kalker's linear-theory coefficients, against the values quoted in
wheel-rail.md and Kalker's own published table.

Each tolerance says where it comes from: the number of figures a reference value is
quoted to, or rounding of the same formula.
"""

from __future__ import annotations

import numpy as np
import pytest

from railmj.contact.coefficients import (
    hertz_coefficients,
    hertz_ellipse,
    kalker_coefficients,
    kalker_creep_coefficients,
    seed_creep_coefficients,
)
from railmj.core.constants import G_STEEL
from railmj.core.errors import ParameterError
from tests.contact.seed import N_SEED, R0_SEED

# Kalker table columns exactly as printed in wheel-rail.md (a/b = 0.1..1.0, b/a = 0.9..0.1)
# fmt: off
C11_TABLE = [3.618, 3.658, 3.712, 3.788, 3.862, 3.958, 4.042, 4.138, 4.232, 4.336,
             4.436, 4.572, 4.748, 4.984, 5.302, 5.77, 6.54, 7.988, 11.94]
C33_TABLE = [8.964, 4.548, 3.112, 2.41, 1.988, 1.716, 1.52, 1.38, 1.27, 1.184,
             1.10, 1.023, 0.9424, 0.8638, 0.7852, 0.7074, 0.6284, 0.549, 0.4664]
# fmt: on
A_OVER_B_NODES = [0.1 * k for k in range(1, 11)] + [1.0 / (0.1 * k) for k in range(9, 0, -1)]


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


# Kalker's published C11, C22, C23 for Poisson's ratio 0.25 and 0.5 (J.J. Kalker, thesis,
# Delft 1967; reproduced in his "Three-dimensional elastic bodies in rolling contact",
# 1990), quoted to 3 figures: {a/b: ((C11, C22, C23) at nu = 0.25, same at nu = 0.5)}
KALKER_PUBLISHED = {
    1.0: ((4.12, 3.67, 1.47), (5.20, 3.98, 1.63)),
    10.0: ((11.7, 12.8, 14.6), (12.9, 16.0, 18.0)),  # b/a = 0.1
}


@pytest.mark.parametrize("a_over_b", sorted(KALKER_PUBLISHED))
def test_kalker_nu_03_values_are_the_published_table_interpolated_in_nu(a_over_b):
    """The module's nu = 0.3 values (wheel-rail.md's table) are Kalker's published
    nu = 0.25 and nu = 0.5 columns interpolated linearly in nu (weight 0.2): from
    3-figure values that gives 4 figures exactly, so agreement to rounding (1e-12)."""
    low, high = (np.array(v) for v in KALKER_PUBLISHED[a_over_b])
    want = low + (0.3 - 0.25) / (0.5 - 0.25) * (high - low)
    got = kalker_coefficients(a_over_b)[:3]
    np.testing.assert_allclose(got, want, rtol=1e-12, err_msg=f"a/b = {a_over_b}")
