"""Tier B: fast paths equal the reference path exactly (fixed seeds)."""

import numpy as np
import pytest

from railmj.simulate import simulate


@pytest.mark.parametrize(
    "track",
    [
        {"kind": "random", "seed": 4, "length": 400.0},
        {
            "kind": "curve",
            "radius": 400.0,
            "cant": 0.05,
            "speed": 25.0,
            "times": [0.5, 0.5, 1, 0.5],
        },
    ],
)
@pytest.mark.parametrize(
    "lateral",
    [
        {"layout": "Ly1", "Ky": 2.555e5, "c": 1.51e4},
        {"layout": "Ly6", "Ky": 2.555e5, "k": 5e5, "c": 2.5e4, "b": 3000.0, "bp": 300.0},
    ],
)
def test_plain_float_callback_equals_numpy_path(track, lateral):
    cfg = {
        "track": track,
        "simulation": {"speed": 25.0, "duration": 3.0, "settle": 0.5},
        "vehicle": {"suspension": {"lateral": lateral}},
    }
    fast, ref = simulate(cfg, fast=True), simulate(cfg, fast=False)
    for name in ("accel", "y", "psi", "yc", "psic", "tgamma"):
        np.testing.assert_array_equal(getattr(fast, name), getattr(ref, name), err_msg=name)
