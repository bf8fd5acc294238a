"""Acceptance checks on simulated time histories: the signal processing behind them.

A vehicle is accepted for running when its wheel-rail forces, its running stability and
its ride stay inside limits set by the industry's acceptance practice (EN 14363 for
running behaviour, EN 12299 for ride comfort). This module turns time histories
sampled by a simulation into those assessment quantities and compares them with the
limits. It is pure NumPy/SciPy; the signals may come from any source.

Every quantity is in SI units (N, m, s, m/s^2) unless its name says otherwise
(``levels_g``: multiples of g).

The checks
----------
Track-shift force (:func:`track_shift_force_check`)
    The lateral force a wheelset puts into the track (the sum ΣY of its two wheels'
    lateral forces) can shift the track panel sideways in the ballast. The force is
    low-pass filtered (:func:`lowpass`, 20 Hz), averaged over 2 m of track in windows
    0.5 m apart (:func:`sliding_mean`), and the largest magnitude is compared with
    ``(ΣY)lim = α (10 kN + P/3)`` (:func:`track_shift_limit`), P the static axle load,
    α = 1 for passenger vehicles (0.85 is used for freight).

Derailment quotient (:func:`yq_check`)
    A flange climbs the rail when the ratio of lateral to vertical wheel force Y/Q
    exceeds what friction on the flange can resist: Nadal's value
    ``(tan γ − μ)/(1 + μ tan γ)`` (:func:`nadal_limit`), γ the flange angle and μ the
    flange friction coefficient (about 1.2 for 70° and μ = 0.36). Acceptance uses a
    margin below it: the 2 m sliding mean of the filtered quotient must stay below 0.8
    on track of radius 250 m or more.

Running stability (:func:`stability_check`, :func:`bogie_acceleration_rms`)
    Hunting, the self-excited lateral oscillation of the wheelsets, shows as a narrow
    band oscillation at a frequency f0. The sum of guiding forces is band-passed to
    f0 ± 2 Hz (:func:`bandpass`) and its RMS over 100 m windows every 10 m
    (:func:`sliding_rms`) must stay below half the track-shift limit. The simplified
    method measures the bogie frame's lateral acceleration instead; the same band-pass
    and sliding RMS are compared with ``0.5 (12 − m/5)`` m/s^2, m the bogie mass in t.

Peak counting (:func:`peak_counting`)
    The distribution of the carbody's lateral acceleration peaks (the percentage of
    peaks above each level, in g), judged against an acceptance line supplied by the
    user (the line used in British practice is not public).

Ride comfort (:func:`comfort_nmv`, :func:`continuous_comfort`)
    EN 12299's simplified mean comfort ``N_MV = 6 sqrt(ax95² + ay95² + az95²)`` from
    the 95th percentiles of 5 s RMS values of the frequency-weighted accelerations (Wd
    longitudinal and lateral, Wb vertical) over 5 minutes; N < 1 is very comfortable,
    1–2 comfortable, 2–4 medium, 4–5 uncomfortable and 5 or more very uncomfortable
    (:func:`comfort_band`). The continuous comfort Cc(t) is the 5 s running RMS.

Spectra (:func:`psd`, :func:`spectrogram`, :func:`dominant_frequency`)
    Welch power spectral densities and short-time spectra, used to read where a
    suspension helps or hurts and to find the hunting frequency f0.

The forces are assessed here by their maximum over the record (a simulated run is one
section); the acceptance standard's statistical treatment of many measured sections
(percentiles over sections, regression against track quality) is outside this module.

Filters
-------
Both filters are Butterworth designs of order 4 (for the band-pass: the band-pass
transform of the 4th-order low-pass prototype) applied forwards and backwards
(``scipy.signal.sosfiltfilt``), so they have zero phase: a filtered force peak stays at
the track position where it occurred, which is what a force assessed against distance
needs, and an RMS or mean is not biased by a delay. Running the filter twice squares
its magnitude, so a plain design at fc would be 6 dB down (gain 1/2) at fc and 3 dB
down already at 0.896 fc. The one-pass design frequency is therefore moved so that
the *applied* (two-pass) response is ``1/sqrt(2)`` (-3 dB) at the cut-off frequency
the caller asks for: "a 20 Hz low-pass" keeps what is below 20 Hz. The zero-phase
response is ``1/(1 + (√2 − 1) (Ω/Ωc)^8)``, Ω the prewarped frequency
``tan(π f / fs)`` (for the band-pass, its low-pass prototype), Ωc its value at the
cut-off. The record is extended at each end by an odd reflection at least 8 of the
filter's slowest time constants long (or the whole record if shorter) so that start-up
transients decay before the data begin. The reflection is not the true continuation of
the signal, so samples within a few time constants of either end stay approximate:
18.6 ms for the 20 Hz low-pass, 0.19 s for a 4 Hz wide band-pass. For a sine that
reflection mismatch moved the first and last 100 m RMS windows by up to about 1 %;
simulate a lead-in and a lead-out, or drop the end windows, when that matters.

Sliding windows
---------------
:func:`sliding_mean` and :func:`sliding_rms` work over distance s. The samples are
joined by straight lines (piecewise-linear interpolation in s) and each window's
mean is the exact integral of that line over ``[a_k, a_k + window]`` divided by the
window, ``a_k = s[0] + k step`` for every k whose window ends inside the record; the
window is reported at its centre ``a_k + window/2``. On samples this is the trapezoid
rule, with the window edges interpolated between samples, so uniform and non-uniform
sampling are treated alike and the result does not depend on where the samples fall.
The sliding RMS is the square root of the sliding mean of x².
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from railmj.core.errors import ParameterError, check_finite, check_positive

__all__ = [
    "G",
    "bandpass",
    "bogie_acceleration_limit",
    "bogie_acceleration_rms",
    "comfort_band",
    "comfort_nmv",
    "continuous_comfort",
    "dominant_frequency",
    "lowpass",
    "nadal_limit",
    "peak_counting",
    "peak_distribution",
    "psd",
    "sliding_mean",
    "sliding_rms",
    "spectrogram",
    "stability_check",
    "track_shift_force_check",
    "track_shift_limit",
    "validate_acceptance_line",
    "yq_check",
]

#: standard acceleration of gravity [m/s^2], used to express accelerations in g
G = 9.80665

#: order of the Butterworth low-pass (and of the band-pass's low-pass prototype)
_ORDER = 4
#: Ω/Ωc of one pass at which the two-pass (zero-phase) response is 1/sqrt(2):
#: 1/(1 + r^(2N)) = 1/sqrt(2)  =>  r = (sqrt(2) - 1)^(1/(2N))
_R3DB = (math.sqrt(2.0) - 1.0) ** (1.0 / (2 * _ORDER))
#: filter start-up: pad each end with this many slowest time constants
_SETTLE_TAUS = 8.0


# --------------------------------------------------------------------------- checks


def _fmt(v: Any) -> str:
    return f"{v:.6g}" if isinstance(v, (float, np.floating)) else repr(v)


def _signal(name: str, x: Any, unit: str, *, n: int | None = None, min_size: int = 2):
    """``x`` as a finite 1-D float array (of length ``n`` if given), else raise."""
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a 1-D array of numbers [{unit}]") from None
    if a.ndim != 1:
        raise ParameterError(
            f"{name} must be a 1-D array [{unit}], got an array of shape {a.shape}"
        )
    if n is not None and a.size != n:
        raise ParameterError(
            f"{name} must have {n} samples like the other signals [{unit}], got {a.size}"
        )
    if a.size < min_size:
        raise ParameterError(f"{name} needs at least {min_size} samples [{unit}], got {a.size}")
    bad = np.flatnonzero(~np.isfinite(a))
    if bad.size:
        i = int(bad[0])
        raise ParameterError(
            f"{name} must be finite [{unit}]; {name}[{i}] = {_fmt(a[i])} "
            f"({bad.size} non-finite sample(s))"
        )
    return a


def _positions(name: str, s: Any, unit: str = "m", *, n: int | None = None):
    """Finite, strictly increasing 1-D positions (or times), else raise."""
    a = _signal(name, s, unit, n=n)
    d = np.diff(a)
    bad = np.flatnonzero(d <= 0)
    if bad.size:
        i = int(bad[0])
        raise ParameterError(
            f"{name} must be strictly increasing [{unit}]; {name}[{i + 1}] = "
            f"{_fmt(a[i + 1])} {unit} is not greater than {name}[{i}] = {_fmt(a[i])} {unit}"
        )
    return a


def _sampling_rate(fs_or_t: Any, n: int, name: str = "fs_or_t") -> float:
    """The sampling frequency [Hz] from a scalar rate or from uniform sample times."""
    if np.ndim(fs_or_t) == 0:
        return check_positive(name, fs_or_t, "Hz")
    t = _positions(name, fs_or_t, "s", n=n)
    dt = np.diff(t)
    mean_dt = (t[-1] - t[0]) / (t.size - 1)
    dev = np.abs(dt - mean_dt)
    i = int(np.argmax(dev))
    # simulated time steps k*dt carry rounding of order 1e-12 relative; a real gap or
    # a variable step is many orders larger
    if dev[i] > 1e-6 * mean_dt:
        raise ParameterError(
            f"{name} must be uniformly spaced times for the filters [s]; step {i} is "
            f"{_fmt(dt[i])} s, the mean step {_fmt(mean_dt)} s"
        )
    return 1.0 / mean_dt


def _window(name: str, value: Any, span: float, unit: str) -> float:
    w = check_positive(name, value, unit)
    if w > span * (1 + 1e-12):
        raise ParameterError(
            f"{name} = {_fmt(w)} {unit} is longer than the record, which spans {_fmt(span)} {unit}"
        )
    return w


# -------------------------------------------------------------------------- filters


def _settle_padlen(sos: np.ndarray, fs: float, n: int) -> int:
    """Pad length [samples] covering _SETTLE_TAUS of the slowest pole's time constants."""
    poles = np.concatenate([np.roots(sec[3:]) for sec in sos])
    rmax = float(np.max(np.abs(poles)))
    tau_samples = 1.0 / -math.log(rmax) if rmax < 1.0 else float(n)
    return int(min(n - 1, math.ceil(_SETTLE_TAUS * tau_samples)))


def _zero_phase(sos: np.ndarray, x: np.ndarray, fs: float) -> np.ndarray:
    from scipy.signal import sosfiltfilt

    pad = _settle_padlen(sos, fs, x.size)
    return sosfiltfilt(sos, x, padtype="odd", padlen=pad)


def _lowpass_sos(fs: float, fc: float) -> np.ndarray:
    from scipy.signal import butter

    # one-pass design frequency whose two-pass response is -3 dB at fc (prewarped)
    fd = fs / math.pi * math.atan(math.tan(math.pi * fc / fs) / _R3DB)
    return butter(_ORDER, fd, btype="low", fs=fs, output="sos")


def _bandpass_sos(fs: float, f_lo: float, f_hi: float) -> np.ndarray:
    from scipy.signal import butter

    u1, u2 = math.tan(math.pi * f_lo / fs), math.tan(math.pi * f_hi / fs)
    u0sq = u1 * u2  # the band's (prewarped) geometric centre, kept
    bw = (u2 - u1) / _R3DB  # prototype frequency at f_lo, f_hi becomes ±_R3DB
    v2 = 0.5 * (bw + math.sqrt(bw * bw + 4.0 * u0sq))
    v1 = u0sq / v2
    edges = [fs / math.pi * math.atan(v1), fs / math.pi * math.atan(v2)]
    return butter(_ORDER, edges, btype="band", fs=fs, output="sos")


def lowpass(x, fs: float, fc: float = 20.0) -> np.ndarray:
    """Zero-phase low-pass of ``x`` sampled at ``fs`` [Hz], cut-off ``fc`` [Hz].

    The filter applied before the sliding means of wheel-rail forces: a 4th-order
    Butterworth run forwards and backwards (``sosfiltfilt``), its one-pass design
    frequency chosen so that the applied response is exactly -3 dB (gain ``1/sqrt(2)``)
    at ``fc``; each pass is then ``2**-0.25`` (-1.5 dB) there. Zero phase keeps every
    peak at the position where it occurred; see the module notes. Returns an array of
    the shape of ``x``, in its unit.
    """
    fs = check_positive("fs", fs, "Hz")
    fc = check_positive("fc", fc, "Hz")
    if fc >= fs / 2:
        raise ParameterError(
            f"fc must be below the Nyquist frequency fs/2 = {_fmt(fs / 2)} Hz [Hz], "
            f"got {_fmt(fc)} Hz"
        )
    a = _signal("x", x, "signal unit")
    return _zero_phase(_lowpass_sos(fs, fc), a, fs)


def bandpass(x, fs: float, f0: float, half_width: float = 2.0) -> np.ndarray:
    """Zero-phase band-pass of ``x`` (sampled at ``fs`` [Hz]) to ``f0 ± half_width`` [Hz].

    The filter of the stability criterion: the band-pass transform of a 4th-order
    Butterworth low-pass (8th order in all), run forwards and backwards, designed so
    that the applied response is -3 dB at ``f0 - half_width`` and ``f0 + half_width``
    and 1 at their (prewarped) geometric mean, just below f0. Returns an array of the
    shape of ``x``, in its unit.
    """
    fs = check_positive("fs", fs, "Hz")
    f0 = check_positive("f0", f0, "Hz")
    hw = check_positive("half_width", half_width, "Hz")
    if f0 - hw <= 0:
        raise ParameterError(
            f"half_width must be below f0 = {_fmt(f0)} Hz so the band starts above 0 Hz "
            f"[Hz], got {_fmt(hw)} Hz"
        )
    if f0 + hw >= fs / 2:
        raise ParameterError(
            f"f0 + half_width must be below the Nyquist frequency fs/2 = {_fmt(fs / 2)} Hz "
            f"[Hz], got f0 = {_fmt(f0)} Hz + {_fmt(hw)} Hz"
        )
    a = _signal("x", x, "signal unit")
    return _zero_phase(_bandpass_sos(fs, f0 - hw, f0 + hw), a, fs)


# ------------------------------------------------------------------ sliding windows


def _window_grid(s: np.ndarray, window: float, step: float):
    """Window starts a_k = s[0] + k step for every window inside the record."""
    span = s[-1] - s[0]
    # the last window may end a rounding error past the record's end
    k = int(math.floor((span - window) / step * (1 + 1e-12) + 1e-9))
    return s[0] + step * np.arange(k + 1)


def _integral_at(s: np.ndarray, x: np.ndarray, cum: np.ndarray, p: np.ndarray):
    """∫_{s[0]}^{p} of the piecewise-linear interpolant of (s, x), p inside [s0, s_end]."""
    p = np.clip(p, s[0], s[-1])
    i = np.clip(np.searchsorted(s, p, side="right") - 1, 0, s.size - 2)
    d = p - s[i]
    slope = (x[i + 1] - x[i]) / (s[i + 1] - s[i])
    return cum[i] + d * (x[i] + 0.5 * slope * d)


def _sliding(s, x, window, step, s_name, x_name, x_unit, square=False):
    sa = _positions(s_name, s, "m")
    xa = _signal(x_name, x, x_unit, n=sa.size)
    w = _window("window", window, sa[-1] - sa[0], "m")
    st = check_positive("step", step, "m")
    if square:
        xa = xa * xa
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (xa[1:] + xa[:-1]) * np.diff(sa))])
    a = _window_grid(sa, w, st)
    ends = np.minimum(a + w, sa[-1])
    mean = (_integral_at(sa, xa, cum, ends) - _integral_at(sa, xa, cum, a)) / w
    return a + 0.5 * w, mean


def sliding_mean(s, x, window: float = 2.0, step: float = 0.5):
    """Sliding mean of ``x`` over distance: ``(centres [m], means [unit of x])``.

    ``s`` [m] strictly increasing (uniform or not), ``x`` sampled at ``s``. Window k
    covers ``[s[0] + k step, s[0] + k step + window]`` (every window that fits in the
    record) and its value is ``(1/window) ∫ x ds`` of the piecewise-linear interpolant
    of the samples over exactly that interval (the trapezoid rule with the edges
    interpolated). A linear ramp therefore averages to its value at the window centre,
    and a sine whose wavelength is the window (sampled uniformly with a whole number
    of samples per wavelength) to zero, wherever the window starts.
    """
    return _sliding(s, x, window, step, "s", "x", "unit of x")


def sliding_rms(s, x, window: float = 100.0, step: float = 10.0):
    """Sliding RMS of ``x`` over distance: ``(centres [m], RMS [unit of x])``.

    The square root of :func:`sliding_mean` of ``x**2`` (same windows: ``window`` m
    long, starting every ``step`` m from ``s[0]``).
    """
    c, ms = _sliding(s, x, window, step, "s", "x", "unit of x", square=True)
    return c, np.sqrt(np.maximum(ms, 0.0))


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


# ----------------------------------------------------------------- peak counting


def _half_wave_peaks(x: np.ndarray, hysteresis: float) -> np.ndarray:
    """|x| peak of every complete half-wave of ``x`` (see :func:`peak_distribution`)."""
    state = np.where(x > hysteresis, 1, np.where(x < -hysteresis, -1, 0))
    idx = np.flatnonzero(state)
    if idx.size == 0:
        return np.empty(0)
    # carry the last side crossed over the samples inside the dead band
    filled = state[idx][np.searchsorted(idx, np.arange(idx[0], x.size), side="right") - 1]
    xs = np.abs(x[idx[0] :])
    starts = np.concatenate([[0], np.flatnonzero(np.diff(filled)) + 1])
    peaks = np.maximum.reduceat(xs, starts)
    # the first and last half-waves may be cut by the ends of the record
    return peaks[1:-1]


def peak_distribution(x, levels, *, hysteresis: float = 0.0) -> dict[str, Any]:
    """Peaks of ``x`` and the percentage of them above each of ``levels``.

    A peak is the largest |x| of a half-wave: a positive half-wave's maximum or a
    negative half-wave's minimum (its magnitude). So each half-cycle of an oscillation
    gives one peak whatever ripple rides on it, and both directions count (a lateral
    acceleration is as severe to the left as to the right). A positive half-wave
    starts at the first sample above ``+hysteresis`` and lasts until the first sample
    below ``-hysteresis``, where a negative one starts, and so on (``hysteresis`` >= 0,
    unit of x; 0 gives plain zero crossings, a sample exactly 0 then belongs to the
    half-wave before it). A small dead band stops noise around zero from making many
    tiny half-waves that would dilute the distribution. The first and last half-waves
    are discarded: the ends of the record may have cut them.

    Returns ``peaks`` (in the unit of x), ``n_peaks``, ``levels`` and
    ``percent_exceeding`` (100 × the fraction of peaks strictly above each level).
    Raises :class:`ParameterError` when there is no complete half-wave.
    """
    xa = _signal("x", x, "unit of x")
    h = check_positive("hysteresis", hysteresis, "unit of x", allow_zero=True)
    lv = _signal("levels", np.atleast_1d(np.asarray(levels, dtype=float)), "unit of x", min_size=1)
    if np.any(lv < 0):
        i = int(np.flatnonzero(lv < 0)[0])
        raise ParameterError(f"levels must be >= 0 [unit of x]; levels[{i}] = {_fmt(lv[i])}")
    peaks = _half_wave_peaks(xa, h)
    if peaks.size == 0:
        raise ParameterError(
            "x has no complete half-wave (it needs three crossings of the "
            f"±{_fmt(h)} band) so no peak can be counted"
        )
    pct = 100.0 * np.count_nonzero(peaks[None, :] > lv[:, None], axis=1) / peaks.size
    return {"peaks": peaks, "n_peaks": int(peaks.size), "levels": lv, "percent_exceeding": pct}


def validate_acceptance_line(acceptance_line) -> list[tuple[float, float]]:
    """An acceptance line as ``[(level_g, max_percent), ...]``, checked.

    Levels [g] must be >= 0 and strictly increasing, allowed percentages within
    [0, 100] and non-increasing (fewer peaks may exceed a higher level), else
    :class:`ParameterError` naming the offending pair.
    """
    try:
        pairs = [tuple(p) for p in acceptance_line]
    except TypeError:
        raise ParameterError(
            "acceptance_line must be a list of (level_g, max_percent) pairs [g, %], "
            f"got {acceptance_line!r}"
        ) from None
    if not pairs:
        raise ParameterError("acceptance_line must hold at least one (level_g, max_percent) pair")
    out: list[tuple[float, float]] = []
    for k, p in enumerate(pairs):
        if len(p) != 2:
            raise ParameterError(
                f"acceptance_line pair {k} must be (level_g, max_percent) [g, %], got {p!r}"
            )
        lev = check_finite(f"acceptance_line pair {k} level", p[0], "g")
        pct = check_finite(f"acceptance_line pair {k} percent", p[1], "%")
        if lev < 0:
            raise ParameterError(
                f"acceptance_line pair {k} ({_fmt(lev)} g, {_fmt(pct)} %) must have a level >= 0 g"
            )
        if not 0.0 <= pct <= 100.0:
            raise ParameterError(
                f"acceptance_line pair {k} ({_fmt(lev)} g, {_fmt(pct)} %) must allow "
                "between 0 and 100 %"
            )
        if out and lev <= out[-1][0]:
            raise ParameterError(
                f"acceptance_line levels must be strictly increasing [g]; pair {k} "
                f"({_fmt(lev)} g, {_fmt(pct)} %) does not rise above pair {k - 1} "
                f"({_fmt(out[-1][0])} g, {_fmt(out[-1][1])} %)"
            )
        if out and pct > out[-1][1]:
            raise ParameterError(
                f"acceptance_line percentages must not increase with level [%]; pair {k} "
                f"({_fmt(lev)} g, {_fmt(pct)} %) allows more than pair {k - 1} "
                f"({_fmt(out[-1][0])} g, {_fmt(out[-1][1])} %)"
            )
        out.append((lev, pct))
    return out


def peak_counting(
    a,
    levels_g: Sequence[float],
    *,
    acceptance_line: Sequence[tuple[float, float]] | None = None,
    hysteresis_g: float = 0.0,
) -> dict[str, Any]:
    """Lateral acceleration peak distribution in g, against an optional acceptance line.

    ``a`` [m/s^2] (carbody lateral acceleration), ``levels_g`` the levels [g] of the
    reported distribution; peaks as :func:`peak_distribution` (``hysteresis_g`` [g]).
    ``acceptance_line`` ``[(level_g, max_percent), ...]`` (checked by
    :func:`validate_acceptance_line`) is evaluated at its own levels: a level passes
    when the percentage of peaks above it is at most its ``max_percent``.

    Returns ``peaks_g``, ``n_peaks``, ``levels_g``, ``percent_exceeding`` [%], and with
    a line ``line`` (one dict per pair: ``level_g``, ``max_percent``, ``percent``,
    ``passed``) and ``passed`` (every level passes); without one ``line`` is None and
    ``passed`` None.
    """
    aa = _signal("a", a, "m/s^2")
    hg = check_positive("hysteresis_g", hysteresis_g, "g", allow_zero=True)
    line = None if acceptance_line is None else validate_acceptance_line(acceptance_line)
    lv = _signal("levels_g", np.atleast_1d(np.asarray(levels_g, dtype=float)), "g", min_size=1)
    d = peak_distribution(aa / G, lv, hysteresis=hg)
    out: dict[str, Any] = {
        "peaks_g": d["peaks"],
        "n_peaks": d["n_peaks"],
        "levels_g": d["levels"],
        "percent_exceeding": d["percent_exceeding"],
        "line": None,
        "passed": None,
    }
    if line is not None:
        lev = np.array([p[0] for p in line])
        pct = 100.0 * np.count_nonzero(d["peaks"][None, :] > lev[:, None], axis=1) / d["n_peaks"]
        rows = [
            {"level_g": lg, "max_percent": mp, "percent": float(pc), "passed": bool(pc <= mp)}
            for (lg, mp), pc in zip(line, pct, strict=True)
        ]
        out["line"] = rows
        out["passed"] = all(r["passed"] for r in rows)
    return out


# -------------------------------------------------------------------- ride comfort


def _block_samples(fs: float, block: float, name: str = "block") -> int:
    nb = int(round(block * fs))
    if nb < 1:
        raise ParameterError(f"{name} = {_fmt(block)} s holds no sample at fs = {_fmt(fs)} Hz [s]")
    return nb


def continuous_comfort(a_w, fs: float, window: float = 5.0):
    """Continuous comfort Cc(t): the running RMS of a weighted acceleration [m/s^2].

    ``a_w`` [m/s^2] an already-weighted acceleration (Wd or Wb) sampled at ``fs`` [Hz].
    ``Cc(t_i) = sqrt(mean of a_w² over the n samples ending at sample i)``, n =
    round(window fs) (the 5 s trailing window), defined from the n-th sample on; t is
    the time of the window's last sample, the record's first sample being t = 0.
    Returns ``(t [s], Cc [m/s^2])``.
    """
    fs = check_positive("fs", fs, "Hz")
    a = _signal("a_w", a_w, "m/s^2")
    w = check_positive("window", window, "s")
    nb = _block_samples(fs, w, "window")
    if nb > a.size:
        raise ParameterError(
            f"window = {_fmt(w)} s is longer than the record ({a.size} samples = "
            f"{_fmt(a.size / fs)} s) [s]"
        )
    c = np.concatenate([[0.0], np.cumsum(a * a)])
    ms = (c[nb:] - c[:-nb]) / nb
    t = (np.arange(ms.size) + nb - 1) / fs
    return t, np.sqrt(np.maximum(ms, 0.0))


def comfort_nmv(
    ax_wd,
    ay_wd,
    az_wb,
    fs: float,
    *,
    block: float = 5.0,
    min_blocks: int = 60,
) -> dict[str, Any]:
    """EN 12299 simplified mean comfort ``N_MV = 6 sqrt(ax95² + ay95² + az95²)``.

    ``ax_wd``, ``ay_wd`` [m/s^2] longitudinal and lateral accelerations already weighted
    with Wd, ``az_wb`` [m/s^2] vertical weighted with Wb, at the floor, all sampled at
    ``fs`` [Hz]. The record is cut into consecutive non-overlapping blocks of
    n = round(block fs) samples from the first sample (5 s blocks; leftover samples at
    the end are not used); a95 is the 95th percentile of the blocks' RMS values (linear
    interpolation between the sorted values, NumPy's default).

    The standard evaluates 5 minutes, 60 blocks: a shorter record raises
    :class:`ParameterError` unless ``min_blocks`` is lowered (the result then is not
    the standard's N_MV, only an estimate from fewer blocks).

    Returns ``N_MV``, ``band`` (:func:`comfort_band`), ``a95`` (x, y, z [m/s^2]),
    ``block_rms`` (an array of shape (3, blocks) [m/s^2]), ``n_blocks``, and the
    continuous comfort ``cc_t`` [s], ``cc_x``, ``cc_y``, ``cc_z`` [m/s^2]
    (:func:`continuous_comfort` over ``block`` s).
    """
    fs = check_positive("fs", fs, "Hz")
    ax = _signal("ax_wd", ax_wd, "m/s^2")
    ay = _signal("ay_wd", ay_wd, "m/s^2", n=ax.size)
    az = _signal("az_wb", az_wb, "m/s^2", n=ax.size)
    b = check_positive("block", block, "s")
    if isinstance(min_blocks, bool) or not isinstance(min_blocks, (int, np.integer)):
        raise ParameterError(f"min_blocks must be a whole number of blocks, got {min_blocks!r}")
    if min_blocks < 1:
        raise ParameterError(f"min_blocks must be >= 1 block, got {min_blocks}")
    nb = _block_samples(fs, b)
    n_blocks = ax.size // nb
    if n_blocks < min_blocks:
        raise ParameterError(
            f"the record lasts {_fmt(ax.size / fs)} s ({ax.size} samples at {_fmt(fs)} Hz), "
            f"but N_MV needs min_blocks = {min_blocks} blocks of {_fmt(nb / fs)} s = "
            f"{_fmt(min_blocks * nb / fs)} s (lower min_blocks to accept a shorter record)"
        )
    used = np.stack([ax, ay, az])[:, : n_blocks * nb].reshape(3, n_blocks, nb)
    block_rms = np.sqrt(np.mean(used * used, axis=2))
    a95 = np.percentile(block_rms, 95.0, axis=1)
    n_mv = 6.0 * float(np.sqrt(np.sum(a95 * a95)))
    t, ccx = continuous_comfort(ax, fs, b)
    _, ccy = continuous_comfort(ay, fs, b)
    _, ccz = continuous_comfort(az, fs, b)
    return {
        "N_MV": n_mv,
        "band": comfort_band(n_mv),
        "a95": tuple(float(v) for v in a95),
        "block_rms": block_rms,
        "n_blocks": int(n_blocks),
        "cc_t": t,
        "cc_x": ccx,
        "cc_y": ccy,
        "cc_z": ccz,
    }


def comfort_band(n_mv: float) -> str:
    """EN 12299's words for a mean comfort value: < 1 very comfortable, 1–2
    comfortable, 2–4 medium, 4–5 uncomfortable, >= 5 very uncomfortable."""
    n = check_positive("n_mv", n_mv, "-", allow_zero=True)
    for upper, word in (
        (1, "very comfortable"),
        (2, "comfortable"),
        (4, "medium"),
        (5, "uncomfortable"),
    ):
        if n < upper:
            return word
    return "very uncomfortable"


# -------------------------------------------------------------------------- spectra


def _segment(x: np.ndarray, fs: float, segment: float, overlap: float, window):
    seg = check_positive("segment", segment, "s")
    nper = int(round(seg * fs))
    if nper < 8:
        raise ParameterError(
            f"segment = {_fmt(seg)} s holds {nper} samples at fs = {_fmt(fs)} Hz; it needs "
            "at least 8 [s]"
        )
    if nper > x.size:
        raise ParameterError(
            f"segment = {_fmt(seg)} s ({nper} samples) is longer than the record "
            f"({x.size} samples = {_fmt(x.size / fs)} s) [s]"
        )
    from scipy.signal import get_window

    try:
        get_window(window, nper)
    except (TypeError, ValueError) as e:
        raise ParameterError(f"window must be a SciPy window name, got {window!r}: {e}") from None
    ov = check_finite("overlap", overlap, "-")
    if not 0.0 <= ov < 1.0:
        raise ParameterError(
            f"overlap must be in [0, 1) [-] (a fraction of the segment), got {ov!r}"
        )
    return nper, int(round(ov * nper))


def psd(x, fs: float, *, segment: float = 10.0, overlap: float = 0.5, window: str = "hann"):
    """One-sided Welch power spectral density: ``(f [Hz], P [(unit of x)²/Hz])``.

    ``x`` sampled at ``fs`` [Hz] is cut into segments of ``segment`` s (round(segment
    fs) samples, at least 8, at most the record; resolution 1/segment Hz) overlapping
    by the fraction ``overlap``, each has its mean removed and is tapered with
    ``window``; the densities are averaged. ``∫ P df`` is the mean square of the
    (segment-demeaned) signal.
    """
    from scipy.signal import welch

    fs = check_positive("fs", fs, "Hz")
    a = _signal("x", x, "unit of x")
    nper, nov = _segment(a, fs, segment, overlap, window)
    return welch(
        a, fs=fs, window=window, nperseg=nper, noverlap=nov, detrend="constant", scaling="density"
    )


def spectrogram(x, fs: float, *, segment: float = 2.0, overlap: float = 0.5, window: str = "hann"):
    """Short-time power spectral density: ``(f [Hz], t [s], S [(unit of x)²/Hz])``.

    Segments as :func:`psd` (``segment`` s, ``overlap`` fraction), each demeaned and
    tapered; ``S[:, j]`` is the one-sided density of segment j, ``t[j]`` its centre
    (the record's first sample at t = 0).
    """
    from scipy.signal import spectrogram as _spectrogram

    fs = check_positive("fs", fs, "Hz")
    a = _signal("x", x, "unit of x")
    nper, nov = _segment(a, fs, segment, overlap, window)
    return _spectrogram(
        a,
        fs=fs,
        window=window,
        nperseg=nper,
        noverlap=nov,
        detrend="constant",
        scaling="density",
        mode="psd",
    )


def dominant_frequency(x, fs: float, fmin: float, fmax: float, *, segment: float = 10.0) -> float:
    """Frequency [Hz] of the largest :func:`psd` value of ``x`` in ``[fmin, fmax]`` Hz,
    e.g. the hunting frequency f0 of a wheelset's guiding force (resolution
    1/``segment`` Hz)."""
    lo = check_positive("fmin", fmin, "Hz", allow_zero=True)
    hi = check_positive("fmax", fmax, "Hz")
    if hi <= lo:
        raise ParameterError(f"fmax must be above fmin = {_fmt(lo)} Hz [Hz], got {_fmt(hi)} Hz")
    f, p = psd(x, fs, segment=segment)
    sel = (f >= lo) & (f <= hi)
    if not np.any(sel):
        raise ParameterError(
            f"no PSD line between fmin = {_fmt(lo)} Hz and fmax = {_fmt(hi)} Hz [Hz] "
            f"(resolution {_fmt(f[1] - f[0])} Hz, up to {_fmt(f[-1])} Hz)"
        )
    return float(f[sel][int(np.argmax(p[sel]))])
