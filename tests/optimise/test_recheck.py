"""railmj.optimise.recheck: each best design again on realisations its search never saw
and on the long track; the spread of its ride ratio and constraint margins."""

from __future__ import annotations

import copy
from types import SimpleNamespace

import numpy as np
import pytest

from railmj.analysis.frequency import frequency_run
from railmj.core.errors import ConfigError, ParameterError
from railmj.core.keys import RMS_LATERAL_ACCEL, RMS_LATERAL_ACCEL_PSD
from railmj.optimise import load_job, run_job
from railmj.optimise.outputs import _constraint_table
from railmj.optimise.recheck import recheck_summary
from tests.optimise.jobs import quiet, ride_job

KINK = {"kind": "kink", "amplitude": 0.01, "start": 100.0, "length": 6.0}
GRID = {"speeds": [20.0, 31.0], "conicities": [0.3], "max_ratio": [[1.1], [1.0]]}


def _job(seeds=(101, 102, 103)):
    return SimpleNamespace(
        constraints={"grid": GRID, "static_stiffness": {"lateral": {"max": 2e5, "unit": "N/m"}}},
        recheck={"seeds": list(seeds), "long": "psd", "long_factor": 10.0},
    )


def test_the_summary_of_a_recheck_by_hand():
    """Ratios to the base vehicle on the same realisation, margins (limit − ratio; the
    static stiffness's from the search, the track does not change it), the least margin
    and feasibility per realisation, and the search's binding constraint followed."""
    raw = {"rms": [0.02, 0.03, 0.025], "rms_long": 0.024,
           "grid": [[1.0, 1.2, 0.9], [2.0, 2.2, 1.8]], "grid_long": [1.05, 2.05]}  # fmt: skip
    ref = {"rms": [0.04, 0.05, 0.05], "rms_long": 0.048,
           "grid": [[1.0, 1.0, 1.0], [2.0, 2.0, 2.0]], "grid_long": [1.0, 2.0]}  # fmt: skip
    search = [-0.05, -1e-8, -0.3]  # on its own realisation: the 31 m/s point binds
    e = recheck_summary(_job(), raw, ref, search, _constraint_table)
    assert e["rms"]["values"] == raw["rms"] and e["rms"]["long"] == 0.024
    assert np.allclose(e["rms_ratio"]["values"], [0.5, 0.6, 0.5]) and e["rms_ratio"]["long"] == 0.5
    # 31 m/s: ratios 1.0, 1.1, 0.9 against a limit of 1.0
    b = e["binding_margin"]
    assert b["name"] == "grid rms ratio at 31 m/s, conicity 0.3"
    assert np.allclose(b["values"], [0.0, -0.1, 0.1]) and np.isclose(b["long"], -0.025)
    assert np.isclose(b["mean"], 0.0) and np.isclose(b["std"], 0.1)
    assert (b["min"], b["max"]) == (pytest.approx(-0.1), pytest.approx(0.1))
    # 20 m/s: 1.0, 1.2, 0.9 against 1.1 (margins 0.1, -0.1, 0.2); static: 0.3
    assert np.allclose(e["least_margin"]["values"], [0.0, -0.1, 0.1])
    assert e["feasible_on"] == {"feasible": 2, "realisations": 3, "long": False}


def test_a_failed_recheck_run_is_named():
    e = recheck_summary(_job(), {"error": "unstable at 31 m/s"}, {"rms": [1.0]}, [], None)
    assert e["error"] == "unstable at 31 m/s" and "rms" not in e


@pytest.mark.parametrize(
    ("recheck", "track", "error", "message"),
    [
        ({"realisations": 1}, None, ParameterError,
         "recheck.realisations must be an integer in [2, 1000] [-], got 1"),
        ({"first_seed": 1}, None, ConfigError,
         "recheck.first_seed = 1: the seeds 1..10 include the search's own track seed 1"),
        ({"long_factor": 0.5}, None, ParameterError, "recheck.long_factor"),
        ({"every": 2}, None, ConfigError, "every"),
        ({}, KINK, ConfigError,
         "recheck: the base track kind 'kink' has no seed to draw other realisations"),
    ],
)  # fmt: skip
def test_a_bad_recheck_table_is_refused(recheck, track, error, message):
    job = ride_job(recheck=recheck)
    if track is not None:
        job["base"] = {**copy.deepcopy(job["base"]), "track": track}
    with pytest.raises(error) as exc:
        load_job(job)
    assert message in str(exc.value)


def test_the_recheck_is_on_by_default_and_off_without_a_seed():
    job = ride_job()
    del job["recheck"]
    spec = load_job(job).recheck
    assert spec["seeds"] == list(range(101, 111)) and spec["long"] == "psd"
    job["base"] = {**job["base"], "track": KINK}
    spec = load_job(job).recheck
    assert spec["enabled"] is False and "'kink' has no seed" in spec["why"]


def test_a_recheck_is_the_designs_own_runs_on_the_other_seeds(tmp_path):
    """The recheck's values are those of independent runs: the best design and the base
    vehicle each run by frequency_run on seed 102 (the ensemble's second member, to
    round-off) and their expected RMS over the PSD (another integration grid: 1e-4)."""
    s = run_job(
        ride_job(max_evals=6, recheck={"realisations": 2}),
        tmp_path,
        workers=1,
        log=quiet,
        replay=False,
    )
    (row,) = s["searches"]
    rc = row["recheck"]
    from railmj.core.tables import load_toml

    best = load_toml(tmp_path / row["vehicle_config"])
    base = ride_job()["base"]
    for cfg, values, long in (
        (best, rc["rms"]["values"], rc["rms"]["long"]),
        (base, s["reference_recheck"]["rms"], s["reference_recheck"]["rms_long"]),
    ):
        run = frequency_run({**cfg, "track": {**cfg["track"], "seed": 102}})
        assert values[1] == pytest.approx(run[RMS_LATERAL_ACCEL], rel=1e-12)
        assert long == pytest.approx(run[RMS_LATERAL_ACCEL_PSD], rel=1e-4)
    assert np.allclose(
        rc["rms_ratio"]["values"],
        np.array(rc["rms"]["values"]) / np.array(s["reference_recheck"]["rms"]),
    )
    assert set(row["ride_shares_psd"]) >= {"lateral", "vertical"}
    # a job without constraints: no margins, no feasibility
    assert "binding_margin" not in rc and "feasible_on" not in rc
