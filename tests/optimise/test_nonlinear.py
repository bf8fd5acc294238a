"""railmj.optimise.nonlinear: the nonlinear stage of a job (``[nonlinear]``): validated
once, the binding points chosen, the base vehicle's and every candidate's RMS from the
time-domain run on profiles, the ratios against the base vehicle's, the linear and the
nonlinear optimum side by side in the outputs."""

import copy
import csv
import json
from types import SimpleNamespace

import pytest

from railmj.core.errors import ConfigError, ParameterError, SimulationError
from railmj.core.keys import RMS_LATERAL_ACCEL
from railmj.core.tables import load_toml
from railmj.io.report.build import build_report
from railmj.optimise import nonlinear as nl
from railmj.optimise import run_job
from railmj.optimise.evaluation import PENALTY
from railmj.optimise.job import load_job
from railmj.optimise.search import _job_digest
from railmj.run.simulate import simulate
from railmj.sim.runconfig import resolve_config
from tests.optimise.jobs import BASE, NO_RECHECK, quiet

PROFILES = {
    "kind": "profiles",
    "mu": 0.32,
    "profiles": {"wheel": "S1002", "rail": "UIC60", "law": "polach"},
}
#: a grid conicity realised by the gauge (rails 1:40): S1002/UIC60's EN 15302
#: conicity is 0.104 at 1439.0 mm and 0.306 at 1431.1 mm
GAUGES = [{"profiles": {"gauge": 1.439}}, {"profiles": {"gauge": 1.4311}}]


#: the two-axle's lateral damper, started at the data file's value (a feasible start)
C = {"min": 1.0e3, "max": 1.0e5, "unit": "N s/m", "initial": 1.51e4}


def _job(**stage):
    """A two-axle job: minimise the lateral damper's c under ride constraints at
    31 m/s, conicities 0.1 and 0.3; its nonlinear stage on short runs."""
    job = copy.deepcopy(
        {
            "job": {"name": "mini nonlinear", "method": "frequency", "objective": "element"},
            "objective": {"parameter": "lateral.c"},
            "base": {**BASE, "simulation": {"speed": 31.0, "duration": 6.0, "settle": 1.0}},
            "constraints": {
                "grid": {"speeds": [31.0], "conicities": [0.1, 0.3], "max_ratio": [[1.3, 1.2]]}
            },
            "cma": {"popsize": 4, "sigma0": 0.25, "seed": 2, "max_evals": 4},
            "recheck": NO_RECHECK,
            "search": [{"name": "Ly1", "layout": "Ly1", "parameters": {"lateral.c": C}}],
        }
    )
    job["nonlinear"] = {
        "contact": PROFILES,
        "conicity_contact": GAUGES,
        "simulation": {"duration": 1.5, "settle": 0.5},
        "top_k": 1,
        "popsize": 2,
        "max_evals": 2,
        **stage,
    }
    return job


@pytest.mark.parametrize(
    ("change", "error", "text"),
    [
        (
            {"top_k": 0},
            ParameterError,
            "nonlinear.top_k must be an integer in [1, 1000] [designs], got 0",
        ),
        ({"popsize": 1.5}, ConfigError, "nonlinear.popsize must be an integer [candidates]"),
        ({"sigma0": 0.0}, ParameterError, "nonlinear.sigma0 must be in (0, 1] [-], got 0.0"),
        (
            {"max_evals": -1},
            ParameterError,
            "nonlinear.max_evals must be an integer in [0, 1000000] [evaluations], got -1",
        ),
        ({"points": "some"}, ConfigError, "nonlinear.points must be one of ['binding', 'all']"),
        ({"conicity_contact": GAUGES[:1]}, ConfigError, "a list of 2 contact tables"),
        ({"searches": ["S2"]}, ConfigError, "nonlinear.searches: no search 'S2'"),
        ({"contact": {"kind": "linear"}}, ConfigError, "nonlinear.contact.kind must be"),
        ({"popsize": 4, "speed": 3}, ConfigError, "unknown key 'nonlinear.speed'"),
        (
            {"conicity_contact": [{"profiles": {"gauge": 14.39}}, GAUGES[1]]},
            ParameterError,
            "nonlinear.conicity_contact[0]: ",
        ),
    ],
)
def test_bad_values_are_refused_naming_field_value_and_unit(change, error, text):
    with pytest.raises(error) as exc:
        load_job(_job(**change))
    assert text in str(exc.value)


def test_the_stage_needs_a_grid_a_contact_and_an_element_objective():
    job = _job()
    del job["nonlinear"]["contact"]
    with pytest.raises(ConfigError, match="nonlinear.contact is missing"):
        load_job(job)
    job = _job()
    job["constraints"] = {}
    with pytest.raises(ConfigError, match="constraints.grid: the job has none"):
        load_job(job)
    job = _job()
    job["job"]["objective"] = "rms"
    del job["objective"]
    with pytest.raises(ConfigError, match="takes objective 'element'.*got 'rms'"):
        load_job(job)


def test_a_changed_stage_keeps_the_checkpoint_of_the_searches():
    """The stage changes none of the linear searches: the job's digest leaves it out."""
    a, b = load_job(_job()), load_job(_job(top_k=2))
    assert a.nonlinear["top_k"] == 1 and b.nonlinear["top_k"] == 2
    assert _job_digest(a) == _job_digest(b)
    assert a.resolved()["nonlinear"]["conicity_contact"] == GAUGES


def test_binding_points_are_those_within_the_margin_or_the_least_margin_one():
    job = load_job(_job())
    spec = job.nonlinear
    # grid constraints g = ratio - limit: -0.001 binds, -0.3 does not
    chosen = nl.chosen_points(job, spec, [{"constraints": [-0.3, -0.001, -0.5]}])
    assert [p["name"] for p in chosen] == ["31 m/s, conicity 0.3"]
    # no point within the margin: the least-margin one
    chosen = nl.chosen_points(job, spec, [{"constraints": [-0.2, -0.3]}])
    assert [p["name"] for p in chosen] == ["31 m/s, conicity 0.1"]
    assert len(nl.chosen_points(job, {**spec, "points": "all"}, [])) == 2


def test_top_designs_are_distinct_designs_lowest_objective_first():
    job = load_job(_job())
    se = job.searches[0]  # lateral.c in [1e3, 1e5] N s/m, log scale: 2 decades

    def row(c, obj, ok=True):
        return {"lateral.c": c, "suspension.lateral.c": c, "objective": obj, "feasible": ok}

    # 1.5e4 and 1.5001e4 are one design (0.0001 % apart); 9e3 is infeasible
    history = [row(1.5e4, 3.0), row(1.5001e4, 2.9), row(2.0e4, 3.5), row(9e3, 1.0, False)]
    tops = nl.top_designs(se, history, 2)
    assert tops == [[1.5001e4], [2.0e4]]


def test_share_of_the_reduction_kept():
    assert nl.kept(15.0, 9.0, 12.0) == pytest.approx(0.5)  # half of 6 kept
    assert nl.kept(15.0, 9.0, 9.0) == 1.0
    assert nl.kept(15.0, 15.0, 12.0) is None  # the linear stage reduced nothing


def test_an_unstable_candidate_is_infeasible_with_its_reason(monkeypatch):
    job = load_job(_job())
    task = nl._tasks(job.base, job.nonlinear, nl.grid_points(job))[0]
    monkeypatch.setattr(nl, "least_damping_at", lambda rc: -0.02)
    r = nl.run_point(task)
    assert "unstable at 31 m/s" in r["error"] and "-0.0200" in r["error"]
    assert PENALTY < r["penalty"] <= 1.03 * PENALTY  # ranked by its damping ratio
    out = nl._reduce(job, job.base, [], [r, {"rms": 0.1}], nl.grid_points(job), [0.1, 0.1])
    assert not out["feasible"] and out["reason"] == r["error"]


def test_the_base_vehicle_must_run_on_the_stage(monkeypatch):
    from railmj.optimise.executors import SerialExecutor

    def fail(task):
        return {"error": "at 31 m/s: the wheel has climbed the flange", "penalty": 2 * PENALTY}

    monkeypatch.setattr(nl, "run_point", fail)
    job = load_job(_job())
    best = {"x": [2.0e4], "objective": 2.0e4, "constraints": [-0.1, 0.0], "feasible": True}
    row = {"feasible": True, "objective": 2.0e4}
    row.update({p.path: v for p, v in zip(job.searches[0].parameters, best["x"], strict=True)})
    state = SimpleNamespace(best=best, history=[row])
    with pytest.raises(SimulationError, match="base vehicle cannot be evaluated.*climbed"):
        nl.run_stage(job, [state], SerialExecutor(), quiet)


def test_small_job_reports_linear_and_nonlinear_optima(tmp_path):
    """A mini study 3: the linear search, then its best design and the base vehicle on
    profiles at both grid points, then two candidates of the continued search. The
    stored RMS of the nonlinear optimum is reproduced by running its design file again
    at its point (the runs are deterministic), and its ratios are those RMS over the
    base vehicle's."""
    s = run_job(_job(points="all"), tmp_path, workers=1, log=quiet, replay=False)
    st = s["nonlinear"]
    assert st["points"] == ["31 m/s, conicity 0.1", "31 m/s, conicity 0.3"]
    (row,) = st["searches"]
    lin = s["searches"][0]
    assert row["linear"]["objective"] == lin["objective"]
    # the top design is the linear optimum, its objective (kbx) the same
    top = row["top_k"][0]
    assert top["x"] == pytest.approx(row["linear"]["x"], rel=1e-12)
    assert row["evaluations"] == 1 + 2
    assert st["evaluations"] == 1 + 1 + 2  # base vehicle, top design, continuation
    assert st["runs"] == 2 * st["evaluations"]
    ref = list(st["reference_rms"].values())
    for r in row["top_k"]:
        if r["feasible"]:
            lim = [1.3, 1.2]
            expect = [r["rms"][k] / ref[k] - lim[k] for k in range(2)]
            assert r["constraints"][:2] == pytest.approx(expect, rel=1e-12)
    if row["feasible"]:
        cfg = load_toml(tmp_path / row["vehicle_config"])
        assert cfg["vehicle"]["contact"]["kind"] == "profiles"
        rc = resolve_config(cfg).with_changes(vehicle={"contact": GAUGES[1]})
        rms = simulate(rc).summary()[RMS_LATERAL_ACCEL]
        value = row["constraints"][1]["value"]
        assert rms / ref[1] == pytest.approx(value, rel=1e-9)
        c0 = st["base_objective"]  # the base vehicle's lateral.c
        assert c0 == 1.51e4  # mjcf/two_axle/vehicle.toml
        assert row["reduction_kept"] == pytest.approx(
            (c0 - row["objective"]) / (c0 - lin["objective"]), rel=1e-12
        )
    # side by side: the search's row in summary.json and searches.csv
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["searches"][0]["nonlinear"]["feasible"] == row["feasible"]
    with open(tmp_path / "searches.csv") as f:
        (csv_row,) = list(csv.DictReader(f))
    assert csv_row["nonlinear.feasible"] == str(row["feasible"])
    assert "config" not in summary["nonlinear"]["searches"][0]
    assert copy.deepcopy(summary["nonlinear"]["contact"]) == PROFILES
    # and on the study's report page
    html = build_report(tmp_path, tmp_path / "page.html")["html"].read_text()
    assert "<h2>Linear and nonlinear optima</h2>" in html
    assert "share of the linear reduction kept" in html
