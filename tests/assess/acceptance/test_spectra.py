"""railmj.assess.acceptance.spectra: PSD, spectrogram and dominant frequency."""

from __future__ import annotations

import numpy as np
import pytest

from railmj.assess import acceptance as acc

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
