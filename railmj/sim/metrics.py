"""The run summary, one module for the time- and frequency-domain runs.

:func:`summarise` turns the named signals of :class:`railmj.sim.outputs.OutputModel` over
a run's metrics window into the summary that ``railmj run --json`` prints and
``summary.json`` holds. Comfort uses the EN 12299 frequency weightings (Wd lateral,
Wb vertical), applied to the window's FFT (zero phase; an RMS does not depend on the
filter's phase).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from railmj.contact.damage import rcf_damage
from railmj.core.keys import (
    ENSEMBLE_MAX,
    ENSEMBLE_MEAN,
    ENSEMBLE_MIN,
    ENSEMBLE_STATISTIC,
    ENSEMBLE_STD,
    ENSEMBLE_VALUES,
    ENSEMBLE_WORST_SEED,
    FLANGE_CONTACT_SHARE,
    FLANGE_Y_MAX_ABS,
    PEAK_LATERAL_ACCEL,
    POINT_PEAK_A_Y,
    POINT_RMS_A_Y,
    POINT_RMS_A_Y_TRACK,
    POINT_RMS_A_Y_WD,
    POINT_RMS_A_Z,
    POINT_RMS_A_Z_WB,
    RCF_DAMAGE_PER_WHEEL,
    RMS_LATERAL_ACCEL,
    RMS_LATERAL_ACCEL_WD,
    RMS_VERTICAL_ACCEL,
    RMS_VERTICAL_ACCEL_WB,
    SEEDS,
    SUMMARY_UNITS,
    TGAMMA_MEAN,
    TGAMMA_PER_WHEEL,
    TRACK_SHIFT_FORCE_MAX,
)

__all__ = ["SUMMARY_UNITS", "en12299", "ensemble_summary", "summarise", "weighted_rms"]

# EN 12299 / ISO 2631 weightings (f in Hz): band limits, transition, upward step
_WEIGHTINGS = {
    "Wd": {"f1": 0.4, "f2": 100.0, "Q1": 0.71, "f3": 2.0, "f4": 2.0, "Q2": 0.63},
    "Wb": {
        "f1": 0.4, "f2": 100.0, "Q1": 0.71, "f3": 16.0, "f4": 16.0, "Q2": 0.55,
        "f5": 2.5, "f6": 4.0, "Q3": 0.9, "Q4": 0.95, "K": 0.4,
    },
    "Wc": {"f1": 0.4, "f2": 100.0, "Q1": 0.71, "f3": 8.0, "f4": 8.0, "Q2": 0.63},
}  # fmt: skip


def en12299(freq_hz, kind: str = "Wd") -> np.ndarray:
    """|W(j 2 pi f)| of an EN 12299 weighting (``"Wd"`` lateral/longitudinal, ``"Wb"``
    vertical, ``"Wc"`` seat back): high-pass, low-pass, transition and (Wb) upward step
    filters in series."""
    p = _WEIGHTINGS[kind]
    s = 2j * np.pi * np.asarray(freq_hz, dtype=float)
    w = {k: 2 * np.pi * v for k, v in p.items() if k.startswith("f")}
    hp = s**2 / (s**2 + w["f1"] * s / p["Q1"] + w["f1"] ** 2)
    lp = w["f2"] ** 2 / (s**2 + w["f2"] * s / p["Q1"] + w["f2"] ** 2)
    tr = (1 + s / w["f3"]) / (1 + s / (p["Q2"] * w["f4"]) + s**2 / w["f4"] ** 2)
    H = hp * lp * tr
    if "f5" in w:
        H = H * p["K"] * (1 + s / (p["Q3"] * w["f5"]) + s**2 / w["f5"] ** 2)
        H = H / (1 + s / (p["Q4"] * w["f6"]) + s**2 / w["f6"] ** 2)
    return np.abs(H)


def weighted_rms(a: np.ndarray, dt: float, kind: str = "Wd") -> float:
    """RMS of ``a`` (samples every ``dt`` s) after an EN 12299 weighting."""
    A = np.fft.rfft(a - a.mean())
    f = np.fft.rfftfreq(a.size, dt)
    aw = np.fft.irfft(A * en12299(f, kind), a.size)
    return float(np.sqrt(np.mean(aw**2)))


def _rms(a: np.ndarray) -> float:
    return float(np.sqrt(np.mean(a * a)))


def summarise(
    signals: Mapping[str, np.ndarray],
    *,
    vehicle,
    dt: float,
    info: Mapping[str, Any],
    points: Sequence[str] | None = None,
) -> dict[str, Any]:
    """The summary of a run from its signals over the metrics window.

    ``signals`` holds the window's samples (every ``dt`` s) of the
    :class:`~railmj.sim.outputs.OutputModel` signals (Tγ included); ``info`` the run's
    description (speed, duration, window, steps, time step, integrator, wall time,
    track, ...), copied into the summary.
    """
    ride = list(points or vehicle.ride_points)
    pts: dict[str, dict[str, float]] = {}
    for name in vehicle.points:
        ay, ayt, az = (signals[f"{q}@{name}"] for q in ("a_y", "a_y_track", "a_z"))
        pts[name] = {
            POINT_RMS_A_Y: _rms(ay),
            POINT_RMS_A_Y_WD: weighted_rms(ay, dt, "Wd"),
            POINT_RMS_A_Y_TRACK: _rms(ayt),
            POINT_PEAK_A_Y: float(np.max(np.abs(ay))),
            "peak_a_y_track": float(np.max(np.abs(ayt))),
            POINT_RMS_A_Z: _rms(az),
            POINT_RMS_A_Z_WB: weighted_rms(az, dt, "Wb"),
        }
    wheels = {}
    tg_mean = {}
    rcf = {}
    for ws in vehicle.wheelsets:
        for side, w in zip((1.0, -1.0), ws.wheels, strict=True):
            tg = signals[f"tgamma@{w}"]
            Y, Q = signals[f"Y@{w}"], signals[f"Q@{w}"]
            yq = side * Y / Q
            tg_mean[w] = float(tg.mean())
            rcf[w] = float(np.mean(rcf_damage(tg)))
            wheels[w] = {
                "tgamma": tg_mean[w],
                "Y_mean": float(Y.mean()),
                "Y_max_abs": float(np.max(np.abs(Y))),
                "Q_mean": float(Q.mean()),
                "Q_min": float(Q.min()),
                "Q_max": float(Q.max()),
                "Y/Q_max": float(yq.max()),
            }
            if f"Y_flange@{w}" in signals:  # real profiles: the flange's own contact point
                yf = signals[f"Y_flange@{w}"]
                on = np.abs(yf) > 0.0
                wheels[w][FLANGE_CONTACT_SHARE] = float(np.mean(on))
                wheels[w][FLANGE_Y_MAX_ABS] = float(np.max(np.abs(yf)))
    sumY = {ws.name: float(np.max(np.abs(signals[f"sumY@{ws.name}"]))) for ws in vehicle.wheelsets}
    tgv = np.array(list(tg_mean.values()))
    out: dict[str, Any] = {
        "vehicle": vehicle.kind,
        RMS_LATERAL_ACCEL: float(np.mean([pts[p][POINT_RMS_A_Y] for p in ride])),
        RMS_LATERAL_ACCEL_WD: float(np.mean([pts[p][POINT_RMS_A_Y_WD] for p in ride])),
        RMS_VERTICAL_ACCEL: float(np.mean([pts[p][POINT_RMS_A_Z] for p in ride])),
        RMS_VERTICAL_ACCEL_WB: float(np.mean([pts[p][POINT_RMS_A_Z_WB] for p in ride])),
        PEAK_LATERAL_ACCEL: float(max(pts[p][POINT_PEAK_A_Y] for p in ride)),
        "ride_points": ride,
        "points": pts,
        TGAMMA_MEAN: float(tgv.mean()),
        TGAMMA_PER_WHEEL: tg_mean,
        RCF_DAMAGE_PER_WHEEL: rcf,
        "wheels": wheels,
        TRACK_SHIFT_FORCE_MAX: sumY,
        **dict(info),
        "suspension": {s: t["layout"] for s, t in vehicle.params["suspension"].items()},
        "units": SUMMARY_UNITS,
    }
    return out


def ensemble_summary(seeds: Sequence[int], values: Sequence[float], statistic: str) -> dict:
    """An ensemble of a ride measure, one value per track seed: the values, their mean,
    sample standard deviation (0 for one member), least and largest, the worst member's
    seed, and ``statistic`` (``mean`` or ``worst``: what an optimiser takes of it,
    :func:`ensemble_value`)."""
    v = np.asarray(values, dtype=float)
    worst = int(np.argmax(v))
    return {
        SEEDS: [int(s) for s in seeds],
        ENSEMBLE_VALUES: [float(x) for x in v],
        ENSEMBLE_MEAN: float(np.mean(v)),
        ENSEMBLE_STD: float(np.std(v, ddof=1)) if v.size > 1 else 0.0,
        ENSEMBLE_MIN: float(np.min(v)),
        ENSEMBLE_MAX: float(v[worst]),
        ENSEMBLE_WORST_SEED: int(seeds[worst]),
        ENSEMBLE_STATISTIC: statistic,
    }


def ensemble_value(ensemble: Mapping) -> float:
    """The value an optimiser takes of an :func:`ensemble_summary`: the mean, or the
    worst member."""
    return ensemble[ENSEMBLE_MEAN if ensemble[ENSEMBLE_STATISTIC] == "mean" else ENSEMBLE_MAX]
