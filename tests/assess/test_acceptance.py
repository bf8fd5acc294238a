"""Acceptance-check signal processing against hand-computed and closed-form results.

Every expected value here is derived in the test (a formula written out, or a count
done by hand), never taken from the module's own output.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from railmj.assess import acceptance as acc
from railmj.core.errors import ParameterError, RailmjError

G = 9.80665
SQ2M1 = math.sqrt(2.0) - 1.0


def _fit(t, y, f):
    """Least-squares (a, b) of y ≈ a sin(2πft) + b cos(2πft) (exact for a steady sine)."""
    m = np.c_[np.sin(2 * np.pi * f * t), np.cos(2 * np.pi * f * t)]
    return np.linalg.lstsq(m, y, rcond=None)[0]


def _zero_phase_gain(u, uc):
    """Response of a 4th-order Butterworth run forwards and backwards whose two-pass
    response is -3 dB at uc: one pass |H|² = 1/(1 + (u/ud)^8), two passes |H|², and
    1/(1 + (uc/ud)^8) = 1/sqrt(2) gives (uc/ud)^8 = sqrt(2) - 1."""
    return 1.0 / (1.0 + SQ2M1 * (u / uc) ** 8)


# ----------------------------------------------------------------------- filters


def test_lowpass_response_is_butterworth_minus_3db_at_fc_and_zero_phase():
    fs, fc = 1000.0, 20.0
    t = np.arange(0, 10, 1 / fs)
    mid = slice(2000, 8000)  # 2 s (> 100 slowest time constants of 18.6 ms) from the ends
    for f in (5.0, 10.0, 20.0, 40.0):
        y = acc.lowpass(np.sin(2 * np.pi * f * t), fs, fc)
        a, b = _fit(t[mid], y[mid], f)
        # prewarped frequencies: the digital Butterworth is exact in tan(pi f / fs)
        u, uc = math.tan(math.pi * f / fs), math.tan(math.pi * fc / fs)
        # steady state is reached to far below 1e-9 two seconds from the ends; the fit
        # of a pure sine is exact to rounding
        assert a == pytest.approx(_zero_phase_gain(u, uc), abs=1e-9)
        assert abs(b) < 1e-9  # zero phase: no cosine part appears
    # the design point itself: -3 dB for the applied (two-pass) filter, hence
    # 2**-0.25 per pass; a plain two-pass design at fc would give 1/2 here
    y = acc.lowpass(np.sin(2 * np.pi * fc * t), fs, fc)
    assert _fit(t[mid], y[mid], fc)[0] == pytest.approx(1 / math.sqrt(2), abs=1e-9)
    assert math.sqrt(1 / math.sqrt(2)) == pytest.approx(2**-0.25)


def test_lowpass_passes_5hz_sine_away_from_the_ends():
    fs = 1000.0
    t = np.arange(0, 4, 1 / fs)
    x = np.sin(2 * np.pi * 5 * t + 0.3)
    err = np.abs(acc.lowpass(x, fs, 20.0) - x)
    # gain deficit at 5 Hz: (sqrt2-1)(5/22.3)^8 ≈ 6e-6; the end reflections start a
    # transient (< 0.01 here) that decays with the slowest pole, tau = 18.6 ms, so after
    # 0.1 s (5.4 tau, factor e^-5.4 = 4.5e-3) it is below 1e-4 + 6e-6 < 1e-3
    assert err[100:-100].max() < 1e-3
    # the ends are not exact (so the away-from-ends restriction matters)
    assert err.max() > err[100:-100].max()


def test_bandpass_minus_3db_at_band_edges_unit_gain_near_centre():
    fs, f0, hw = 200.0, 5.0, 2.0
    t = np.arange(0, 60, 1 / fs)
    mid = slice(20 * 200, 40 * 200)  # 20 s from the ends (tau ≈ 0.19 s)
    u1, u2 = (math.tan(math.pi * f / fs) for f in (f0 - hw, f0 + hw))
    for f in (1.0, 3.0, 5.0, 7.0, 11.0):
        y = acc.bandpass(np.sin(2 * np.pi * f * t), fs, f0, hw)
        a, b = _fit(t[mid], y[mid], f)
        u = math.tan(math.pi * f / fs)
        # band-pass transform: prototype frequency (u² − u1 u2)/u, ±(u2 − u1) at edges
        expected = _zero_phase_gain(abs(u * u - u1 * u2) / u, u2 - u1)
        assert a == pytest.approx(expected, abs=1e-9)
        assert abs(b) < 1e-9
    # the edges by the standard's wording: f0 ± 2 Hz is -3 dB
    y = acc.bandpass(np.sin(2 * np.pi * 3.0 * t), fs, f0, hw)
    assert _fit(t[mid], y[mid], 3.0)[0] == pytest.approx(1 / math.sqrt(2), abs=1e-9)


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


# ------------------------------------------------------------------------ limits


def test_track_shift_limit_for_96_kN_axle_is_42_kN():
    assert acc.track_shift_limit(96e3) == pytest.approx(42e3, abs=1e-9)
    assert acc.track_shift_limit(96e3, alpha=0.85) == pytest.approx(0.85 * 42e3, abs=1e-9)


def test_nadal_limit_70_deg_mu_036():
    gamma, mu = math.radians(70.0), 0.36
    tg = math.tan(gamma)
    by_hand = (tg - mu) / (1 + mu * tg)
    assert acc.nadal_limit(gamma, mu) == pytest.approx(by_hand, rel=1e-14)
    # the published 1.20 is rounded to two decimals: within half a unit of the last digit
    assert abs(acc.nadal_limit(gamma, mu) - 1.20) <= 0.005
    # frictionless flange: the limit is tan(gamma)
    assert acc.nadal_limit(gamma, 0.0) == pytest.approx(tg, rel=1e-14)


def test_bogie_acceleration_limit():
    # 0.5 (12 − m/5), m in tonnes: 2.5 t -> 0.5 * 11.5
    assert acc.bogie_acceleration_limit(2500.0) == pytest.approx(5.75, abs=1e-12)


# ------------------------------------------------------------------ force checks


def test_track_shift_force_check_slow_sine_reduced_by_window_sinc():
    fs, v = 1000.0, 20.0
    t = np.arange(0, 5, 1 / fs)
    s = v * t  # 0 .. 100 m
    lam, amp = 40.0, 50e3
    k = 2 * np.pi / lam
    sumy = amp * np.sin(k * s)
    r = acc.track_shift_force_check(s, sumy, fs, 96e3)
    # a 2 m mean of a sine is the sine at the centre times sin(kW/2)/(kW/2); the crests
    # (10, 30, ... m) are window centres (1 + 0.5 k). Errors: 0.5 Hz low-pass gain
    # deficit (sqrt2-1)(0.5/22.3)^8 ≈ 1e-14, trapezoid h²k²/12 ≈ 8e-7 (h = 0.02 m)
    expected = amp * math.sin(k) / k
    assert r["max"] == pytest.approx(expected, rel=1e-5)
    assert (r["s_at_max"] - 10.0) % 20.0 == pytest.approx(0.0, abs=1e-9)
    assert r["limit"] == pytest.approx(42e3)
    assert r["ratio"] == pytest.approx(expected / 42e3, rel=1e-5)
    assert r["passed"] is False
    # times instead of the rate give the same result
    r2 = acc.track_shift_force_check(s, sumy, t, 96e3)
    assert r2["max"] == pytest.approx(r["max"], rel=1e-9)


def test_track_shift_force_check_constant_force_passes():
    fs = 500.0
    t = np.arange(0, 2, 1 / fs)
    r = acc.track_shift_force_check(30.0 * t, np.full(t.size, -30e3), fs, 96e3)
    # a constant passes the filter unchanged (odd reflection of a constant is constant)
    assert r["max"] == pytest.approx(30e3, rel=1e-9)
    assert r["ratio"] == pytest.approx(30 / 42, rel=1e-9)
    assert r["passed"] is True
    assert np.all(r["values"] < 0)  # the series keeps the sign


def test_yq_check_constant_quotient_and_nadal():
    fs = 500.0
    t = np.arange(0, 3, 1 / fs)
    s = 25.0 * t
    q = 50e3 + 5e3 * np.sin(2 * np.pi * 1.3 * t)
    y = 0.5 * q
    r = acc.yq_check(s, y, q, fs, flange_angle_rad=math.radians(70), mu=0.36)
    # the filter is linear, so filtered Y / filtered Q is 0.5 to rounding
    assert r["max"] == pytest.approx(0.5, rel=1e-9)
    assert r["limit"] == 0.8 and r["ratio"] == pytest.approx(0.625, rel=1e-9)
    assert r["passed"] is True
    tg = math.tan(math.radians(70))
    nadal = (tg - 0.36) / (1 + 0.36 * tg)
    assert r["nadal"] == pytest.approx(nadal) and r["nadal_ratio"] == pytest.approx(0.5 / nadal)
    # sign: with +1 the flange-side quotient is the positive one; -1 assesses -Y/Q
    assert acc.yq_check(s, y, q, fs, sign=1)["max"] == pytest.approx(0.5)
    assert acc.yq_check(s, y, q, fs, sign=-1)["max"] == pytest.approx(-0.5)
    assert acc.yq_check(s, 2.0 * q, q, fs)["passed"] is False


def test_yq_check_wheel_lift_raises_naming_q():
    t = np.arange(0, 2, 1 / 500)
    q = np.full(t.size, 40e3)
    q[400:600] = -1e3
    with pytest.raises(ParameterError, match=r"Q must stay positive.*N at s ="):
        acc.yq_check(20.0 * t, 0.1 * q, q, 500.0)


# ------------------------------------------------------------------- stability


def test_stability_rms_of_sine_at_f0_is_amplitude_over_root2():
    # V = 25 m/s, f0 = 5 Hz: wavelength 5 m, so a 100 m window holds 20 periods and the
    # trapezoid sum of sin² over whole periods is exactly half (no partial-period term).
    # The sine starts at phase 0 and the record is 400 whole periods, so the odd end
    # reflections continue it exactly; what is left:
    #   band-pass gain at f0: 1 − (sqrt2−1)(Ω0/Ωe)^8 with Ω0/Ωe = 0.198 -> 1e-6;
    #   start-up from the pad's first sample, decayed by e^-8 = 3.4e-4 over the pad
    #   (8 time constants), then with tau = 0.186 s = 4.7 m: its share of a 100 m
    #   window's RMS is below 2 * 3.4e-4 * 4.7/100 ≈ 3e-5.
    # Hence 1e-4.
    fs, v, f0, amp = 200.0, 25.0, 5.0, 10e3
    t = np.arange(80 * 200 + 1) / fs
    s = v * t + 3.0
    r = acc.stability_check(s, amp * np.sin(2 * np.pi * f0 * t), fs, f0, 96e3)
    np.testing.assert_allclose(r["values"], amp / math.sqrt(2), rtol=1e-4)
    assert r["values"].size == (2000 - 100) // 10 + 1
    assert r["limit"] == pytest.approx(21e3)  # half of 42 kN
    assert r["ratio"] == pytest.approx(amp / math.sqrt(2) / 21e3, rel=1e-4)
    assert r["passed"] is True
    big = acc.stability_check(s, 4 * amp * np.sin(2 * np.pi * f0 * t), fs, f0, 96e3)
    assert big["passed"] is False  # 28.3 kN RMS > 21 kN


def test_stability_rms_partial_periods_within_derived_bound():
    fs, v, f0, amp, ph = 500.0, 30.0, 4.3, 10e3, 0.7
    t = np.arange(60 * 500 + 1) / fs
    s = v * t
    r = acc.stability_check(s, amp * np.sin(2 * np.pi * f0 * t + ph), t, f0, 96e3)
    lam, window = v / f0, 100.0
    # mean of sin² over 100 m = 14.3 periods: 1/2 − (sin 2θb − sin 2θa)/(4kW), within
    # ±1/(2kW); the RMS is within [sqrt(1 − δ), sqrt(1 + δ)] A/sqrt2, δ = λ/(2πW).
    delta = lam / (2 * np.pi * window)
    # away from the ends (8 tau V = 45 m) the end reflections' start-up, at most ~2A
    # initially, has decayed below 2 e^-8 A = 6.7e-4 A, adding < sqrt2 * 6.7e-4 to the
    # relative RMS; gain deficit at f0 and trapezoid error are < 1e-4. Margin: 1e-3.
    a = r["s"] - window / 2
    inner = (a > 45.0) & (a + window < s[-1] - 45.0)
    rel = r["values"][inner] / (amp / math.sqrt(2))
    assert inner.sum() > 100
    assert np.all(rel >= math.sqrt(1 - delta) - 1e-3)
    assert np.all(rel <= math.sqrt(1 + delta) + 1e-3)
    # and the exact window mean square of the sine, window by window
    k, th = 2 * np.pi / lam, lambda p: 2 * np.pi * f0 * p / v + ph
    ai, bi = a[inner], a[inner] + window
    ms = amp**2 * (0.5 - (np.sin(2 * th(bi)) - np.sin(2 * th(ai))) / (4 * k * window))
    np.testing.assert_allclose(r["values"][inner], np.sqrt(ms), rtol=1e-3)


def test_bogie_acceleration_rms_against_mass_limit():
    fs, v, f0 = 200.0, 25.0, 5.0
    t = np.arange(80 * 200 + 1) / fs
    s = v * t
    # whole periods from phase 0 (as in the stability test): RMS = A/sqrt2 within 1e-4
    ok = acc.bogie_acceleration_rms(s, 8.0 * np.sin(2 * np.pi * f0 * t), fs, f0, 3000.0)
    assert ok["limit"] == pytest.approx(0.5 * (12 - 3.0 / 5))  # 5.7 m/s²
    assert ok["max"] == pytest.approx(8.0 / math.sqrt(2), rel=1e-4)  # 5.657
    assert ok["passed"] is True
    bad = acc.bogie_acceleration_rms(s, 8.2 * np.sin(2 * np.pi * f0 * t), fs, f0, 3000.0)
    assert bad["passed"] is False  # 5.798 > 5.7
    lim = acc.bogie_acceleration_rms(s, 8.0 * np.sin(2 * np.pi * f0 * t), fs, f0, 3000.0, limit=5.0)
    assert lim["limit"] == 5.0 and lim["passed"] is False


# ---------------------------------------------------------------- peak counting


def _half_waves(heights, n=100, ripple=0.0):
    """Alternating-sign half-sines of the given heights; sample 0 of each is exactly 0
    and sample n/2 its crest. The ripple factor 1 − r sin²(8πj/n) is 1 at the crest and
    below 1 elsewhere, so each half-wave's largest |x| stays its height."""
    j = np.arange(n)
    shape = np.sin(np.pi * j / n) * (1 - ripple * np.sin(8 * np.pi * j / n) ** 2)
    shape[n // 2] = 1.0
    return np.concatenate([(-1) ** i * h * shape for i, h in enumerate(heights)])


def test_peak_counting_exact_percentages_with_ripple_and_discarded_ends():
    inner = [0.05, 0.12, 0.08, 0.21, 0.03, 0.15, 0.10, 0.25, 0.07, 0.18]  # g
    heights = [0.5, *inner, 0.5]  # the first and last half-waves are cut off
    a = _half_waves(heights, ripple=0.1) * G
    r = acc.peak_counting(a, [0.06, 0.11, 0.2])
    assert r["n_peaks"] == 10
    np.testing.assert_allclose(np.sort(r["peaks_g"]), np.sort(inner), rtol=1e-12)
    # by hand: > 0.06 g: 0.12 0.08 0.21 0.15 0.10 0.25 0.07 0.18 -> 8 of 10
    #          > 0.11 g: 0.12 0.21 0.15 0.25 0.18 -> 5;  > 0.2 g: 0.21 0.25 -> 2
    np.testing.assert_allclose(r["percent_exceeding"], [80.0, 50.0, 20.0], rtol=0, atol=1e-12)
    # the ripple makes more local maxima of |x| than half-waves: the definition matters
    ax = np.abs(a)
    local_max = np.count_nonzero((ax[1:-1] > ax[:-2]) & (ax[1:-1] >= ax[2:]))
    assert local_max >= 4 * len(heights)
    assert r["line"] is None and r["passed"] is None


def test_peak_counting_acceptance_line_pass_fail_per_level():
    inner = [0.05, 0.12, 0.08, 0.21, 0.03, 0.15, 0.10, 0.25, 0.07, 0.18]
    a = _half_waves([0.5, *inner, 0.5]) * G
    line = [(0.06, 90.0), (0.11, 40.0), (0.2, 20.0)]
    r = acc.peak_counting(a, [0.1], acceptance_line=line)
    # 80 % <= 90 % pass; 50 % > 40 % fail; 20 % <= 20 % pass
    assert [row["passed"] for row in r["line"]] == [True, False, True]
    assert [row["percent"] for row in r["line"]] == pytest.approx([80.0, 50.0, 20.0])
    assert r["passed"] is False
    assert acc.peak_counting(a, [0.1], acceptance_line=[(0.06, 90.0), (0.2, 20.0)])["passed"]


def test_peak_distribution_levels_are_strict_and_hysteresis_removes_noise():
    x = _half_waves([9.0, 2.0, 1.0, 3.0, 2.0, 9.0])
    r = acc.peak_distribution(x, [2.0])
    assert r["n_peaks"] == 4  # 2, 1, 3, 2 (ends discarded)
    assert r["percent_exceeding"][0] == pytest.approx(25.0)  # only 3 is above 2
    # noise flipping sign between the 1.0 and the -3.0 half-waves: +1e-3 joins the
    # positive one, -1e-3 and +1e-3 make two tiny half-waves, the last -1e-3 opens the
    # negative one: 6 peaks, 1 above 2...
    n = 100
    noisy = np.concatenate([x[: 3 * n], [1e-3, -1e-3, 1e-3, -1e-3], x[3 * n :]])
    r0 = acc.peak_distribution(noisy, [2.0])
    assert r0["n_peaks"] == 6 and r0["percent_exceeding"][0] == pytest.approx(100 / 6)
    # ...which a dead band of ±0.01 ignores
    r1 = acc.peak_distribution(noisy, [2.0], hysteresis=0.01)
    assert r1["n_peaks"] == 4 and r1["percent_exceeding"][0] == pytest.approx(25.0)


@pytest.mark.parametrize(
    "line, match",
    [
        ([(0.1, 50.0), (0.2, 60.0)], r"pair 1 \(0.2 g, 60 %\) allows more than pair 0"),
        ([(0.2, 50.0), (0.1, 40.0)], r"strictly increasing.*pair 1 \(0.1 g, 40 %\)"),
        ([(0.1, 50.0), (0.1, 40.0)], r"strictly increasing.*pair 1"),
        ([(0.1, 150.0)], r"pair 0 .*between 0 and 100 %"),
        ([(0.1, 50.0, 3)], r"pair 0 must be \(level_g, max_percent\)"),
        ([(0.1, float("nan"))], r"acceptance_line pair 0 percent must be finite"),
        ([], r"at least one"),
    ],
)
def test_acceptance_line_validation_names_the_offending_pair(line, match):
    a = _half_waves([0.5, 0.1, 0.2, 0.1, 0.5]) * G
    with pytest.raises(ParameterError, match=match):
        acc.peak_counting(a, [0.1], acceptance_line=line)


def test_peak_distribution_without_complete_half_wave_raises():
    with pytest.raises(ParameterError, match="no complete half-wave"):
        acc.peak_distribution(np.sin(np.linspace(0, 3, 100)), [0.5])


# ------------------------------------------------------------------ ride comfort


def test_nmv_of_constant_rms_white_signals():
    fs = 100.0
    rng = np.random.default_rng(3)
    n = int(300 * fs)
    signs = rng.choice([-1.0, 1.0], size=(3, n))  # white, and every block's RMS is 1
    ax, ay, az = 0.1 * signs[0], 0.2 * signs[1], 0.15 * signs[2]
    r = acc.comfort_nmv(ax, ay, az, fs)
    # each 5 s block's RMS is exactly the amplitude (to rounding of 500 squares,
    # < 1e-13 relative), so every percentile is too
    assert r["n_blocks"] == 60
    assert r["a95"] == pytest.approx((0.1, 0.2, 0.15), rel=1e-12)
    assert r["N_MV"] == pytest.approx(6 * math.sqrt(0.1**2 + 0.2**2 + 0.15**2), rel=1e-12)
    assert r["band"] == "comfortable"  # 1.62
    np.testing.assert_allclose(r["cc_y"], 0.2, rtol=1e-12)
    assert r["cc_t"][0] == pytest.approx(5.0 - 1 / fs)


def test_nmv_95th_percentile_of_block_rms_values_by_hand():
    fs, nb = 10.0, 50  # 5 s blocks of 50 samples
    rng = np.random.default_rng(4)
    levels = rng.permutation(np.arange(1.0, 21.0))  # block RMS values 1 .. 20, shuffled
    ay = np.concatenate([lv * rng.choice([-1.0, 1.0], nb) for lv in levels])
    ay = np.concatenate([ay, 1e3 * np.ones(25)])  # 2.5 s left over: not a block, unused
    zero = np.zeros(ay.size)
    r = acc.comfort_nmv(zero, ay, zero, fs, min_blocks=20)
    # 95th percentile of 20 sorted values, linear interpolation: position 0.95 * 19 =
    # 18.05 between the 19th (19) and 20th (20) values -> 19.05
    assert r["n_blocks"] == 20
    assert r["a95"][1] == pytest.approx(19.05, rel=1e-12)
    assert r["N_MV"] == pytest.approx(6 * 19.05, rel=1e-12)
    assert r["band"] == "very uncomfortable"


def test_nmv_short_record_raises_with_needed_duration():
    fs = 50.0
    a = np.ones(int(120 * fs))
    with pytest.raises(ParameterError, match=r"lasts 120 s.*60 blocks of 5 s = 300 s"):
        acc.comfort_nmv(a, a, a, fs)
    assert acc.comfort_nmv(a, a, a, fs, min_blocks=24)["n_blocks"] == 24


def test_continuous_comfort_step_in_level():
    fs, nb = 10.0, 50
    rng = np.random.default_rng(5)
    level = np.where(np.arange(400) < 200, 1.0, 2.0)
    a = level * rng.choice([-1.0, 1.0], 400)
    t, cc = acc.continuous_comfort(a, fs)
    i = np.arange(nb - 1, 400)  # window = samples i-49 .. i
    m = np.clip(i - 199, 0, nb)  # of which at level 2
    np.testing.assert_allclose(cc, np.sqrt(((nb - m) * 1.0 + m * 4.0) / nb), rtol=1e-12)
    np.testing.assert_allclose(t, i / fs)


def test_comfort_band_boundaries():
    assert acc.comfort_band(0.99) == "very comfortable"
    assert acc.comfort_band(1.0) == "comfortable"
    assert acc.comfort_band(3.9) == "medium"
    assert acc.comfort_band(4.0) == "uncomfortable"
    assert acc.comfort_band(5.0) == "very uncomfortable"


# ----------------------------------------------------------------------- spectra


def test_psd_of_sine_on_a_bin_integrates_to_half_amplitude_squared():
    fs, amp = 100.0, 3.0
    t = np.arange(10000) / fs
    f, p = acc.psd(amp * np.sin(2 * np.pi * 2.5 * t + 0.4), fs, segment=10.0)
    df = f[1] - f[0]
    assert df == pytest.approx(0.1)  # resolution 1 / segment
    assert f[np.argmax(p)] == pytest.approx(2.5)
    # 2.5 Hz is bin 25 of a 10 s segment: the periodic Hann window squared has
    # harmonics up to 2 bins only, so it does not correlate with cos(2ωt) (bin 50) and
    # Σ P df = mean of w²x² / mean of w² = A²/2 exactly, to rounding
    assert np.sum(p) * df == pytest.approx(amp**2 / 2, rel=1e-10)


def test_spectrogram_follows_a_frequency_switch():
    fs = 100.0
    t = np.arange(2000) / fs
    x = np.where(t < 10, 2.0 * np.sin(2 * np.pi * 5 * t), 1.5 * np.sin(2 * np.pi * 12 * t))
    f, tc, s = acc.spectrogram(x, fs, segment=2.0, overlap=0.5)
    # segments of 2 s every 1 s: centres 1, 2, ..., 19 s
    np.testing.assert_allclose(tc, np.arange(1.0, 20.0))
    before, after = tc + 1.0 <= 10.0, tc - 1.0 >= 10.0
    assert np.all(f[np.argmax(s[:, before], axis=0)] == 5.0)
    assert np.all(f[np.argmax(s[:, after], axis=0)] == 12.0)
    df = f[1] - f[0]
    # whole periods per segment on bins 10 and 24: Σ S df = A²/2 as for the PSD
    np.testing.assert_allclose(s[:, before].sum(axis=0) * df, 2.0, rtol=1e-10)
    np.testing.assert_allclose(s[:, after].sum(axis=0) * df, 1.125, rtol=1e-10)


def test_dominant_frequency_finds_hunting_frequency():
    fs = 200.0
    t = np.arange(0, 60, 1 / fs)
    rng = np.random.default_rng(6)
    x = np.sin(2 * np.pi * 4.3 * t) + 0.3 * rng.standard_normal(t.size)
    # 0.1 Hz resolution: the nearest line to 4.3 Hz
    assert acc.dominant_frequency(x, fs, 1.0, 10.0) == pytest.approx(4.3, abs=0.05)


# ------------------------------------------------------------------- bad input


def _good(n=2000, fs=500.0):
    t = np.arange(n) / fs
    return t, 20.0 * t, 1e3 * np.sin(2 * np.pi * 2 * t)


def test_bad_input_nan_names_argument_and_index():
    t, s, y = _good()
    y[17] = np.nan
    with pytest.raises(ParameterError, match=r"sumY must be finite \[N\]; sumY\[17\] = nan"):
        acc.track_shift_force_check(s, y, 500.0, 96e3)
    with pytest.raises(ParameterError, match=r"x must be finite"):
        acc.lowpass([1.0, np.inf, 2.0], 100.0)


def test_bad_input_shapes_name_argument():
    t, s, y = _good()
    with pytest.raises(ParameterError, match=r"sumY must be a 1-D array \[N\].*\(2, 1000\)"):
        acc.track_shift_force_check(s, y.reshape(2, 1000), 500.0, 96e3)
    with pytest.raises(ParameterError, match=r"Q must have 2000 samples.*\[N\], got 1999"):
        acc.yq_check(s, y, np.ones(1999), 500.0)
    with pytest.raises(ParameterError, match=r"az_wb must have"):
        acc.comfort_nmv(np.ones(100), np.ones(100), np.ones(99), 10.0, min_blocks=1)


def test_bad_input_window_longer_than_record():
    t, s, y = _good()  # 2000 samples at 500 Hz, 20 m/s: 0 .. 79.96 m
    with pytest.raises(
        ParameterError, match=r"window = 100 m is longer than the record, which spans 79.96 m"
    ):
        acc.stability_check(s, y, 500.0, 5.0, 96e3)
    with pytest.raises(ParameterError, match=r"segment = 10 s .* longer than the record"):
        acc.psd(y, 500.0, segment=10.0)
    with pytest.raises(ParameterError, match=r"window = 5 s is longer than the record"):
        acc.continuous_comfort(np.ones(20), 10.0)


def test_bad_input_non_increasing_s_and_nonuniform_t():
    t, s, y = _good()
    s[100] = s[99]
    with pytest.raises(ParameterError, match=r"s must be strictly increasing \[m\]; s\[100\]"):
        acc.track_shift_force_check(s, y, 500.0, 96e3)
    t, s, y = _good()
    t[50] += 1e-4
    with pytest.raises(ParameterError, match=r"fs_or_t must be uniformly spaced"):
        acc.track_shift_force_check(s, y, t, 96e3)


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: acc.lowpass(np.ones(100), 30.0, 20.0), r"fc must be below .* 15 Hz"),
        (lambda: acc.bandpass(np.ones(100), 100.0, 1.5), r"half_width must be below f0"),
        (lambda: acc.bandpass(np.ones(100), 20.0, 9.0), r"f0 \+ half_width must be below"),
        (lambda: acc.track_shift_limit(-5.0), r"axle_load_N must be > 0 \[N\], got -5"),
        (lambda: acc.nadal_limit(math.radians(95), 0.3), r"flange_angle_rad must be between"),
        (lambda: acc.nadal_limit(1.2, -0.1), r"mu must be >= 0"),
        (lambda: acc.sliding_mean([0, 1, 2, 3], [0, 1, 2, 3], 1.0, 0.0), r"step must be > 0"),
        (lambda: acc.psd(np.ones(1000), 100.0, segment=1.0, overlap=1.0), r"overlap must be"),
        (lambda: acc.bogie_acceleration_limit(70e3), r"bogie_mass_kg must be below 60000"),
        (
            lambda: acc.comfort_nmv([1.0] * 10, [1.0] * 10, [1.0] * 10, 1.0, min_blocks=0),
            r"min_blocks must be >= 1",
        ),
    ],
)
def test_bad_parameters_name_field_value_and_unit(call, match):
    with pytest.raises(ParameterError, match=match) as e:
        call()
    assert isinstance(e.value, RailmjError) and isinstance(e.value, ValueError)


def test_public_names():
    for name in acc.__all__:
        assert hasattr(acc, name), name
