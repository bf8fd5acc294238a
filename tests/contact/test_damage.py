"""railmj.contact.damage: Tγ, the RCF damage function and the USFD wear rate against
their published piecewise forms (docs/contact.md; ../shared/reference/wheel-rail.md):
values computed here from the published lines, at and between the breakpoints."""

from __future__ import annotations

import numpy as np
import pytest

from railmj.contact.damage import rcf_damage, tgamma, usfd_wear_rate
from railmj.core.errors import ParameterError


def _published_rcf(t):
    """Whole-Life-Rail-Model damage, published 3-figure lines, clipped at 0."""
    if t < 20.0:
        return 0.0
    if t <= 65.0:
        return max(2.22e-7 * t - 4.44e-6, 0.0)
    if t <= 175.0:
        return max(-9.09e-8 * t + 1.59e-5, 0.0)
    return 0.0


def test_tgamma_is_the_sum_of_the_absolute_powers():
    Fx, Fy = np.array([1e3, -2e3]), np.array([-5e2, 4e3])
    xi_x, xi_y = np.array([-1e-3, -2e-3]), np.array([3e-3, 1e-4])
    np.testing.assert_allclose(tgamma(Fx, Fy, xi_x, xi_y), [1.0 + 1.5, 4.0 + 0.4], rtol=1e-14)
    # sign-independent: the other force convention gives the same
    np.testing.assert_array_equal(tgamma(-Fx, -Fy, xi_x, xi_y), tgamma(Fx, Fy, xi_x, xi_y))
    got = tgamma(Fx, Fy, xi_x, xi_y, Mz=np.array([10.0, -10.0]), phi=np.array([0.1, 0.2]))
    np.testing.assert_allclose(got, [2.5 + 1.0, 4.4 + 2.0], rtol=1e-14)


@pytest.mark.parametrize("given", [{"Mz": np.ones(2)}, {"phi": np.ones(2)}])
def test_tgamma_spin_needs_both_terms(given):
    with pytest.raises(ParameterError, match=r"both Mz \[N m\] and phi \[rad/m\]"):
        tgamma(np.ones(2), np.ones(2), np.ones(2), np.ones(2), **given)


@pytest.mark.parametrize("t", [0.0, 10.0, 19.999, 20.0, 30.0, 64.9, 65.0, 65.1, 100.0, 174.9,
                               175.0, 175.1, 500.0])  # fmt: skip
def test_rcf_damage_at_and_between_the_breakpoints(t):
    assert rcf_damage(t) == pytest.approx(_published_rcf(t), rel=1e-12, abs=1e-20)


def test_rcf_damage_shape():
    t = np.linspace(0.0, 250.0, 2501)
    d = rcf_damage(t)
    assert d.shape == t.shape and np.all(d >= 0.0)
    peak = t[np.argmax(d)]
    assert peak == pytest.approx(65.0, abs=0.1)
    assert d.max() == pytest.approx(1.0e-5, rel=2e-3)  # "peak ≈ 1.0e-5 at 65 N"
    # nearly continuous at 65 N (the two published lines meet to 3 figures)
    assert abs(rcf_damage(65.0) - rcf_damage(65.0 + 1e-9)) < 2e-8
    assert isinstance(rcf_damage(30.0), float)
    assert np.all(d[t > 175.0] == 0.0) and np.all(d[t < 20.0] == 0.0)


@pytest.mark.parametrize(
    "x,want",
    [(0.0, 0.0), (-3.0, 0.0), (5.0, 26.5), (10.39, 5.3 * 10.39), (10.4, 55.0), (50.0, 55.0),
     (77.2, 55.0), (80.0, 61.9 * 80.0 - 4723.0), (200.0, 61.9 * 200 - 4723.0)],
)  # fmt: skip
def test_usfd_wear_rate_regimes(x, want):
    assert usfd_wear_rate(x) == pytest.approx(want, rel=1e-12, abs=1e-12)


def test_usfd_wear_rate_on_arrays():
    x = np.array([[1.0, 20.0], [100.0, 0.5]])
    want = np.array([[5.3, 55.0], [61.9 * 100 - 4723.0, 2.65]])
    np.testing.assert_allclose(usfd_wear_rate(x), want, rtol=1e-12)


def test_tgamma_with_and_without_spin():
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


def test_usfd_wear_rate_values_and_regime_joints():
    np.testing.assert_allclose(usfd_wear_rate([5.0, 30.0, 100.0]), [26.5, 55.0, 1467.0])
    # Regime joints agree to the 3 figures quoted (55.12 vs 55.0; 55.68 vs 55.0).
    assert abs(usfd_wear_rate(10.4 - 1e-9) - 55.0) < 0.2
    assert abs(usfd_wear_rate(77.2 + 1e-9) - 55.0) < 0.7
