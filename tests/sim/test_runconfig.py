"""railmj.sim.runconfig: a run config resolved once (the module docstring is the
contract): defaults filled, relative paths made absolute against the config file's
folder, cross-field checks naming both fields and the unit, unknown keys refused with the
known ones listed, ``to_dict`` re-runnable, ``with_changes`` checked again."""

from __future__ import annotations

from pathlib import Path

import pytest

from railmj.core.errors import ConfigError, ParameterError
from railmj.sim.runconfig import (
    DEFAULT_SIMULATION,
    MAX_MEMORY_GIB,
    MAX_STEPS,
    RunConfig,
    absolute_paths,
    load_run_config,
    resolve_config,
)
from railmj.vehicles import default_vehicle_file

#: the documented defaults of [simulation] (module docstring of railmj.sim.runconfig)
DOCUMENTED = {
    "speed": 31.0,
    "duration": 30.0,
    "settle": 5.0,
    "start": "auto",
    "integrator": "auto",
    "timestep": "auto",
    "metrics_window": [],
    "divergence_limit": 0.5,
    "max_memory": 4.0,
    "max_steps": 100_000_000,
    "initial": {},
}


def test_empty_config_gets_every_documented_default():
    rc = resolve_config({})
    assert isinstance(rc, RunConfig)
    assert rc.simulation == DOCUMENTED
    assert DEFAULT_SIMULATION == DOCUMENTED
    assert (MAX_MEMORY_GIB, MAX_STEPS) == (4.0, 100_000_000)
    assert rc.vehicle["name"] == "two-axle"
    assert rc.track == {"kind": "random"}
    assert rc.output == {}
    assert rc.speed == 31.0 and type(rc.speed) is float


def test_given_values_are_kept_and_the_rest_defaulted():
    rc = resolve_config({"simulation": {"speed": 50, "duration": 8, "initial": {"y1": 0.002}}})
    assert rc.simulation == {
        **DOCUMENTED,
        "speed": 50.0,
        "duration": 8.0,
        "initial": {"y1": 0.002},
    }
    assert type(rc.simulation["duration"]) is float


def test_a_config_is_resolved_once():
    rc = resolve_config({"simulation": {"duration": 10.0}})
    assert resolve_config(rc) is rc


def test_settle_not_shorter_than_duration_names_both_fields_and_unit():
    for settle in (2.0, 3.0):
        with pytest.raises(ParameterError) as info:
            resolve_config({"simulation": {"duration": 2.0, "settle": settle}})
        msg = str(info.value)
        for part in ("simulation.settle", f"({settle} s)", "simulation.duration", "(2.0 s)"):
            assert part in msg, (part, msg)
    assert resolve_config({"simulation": {"duration": 2.0, "settle": 1.999}}).simulation[
        "settle"
    ] == pytest.approx(1.999)


def test_unknown_top_level_key_lists_the_known_keys():
    with pytest.raises(ConfigError) as info:
        resolve_config({"simulaton": {}})
    msg = str(info.value)
    assert "'simulaton'" in msg
    assert "['method', 'output', 'ride', 'simulation', 'track', 'vehicle']" in msg


def test_unknown_simulation_key_lists_the_known_keys():
    with pytest.raises(ConfigError) as info:
        resolve_config({"simulation": {"sped": 3}})
    assert "'simulation.sped'" in str(info.value)
    assert str(sorted(DOCUMENTED)) in str(info.value)


@pytest.mark.parametrize(
    "sim,parts",
    [
        ({"speed": 0}, ["simulation.speed", "[0.1, 200]", "m/s"]),
        ({"speed": 200.5}, ["simulation.speed", "200.5", "m/s"]),
        ({"timestep": 0.2}, ["simulation.timestep", "[1e-06, 0.1]", "[s]"]),
        ({"integrator": "rk5"}, ["simulation.integrator", "'rk5'", "'rk4'"]),
        ({"max_steps": 0}, ["simulation.max_steps", ">= 1"]),
        ({"initial": {"y1": 1.5}}, ["simulation.initial.y1", "[-1, 1]", "m or rad"]),
        ({"metrics_window": [3.0, 1.0]}, ["simulation.metrics_window", "t0 < t1", "[s]"]),
        ({"metrics_window": [1.0]}, ["simulation.metrics_window", "[1.0]"]),
        (
            {"duration": 10.0, "metrics_window": [1.0, 11.0]},
            ["simulation.metrics_window", "ends after the run", "10.0 s"],
        ),
    ],
)
def test_simulation_values_are_refused_naming_field_value_and_unit(sim, parts):
    with pytest.raises((ConfigError, ParameterError)) as info:
        resolve_config({"simulation": sim})
    for part in parts:
        assert part in str(info.value), (part, str(info.value))


def test_metrics_window_inside_the_run_is_taken():
    rc = resolve_config({"simulation": {"duration": 10.0, "metrics_window": [2, 10.0]}})
    assert rc.simulation["metrics_window"] == [2.0, 10.0]


@pytest.mark.parametrize(
    "cfg,parts",
    [
        ([1, 2], ["a run config must be a table", "list"]),
        ({"vehicle": 3}, ["vehicle must be a table", "3"]),
        ({"vehicle": {"file": 5}}, ["vehicle.file", "path", "5"]),
        ({"track": "random"}, ["track must be a table", "kind"]),
        ({"method": "fourier"}, ["method", "['time', 'frequency']", "'fourier'"]),
        ({"output": {"decimate": 0}}, ["output.decimate", ">= 1"]),
    ],
)
def test_bad_tables_are_refused(cfg, parts):
    with pytest.raises((ConfigError, ParameterError)) as info:
        resolve_config(cfg)
    for part in parts:
        assert part in str(info.value), (part, str(info.value))


def test_track_kind_defaults_to_random_and_keeps_its_keys():
    rc = resolve_config({"track": {"seed": 4, "length": 300.0}})
    assert rc.track == {"kind": "random", "seed": 4, "length": 300.0}


def test_the_source_is_not_changed():
    src = {"simulation": {"duration": 3.0, "settle": 1.0}, "track": {"seed": 2}}
    rc = resolve_config(src)
    rc.simulation["duration"] = 99.0
    rc.track["seed"] = 99
    assert src == {"simulation": {"duration": 3.0, "settle": 1.0}, "track": {"seed": 2}}


# ----------------------------------------------------------------- paths


def test_absolute_paths_against_the_base_folder(tmp_path):
    cfg = {
        "vehicle": {"file": "veh/my.toml"},
        "track": {"kind": "sum", "tracks": [{"kind": "measured", "path": "a.csv"}]},
    }
    got = absolute_paths(cfg, tmp_path)
    assert got["vehicle"]["file"] == str(tmp_path / "veh" / "my.toml")
    assert got["track"]["tracks"][0]["path"] == str(tmp_path / "a.csv")
    assert cfg["vehicle"]["file"] == "veh/my.toml"  # the input is not changed
    single = absolute_paths({"track": {"kind": "measured", "path": "m.csv"}}, tmp_path)
    assert single["track"]["path"] == str(tmp_path / "m.csv")


def test_absolute_paths_leave_absolute_paths_and_shipped_profiles(tmp_path):
    elsewhere = str(Path("/somewhere/else.csv"))
    cfg = {
        "track": {"kind": "measured", "path": elsewhere},
        "vehicle": {"contact": {"profiles": {"wheel": "S1002", "rail": "my_rail.csv"}}},
    }
    got = absolute_paths(cfg, tmp_path)
    assert got["track"]["path"] == elsewhere
    profiles = got["vehicle"]["contact"]["profiles"]
    assert profiles["rail"] == str(tmp_path / "my_rail.csv")
    assert profiles["wheel"] == "S1002"  # a shipped profile's name, not a path


def test_load_run_config_resolves_relative_paths_against_its_folder(tmp_path, monkeypatch):
    """A config file in a folder names a vehicle file and a CSV relatively: both become
    absolute against that folder, whatever the working directory."""
    folder = tmp_path / "cfgs"
    (folder / "veh").mkdir(parents=True)
    shipped = default_vehicle_file("two-axle")
    text = shipped.read_text(encoding="utf-8").replace(
        'model = "vehicle.xml"', f"model = {str(shipped.parent / 'vehicle.xml')!r}"
    )
    (folder / "veh" / "mine.toml").write_text(text, encoding="utf-8")
    (folder / "run.toml").write_text(
        '[vehicle]\nfile = "veh/mine.toml"\n[track]\nkind = "measured"\npath = "m.csv"\n'
        "[simulation]\nduration = 2.0\nsettle = 0.5\n",
        encoding="utf-8",
    )
    monkeypatch.chdir(tmp_path)
    cfg = load_run_config("cfgs/run.toml", ["simulation.speed=40"])
    assert cfg["vehicle"]["file"] == str(folder.resolve() / "veh" / "mine.toml")
    assert cfg["track"]["path"] == str(folder.resolve() / "m.csv")
    assert cfg["simulation"] == {"duration": 2.0, "settle": 0.5, "speed": 40}
    rc = resolve_config(cfg)
    assert rc.vehicle_file == cfg["vehicle"]["file"]
    assert rc.data_dir == (folder / "veh").resolve()
    # the vehicle table holds the vehicle's parameters only (no hidden keys)
    assert not {"file", "_dir"} & set(rc.vehicle)
    assert rc.to_dict()["vehicle"]["file"] == cfg["vehicle"]["file"]
    assert rc.speed == 40.0


def test_load_run_config_without_a_file_is_the_overrides():
    assert load_run_config(None, ["simulation.duration=4"]) == {"simulation": {"duration": 4}}


# --------------------------------------------------------- to_dict, with_changes


def test_to_dict_round_trips_to_an_equal_config():
    rc = resolve_config(
        {
            "vehicle": {"suspension": {"lateral": {"layout": "Ly1", "Ky": 2.5e5, "c": 1.5e4}}},
            "track": {"kind": "kink", "amplitude": 0.01, "start": 10.0, "length": 5.0},
            "simulation": {"speed": 40.0, "duration": 3.0, "settle": 1.0, "initial": {"y1": 1e-3}},
            "output": {"decimate": 2},
        }
    )
    d = rc.to_dict()
    assert not any(k.startswith("_") for k in d["vehicle"])
    again = resolve_config(d)
    assert again.to_dict() == d
    assert again.simulation == rc.simulation
    assert again.track == rc.track
    assert again.output == rc.output == {"decimate": 2}
    assert {k: v for k, v in again.vehicle.items()} == rc.vehicle
    assert "output" not in resolve_config({}).to_dict()


def test_to_dict_is_a_copy():
    rc = resolve_config({"simulation": {"duration": 3.0, "settle": 1.0}})
    d = rc.to_dict()
    d["simulation"]["duration"] = 77.0
    d["track"]["kind"] = "curve"
    assert rc.simulation["duration"] == 3.0 and rc.track["kind"] == "random"


def test_with_changes_changes_and_checks_again():
    rc = resolve_config({"simulation": {"duration": 3.0, "settle": 1.0}})
    faster = rc.with_changes(simulation={"speed": 60.0})
    assert faster.speed == 60.0 and faster.simulation["duration"] == 3.0
    assert rc.speed == 31.0
    with pytest.raises(ParameterError, match=r"simulation\.speed.*m/s"):
        rc.with_changes(simulation={"speed": -1.0})
    with pytest.raises(ParameterError, match=r"simulation\.settle \(5\.0 s\)"):
        rc.with_changes(simulation={"settle": 5.0})
    m0 = rc.vehicle["carbody"]["mass"]
    heavy = rc.with_changes(vehicle={"carbody": {"mass": 2 * m0}})
    assert heavy.vehicle["carbody"]["mass"] == 2 * m0
    assert rc.vehicle["carbody"]["mass"] == m0
    with pytest.raises((ConfigError, ParameterError), match=r"vehicle\.carbody\.mass"):
        rc.with_changes(vehicle={"carbody": {"mass": -5.0}})


@pytest.mark.parametrize(
    "changes",
    [
        {"simulation": {"speed": 22.4}, "vehicle": {"contact": {"conicity": 0.3}}},
        {"vehicle": {"suspension": {"lateral": {"c": 3.0e4}}}},
        {"vehicle": {"suspension": {"lateral": {"layout": "Ly1", "Ky": 3.0e5, "c": 1.0e4}}}},
        {"vehicle": {"carbody": {"mass": 2.0e4}, "contact": {"mu": 0.4}}},
        {"track": {"kind": "random", "seed": 7, "length": 900.0}},
    ],
)
def test_with_changes_equals_a_fresh_resolution_of_the_changed_config(changes):
    """with_changes re-checks only what changed, without reading files; the result must
    be the config a fresh resolve_config of the changed table gives, key order too (the
    order reaches config.toml)."""
    import json

    rc = resolve_config(
        {
            "vehicle": {
                "suspension": {
                    "lateral": {"layout": "Ly4", "Ky": 2.5e5, "k": 6e5, "c": 2e4, "bp": 400.0}
                }
            },
            "simulation": {"duration": 3.0, "settle": 1.0},
        }
    )
    derived = rc.with_changes(**changes)
    src = rc.to_dict()
    if "track" in changes:
        src["track"] = changes["track"]
    src["simulation"].update(changes.get("simulation", {}))
    veh = changes.get("vehicle", {})
    for part, table in veh.items():
        if part == "suspension":
            # a layout change starts the site again, as in a config file
            for site, tab in table.items():
                old = src["vehicle"]["suspension"][site]
                src["vehicle"]["suspension"][site] = (
                    dict(tab) if "layout" in tab else {**old, **tab}
                )
        else:
            src["vehicle"][part] = {**src["vehicle"][part], **table}
    fresh = resolve_config(src)
    assert json.dumps(derived.to_dict()) == json.dumps(fresh.to_dict())
    assert derived.data_dir == fresh.data_dir and derived.vehicle_file == fresh.vehicle_file
    assert rc.to_dict() != derived.to_dict()  # the change took


def test_with_changes_refuses_a_bad_contact_value_naming_it():
    rc = resolve_config({})
    with pytest.raises((ConfigError, ParameterError), match=r"vehicle\.contact\.conicity"):
        rc.with_changes(vehicle={"contact": {"conicity": -0.1}})


def test_the_ride_table_is_kept_and_derived_with_the_config():
    """``[ride]``: defaults filled only where the measure reads them, an ensemble's
    ``realisations`` turned into the track's seed and the next ones, kept by
    ``with_changes`` (checked again against a new track) and written by ``to_dict``."""
    rc = resolve_config({"track": {"kind": "erri-low", "seed": 4}, "ride": {"measure": "psd"}})
    assert rc.ride == {"measure": "psd", "statistic": "mean"}
    assert rc.with_changes(track={"kind": "random", "seed": 2}).ride_table == {"measure": "psd"}
    assert rc.to_dict()["ride"] == {"measure": "psd"}
    ens = resolve_config(
        {
            "track": {"kind": "erri-low", "seed": 4},
            "ride": {"measure": "ensemble", "realisations": 3},
        }
    )
    assert ens.ride == {"measure": "ensemble", "statistic": "mean", "seeds": [4, 5, 6]}
    assert ens.with_changes(track={"kind": "random", "seed": 9}).ride["seeds"] == [4, 5, 6]
    assert resolve_config(ens.to_dict()).ride == ens.ride
    assert "ride" not in resolve_config({}).to_dict()
    assert resolve_config({}).ride["measure"] == "realisation"
