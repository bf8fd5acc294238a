"""A design's vehicle: dotted paths of vehicle values, the vehicle table of a search's
overrides, the run config of a candidate, the static stiffness of a suspension site."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from railmj.core.errors import ConfigError
from railmj.core.tables import deep_merge, load_toml, tree_copy
from railmj.networks.layouts import LAYOUTS, layout

if TYPE_CHECKING:
    from railmj.optimise.model import Parameter

#: vehicle values other than suspension elements that a search may vary, with units
_VEHICLE_UNITS = {"contact.conicity": "-", "contact.mu": "-"}


#: vehicle settings (not numbers) that a sweep may vary, with their choices
_VEHICLE_CHOICES = {"contact.creep": ("full", "half")}


def _expand(path: str, sites=("lateral", "longitudinal")) -> str:
    """``<site>.<element>`` is short for ``suspension.<site>.<element>``."""
    head = path.split(".", 1)[0]
    if head in sites and "." in path:
        return "suspension." + path
    return path


def _get(d: Mapping, dotted: str):
    node: Any = d
    for part in dotted.split("."):
        if not isinstance(node, Mapping) or part not in node:
            raise KeyError(dotted)
        node = node[part]
    return node


def _set(d: dict, dotted: str, value) -> None:
    parts = dotted.split(".")
    node = d
    for p in parts[:-1]:
        node = node.setdefault(p, {})
    node[parts[-1]] = value


def _vehicle_cls(table: Mapping):
    from railmj.vehicles import vehicle_class

    return vehicle_class(table.get("name", "two-axle"))


def _vehicle_table(base: Mapping, overrides: Mapping) -> dict:
    """The design's vehicle table, not yet checked (element values may be missing:
    they come from the search): the data file, the base's and the search's overrides,
    a new layout keeping only the values of the elements it shares."""
    from railmj.vehicles import _carry_layouts, default_vehicle_file

    veh = dict(base.get("vehicle", {}))
    file = veh.pop("file", None)
    name = veh.pop("name", None)
    table = load_toml(file if file else default_vehicle_file(name or "two-axle"))
    merged = deep_merge(veh, overrides)
    table = deep_merge(table, merged)
    _carry_layouts(table, merged)
    return table


def _sites_of(cfg: Mapping) -> tuple[str, ...]:
    return _site_names(_vehicle_table(cfg, {}))


def _site_names(vehicle: Mapping) -> tuple[str, ...]:
    """The suspension sites of a vehicle table's class."""
    return tuple(s.name for s in _vehicle_cls(vehicle).SITES)


def _value_unit(where: str, path: str, design: Mapping) -> tuple[str, str | None]:
    """``(full path, unit)`` of a vehicle value a job may search or sweep: a suspension
    element of the design (``<site>.<element>``, its element unit) or one of
    :data:`_VEHICLE_UNITS`; a clear error for anything else."""
    from railmj.vehicles import vehicle_class
    from railmj.vehicles.base import element_unit

    cls = vehicle_class(design["name"])
    sites = {s.name: s for s in cls.SITES}
    full = _expand(path, tuple(sites))
    expected = _VEHICLE_UNITS.get(full)
    if full.startswith("suspension."):
        parts = full.split(".")
        if len(parts) != 3 or parts[1] not in sites:
            raise ConfigError(
                f"{where}: expected <site>.<element> with a site of the {cls.kind} vehicle "
                f"({', '.join(sites)})"
            )
        site = parts[1]
        name = design["suspension"][site]["layout"]
        net = layout(name, **{k: 1.0 for k in LAYOUTS[name].topology.params()})
        elem = parts[2]
        su = sites[site].unit
        if elem not in net.params:
            raise ConfigError(
                f"{where}: layout {name} has no element {elem!r}; its elements are "
                + ", ".join(f"{p} [{element_unit(net.kind_of(p), su)}]" for p in net.params)
            )
        expected = element_unit(net.kind_of(elem), su)
    elif expected is None:
        raise ConfigError(
            f"{where}: railmj can search or sweep suspension elements (<site>.<element>) and "
            f"{', '.join(sorted(_VEHICLE_UNITS))}"
        )
    return full, expected


def candidate_config(
    job_base: Mapping, search_over: Mapping, params: Sequence[Parameter], x: Sequence[float]
) -> dict:
    """The run config of a candidate (physical values ``x``)."""
    cfg = tree_copy(job_base)
    over = tree_copy(search_over)
    for p, v in zip(params, x, strict=True):
        _set(over, p.path, float(v))
    cfg["vehicle"] = deep_merge(cfg.get("vehicle", {}), over)
    for site, sus in search_over.get("suspension", {}).items():
        if "layout" in sus:
            lat = cfg["vehicle"]["suspension"][site]
            keep = set(LAYOUTS[lat["layout"]].topology.params()) | {"layout"}
            cfg["vehicle"]["suspension"][site] = {k: v for k, v in lat.items() if k in keep}
    return cfg


def static_stiffness(node, values: Mapping[str, float]) -> float:
    """Static (zero-frequency) stiffness of a network tree (:mod:`railmj.networks.network`):
    a spring its value, a damper or an inerter 0; parallel branches add, series
    branches add as reciprocals (0 in series opens the branch, inf is rigid)."""
    from railmj.networks.network import Element, Parallel

    if isinstance(node, Element):
        return float(values[node.param]) if node.kind == "spring" else 0.0
    ks = [static_stiffness(c, values) for c in node.children]
    if isinstance(node, Parallel):
        return float(sum(ks))
    if any(k == 0.0 for k in ks):
        return 0.0
    flex = sum(1.0 / k for k in ks)
    return math.inf if flex == 0.0 else 1.0 / flex


def _site_static(vehicle: Mapping, site: str) -> float:
    """The static stiffness of a vehicle table's suspension site (see :func:`static_stiffness`)."""
    sus = vehicle["suspension"][site]
    net = layout(sus["layout"], **{k: v for k, v in sus.items() if k != "layout"})
    return static_stiffness(net.topology, net.values)
