"""railmj.assess.runner: a row of the checks table, its verdict, and what a statistic
rests on. Below its minimum a statistic's verdict is "insufficient data" (except a
failure more data could not undo); with enough data it passes or fails exactly as it
would without a count."""

from __future__ import annotations

import pytest

from railmj.assess.names import FAIL, INFO, INSUFFICIENT, PASS, UNSTABLE
from railmj.assess.runner import check_row, rests_on, verdict


def _row(value, count, minimum, **kw):
    return check_row("peaks", "share above 0.03 g", value, "%", 20.0, count=count,
                     count_of="peaks", min_count=minimum, **kw)  # fmt: skip


@pytest.mark.parametrize("value, word", [(6.9, PASS), (22.2, FAIL)])
def test_below_its_minimum_a_statistic_is_insufficient_data_whichever_way_it_points(value, word):
    """29 peaks against a minimum of 100: 6.9 % (would pass) and 22.2 % (would fail)
    both become insufficient data; the value, the ratio and what the few peaks
    indicate are kept."""
    row = _row(value, 29, 100)
    assert verdict(row) == INSUFFICIENT
    assert row["passed"] is None and row["sufficient"] is False
    assert row["indication"] == word
    assert row["value"] == value and row["ratio"] == pytest.approx(value / 20.0, rel=1e-15)
    assert (row["count"], row["count_of"], row["min_count"]) == (29, "peaks", 100)
    assert rests_on(row) == "29 peaks (min 100)"


@pytest.mark.parametrize("value", [6.9, 20.0, 22.2])
def test_with_enough_data_the_verdict_is_the_one_without_a_count(value):
    """At and above the minimum the row passes or fails as a row without a count does."""
    plain = check_row("peaks", "share above 0.03 g", value, "%", 20.0)
    for n in (100, 171):
        row = _row(value, n, 100)
        assert row["passed"] is plain["passed"] and verdict(row) == verdict(plain)
        assert row["sufficient"] is True and "indication" not in row
    assert verdict(plain) == (PASS if value <= 20.0 else FAIL)


def test_a_maximum_that_already_exceeds_its_limit_fails_on_few_windows():
    """The largest sliding RMS over 10 windows can only grow with more windows: above
    its limit it fails whatever the count; below it, it is insufficient data."""
    kw = {"count": 10, "count_of": "windows", "min_count": 41, "fail_is_final": True}
    over = check_row("stability", "sliding RMS", 2.5e4, "N", 2.094e4, **kw)
    assert verdict(over) == FAIL and over["passed"] is False and over["sufficient"] is False
    under = check_row("stability", "sliding RMS", 3.0e3, "N", 2.094e4, **kw)
    assert verdict(under) == INSUFFICIENT and under["indication"] == PASS


def test_rows_without_a_minimum_or_a_number_keep_their_verdicts():
    info = check_row("ride", "largest RMS", 0.1, "m/s^2", count=6399, count_of="samples")
    assert verdict(info) == INFO and "sufficient" not in info
    assert rests_on(info) == "6399 samples"
    gone = check_row("peaks", "peak counting", None, "%", status="unstable", reason="stopped")
    assert verdict(gone) == UNSTABLE and gone["passed"] is False and rests_on(gone) == ""
    low = check_row("stability", "linear critical speed", 40.0, "m/s", 44.7, bound="min")
    assert verdict(low) == FAIL
