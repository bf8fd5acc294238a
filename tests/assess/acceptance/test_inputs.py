"""railmj.assess.acceptance._inputs: bad signals and parameters are refused, naming the
argument, the value and the unit; and the package's public names."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railmj.assess import acceptance as acc
from railmj.core.errors import ParameterError, RailmjError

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
