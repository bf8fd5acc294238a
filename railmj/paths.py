"""Where railmj's shipped data lives (works for editable and wheel installs)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from railmj.errors import DataFileNotFoundError

__all__ = ["mjcf_path"]


def mjcf_path(*parts: str) -> Path:
    """Path of a shipped file under ``mjcf/``, e.g. ``mjcf_path("two_axle", "vehicle.xml")``."""
    root = Path(str(resources.files("railmj.mjcf")))
    p = root.joinpath(*parts)
    if not p.exists():
        raise DataFileNotFoundError(f"shipped model file {'/'.join(parts)!r} not found at {p}")
    return p
