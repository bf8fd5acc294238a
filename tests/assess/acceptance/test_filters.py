"""railmj.assess.acceptance.filters: the zero-phase low-pass and band-pass."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railmj.assess import acceptance as acc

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
