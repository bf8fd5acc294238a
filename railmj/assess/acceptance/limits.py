"""Wheel-rail force limits and their checks: the track-shift force, Nadal's limit, the
derailment quotient Y/Q and the bogie acceleration limit."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from railmj.assess.acceptance._inputs import _fmt, _positions, _sampling_rate, _signal
from railmj.assess.acceptance.filters import lowpass
from railmj.assess.acceptance.windows import sliding_mean
from railmj.core.errors import ParameterError
from railmj.core.schema import check_finite, check_positive

# ------------------------------------------------------------------------- limits


def track_shift_limit(axle_load_N: float, alpha: float = 1.0) -> float:
    """Track-shift force limit ``(ΣY)lim = α (10 kN + P/3)`` [N], P the static axle load
    [N]; α = 1 for passenger vehicles and locomotives, 0.85 is used for freight wagons.
    """
    p = check_positive("axle_load_N", axle_load_N, "N")
    a = check_positive("alpha", alpha, "-")
    return a * (10e3 + p / 3.0)


def nadal_limit(flange_angle_rad: float, mu: float) -> float:
    """Nadal's flange-climb limit ``(tan γ − μ)/(1 + μ tan γ)`` [-].

    ``flange_angle_rad`` γ is the flange contact angle (0 < γ < π/2, in rad; 70° is
    typical), ``mu`` μ >= 0 the friction coefficient at the flange contact. Above this
    Y/Q the flange friction can no longer hold the wheel down and it climbs the rail.
    """
    g = check_finite("flange_angle_rad", flange_angle_rad, "rad")
    if not 0.0 < g < math.pi / 2:
        raise ParameterError(
            f"flange_angle_rad must be between 0 and pi/2 rad [rad], got {_fmt(g)} rad"
        )
    m = check_positive("mu", mu, "-", allow_zero=True)
    t = math.tan(g)
    return (t - m) / (1.0 + m * t)


def bogie_acceleration_limit(bogie_mass_kg: float) -> float:
    """Limit on the sliding RMS of bogie-frame lateral acceleration [m/s^2]:
    ``0.5 (12 − m/5)``, m the bogie mass in tonnes.

    This is the simplified stability criterion of EN 14363 (2005 edition): half of the
    older peak limit ``12 − m/5`` m/s^2 (UIC 515). Check it against the edition you
    assess to; :func:`bogie_acceleration_rms` accepts another ``limit``.
    """
    m = check_positive("bogie_mass_kg", bogie_mass_kg, "kg")
    lim = 0.5 * (12.0 - m / 1000.0 / 5.0)
    if lim <= 0:
        raise ParameterError(
            f"bogie_mass_kg must be below 60000 kg for the limit 0.5 (12 - m/5) m/s^2 "
            f"to be positive [kg], got {_fmt(m)} kg"
        )
    return lim


# ------------------------------------------------------------- force assessments


def _result(centres, values, limit, *, sign=None):
    """The assessed maximum (of |values|, or of sign*values) and where it occurs."""
    assessed = np.abs(values) if sign is None else sign * values
    k = int(np.argmax(assessed))
    vmax = float(assessed[k])
    return {
        "max": vmax,
        "s_at_max": float(centres[k]),
        "limit": float(limit),
        "ratio": vmax / limit,
        "passed": bool(vmax <= limit),
        "s": centres,
        "values": values,
    }


def track_shift_force_check(
    s,
    sumY,
    fs_or_t,
    axle_load_N: float,
    *,
    alpha: float = 1.0,
    fc: float = 20.0,
    window: float = 2.0,
    step: float = 0.5,
) -> dict[str, Any]:
    """Track-shift force of one wheelset against ``α (10 kN + P/3)``.

    ``s`` [m] the wheelset's position along the track at each sample (strictly
    increasing), ``sumY`` [N] the sum of its two wheels' lateral forces on the rails,
    ``fs_or_t`` the sampling frequency [Hz] or the sample times [s] (uniform),
    ``axle_load_N`` P the static axle load [N]. ``sumY`` is low-passed at ``fc``
    (:func:`lowpass`), then averaged over ``window`` m every ``step`` m
    (:func:`sliding_mean`); the largest magnitude of those means is compared with the
    limit.

    Returns ``max`` [N] (largest |sliding mean|), ``s_at_max`` [m] (centre of that
    window), ``limit`` [N], ``ratio`` (max/limit), ``passed``, and the series
    ``s`` (window centres [m]) and ``values`` (sliding means, signed [N]).
    """
    sa = _positions("s", s, "m")
    y = _signal("sumY", sumY, "N", n=sa.size)
    fs = _sampling_rate(fs_or_t, sa.size)
    lim = track_shift_limit(axle_load_N, alpha)
    c, m = sliding_mean(sa, lowpass(y, fs, fc), window, step)
    return _result(c, m, lim)


def yq_check(
    s,
    Y,
    Q,
    fs_or_t,
    *,
    limit: float = 0.8,
    flange_angle_rad: float | None = None,
    mu: float | None = None,
    sign: int | None = None,
    fc: float = 20.0,
    window: float = 2.0,
    step: float = 0.5,
) -> dict[str, Any]:
    """Derailment quotient Y/Q of one wheel against ``limit`` (0.8: track R >= 250 m).

    ``s`` [m] the wheel's position (strictly increasing), ``Y`` [N] its lateral and
    ``Q`` [N] its vertical force on the rail, ``fs_or_t`` the sampling frequency [Hz]
    or the sample times [s]. Y and Q are low-passed at ``fc`` (:func:`lowpass`), their
    quotient is averaged over ``window`` m every ``step`` m (:func:`sliding_mean`).
    ``sign`` picks the direction that pushes the flange onto the rail: +1 assesses the
    largest Y/Q, -1 the largest -Y/Q, None (default) the largest |Y/Q| (conservative
    when the convention is unknown). Tighter curves are assessed with another limit:
    pass it as ``limit``. With ``flange_angle_rad`` and ``mu`` the result also holds
    Nadal's flange-climb value (:func:`nadal_limit`) and the ratio to it.

    Raises :class:`ParameterError` if the filtered Q is not positive somewhere (wheel
    lift: Y/Q is then undefined). Returns ``max``, ``s_at_max`` [m], ``limit``,
    ``ratio``, ``passed``, ``s``, ``values`` (as :func:`track_shift_force_check`, all
    quotients dimensionless), and ``nadal`` and ``nadal_ratio`` (None without γ, μ).
    """
    sa = _positions("s", s, "m")
    y = _signal("Y", Y, "N", n=sa.size)
    q = _signal("Q", Q, "N", n=sa.size)
    fs = _sampling_rate(fs_or_t, sa.size)
    lim = check_positive("limit", limit, "-")
    if sign not in (None, 1, -1):
        raise ParameterError(f"sign must be +1, -1 or None [-], got {sign!r}")
    nadal = None
    if (flange_angle_rad is None) != (mu is None):
        raise ParameterError(
            "flange_angle_rad [rad] and mu [-] must be given together for Nadal's limit, "
            f"got flange_angle_rad = {flange_angle_rad!r}, mu = {mu!r}"
        )
    if flange_angle_rad is not None:
        nadal = nadal_limit(flange_angle_rad, mu)
    yf, qf = lowpass(y, fs, fc), lowpass(q, fs, fc)
    bad = np.flatnonzero(qf <= 0)
    if bad.size:
        i = int(bad[0])
        raise ParameterError(
            f"Q must stay positive for Y/Q [N]; the filtered Q is {_fmt(qf[i])} N at "
            f"s = {_fmt(sa[i])} m (wheel lift)"
        )
    c, m = sliding_mean(sa, yf / qf, window, step)
    out = _result(c, m, lim, sign=sign)
    out["nadal"] = nadal
    out["nadal_ratio"] = None if nadal is None else out["max"] / nadal
    return out
