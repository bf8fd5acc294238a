"""railmj.assess.stability (and the linear stability the runner adds): an unstable
design is reported unstable, without numbers."""

from __future__ import annotations

import json

import pytest

from tests.assess.quick import EXAMPLE
from tests.clihelp import railmj


@pytest.mark.slow_without_native
def test_design_above_its_critical_speed_is_reported_unstable_without_numbers():
    """kbx = 2 MN/m puts the linear critical speed near 40 m/s, below the sweep's 44.7:
    the stability check gives no sliding RMS, the run at 44.7 m/s is not made, the
    verdict is 'unstable' and the exit code 1."""
    r = railmj(
        "assess", EXAMPLE, "--quick", "--only", "stability", "--json",
        "--set", "vehicle.suspension.primary_longitudinal.kbx=2e6",
    )  # fmt: skip
    assert r.returncode == 1, r.stderr
    a = json.loads(r.stdout)
    assert a["status"] == "unstable"
    assert any("critical speed" in u["what"] for u in a["unstable"])
    cs = a["linear_stability"]["critical_speed"]
    assert 8.9 < cs < 44.7
    rms = [c for c in a["checks"] if c["name"].startswith("sliding RMS")]
    assert len(rms) == 4
    assert all(c["value"] is None and c["status"] == "unstable" for c in rms)
    assert a["stability"]["status"] == "unstable" and "max" not in a["stability"]
    assert not any(run["status"] == "ok" for run in a["runs"])
    r2 = railmj(
        "assess", EXAMPLE, "--quick", "--only", "stability",
        "--set", "vehicle.suspension.primary_longitudinal.kbx=2e6",
    )  # fmt: skip
    assert "UNSTABLE" in r2.stdout and "below the highest sweep speed" in r2.stdout
