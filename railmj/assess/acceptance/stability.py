"""Running stability: the sliding RMS of the band-passed sum of guiding forces, or of
the bogie frame's lateral acceleration (simplified method)."""

from __future__ import annotations

from typing import Any

from railmj.assess.acceptance._inputs import _positions, _sampling_rate, _signal
from railmj.assess.acceptance.filters import bandpass
from railmj.assess.acceptance.limits import _result, bogie_acceleration_limit, track_shift_limit
from railmj.assess.acceptance.windows import sliding_rms
from railmj.core.schema import check_positive


def stability_check(
    s,
    sum_guiding_force,
    fs_or_t,
    f0: float,
    axle_load_N: float,
    *,
    alpha: float = 1.0,
    half_width: float = 2.0,
    window: float = 100.0,
    step: float = 10.0,
) -> dict[str, Any]:
    """Running stability from the sum of guiding forces of one wheelset.

    ``sum_guiding_force`` [N] (the wheelset's ΣY) is band-passed to ``f0 ± half_width``
    [Hz] (:func:`bandpass`; f0 the hunting frequency, see :func:`dominant_frequency`),
    its sliding RMS over ``window`` m every ``step`` m (:func:`sliding_rms`) is
    compared with half the track-shift limit ``α (10 kN + P/3)/2``. ``s`` [m],
    ``fs_or_t`` [Hz or s] and the result's keys as :func:`track_shift_force_check`
    (``values``: the sliding RMS [N]).
    """
    sa = _positions("s", s, "m")
    y = _signal("sum_guiding_force", sum_guiding_force, "N", n=sa.size)
    fs = _sampling_rate(fs_or_t, sa.size)
    lim = 0.5 * track_shift_limit(axle_load_N, alpha)
    c, r = sliding_rms(sa, bandpass(y, fs, f0, half_width), window, step)
    return _result(c, r, lim)


def bogie_acceleration_rms(
    s,
    a_bogie,
    fs_or_t,
    f0: float,
    bogie_mass_kg: float,
    *,
    limit: float | None = None,
    half_width: float = 2.0,
    window: float = 100.0,
    step: float = 10.0,
) -> dict[str, Any]:
    """Simplified stability criterion: sliding RMS of bogie-frame lateral acceleration.

    ``a_bogie`` [m/s^2] (lateral, on the frame above a wheelset) is band-passed to
    ``f0 ± half_width`` [Hz], its sliding RMS over ``window`` m every ``step`` m is
    compared with ``limit`` [m/s^2], by default :func:`bogie_acceleration_limit` of
    ``bogie_mass_kg`` (``0.5 (12 − m/5)``, m in t). Result keys as
    :func:`stability_check` (``values`` in m/s^2).
    """
    sa = _positions("s", s, "m")
    a = _signal("a_bogie", a_bogie, "m/s^2", n=sa.size)
    fs = _sampling_rate(fs_or_t, sa.size)
    lim = bogie_acceleration_limit(bogie_mass_kg)
    if limit is not None:
        lim = check_positive("limit", limit, "m/s^2")
    c, r = sliding_rms(sa, bandpass(a, fs, f0, half_width), window, step)
    return _result(c, r, lim)
