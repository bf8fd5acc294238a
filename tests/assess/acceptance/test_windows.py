"""railmj.assess.acceptance.windows: sliding means and RMS over distance."""

from __future__ import annotations

import numpy as np
import pytest

from railmj.assess import acceptance as acc

# ----------------------------------------------------------------- sliding windows


def test_sliding_mean_of_ramp_is_ramp_at_window_centre_nonuniform_s():
    rng = np.random.default_rng(1)
    s = np.cumsum(rng.uniform(0.01, 0.2, 400)) + 7.3
    x = 3.0 + 2.0 * s
    c, m = acc.sliding_mean(s, x, 2.0, 0.5)
    # ∫ over [a, a+W] of a straight line / W is its value at a + W/2, and a line is
    # interpolated exactly; rounding of the cumulative trapezoid sum (values < 1e4,
    # 400 terms, eps 2.2e-16) is below 1e-9 after division by W = 2 m
    np.testing.assert_allclose(m, 3.0 + 2.0 * c, rtol=0, atol=1e-9)
    assert c[0] == pytest.approx(s[0] + 1.0)
    np.testing.assert_allclose(np.diff(c), 0.5, rtol=1e-12)


def test_sliding_mean_window_count_and_last_window_ends_at_record_end():
    s = np.arange(1001) / 100.0  # 0 .. 10 m
    c, _ = acc.sliding_mean(s, np.ones_like(s), 2.0, 0.5)
    # windows start at 0, 0.5, ..., 8: 17 of them, centres 1 .. 9 m
    assert c.size == 17
    assert c[0] == pytest.approx(1.0) and c[-1] == pytest.approx(9.0)


def test_sliding_mean_of_sine_with_wavelength_equal_to_window_is_zero():
    window = 2.0
    s = np.arange(2001) * (window / 40)  # 40 samples per wavelength
    x = 5.0 * np.sin(2 * np.pi * s / window + 0.4)
    # step 0.37 m puts the window edges between samples: the interpolant is periodic
    # with period W (the grid maps onto itself), so every window's integral is the
    # one over an aligned period, which the trapezoid sum makes exactly 0; rounding
    # of ~2000 terms of size < 5*0.05 is below 1e-12 * 5
    c, m = acc.sliding_mean(s, x, window, 0.37)
    assert c.size > 100
    np.testing.assert_allclose(m, 0.0, atol=5e-12)
    # sanity: a window of another length does not average the sine to zero
    _, m2 = acc.sliding_mean(s, x, 1.5, 0.37)
    assert np.abs(m2).max() > 0.1


def test_sliding_mean_of_step_is_linear_transition_of_slope_one_over_window():
    s = np.arange(1001) / 100.0
    x = (np.arange(1001) > 500).astype(float)  # 0 up to s = 5.00, 1 from s = 5.01
    window = 2.0
    c, m = acc.sliding_mean(s, x, window, 0.5)
    a = c - window / 2
    # the interpolant ramps from 0 at 5.00 to 1 at 5.01, which integrates like an ideal
    # step at the midpoint 5.005 in every window holding the whole ramp, so the mean is
    # (a + W − 5.005)/W: slope 1/W = 0.5 per metre of window position, clipped to [0, 1]
    expected = np.clip((a + window - 5.005) / window, 0.0, 1.0)
    np.testing.assert_allclose(m, expected, atol=1e-12)
    inside = (a <= 5.0) & (a + window >= 5.01)
    assert inside.sum() >= 3
    np.testing.assert_allclose(np.diff(m[inside]) / 0.5, 1 / window, rtol=1e-9)


def test_sliding_rms_of_sine_matches_closed_form_window_mean_square():
    lam, amp, window = 7.0, 3.0, 100.0
    s = np.arange(0, 1000, 0.05)
    k = 2 * np.pi / lam
    c, r = acc.sliding_rms(s, amp * np.sin(k * s), window, 10.0)
    a, b = c - window / 2, c + window / 2
    # (1/W) ∫ sin²(ks) ds = 1/2 − (sin 2kb − sin 2ka)/(4kW)
    ms = amp**2 * (0.5 - (np.sin(2 * k * b) - np.sin(2 * k * a)) / (4 * k * window))
    # trapezoid rule on x² (second derivative ≤ 2 k² A²): error ≤ W h² 2k²A²/12, i.e.
    # relative to A²/2 at most h²k²/3 = 6.7e-4 in the mean square, half that in the RMS
    np.testing.assert_allclose(r, np.sqrt(ms), rtol=(0.05 * k) ** 2 / 6)
    # 100 m is 14.3 wavelengths: the partial period is visible (so the closed form,
    # not plain A/sqrt2, is being matched)
    assert np.ptp(r) > 1e-3 * amp
