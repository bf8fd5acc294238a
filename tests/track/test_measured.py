"""railmj.track.measured: the measured-CSV round trip (bit for bit), missing channels,
and the errors of a malformed or missing file.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from railmj.core.errors import DataFileNotFoundError, TrackError
from railmj.track import (
    CHANNELS,
    MeasuredTrack,
    TrackSample,
    make_track,
    write_measured_csv,
)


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
