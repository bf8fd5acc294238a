"""railmj.assess.names: the names of an assessment's outputs, each defined once, never
collide, and every array's name starts with its case (what the report reads by)."""

from __future__ import annotations

from railmj.assess import names as N

CASES = {"ride", "psd", "spectrogram", "peaks", "stability", "curve", "kink", "friendliness"}


def _array_names() -> list[str]:
    out = [N.RIDE_SPEED, N.PEAK_LEVELS, N.STABILITY_SWEEP_SPEED, N.STABILITY_SWEEP_ZETA]
    out += [N.FRIENDLINESS_RADIUS, *(N.ride_array(q) for q in N.RIDE_ARRAYS)]
    for V in (33.5, 40.0, 44.7):
        out += [*N.psd_arrays("a_y@floor_front", V), *N.psd_arrays("a_z@floor_front", V)]
        out += N.spectrogram_arrays(N.speed_key(V))
    for p in ("floor_front", "floor_rear"):
        out += N.peak_arrays(p)
    for ws in ("1", "2"):
        out += [*N.stability_arrays(ws), N.curve_position_array(ws)]
        for case in ("curve", "kink"):
            out += N.force_arrays(case, "sumY", ws)
    for wheel in ("w1_left", "w1_right"):
        out += [N.curve_force_array("Y", wheel), N.curve_force_array("Q", wheel)]
        for case in ("curve", "kink"):
            out += N.force_arrays(case, "yq", wheel)
    for who in ("design", "default"):
        out += N.friendliness_arrays(who)
    return out


def test_array_names_are_distinct_and_start_with_their_case():
    names = _array_names()
    assert len(set(names)) == len(names)
    for name in names:
        assert name.split("__", 1)[0] in CASES, name
    assert N.speed_key(40.0) == "40" and N.speed_key(33.5) == "33.5"


def test_files_parts_verdicts_and_statuses_are_distinct():
    files = N.ASSESS_FILES
    assert len(set(files)) == len(files) and N.ASSESSMENT == files[0]
    assert {N.ASSESSMENT_ARRAYS, N.ASSESSMENT_CONFIG} < set(files)
    assert {N.REPORT, N.REPORT_FIGURES} < set(files)  # a new assessment removes the old page
    parts = [N.LINEAR_STABILITY, N.RIDE, N.PEAK_COUNTING, N.STABILITY, N.CURVE_TRANSITION,
             N.KINK, N.TRACK_FRIENDLINESS]  # fmt: skip
    assert len(set(parts)) == len(parts)
    verdicts = [N.PASS, N.FAIL, N.INFO, N.UNSTABLE, N.INSUFFICIENT]
    statuses = [N.PASSED, N.FAILED, N.UNSTABLE, N.INSUFFICIENT]
    assert len(set(verdicts)) == len(verdicts) and len(set(statuses)) == len(statuses)
    for name in N.__all__:
        assert hasattr(N, name), name
