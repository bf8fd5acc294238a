"""Exceptions raised by railmj.

Every error names the field, the value received, what was expected and the unit, so a
user can fix a config without reading the source. All of them derive from
:class:`RailmjError`, and each also subclasses the matching built-in type so ordinary
``except ValueError`` code keeps working.
"""

from __future__ import annotations


class RailmjError(Exception):
    """Base class of every error raised deliberately by railmj."""


class ParameterError(RailmjError, ValueError):
    """A numeric parameter is out of range, non-finite or of the wrong shape."""


class ConfigError(RailmjError, ValueError):
    """A configuration or job file is malformed (unknown key, wrong type, ...)."""


class NetworkError(RailmjError, ValueError):
    """A suspension network is ill-formed (unknown element, singular node, ...)."""


class ModelError(RailmjError, ValueError):
    """A MuJoCo model cannot be built or does not contain what was asked for."""


class TrackError(RailmjError, ValueError):
    """A track definition or measured track file is invalid."""


class DataFileNotFoundError(RailmjError, FileNotFoundError):
    """A file named in a config or on the command line does not exist."""


class SimulationError(RailmjError, RuntimeError):
    """A simulation diverged or became non-finite."""


def check_finite(name: str, value: float, unit: str) -> float:
    """Return ``float(value)`` or raise :class:`ParameterError` if it is not finite."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number [{unit}], got {value!r}") from None
    if v != v or v in (float("inf"), float("-inf")):
        raise ParameterError(f"{name} must be finite [{unit}], got {value!r}")
    return v


def check_positive(name: str, value: float, unit: str, *, allow_zero: bool = False) -> float:
    """Return ``float(value)`` if it is finite and > 0 (or >= 0), else raise."""
    v = check_finite(name, value, unit)
    if v < 0 or (v == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise ParameterError(f"{name} must be {bound} [{unit}], got {value!r} {unit}")
    return v
