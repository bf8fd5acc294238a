"""Import paths of railmj 0.2 that moved in the layered layout (docs/architecture.md).

``import railmj.linear`` or ``from railmj.simulate import simulate_many`` keep working:
the old name is an alias of the module that now holds the code. The table below is the
one list of them; an alias is a thin view of its module (attributes are read from it),
so there is one module object per concept and nothing is defined twice.

``railmj.simulate`` is both a module path (old) and the top-level function: the alias
module is callable and calls the function, so ``railmj.simulate(config)`` works
whatever was imported before.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
import types
from typing import Any

__all__ = ["MOVED", "install"]

#: old module path -> the module that holds it now
MOVED = {
    "railmj.acceptance": "railmj.assess.acceptance",
    "railmj.analytic": "railmj.networks.analytic",
    "railmj.callbacks": "railmj.core.callbacks",
    "railmj.commands": "railmj.cli.commands",
    "railmj.commands_assess": "railmj.cli.assess",
    "railmj.config": "railmj.core.tables",
    "railmj.contact.linear": "railmj.contact.linear_wheelset",
    "railmj.contact.report": "railmj.io.contact_geometry",
    "railmj.contact.wheelset": "railmj.contact.profile_wheelset",
    "railmj.defaults": "railmj.core.constants",
    "railmj.errors": "railmj.core.errors",
    "railmj.forces": "railmj.sim.forces",
    "railmj.frequency": "railmj.analysis.frequency",
    "railmj.layouts": "railmj.networks.layouts",
    "railmj.linear": "railmj.analysis.linear",
    "railmj.metrics": "railmj.sim.metrics",
    "railmj.modelcheck": "railmj.vehicles.modelcheck",
    "railmj.models": "railmj.vehicles",
    "railmj.models.two_mass": "railmj.vehicles.two_mass",
    "railmj.native": "railmj.sim.native",
    "railmj.network": "railmj.networks.network",
    "railmj.outputs": "railmj.sim.outputs",
    "railmj.paths": "railmj.core.paths",
    "railmj.realise": "railmj.networks.realise",
    "railmj.recording": "railmj.io.recording",
    "railmj.report": "railmj.io.report",
    "railmj.results": "railmj.core.files",
    "railmj.runconfig": "railmj.sim.runconfig",
    "railmj.runrecord": "railmj.io.run_recording",
    "railmj.schema": "railmj.core.schema",
    "railmj.sim.simulate": "railmj.run.simulate",
    "railmj.simulate": "railmj.run.simulate",
    "railmj.tracktable": "railmj.track.table",
    "railmj.validate": "railmj.vehicles.two_mass_checks",
    "railmj.vehicle": "railmj.vehicles",
    "railmj.vehicle.base": "railmj.vehicles.base",
    "railmj.vehicle.four_axle": "railmj.vehicles.four_axle",
    "railmj.vehicle.two_axle": "railmj.vehicles.two_axle",
}


class _Alias(types.ModuleType):
    """An old module path: every attribute is the new module's."""

    def __init__(self, name: str, target: types.ModuleType) -> None:
        super().__init__(name, target.__doc__)
        object.__setattr__(self, "_target", target)

    def __getattr__(self, name: str) -> Any:
        return getattr(object.__getattribute__(self, "_target"), name)

    def __dir__(self) -> list[str]:
        return dir(object.__getattribute__(self, "_target"))

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        target = object.__getattribute__(self, "_target")
        short = self.__name__.rsplit(".", 1)[1]
        fn = getattr(target, short, None)
        if not callable(fn):
            raise TypeError(f"module {self.__name__!r} is not callable")
        return fn(*args, **kwargs)


class _Finder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    def find_spec(self, fullname, path=None, target=None):
        if fullname not in MOVED:
            return None
        # a package spec (an empty __path__): old paths below an alias (railmj.vehicle.base)
        # come to this finder too
        return importlib.machinery.ModuleSpec(fullname, self, is_package=True)

    def create_module(self, spec):
        return _Alias(spec.name, importlib.import_module(MOVED[spec.name]))

    def exec_module(self, module) -> None:
        return None


def install() -> None:
    """Put the alias finder first on ``sys.meta_path`` (once): an old path is never a
    real module, and a stale folder of that name (left by an older checkout) must not
    shadow the alias."""
    if not any(isinstance(f, _Finder) for f in sys.meta_path):
        sys.meta_path.insert(0, _Finder())
