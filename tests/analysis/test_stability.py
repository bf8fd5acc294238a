"""Stability (railmj.analysis.stability): the least damped mode and the linear critical
speed, against the independent analytic 6-DOF model in tests/reference.
"""

import numpy as np
import pytest

from railmj.analysis.frequency import frequency_run
from railmj.analysis.linear import critical_speed, least_damped, linearise, vehicle_at
from railmj.core.errors import SimulationError
from railmj.vehicles import load_vehicle_params
from tests.analysis.common import params
from tests.reference import two_axle as ref


def _ref_critical_speed(Kx=1.0e6, lam=0.2, lo=20.0, hi=80.0, tol=0.01):
    def z(V):
        ev = ref.eigenvalues(V, long_params={"Kx": Kx, "csx": 4.0e3}, lam=lam)
        ev = ev[np.abs(ev) > 1e-6]
        return np.min(-ev.real / np.abs(ev))

    assert z(lo) > 0 > z(hi)
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if z(mid) > 0 else (lo, mid)
    return 0.5 * (lo + hi)


@pytest.mark.python_path
def test_critical_speed_against_analytic_model():
    cs = critical_speed(params(), v_min=20.0, v_max=80.0, step=5.0, tol=0.01)
    assert cs.speed is not None and cs.mode.label.startswith("wheelset")
    assert cs.speed == pytest.approx(_ref_critical_speed(), rel=0.01)


def test_critical_speed_trends():
    """Stiffer primary yaw (Kx) raises the critical speed; higher conicity lowers it."""

    def vc(**over):
        p = load_vehicle_params(None, over)
        return critical_speed(p, v_min=5.0, v_max=150.0, step=5.0, tol=0.05).speed

    by_kx = [
        vc(suspension={"longitudinal": {"layout": "Lx1", "Kx": kx, "csx": 4.0e3}})
        for kx in (0.5e6, 1.0e6, 2.0e6)
    ]
    by_lam = [vc(contact={"conicity": lam}) for lam in (0.1, 0.2, 0.3)]
    assert all(v is not None for v in by_kx + by_lam)
    assert by_kx[0] < by_kx[1] < by_kx[2], by_kx
    assert by_lam[0] > by_lam[1] > by_lam[2], by_lam


def test_unstable_vehicle_is_reported_not_evaluated():
    cfg = {
        "track": {"kind": "random", "seed": 1, "length": 3000.0},
        "simulation": {"speed": 70.0, "duration": 20.0, "settle": 5.0},
    }
    with pytest.raises(SimulationError, match=r"unstable at 70.0 m/s: least damping ratio -"):
        frequency_run(cfg)
    lin = linearise(vehicle_at(params(), 70.0))
    weak = least_damped(lin.modes())
    assert weak.damping_ratio < 0 and "wheelset" in weak.label
