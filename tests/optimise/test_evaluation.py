"""One candidate's evaluation (railmj.optimise.evaluation): the ride measure it takes
from the run config's ``[ride]`` table, as objective and as constraint."""

import copy
import csv

import numpy as np
import pytest

from railmj.analysis.linear import linearise, vehicle_at
from railmj.optimise import evaluate, load_job, run_job
from railmj.optimise.design import candidate_config
from railmj.sim.runconfig import resolve_config
from railmj.track import make_track
from tests.optimise.jobs import SMALL_JOB, quiet

#: a grid of one speed and one conicity: the job constrains the ride there
_GRID = {"speeds": [31.0], "conicities": [0.2], "max_ratio": 1.1}


def _psd_ride(cfg) -> float:
    """The PSD ride of a config, independently of the optimiser: psd_rms (2000-point
    trapezoid) of the ride points' lateral acceleration, their mean."""
    from railmj.analysis.frequency import psd_rms

    rc = resolve_config(cfg)
    veh = vehicle_at(rc.vehicle, rc.speed, data_dir=rc.data_dir)
    lin, track = linearise(veh), make_track(rc.track)
    return float(np.mean([psd_rms(lin, track, f"a_y@{p}") for p in veh.ride_points]))


def test_psd_ride_as_objective_and_constraint_in_a_tiny_job(tmp_path):
    """A job that constrains the ride takes the PSD by default: its reference grid and
    every candidate's objective are the PSD ride (against psd_rms's own integral, to the
    ride measure's stated 2e-5), its constraint the ratio of the two."""
    job = copy.deepcopy(SMALL_JOB)
    job["constraints"] = {"grid": _GRID}
    job["cma"].update(popsize=2, max_evals=2)
    assert load_job(job).base["ride"] == {"measure": "psd"}
    s = run_job(job, tmp_path, workers=1, log=quiet, replay=False)
    at = copy.deepcopy(SMALL_JOB["base"])
    at["vehicle"] = {"contact": {"conicity": 0.2}}
    ref = _psd_ride(at)
    assert s["reference"]["grid"][0][0] == pytest.approx(ref, rel=2e-5)
    rows = list(csv.DictReader((tmp_path / "history.csv").open()))
    params = load_job(job).searches[0].parameters
    checked = 0
    for r in rows:
        if r["rms"] == "nan":  # an unstable candidate: no ride
            continue
        x = [float(r[p.path]) for p in params]
        cfg = candidate_config(SMALL_JOB["base"], load_job(job).searches[0].overrides, params, x)
        assert float(r["objective"]) == pytest.approx(_psd_ride(cfg), rel=2e-5)
        checked += 1
    assert checked >= 1


def _task(cfg, reference):
    return {
        "config": cfg,
        "x": [],
        "objective": {"kind": "rms"},
        "method": "frequency",
        "constraints": {"grid": {**_GRID, "max_ratio": [[1.1]]}},
        "reference": {"grid": reference},
        "n_constraints": 1,
    }


def test_an_ensemble_of_one_evaluates_as_the_realisation_bit_for_bit():
    base = SMALL_JOB["base"]
    today = evaluate(_task(base, [[0.02]]))
    one = evaluate(_task({**base, "ride": {"measure": "ensemble", "seeds": [1]}}, [[0.02]]))
    pinned = evaluate(_task({**base, "ride": {"measure": "realisation"}}, [[0.02]]))
    # (tgamma is NaN in all three: the frequency ride has none; NaN != NaN)
    assert all(np.isnan(r.pop("tgamma")) for r in (today, one, pinned))
    assert one == today == pinned
    # and the PSD is another number: the option is read
    psd = evaluate(_task({**base, "ride": {"measure": "psd"}}, [[0.02]]))
    assert psd["objective"] != today["objective"]
    assert psd["objective"] == pytest.approx(_psd_ride(base), rel=2e-5)


def _time_task(cfg):
    return {"config": cfg, "x": [], "objective": {"kind": "rms"}, "method": "time",
            "constraints": {}, "reference": {}, "n_constraints": 0}  # fmt: skip


def test_a_time_domain_ensemble_runs_each_member():
    """The time method's ensemble: each seed a run of its own; the objective is the
    members' mean (or the worst), each member the single run of that seed, bit for bit;
    a population (evaluate_many) gives the same."""
    from railmj.optimise import evaluate_many

    base = {
        "track": {"kind": "random", "seed": 1, "length": 300.0},
        "simulation": {"speed": 31.0, "duration": 4.0, "settle": 1.0},
    }
    single = [evaluate(_time_task({**base, "track": {**base["track"], "seed": s}})) for s in (1, 2)]
    ens = {**base, "ride": {"measure": "ensemble", "seeds": [1, 2]}}
    mean = evaluate(_time_task(ens))
    assert mean["objective"] == np.mean([r["objective"] for r in single])
    worst = {**base, "ride": {"measure": "ensemble", "seeds": [1, 2], "statistic": "worst"}}
    assert evaluate(_time_task(worst))["objective"] == max(r["objective"] for r in single)
    assert evaluate_many([_time_task(ens)])[0]["objective"] == mean["objective"]
