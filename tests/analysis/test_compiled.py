"""railmj.analysis.compiled: vehicle_at keeps a compiled vehicle and updates it in place
for new element values, contact values and speed (the same object, the same matrices as
a fresh build), and builds another where the simplified topology differs.
"""

import numpy as np

from railmj.analysis.compiled import vehicle_at
from railmj.analysis.linearisation import linearise
from tests.analysis.common import LY6, params


def test_reused_vehicle_linearises_exactly_as_a_fresh_build():
    """vehicle_at(reuse=True) updates a compiled vehicle in place (element values through
    the model's fields, speed through the wheel-rail model): same matrices bit for bit."""
    from railmj.analysis.linear import linearise, vehicle_at
    from railmj.vehicles import load_vehicle_params

    def params(k, c, b, bp):
        return load_vehicle_params(
            None,
            {
                "suspension": {
                    "lateral": {"layout": "Ly6", "Ky": 2.555e5, "k": k, "c": c, "b": b, "bp": bp}
                }
            },
        )

    vehicle_at(params(4e5, 2e4, 2000.0, 300.0), 25.0)  # compiled and cached
    p = params(6e5, 3.1e4, 4100.0, 770.0)
    reused = linearise(vehicle_at(p, 31.0))
    fresh = linearise(vehicle_at(p, 31.0, reuse=False))
    for name in ("A", "B0", "B1", "C", "D0", "D1"):
        np.testing.assert_array_equal(getattr(reused, name), getattr(fresh, name), err_msg=name)


def test_a_kept_vehicle_is_reused_for_another_speed_and_not_across_topologies():
    """The same parameters at a second speed: the same compiled vehicle, now at that
    speed, with the matrices of a fresh build at it (bit for bit: in-place updates change
    the numbers the model holds, not the arithmetic). An inerter set to 0 simplifies the
    layout to another topology: another vehicle; reuse=False: always a new one."""
    p = params("Ly6", LY6)
    first = vehicle_at(p, 20.0)
    again = vehicle_at(p, 35.0)
    assert again is first and again.speed == 35.0
    fresh = vehicle_at(p, 35.0, reuse=False)
    assert fresh is not again
    a, b = linearise(again), linearise(fresh)
    for name in ("A", "B0", "C"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert vehicle_at(params("Ly6", {**LY6, "bp": 0.0}), 35.0) is not again
