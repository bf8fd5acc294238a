"""Spectra: Welch PSD, spectrogram and the dominant frequency of a signal."""

from __future__ import annotations

import numpy as np

from railmj.assess.acceptance._inputs import _fmt, _signal
from railmj.core.errors import ParameterError
from railmj.core.schema import check_finite, check_positive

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
