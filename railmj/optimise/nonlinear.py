"""The nonlinear stage of a job (``[nonlinear]``): after the linear searches, their
best designs re-evaluated in the time domain on real profiles with a saturating creep
law, then each search continued from its linear optimum by a warm-started CMA-ES on
that evaluation.

The stage's ride constraints are the job's grid constraints, ``rms / rms_base <=
max_ratio``, at the grid points that bind (``points = "binding"``: where a searched
optimum's linear margin is within :data:`BINDING_MARGIN`, or the least-margin point of
each) or at all of them, with the base vehicle's RMS measured the same way (the base
vehicle runs once, nonlinearly). A grid conicity cannot be set on a profile pair: each
is realised by a contact table of its own (``conicity_contact``, one per grid
conicity, e.g. the gauge at which the pair's EN 15302 conicity is the grid's), merged
over the stage's ``contact``. The job's static-stiffness constraints hold as they are.
A candidate whose linearisation about the centred wheelsets (the profile contact's) is
unstable at a point's speed (it would hunt), or whose run fails (a wheel lifts or
climbs, the run diverges), is infeasible with the reason.

The unit of work is one run (a candidate at one point), so a generation's runs spread
over the job's executor (:mod:`railmj.optimise.executors`); a worker keeps its
contact tables (cached per process, :mod:`railmj.contact.tabulation`). The stage is not
journalled: ``--resume`` replays the linear searches and runs the stage again.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from railmj.core.errors import ConfigError, RailmjError, SimulationError
from railmj.core.keys import RMS_LATERAL_ACCEL
from railmj.core.schema import Choice, Int, Names, Num, Table, validate
from railmj.core.tables import deep_merge, tree_copy
from railmj.optimise.design import _expand, _get, _site_static, _sites_of, candidate_config
from railmj.optimise.model import Job

#: a grid point binds where a searched optimum's linear constraint margin (limit ratio
#: minus RMS ratio) is at most this [-]
BINDING_MARGIN = 0.02

#: the top designs of a search differ by at least this in some normalised coordinate [-]
TOP_SEPARATION = 0.01

NONLINEAR_SCHEMA = {
    # the best designs of each search re-evaluated (its feasible history, distinct
    # designs, lowest objective first)
    "top_k": Int(default=3, lo=1, hi=1000, unit="designs"),
    "points": Choice(("binding", "all"), default="binding"),
    # merged into the base vehicle's contact table for every nonlinear run
    "contact": Table(default=None),
    # merged into the base simulation table (the run length of the stage's runs)
    "simulation": Table(default=None),
    "searches": Names(default=None),
    "popsize": Int(default=4, lo=2, hi=1000, unit="candidates"),
    "max_evals": Int(default=16, lo=0, hi=10**6, unit="evaluations"),
    "sigma0": Num("-", default=0.05, lo=0.0, lo_open=True, hi=1.0),
}


def nonlinear_spec(src: Any, job: Job) -> dict:
    """Validate ``[nonlinear]`` against the job (its grid, objective, searches): ``{}``
    without one. Bad values are refused naming the field, the value and the unit."""
    if src is None:
        return {}
    where = "nonlinear."
    if not isinstance(src, Mapping):
        raise ConfigError(f"nonlinear must be a table, got {src!r}")
    # conicity_contact: one contact table per grid conicity (in the grid's order),
    # merged over contact; a list of tables, checked below against the grid
    cc = src.get("conicity_contact")
    spec = validate(
        {k: v for k, v in src.items() if k != "conicity_contact"},
        {**NONLINEAR_SCHEMA, "conicity_contact": Table(default=None)},
        where,
    )
    if "contact" not in spec:
        raise ConfigError(
            "nonlinear.contact is missing: the contact table of the nonlinear runs, e.g. "
            '{kind = "profiles", mu = 0.32, profiles = {wheel = "S1002", ...}}'
        )
    grid = job.constraints.get("grid")
    if not grid:
        raise ConfigError(
            "[nonlinear] re-evaluates the ride constraints of constraints.grid: the job has none"
        )
    kind = job.objective["kind"]
    if kind != "element":
        raise ConfigError(
            f"[nonlinear] takes objective 'element' (a design value, the same on either "
            f"contact), got {kind!r}: a ride objective's linear and nonlinear values are "
            "not comparable, and its nonlinear run is not implemented"
        )
    nc = len(grid["conicities"])
    if cc is None:
        cc = [{}] * nc
    if not isinstance(cc, list) or len(cc) != nc:
        raise ConfigError(
            f"nonlinear.conicity_contact must be a list of {nc} contact tables, one per grid "
            f"conicity {grid['conicities']} [-], got {cc!r}"
        )
    spec["conicity_contact"] = [
        Table().check(f"nonlinear.conicity_contact[{j}]", c) for j, c in enumerate(cc)
    ]
    names = [s.name for s in job.searches]
    spec["searches"] = spec.get("searches") or names
    for n in spec["searches"]:
        if n not in names:
            raise ConfigError(f"nonlinear.searches: no search {n!r}; searches: {names}")
    spec.setdefault("simulation", {})
    # every point's config must be a valid run (the profiles found, their parameters in
    # range): refused now, not after the linear searches
    from railmj.sim.runconfig import resolve_config

    cfg = stage_config(job.base, spec)
    for j, c in enumerate(spec["conicity_contact"]):
        try:
            rc = resolve_config(deep_merge(cfg, {"vehicle": {"contact": c}}))
        except RailmjError as exc:
            raise type(exc)(f"nonlinear.conicity_contact[{j}]: {exc}") from None
        if rc.vehicle["contact"].get("kind") != "profiles":
            raise ConfigError(
                f"nonlinear.contact.kind must be 'profiles' (the stage runs real profiles), "
                f"got {rc.vehicle['contact'].get('kind')!r}"
            )
    return spec


def stage_config(cfg: Mapping, spec: Mapping) -> dict:
    """A design's run config for the stage: its contact and simulation tables merged
    with the stage's; the ride is the realisation of the time-domain run."""
    out = tree_copy(cfg)
    out.pop("ride", None)
    out["vehicle"] = deep_merge(out.get("vehicle", {}), {"contact": spec["contact"]})
    out["simulation"] = deep_merge(out.get("simulation", {}), spec["simulation"])
    return out


def grid_points(job: Job) -> list[dict]:
    """Every grid point: index in the ravelled grid, speed [m/s], conicity [-], the
    limit ratio and a label."""
    grid = job.constraints["grid"]
    out = []
    for i, V in enumerate(grid["speeds"]):
        for j, lam in enumerate(grid["conicities"]):
            out.append(
                {
                    "index": len(out),
                    "conicity_index": j,
                    "speed": float(V),
                    "conicity": float(lam),
                    "max_ratio": float(grid["max_ratio"][i][j]),
                    "name": f"{V:g} m/s, conicity {lam:g}",
                }
            )
    return out


def chosen_points(job: Job, spec: Mapping, bests: Sequence[Mapping]) -> list[dict]:
    """The stage's grid points: all, or those that bind at the searched optima
    ``bests`` (each a search's best row with its ``constraints``, grid first)."""
    points = grid_points(job)
    if spec["points"] == "all":
        return points
    n = len(points)
    keep: set[int] = set()
    for b in bests:
        g = np.asarray(b["constraints"][:n], dtype=float)
        close = set(np.flatnonzero(-g <= BINDING_MARGIN).tolist())
        keep |= close or {int(np.argmax(g))}
    return [p for p in points if p["index"] in keep]


def top_designs(search, history: Sequence[Mapping], k: int) -> list[list[float]]:
    """The ``k`` best feasible designs of a search's history (physical values), lowest
    objective first, each at least :data:`TOP_SEPARATION` from the others in some
    normalised coordinate (a converged search's best rows are one design)."""
    rows = sorted((h for h in history if h["feasible"]), key=lambda h: h["objective"])
    out: list[list[float]] = []
    units: list[np.ndarray] = []
    for h in rows:
        x = [float(h[p.path]) for p in search.parameters]
        u = np.array([p.to_unit(v) for p, v in zip(search.parameters, x, strict=True)])
        if all(np.max(np.abs(u - w)) >= TOP_SEPARATION for w in units):
            out.append(x)
            units.append(u)
        if len(out) == k:
            break
    return out


def least_damping_at(rc) -> float:
    """The least damping ratio of a run config's linearised vehicle at its speed [-]
    (neutral drift modes left out, as :func:`railmj.optimise.evaluation.least_damping`)."""
    from railmj.analysis.linear import linearise, vehicle_at
    from railmj.core.constants import NEUTRAL_RATE

    veh = vehicle_at(rc.vehicle, rc.speed, data_dir=rc.data_dir)
    lam = np.linalg.eigvals(linearise(veh, outputs=[]).A)
    lam = lam[np.abs(lam) > NEUTRAL_RATE]
    return float(np.min(-lam.real / np.abs(lam)))


def run_point(task: Mapping) -> dict:
    """One nonlinear run (a picklable task ``{"config", "speed", "contact"}``): the RMS
    lateral floor acceleration [m/s^2], or why the candidate is infeasible there
    (``error``) with its penalty (:func:`railmj.optimise.evaluation._penalty`)."""
    from railmj.optimise.evaluation import _is_failure, _penalty
    from railmj.run.simulate import simulate
    from railmj.sim.runconfig import resolve_config

    where = f"at {task['speed']:g} m/s"
    try:
        rc = resolve_config(task["config"]).with_changes(
            simulation={"speed": task["speed"]}, vehicle={"contact": task["contact"]}
        )
        zeta = least_damping_at(rc)
        if not zeta >= 0.0:
            exc = SimulationError(
                f"unstable {where} (it would hunt): least damping ratio {zeta:.4f} of the "
                "linearised profile contact"
            )
            exc.damping_ratio = zeta
            raise exc
        rms = float(simulate(rc).summary()[RMS_LATERAL_ACCEL])
        if not math.isfinite(rms):
            raise SimulationError(f"the run {where} gave a non-finite RMS")
        return {"rms": rms}
    except Exception as exc:
        if not _is_failure(exc):
            raise
        msg = str(exc).split(";")[0][:200]
        return {"error": msg if where in msg else f"{where}: {msg}", "penalty": _penalty(exc)}


def _tasks(cfg: Mapping, spec: Mapping, points: Sequence[Mapping]) -> list[dict]:
    base = stage_config(cfg, spec)
    return [
        {
            "config": base,
            "speed": p["speed"],
            "contact": spec["conicity_contact"][p["conicity_index"]],
        }
        for p in points
    ]


def _reduce(
    job: Job, cfg: Mapping, x: Sequence[float], runs: Sequence[Mapping], points, ref
) -> dict:
    """A candidate's objective, constraints (grid ratios at ``points`` against the base
    vehicle's ``ref``, then the static stiffnesses) and feasibility from its runs."""
    from railmj.sim.runconfig import resolve_config

    out = {"x": [float(v) for v in x], "reason": ""}
    failed = next((r for r in runs if "error" in r), None)
    ng = len(points) + len(job.constraints.get("static_stiffness", {}))
    if failed is not None:
        out.update(
            objective=failed["penalty"],
            constraints=[1.0] * ng,
            feasible=False,
            reason=failed["error"],
            rms=[float("nan")] * len(points),
        )
        return out
    rms = [r["rms"] for r in runs[: len(points)]]
    path = _expand(job.objective["parameter"], _sites_of(cfg))
    obj = float(_get(cfg["vehicle"], path))
    g = [rms[k] / ref[k] - p["max_ratio"] for k, p in enumerate(points)]
    static = job.constraints.get("static_stiffness", {})
    if static:
        veh = resolve_config(cfg).vehicle
        g += [_site_static(veh, site) / lim["max"] - 1.0 for site, lim in static.items()]
    feasible = all(v <= 0 for v in g)
    out.update(objective=obj, constraints=[float(v) for v in g], feasible=feasible, rms=rms)
    if not feasible:
        out["reason"] = "constraint violated"
    return out


class _Stage:
    """The stage's runs on the executor: a batch of candidates, each at every point, as
    one map of single runs."""

    def __init__(self, job: Job, spec: Mapping, points: Sequence[Mapping], executor):
        self.job, self.spec, self.points, self.executor = job, spec, list(points), executor
        self.ref: list[float] | None = None
        self.evaluations = 0
        self.runs = 0

    def runs_of(self, cfgs: Sequence[Mapping]) -> list[list[dict]]:
        """Every run of the candidates ``cfgs`` (one map over the executor), per candidate."""
        per = len(self.points)
        tasks = [t for c in cfgs for t in _tasks(c, self.spec, self.points)]
        runs = self.executor.map(run_point, tasks)
        self.runs += len(tasks)
        return [runs[i * per : (i + 1) * per] for i in range(len(cfgs))]

    def reduce(self, cfg: Mapping, x: Sequence[float], runs: Sequence[Mapping]) -> dict:
        self.evaluations += 1
        return _reduce(self.job, cfg, x, runs, self.points, self.ref)

    def batch(self, cfgs: Sequence[Mapping], xs: Sequence[Sequence[float]]) -> list[dict]:
        runs = self.runs_of(cfgs)
        return [self.reduce(c, x, r) for c, x, r in zip(cfgs, xs, runs, strict=True)]


def _strategy(x0: Sequence[float], spec: Mapping, seed: int):
    import cma

    x0 = list(x0) + [0.5] if len(x0) == 1 else list(x0)  # as search._new_strategy
    return cma.CMAEvolutionStrategy(
        x0,
        float(spec["sigma0"]),
        {
            "bounds": [0.0, 1.0],
            "seed": int(seed),
            "popsize": int(spec["popsize"]),
            "verbose": -9,
            "maxfevals": int(spec["max_evals"]),
        },
    )


def _best(rows: Sequence[Mapping]) -> dict | None:
    ok = [r for r in rows if r["feasible"]]
    return min(ok, key=lambda r: r["objective"]) if ok else None


def _continue(stage: _Stage, job: Job, si: int, x_lin: Sequence[float], log) -> dict:
    """A search continued from its linear optimum ``x_lin`` on the nonlinear
    evaluation (warm-started CMA-ES: the optimum as the mean, ``sigma0`` small)."""
    from railmj.optimise.search import _tell

    search, spec = job.searches[si], stage.spec
    params = search.parameters
    es = _strategy(
        [p.to_unit(v) for p, v in zip(params, x_lin, strict=True)], spec, job.cma["seed"]
    )
    rows: list[dict] = []
    ng = len(stage.points) + len(job.constraints.get("static_stiffness", {}))
    gen = 0
    while len(rows) + int(spec["popsize"]) <= int(spec["max_evals"]) and not es.stop():
        X = es.ask()
        xs = [[p.to_physical(u) for p, u in zip(params, x[: len(params)], strict=True)] for x in X]
        cfgs = [candidate_config(job.base, search.overrides, params, x) for x in xs]
        res = stage.batch(cfgs, xs)
        _tell(es, X, res, ng)
        gen += 1
        rows += res
        b = _best(rows)
        shown = "none feasible yet" if b is None else f"{b['objective']:.6g}"
        log(
            f"[{search.name}] nonlinear gen {gen}  evals {len(rows)}  best {shown}  feasible "
            f"{sum(r['feasible'] for r in res)}/{len(res)}"
        )
    stop = es.stop()
    why = {k: (v if isinstance(v, int | float | str) else repr(v)) for k, v in stop.items()}
    return {"rows": rows, "generations": gen, "stop": why or {"max_evals": spec["max_evals"]}}


def run_stage(job: Job, states: Sequence, executor, log: Callable[[str], None]) -> dict:
    """The nonlinear stage of ``job`` after its searches (``states``, each with its
    ``history`` and ``best``): the summary's ``nonlinear`` table (see the module
    docstring). Searches without a feasible linear design are left out."""
    spec = job.nonlinear
    t0 = time.perf_counter()
    chosen = [
        si for si, s in enumerate(job.searches) if s.name in spec["searches"] and states[si].best
    ]
    points = chosen_points(job, spec, [states[si].best for si in chosen])
    stage = _Stage(job, spec, points, executor)
    log(
        f"nonlinear stage: {len(chosen)} searches, top {spec['top_k']} each, at "
        f"{'; '.join(p['name'] for p in points)}"
    )
    # the base vehicle and every search's top designs: one batch
    tops = {si: top_designs(job.searches[si], states[si].history, spec["top_k"]) for si in chosen}
    cfgs = [tree_copy(job.base)]
    xs: list = [[]]
    for si in chosen:
        se = job.searches[si]
        cfgs += [candidate_config(job.base, se.overrides, se.parameters, x) for x in tops[si]]
        xs += tops[si]
    runs = stage.runs_of(cfgs)
    bad = next((r for r in runs[0] if "error" in r), None)
    if bad is not None:
        raise SimulationError(
            f"the base vehicle cannot be evaluated by the nonlinear stage: {bad['error']}"
        )
    stage.ref = [r["rms"] for r in runs[0]]
    rechecked: dict[int, list] = {}
    k = 1
    for si in chosen:
        rechecked[si] = []
        for x in tops[si]:
            rechecked[si].append(stage.reduce(cfgs[k], x, runs[k]))
            k += 1
    log(f"nonlinear stage: base vehicle and {k - 1} top designs re-evaluated")
    ref_obj = _base_objective(job)
    out_searches = []
    for si in chosen:
        se = job.searches[si]
        lin = states[si].best
        cont = _continue(stage, job, si, lin["x"], log) if spec["max_evals"] else None
        pool = rechecked[si] + (cont["rows"] if cont else [])
        best = _best(pool)
        entry: dict = {
            "search": se.name,
            "linear": {"objective": lin["objective"], "x": list(lin["x"])},
            "linear_optimum_nonlinear": rechecked[si][0] if rechecked[si] else None,
            "top_k": rechecked[si],
            "evaluations": len(pool),
            "feasible": best is not None,
        }
        if cont is not None:
            entry.update(generations=cont["generations"], stop=cont["stop"])
        if best is not None:
            entry["objective"] = best["objective"]
            entry["x"] = best["x"]
            entry["parameters"] = {
                p.path: {"value": v, "unit": p.unit}
                for p, v in zip(se.parameters, best["x"], strict=True)
            }
            entry["constraints"] = constraint_rows(job, points, stage.ref, best["constraints"])
            entry["binding"] = min(entry["constraints"], key=lambda r: r["margin"])
            entry["reduction_kept"] = kept(ref_obj, lin["objective"], best["objective"])
            entry["config"] = stage_config(
                candidate_config(job.base, se.overrides, se.parameters, best["x"]), spec
            )
        out_searches.append(entry)
    wall = time.perf_counter() - t0
    return {
        "contact": tree_copy(spec["contact"]),
        "conicity_contact": tree_copy(spec["conicity_contact"]),
        "simulation": tree_copy(spec["simulation"]),
        "points": [p["name"] for p in points],
        "reference_rms": dict(zip([p["name"] for p in points], stage.ref, strict=False)),
        "base_objective": ref_obj,
        "searches": out_searches,
        "evaluations": stage.evaluations + 1,
        "runs": stage.runs,
        "wall_time": wall,
        "evaluations_per_hour": (stage.evaluations + 1) / wall * 3600.0 if wall > 0 else None,
        "units": {"reference_rms": "m/s^2", "wall_time": "s"},
    }


def _base_objective(job: Job) -> float:
    """The base vehicle's objective: the element's value in its vehicle table."""
    from railmj.optimise.design import _vehicle_table

    path = _expand(job.objective["parameter"], _sites_of(job.base))
    return float(_get(_vehicle_table(job.base, {}), path))


def kept(base: float, linear: float, nonlinear: float) -> float | None:
    """The share of the linear optimum's reduction of the objective (from the base
    vehicle's ``base``) that the nonlinear optimum keeps [-] (1: all of it; > 1: more)."""
    if not base - linear:
        return None
    return float((base - nonlinear) / (base - linear))


def constraint_rows(job: Job, points: Sequence[Mapping], ref, g: Sequence[float]) -> list[dict]:
    """A nonlinear design's constraints by name: the ratio at each point and the static
    stiffnesses, with value, limit and margin (limit side positive)."""
    rows = []
    for k, p in enumerate(points):
        rows.append(
            {
                "name": f"nonlinear rms ratio at {p['name']}",
                "value": g[k] + p["max_ratio"],
                "limit": p["max_ratio"],
                "unit": "- (RMS / base vehicle's RMS, at most)",
                "margin": -g[k],
            }
        )
    for n, (site, lim) in enumerate(job.constraints.get("static_stiffness", {}).items()):
        v = g[len(points) + n]
        rows.append(
            {
                "name": f"static stiffness of {site}",
                "value": (v + 1.0) * lim["max"],
                "limit": lim["max"],
                "unit": f"{lim['unit']} (at most)",
                "margin": -v,
            }
        )
    return rows


def table(stage: Mapping, unit: str) -> str:
    """The linear and nonlinear optima side by side, as printed after the stage."""
    lines = [
        f"{'search':20s} {'linear':>12s} {'nonlinear':>12s} {'kept':>7s}  binding (nonlinear)",
    ]
    for s in stage["searches"]:
        lin = f"{s['linear']['objective']:.5g}"
        nl = f"{s['objective']:.5g}" if s["feasible"] else "infeasible"
        kp = s.get("reduction_kept")
        kp = "" if kp is None else f"{100 * kp:.0f} %"
        b = s.get("binding", {})
        bind = f"{b['name']} (margin {b['margin']:.3g})" if b else ""
        lines.append(f"{s['search']:20s} {lin:>12s} {nl:>12s} {kp:>7s}  {bind}")
    lines.append(f"(objective in {unit}; base vehicle {stage['base_objective']:.5g})")
    return "\n".join(lines)
