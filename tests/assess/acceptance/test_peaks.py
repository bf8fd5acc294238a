"""railmj.assess.acceptance.peaks: peak counting against an acceptance line."""

from __future__ import annotations

import numpy as np
import pytest

from railmj.assess import acceptance as acc
from railmj.core.errors import ParameterError

G = 9.80665


# ---------------------------------------------------------------- peak counting


def _half_waves(heights, n=100, ripple=0.0):
    """Alternating-sign half-sines of the given heights; sample 0 of each is exactly 0
    and sample n/2 its crest. The ripple factor 1 − r sin²(8πj/n) is 1 at the crest and
    below 1 elsewhere, so each half-wave's largest |x| stays its height."""
    j = np.arange(n)
    shape = np.sin(np.pi * j / n) * (1 - ripple * np.sin(8 * np.pi * j / n) ** 2)
    shape[n // 2] = 1.0
    return np.concatenate([(-1) ** i * h * shape for i, h in enumerate(heights)])


def test_peak_counting_exact_percentages_with_ripple_and_discarded_ends():
    inner = [0.05, 0.12, 0.08, 0.21, 0.03, 0.15, 0.10, 0.25, 0.07, 0.18]  # g
    heights = [0.5, *inner, 0.5]  # the first and last half-waves are cut off
    a = _half_waves(heights, ripple=0.1) * G
    r = acc.peak_counting(a, [0.06, 0.11, 0.2])
    assert r["n_peaks"] == 10
    np.testing.assert_allclose(np.sort(r["peaks_g"]), np.sort(inner), rtol=1e-12)
    # by hand: > 0.06 g: 0.12 0.08 0.21 0.15 0.10 0.25 0.07 0.18 -> 8 of 10
    #          > 0.11 g: 0.12 0.21 0.15 0.25 0.18 -> 5;  > 0.2 g: 0.21 0.25 -> 2
    np.testing.assert_allclose(r["percent_exceeding"], [80.0, 50.0, 20.0], rtol=0, atol=1e-12)
    # the ripple makes more local maxima of |x| than half-waves: the definition matters
    ax = np.abs(a)
    local_max = np.count_nonzero((ax[1:-1] > ax[:-2]) & (ax[1:-1] >= ax[2:]))
    assert local_max >= 4 * len(heights)
    assert r["line"] is None and r["passed"] is None


def test_peak_counting_acceptance_line_pass_fail_per_level():
    inner = [0.05, 0.12, 0.08, 0.21, 0.03, 0.15, 0.10, 0.25, 0.07, 0.18]
    a = _half_waves([0.5, *inner, 0.5]) * G
    line = [(0.06, 90.0), (0.11, 40.0), (0.2, 20.0)]
    r = acc.peak_counting(a, [0.1], acceptance_line=line)
    # 80 % <= 90 % pass; 50 % > 40 % fail; 20 % <= 20 % pass
    assert [row["passed"] for row in r["line"]] == [True, False, True]
    assert [row["percent"] for row in r["line"]] == pytest.approx([80.0, 50.0, 20.0])
    assert r["passed"] is False
    assert acc.peak_counting(a, [0.1], acceptance_line=[(0.06, 90.0), (0.2, 20.0)])["passed"]


def test_peak_distribution_levels_are_strict_and_hysteresis_removes_noise():
    x = _half_waves([9.0, 2.0, 1.0, 3.0, 2.0, 9.0])
    r = acc.peak_distribution(x, [2.0])
    assert r["n_peaks"] == 4  # 2, 1, 3, 2 (ends discarded)
    assert r["percent_exceeding"][0] == pytest.approx(25.0)  # only 3 is above 2
    # noise flipping sign between the 1.0 and the -3.0 half-waves: +1e-3 joins the
    # positive one, -1e-3 and +1e-3 make two tiny half-waves, the last -1e-3 opens the
    # negative one: 6 peaks, 1 above 2...
    n = 100
    noisy = np.concatenate([x[: 3 * n], [1e-3, -1e-3, 1e-3, -1e-3], x[3 * n :]])
    r0 = acc.peak_distribution(noisy, [2.0])
    assert r0["n_peaks"] == 6 and r0["percent_exceeding"][0] == pytest.approx(100 / 6)
    # ...which a dead band of ±0.01 ignores
    r1 = acc.peak_distribution(noisy, [2.0], hysteresis=0.01)
    assert r1["n_peaks"] == 4 and r1["percent_exceeding"][0] == pytest.approx(25.0)


@pytest.mark.parametrize(
    "line, match",
    [
        ([(0.1, 50.0), (0.2, 60.0)], r"pair 1 \(0.2 g, 60 %\) allows more than pair 0"),
        ([(0.2, 50.0), (0.1, 40.0)], r"strictly increasing.*pair 1 \(0.1 g, 40 %\)"),
        ([(0.1, 50.0), (0.1, 40.0)], r"strictly increasing.*pair 1"),
        ([(0.1, 150.0)], r"pair 0 .*between 0 and 100 %"),
        ([(0.1, 50.0, 3)], r"pair 0 must be \(level_g, max_percent\)"),
        ([(0.1, float("nan"))], r"acceptance_line pair 0 percent must be finite"),
        ([], r"at least one"),
    ],
)
def test_acceptance_line_validation_names_the_offending_pair(line, match):
    a = _half_waves([0.5, 0.1, 0.2, 0.1, 0.5]) * G
    with pytest.raises(ParameterError, match=match):
        acc.peak_counting(a, [0.1], acceptance_line=line)


def test_peak_distribution_without_complete_half_wave_raises():
    with pytest.raises(ParameterError, match="no complete half-wave"):
        acc.peak_distribution(np.sin(np.linspace(0, 3, 100)), [0.5])
