"""railmj: railway vehicles with inerter-based passive suspensions on MuJoCo.

Public names are imported lazily (on first use), so ``import railmj`` and the command
line start fast: a command imports what it needs when it needs it (rerun only when
recording, SciPy's integrators only where they are used).
"""

from __future__ import annotations

import importlib
from typing import Any

from railmj import _moved
from railmj.core.errors import (
    ConfigError,
    DataFileNotFoundError,
    ModelError,
    NetworkError,
    ParameterError,
    RailmjError,
    SimulationError,
    TrackError,
)

#: the one source of the version: pyproject.toml reads it (``dynamic = ["version"]``)
__version__ = "0.2.0"

_moved.install()

_LAZY = {
    "LAYOUTS": "railmj.networks.layouts",
    "collapsed_layout": "railmj.networks.layouts",
    "layout": "railmj.networks.layouts",
    "layout_names": "railmj.networks.layouts",
    "critical_speed": "railmj.analysis.linear",
    "linearise": "railmj.analysis.linear",
    "frequency_run": "railmj.analysis.frequency",
    "Network": "railmj.networks.network",
    "damper": "railmj.networks.network",
    "inerter": "railmj.networks.network",
    "parallel": "railmj.networks.network",
    "series": "railmj.networks.network",
    "spring": "railmj.networks.network",
    "InerterCoupling": "railmj.networks.realise",
    "add_network": "railmj.networks.realise",
    "record_run": "railmj.io.run_recording",
    "RunResult": "railmj.run.simulate",
    "simulate": "railmj.run.simulate",
    "RunConfig": "railmj.sim.runconfig",
    "resolve_config": "railmj.sim.runconfig",
    "Track": "railmj.track",
    "make_track": "railmj.track",
    "register_track_kind": "railmj.track",
    "Vehicle": "railmj.vehicles",
    "build_vehicle": "railmj.vehicles",
    "load_vehicle_params": "railmj.vehicles",
}

__all__ = [
    "ConfigError",
    "DataFileNotFoundError",
    "ModelError",
    "NetworkError",
    "ParameterError",
    "RailmjError",
    "SimulationError",
    "TrackError",
    "__version__",
    *sorted(_LAZY),
]


def __getattr__(name: str) -> Any:
    mod = _LAZY.get(name)
    if mod is None:
        raise AttributeError(f"module 'railmj' has no attribute {name!r}")
    value = getattr(importlib.import_module(mod), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
