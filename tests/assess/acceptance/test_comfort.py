"""railmj.assess.acceptance.comfort: the EN 12299 mean and continuous comfort."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railmj.assess import acceptance as acc
from railmj.core.errors import ParameterError

# ------------------------------------------------------------------ ride comfort


def test_nmv_of_constant_rms_white_signals():
    fs = 100.0
    rng = np.random.default_rng(3)
    n = int(300 * fs)
    signs = rng.choice([-1.0, 1.0], size=(3, n))  # white, and every block's RMS is 1
    ax, ay, az = 0.1 * signs[0], 0.2 * signs[1], 0.15 * signs[2]
    r = acc.comfort_nmv(ax, ay, az, fs)
    # each 5 s block's RMS is exactly the amplitude (to rounding of 500 squares,
    # < 1e-13 relative), so every percentile is too
    assert r["n_blocks"] == 60
    assert r["a95"] == pytest.approx((0.1, 0.2, 0.15), rel=1e-12)
    assert r["N_MV"] == pytest.approx(6 * math.sqrt(0.1**2 + 0.2**2 + 0.15**2), rel=1e-12)
    assert r["band"] == "comfortable"  # 1.62
    np.testing.assert_allclose(r["cc_y"], 0.2, rtol=1e-12)
    assert r["cc_t"][0] == pytest.approx(5.0 - 1 / fs)


def test_nmv_95th_percentile_of_block_rms_values_by_hand():
    fs, nb = 10.0, 50  # 5 s blocks of 50 samples
    rng = np.random.default_rng(4)
    levels = rng.permutation(np.arange(1.0, 21.0))  # block RMS values 1 .. 20, shuffled
    ay = np.concatenate([lv * rng.choice([-1.0, 1.0], nb) for lv in levels])
    ay = np.concatenate([ay, 1e3 * np.ones(25)])  # 2.5 s left over: not a block, unused
    zero = np.zeros(ay.size)
    r = acc.comfort_nmv(zero, ay, zero, fs, min_blocks=20)
    # 95th percentile of 20 sorted values, linear interpolation: position 0.95 * 19 =
    # 18.05 between the 19th (19) and 20th (20) values -> 19.05
    assert r["n_blocks"] == 20
    assert r["a95"][1] == pytest.approx(19.05, rel=1e-12)
    assert r["N_MV"] == pytest.approx(6 * 19.05, rel=1e-12)
    assert r["band"] == "very uncomfortable"


def test_nmv_short_record_raises_with_needed_duration():
    fs = 50.0
    a = np.ones(int(120 * fs))
    with pytest.raises(ParameterError, match=r"lasts 120 s.*60 blocks of 5 s = 300 s"):
        acc.comfort_nmv(a, a, a, fs)
    assert acc.comfort_nmv(a, a, a, fs, min_blocks=24)["n_blocks"] == 24


def test_continuous_comfort_step_in_level():
    fs, nb = 10.0, 50
    rng = np.random.default_rng(5)
    level = np.where(np.arange(400) < 200, 1.0, 2.0)
    a = level * rng.choice([-1.0, 1.0], 400)
    t, cc = acc.continuous_comfort(a, fs)
    i = np.arange(nb - 1, 400)  # window = samples i-49 .. i
    m = np.clip(i - 199, 0, nb)  # of which at level 2
    np.testing.assert_allclose(cc, np.sqrt(((nb - m) * 1.0 + m * 4.0) / nb), rtol=1e-12)
    np.testing.assert_allclose(t, i / fs)


def test_comfort_band_boundaries():
    assert acc.comfort_band(0.99) == "very comfortable"
    assert acc.comfort_band(1.0) == "comfortable"
    assert acc.comfort_band(3.9) == "medium"
    assert acc.comfort_band(4.0) == "uncomfortable"
    assert acc.comfort_band(5.0) == "very uncomfortable"
