"""Boundary checks of the contact package (constructors and table look-ups only, never
the per-stage hot path). Messages name the field, the value and the unit."""

from __future__ import annotations

from typing import Any

import numpy as np

from railmj.core.constants import MU_MAX
from railmj.core.errors import ParameterError, check_finite, check_positive

# Below this normal load [N] a wheel is treated as unloaded (lifted): saturating laws
# then return ~0 instead of dividing by zero.
TINY_LOAD = 1e-12
# Guards divisions by a creepage magnitude that may be exactly zero.
TINY = 1e-300


def _positive(name: str, value: Any, unit: str, *, allow_zero: bool = False):
    """``check_positive`` that also accepts arrays (checked element-wise)."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number [{unit}], got {value!r}") from None
    if arr.ndim == 0:
        return check_positive(name, value, unit, allow_zero=allow_zero)
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be finite [{unit}], got {value!r}")
    bad = arr < 0 if allow_zero else arr <= 0
    if np.any(bad):
        bound = ">= 0" if allow_zero else "> 0"
        first = arr[bad].flat[0]
        raise ParameterError(
            f"{name} must be {bound} [{unit}] everywhere, got {first!r} {unit} in {value!r}"
        )
    return arr


def _finite(name: str, value: Any, unit: str):
    """``check_finite`` that also accepts arrays."""
    if np.ndim(value) == 0:
        return check_finite(name, value, unit)
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be finite [{unit}], got {value!r}")
    return arr


def _in_range(name: str, value: Any, unit: str, low: float, high: float, *, open_low=True):
    """Scalar ``value`` in ``(low, high]`` (or ``[low, high]``), else ParameterError."""
    v = check_finite(name, value, unit)
    lo_ok = v > low if open_low else v >= low
    if not (lo_ok and v <= high):
        bracket = "(" if open_low else "["
        raise ParameterError(
            f"{name} must be in {bracket}{low}, {high}] [{unit}], got {value!r} {unit}"
        )
    return v


def _check_mu(value: Any, name: str = "mu") -> float:
    return _in_range(name, value, "-", 0.0, MU_MAX)


def _check_nu(value: Any) -> float:
    v = check_finite("nu", value, "-")
    if not 0.0 <= v < 0.5:
        raise ParameterError(f"nu must be in [0, 0.5) [-], got {value!r}")
    return v


def _scalar_out(x: np.ndarray):
    """0-d arrays become numpy scalars; other arrays are returned unchanged."""
    return x[()] if isinstance(x, np.ndarray) else x
