"""railmj: railway vehicles with inerter-based passive suspensions on MuJoCo."""

from railmj.errors import (
    ConfigError,
    DataFileNotFoundError,
    ModelError,
    NetworkError,
    ParameterError,
    RailmjError,
    SimulationError,
    TrackError,
)
from railmj.layouts import LAYOUTS, collapsed_layout, layout, layout_names
from railmj.linear import critical_speed, frequency_run, linearise
from railmj.network import Network, damper, inerter, parallel, series, spring
from railmj.realise import InerterCoupling, add_network
from railmj.runrecord import record_run
from railmj.simulate import RunResult, simulate
from railmj.track import Track, make_track, register_track_kind

__version__ = "0.1.0"

__all__ = [
    "LAYOUTS",
    "ConfigError",
    "DataFileNotFoundError",
    "InerterCoupling",
    "ModelError",
    "Network",
    "NetworkError",
    "RunResult",
    "Track",
    "ParameterError",
    "RailmjError",
    "SimulationError",
    "TrackError",
    "__version__",
    "add_network",
    "collapsed_layout",
    "critical_speed",
    "damper",
    "frequency_run",
    "inerter",
    "layout",
    "layout_names",
    "linearise",
    "make_track",
    "parallel",
    "record_run",
    "register_track_kind",
    "series",
    "simulate",
    "spring",
]
