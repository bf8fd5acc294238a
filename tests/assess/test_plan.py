"""railmj.assess.plan: the contact an assessment decides, and the flange angle of
Nadal's limit taken from the wheel profile itself."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railmj import assess as A


@pytest.mark.slow_without_native
def test_nadal_limit_uses_the_flange_angle_of_the_wheel_profile(quick):
    """The flange angle is the steepest slope of the S1002 flange face; computed here
    from the profile's own slope on a 1 µm grid between the flange tip and the tape
    circle. The assessment samples the spline every 0.02 mm of arc; at the steepest
    point the slope is stationary, so the two agree to far better than 0.01 deg."""
    from railmj.contact.shipped_profiles import load_profile

    w = load_profile("S1002", "wheel")
    y = np.arange(w.flange_tip + 1e-6, -1e-3, 1e-6)
    gamma = math.atan(float(np.max(w.slope(y))))
    plan = A.prepare({"vehicle": {"name": "four-axle"}, "track": {"kind": "erri-low"}})
    assert plan.contact["kind"] == "profiles" and plan.mu == 0.32  # the assessment's default
    assert math.degrees(plan.flange["value"]) == pytest.approx(math.degrees(gamma), abs=0.01)
    assert 69.5 < math.degrees(gamma) < 70.5  # S1002's nominal 70 deg flange

    _, _, a = quick
    g, mu = a["contact"]["flange_angle"]["value"], a["contact"]["mu"]
    assert g == pytest.approx(gamma, abs=math.radians(0.01))
    nadal = (math.tan(g) - mu) / (1 + mu * math.tan(g))
    rows = [c for c in a["checks"] if c["name"].endswith("against Nadal") and c["limit"]]
    assert rows, "no Nadal row (curve case)"
    for c in rows:
        assert c["limit"] == pytest.approx(nadal, rel=1e-12)
        assert c["passed"] == (c["value"] <= nadal)


def test_linear_contact_takes_70_degrees():
    plan = A.prepare(
        {
            "vehicle": {"name": "four-axle", "contact": {"kind": "linear"}},
            "track": {"kind": "erri-low"},
        }
    )
    assert plan.contact["kind"] == "linear"
    assert plan.flange["value"] == pytest.approx(math.radians(70.0), rel=1e-15)
    assert "70" in plan.flange["source"]


@pytest.mark.slow_without_native
def test_the_contact_reports_each_conicity_by_its_name(quick):
    """The linearisation's conicity (Δr linearised over |y| <= 1 mm) and EN 15302's
    equivalent conicity at 1 and 3 mm amplitude are different quantities: each is
    reported under its own name, the EN 15302 values from the vehicle's own contact
    table by the standard's integration method."""
    from railmj.analysis.compiled import vehicle_at
    from railmj.contact.conicity import equivalent_conicity, equivalent_conicity_3mm, linearised
    from railmj.core.tables import load_toml
    from tests.assess.quick import EXAMPLE

    _, _, a = quick
    c = a["contact"]
    assert "equivalent_conicity_1mm" not in c
    plan = A.prepare(load_toml(EXAMPLE))
    table = vehicle_at(plan.params, 30.0, data_dir=plan.data_dir).wheelsets[0].contact.table
    assert c["conicity_linearised_1mm"] == pytest.approx(linearised(table).conicity, rel=1e-12)
    en = c["equivalent_conicity_en15302"]
    assert en["1mm"] == pytest.approx(float(equivalent_conicity(table, [1e-3])[0]), rel=1e-12)
    assert en["3mm"] == pytest.approx(equivalent_conicity_3mm(table), rel=1e-9)
    assert abs(en["1mm"] - c["conicity_linearised_1mm"]) > 0.01  # not the same quantity
