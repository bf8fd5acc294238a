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
