"""One candidate's evaluation: the runs it needs (:func:`_plan`), its objective,
constraints and feasibility from their results (:func:`_reduce`), and a design's
assessments. Every function here is a pure function of its (picklable) task."""

from __future__ import annotations

import copy
import json
import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from railmj.core.constants import NEUTRAL_RATE
from railmj.core.errors import ConfigError
from railmj.core.keys import RIDE_ENSEMBLE, RIDE_MEASURE, RMS_LATERAL_ACCEL, TGAMMA_MEAN
from railmj.optimise.design import _expand, _get, _set, _site_names, _site_static
from railmj.optimise.specs import _assess_config, stability_speeds

if TYPE_CHECKING:
    from railmj.sim.runconfig import RunConfig

PENALTY = 1.0e9
"""Objective of an infeasible (unstable or diverged) candidate, so that it ranks after
every feasible one; an unstable candidate's is ``PENALTY (1 - zeta)`` with ``zeta < 0``
its least damping ratio, so a generation of unstable candidates still ranks them,
the least unstable first (a flat penalty would end a search started in an unstable
region at once, by pycma's ``tolfun``); a diverged run's is ``2 PENALTY``."""


def _penalty(exc: Exception) -> float:
    zeta = getattr(exc, "damping_ratio", None)
    if zeta is None or not math.isfinite(zeta):
        return 2.0 * PENALTY
    return PENALTY * (1.0 + min(max(-float(zeta), 0.0), 1.0))


def _ride(
    cfg: Mapping | RunConfig, method: str, track: Mapping | None = None, full: bool = False
) -> dict:
    """The ride measure of one run by the job's method (``rms_lateral_accel``, by the
    config's ``ride.measure``: the realisation, the PSD or an ensemble's statistic);
    with ``full`` the whole summary (T-gamma too) of the realisation. The frequency
    method computes only what is asked for
    (:func:`railmj.analysis.frequency.ride_evaluation`); the time method runs every
    member of an ensemble."""
    from railmj.analysis.frequency import frequency_run, ride_evaluation
    from railmj.run.simulate import simulate
    from railmj.sim.metrics import ensemble_summary, ensemble_value
    from railmj.sim.runconfig import resolve_config

    if track is not None:  # another track: a config of its own (resolved by the run)
        cfg = {**cfg, "track": track}
    if method == "frequency":
        return frequency_run(cfg, psd=False) if full else ride_evaluation(cfg)
    rc = resolve_config(cfg)
    ride = rc.ride
    if full or ride["measure"] == "realisation":
        return simulate(rc).summary()
    if ride["measure"] != "ensemble":
        raise ConfigError(
            f"ride.measure = {ride['measure']!r} needs the frequency method (the PSD goes "
            "through the linearised vehicle); the time method takes 'realisation' or 'ensemble'"
        )
    values = [
        simulate(rc.with_changes(track={**rc.track, "seed": s})).summary()[RMS_LATERAL_ACCEL]
        for s in ride["seeds"]
    ]
    ens = ensemble_summary(ride["seeds"], values, ride["statistic"])
    return {RMS_LATERAL_ACCEL: ensemble_value(ens), RIDE_ENSEMBLE: ens, RIDE_MEASURE: "ensemble"}


def _at(rc: RunConfig, speed: float | None = None, conicity: float | None = None) -> RunConfig:
    """``rc`` at another speed [m/s] and/or conicity [-] (derived from the resolved config,
    :meth:`RunConfig.with_changes`)."""
    return rc.with_changes(
        simulation=None if speed is None else {"speed": float(speed)},
        vehicle=None if conicity is None else {"contact": {"conicity": float(conicity)}},
    )


def _grid_configs(cfg: Mapping | RunConfig, grid: Mapping) -> list[RunConfig]:
    """The run configs of a speed x conicity grid (speeds outer, conicities inner), each
    derived from ``cfg`` resolved once."""
    from railmj.sim.runconfig import resolve_config

    rc = resolve_config(cfg)
    return [_at(rc, V, lam) for V in grid["speeds"] for lam in grid["conicities"]]


def _grid_rms(cfg: Mapping | RunConfig, grid: Mapping, method: str) -> np.ndarray:
    shape = (len(grid["speeds"]), len(grid["conicities"]))
    vals = [_ride(c, method)[RMS_LATERAL_ACCEL] for c in _grid_configs(cfg, grid)]
    return np.array(vals).reshape(shape)


def _target_frf_error(cfg: Mapping, rc: RunConfig, target: Mapping) -> float:
    """RMS over 0.5-20 Hz of log|H| - log|H_target| (carbody acceleration FRF) of the
    candidate ``cfg`` (resolved: ``rc``)."""
    from railmj.analysis.linear import linearise, vehicle_at
    from railmj.sim.runconfig import resolve_config

    f = np.geomspace(0.5, 20.0, 60)

    def H(c):
        rc = resolve_config(c)
        veh = vehicle_at(rc.vehicle, rc.speed, data_dir=rc.data_dir)
        lin = linearise(veh)
        return np.abs(lin.frf(f, [f"a_y@{veh.ride_points[0]}"])[:, 0])

    tcfg = copy.deepcopy(dict(cfg))
    for path, v in target.items():
        _set(tcfg.setdefault("vehicle", {}), _expand(path, _site_names(rc.vehicle)), float(v))
    key = json.dumps(tcfg, sort_keys=True, default=repr)
    if key not in _TARGET_CACHE:  # the target's FRF is the same for every candidate
        _TARGET_CACHE.clear()
        _TARGET_CACHE[key] = H(tcfg)
    return float(np.sqrt(np.mean((np.log(H(rc)) - np.log(_TARGET_CACHE[key])) ** 2)))


_TARGET_CACHE: dict[str, np.ndarray] = {}


_FAILURES = ("SimulationError", "ParameterError", "NetworkError")


def _is_failure(x) -> bool:
    return isinstance(x, Exception) and type(x).__name__ in _FAILURES


def _plan(task: Mapping, rc: RunConfig) -> list[tuple[Mapping | RunConfig, bool]]:
    """The runs a candidate (its config ``rc``, resolved once) needs, ``(config, whole
    summary needed)``, in the order :func:`_reduce` reads them: the ride (or one per
    track for ``P``), then one per point of a constraint grid."""
    cfg = task["config"]
    kind = task["objective"]["kind"]
    runs: list[tuple[Mapping | RunConfig, bool]] = []
    if kind == "P":
        runs += [({**cfg, "track": tr}, False) for tr in task["objective"]["tracks"]]
    elif kind != "target_frf":
        runs.append((rc, kind == "weighted"))
    grid = task["constraints"].get("grid")
    if grid:
        runs += [(c, False) for c in _grid_configs(rc, grid)]
    return runs


def _resolve(task: Mapping) -> RunConfig | Exception:
    """The candidate's config resolved (once), or the failure it ends with."""
    from railmj.sim.runconfig import resolve_config

    try:
        return resolve_config(task["config"])
    except Exception as exc:
        if not _is_failure(exc):
            raise
        return exc


def _reduce(task: Mapping, rc: RunConfig | None, results: Sequence) -> dict:
    """A candidate's objective, constraints and feasibility from its resolved config
    ``rc`` and its runs' results (summaries, or the error a run ended with; ``rc`` is
    ``None`` where it could not be resolved, the error then in ``results``), in
    :func:`_plan`'s order."""
    cfg = task["config"]
    kind = task["objective"]["kind"]
    out = {"x": list(task["x"]), "reason": "", "rms": float("nan"), "tgamma": float("nan")}
    ng = task["n_constraints"]
    try:
        failed = next((r for r in results if _is_failure(r)), None)
        if failed is not None:
            raise failed
        k = 0
        if kind == "target_frf":
            obj = _target_frf_error(cfg, rc, task["objective"]["target"])
        elif kind == "P":
            refs = task["reference"]["tracks"]
            n = len(refs)
            vals = [results[i][RMS_LATERAL_ACCEL] / refs[i] for i in range(n)]
            k = n
            obj = float(np.mean(vals))
            out["rms"] = obj
        else:
            ride = results[0]
            k = 1
            out["rms"] = float(ride[RMS_LATERAL_ACCEL])
            out["tgamma"] = float(ride.get(TGAMMA_MEAN, float("nan")))
            if kind == "rms":
                obj = out["rms"]
            elif kind == "element":
                path = _expand(task["objective"]["parameter"], _site_names(rc.vehicle))
                obj = float(_get(cfg["vehicle"], path))
            else:  # weighted
                terms = task["objective"]["terms"]
                obj = sum(
                    float(w) * {"rms": out["rms"], "tgamma": out["tgamma"]}[t]
                    for t, w in terms.items()
                )
        g = []
        if "grid" in task["constraints"]:
            grid = task["constraints"]["grid"]
            shape = (len(grid["speeds"]), len(grid["conicities"]))
            rms = np.array([r[RMS_LATERAL_ACCEL] for r in results[k:]]).reshape(shape)
            ref = np.asarray(task["reference"]["grid"])
            g = list((rms / ref - np.asarray(grid["max_ratio"])).ravel())
        if "stability" in task["constraints"]:
            spec = task["constraints"]["stability"]
            g += [spec["min_damping"] - z for z in least_damping(rc, spec)]
        for site, lim in task["constraints"].get("static_stiffness", {}).items():
            g.append(_site_static(rc.vehicle, site) / lim["max"] - 1.0)
        out.update(
            objective=float(obj), constraints=[float(v) for v in g], feasible=all(v <= 0 for v in g)
        )
        if not all(v <= 0 for v in g):
            out["reason"] = "constraint violated"
    except Exception as exc:
        if not _is_failure(exc):
            raise
        out.update(
            objective=_penalty(exc),
            constraints=[1.0] * ng,
            feasible=False,
            reason=str(exc).split(";")[0][:200],
        )
    return out


def least_damping(cfg: Mapping | RunConfig, spec: Mapping) -> list[float]:
    """The least damping ratio of the linearised vehicle over :func:`stability_speeds`,
    at each of ``spec["conicities"]`` (one value per conicity) [-]."""
    from railmj.analysis.linear import linearise, vehicle_at
    from railmj.sim.runconfig import resolve_config

    out = []
    speeds = stability_speeds(spec)
    rc = resolve_config(cfg)
    for lam in spec["conicities"]:
        at = _at(rc, conicity=lam)
        z = math.inf
        for V in speeds:
            # eigenvalues only (no modes to label): as VehicleStateSpace.least_damped,
            # neutral drift modes (|lambda| <= NEUTRAL_RATE) left out
            veh = vehicle_at(at.vehicle, V, data_dir=at.data_dir)
            lam = np.linalg.eigvals(linearise(veh, outputs=[]).A)
            lam = lam[np.abs(lam) > NEUTRAL_RATE]
            z = min(z, float(np.min(-lam.real / np.abs(lam))))
        out.append(float(z))
    return out


def _assess_one(task: Mapping) -> dict:
    """A design's assessments (a picklable task ``{"config", "assess"}``): per name the
    requested summary values, or the critical speed per conicity, or ``{"error"}``."""
    from railmj.analysis.linear import critical_speed
    from railmj.sim.runconfig import resolve_config

    out: dict = {}
    for name, spec in task["assess"].items():
        try:
            if spec["kind"] == "stability":
                rc = resolve_config(task["config"])
                crit = {}
                for lam in spec["conicities"]:
                    cs = critical_speed(
                        _at(rc, conicity=lam).vehicle,
                        data_dir=rc.data_dir,
                        v_min=spec["step"],
                        v_max=spec["v_max"],
                        step=spec["step"],
                        tol=spec["tol"],
                    )
                    crit[f"{lam:g}"] = {
                        "critical_speed": cs.speed,
                        "mode": cs.mode.label if cs.mode else None,
                    }
                stable = all(
                    v["critical_speed"] is None or v["critical_speed"] > spec["up_to_speed"]
                    for v in crit.values()
                )
                out[name] = {
                    "stable": stable,
                    "up_to_speed": spec["up_to_speed"],
                    "v_max": spec["v_max"],
                    "tolerance": spec["tol"],
                    "conicities": crit,
                }
            else:
                cfg = _assess_config(task["config"], spec)
                summary = _ride(cfg, spec["method"], full=True)
                missing = [o for o in spec["outputs"] if o not in summary]
                if missing:
                    raise ConfigError(
                        f"assess.{name}.outputs: {missing} are not run-summary keys; keys: "
                        + ", ".join(sorted(summary))
                    )
                out[name] = {o: summary[o] for o in spec["outputs"]}
        except Exception as exc:
            if not _is_failure(exc):
                raise
            out[name] = {"error": str(exc).split(";")[0][:200]}
    return out


def evaluate(task: Mapping) -> dict:
    """Evaluate one candidate (a picklable task dict; runs in any worker).

    Returns ``objective``, ``constraints`` (list, <= 0 feasible), ``feasible``,
    ``reason`` (why infeasible), ``rms`` and the physical parameter values.
    """
    rc = _resolve(task)
    if isinstance(rc, Exception):
        return _reduce(task, None, [rc])
    results = []
    for cfg, full in _plan(task, rc):
        try:
            results.append(_ride(cfg, task["method"], full=full))
        except Exception as exc:
            if not _is_failure(exc):
                raise
            results.append(exc)
            break
    return _reduce(task, rc, results)


def _measure(task: Mapping) -> str:
    """The ride measure of a task's config (``ride.measure``, checked when the job was
    loaded)."""
    ride = task["config"].get("ride")
    return ride.get("measure", "realisation") if isinstance(ride, Mapping) else "realisation"


def evaluate_many(tasks: Sequence[Mapping], threads: int | None = None) -> list[dict]:
    """Evaluate a population: the time-domain runs of every candidate stepped at once on
    threads (:func:`railmj.run.simulate.simulate_many`); other methods one by one."""
    from railmj.run.simulate import simulate_many

    if not tasks or tasks[0]["method"] != "time" or _measure(tasks[0]) == "ensemble":
        return [evaluate(t) for t in tasks]  # (an ensemble's members: run by _ride)
    rcs = [_resolve(t) for t in tasks]
    plans = [
        [] if isinstance(rc, Exception) else _plan(t, rc) for t, rc in zip(tasks, rcs, strict=True)
    ]
    flat = [cfg for plan in plans for cfg, _ in plan]
    runs = simulate_many(flat, threads=threads)
    out, k = [], 0
    for task, rc, plan in zip(tasks, rcs, plans, strict=True):
        if isinstance(rc, Exception):
            out.append(_reduce(task, None, [rc]))
            continue
        results = [r if _is_failure(r) else r.summary() for r in runs[k : k + len(plan)]]
        for r in runs[k : k + len(plan)]:
            if isinstance(r, Exception) and not _is_failure(r):
                raise r
        k += len(plan)
        out.append(_reduce(task, rc, results))
    return out
