"""railmj.track.random_tracks: the generated tracks against their spectra (band
integrals, the published RMS, Welch estimates, the H1-shaped realisation), seeds,
grid interpolation and sampling.

Tolerances are stated next to each check with the reason for them.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from scipy import signal

from railmj.core.errors import TrackError
from railmj.track import (
    CHANNELS,
    SEED_AL,
    RandomTrack,
    SpectralTrack,
    TrackSample,
    erri_psd,
    h1_shaping,
    make_track,
    rms_in_band,
)
from tests.track.published import RMS_TABLE, SPECTRAL_KINDS


def _mean_square(track, channel: str) -> float:
    """Mean square over one period [0, L) of the stored grid (drops the s = L node)."""
    _, x = track.realisation(channel)
    return float(np.mean(x[:-1] ** 2))


@pytest.mark.parametrize("kind", SPECTRAL_KINDS)
def test_spectral_track_mean_square_equals_band_integral(kind):
    # Lattice harmonics are orthogonal over [0, L] and each bin carries the exact PSD
    # integral, so the mean square over the track equals the band integral up to
    # rounding and 8-point Gauss-Legendre per lattice cell (both < 1e-10); the brief's
    # 5 % is the outer bound, 1e-8 is what the construction guarantees.
    track = make_track({"kind": kind, "length": 5000.0, "seed": 11})
    for ch in CHANNELS:
        target = rms_in_band(track.spectrum.psd[ch], 3.0, 150.0) ** 2
        assert _mean_square(track, ch) == pytest.approx(target, rel=1e-8), f"{kind} {ch}"
        assert _mean_square(track, ch) == pytest.approx(target, rel=0.05)


@pytest.mark.parametrize(("kind", "channel", "band", "rms_mm"), RMS_TABLE)
def test_generated_rms_matches_table(kind, channel, band, rms_mm):
    # Same 2 % as the formula check: the realisation reproduces the band integral.
    track = make_track(
        {
            "kind": kind,
            "length": 6000.0,
            "seed": 5,
            "wavelength_min": band[0],
            "wavelength_max": band[1],
            "channels": [channel],
        }
    )
    assert math.sqrt(_mean_square(track, channel)) * 1e3 == pytest.approx(rms_mm, rel=0.02)


@pytest.mark.parametrize("h1", [False, True])
def test_random_track_mean_square(h1):
    extra = {"h1": True, "speed": 40.0} if h1 else {}
    track = make_track({"kind": "random", "length": 5000.0, "seed": 2, **extra})
    target = rms_in_band(track.lateral_psd, 1.0, 100.0) ** 2
    assert _mean_square(track, "lateral") == pytest.approx(target, rel=1e-8)
    if not h1:
        # Al/fs² over 1-100 m: ∫ 2π Al/Ω² dΩ = Al (100 - 1) m exactly.
        assert target == pytest.approx(SEED_AL * 99.0, rel=1e-9)


def _welch_band_ratios(track, channel, bands, segment):
    """Welch band power / analytic band power, and the Gaussian relative std of each.

    For a Hann window with 50 % overlap the variance of a Welch estimate is about
    1.06/K (K segments, Welch 1967) and adjacent Hann bins correlate 0.25 in power, so
    the mean over n bins has relative variance ≈ 1.6/(K n).  Harmonics with fixed
    amplitudes scatter less than a Gaussian process, so this bound is conservative.
    """
    s, x = track.realisation(channel)
    h = s[1] - s[0]
    x = x[:-1]
    nper = int(round(segment / h))
    f, p = signal.welch(x, fs=1 / h, window="hann", nperseg=nper, noverlap=nper // 2)
    w, psd = 2 * np.pi * f, p / (2 * np.pi)  # per cycle/m -> per rad/m
    dw = w[1] - w[0]
    k = (len(x) - nper) // (nper // 2) + 1
    out = []
    for lo, hi in bands:
        m = (w >= lo) & (w < hi)
        grid = np.linspace(w[m][0] - dw / 2, w[m][-1] + dw / 2, 4001)
        ref = np.trapezoid(track.psd(channel, grid), grid)
        out.append((psd[m].sum() * dw / ref, math.sqrt(1.6 / (k * m.sum()))))
    return out


@pytest.mark.parametrize(
    ("config", "channels", "bands"),
    [
        ({"kind": "random", "seed": 4}, ["lateral"], [(0.2, 0.5), (0.5, 1.5), (1.5, 5.0)]),
        (
            {"kind": "random", "seed": 4, "h1": True, "speed": 50.0},
            ["lateral"],
            [(0.2, 0.5), (0.5, 1.5), (1.5, 5.0)],
        ),
        ({"kind": "erri-high", "seed": 8}, CHANNELS, [(0.2, 0.5), (0.5, 1.0), (1.0, 2.0)]),
        ({"kind": "fra-5", "seed": 8}, CHANNELS, [(0.2, 0.5), (0.5, 1.0), (1.0, 2.0)]),
    ],
)
def test_welch_psd_shape(config, channels, bands):
    # 20 km realisation, 300 m segments (Ω resolution 0.021 rad/m): bands start at
    # >= 10 bins from DC so the Hann smoothing bias of the steep spectra is ~1 %;
    # tolerance 4 standard deviations of the Welch estimate (see helper).
    track = make_track({**config, "length": 20000.0})
    for ch in channels:
        for (lo, hi), (ratio, sigma) in zip(
            bands, _welch_band_ratios(track, ch, bands, 300.0), strict=True
        ):
            assert abs(ratio - 1) < 4 * sigma, f"{config['kind']} {ch} [{lo}, {hi}] rad/m"


def test_h1_realisation_is_the_filtered_unshaped_track():
    # Time-domain check of the normalisation: the unshaped track at V through
    # G(s) = s H1(s) (lsim, linear between samples) must give the shaped track.
    # lsim's linear interpolation of the input is off by ≤ (Ω dt V)²/8 of a
    # harmonic (0.5 % at the 1 m end, where the amplitude is smallest); |G| varies
    # by ~1 % across a lattice bin, but with one harmonic per bin the frequency is
    # the bin centre, so the bin power differs from |G(Ω_k)|² × unshaped power only
    # at second order (~1e-4).  Observed RMS error 2e-4; tolerance 1e-3.  The first
    # 20 s (16 time constants of the slowest pole, 0.806 rad/s) are the filter's
    # transient and are skipped.
    v = 50.0
    plain = RandomTrack(seed=3, length=3000.0)
    shaped = RandomTrack(seed=3, length=3000.0, h1=True, speed=v)
    s, x = plain.realisation()
    _, y = shaped.realisation()
    t = s / v
    _, y_lsim, _ = signal.lsim(signal.lti([21.69, 105.6, 14.42], [1, 30.64, 24.07]), x, t)
    m = t > 20.0
    err = np.sqrt(np.mean((y_lsim[m] - y[m]) ** 2)) / np.sqrt(np.mean(y[m] ** 2))
    assert err < 1e-3
    w = np.array([0.1, 1.0, 5.0])
    assert_allclose(
        shaped.lateral_psd(w),
        np.abs(h1_shaping(v * w)) ** 2 * 2 * np.pi * SEED_AL / w**2,
        rtol=1e-12,
    )


def test_psd_is_zero_outside_band_and_for_missing_channels():
    track = make_track({"kind": "erri-low", "length": 1000.0, "channels": ["vertical"]})
    w = np.array([0.01, 1.0, 3.0])  # below, inside, above the 3-150 m band
    got = track.psd("vertical", w)
    assert got[0] == 0 and got[2] == 0 and got[1] == erri_psd(1.0, "vertical", "low")
    assert_array_equal(track.lateral_psd(w), 0.0)
    assert_array_equal(track.sample([1.0, 2.0]).lateral, 0.0)


def test_seed_reproducible_and_seeds_differ():
    a = make_track({"kind": "erri-high", "length": 2000.0, "seed": 7})
    b = make_track({"kind": "erri-high", "length": 2000.0, "seed": 7})
    c = make_track({"kind": "erri-high", "length": 2000.0, "seed": 8})
    s = np.linspace(0, 2000, 777)
    for ch in CHANNELS:
        assert_array_equal(getattr(a.sample(s), ch), getattr(b.sample(s), ch))
        assert not np.allclose(getattr(a.sample(s), ch), getattr(c.sample(s), ch))
    # Channels use independent streams: generating one alone leaves its harmonics and
    # grid unchanged; interpolated samples may differ in the last bit only (the
    # interpolation sums a different number of columns at once).
    alone = make_track({"kind": "erri-high", "length": 2000.0, "seed": 7, "channels": ["gauge"]})
    assert_array_equal(alone.realisation("gauge")[1], a.realisation("gauge")[1])
    assert_allclose(alone.sample(s).gauge, a.sample(s).gauge, rtol=1e-13, atol=1e-20)
    # Channels are not copies of one another.
    assert abs(np.corrcoef(a.sample(s).lateral, a.sample(s).vertical)[0, 1]) < 0.3


def test_grid_interpolation_agrees_with_direct_harmonic_sum():
    # Cubic Hermite with exact node slopes: |value error| ≤ h⁴/384 max|x''''| and
    # |slope error| ≤ √3 h³/216 max|x''''| (Birkhoff-Priver), with
    # max|x''''| ≤ Σ a Ω⁴; a factor 2 covers rounding.
    grid = make_track({"kind": "erri-high", "length": 1500.0, "seed": 9})
    direct = make_track({"kind": "erri-high", "length": 1500.0, "seed": 9, "evaluation": "direct"})
    s = np.random.default_rng(0).uniform(0.0, 1500.0, 500)
    a, b = grid.sample(s), direct.sample(s)
    h = grid.grid_spacing
    for ch in CHANNELS:
        harm = grid.harmonics[ch]
        d4 = float(np.sum(harm.amplitude * harm.omega**4))
        assert np.max(np.abs(getattr(a, ch) - getattr(b, ch))) <= 2 * h**4 / 384 * d4, ch
    d4 = float(np.sum(grid.harmonics["lateral"].amplitude * grid.harmonics["lateral"].omega ** 4))
    bound = 2 * math.sqrt(3) * h**3 / 216 * d4
    assert np.max(np.abs(a.lateral_ds - b.lateral_ds)) <= bound


def test_lateral_ds_is_the_derivative_of_lateral():
    # Central difference with step 1e-4 m: truncation ~ (1e-4)² |x'''| and rounding
    # ~ 1e-16 |x| / 1e-4, both below 1e-8 m/m against slopes of order 1e-3.
    track = make_track({"kind": "random", "length": 400.0, "seed": 1})
    s = np.linspace(1.0, 399.0, 301)
    e = 1e-4
    fd = (track.sample(s + e).lateral - track.sample(s - e).lateral) / (2 * e)
    assert_allclose(track.sample(s).lateral_ds, fd, atol=1e-8)


def test_sample_shapes_and_range():
    track = make_track({"kind": "erri-low", "length": 300.0})
    assert track.sample(3.0).lateral.shape == ()
    smp = track.sample(np.full((2, 3), 4.0))
    assert all(getattr(smp, f).shape == (2, 3) for f in TrackSample.__dataclass_fields__)
    assert_array_equal(smp.curvature, 0.0)
    # The realisation has period L; both ends are inside the defined range.
    assert track.sample(0.0).vertical == track.sample(300.0).vertical
    for bad in (-0.1, 300.5, np.nan):
        with pytest.raises(TrackError, match=r"defined for s in \[0.0, 300.0\] m"):
            track.sample([1.0, bad])
    with pytest.raises(TrackError, match="defined for s"):
        track.sample(np.r_[np.ones(40), 1e4])  # the vectorised check, not the tiny one


def test_spectral_track_python_api_matches_config():
    a = SpectralTrack("fra-4", length=800.0, seed=2)
    b = make_track({"kind": "fra-4", "length": 800.0, "seed": 2})
    assert_array_equal(a.realisation("vertical")[1], b.realisation("vertical")[1])
    assert isinstance(make_track({"kind": "random", "length": 200.0}), RandomTrack)


def test_next_fast_len_is_scipys_rule():
    """The generated tracks' grid length follows scipy.fft.next_fast_len (complex),
    re-implemented so that a run does not import scipy.fft."""
    import scipy.fft

    from railmj.track.random_tracks import _next_fast_len

    for n in [*range(1, 3000), 96001, 250_007, 1_000_003]:
        assert _next_fast_len(n) == scipy.fft.next_fast_len(n), n
