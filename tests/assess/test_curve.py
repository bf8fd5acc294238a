"""railmj.assess.curve: a curve-transition run that stops is reported unstable."""

from __future__ import annotations

import json

import pytest

from tests.assess.quick import EXAMPLE
from tests.clihelp import railmj


@pytest.mark.slow_without_native
def test_a_run_that_stops_with_a_wheel_lift_is_reported_unstable():
    """R 200 m with 100 mm cant at 40 m/s: 7.3 m/s² of unbalanced lateral acceleration,
    far beyond what the wheels can take without unloading the inner ones fully."""
    r = railmj(
        "assess", EXAMPLE, "--quick", "--only", "curve", "--json",
        "--set", "assess.curve.speed=40",
    )  # fmt: skip
    assert r.returncode == 1, r.stderr
    a = json.loads(r.stdout)
    assert a["status"] == "unstable"
    assert a["curve_transition"]["status"] == "unstable"
    assert "run stopped" in a["curve_transition"]["reason"]
    rows = [c for c in a["checks"] if c["group"] == "curve"]
    assert rows and all(c["value"] is None and c["status"] == "unstable" for c in rows)
    assert "sumY" not in a["curve_transition"]
