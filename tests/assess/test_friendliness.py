"""railmj.assess.friendliness: the steady-curve case checked against the steady-curving
balance of the whole vehicle."""

from __future__ import annotations

import math

import pytest

from railmj import assess as A


@pytest.mark.slow_without_native
def test_track_shift_force_of_the_whole_vehicle_balances_the_cant_excess_at_low_speed():
    """At 6 m/s in R 300 m with 100 mm cant the vehicle stands on the low rail: in the
    steady curve the suspension forces are internal, so the rails carry the whole
    vehicle's unbalanced lateral force, ΣY over all wheelsets = -m (V²/R - g sin c)
    = +20.8 kN (towards the curve's centre, the left). Tolerance 0.5 %: the model
    applies the cant load as m g c (small angle), 19 N (0.09 %) above m g sin c, and
    2 s after the rear wheelset entered the steady curve the entry transient has left
    about 30 N (0.15 %); a sum over the wrong wheelsets, a sign error or the wrong
    mass would be off by 25 % or more."""
    from railmj.core.constants import GRAVITY

    plan = A.prepare({"vehicle": {"name": "four-axle"}, "track": {"kind": "erri-low"}})
    runner = A.Runner(plan, True, lambda m: None)
    row = A.steady_curve(
        lambda cfg, v: runner.run("balance", cfg, v),
        runner.config,
        300.0,
        0.100,
        6.0,
        plan.span,
        plan.mass,
        2.0,
        1.0,
    )
    assert row["status"] == "ok", row.get("reason")
    c = math.asin(0.1 / 1.5)
    expected = -39000.0 * (6.0**2 / 300.0 - GRAVITY * math.sin(c))
    assert expected > 20e3
    assert row["sumY_expected"] == pytest.approx(expected, rel=1e-12)
    assert row["sumY_total"] == pytest.approx(expected, rel=5e-3)
