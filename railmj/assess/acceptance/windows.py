"""Sliding means and RMS over distance (see the "Sliding windows" section of
:mod:`railmj.assess.acceptance`)."""

from __future__ import annotations

import math

import numpy as np

from railmj.assess.acceptance._inputs import _positions, _signal, _window
from railmj.core.schema import check_positive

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
