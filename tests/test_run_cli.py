"""Tier E: ``railmj run`` end to end on small inputs, including bad inputs."""

import json
from pathlib import Path

import pytest
from clihelp import REQUIRED_JSON_KEYS, railmj

ROOT = Path(__file__).resolve().parents[1]
SHORT = [
    "--set",
    "simulation.duration=3",
    "--set",
    "simulation.settle=1",
    "--set",
    "track.length=300",
]


def test_run_json_keys(tmp_path):
    r = railmj("run", "examples/ride.toml", *SHORT, "--json", "--out", str(tmp_path / "o"))
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    for key in REQUIRED_JSON_KEYS:
        assert key in out, key
    assert out["speed"] == 31.0 and out["steps"] > 0
    assert set(out["tgamma_per_wheel"]) == {"front_left", "front_right", "rear_left", "rear_right"}
    for f in ["summary.json", "timeseries.npz", "config.toml"]:
        assert (tmp_path / "o" / f).is_file()


def test_set_sweeps_a_value():
    a = json.loads(railmj("run", "examples/curving.toml", "--json").stdout)
    b = json.loads(
        railmj(
            "run",
            "examples/curving.toml",
            "--json",
            "--set",
            "vehicle.suspension.longitudinal.Kx=2e6",
        ).stdout
    )
    assert b["tgamma_mean"] > 2 * a["tgamma_mean"]


def test_resolved_config_reruns_identically(tmp_path):
    r = railmj("run", "examples/ride.toml", *SHORT, "--json", "--out", str(tmp_path / "a"))
    first = json.loads(r.stdout)
    r2 = railmj("run", str(tmp_path / "a" / "config.toml"), "--json")
    assert r2.returncode == 0, r2.stderr
    assert json.loads(r2.stdout)["rms_lateral_accel_cog"] == first["rms_lateral_accel_cog"]


@pytest.mark.parametrize(
    "setting,message",
    [
        ("track.kind=nope", "unknown track kind 'nope'"),
        ("vehicle.suspension.lateral.layout=Ly9", "layout must be one of"),
        ("simulation.speed=-5", r"simulation.speed must be > 0 [m/s], got -5"),
        ("vehicle.contact.conicity=1.5", "conicity must be in (0, 1) [-], got 1.5"),
        ("vehicle.contact.conicity=0", "conicity must be in (0, 1)"),
        ("simulation.sped=3", "unknown --set key 'simulation.sped'"),
        ("vehicle.carbody.mass=-3", "vehicle.carbody.mass must be > 0 [kg], got -3"),
        ("vehicle.suspension.lateral.c=-1", "damper c must be >= 0 [N s/m], got -1"),
    ],
)
def test_bad_input_is_named(setting, message):
    r = railmj("run", "examples/ride.toml", *SHORT, "--set", setting)
    assert r.returncode == 2, r.stdout + r.stderr
    assert message in r.stderr, r.stderr


def test_missing_and_malformed_csv(tmp_path):
    cfg = tmp_path / "missing.toml"
    cfg.write_text(f'[track]\nkind = "measured"\npath = "{tmp_path / "nope.csv"}"\n')
    r = railmj("run", str(cfg))
    assert r.returncode == 2 and "nope.csv" in r.stderr, r.stderr
    bad = tmp_path / "bad.csv"
    bad.write_text("s,lateral_mm\n0,1\n1,abc\n")
    cfg = tmp_path / "m.toml"
    cfg.write_text(
        f'[track]\nkind = "measured"\npath = "{bad}"\n[simulation]\nduration = 1.0\nsettle = 0.1\n'
    )
    r = railmj("run", str(cfg))
    assert r.returncode == 2 and "abc" in r.stderr, r.stderr


def test_missing_config_file():
    r = railmj("run", "no/such.toml")
    assert r.returncode == 2 and "does not exist" in r.stderr


def test_diverging_run_is_reported_and_writes_nothing(tmp_path):
    out = tmp_path / "o"
    r = railmj(
        "run", "examples/ride.toml", *SHORT, "--set", "simulation.timestep=0.02", "--out", str(out)
    )
    assert r.returncode == 1, r.stdout + r.stderr
    assert "diverged at t =" in r.stderr and (
        "y1" in r.stderr or "psi" in r.stderr or "y2" in r.stderr or "yc" in r.stderr
    )
    assert not (out / "summary.json").exists()
