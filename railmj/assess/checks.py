"""The rows of the checks table and the wheel-force and peak checks of a run, shared
by the cases."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from railmj.assess import acceptance as acc
from railmj.assess.names import force_arrays
from railmj.assess.runner import Runner, check_row
from railmj.core.errors import ParameterError


def wheel_force_checks(
    result,
    wheelsets: Sequence[Mapping],
    axle_loads: Mapping[str, float],
    *,
    yq_limit: float,
    flange_angle_rad: float,
    mu: float,
    s_range: tuple[float, float] | None = None,
    yq: bool = True,
) -> dict:
    """Track-shift force and derailment quotient of a run (:class:`RunResult`-like:
    ``time``, ``track_s``, ``signals``), per wheelset and wheel of ``wheelsets``
    (``name``, ``wheels`` = (left, right), ``station`` [m] from the carbody centre).

    Each wheelset's samples are placed on its own position along the track,
    ``track_s + station`` [m] (``track_s`` the carbody centre's), optionally cut to
    ``s_range`` [m] of that position. ΣY goes through
    :func:`railmj.assess.acceptance.track_shift_force_check` (20 Hz low-pass, 2 m sliding mean
    every 0.5 m, limit ``10 kN + P/3`` with P = ``axle_loads[name]`` [N]); each wheel's
    Y/Q through :func:`railmj.assess.acceptance.yq_check` towards its flange (left wheel
    +Y/Q, right wheel −Y/Q) against ``yq_limit`` and Nadal's value for
    ``flange_angle_rad`` and ``mu``. Returns ``{"sumY": {ws: result}, "yq": {wheel:
    result}, "Y": {wheel: max |Y| [N]}, "Q": {wheel: (min, max) [N]}}``.
    """
    t = np.asarray(result.time, dtype=float)
    out: dict[str, dict] = {"sumY": {}, "yq": {}, "Y": {}, "Q": {}}
    for ws in wheelsets:
        s = np.asarray(result.track_s, dtype=float) + float(ws["station"])
        m = np.ones(s.size, dtype=bool)
        if s_range is not None:
            m = (s >= s_range[0]) & (s <= s_range[1])
        if np.count_nonzero(m) < 10:
            raise ParameterError(
                f"wheelset {ws['name']} has fewer than 10 samples in s = "
                f"{s_range[0]:g} .. {s_range[1]:g} m [m]: the run is too short for the case"
            )
        name = ws["name"]
        out["sumY"][name] = acc.track_shift_force_check(
            s[m], result.signals[f"sumY@{name}"][m], t[m], axle_loads[name]
        )
        if not yq:
            continue
        for wheel, sign in zip(ws["wheels"], (1, -1), strict=True):
            Y, Q = result.signals[f"Y@{wheel}"][m], result.signals[f"Q@{wheel}"][m]
            out["yq"][wheel] = acc.yq_check(
                s[m],
                Y,
                Q,
                t[m],
                limit=yq_limit,
                flange_angle_rad=flange_angle_rad,
                mu=mu,
                sign=sign,
            )
            out["yq"][wheel]["sign"] = sign
            out["Y"][wheel] = float(np.max(np.abs(Y)))
            out["Q"][wheel] = (float(np.min(Q)), float(np.max(Q)))
    return out


def peak_check(a_by_point: Mapping[str, np.ndarray], fs: float, settings: Mapping) -> dict:
    """Peak counting of lateral accelerations ``a_by_point`` [m/s²] sampled at ``fs``
    [Hz]: each is low-passed (``settings["lowpass"]`` Hz, 0: not filtered) and its
    half-wave peaks counted above ``settings["hysteresis"]`` g by
    :func:`railmj.assess.acceptance.peak_counting` at ``settings["levels"]`` [g], judged
    against ``settings["line"]`` (or None). Returns ``{point: result}``."""
    out = {}
    for p, a in a_by_point.items():
        x = np.asarray(a, dtype=float)
        if settings["lowpass"] > 0:
            x = acc.lowpass(x, fs, min(float(settings["lowpass"]), 0.45 * fs))
        out[p] = acc.peak_counting(
            x,
            settings["levels"],
            acceptance_line=settings["line"],
            hysteresis_g=settings["hysteresis"],
        )
    return out


def decimate(x: np.ndarray, n: int = 4000) -> np.ndarray:
    step = max(1, int(math.ceil(x.size / n)))
    return np.asarray(x[::step], dtype=float)


def f32(x) -> np.ndarray:
    return np.asarray(x, dtype=np.float32)


# ------------------------------------------------------------------------ assessment


def force_check_names(wheelsets: Sequence[Mapping]) -> list[tuple[str, str]]:
    """(name, unit) of the track-shift force rows of ``wheelsets`` and the Y/Q rows of
    their wheels (:func:`force_rows`; the rows of a case whose run gave no result)."""
    names = [(f"track-shift force ΣY, wheelset {w['name']}", "N") for w in wheelsets]
    names += [(f"Y/Q {w}", "-") for ws in wheelsets for w in ws["wheels"]]
    return names


def force_rows(runner: Runner, group: str, res: dict, wheelsets, where: str, nadal: float):
    for ws in wheelsets:
        d = res["sumY"][ws["name"]]
        runner.checks.append(
            check_row(
                group,
                f"track-shift force ΣY, wheelset {ws['name']}",
                d["max"],
                "N",
                d["limit"],
                where=f"{where}, s = {d['s_at_max']:.1f} m",
            )
        )
    for wheel, d in res["yq"].items():
        runner.checks.append(
            check_row(
                group,
                f"Y/Q {wheel}",
                d["max"],
                "-",
                d["limit"],
                where=f"{where}, s = {d['s_at_max']:.1f} m",
            )
        )
        runner.checks.append(
            check_row(
                group,
                f"Y/Q {wheel} against Nadal",
                d["max"],
                "-",
                nadal,
                where=f"flange angle {math.degrees(runner.plan.flange['value']):.2f} deg, "
                f"mu {runner.plan.mu:g}",
            )
        )


def store_forces(runner: Runner, prefix: str, res: dict) -> dict:
    arrays = {}
    for name, d in res["sumY"].items():
        s_name, v_name = force_arrays(prefix, "sumY", name)
        arrays[name] = {"s": s_name, "values": v_name}
        runner.arrays[arrays[name]["s"]] = f32(d["s"])
        runner.arrays[arrays[name]["values"]] = f32(d["values"])
    for wheel, d in res["yq"].items():
        s_name, v_name = force_arrays(prefix, "yq", wheel)
        arrays[wheel] = {"s": s_name, "values": v_name}
        runner.arrays[arrays[wheel]["s"]] = f32(d["s"])
        runner.arrays[arrays[wheel]["values"]] = f32(d["sign"] * d["values"])  # towards the flange
    return arrays


def force_summary(res: dict) -> dict:
    keys = ("max", "s_at_max", "limit", "ratio", "passed")
    out = {
        "sumY": {k: {q: v[q] for q in keys} for k, v in res["sumY"].items()},
        "yq": {
            k: {**{q: v[q] for q in keys}, "nadal": v["nadal"], "nadal_ratio": v["nadal_ratio"]}
            for k, v in res["yq"].items()
        },
    }
    if res["Y"]:
        out["Y_max_abs"] = res["Y"]
        out["Q_min_max"] = {k: list(v) for k, v in res["Q"].items()}
    return out
