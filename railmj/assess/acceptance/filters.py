"""Zero-phase Butterworth filters: the low-pass and band-pass of the acceptance checks
(see the "Filters" section of :mod:`railmj.assess.acceptance`)."""

from __future__ import annotations

import math

import numpy as np

from railmj.assess.acceptance._inputs import _fmt, _signal
from railmj.core.errors import ParameterError
from railmj.core.schema import check_positive

#: order of the Butterworth low-pass (and of the band-pass's low-pass prototype)
_ORDER = 4
#: Ω/Ωc of one pass at which the two-pass (zero-phase) response is 1/sqrt(2):
#: 1/(1 + r^(2N)) = 1/sqrt(2)  =>  r = (sqrt(2) - 1)^(1/(2N))
_R3DB = (math.sqrt(2.0) - 1.0) ** (1.0 / (2 * _ORDER))
#: filter start-up: pad each end with this many slowest time constants
_SETTLE_TAUS = 8.0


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
