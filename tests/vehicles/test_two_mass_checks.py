"""railmj.vehicles.two_mass_checks (``railmj validate two-mass``): its checks pass on the
realised networks, its ringing measure finds content above the cut-off and only that, and
a check reports FAIL when its error is past the tolerance (either way round)."""

import numpy as np
import pytest

from railmj.vehicles.two_mass_checks import Check, location_checks, model_a_checks, ringing


def test_model_a_checks_pass():
    for c in model_a_checks():
        assert c.passed, c.line()


def test_location_checks_pass():
    for c in location_checks():
        assert c.passed, c.line()


def test_ringing_is_the_content_above_the_cut_off():
    """A 30 Hz burst (peak 2, Hann envelope over 1-3 s) on a 1 Hz motion of amplitude 50,
    high-passed at 10 Hz (4th-order Butterworth, forward and back): |H|² = 1 / (1 +
    (fc/f)^8) passes the burst's band (29-31 Hz) to 2e-4 and leaves 1e-8 of the motion
    (the record's end adds a filter transient, measured 3e-4 here), so the measure is the
    burst's own peak to 1e-3, and the motion alone stays below 1e-3 of it."""
    dt = 1e-3
    t = np.arange(0.0, 5.0, dt)
    slow = 50.0 * np.sin(2 * np.pi * 1.0 * t)
    envelope = np.where((t > 1.0) & (t < 3.0), np.sin(np.pi * (t - 1.0) / 2.0) ** 2, 0.0)
    burst = 2.0 * envelope * np.sin(2 * np.pi * 30.0 * t)
    peak = np.abs(burst).max()
    assert ringing(slow + burst, dt, 10.0) == pytest.approx(peak, rel=1e-3)
    assert ringing(slow, dt, 10.0) < 1e-3 * peak


def test_a_check_fails_past_its_tolerance_either_way():
    assert Check("n", "q", 0.5e-2, 1e-2).passed
    bad = Check("n", "q", 2e-2, 1e-2)
    assert not bad.passed and bad.line().startswith("FAIL") and not bad.as_dict()["passed"]
    assert Check("n", "q", 2e-2, 1e-2, at_least=True).passed
    assert not Check("n", "q", 0.5e-2, 1e-2, at_least=True).passed
