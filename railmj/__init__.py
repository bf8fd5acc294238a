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
from railmj.network import Network, damper, inerter, parallel, series, spring
from railmj.realise import InerterCoupling, add_network

__version__ = "0.1.0"

__all__ = [
    "LAYOUTS",
    "ConfigError",
    "DataFileNotFoundError",
    "InerterCoupling",
    "ModelError",
    "Network",
    "NetworkError",
    "ParameterError",
    "RailmjError",
    "SimulationError",
    "TrackError",
    "__version__",
    "add_network",
    "collapsed_layout",
    "damper",
    "inerter",
    "layout",
    "layout_names",
    "parallel",
    "series",
    "spring",
]
