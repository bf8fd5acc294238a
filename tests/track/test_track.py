"""Tests of railmj.track: spectra against the reference tables, generators against
their spectra, the measured-CSV round trip and its errors, geometry, sums, registry.

Tolerances are stated next to each check with the reason for them.
"""

from __future__ import annotations

import importlib.metadata
import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from scipy import signal

import railmj.track.base as track_base
from railmj.core.errors import DataFileNotFoundError, ParameterError, TrackError
from railmj.track import (
    CHANNELS,
    SEED_AL,
    Curve,
    Kink,
    MeasuredTrack,
    RandomTrack,
    SpectralTrack,
    SumTrack,
    Track,
    TrackSample,
    cant_angle,
    cant_deficiency,
    erri_psd,
    fra_psd,
    h1_shaping,
    make_track,
    register_track_kind,
    rms_in_band,
    seed_lateral_psd,
    to_cycles_per_metre,
    track_kinds,
    write_measured_csv,
)

SPECTRAL_KINDS = ["erri-low", "erri-high"] + [f"fra-{c}" for c in range(1, 7)]

# Expected RMS [mm] from track.md: (psd, band) -> value.
RMS_TABLE = [
    ("erri-low", "vertical", (3, 25), 0.98),
    ("erri-low", "vertical", (1, 80), 2.07),
    ("erri-low", "vertical", (3, 150), 2.86),
    ("erri-high", "vertical", (3, 25), 1.61),
    ("erri-high", "vertical", (1, 80), 3.39),
    ("erri-high", "vertical", (3, 150), 4.69),
    ("erri-low", "lateral", (3, 25), 0.71),
    ("erri-low", "lateral", (1, 80), 1.50),
    ("erri-low", "lateral", (3, 150), 2.08),
    ("erri-high", "lateral", (3, 25), 1.21),
    ("erri-high", "lateral", (1, 80), 2.56),
    ("erri-high", "lateral", (3, 150), 3.53),
    ("fra-6", "vertical", (3, 25), 1.43),
    ("fra-4", "vertical", (3, 25), 5.69),
]


def _psd(kind: str, channel: str):
    if kind.startswith("erri"):
        level = kind.split("-")[1]
        return lambda w: erri_psd(w, channel, level)
    return lambda w: fra_psd(w, channel, int(kind.split("-")[1]))


def _mean_square(track, channel: str) -> float:
    """Mean square over one period [0, L) of the stored grid (drops the s = L node)."""
    _, x = track.realisation(channel)
    return float(np.mean(x[:-1] ** 2))


# --- spectra against the reference -------------------------------------------------------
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


# --- generators against their spectra ----------------------------------------------------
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


# --- reproducibility, sampling ---------------------------------------------------------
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


def test_describe_rebuilds_identical_tracks(tmp_path):
    path = tmp_path / "m.csv"
    s = np.linspace(0.0, 50.0, 201)
    write_measured_csv(path, s, make_track({"kind": "erri-low", "length": 200.0}).sample(s))
    configs = [
        {"kind": "random", "length": 500.0, "seed": 3, "h1": True, "speed": 20.0},
        {"kind": "fra-3", "length": 500.0, "seed": 1, "n_harmonics": 100},
        {"kind": "measured", "path": str(path)},
        {"kind": "curve", "radius": -300.0, "cant": 0.05, "transition_in": 30.0,
         "steady": 60.0, "transition_out": 30.0},
        {"kind": "kink", "amplitude": 0.0117, "start": 10.0, "length": 6.0},
        {"kind": "sum", "tracks": [{"kind": "kink", "amplitude": 0.01, "start": 1.0,
                                    "length": 2.0}, {"kind": "erri-high", "length": 300.0}]},
    ]  # fmt: skip
    x = np.linspace(0.0, 50.0, 333)
    for config in configs:
        track = make_track(config)
        described = track.describe()
        rebuilt = make_track(json.loads(json.dumps(described)))
        assert rebuilt.describe() == described
        for name in TrackSample.__dataclass_fields__:
            assert_array_equal(getattr(track.sample(x), name), getattr(rebuilt.sample(x), name))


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


# --- value and key validation --------------------------------------------------------------
@pytest.mark.parametrize(
    ("config", "error", "pattern"),
    [
        ({"kind": "erri-high", "length": -5.0}, ParameterError, r"erri-high.length.*\[m\].*-5"),
        ({"kind": "erri-high", "length": "6000"}, ParameterError, "erri-high.length"),
        ({"kind": "erri-high", "length": 100.0}, ParameterError, "wavelength_max = 150"),
        ({"kind": "fra-2", "wavelength_min": 30.0, "wavelength_max": 20.0}, ParameterError,
         "wavelength_min must be <"),
        ({"kind": "fra-2", "grid_step": 1.0}, ParameterError, r"grid_step must be <= .*0.375"),
        ({"kind": "fra-2", "seed": -1}, ParameterError, "fra-2.seed"),
        ({"kind": "fra-2", "seed": 1.5}, ParameterError, "fra-2.seed"),
        ({"kind": "fra-2", "n_harmonics": 10**6}, ParameterError, "n_harmonics must be between"),
        ({"kind": "fra-2", "channels": ["lateral", "roll"]}, TrackError, "roll"),
        ({"kind": "fra-2", "evaluation": "fast"}, TrackError, "evaluation"),
        ({"kind": "random", "h1": True}, TrackError, "speed"),
        ({"kind": "random", "speed": 30.0}, TrackError, "h1 = true"),
        ({"kind": "random", "al": 0.0}, ParameterError, r"random.al must be > 0 \[m\]"),
        ({"kind": "random", "wavelength": 3.0}, TrackError, "unknown key 'wavelength'.*'random'"),
        ({"kind": "kink", "amplitude": 11.7, "start": 0.0, "length": 6.0}, ParameterError,
         r"kink.amplitude.*\[m\]"),
        ({"kind": "kink", "amplitude": 0.01, "start": 0.0}, TrackError,
         "kind 'kink' requires key 'length'"),
        ({"kind": "curve", "radius": 0.0, "transition_in": 1.0, "steady": 1.0,
          "transition_out": 1.0}, ParameterError, "curve.radius"),
        ({"kind": "curve", "radius": 100.0, "cant": 100.0, "transition_in": 1.0,
          "steady": 1.0, "transition_out": 1.0}, ParameterError, r"curve.cant.*rad"),
        ({"kind": "curve", "radius": 100.0, "transition_in": 0.0, "steady": 1.0,
          "transition_out": 1.0}, ParameterError, "curve.transition_in must be > 0"),
        ({"kind": "curve", "radius": 100.0, "speed": 10.0, "times": [1, 2, 3]}, TrackError,
         "got 3 values"),
        ({"kind": "curve", "radius": 100.0, "speed": 10.0, "times": [1, 1, 1, 1],
          "steady": 3.0}, TrackError, "unknown key 'steady'"),
        ({"kind": "sum", "tracks": []}, TrackError, "at least one"),
    ],
)  # fmt: skip
def test_bad_configs(config, error, pattern):
    with pytest.raises(error, match=pattern):
        make_track(config)


def test_no_psd_for_deterministic_kinds():
    kink = Kink(amplitude=0.01, start=0.0, length=2.0)
    assert not kink.has_psd
    with pytest.raises(TrackError, match="no PSD"):
        kink.lateral_psd(np.array([1.0]))


# --- measured CSV ---------------------------------------------------------------------------
def test_measured_round_trip_is_bit_exact(tmp_path):
    rng = np.random.default_rng(1)
    s = np.cumsum(rng.uniform(0.1, 0.4, 400))  # non-uniform spacing
    smp = make_track({"kind": "erri-high", "length": 200.0, "seed": 4}).sample(s)
    # Awkward doubles: subnormal, signed zero, values whose ×1000 is inexact.
    special = np.array([5e-324, -0.0, 0.1, 1 / 3, -2.2250738585072014e-308, 123.456e-9])
    lat = smp.lateral.copy()
    lat[: special.size] = special
    smp = TrackSample(lat, *(getattr(smp, f) for f in list(TrackSample.__dataclass_fields__)[1:]))
    path = tmp_path / "track.csv"
    write_measured_csv(path, s, smp)
    track = MeasuredTrack(path)
    s_back, _ = track.realisation()
    assert_array_equal(s_back, s)
    for ch in CHANNELS:
        got = track.realisation(ch)[1]
        assert_array_equal(got, getattr(smp, ch), err_msg=ch)
        assert_array_equal(np.signbit(got), np.signbit(getattr(smp, ch)), err_msg=ch)
    # The interpolant passes through the rows and has a continuous slope.
    assert_array_equal(track.sample(s[[0, -1]]).vertical, smp.vertical[[0, -1]])
    with pytest.raises(TrackError, match="defined for s in"):
        track.sample(s[-1] + 0.01)
    assert not list(tmp_path.glob("*.tmp"))


def test_measured_missing_columns_are_zero_and_uniform_grid(tmp_path):
    path = tmp_path / "m.csv"
    s = np.arange(0, 41) * 0.25
    rows = "\n".join(f"{float(x)!r},{math.sin(x)}" for x in s)
    path.write_text(f"# recorded 2024\n# units: m, mm\ns,lateral_mm\n{rows}\n\n")
    track = make_track({"kind": "measured", "path": str(path)})
    assert track._uniform
    smp = track.sample(np.array([1.1, 3.3]))
    assert_array_equal(smp.vertical, 0.0)
    assert_array_equal(smp.cross_level, 0.0)
    # Spline error of sin (in mm) on a 0.25 m grid: <= 5/384 h^4 = 5e-5 mm in value and
    # ~h^3/24 = 7e-4 mm in slope away from the ends; x1e-3 for metres.
    assert_allclose(smp.lateral, np.sin([1.1, 3.3]) * 1e-3, atol=1e-7)
    assert_allclose(smp.lateral_ds, np.cos([1.1, 3.3]) * 1e-3, atol=1e-6)


@pytest.mark.parametrize(
    ("text", "pattern"),
    [
        ("", "no header row"),
        ("s,lateral_mm\n0,1\n", "at least 2 data rows"),
        ("s,lateral\n0,1\n1,2\n", "line 1: unknown column 'lateral'"),
        ("x,lateral_mm\n0,1\n1,2\n", "unknown column 'x'"),
        ("lateral_mm,vertical_mm\n0,1\n1,2\n", "missing column 's'"),
        ("s,gauge_mm,gauge_mm\n0,1,1\n1,2,2\n", "duplicated column 'gauge_mm'"),
        ("s\n0\n1\n", "needs at least one of"),
        ("s,lateral_mm\n0,1\n1,abc\n2,3\n", "line 3, column 'lateral_mm': not a number: 'abc'"),
        ("s,vertical_mm\n0,1\n1,nan\n", "line 3, column 'vertical_mm': value must be finite"),
        ("s,vertical_mm\n0,1\ninf,1\n", "line 3, column 's': value must be finite"),
        ("s,lateral_mm\n0,1\n1,2,3\n", "line 3: expected 2 cells"),
        ("# c\ns,lateral_mm\n0,1\n1,2\n1,3\n", "line 5: s must be strictly increasing"),
        ("s,lateral_mm\n0,1\n2,2\n1,3\n", "line 4: s must be strictly increasing"),
    ],
)
def test_measured_malformed(tmp_path, text, pattern):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(TrackError, match=pattern):
        MeasuredTrack(path)


def test_measured_missing_file(tmp_path):
    path = tmp_path / "nowhere" / "track.csv"
    with pytest.raises(DataFileNotFoundError, match="nowhere"):
        make_track({"kind": "measured", "path": str(path)})
    assert issubclass(DataFileNotFoundError, FileNotFoundError)


# --- geometry -------------------------------------------------------------------------------
def test_curve_from_times_matches_lengths():
    v, radius, cant = 20.0, -500.0, 0.08
    timed = Curve.from_times(v, [2, 1, 6, 1], radius=radius, cant=cant)
    by_length = make_track(
        {"kind": "curve", "radius": radius, "cant": cant, "straight_in": 40.0,
         "transition_in": 20.0, "steady": 120.0, "transition_out": 20.0}
    )  # fmt: skip
    by_config = make_track(
        {"kind": "curve", "radius": radius, "cant": cant, "speed": v, "times": [2, 1, 6, 1]}
    )
    assert timed.describe() == by_length.describe() == by_config.describe()
    k = 1 / radius
    s = np.array([0.0, 39.9, 50.0, 60.0, 100.0, 180.0, 190.0, 200.0, 1e4, -5.0])
    smp = timed.sample(s)
    # Exact piecewise-linear values (rtol 1e-14: a few roundings of s/length).
    assert_allclose(smp.curvature, [0, 0, k / 2, k, k, k, k / 2, 0, 0, 0], rtol=1e-14, atol=0)
    assert_allclose(smp.cant, np.sign(radius) * cant * smp.curvature / k, rtol=1e-14)
    assert_allclose(
        smp.curvature_ds, [0, 0, k / 20, 0, 0, -k / 20, -k / 20, 0, 0, 0], rtol=1e-14, atol=0
    )
    assert_array_equal(smp.lateral, 0.0)
    assert timed.length == pytest.approx(200.0)


def test_curve_reference_case_cant_deficiency():
    # track.md: R = 200 m, 100 mm cant, 18 m/s -> ~150 mm deficiency, 1:400 gradient.
    cant = cant_angle(0.100)
    curve = Curve(radius=200.0, cant=cant, transition_in=40.0, steady=100.0, transition_out=40.0)
    assert cant_deficiency(18.0, 200.0, cant) == pytest.approx(0.150, abs=0.003)
    height_gradient = 1.5 * math.sin(curve.sample(40.0).cant) / 40.0
    assert height_gradient == pytest.approx(1 / 400)
    # curvature_ds is the exact slope of curvature (central difference on a line).
    e = 1e-3
    s = np.array([10.0, 150.0, 170.0])
    fd = (curve.sample(s + e).curvature - curve.sample(s - e).curvature) / (2 * e)
    assert_allclose(curve.sample(s).curvature_ds, fd, rtol=1e-9)


def test_kink_peak_and_slope():
    kink = make_track({"kind": "kink", "amplitude": 0.0117, "start": 100.0, "length": 6.0})
    s = np.array([99.0, 100.0, 101.5, 103.0, 104.5, 106.0, 107.0])
    smp = kink.sample(s)
    assert_allclose(smp.lateral, [0, 0, 0.00585, 0.0117, 0.00585, 0, 0], rtol=1e-14, atol=1e-18)
    slope = 0.0117 / 3.0  # ≈ 0.0039 rad, the reference gradient
    assert_allclose(smp.lateral_ds, [0, slope, slope, -slope, -slope, 0, 0], rtol=1e-14)
    assert slope == pytest.approx(0.0039)


# --- sums and registry ------------------------------------------------------------------------
def test_sum_adds_channels():
    curve = Curve(radius=600.0, cant=0.085, transition_in=50.0, steady=500.0, transition_out=50.0)
    kink = Kink(amplitude=0.0117, start=200.0, length=6.0)
    rand = make_track({"kind": "erri-low", "length": 1000.0, "seed": 2})
    total = make_track({"kind": "sum", "tracks": [curve.describe(), kink.describe(),
                                                   rand.describe()]})  # fmt: skip
    s = np.linspace(0.0, 1000.0, 501)
    parts = [t.sample(s) for t in (curve, kink, rand)]
    for name in TrackSample.__dataclass_fields__:
        assert_array_equal(getattr(total.sample(s), name), sum(getattr(p, name) for p in parts))
    assert total.s_range == (0.0, 1000.0)
    assert not total.has_psd
    both = rand + make_track({"kind": "erri-low", "length": 2000.0, "seed": 3})
    assert isinstance(both, SumTrack) and both.has_psd and both.s_range == (0.0, 1000.0)
    w = np.array([0.5])
    assert_allclose(both.lateral_psd(w), 2 * rand.lateral_psd(w), rtol=1e-15)


def test_unknown_kind_lists_known_kinds():
    with pytest.raises(TrackError, match="unknown track kind 'erri-medium'.*erri-high.*kink"):
        make_track({"kind": "erri-medium"})
    with pytest.raises(TrackError, match="'kind' key"):
        make_track({"length": 3.0})
    kinds = track_kinds()
    for kind in ["random", "measured", "curve", "kink", "sum", *SPECTRAL_KINDS]:
        assert kind in kinds


class _Flat(Track):
    kind = "flat"

    def __init__(self, offset: float) -> None:
        self.offset = offset

    def sample(self, s):
        z = np.zeros(np.shape(s))
        return TrackSample(z + self.offset, z, z, z, z, z, z, z)

    def describe(self):
        return {"kind": "flat", "offset": self.offset}


class _FakeEntryPoint:
    name = "flat"
    value = "fake_plugin:make_flat"

    def load(self):
        return lambda config: _Flat(**config)


def test_entry_point_discovery(monkeypatch):
    monkeypatch.setattr(track_base, "_REGISTRY", dict(track_base._REGISTRY))
    calls = []

    def fake_entry_points(*, group):
        calls.append(group)
        return [_FakeEntryPoint()]

    monkeypatch.setattr(importlib.metadata, "entry_points", fake_entry_points)
    track = make_track({"kind": "flat", "offset": 0.002})
    assert calls == ["railmj.tracks"]
    assert track.sample([1.0, 2.0]).lateral.tolist() == [0.002, 0.002]
    assert "flat" in track_kinds()
    with pytest.raises(TrackError, match="already registered"):
        register_track_kind("flat", lambda config: _Flat(0.0))


def test_broken_entry_point_warns_and_keeps_builtins(monkeypatch):
    monkeypatch.setattr(track_base, "_REGISTRY", dict(track_base._REGISTRY))

    class Broken:
        name, value = "broken", "nowhere:thing"

        def load(self):
            raise ImportError("no module named nowhere")

    monkeypatch.setattr(importlib.metadata, "entry_points", lambda *, group: [Broken()])
    with pytest.warns(RuntimeWarning, match="broken"):
        kinds = track_kinds()
    assert "kink" in kinds and "broken" not in kinds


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
