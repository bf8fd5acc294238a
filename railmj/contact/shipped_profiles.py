"""The shipped profiles: the Manchester contact benchmark's S1002 wheel and UIC60 rail
(1:40), and a profile named by a shipped name or a file (:func:`load_profile`).
"""

from __future__ import annotations

from pathlib import Path

from railmj.contact.profile_files import _DATA_DIR, SHIPPED_PROFILES, read_profile, shipped_digests
from railmj.contact.profiles import Profile
from railmj.core.errors import ConfigError, DataFileNotFoundError, ParameterError
from railmj.core.schema import did_you_mean

__all__ = [
    "SHIPPED_PROFILES",
    "is_shipped_name",
    "load_profile",
    "shipped_digests",
    "shipped_profile",
]

_ALIASES = {"60E1": "UIC60", "UIC60E1": "UIC60"}


def _shipped_key(name: str) -> str:
    """A shipped profile's name normalised: upper case, no blanks or dashes, aliases
    resolved (it may name no shipped profile)."""
    key = name.strip().upper().replace("-", "").replace(" ", "")
    return _ALIASES.get(key, key)


_SHIPPED_CACHE: dict[str, Profile] = {}


def shipped_profile(name: str) -> Profile:
    """One of the shipped profiles: ``"S1002"`` (wheel) or ``"UIC60"`` (rail, 1:40).

    Parameters
    ----------
    name : str
        ``"S1002"`` or ``"UIC60"`` (case-insensitive; ``"60E1"`` is accepted for UIC60).

    Returns
    -------
    Profile
        The Manchester contact benchmark profile (v3). The UIC60 rail is already
        inclined 1:40 (``inclination = 0.025``).

    Raises
    ------
    ParameterError
        Unknown name.
    DataFileNotFoundError
        The data file is missing from the installation.

    Examples
    --------
    >>> r = shipped_profile("UIC60")
    >>> r.kind, r.inclination
    ('rail', 0.025)
    """
    key = _shipped_key(str(name))
    if key not in SHIPPED_PROFILES:
        raise ParameterError(
            f"shipped profile must be one of {sorted(SHIPPED_PROFILES)}, got {name!r}"
        )
    if key not in _SHIPPED_CACHE:
        fname, kind, incl = SHIPPED_PROFILES[key]
        path = _DATA_DIR / fname
        if not path.is_file():
            raise DataFileNotFoundError(
                f"shipped profile {key!r}: data file {str(path)!r} is missing from the "
                f"installation (package data railmj/contact/data)"
            )
        _SHIPPED_CACHE[key] = read_profile(path, kind, inclination=incl, name=key)
    return _SHIPPED_CACHE[key]


def is_shipped_name(spec) -> bool:
    """Whether ``spec`` names a shipped profile (rather than a file)."""
    if not isinstance(spec, str):
        return False
    return _shipped_key(spec) in SHIPPED_PROFILES


def load_profile(spec: str, kind: str, base_dir=None, field: str = "profile") -> Profile:
    """A profile given by a shipped name (``"S1002"``, ``"UIC60"``) or a file path
    (relative paths from ``base_dir``), checked to be of ``kind`` (``"wheel"`` or
    ``"rail"``); ``field`` names the config key in errors."""
    if not isinstance(spec, str) or not spec.strip():
        raise ConfigError(f"{field} must be a shipped profile name or a file path, got {spec!r}")
    if is_shipped_name(spec):
        prof = shipped_profile(spec)
    else:
        path = Path(spec)
        if not path.is_absolute() and base_dir is not None:
            path = Path(base_dir) / path
        if not path.exists():
            raise DataFileNotFoundError(
                f"{field} = {spec!r}: no such file ({str(path)!r}) and not a shipped profile "
                f"(shipped: {sorted(SHIPPED_PROFILES)}){did_you_mean(spec, SHIPPED_PROFILES)}"
            )
        prof = read_profile(path, kind)
    if prof.kind != kind:
        raise ConfigError(f"{field} = {spec!r} is a {prof.kind} profile, not a {kind} profile")
    return prof
