"""railmj.assess.acceptance.stability: the stability sliding RMS and the bogie acceleration."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railmj.assess import acceptance as acc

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
