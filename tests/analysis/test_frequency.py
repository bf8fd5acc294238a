"""The frequency-domain ride (railmj.analysis.frequency) and the CLI's linear commands."""

import json

import numpy as np
import pytest

from railmj.analysis.frequency import frequency_run
from railmj.sim.metrics import en12299
from tests.clihelp import REQUIRED_JSON_KEYS, railmj


def test_psd_and_realisation_agree():
    """RMS from the PSD and from a long realisation of the same spectrum agree (the
    realisation's mean square over its whole period is the band integral exactly)."""
    cfg = {
        "track": {"kind": "random", "seed": 5, "length": 5000.0},
        "simulation": {"speed": 31.0, "duration": 155.0, "settle": 0.1},
    }
    out = frequency_run(cfg)
    # the window covers 96 % of the track period: a few % of statistical scatter
    assert out["rms_lateral_accel"] == pytest.approx(out["rms_lateral_accel_psd"], rel=0.05)


def test_wd_weighting_shape():
    # lateral Wd: ~flat (gain 1) between 0.5 and 2 Hz, falling ~1/f above 2 Hz
    assert en12299(1.0, "Wd") == pytest.approx(1.0, abs=0.05)
    assert en12299(16.0, "Wd") == pytest.approx(2.0 / 16.0, rel=0.15)
    assert en12299(0.05, "Wd") < 0.05


def test_cli_modes_and_frequency_run():
    r = railmj("modes", "examples/ride.toml", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["stable"] and {m["label"] for m in out["modes"]} >= {
        "carbody lateral",
        "carbody yaw",
    }
    r = railmj(
        "run",
        "examples/ride.toml",
        "--method",
        "frequency",
        "--json",
    )
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    for key in REQUIRED_JSON_KEYS:
        assert key in out, key
    r = railmj(
        "run",
        "examples/ride.toml",
        "--method",
        "frequency",
        "--set",
        "simulation.speed=70",
    )
    assert r.returncode == 1 and "unstable" in r.stderr


def test_measured_track_goes_through_its_fft(tmp_path):
    """A realisation written to CSV and read back as `measured` (grid FFT path) gives the
    same frequency-domain ride as the generated track (harmonics path)."""
    from railmj.track import make_track, write_measured_csv

    gen_cfg = {"kind": "random", "seed": 9, "length": 2000.0, "grid_step": 0.05}
    track = make_track(gen_cfg)
    s = np.arange(0.0, 2000.0, 0.05)
    path = tmp_path / "track.csv"
    write_measured_csv(path, s, track.sample(s))
    sim = {"speed": 31.0, "duration": 50.0, "settle": 10.0}
    a = frequency_run({"track": gen_cfg, "simulation": sim}, psd=False)
    b = frequency_run({"track": {"kind": "measured", "path": str(path)}, "simulation": sim})
    # the CSV is the realisation sampled every 5 cm (cubic-spline read back): the spectra
    # agree far inside the band, so the RMS agrees to well under 1 %
    assert b["rms_lateral_accel"] == pytest.approx(a["rms_lateral_accel"], rel=0.01)


# -- the ride over the track's statistics, and each track component's share

#: the two-axle vehicle (one ride point, the carbody's CoG) at 31 m/s on a short
#: four-channel ERRI track; a 15 s window (465 m) covers under half the track's period,
#: so each realisation's mean square over it scatters about the expected value (the
#: coarsest grid the kind allows: the frequency method reads the harmonics, not the grid)
_ERRI = {
    "track": {"kind": "erri-low", "seed": 1, "length": 1000.0, "grid_step": 0.375},
    "simulation": {"speed": 31.0, "duration": 20.0, "settle": 5.0},
}


def test_psd_mean_square_is_the_mean_over_realisations():
    """The PSD's mean square is the expected value of a realisation's windowed mean
    square: over N = 120 realisations (seeds 1-120) their mean lies within 3 standard
    errors (std / sqrt(N) of the members' mean squares) of it. The realisations' power
    sits on the track's Fourier lattice (bins of 2π/1000 rad/m), whose bias against the
    PSD integral is far below that standard error (about 1 %)."""
    from railmj.analysis.frequency import ride_evaluation

    n = 120
    ens = ride_evaluation({**_ERRI, "ride": {"measure": "ensemble", "realisations": n}})
    psd = ride_evaluation({**_ERRI, "ride": {"measure": "psd"}})
    assert list(psd["points"]) == ["cog"]  # one ride point: the measure is its RMS
    ms = np.square(ens["ride_ensemble"]["values"])
    se = np.std(ms, ddof=1) / np.sqrt(n)
    assert se < 0.05 * np.mean(ms)  # the test can tell a wrong expectation apart
    assert abs(np.mean(ms) - psd["rms_lateral_accel"] ** 2) < 3 * se
    # the statistics reported are those of the values
    e = ens["ride_ensemble"]
    assert e["seeds"] == list(range(1, n + 1))
    assert e["mean"] == pytest.approx(np.mean(e["values"]), rel=1e-12)
    assert e["std"] == pytest.approx(np.std(e["values"], ddof=1), rel=1e-12)
    assert e["max"] == max(e["values"]) == e["values"][e["worst_seed"] - 1]
    assert e["min"] == min(e["values"])
    assert ens["rms_lateral_accel"] == e["mean"]


def test_an_ensemble_of_one_is_the_realisation_bit_for_bit():
    from railmj.analysis.frequency import ride_evaluation

    one = ride_evaluation({**_ERRI, "ride": {"measure": "ensemble", "seeds": [1]}})
    today = ride_evaluation(_ERRI)
    assert one["rms_lateral_accel"] == today["rms_lateral_accel"]
    assert one["points"] == today["points"]
    assert today["ride_measure"] == "realisation" and one["ride_measure"] == "ensemble"
    worst = ride_evaluation(
        {**_ERRI, "ride": {"measure": "ensemble", "seeds": [2, 1], "statistic": "worst"}}
    )
    assert worst["rms_lateral_accel"] == max(worst["ride_ensemble"]["values"])


#: the four-axle vehicle (ride points above the bogie centres) on the same kind of track:
#: it rolls with the cross-level, as study 3's
_FOUR = {
    "vehicle": {"name": "four-axle"},
    "track": {"kind": "erri-low", "seed": 1, "length": 800.0},
    "simulation": {"speed": 33.5, "duration": 20.0, "settle": 5.0},
}


def test_component_shares_of_a_run():
    """A frequency run's shares: on the realisation, shares and cross terms add to 1 to
    round-off (the responses to the components add); from the PSD, each share is the
    ratio of that component's psd_rms² (summed over the ride points) to the total's;
    the gauge is no input of the linearised vehicle (share 0)."""
    from railmj.analysis.frequency import psd_rms
    from railmj.analysis.linear import linearise, vehicle_at
    from railmj.sim.runconfig import resolve_config
    from railmj.track import make_track

    out = frequency_run(_FOUR)
    sh = out["ride_shares"]
    total = sum(sh[c] for c in ("lateral", "vertical", "cross_level", "gauge"))
    assert total + sum(sh["cross_terms"].values()) == pytest.approx(1.0, abs=1e-12)
    assert sh["gauge"] == 0.0 and set(sh["cross_terms"]) == {
        "lateral+vertical", "lateral+cross_level", "vertical+cross_level"
    }  # fmt: skip
    # alignment and cross-level both drive the floor, and this draw has a cross term
    assert sh["lateral"] > 0.3 and sh["cross_level"] > 0.1
    assert abs(sh["cross_terms"]["lateral+cross_level"]) > 1e-3
    rc = resolve_config(_FOUR)
    veh = vehicle_at(rc.vehicle, rc.speed, data_dir=rc.data_dir)
    lin, track = linearise(veh), make_track(rc.track)
    outs = [f"a_y@{p}" for p in out["ride_points"]]
    whole = sum(psd_rms(lin, track, o) ** 2 for o in outs)
    for c in ("lateral", "vertical", "cross_level"):
        part = sum(psd_rms(lin, track, o, components=[c]) ** 2 for o in outs)
        assert out["ride_shares_psd"][c] == pytest.approx(part / whole, rel=1e-9, abs=1e-15)
    assert out["ride_shares_psd"]["gauge"] == 0.0
    assert sum(out["ride_shares_psd"].values()) == pytest.approx(1.0, abs=1e-12)


def test_psd_ride_measure_agrees_with_psd_rms():
    """The ride measure's PSD integral (400 log-spaced points at least) agrees with
    psd_rms's 2000-point integral to its stated accuracy (2e-5), and with the run's
    rms_lateral_accel_psd."""
    from railmj.analysis.frequency import ride_evaluation

    psd = ride_evaluation({**_ERRI, "ride": {"measure": "psd"}})
    run = frequency_run(_ERRI)
    assert psd["rms_lateral_accel"] == pytest.approx(run["rms_lateral_accel_psd"], rel=2e-5)
    assert psd["ride_shares_psd"] == pytest.approx(run["ride_shares_psd"], rel=1e-4, abs=1e-12)


def test_the_psd_grid_resolves_a_lightly_damped_mode():
    """At 55 m/s the two-axle vehicle's least damped mode (damping ratio 0.004, 6.6 Hz)
    lies in the band: the ride measure's grid is refined for it (its step in log
    frequency a quarter of the damping ratio) and its mean square agrees with a
    100 000-point integral to 1e-5, where a fixed 400-point grid is 4 % off."""
    from railmj.analysis.frequency import psd_mean_squares, psd_rms
    from railmj.analysis.linear import linearise, vehicle_at
    from railmj.sim.runconfig import resolve_config
    from railmj.track import make_track

    rc = resolve_config(_ERRI)
    veh = vehicle_at(rc.vehicle, 55.0, data_dir=rc.data_dir)
    lin, track = linearise(veh, outputs=["a_y@cog"]), make_track(rc.track)
    assert 0 < lin.least_damped().damping_ratio < 0.01
    ms = float(sum(psd_mean_squares(lin, track, ["a_y@cog"]).values())[0])
    dense = psd_rms(lin, track, "a_y@cog", npts=100_000) ** 2
    assert ms == pytest.approx(dense, rel=1e-5)
    assert abs(psd_rms(lin, track, "a_y@cog", npts=400) ** 2 / dense - 1) > 0.01
