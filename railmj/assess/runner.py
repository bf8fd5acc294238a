"""Runs the cases of one assessment (:class:`Runner`): the time-domain runs, the
linear stability, and the rows (:func:`check_row`), arrays and reasons they collect."""

from __future__ import annotations

import copy
import math
import time
from collections.abc import Callable, Iterable, Mapping
from typing import Any

import numpy as np

from railmj.assess.names import (
    FAIL,
    INFO,
    INSUFFICIENT,
    PASS,
    STABILITY_SWEEP_SPEED,
    STABILITY_SWEEP_ZETA,
    UNSTABLE,
)
from railmj.assess.plan import Plan
from railmj.assess.settings import FULL, QUICK
from railmj.core.errors import SimulationError


def check_row(
    group: str,
    name: str,
    value: float | None,
    unit: str,
    limit: float | None = None,
    *,
    bound: str = "max",
    where: str | None = None,
    status: str = "ok",
    reason: str | None = None,
    count: int | None = None,
    count_of: str | None = None,
    min_count: int | None = None,
    fail_is_final: bool = False,
    **extra,
) -> dict:
    """One row of the checks table. ``bound`` "max": passes when value <= limit (ratio
    value/limit); "min": passes when value >= limit (ratio limit/value). Without a
    limit the row is informative (passed None); without a value (an unstable design,
    a stopped run) it fails and says why. ``extra`` is stored in the row (a ``passed``
    in it replaces the one the bound gives).

    A statistic says what it rests on: ``count`` ``count_of`` ("peaks", "windows",
    "samples"). Below ``min_count`` its verdict is :data:`INSUFFICIENT` (passed None,
    ``indication`` the verdict its few data give), except a failure that more data
    could not undo (``fail_is_final``: a maximum over windows only grows with more
    windows), which stays a failure."""
    row: dict[str, Any] = {"group": group, "name": name, "value": value, "unit": unit}
    row["limit"] = limit
    row["bound"] = bound if limit is not None else None
    if value is None:
        row.update(ratio=None, passed=False if status != "skipped" else None)
    elif limit is None:
        row.update(ratio=None, passed=None)
    elif bound == "max":
        row.update(ratio=value / limit, passed=bool(value <= limit))
    else:
        row.update(ratio=(limit / value) if value else math.inf, passed=bool(value >= limit))
    row["status"] = status
    if where is not None:
        row["where"] = where
    if reason is not None:
        row["reason"] = reason
    row.update(extra)
    if count is not None:
        row.update(count=int(count), count_of=count_of, min_count=min_count)
    if count is not None and min_count is not None and status == "ok":
        row["sufficient"] = bool(count >= min_count)
        final = fail_is_final and row["passed"] is False
        if not row["sufficient"] and row["passed"] is not None and not final:
            row["indication"] = PASS if row["passed"] else FAIL
            row["passed"] = None
    return row


def verdict(row: Mapping) -> str:
    """The verdict of a row of the checks table: :data:`UNSTABLE`, :data:`INSUFFICIENT`,
    :data:`INFO`, :data:`PASS` or :data:`FAIL`."""
    if row.get("status") == "unstable":
        return UNSTABLE
    if row.get("passed") is None:
        return INSUFFICIENT if row.get("sufficient") is False else INFO
    return PASS if row["passed"] else FAIL


def rests_on(row: Mapping) -> str:
    """What a row's statistic rests on, for a table: ``"29 peaks (min 100)"``, or ""."""
    if row.get("count") is None:
        return ""
    text = f"{row['count']} {row['count_of']}"
    return text + (f" (min {row['min_count']})" if row.get("min_count") is not None else "")


class Runner:
    """Runs the cases of one assessment and collects rows, arrays and reasons."""

    def __init__(self, plan: Plan, quick: bool, log: Callable[[str], None]):
        self.plan = plan
        self.quick = quick
        self.log = log
        self.opt = QUICK if quick else {**FULL, "distance": None, "settle_distance": None}
        self.checks: list[dict] = []
        self.arrays: dict[str, np.ndarray] = {}
        self.unstable: list[dict] = []
        self.runs: list[dict] = []
        self.v_crit: float | None = None

    # -- runs
    def config(self, track: Mapping, speed: float, duration: float, settle: float, window=None):
        cfg = copy.deepcopy(self.plan.run_config)
        cfg["track"] = copy.deepcopy(dict(track))
        cfg["simulation"].update(
            speed=float(speed),
            duration=float(duration),
            settle=float(settle),
            metrics_window=list(window) if window else [],
            start="auto",
        )
        return cfg

    def run(self, what: str, cfg: Mapping, speed: float):
        """A time-domain run, or None (recorded as unstable) if the vehicle is above its
        linear critical speed or the run stops (divergence, wheel lift, flange climb)."""
        from railmj.run.simulate import simulate

        if self.v_crit is not None and speed >= self.v_crit:
            reason = (
                f"{speed:g} m/s is above the linear critical speed {self.v_crit:.2f} m/s: not run"
            )
            self.runs.append({"case": what, "speed": speed, "status": "unstable", "reason": reason})
            return None, reason
        t0 = time.perf_counter()
        try:
            r = simulate(cfg)
        except SimulationError as exc:
            reason = str(exc).split("; no result", 1)[0]
            self.unstable.append({"what": f"{what} at {speed:g} m/s", "reason": reason})
            self.runs.append({"case": what, "speed": speed, "status": "stopped", "reason": reason})
            self.log(f"  {what} at {speed:g} m/s: stopped: {reason}")
            return None, reason
        wall = time.perf_counter() - t0
        self.runs.append(
            {
                "case": what,
                "speed": speed,
                "status": "ok",
                "wall_time": wall,
                "steps": int(r.steps),
                "timestep": float(r.timestep),
            }
        )
        self.log(f"  {what} at {speed:g} m/s: {r.steps} steps, {wall:.1f} s")
        return r, None

    def unstable_checks(self, group: str, names: Iterable[tuple[str, str]], reason: str, **kw):
        for name, unit in names:
            self.checks.append(
                check_row(group, name, None, unit, status="unstable", reason=reason, **kw)
            )

    # -- stability (linear)
    def linear_stability(self, vmax: float) -> dict:
        from railmj.analysis.linear import critical_speed

        st = self.plan.settings["stability"]
        hi = st["critical_speed_max"]
        hi = 3.0 * vmax if hi == "auto" else float(hi)
        lo = 1.0
        t0 = time.perf_counter()
        cs = critical_speed(
            self.plan.params,
            lo,
            hi,
            self.opt["critical_speed_step"],
            0.05,
            data_dir=self.plan.data_dir,
        )
        self.v_crit = cs.speed
        out = {
            "critical_speed": cs.speed,
            "tolerance": cs.tolerance,
            "range": [lo, hi],
            "mode": cs.mode.label if cs.mode else None,
            "mode_frequency": float(cs.mode.frequency) if cs.mode else None,
            "sweep": [{"speed": v, "least_damping_ratio": z} for v, z in cs.sweep],
            "wall_time": time.perf_counter() - t0,
            "units": {"critical_speed": "m/s", "tolerance": "m/s", "mode_frequency": "Hz"},
        }
        self.arrays[STABILITY_SWEEP_SPEED] = np.array([v for v, _ in cs.sweep])
        self.arrays[STABILITY_SWEEP_ZETA] = np.array([z for _, z in cs.sweep])
        if cs.speed is not None and cs.speed < vmax:
            self.unstable.append(
                {
                    "what": "linear critical speed",
                    "reason": f"{cs.speed:.2f} m/s ({cs.mode.label}, {cs.mode.frequency:.2f} "
                    f"Hz) is below the highest sweep speed {vmax:g} m/s",
                }
            )
        shown = cs.speed if cs.speed is not None else None
        self.checks.append(
            check_row(
                "stability",
                "linear critical speed",
                shown,
                "m/s",
                vmax,
                bound="min",
                where=(
                    f"stable up to {hi:g} m/s (searched)"
                    if cs.speed is None
                    else f"mode {cs.mode.label}, {cs.mode.frequency:.2f} Hz"
                ),
                **({"value_text": f"> {hi:g}"} if cs.speed is None else {}),
            )
        )
        if cs.speed is None:  # stable over the searched range: the bound passes
            self.checks[-1].update(passed=True, ratio=vmax / hi, status="ok")
        return out
