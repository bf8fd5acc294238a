"""Time-domain runs (railmj.sim.simulate) checked by symmetry: the vehicles are symmetric
about their centre plane, so a right-hand curve must give the mirror image of the same
left-hand curve: every lateral signal negated, every vertical one and Tγ the same.
Mirroring changes no arithmetic but signs, so the tolerance is rounding (1e-9 of the
signal's own scale, far below the 58 kN error of a cant of the wrong sign)."""

import numpy as np
import pytest

from railmj.sim.simulate import simulate

CANT = 0.10471975511965977  # rad (pi/30)


def _curve(name: str, radius: float):
    return simulate(
        {
            "vehicle": {"name": name},
            "track": {
                "kind": "curve",
                "radius": radius,
                "cant": CANT,
                "speed": 24.0,
                "times": [0.5, 1.0, 2.0, 0.5],
            },
            "simulation": {"speed": 24.0, "duration": 4.0, "settle": 0.5},
        }
    )


@pytest.mark.parametrize("name", ["two-axle", "four-axle"])
def test_a_right_hand_curve_is_the_mirror_image_of_the_left_hand_one(name):
    left, right = _curve(name, 600.0), _curve(name, -600.0)
    point = next(k for k in left.signals if k.startswith("a_y@"))
    a_l, a_r = left.signal(point), right.signal(point)
    scale = np.max(np.abs(a_l))
    assert scale > 0.1, f"{point} barely moves in the curve: {scale} m/s^2"
    np.testing.assert_allclose(a_r, -a_l, atol=1e-9 * scale, err_msg=point)
    tg_l, tg_r = left.summary()["tgamma_mean"], right.summary()["tgamma_mean"]
    assert tg_l > 0
    np.testing.assert_allclose(tg_r, tg_l, rtol=1e-9, err_msg="tgamma_mean")
