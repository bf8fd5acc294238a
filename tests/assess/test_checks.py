"""railmj.assess.checks: the wheel-force and peak checks of a run, fed the right signals
on the right axis. Expected values are derived in the tests from first principles (a
pulse's integral, a signal of known peaks), never read from the module's own output."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from railmj import assess as A
from tests.assess.signals import lobes


def test_track_shift_force_of_a_known_pulse_on_the_wheelsets_distance_axis():
    """ΣY of one wheelset is a raised-cosine pulse of peak A over L = 0.5 m of track:
    its integral is A L / 2. A 2 m window that holds the whole pulse averages it to
    A L / (2 * 2 m) = A / 8, whatever the low-pass does to its shape (the zero-phase
    filter keeps the integral; at 2 m/s its impulse response spans centimetres, the
    window's margins are 0.25 m or more). The pulse sits 20.75-21.25 m along the
    wheelset's own position, i.e. the carbody position plus the wheelset's station."""
    fs, V, station, s0 = 1000.0, 2.0, 10.75, 10.75
    t = np.arange(0.0, 40.0 / V, 1.0 / fs)
    track_s = s0 + V * t  # the carbody centre's position
    s_w = track_s + station
    A_pk, L = 80e3, 0.5
    a = s_w[0] + 20.75
    u = (s_w - a) / L
    pulse = np.where((u >= 0) & (u <= 1), 0.5 * A_pk * (1 - np.cos(2 * np.pi * u)), 0.0)
    Q = np.full(t.size, 50e3)
    result = SimpleNamespace(
        time=t,
        track_s=track_s,
        signals={"sumY@1": pulse, "Y@L": pulse, "Y@R": pulse, "Q@L": Q, "Q@R": Q},
    )
    ws = [{"name": "1", "wheels": ("L", "R"), "station": station}]
    P = 95647.5
    out = A.wheel_force_checks(
        result, ws, {"1": P}, yq_limit=0.8, flange_angle_rad=math.radians(70.0), mu=0.32
    )
    d = out["sumY"]["1"]
    # trapezoid rule on 4 mm samples of a smooth pulse: relative error ~1e-5; the
    # filter's tails beyond the window margins are below 1e-6 of A
    assert d["max"] == pytest.approx(A_pk * L / 2.0 / 2.0, rel=1e-4)  # = A / 8
    # the windows holding the whole pulse start at 19.5, 20 or 20.5 m: centres 20.5-21.5
    assert s_w[0] + 20.5 - 1e-9 <= d["s_at_max"] <= s_w[0] + 21.5 + 1e-9
    assert d["limit"] == pytest.approx(10e3 + P / 3.0, rel=1e-15)
    # Y/Q towards the flange: the left wheel's +Y/Q sees the pulse, the right wheel's
    # -Y/Q sees only its negative (the largest towards its flange is ~0)
    assert out["yq"]["L"]["max"] == pytest.approx(A_pk / 8.0 / 50e3, rel=1e-4)
    assert abs(out["yq"]["R"]["max"]) < 1e-6
    tanf = math.tan(math.radians(70.0))
    assert out["yq"]["L"]["nadal"] == pytest.approx((tanf - 0.32) / (1 + 0.32 * tanf), rel=1e-14)


def test_peak_counting_of_a_known_signal_through_the_assessment():
    """Twenty complete half-waves whose peaks are 0.01, 0.03, 0.05, 0.07 g (five times
    each) between two small lobes that the ends may cut (discarded): 75 % of the peaks
    lie above 0.02 g, 50 % above 0.04 g, 25 % above 0.06 g, none above 0.08 g. The
    levels lie 0.01 g from every peak; the 10 Hz low-pass moves a 2 Hz lobe's peak by
    far less than that. Against the line (0.02 g, 80 %), (0.04 g, 40 %) the first level
    passes and the second fails."""
    amps = [0.004] + [0.01, 0.03, 0.05, 0.07] * 5 + [0.004]
    a = lobes(amps)
    line = A.check_acceptance_line([[0.02, 80.0], [0.04, 40.0]], "test")
    settings = {
        "levels": [0.02, 0.04, 0.06, 0.08],
        "hysteresis": 0.002,
        "lowpass": 10.0,
        "line": line,
    }
    res = A.peak_check({"floor": a}, 200.0, settings)["floor"]
    assert res["n_peaks"] == 20
    assert list(res["percent_exceeding"]) == [75.0, 50.0, 25.0, 0.0]
    assert [r["passed"] for r in res["line"]] == [True, False]
    assert res["passed"] is False
    # without the low-pass the peaks are the lobes' own maxima (to the sampling)
    raw = A.peak_check({"floor": a}, 200.0, {**settings, "lowpass": 0.0})["floor"]
    assert np.max(raw["peaks_g"]) == pytest.approx(0.07, rel=1e-3)
