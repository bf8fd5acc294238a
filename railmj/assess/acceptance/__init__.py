"""Acceptance checks on simulated time histories: the signal processing behind them.

A vehicle is accepted for running when its wheel-rail forces, its running stability and
its ride stay inside limits set by the industry's acceptance practice (EN 14363 for
running behaviour, EN 12299 for ride comfort). This package turns time histories
sampled by a simulation into those assessment quantities and compares them with the
limits. It is pure NumPy/SciPy; the signals may come from any source.

The topics are modules of this package (:mod:`.filters`, :mod:`.windows`,
:mod:`.limits`, :mod:`.stability`, :mod:`.peaks`, :mod:`.comfort`, :mod:`.spectra`);
every public name is importable from here.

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
(percentiles over sections, regression against track quality) is outside this package.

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

from railmj.assess.acceptance.comfort import comfort_band, comfort_nmv, continuous_comfort
from railmj.assess.acceptance.filters import bandpass, lowpass
from railmj.assess.acceptance.limits import (
    bogie_acceleration_limit,
    nadal_limit,
    track_shift_force_check,
    track_shift_limit,
    yq_check,
)
from railmj.assess.acceptance.peaks import (
    G,
    peak_counting,
    peak_distribution,
    validate_acceptance_line,
)
from railmj.assess.acceptance.spectra import dominant_frequency, psd, spectrogram
from railmj.assess.acceptance.stability import bogie_acceleration_rms, stability_check
from railmj.assess.acceptance.windows import sliding_mean, sliding_rms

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
