"""railmj.assess.acceptance.limits: the force limits, the track-shift force and Y/Q checks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railmj.assess import acceptance as acc
from railmj.core.errors import ParameterError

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
