"""railmj.track.spectra: the ERRI, FRA and seed spectra against the reference tables
(the RMS in a band, published values per cycle), the H1 shaping's limits.

Tolerances are stated next to each check with the reason for them.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from railmj.track.spectra import (
    SEED_AL,
    erri_psd,
    fra_psd,
    h1_shaping,
    rms_in_band,
    seed_lateral_psd,
    to_cycles_per_metre,
)
from tests.track.published import RMS_TABLE


def _psd(kind: str, channel: str):
    if kind.startswith("erri"):
        level = kind.split("-")[1]
        return lambda w: erri_psd(w, channel, level)
    return lambda w: fra_psd(w, channel, int(kind.split("-")[1]))


@pytest.mark.parametrize(("kind", "channel", "band", "rms_mm"), RMS_TABLE)
def test_rms_in_band_matches_table(kind, channel, band, rms_mm):
    # The table has 3 significant figures: rounding alone is up to 0.5 % (0.98 mm),
    # so 2 % checks the formula, units, k and the one-sided convention.
    got = rms_in_band(_psd(kind, channel), *band) * 1e3
    assert got == pytest.approx(rms_mm, rel=0.02), f"RMS {kind} {channel} {band} m"


def test_erri_high_published_values_per_cycle():
    # Published to 3-4 significant figures: 1e-3 relative covers that rounding.
    f = 0.1
    lat = to_cycles_per_metre(_psd("erri-high", "lateral"), f)
    vert = to_cycles_per_metre(_psd("erri-high", "vertical"), f)
    assert lat == pytest.approx(6.16e-6, rel=1e-3)
    assert vert == pytest.approx(1.086e-5, rel=1e-3)


def test_seed_psd_and_white_velocity():
    # S(fs) = Al/fs² per cycle/m; at speed V the velocity PSD is 4π² Al V per Hz.
    fs = np.array([0.02, 0.1, 0.7])
    assert_allclose(to_cycles_per_metre(seed_lateral_psd, fs), SEED_AL / fs**2, rtol=1e-14)
    v = 30.0
    f_t = np.array([0.5, 3.0, 15.0])  # Hz
    s_disp_time = to_cycles_per_metre(seed_lateral_psd, f_t / v) / v  # m²/Hz
    assert_allclose((2 * np.pi * f_t) ** 2 * s_disp_time, 4 * np.pi**2 * SEED_AL * v, rtol=1e-12)


def test_h1_shaping_limits():
    # G = s H1(s): DC gain 14.42/24.07, high-frequency gain 21.69 (exact rationals).
    assert abs(h1_shaping(1e-9)) == pytest.approx(14.42 / 24.07, rel=1e-8)
    assert abs(h1_shaping(1e9)) == pytest.approx(21.69, rel=1e-6)
