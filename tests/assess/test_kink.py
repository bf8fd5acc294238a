"""railmj.assess.kink: the kink case assesses each wheelset on its own position across
the kink only, from 100 m before it to 15 m after it."""

from __future__ import annotations

import pytest


@pytest.mark.slow_without_native
def test_the_kink_is_assessed_over_its_range_only(quick):
    """Quick: the kink starts at most 110 m into the steady curve (300 m by default, so
    earlier here); every force's largest 2 m mean has its window inside the assessed
    range, so its centre lies at least 1 m inside either end."""
    _, _, a = quick
    k = a["kink"]
    assert k["status"] == "ok" and k["start"] < 300.0
    lo, hi = k["assessed_range"]
    assert (lo, hi) == pytest.approx((k["start"] - 100.0, k["start"] + k["length"] + 15.0))
    for group in ("sumY", "yq"):
        assert k[group]
        for name, d in k[group].items():
            assert lo + 1.0 - 1e-9 <= d["s_at_max"] <= hi - 1.0 + 1e-9, (group, name)
    rows = [c for c in a["checks"] if c["group"] == "kink" and c["limit"] is not None]
    assert len(rows) == len(k["sumY"]) + 2 * len(k["yq"])
