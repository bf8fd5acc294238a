"""Checking of the signals, positions and sampling rates the acceptance checks take."""

from __future__ import annotations

from typing import Any

import numpy as np

from railmj.core.errors import ParameterError
from railmj.core.schema import check_positive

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
