"""One validation layer for the tables of configs, vehicle files and job files.

A schema is a nested mapping of field names to field types (:class:`Num`,
:class:`Choice`, :class:`Text`, :class:`Flag`, :class:`NumList`) or to sub-schemas.
:func:`validate` checks a table against it once, at the boundary: every field for
type, unit, range and finiteness (booleans are not numbers), unknown keys refused with
the known ones listed, defaults filled in. Messages name the field, the value received,
what was expected and the unit.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from railmj.core.errors import ConfigError, ParameterError

__all__ = [
    "REQUIRED",
    "Choice",
    "Flag",
    "Int",
    "Names",
    "Num",
    "NumList",
    "Table",
    "Text",
    "cli_type",
    "is_number",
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
            raise ConfigError(f"{where} must be a number [{self.unit}]{also}, got {v!r}")
        x = float(v)
        if math.isnan(x) or (math.isinf(x) and not (self.inf_ok and x > 0)):
            raise ParameterError(f"{where} must be finite [{self.unit}], got {v!r}")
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
            raise ParameterError(f"{where} must be {want} [{self.unit}], got {v!r} {self.unit}")
        return x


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
            raise ConfigError(f"{where} must be an integer [{self.unit}], got {v!r}")
        if (self.lo is not None and v < self.lo) or (self.hi is not None and v > self.hi):
            if self.hi is None:
                want = f">= {self.lo}"
            elif self.lo is None:
                want = f"<= {self.hi}"
            else:
                want = f"in [{self.lo}, {self.hi}]"
            raise ParameterError(f"{where} must be an integer {want} [{self.unit}], got {v!r}")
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
            raise ConfigError(f"{where} must be a list of numbers [{self.item.unit}], got {v!r}")
        if self.length is not None and len(v) != self.length:
            raise ConfigError(
                f"{where} must have {self.length} values [{self.item.unit}], got {list(v)!r}"
            )
        if len(v) < self.min_length:
            raise ConfigError(
                f"{where} needs at least {self.min_length} values [{self.item.unit}], "
                f"got {list(v)!r}"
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
            raise ConfigError(f"{where} must be one of {list(self.options)}, got {v!r}")
        return v


@dataclass(frozen=True)
class Text:
    """Any string (a name, a path)."""

    default: Any = REQUIRED
    doc: str = ""

    def check(self, where: str, v: Any) -> str:
        if not isinstance(v, str):
            raise ConfigError(f"{where} must be a string, got {v!r}")
        return v


@dataclass(frozen=True)
class Names:
    """A list of strings (names of points, channels, ...)."""

    default: Any = REQUIRED
    doc: str = ""

    def check(self, where: str, v: Any) -> list[str]:
        if not isinstance(v, list | tuple) or not all(isinstance(x, str) for x in v):
            raise ConfigError(f"{where} must be a list of names, got {v!r}")
        return list(v)


@dataclass(frozen=True)
class Flag:
    """``true`` or ``false`` (not 0/1)."""

    default: Any = REQUIRED
    doc: str = ""

    def check(self, where: str, v: Any) -> bool:
        if not isinstance(v, bool):
            raise ConfigError(f"{where} must be true or false, got {v!r}")
        return v


@dataclass(frozen=True)
class Table:
    """A sub-table whose keys are free (checked by the consumer), e.g. a network."""

    default: Any = REQUIRED
    doc: str = ""

    def check(self, where: str, v: Any) -> dict:
        if not isinstance(v, Mapping):
            raise ConfigError(f"{where} must be a table, got {v!r}")
        return dict(v)


Field = Num | Int | NumList | Choice | Text | Names | Flag | Table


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
        raise ConfigError(f"{label} must be a table, got {data!r}")
    unknown = [k for k in data if k not in schema]
    if unknown:
        raise ConfigError(
            f"unknown key {where + str(unknown[0])!r}; known keys of {label}: {sorted(schema)}"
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
                out[key] = spec.default
            continue
        out[key] = spec.check(name, data[key])
    return out
