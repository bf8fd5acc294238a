"""One validation layer for the tables of configs, vehicle files and job files.

A schema is a nested mapping of field names to field types (:class:`Num`,
:class:`Choice`, :class:`Text`, :class:`Flag`, :class:`NumList`) or to sub-schemas.
:func:`validate` checks a table against it once, at the boundary: every field for
type, unit, range and finiteness (booleans are not numbers), unknown keys refused with
the known ones listed, defaults filled in. Messages name the field, the value received,
what was expected and the unit.

The functions at the end check single values and key sets the same way where there is
no schema table: the arguments of public constructors and functions (a track built in
Python, a creep law, a contact look-up; arrays checked element-wise) and the key sets
of tables whose keys are listed by their consumer (:func:`check_keys`,
:func:`check_kind_keys`).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from railmj.core.constants import MU_MAX
from railmj.core.errors import ConfigError, ParameterError, TrackError

__all__ = [
    "ANY",
    "REQUIRED",
    "Choice",
    "Flag",
    "Int",
    "Names",
    "Num",
    "NumList",
    "Table",
    "Text",
    "check_finite_array",
    "check_in_range",
    "check_int",
    "check_keys",
    "check_kind_keys",
    "check_mu",
    "check_finite",
    "check_nu",
    "check_positive_array",
    "check_positive",
    "did_you_mean",
    "cli_type",
    "is_number",
    "positive",
    "shown",
    "scalar_out",
    "validate",
]


class _Required:
    def __repr__(self) -> str:
        return "REQUIRED"


REQUIRED = _Required()
"""Marker default: the field must be given."""


def is_number(v: Any) -> bool:
    """An int or a float, not a bool (NaN and inf included: see :class:`Num`)."""
    return isinstance(v, int | float) and not isinstance(v, bool)


#: the longest value a message echoes [characters]
SHOWN = 80


def shown(value: Any) -> str:
    """``repr(value)`` for a message, cut to :data:`SHOWN` characters (a list of a
    million numbers is named by its start and its size, not echoed whole)."""
    text = repr(value)
    if len(text) <= SHOWN:
        return text
    size = f"{len(value)} items, " if hasattr(value, "__len__") else ""
    return f"{text[: SHOWN - 20]}... ({size}{len(text)} characters)"


def did_you_mean(name: Any, known: Iterable[Any]) -> str:
    """``" (did you mean 'x'?)"`` for the known name closest to a mistyped ``name`` (by
    :func:`difflib.get_close_matches`), or ``""`` when none is close."""
    import difflib

    if not isinstance(name, str):
        return ""
    close = difflib.get_close_matches(name, [str(k) for k in known], n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


@dataclass(frozen=True)
class Num:
    """A finite real number with a unit and optional bounds.

    ``lo``/``hi`` are inclusive unless ``lo_open``/``hi_open``; ``inf_ok`` lets the
    value be ``+inf`` (a rigid spring, say); ``auto`` also accepts the string
    ``"auto"`` (a value railmj chooses).
    """

    unit: str
    default: Any = REQUIRED
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    inf_ok: bool = False
    auto: bool = False
    doc: str = ""

    def check(self, where: str, v: Any) -> float | str:
        if self.auto and v == "auto":
            return "auto"
        if not is_number(v):
            also = ' or "auto"' if self.auto else ""
            raise ConfigError(f"{where} must be a number [{self.unit}]{also}, got {shown(v)}")
        try:
            x = float(v)
        except OverflowError:  # an integer of hundreds of digits
            raise ParameterError(
                f"{where} must be finite [{self.unit}], got an integer of {len(str(v))} digits"
            ) from None
        if math.isnan(x) or (math.isinf(x) and not (self.inf_ok and x > 0)):
            raise ParameterError(f"{where} must be finite [{self.unit}], got {shown(v)}")
        bad = (self.lo is not None and (x < self.lo or (self.lo_open and x == self.lo))) or (
            self.hi is not None and (x > self.hi or (self.hi_open and x == self.hi))
        )
        if bad:
            if self.hi is None:
                want = f"{'>' if self.lo_open else '>='} {self.lo:g}"
            elif self.lo is None:
                want = f"{'<' if self.hi_open else '<='} {self.hi:g}"
            else:
                br = "(" if self.lo_open else "["
                want = f"in {br}{self.lo:g}, {self.hi:g}{')' if self.hi_open else ']'}"
            raise ParameterError(
                f"{where} must be {want} [{self.unit}], got {shown(v)} {self.unit}"
            )
        return x


def positive(unit: str, **kw: Any) -> Num:
    """A :class:`Num` that must be > 0 (a mass, a length, a stiffness)."""
    return Num(unit, lo=0.0, lo_open=True, **kw)


@dataclass(frozen=True)
class Int:
    """An integer (a count, a seed) with optional inclusive bounds; ``2.0`` is taken,
    ``2.5``, ``true`` and ``"2"`` are not."""

    default: Any = REQUIRED
    lo: int | None = None
    hi: int | None = None
    unit: str = "-"
    doc: str = ""

    def check(self, where: str, v: Any) -> int:
        if isinstance(v, float) and math.isfinite(v) and v == int(v):
            v = int(v)
        if not isinstance(v, int) or isinstance(v, bool):
            raise ConfigError(f"{where} must be an integer [{self.unit}], got {shown(v)}")
        if (self.lo is not None and v < self.lo) or (self.hi is not None and v > self.hi):
            if self.hi is None:
                want = f">= {self.lo}"
            elif self.lo is None:
                want = f"<= {self.hi}"
            else:
                want = f"in [{self.lo}, {self.hi}]"
            raise ParameterError(f"{where} must be an integer {want} [{self.unit}], got {shown(v)}")
        return v


@dataclass(frozen=True)
class NumList:
    """A list of numbers (each checked by ``item``), of length ``length`` if given."""

    item: Num
    default: Any = REQUIRED
    length: int | None = None
    min_length: int = 0
    max_length: int | None = None
    doc: str = ""

    def check(self, where: str, v: Any) -> list[float]:
        if not isinstance(v, list | tuple):
            raise ConfigError(
                f"{where} must be a list of numbers [{self.item.unit}], got {shown(v)}"
            )
        if self.length is not None and len(v) != self.length:
            raise ConfigError(
                f"{where} must have {self.length} values [{self.item.unit}], got {shown(list(v))}"
            )
        if len(v) < self.min_length:
            raise ConfigError(
                f"{where} needs at least {self.min_length} values [{self.item.unit}], "
                f"got {shown(list(v))}"
            )
        if self.max_length is not None and len(v) > self.max_length:
            raise ConfigError(
                f"{where} may have at most {self.max_length} values [{self.item.unit}], "
                f"got {len(v)}"
            )
        return [self.item.check(f"{where}[{i}]", x) for i, x in enumerate(v)]


@dataclass(frozen=True)
class Choice:
    """One of a fixed set of strings."""

    options: tuple[str, ...]
    default: Any = REQUIRED
    doc: str = ""

    def check(self, where: str, v: Any) -> str:
        if not isinstance(v, str) or v not in self.options:
            raise ConfigError(
                f"{where} must be one of {list(self.options)}, got {shown(v)}"
                + did_you_mean(v, self.options)
            )
        return v


@dataclass(frozen=True)
class Text:
    """Any string (a name, a path)."""

    default: Any = REQUIRED
    doc: str = ""

    def check(self, where: str, v: Any) -> str:
        if not isinstance(v, str):
            raise ConfigError(f"{where} must be a string, got {shown(v)}")
        return v


@dataclass(frozen=True)
class Names:
    """A list of strings (names of points, channels, ...)."""

    default: Any = REQUIRED
    doc: str = ""

    def check(self, where: str, v: Any) -> list[str]:
        if not isinstance(v, list | tuple) or not all(isinstance(x, str) for x in v):
            raise ConfigError(f"{where} must be a list of names, got {shown(v)}")
        return list(v)


@dataclass(frozen=True)
class Flag:
    """``true`` or ``false`` (not 0/1)."""

    default: Any = REQUIRED
    doc: str = ""

    def check(self, where: str, v: Any) -> bool:
        if not isinstance(v, bool):
            raise ConfigError(f"{where} must be true or false, got {shown(v)}")
        return v


@dataclass(frozen=True)
class Table:
    """A sub-table whose keys are free (checked by the consumer), e.g. a network."""

    default: Any = REQUIRED
    doc: str = ""

    def check(self, where: str, v: Any) -> dict:
        if not isinstance(v, Mapping):
            raise ConfigError(f"{where} must be a table, got {shown(v)}")
        return dict(v)


def cli_type(spec: Num | Int, option: str):
    """An argparse ``type=`` for a command-line number checked by ``spec`` (the same
    check as the config field): ``--duration nan`` is refused with the option, the
    value and the unit, as argparse's exit 2."""
    import argparse

    def parse(text: str):
        try:
            v: Any = float(text) if isinstance(spec, Num) else int(text)
        except ValueError:
            kind = "a number" if isinstance(spec, Num) else "an integer"
            raise argparse.ArgumentTypeError(
                f"must be {kind} [{spec.unit}], got {text!r}"
            ) from None
        try:
            return spec.check(option, v)
        except (ConfigError, ParameterError) as exc:
            raise argparse.ArgumentTypeError(str(exc).removeprefix(option + " ")) from None

    parse.__name__ = option.lstrip("-")
    return parse


def validate(data: Any, schema: Mapping[str, Any], where: str = "") -> dict:
    """Check ``data`` against ``schema`` and return it with defaults filled in.

    Raises :class:`~railmj.core.errors.ConfigError` for a wrong type or an unknown or
    missing key, :class:`~railmj.core.errors.ParameterError` for a value out of range.
    """
    label = where.rstrip(".") or "the top level"
    if not isinstance(data, Mapping):
        raise ConfigError(f"{label} must be a table, got {shown(data)}")
    unknown = [k for k in data if k not in schema]
    if unknown:
        raise ConfigError(
            f"unknown key {where + str(unknown[0])!r}{did_you_mean(unknown[0], schema)}; "
            f"known keys of {label}: {sorted(schema)}"
        )
    out: dict[str, Any] = {}
    for key, spec in schema.items():
        name = f"{where}{key}"
        if isinstance(spec, Mapping):
            out[key] = validate(data.get(key, {}), spec, name + ".")
            continue
        if key not in data:
            if spec.default is REQUIRED:
                unit = getattr(spec, "unit", None) or getattr(
                    getattr(spec, "item", None), "unit", None
                )
                raise ConfigError(f"{name}{f' [{unit}]' if unit else ''} is missing")
            if spec.default is not None:
                # a list or table default is copied: the schema's own object is never
                # handed out (a caller that changed it would change every later default)
                d = spec.default
                out[key] = copy.deepcopy(d) if isinstance(d, list | dict) else d
            continue
        out[key] = spec.check(name, data[key])
    return out


# -- key sets whose keys the consumer lists ---------------------------------------------


class _Any(dict):
    """Marker: any key is allowed below this point (checked by the consumer)."""


ANY = _Any()


def check_keys(config: Mapping, allowed: Mapping, where: str = "") -> None:
    """Raise ConfigError for any key of ``config`` not in ``allowed`` (recursively)."""
    if not isinstance(config, Mapping):
        raise ConfigError(
            f"{where.rstrip('.') or 'the top level'} must be a table, got {shown(config)}"
        )
    for k, v in config.items():
        if k not in allowed:
            raise ConfigError(
                f"unknown config key {where + k!r}{did_you_mean(k, allowed)}; known keys"
                f"{' of ' + where.rstrip('.') if where else ''}: {sorted(allowed)}"
            )
        sub = allowed[k]
        if isinstance(v, Mapping) and isinstance(sub, Mapping) and sub is not ANY:
            check_keys(v, sub, f"{where}{k}.")


def check_kind_keys(
    kind: str,
    config: Mapping[str, Any],
    *,
    allowed: Iterable[str],
    required: Iterable[str] = (),
) -> None:
    """Raise :class:`TrackError` for a key of a track kind's ``config`` not allowed or
    missing."""
    allowed = list(allowed)
    for key in config:
        if key not in allowed:
            raise TrackError(
                f"unknown key {key!r} for track kind {kind!r}{did_you_mean(key, allowed)}; "
                f"allowed keys: {', '.join(allowed)}"
            )
    for key in required:
        if key not in config:
            raise TrackError(f"track kind {kind!r} requires key {key!r}")


# -- single values: arguments of constructors and functions -----------------------------


def _scalar(value: Any) -> Any:
    """A NumPy scalar or 0-d array as the Python number :class:`Num` and :class:`Int`
    check (anything else unchanged: a string or a bool is refused there)."""
    if getattr(value, "ndim", None) == 0 and hasattr(value, "item"):
        return value.item()
    return value


def _checked(spec: Num | Int, name: str, value: Any):
    # a single value is a value of the one validation layer, with ParameterError for a
    # function's argument (a config's wrong type is a ConfigError, its wrong value a
    # ParameterError already)
    try:
        return spec.check(name, _scalar(value))
    except ConfigError as exc:
        raise ParameterError(str(exc)) from None


def check_int(name: str, value: Any, *, minimum: int) -> int:
    """``value`` (an integer, NumPy's too) as int if it is >= ``minimum``, else raise."""
    return _checked(Int(lo=minimum), name, value)


def check_finite(name: str, value: Any, unit: str) -> float:
    """``value`` as a finite float (NumPy scalars too; bools and strings are refused)."""
    return _checked(Num(unit), name, value)


def check_positive(name: str, value: Any, unit: str, *, allow_zero: bool = False) -> float:
    """``value`` as a finite float > 0 (or >= 0), else raise."""
    return _checked(Num(unit, lo=0.0, lo_open=not allow_zero), name, value)


def check_positive_array(name: str, value: Any, unit: str, *, allow_zero: bool = False):
    """``check_positive`` that also accepts arrays (checked element-wise)."""
    import numpy as np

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


def check_finite_array(name: str, value: Any, unit: str):
    """``check_finite`` that also accepts arrays."""
    import numpy as np

    if np.ndim(value) == 0:
        return check_finite(name, value, unit)
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be finite [{unit}], got {value!r}")
    return arr


def check_in_range(name: str, value: Any, unit: str, low: float, high: float, *, open_low=True):
    """Scalar ``value`` in ``(low, high]`` (or ``[low, high]``), else ParameterError."""
    return _checked(Num(unit, lo=low, hi=high, lo_open=open_low), name, value)


def check_mu(value: Any, name: str = "mu") -> float:
    """A friction coefficient in ``(0, MU_MAX]`` [-]."""
    return check_in_range(name, value, "-", 0.0, MU_MAX)


def check_nu(value: Any) -> float:
    """A Poisson's ratio in ``[0, 0.5)`` [-]."""
    return _checked(Num("-", lo=0.0, hi=0.5, hi_open=True), "nu", value)


def scalar_out(x):
    """The result of an array check back as the caller gave it: a 0-d array becomes a
    numpy scalar; other arrays are returned unchanged."""
    import numpy as np

    return x[()] if isinstance(x, np.ndarray) else x
