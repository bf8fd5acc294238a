"""railmj assess: the acceptance checks applied to runs, checked where theory gives them.

The signal processing itself is tested in test_acceptance.py; here the question is
whether the assessment feeds it the right signals on the right axis, with the right
limits, and reports an unstable design as unstable. Expected values are derived in the
tests from first principles (a pulse's integral, Nadal's formula, the steady-curving
balance of the whole vehicle), never read from the module's own output.
"""

from __future__ import annotations

import json
import math
import re
from types import SimpleNamespace

import numpy as np
import pytest

from railmj import assess as A
from tests.assess.quick import EXAMPLE, quick_assessment
from tests.clihelp import railmj

G = 9.80665  # the unit g of peak levels (railmj.assess.acceptance.G)


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    folder, proc = quick_assessment(tmp_path_factory)
    return folder, proc, json.loads((folder / "assessment.json").read_text())


# ------------------------------------------------------------- forces on the track axis


def test_track_shift_force_of_a_known_pulse_on_the_wheelsets_distance_axis():
    """ΣY of one wheelset is a raised-cosine pulse of peak A over L = 0.5 m of track:
    its integral is A L / 2. A 2 m window that holds the whole pulse averages it to
    A L / (2 * 2 m) = A / 8, whatever the low-pass does to its shape (the zero-phase
    filter keeps the integral; at 2 m/s its impulse response spans centimetres, the
    window's margins are 0.25 m or more). The pulse sits 20.75-21.25 m along the
    wheelset's own position, i.e. the carbody position plus the wheelset's station."""
    fs, V, station, s0 = 1000.0, 2.0, 10.75, 10.75
    t = np.arange(0.0, 40.0 / V, 1.0 / fs)
    track_s = s0 + V * t  # the carbody centre's position
    s_w = track_s + station
    A_pk, L = 80e3, 0.5
    a = s_w[0] + 20.75
    u = (s_w - a) / L
    pulse = np.where((u >= 0) & (u <= 1), 0.5 * A_pk * (1 - np.cos(2 * np.pi * u)), 0.0)
    Q = np.full(t.size, 50e3)
    result = SimpleNamespace(
        time=t,
        track_s=track_s,
        signals={"sumY@1": pulse, "Y@L": pulse, "Y@R": pulse, "Q@L": Q, "Q@R": Q},
    )
    ws = [{"name": "1", "wheels": ("L", "R"), "station": station}]
    P = 95647.5
    out = A.wheel_force_checks(
        result, ws, {"1": P}, yq_limit=0.8, flange_angle_rad=math.radians(70.0), mu=0.32
    )
    d = out["sumY"]["1"]
    # trapezoid rule on 4 mm samples of a smooth pulse: relative error ~1e-5; the
    # filter's tails beyond the window margins are below 1e-6 of A
    assert d["max"] == pytest.approx(A_pk * L / 2.0 / 2.0, rel=1e-4)  # = A / 8
    # the windows holding the whole pulse start at 19.5, 20 or 20.5 m: centres 20.5-21.5
    assert s_w[0] + 20.5 - 1e-9 <= d["s_at_max"] <= s_w[0] + 21.5 + 1e-9
    assert d["limit"] == pytest.approx(10e3 + P / 3.0, rel=1e-15)
    # Y/Q towards the flange: the left wheel's +Y/Q sees the pulse, the right wheel's
    # -Y/Q sees only its negative (the largest towards its flange is ~0)
    assert out["yq"]["L"]["max"] == pytest.approx(A_pk / 8.0 / 50e3, rel=1e-4)
    assert abs(out["yq"]["R"]["max"]) < 1e-6
    tanf = math.tan(math.radians(70.0))
    assert out["yq"]["L"]["nadal"] == pytest.approx((tanf - 0.32) / (1 + 0.32 * tanf), rel=1e-14)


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


# ------------------------------------------------------------------------------ Nadal


@pytest.mark.slow_without_native
def test_nadal_limit_uses_the_flange_angle_of_the_wheel_profile(quick):
    """The flange angle is the steepest slope of the S1002 flange face; computed here
    from the profile's own slope on a 1 µm grid between the flange tip and the tape
    circle. The assessment samples the spline every 0.02 mm of arc; at the steepest
    point the slope is stationary, so the two agree to far better than 0.01 deg."""
    from railmj.contact.shipped_profiles import load_profile

    w = load_profile("S1002", "wheel")
    y = np.arange(w.flange_tip + 1e-6, -1e-3, 1e-6)
    gamma = math.atan(float(np.max(w.slope(y))))
    plan = A.prepare({"vehicle": {"name": "four-axle"}, "track": {"kind": "erri-low"}})
    assert plan.contact["kind"] == "profiles" and plan.mu == 0.32  # the assessment's default
    assert math.degrees(plan.flange["value"]) == pytest.approx(math.degrees(gamma), abs=0.01)
    assert 69.5 < math.degrees(gamma) < 70.5  # S1002's nominal 70 deg flange

    _, _, a = quick
    g, mu = a["contact"]["flange_angle"]["value"], a["contact"]["mu"]
    assert g == pytest.approx(gamma, abs=math.radians(0.01))
    nadal = (math.tan(g) - mu) / (1 + mu * math.tan(g))
    rows = [c for c in a["checks"] if c["name"].endswith("against Nadal") and c["limit"]]
    assert rows, "no Nadal row (curve case)"
    for c in rows:
        assert c["limit"] == pytest.approx(nadal, rel=1e-12)
        assert c["passed"] == (c["value"] <= nadal)


def test_linear_contact_takes_70_degrees():
    plan = A.prepare(
        {
            "vehicle": {"name": "four-axle", "contact": {"kind": "linear"}},
            "track": {"kind": "erri-low"},
        }
    )
    assert plan.contact["kind"] == "linear"
    assert plan.flange["value"] == pytest.approx(math.radians(70.0), rel=1e-15)
    assert "70" in plan.flange["source"]


# ------------------------------------------------------- steady-curving balance at rest


@pytest.mark.slow_without_native
def test_track_shift_force_of_the_whole_vehicle_balances_the_cant_excess_at_low_speed():
    """At 6 m/s in R 300 m with 100 mm cant the vehicle stands on the low rail: in the
    steady curve the suspension forces are internal, so the rails carry the whole
    vehicle's unbalanced lateral force, ΣY over all wheelsets = -m (V²/R - g sin c)
    = +20.8 kN (towards the curve's centre, the left). Tolerance 0.5 %: the model
    applies the cant load as m g c (small angle), 19 N (0.09 %) above m g sin c, and
    2 s after the rear wheelset entered the steady curve the entry transient has left
    about 30 N (0.15 %); a sum over the wrong wheelsets, a sign error or the wrong
    mass would be off by 25 % or more."""
    from railmj.core.constants import GRAVITY

    plan = A.prepare({"vehicle": {"name": "four-axle"}, "track": {"kind": "erri-low"}})
    runner = A.Runner(plan, True, lambda m: None)
    row = A.steady_curve(
        lambda cfg, v: runner.run("balance", cfg, v),
        runner.config,
        300.0,
        0.100,
        6.0,
        plan.span,
        plan.mass,
        2.0,
        1.0,
    )
    assert row["status"] == "ok", row.get("reason")
    c = math.asin(0.1 / 1.5)
    expected = -39000.0 * (6.0**2 / 300.0 - GRAVITY * math.sin(c))
    assert expected > 20e3
    assert row["sumY_expected"] == pytest.approx(expected, rel=1e-12)
    assert row["sumY_total"] == pytest.approx(expected, rel=5e-3)


# ----------------------------------------------------------------------- peak counting


def _lobes(amplitudes_g, fs=200.0, half_period=0.25):
    """Half-sine lobes of alternating sign with the given peak amplitudes [g], in m/s²."""
    n = int(round(half_period * fs))
    ph = np.sin(np.pi * (np.arange(n) + 0.5) / n)
    out = [(-1) ** k * a * G * ph for k, a in enumerate(amplitudes_g)]
    return np.concatenate(out)


def test_peak_counting_of_a_known_signal_through_the_assessment():
    """Twenty complete half-waves whose peaks are 0.01, 0.03, 0.05, 0.07 g (five times
    each) between two small lobes that the ends may cut (discarded): 75 % of the peaks
    lie above 0.02 g, 50 % above 0.04 g, 25 % above 0.06 g, none above 0.08 g. The
    levels lie 0.01 g from every peak; the 10 Hz low-pass moves a 2 Hz lobe's peak by
    far less than that. Against the line (0.02 g, 80 %), (0.04 g, 40 %) the first level
    passes and the second fails."""
    amps = [0.004] + [0.01, 0.03, 0.05, 0.07] * 5 + [0.004]
    a = _lobes(amps)
    line = A.check_acceptance_line([[0.02, 80.0], [0.04, 40.0]], "test")
    settings = {
        "levels": [0.02, 0.04, 0.06, 0.08],
        "hysteresis": 0.002,
        "lowpass": 10.0,
        "line": line,
    }
    res = A.peak_check({"floor": a}, 200.0, settings)["floor"]
    assert res["n_peaks"] == 20
    assert list(res["percent_exceeding"]) == [75.0, 50.0, 25.0, 0.0]
    assert [r["passed"] for r in res["line"]] == [True, False]
    assert res["passed"] is False
    # without the low-pass the peaks are the lobes' own maxima (to the sampling)
    raw = A.peak_check({"floor": a}, 200.0, {**settings, "lowpass": 0.0})["floor"]
    assert np.max(raw["peaks_g"]) == pytest.approx(0.07, rel=1e-3)


# --------------------------------------------------------------------- unstable design


@pytest.mark.slow_without_native
def test_design_above_its_critical_speed_is_reported_unstable_without_numbers():
    """kbx = 2 MN/m puts the linear critical speed near 40 m/s, below the sweep's 44.7:
    the stability check gives no sliding RMS, the run at 44.7 m/s is not made, the
    verdict is 'unstable' and the exit code 1."""
    r = railmj(
        "assess", EXAMPLE, "--quick", "--only", "stability", "--json",
        "--set", "vehicle.suspension.primary_longitudinal.kbx=2e6",
    )  # fmt: skip
    assert r.returncode == 1, r.stderr
    a = json.loads(r.stdout)
    assert a["status"] == "unstable"
    assert any("critical speed" in u["what"] for u in a["unstable"])
    cs = a["linear_stability"]["critical_speed"]
    assert 8.9 < cs < 44.7
    rms = [c for c in a["checks"] if c["name"].startswith("sliding RMS")]
    assert len(rms) == 4
    assert all(c["value"] is None and c["status"] == "unstable" for c in rms)
    assert a["stability"]["status"] == "unstable" and "max" not in a["stability"]
    assert not any(run["status"] == "ok" for run in a["runs"])
    r2 = railmj(
        "assess", EXAMPLE, "--quick", "--only", "stability",
        "--set", "vehicle.suspension.primary_longitudinal.kbx=2e6",
    )  # fmt: skip
    assert "UNSTABLE" in r2.stdout and "below the highest sweep speed" in r2.stdout


@pytest.mark.slow_without_native
def test_a_run_that_stops_with_a_wheel_lift_is_reported_unstable():
    """R 200 m with 100 mm cant at 40 m/s: 7.3 m/s² of unbalanced lateral acceleration,
    far beyond what the wheels can take without unloading the inner ones fully."""
    r = railmj(
        "assess", EXAMPLE, "--quick", "--only", "curve", "--json",
        "--set", "assess.curve.speed=40",
    )  # fmt: skip
    assert r.returncode == 1, r.stderr
    a = json.loads(r.stdout)
    assert a["status"] == "unstable"
    assert a["curve_transition"]["status"] == "unstable"
    assert "run stopped" in a["curve_transition"]["reason"]
    rows = [c for c in a["checks"] if c["group"] == "curve"]
    assert rows and all(c["value"] is None and c["status"] == "unstable" for c in rows)
    assert "sumY" not in a["curve_transition"]


# ------------------------------------------------------------------------- bad input


def test_non_monotonic_acceptance_line_is_refused_before_anything_runs(tmp_path):
    bad = tmp_path / "line.csv"
    bad.write_text("level_g,max_percent\n0.03,20\n0.05,25\n")
    r = railmj("assess", EXAMPLE, "--acceptance-line", bad, "--out", tmp_path / "o")
    assert r.returncode == 2
    assert "must not increase with level" in r.stderr and "line 3" in r.stderr, r.stderr
    assert "0.05 g, 25 %" in r.stderr
    assert not (tmp_path / "o").exists()
    bad.write_text("0.05,5\n0.03,20\n")
    r = railmj("assess", EXAMPLE, "--acceptance-line", bad)
    assert r.returncode == 2 and "strictly increasing" in r.stderr and "line 2" in r.stderr
    r = railmj("assess", EXAMPLE, "--set", "assess.peak_counting.line=[[0.05, 5], [0.03, 20]]")
    assert r.returncode == 2
    assert "assess.peak_counting.line" in r.stderr and "strictly increasing" in r.stderr
    bad.write_text("0.03;20\n")
    r = railmj("assess", EXAMPLE, "--acceptance-line", bad)
    assert r.returncode == 2 and "line 1" in r.stderr and "level_g,max_percent" in r.stderr


@pytest.mark.parametrize(
    "setting, words",
    [
        ("vehicle.contact.profiles.wheel=no_such_wheel.prw", ["vehicle.contact.profiles.wheel"]),
        ("vehicle.name=five-axle", ["five-axle"]),
        ("assess.distance=-5", ["assess.distance", "m"]),
        ("assess.kink.start=100", ["assess.kink.start", "m"]),
        ("assess.friendliness.radii=[300.0]", ["assess.friendliness", "same length"]),
    ],
)
def test_bad_input_is_a_clear_error_exit_2(setting, words, tmp_path):
    r = railmj("assess", EXAMPLE, "--quick", "--set", setting, "--out", tmp_path / "o")
    assert r.returncode == 2, r.stdout + r.stderr
    for w in words:
        assert w in r.stderr, r.stderr
    assert "Traceback" not in r.stderr
    assert not (tmp_path / "o").exists()


# ------------------------------------------------------------------- outputs as a whole


@pytest.mark.slow_without_native
def test_quick_assessment_writes_every_number_with_unit_limit_and_verdict(quick):
    folder, proc, a = quick
    assert proc.rc == (0 if a["status"] == "passed" else 1)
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
            assert c["passed"] == ok or c["group"] == "peaks", c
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
