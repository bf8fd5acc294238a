"""railmj.assess.driver: the assessment as a whole (every number with its unit, limit
and verdict, the files of its folder, the vehicle's limits) and its outputs checked
for finiteness."""

from __future__ import annotations

import re

import numpy as np
import pytest

from railmj.assess.driver import overall_status
from railmj.assess.names import FAILED, INSUFFICIENT, PASSED, UNSTABLE
from railmj.assess.runner import check_row, verdict
from railmj.cli.assess import EXIT_INSUFFICIENT_DATA, exit_code


@pytest.mark.slow_without_native
def test_track_shift_limit_is_ten_kn_plus_a_third_of_the_static_axle_load(quick):
    """P of the four-axle vehicle: 39 t on four wheelsets, P = m g / 4 with the model's
    g = 9.81 m/s^2 -> 10 kN + P/3 = 41.88 kN, ≈ 42 kN."""
    _, _, a = quick
    P = 39000.0 * 9.81 / 4.0
    for name, lim in a["vehicle"]["track_shift_limits"].items():
        assert lim == pytest.approx(10e3 + P / 3.0, rel=1e-9), name
    for c in a["checks"]:
        if c["name"].startswith("track-shift force") and c["limit"] is not None:
            assert c["limit"] == pytest.approx(10e3 + P / 3.0, rel=1e-9)


@pytest.mark.slow_without_native
def test_quick_assessment_writes_every_number_with_unit_limit_and_verdict(quick):
    folder, proc, a = quick
    assert proc.rc == exit_code(a["status"])
    assert {"assessment.json", "assessment.npz", "assessment_config.toml"} <= {
        p.name for p in folder.iterdir()
    }
    assert a["contact"]["decided_by_assessment"] == {
        "kind": "profiles",
        "profiles.law": "polach",
        "mu": 0.32,
    }
    for part in ("ride", "peak_counting", "curve_transition", "kink", "stability",
                 "track_friendliness", "linear_stability"):  # fmt: skip
        assert part in a, part
    for c in a["checks"]:
        assert {"group", "name", "value", "unit", "limit", "ratio", "passed", "status"} <= set(c)
        if c["status"] == "unstable":
            assert c["value"] is None and c["passed"] is False
        elif c["limit"] is not None and c["value"] is not None:
            ok = c["value"] <= c["limit"] if c["bound"] == "max" else c["value"] >= c["limit"]
            assert c["passed"] == ok or c["group"] == "peaks" or c["passed"] is None, c
            assert c["passed"] is not None or c["verdict"] == INSUFFICIENT, c
    with np.load(folder / "assessment.npz") as z:
        keys = set(z.files)
        # the figures' Y/Q series are the assessed ones, towards the flange (float32)
        for wheel, d in a["curve_transition"]["yq"].items():
            ref = a["curve_transition"]["arrays"][wheel]
            assert float(np.max(z[ref["values"]])) == pytest.approx(d["max"], rel=1e-6)
    for part in ("curve_transition", "kink"):
        for ref in (a[part].get("arrays") or {}).values():
            assert ref["s"] in keys and ref["values"] in keys
    speeds = [r["speed"] for r in a["ride"]["rows"]]
    assert speeds == [33.5, 40.0, 44.7]  # quick: the ends and the spectrogram speeds
    for key in ("33.5", "40"):
        assert f"spectrogram__{key}__S" in keys
    # the printed table shows every check
    for c in a["checks"]:
        assert c["name"][:46] in proc.out
    assert re.search(r"linear critical speed\s+\S+ m/s", proc.out)


def test_an_infinite_input_value_is_not_a_diverged_output():
    """A generic network's rigid spring is k = inf in the assessed vehicle's table: an
    input, legitimately infinite; a non-finite computed output is still a divergence."""
    from railmj.assess import check_outputs_finite
    from railmj.core.errors import SimulationError

    result = {
        "vehicle": {"suspension": {"primary_lateral": {"layout": "GN1", "k4": float("inf")}}},
        "config": {"vehicle": {"suspension": {"primary_lateral": {"k4": float("inf")}}}},
        "kink": {"sumY_max": 2.0e4},
    }
    check_outputs_finite(result)
    result["kink"]["sumY_max"] = float("nan")
    with pytest.raises(SimulationError, match="kink.sumY_max"):
        check_outputs_finite(result)


@pytest.mark.slow_without_native
def test_the_quick_example_rests_on_too_few_peaks_and_windows(quick):
    """The quick example counts about 30 peaks on 200 m of track at 33.5 m/s, fewer
    than the 100 its verdict needs, and its stability windows (100 m every 10 m) over
    200 m are 10 or 11, fewer than 41: no check fails, so it is insufficient data, exit
    3, and its verdicts are indicative. The counts are the assessment's own: the peaks
    it stored, the windows it stored, and the samples of the ride run (the distance
    over the speed, in time steps)."""
    folder, proc, a = quick
    assert a["status"] == INSUFFICIENT and proc.rc == EXIT_INSUFFICIENT_DATA == 3
    assert a["quick"] is True and a["indicative"] is True
    assert "INDICATIVE" in proc.out and "INSUFFICIENT DATA" in proc.out
    assert not any(c["verdict"] == "fail" for c in a["checks"])
    with np.load(folder / "assessment.npz") as z:
        peaks = [c for c in a["checks"] if c["group"] == "peaks"]
        assert peaks
        for c in peaks:
            point = c["name"].split()[2].rstrip(":")
            n = a["peak_counting"]["points"][point]["n_peaks"]
            assert c["count"] == n == z[f"peaks__{point}__peaks_g"].size
            assert c["count_of"] == "peaks" and c["min_count"] == 100 > n
            assert c["verdict"] == INSUFFICIENT and c["indication"] in ("pass", "fail")
            assert f"{n} peaks (min 100)" in proc.out
        rms = [c for c in a["checks"] if c["name"].startswith("sliding RMS")]
        assert len(rms) == 4
        for c in rms:
            ws = c["name"].rsplit(" ", 1)[1]
            assert c["count"] == z[f"stability__{ws}__s"].size
            assert 10 <= c["count"] <= 11 and c["count_of"] == "windows"
            assert c["count"] == a["stability"]["wheelsets"][ws]["windows"]
            assert c["verdict"] == INSUFFICIENT and c["min_count"] == 41
    steps = {r["speed"]: r["timestep"] for r in a["runs"] if r["case"] == "ride"}
    for c in (c for c in a["checks"] if c["group"] == "ride" and c["status"] == "ok"):
        V = float(c["where"].split()[0])
        assert c["count_of"] == "samples" and c["verdict"] == "info"
        assert abs(c["count"] - 200.0 / V / steps[V]) <= 1.0
        assert f"{c['count']} samples" in proc.out


def test_the_overall_verdict_fails_before_it_lacks_data_and_lacks_data_before_it_passes():
    ok = check_row("kink", "Y/Q", 0.3, "-", 0.8)
    bad = check_row("kink", "Y/Q", 0.9, "-", 0.8)
    few = check_row("peaks", "share", 5.0, "%", 20.0, count=29, count_of="peaks", min_count=100)
    info = check_row("ride", "RMS", 0.1, "m/s^2", count=6399, count_of="samples")
    assert overall_status([ok, info], []) == PASSED and exit_code(PASSED) == 0
    assert overall_status([ok, few, info], []) == INSUFFICIENT
    assert exit_code(INSUFFICIENT) == EXIT_INSUFFICIENT_DATA
    assert overall_status([bad, few], []) == FAILED and exit_code(FAILED) == 1
    reason = [{"what": "ride at 44.7 m/s", "reason": "wheel lift"}]
    assert overall_status([ok, few], reason) == UNSTABLE and exit_code(UNSTABLE) == 1


def test_the_report_page_shows_counts_and_the_indicative_insufficient_verdict(tmp_path):
    """The checks table of the report gives each statistic's count and minimum, and the
    banner says insufficient data and, for a quick assessment, indicative. (A page of
    the checks alone: the sections of parts it does not have draw nothing.)"""
    import html

    from railmj.io.report.assessment import assessment_page

    few = check_row("peaks", "peak counting floor: peaks above 0.03 g", 6.9, "%", 20.0,
                    count=29, count_of="peaks", min_count=100)  # fmt: skip
    rms = check_row("stability", "sliding RMS of ΣY, wheelset 1", 1879.0, "N", 20941.25,
                    count=91, count_of="windows", min_count=41)  # fmt: skip
    rows = [few, rms]
    for c in rows:
        c["verdict"] = verdict(c)
    a = {"status": overall_status(rows, []), "quick": True, "indicative": True, "checks": rows}
    text = assessment_page(tmp_path, a, None).html()
    assert "<th>rests on</th>" in text
    assert "29 peaks (min 100)" in text and "91 windows (min 41)" in text
    assert "insufficient data" in text and "INSUFFICIENT DATA" in text
    assert "INDICATIVE" in text and "its 29 peaks indicate pass" in html.unescape(text)
    assert text.count('class="pass"') == 1  # the stability row, on enough windows
