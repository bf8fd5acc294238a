"""railmj.sim.metrics: the EN 12299 weightings against the ISO 2631-1 table and their
closed-form plateaus, the weighted RMS of a sine, and the run summary of synthetic
signals whose RMS, peaks, means, Y/Q and track-shift force are known in closed form."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from railmj.contact.damage import rcf_damage
from railmj.core import keys
from railmj.sim.metrics import SUMMARY_UNITS, en12299, summarise, weighted_rms

#: ISO 2631-1:1997 Table 3, Wd weighting factors (x 1000) at one-third-octave centres
ISO_WD = {0.5: 853, 1.0: 1011, 2.0: 890, 4.0: 512, 8.0: 253, 16.0: 125, 31.5: 63.2, 80.0: 21.1}


def test_wd_equals_the_iso_table():
    f = np.array(list(ISO_WD))
    np.testing.assert_allclose(en12299(f, "Wd") * 1000, list(ISO_WD.values()), rtol=6e-3)


def test_wb_plateaus_are_the_upward_steps_limits():
    """Wb's upward step is K below f5 = 2.5 Hz and K (f6/f5)² above f6 = 4 Hz: the
    weighting sits near 0.4 at 1 Hz and near 0.4 (4/2.5)² = 1.024 at 8 Hz."""
    assert en12299(1.0, "Wb") == pytest.approx(0.4, rel=0.05)
    assert en12299(8.0, "Wb") == pytest.approx(0.4 * (4.0 / 2.5) ** 2, rel=0.02)
    # band limits: high-pass at 0.4 Hz and low-pass at 100 Hz, second order
    for kind in ("Wd", "Wb", "Wc"):
        lo, hi = en12299(np.array([0.004, 0.04]), kind), en12299(np.array([1e3, 1e4]), kind)
        assert lo[0] / lo[1] == pytest.approx(1e-2, rel=0.02)
        assert hi[1] / hi[0] < 2e-2


@pytest.mark.parametrize("kind", ["Wd", "Wb"])
@pytest.mark.parametrize("f0", [0.5, 1.0, 4.0, 10.0])
def test_weighted_rms_of_a_sine(kind, f0):
    """A sine of amplitude A over whole periods (plus an offset, removed): RMS
    A |W(f0)| / sqrt(2)."""
    dt, T, A = 5e-3, 20.0, 0.3
    t = np.arange(int(round(T / dt))) * dt
    a = 0.7 + A * np.sin(2 * np.pi * f0 * t + 0.4)
    want = A * float(en12299(f0, kind)) / math.sqrt(2.0)
    assert weighted_rms(a, dt, kind) == pytest.approx(want, rel=1e-9)


def _vehicle():
    ws = [SimpleNamespace(name="1", wheels=("fl", "fr")), SimpleNamespace(name="2",
          wheels=("rl", "rr"))]  # fmt: skip
    return SimpleNamespace(
        kind="toy",
        points={"cog": None, "front": None},
        ride_points=("cog",),
        wheelsets=ws,
        params={"suspension": {"lateral": {"layout": "Ly4"}, "longitudinal": {"layout": "Lx1"}}},
    )


def _signals(n=4000, dt=5e-3):
    t = np.arange(n) * dt  # 20 s: whole periods of every sine below
    s = {}
    amp = {"cog": 0.2, "front": 0.5}
    for i, (p, A) in enumerate(amp.items()):
        s[f"a_y@{p}"] = A * np.sin(2 * np.pi * 1.0 * t + i)
        s[f"a_y_track@{p}"] = 2 * A * np.cos(2 * np.pi * 2.0 * t)
        s[f"a_z@{p}"] = 0.1 * np.sin(2 * np.pi * 5.0 * t)
    for k, w in enumerate(("fl", "fr", "rl", "rr")):
        s[f"tgamma@{w}"] = np.full(n, 30.0 + 20 * k)
        s[f"Y@{w}"] = (1e4 + 1e3 * k) * np.sin(2 * np.pi * 0.5 * t)
        s[f"Q@{w}"] = 7e4 + 1e4 * np.cos(2 * np.pi * 0.5 * t)
    s["sumY@1"] = -3e4 * np.abs(np.sin(2 * np.pi * 0.25 * t))
    s["sumY@2"] = np.full(n, 1.5e4)
    return s, dt


def test_summary_of_known_signals():
    s, dt = _signals()
    out = summarise(s, vehicle=_vehicle(), dt=dt, info={"speed": 31.0, "duration": 20.0})
    cog, front = out["points"]["cog"], out["points"]["front"]
    assert cog["rms_a_y"] == pytest.approx(0.2 / math.sqrt(2), rel=1e-9)
    assert front["rms_a_y"] == pytest.approx(0.5 / math.sqrt(2), rel=1e-9)
    assert cog["rms_a_y_track"] == pytest.approx(0.4 / math.sqrt(2), rel=1e-9)
    assert cog["peak_a_y_track"] == pytest.approx(0.4, rel=1e-12)
    assert cog["peak_a_y"] == pytest.approx(0.2, rel=1e-3)
    assert cog["rms_a_y_wd"] == pytest.approx(0.2 * float(en12299(1.0)) / math.sqrt(2), rel=1e-9)
    assert cog["rms_a_z"] == pytest.approx(0.1 / math.sqrt(2), rel=1e-9)
    wb5 = float(en12299(5.0, "Wb"))
    assert cog["rms_a_z_wb"] == pytest.approx(0.1 * wb5 / math.sqrt(2), rel=1e-9)
    # the headline values are over the ride points only (cog), not the front point
    assert out[keys.RMS_LATERAL_ACCEL] == cog["rms_a_y"]
    assert out[keys.RMS_LATERAL_ACCEL_WD] == cog["rms_a_y_wd"]
    assert out[keys.RMS_VERTICAL_ACCEL] == cog["rms_a_z"]
    assert out[keys.RMS_VERTICAL_ACCEL_WB] == cog["rms_a_z_wb"]
    assert out[keys.PEAK_LATERAL_ACCEL] == cog["peak_a_y"]
    assert out["ride_points"] == ["cog"]
    # wheels
    tg = {"fl": 30.0, "fr": 50.0, "rl": 70.0, "rr": 90.0}
    assert out[keys.TGAMMA_PER_WHEEL] == pytest.approx(tg)
    assert out[keys.TGAMMA_MEAN] == pytest.approx(60.0)
    assert out[keys.RCF_DAMAGE_PER_WHEEL] == pytest.approx(
        {w: rcf_damage(v) for w, v in tg.items()}
    )
    fl = out["wheels"]["fl"]
    assert fl["Y_max_abs"] == pytest.approx(1e4, rel=1e-6)
    assert fl["Q_min"] == pytest.approx(6e4, rel=1e-9) and fl["Q_max"] == pytest.approx(8e4)
    assert fl["Q_mean"] == pytest.approx(7e4, rel=1e-12)
    assert fl["Y_mean"] == pytest.approx(0.0, abs=1e-6)
    # Y/Q signed towards the flange: +Y/Q on the left wheel, -Y/Q on the right one
    t = np.arange(4000) * dt
    Y, Q = 1e4 * np.sin(np.pi * t), 7e4 + 1e4 * np.cos(np.pi * t)
    assert fl["Y/Q_max"] == pytest.approx(np.max(Y / Q), rel=1e-12)
    assert out["wheels"]["fr"]["Y/Q_max"] == pytest.approx(np.max(-1.1 * Y / Q), rel=1e-12)
    assert out[keys.TRACK_SHIFT_FORCE_MAX] == pytest.approx({"1": 3e4, "2": 1.5e4}, rel=1e-6)
    # info copied, layouts, units, the vehicle
    assert out["speed"] == 31.0 and out["duration"] == 20.0
    assert out["suspension"] == {"lateral": "Ly4", "longitudinal": "Lx1"}
    assert out["units"] is SUMMARY_UNITS and out["vehicle"] == "toy"


def test_summary_over_given_points_and_headline_units():
    s, dt = _signals()
    out = summarise(s, vehicle=_vehicle(), dt=dt, info={}, points=["cog", "front"])
    assert out[keys.RMS_LATERAL_ACCEL] == pytest.approx((0.2 + 0.5) / math.sqrt(2) / 2, rel=1e-9)
    assert out[keys.PEAK_LATERAL_ACCEL] == pytest.approx(0.5, rel=1e-3)
    for key in (keys.RMS_LATERAL_ACCEL, keys.RMS_LATERAL_ACCEL_WD, keys.RMS_VERTICAL_ACCEL,
                keys.RMS_VERTICAL_ACCEL_WB, keys.PEAK_LATERAL_ACCEL):  # fmt: skip
        assert key in SUMMARY_UNITS, key
