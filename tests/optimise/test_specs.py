"""The optional tables of a job file (railmj.optimise.specs): the ride measure of a job
(``[base.ride]``), its default, the pin of the shipped studies and its refusals."""

import copy

import pytest

from railmj.core.errors import ConfigError, ParameterError
from railmj.optimise import load_job
from railmj.optimise.search import _job_digest
from tests.clihelp import ROOT, railmj
from tests.optimise.jobs import SMALL_JOB

_GRID = {"speeds": [31.0], "conicities": [0.2], "max_ratio": 1.1}


def _job(ride=None, constraints=None, method="frequency", objective="rms", track=None):
    job = copy.deepcopy(SMALL_JOB)
    job["job"].update(method=method, objective=objective)
    if ride is not None:
        job["base"]["ride"] = ride
    if track is not None:
        job["base"]["track"] = track
    if constraints is not None:
        job["constraints"] = constraints
    return job


def test_the_psd_is_the_default_of_a_job_that_constrains_the_ride():
    assert load_job(_job(constraints={"grid": _GRID})).base["ride"] == {"measure": "psd"}
    # no ride constraint, or the time method: the realisation, as before
    assert "ride" not in load_job(_job()).base
    assert "ride" not in load_job(_job(constraints={"grid": _GRID}, method="time")).base
    # a pin to the realisation is the job as it was (same digest, so a checkpoint of
    # the job before the option resumes)
    free = _job()
    pinned = _job(ride={"measure": "realisation"})
    assert "ride" not in load_job(pinned).base
    assert _job_digest(load_job(pinned)) == _job_digest(load_job(free))
    ens = load_job(_job(ride={"measure": "ensemble", "realisations": 3}))
    assert ens.base["ride"] == {"measure": "ensemble", "realisations": 3}


def test_the_shipped_studies_are_pinned_to_their_realisation():
    for name in ("two_axle_ride", "two_axle_ride_two_tracks", "two_axle_tradeoff"):
        path = ROOT / "optimise" / f"{name}.toml"
        assert 'measure = "realisation"' in path.read_text()
        assert "ride" not in load_job(path).base, name
    # study 3 constrains the ride on the frequency method: the PSD, its default
    study3 = load_job(ROOT / "optimise" / "four_axle_pys.toml")
    assert study3.base["ride"] == {"measure": "psd"}


@pytest.mark.parametrize(
    ("job", "error", "message"),
    [
        (_job(ride={"measure": "expected"}), ConfigError,
         "ride.measure must be one of ['realisation', 'psd', 'ensemble'], got 'expected'"),
        (_job(ride={"measure": "ensemble", "realisations": 0}), ParameterError,
         "ride.realisations must be an integer in [1, 1000] [-], got 0"),
        (_job(ride={"measure": "ensemble", "seeds": [1, 2.5]}), ConfigError,
         "ride.seeds[1] must be an integer [-], got 2.5"),
        (_job(ride={"measure": "ensemble", "seeds": [-1]}), ParameterError,
         "ride.seeds[0] must be in [0, 4.29497e+09] [-], got -1 -"),
        (_job(ride={"measure": "ensemble"}), ConfigError,
         "needs either ride.seeds (a list of the track's seeds) or ride.realisations"),
        (_job(ride={"measure": "psd", "seeds": [1]}), ConfigError,
         "ride.seeds is for ride.measure = 'ensemble', got measure = 'psd'"),
        (_job(ride={"measure": "ensemble", "seeds": [1], "statistic": "median"}), ConfigError,
         "ride.statistic must be one of ['mean', 'worst'], got 'median'"),
        (_job(ride={"measure": "psd"}, method="time"), ConfigError,
         "base.ride.measure = 'psd' needs job.method = 'frequency'"),
        (_job(ride={"measure": "psd"}, objective="weighted"), ConfigError,
         "objective 'weighted' takes the T-gamma of one run"),
        (_job(ride={"measure": "psd"},
              track={"kind": "kink", "amplitude": 0.005, "start": 10.0, "length": 20.0}),
         ConfigError, "base.track kind 'kink' has none"),
        (_job(ride={"measure": "ensemble", "seeds": [1]},
              track={"kind": "kink", "amplitude": 0.005, "start": 10.0, "length": 20.0}),
         ConfigError, "track kind 'kink' has none"),
    ],
)  # fmt: skip
def test_bad_ride_settings_are_refused_naming_field_value_and_unit(job, error, message):
    if job["job"]["objective"] == "weighted":
        job["objective"] = {"terms": {"rms": 1.0, "tgamma": 0.1}}
    with pytest.raises(error) as exc:
        load_job(job)
    assert message in str(exc.value)


def test_a_bad_ride_setting_exits_2(tmp_path):
    job = tmp_path / "job.toml"
    job.write_text(
        '[job]\nmethod = "frequency"\nobjective = "rms"\n'
        '[base.track]\nkind = "random"\nlength = 600.0\n'
        "[base.simulation]\nduration = 15.0\nsettle = 2.0\n"
        '[base.ride]\nmeasure = "ensemble"\nrealisations = 5000\n'
        '[[search]]\nlayout = "Ly2"\n'
        '[search.parameters]\n"lateral.c" = {min = 1e3, max = 1e5, unit = "N s/m"}\n'
        '"lateral.bp" = {min = 1.0, max = 2e4, unit = "kg"}\n'
    )
    r = railmj("optimise", job, "--out", tmp_path / "out")
    assert r.returncode == 2, r.stderr
    assert "ride.realisations must be an integer in [1, 1000] [-], got 5000" in r.stderr
    assert "Traceback" not in r.stderr


def test_a_weighted_job_keeps_the_realisation_by_default():
    job = _job(constraints={"grid": _GRID}, objective="weighted")
    job["objective"] = {"terms": {"rms": 1.0, "tgamma": 0.1}}
    assert "ride" not in load_job(job).base
