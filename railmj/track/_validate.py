"""Value and key checks shared by the track kinds (messages name field, value, unit)."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from railmj.core.errors import ParameterError, TrackError, check_finite, check_positive


def check_keys(
    kind: str,
    config: Mapping[str, Any],
    *,
    allowed: Iterable[str],
    required: Iterable[str] = (),
) -> None:
    """Raise :class:`TrackError` for a key of ``config`` not allowed or missing."""
    allowed = list(allowed)
    for key in config:
        if key not in allowed:
            raise TrackError(
                f"unknown key {key!r} for track kind {kind!r}; allowed keys: {', '.join(allowed)}"
            )
    for key in required:
        if key not in config:
            raise TrackError(f"track kind {kind!r} requires key {key!r}")


def check_int(name: str, value: Any, *, minimum: int) -> int:
    """Return ``value`` as int if it is an integer >= ``minimum``, else raise."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ParameterError(f"{name} must be an integer >= {minimum}, got {value!r}")
    if value < minimum:
        raise ParameterError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def check_number(name: str, value: Any, unit: str) -> float:
    """Return a finite float, rejecting bools and strings (which ``float`` would take)."""
    if isinstance(value, (bool, str, bytes)):
        raise ParameterError(f"{name} must be a number [{unit}], got {value!r}")
    return check_finite(name, value, unit)


def check_positive_number(name: str, value: Any, unit: str, *, allow_zero: bool = False) -> float:
    """Like :func:`railmj.core.errors.check_positive`, also rejecting bools and strings."""
    check_number(name, value, unit)
    return check_positive(name, value, unit, allow_zero=allow_zero)
