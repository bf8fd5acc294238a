"""A job's recheck (``[recheck]``): after the searches, each search's best design and
the base vehicle evaluated again on track realisations no search saw (seeds
``first_seed``, ``first_seed + 1``, ...) and on a long track (the PSD, or the track and
the run ``long_factor`` times longer), with the job's own grid constraints: the spread
(mean, std, min..max) of the objective run's ride ratio and of the binding constraint's
margin, and on how many realisations the design is feasible. A search's result is one
realisation's optimum; this says how much of it belongs to the design.

:func:`recheck_runs` is a picklable task (one design's runs, on any executor);
:func:`recheck_summary` turns its raw values into a summary entry."""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence

import numpy as np

from railmj.core.keys import (
    ENSEMBLE_MAX,
    ENSEMBLE_MEAN,
    ENSEMBLE_MIN,
    ENSEMBLE_STD,
    ENSEMBLE_VALUES,
    RECHECK_BINDING,
    RECHECK_ERROR,
    RECHECK_FEASIBLE,
    RECHECK_LEAST_MARGIN,
    RECHECK_LONG,
    RECHECK_RMS,
    RECHECK_RMS_RATIO,
    RIDE_ENSEMBLE,
    RIDE_SHARES,
    RIDE_SHARES_PSD,
    RMS_LATERAL_ACCEL,
    SEEDS,
)
from railmj.core.tables import tree_copy
from railmj.optimise.evaluation import _grid_configs, _is_failure, _ride
from railmj.sim.metrics import ensemble_summary

_SPREAD = (ENSEMBLE_VALUES, ENSEMBLE_MEAN, ENSEMBLE_STD, ENSEMBLE_MIN, ENSEMBLE_MAX)


def _long_config(cfg: Mapping, spec: Mapping) -> dict:
    """The design's run on the long track: the PSD, or the track's length and the run's
    duration ``long_factor`` times longer (one realisation, the track's own seed)."""
    out = tree_copy(dict(cfg))
    if spec["long"] == "psd":
        out["ride"] = {"measure": "psd"}
        return out
    out.pop("ride", None)
    f = float(spec["long_factor"])
    track = out.setdefault("track", {})
    if "length" in track:
        track["length"] = float(track["length"]) * f
    sim = out.setdefault("simulation", {})
    sim["duration"] = float(sim.get("duration", 30.0)) * f
    sim.pop("metrics_window", None)
    return out


def long_label(spec: Mapping) -> str:
    """What the long track is, for the summary and the report."""
    return "psd" if spec["long"] == "psd" else f"track x{spec['long_factor']:g}"


def recheck_runs(task: Mapping) -> dict:
    """One design's recheck runs (a picklable task ``{"config", "method", "grid",
    "recheck", "shares"}``): the objective run's ride on each realisation (``rms``) and
    on the long track (``rms_long``), the same at every grid point (``grid``:
    [point][realisation], ``grid_long``), and with ``shares`` the track components'
    shares of the objective run (a frequency run). A failed run gives ``{"error"}``."""
    cfg, spec, method = task["config"], task["recheck"], task["method"]
    ens = {**tree_copy(dict(cfg)), "ride": {"measure": "ensemble", "seeds": spec["seeds"]}}
    long = _long_config(cfg, spec)
    grid = task.get("grid")
    t0 = time.perf_counter()
    try:
        out: dict = {
            "rms": _ride(ens, method)[RIDE_ENSEMBLE][ENSEMBLE_VALUES],
            "rms_long": _ride(long, method)[RMS_LATERAL_ACCEL],
        }
        if grid:
            out["grid"] = [
                _ride(c, method)[RIDE_ENSEMBLE][ENSEMBLE_VALUES] for c in _grid_configs(ens, grid)
            ]
            out["grid_long"] = [
                _ride(c, method)[RMS_LATERAL_ACCEL] for c in _grid_configs(long, grid)
            ]
        if task.get("shares"):
            from railmj.analysis.frequency import frequency_run

            run = frequency_run(cfg)
            for k in (RIDE_SHARES, RIDE_SHARES_PSD):
                if k in run:
                    out[k] = run[k]
    except Exception as exc:
        if not _is_failure(exc):
            raise
        return {RECHECK_ERROR: str(exc).split(";")[0][:200]}
    out["wall_time"] = time.perf_counter() - t0
    return out


def _spread(values: Sequence[float], long: float) -> dict:
    """values, mean, sample std, min, max (as an ensemble's) and the long track's value."""
    e = ensemble_summary(list(range(len(values))), values, "mean")
    return {**{k: e[k] for k in _SPREAD}, RECHECK_LONG: float(long)}


def recheck_summary(job, raw: Mapping, ref: Mapping, constraints: Sequence[float], table) -> dict:
    """A design's summary entry from its raw recheck runs ``raw`` and the base vehicle's
    ``ref`` (:func:`recheck_runs`), its search's constraint values ``constraints`` (those
    that do not depend on the track are taken as they are: stability, static stiffness)
    and ``table`` (:func:`railmj.optimise.outputs._constraint_table`: the values by name)."""
    spec = job.recheck
    entry: dict = {SEEDS: list(spec["seeds"]), RECHECK_LONG: long_label(spec)}
    if RECHECK_ERROR in raw or RECHECK_ERROR in ref:
        entry[RECHECK_ERROR] = raw.get(RECHECK_ERROR) or f"base vehicle: {ref[RECHECK_ERROR]}"
        return entry
    n = len(spec["seeds"])
    rms = np.asarray(raw["rms"], dtype=float)
    entry[RECHECK_RMS] = _spread(rms, raw["rms_long"])
    entry[RECHECK_RMS_RATIO] = _spread(
        rms / np.asarray(ref["rms"], dtype=float), raw["rms_long"] / ref["rms_long"]
    )
    grid = job.constraints.get("grid")
    g = np.tile(np.asarray(constraints, dtype=float), (n + 1, 1))  # members, then the long
    if grid and "grid" in raw:
        lim = np.asarray(grid["max_ratio"], dtype=float).ravel()
        ratio = np.asarray(raw["grid"], dtype=float) / np.asarray(ref["grid"], dtype=float)
        long = np.asarray(raw["grid_long"], dtype=float) / np.asarray(ref["grid_long"])
        g[:n, : lim.size] = ratio.T - lim
        g[n, : lim.size] = long - lim
    if g.shape[1]:
        rows = [table(job, gi) for gi in g]
        margins = np.array([[r["margin"] for r in rs] for rs in rows])
        least = margins.min(axis=1)
        b = int(np.argmax(constraints))  # the search's binding constraint (least margin)
        entry[RECHECK_BINDING] = {
            "name": rows[0][b]["name"],
            **_spread(margins[:n, b], margins[n, b]),
        }
        entry[RECHECK_LEAST_MARGIN] = _spread(least[:n], least[n])
        entry[RECHECK_FEASIBLE] = {
            "feasible": int(np.sum(least[:n] >= 0.0)),
            "realisations": n,
            RECHECK_LONG: bool(least[n] >= 0.0),
        }
    return entry


def recheck_all(job, designs: Mapping[int, dict], executor, log) -> dict:
    """The raw recheck runs of every search's best design (``designs``, key: search
    index) and of the base vehicle (key ``None``) on the job's executor; ``{}`` when the
    job's recheck is off."""
    if not job.recheck.get("enabled"):
        return {}
    keys: list = [None, *designs]
    common = {"method": job.method, "grid": job.constraints.get("grid"), "recheck": job.recheck}
    tasks = [
        {**common, "config": job.base if k is None else designs[k], "shares": k is not None}
        for k in keys
    ]
    t = time.perf_counter()
    res = executor.map(recheck_runs, tasks)
    log(
        f"rechecked {len(designs)} designs and the base vehicle on {len(job.recheck['seeds'])} "
        f"other realisations and the {long_label(job.recheck)} in {time.perf_counter() - t:.0f} s"
    )
    return dict(zip(keys, res, strict=True))
