"""Vehicles: a data file plus one builder per vehicle kind.

``vehicle.name`` selects the builder (``two-axle``, ``four-axle``) and its shipped data
file; ``vehicle.file`` names a data file of one's own (whose ``name`` selects the
builder). Any key of the data file can be overridden in a run config or with
``--set vehicle.<section>.<key>=<value>``.
"""

from __future__ import annotations

import functools
import importlib
import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from railmj.core.errors import ConfigError, DataFileNotFoundError, NetworkError
from railmj.core.paths import mjcf_path
from railmj.core.schema import Choice, Num, Text, is_number, validate
from railmj.core.tables import deep_merge, load_toml, tree_copy
from railmj.networks.layouts import LAYOUTS
from railmj.vehicles.base import Vehicle, element_unit, site_network

__all__ = [
    "VEHICLE_NAMES",
    "Vehicle",
    "build_vehicle",
    "changed_vehicle_table",
    "check_vehicle_table",
    "default_vehicle_file",
    "load_vehicle",
    "load_vehicle_params",
    "vehicle_class",
]

_BUILDERS = {
    "two-axle": ("railmj.vehicles.two_axle", "TwoAxleVehicle", "two_axle"),
    "four-axle": ("railmj.vehicles.four_axle", "FourAxleVehicle", "four_axle"),
}
#: the vehicle kinds railmj can build
VEHICLE_NAMES = tuple(_BUILDERS)
DEFAULT_VEHICLE = "two-axle"

_POINT = {"body": Text(), "x": Num("m"), "y": Num("m"), "z": Num("m")}


def vehicle_class(name: str) -> type[Vehicle]:
    """The builder class of a vehicle kind."""
    mod, cls, _ = _BUILDERS[Choice(VEHICLE_NAMES).check("vehicle.name", name)]
    return getattr(importlib.import_module(mod), cls)


def default_vehicle_file(name: str = DEFAULT_VEHICLE) -> Path:
    """The shipped data file of a vehicle kind (``mjcf/<kind>/vehicle.toml``)."""
    vehicle_class(name)  # checks the name
    return mjcf_path(_BUILDERS[name][2], "vehicle.toml")


def _carry_layouts(params: dict, overrides: Mapping) -> None:
    """A new layout keeps the file's values of the elements it shares and drops the
    rest (Ly1's c carries over to Ly2; a generic network does not inherit Ky)."""
    over = overrides.get("suspension", {})
    if not isinstance(over, Mapping) or not isinstance(params.get("suspension"), Mapping):
        return  # refused with its field name by _check_suspension
    for site, sus in over.items():
        new = sus.get("layout") if isinstance(sus, Mapping) else None
        if (
            isinstance(new, str)
            and new in LAYOUTS
            and isinstance(params["suspension"].get(site), Mapping)
        ):
            # the override's own keys stay: an element the layout lacks is an error
            keep = set(LAYOUTS[new].topology.params()) | {"layout"} | set(sus)
            merged = params["suspension"][site]
            params["suspension"][site] = {k: v for k, v in merged.items() if k in keep}


def _check_suspension(cls: type[Vehicle], table: Any) -> dict:
    sites = {s.name: s for s in cls.SITES}
    if not isinstance(table, Mapping):
        raise ConfigError(f"vehicle.suspension must be a table of sites {list(sites)}")
    unknown = [k for k in table if k not in sites]
    if unknown:
        raise ConfigError(
            f"vehicle.suspension.{unknown[0]}: the {cls.kind} vehicle has no suspension site "
            f"{unknown[0]!r}; its sites: {list(sites)}"
        )
    out = {}
    for name, spec in sites.items():
        where = f"vehicle.suspension.{name}"
        sus = table.get(name)
        if not isinstance(sus, Mapping) or "layout" not in sus:
            raise ConfigError(f"{where} needs a 'layout' (one of {', '.join(LAYOUTS)})")
        if not isinstance(sus["layout"], str) or sus["layout"] not in LAYOUTS:
            raise ConfigError(
                f"{where}.layout must be one of {', '.join(LAYOUTS)}, got {sus['layout']!r}"
            )
        elements = LAYOUTS[sus["layout"]].topology.params()
        for k, v in sus.items():
            if k == "layout":
                continue
            if k not in elements:
                raise ConfigError(
                    f"{where}.{k}: layout {sus['layout']} has no element {k!r}; its "
                    f"elements: {', '.join(elements)}"
                )
            if not is_number(v):
                raise ConfigError(f"{where}.{k} must be a number, got {v!r}")
        try:
            net = site_network(name, sus)
        except NetworkError as exc:
            msg = str(exc)
            if spec.unit == "rad":
                for kind in ("spring", "damper", "inerter"):
                    msg = msg.replace(
                        f"[{element_unit(kind, 'm')}]", f"[{element_unit(kind, 'rad')}]"
                    )
            raise NetworkError(msg) from None
        del net
        out[name] = dict(sus)
    return out


def _check_points(table: Any) -> dict:
    if not isinstance(table, Mapping):
        raise ConfigError("vehicle.points must be a table of points {body, x, y, z}")
    return {n: validate(p, _POINT, f"vehicle.points.{n}.") for n, p in table.items()}


def _model_names(path: Path) -> tuple[set, set]:
    """Body and joint names of an MJCF file (parsed, not compiled)."""
    import mujoco

    from railmj.core.errors import ModelError

    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except ValueError as exc:
        raise ModelError(
            f"vehicle.model {str(path)!r} is not a valid MJCF model: " + " ".join(str(exc).split())
        ) from None
    return {b.name for b in spec.bodies}, {j.name for j in spec.joints}


def _check_model_file(model: Path, shipped: Path) -> None:
    """A vehicle's own model file must have every body and joint its builder uses (those
    of the shipped model of its kind)."""
    from railmj.core.errors import ModelError

    bodies, joints = _model_names(model)
    need_b, need_j = _model_names(shipped)
    missing = sorted(need_b - bodies) or sorted(need_j - joints)
    if missing:
        what = "body" if need_b - bodies else "joint"
        raise ModelError(
            f"vehicle.model {str(model)!r} has no {what} {missing[0]!r}, which the vehicle "
            f"builder needs (as in {str(shipped)!r}); missing: {missing}"
        )


_TEMPLATES: dict = {}
_TEMPLATES_SIZE = 32


def _template_key(file, overrides, name):
    """What a :func:`load_vehicle_params` call's result depends on apart from the
    suspension's element values: the data file (resolved path, modification time, size)
    and the overrides with those values blanked. ``None`` where it cannot be formed."""
    try:
        path = default_vehicle_file(name or DEFAULT_VEHICLE) if file is None else Path(file)
        st = path.stat()
        over = dict(overrides or {})
        sus = over.get("suspension")
        if isinstance(sus, Mapping):
            over["suspension"] = {
                site: (
                    {k: (v if k == "layout" else None) for k, v in tab.items()}
                    if isinstance(tab, Mapping)
                    else tab
                )
                for site, tab in sus.items()
            }
        extra = json.dumps([over, name], sort_keys=True, allow_nan=True)
    except (OSError, TypeError, ValueError, ConfigError):
        return None
    here = "" if path.is_absolute() else os.getcwd()  # a relative path depends on it
    return (_resolved(str(path), here), st.st_mtime_ns, st.st_size, file is None, extra)


@functools.lru_cache(maxsize=64)
def _resolved(path: str, cwd: str) -> str:
    return str((Path(cwd) / path).resolve())


def load_vehicle_params(
    file: str | Path | None = None,
    overrides: Mapping | None = None,
    name: str | None = None,
) -> dict:
    """Vehicle parameters from a data file plus overrides, checked once.

    ``file`` is a data file (default: the shipped file of ``name``, default
    ``two-axle``). Every value is checked for type, unit, range and finiteness;
    errors name the key, the value and the unit. The model file and profiles the table
    names are relative to the data file's folder: :func:`load_vehicle` also gives that
    folder (what a vehicle is built with, ``data_dir``).

    An optimiser resolves thousands of candidates that differ only in the suspension's
    element values: for a call like an earlier one in all else (same file, unchanged,
    same overrides and layouts) the earlier result is copied, the new element values are
    put in and the suspension is checked again (the same check as a fresh call's).
    """
    return load_vehicle(file, overrides, name)[0]


def load_vehicle(
    file: str | Path | None = None,
    overrides: Mapping | None = None,
    name: str | None = None,
) -> tuple[dict, Path]:
    """``(params, data_dir)``: :func:`load_vehicle_params`'s table and the folder of its
    data file (absolute), which the model file and profiles are relative to."""
    key = _template_key(file, overrides, name)
    hit = _TEMPLATES.get(key) if key is not None else None
    if hit is not None:
        cls, template, data_dir = hit
        params = tree_copy(template)
        for site, tab in (overrides or {}).get("suspension", {}).items():
            params["suspension"][site].update({k: v for k, v in tab.items() if k != "layout"})
        params["suspension"] = _check_suspension(cls, params["suspension"])
        return params, data_dir
    params, data_dir = _load_vehicle_params(file, overrides, name)
    if key is not None:
        if len(_TEMPLATES) >= _TEMPLATES_SIZE:
            _TEMPLATES.pop(next(iter(_TEMPLATES)))
        _TEMPLATES[key] = (vehicle_class(params["name"]), tree_copy(params), data_dir)
    return params, data_dir


def check_vehicle_table(table: Mapping, data_dir: Path, where: str | Path) -> dict:
    """A vehicle table (a data file's with its overrides merged) checked against its
    kind's schema: every value, the suspension, the points and ride points, the model
    file (relative to ``data_dir``; ``where`` names the data file in messages)."""
    cls = vehicle_class(table.get("name"))
    params = validate(table, cls.SCHEMA, "vehicle.")
    params["suspension"] = _check_suspension(cls, params["suspension"])
    params["points"] = _check_points(params.get("points", {}))
    ride = params.get("ride_points") or list(cls.RIDE_POINTS)
    for p in ride:
        if p not in params["points"]:
            raise ConfigError(
                f"vehicle.ride_points names {p!r}, which is not a point of the vehicle; "
                f"its points: {sorted(params['points'])}"
            )
    params["ride_points"] = ride
    model = data_dir / params["model"]
    if not model.is_file():
        raise DataFileNotFoundError(
            f"vehicle.model {params['model']!r} names {str(model)!r}, which does not exist "
            f"(it is found relative to the vehicle file {str(where)!r})"
        )
    shipped = default_vehicle_file(params["name"]).parent / "vehicle.xml"
    if model.resolve() != shipped.resolve():
        _check_model_file(model, shipped)
    params.setdefault("inerter", {})
    return params


def _load_vehicle_params(file, overrides, name) -> tuple[dict, Path]:
    overrides = dict(overrides or {})
    if name is None:
        name = overrides.pop("name", None)
    else:
        overrides.pop("name", None)
    if file is None:
        path = default_vehicle_file(name or DEFAULT_VEHICLE)
    else:
        path = Path(file)
        if path.is_dir():
            raise DataFileNotFoundError(f"vehicle.file {str(path)!r} is a folder, not a file")
    table = load_toml(path, "vehicle.file" if file is not None else "vehicle data file")
    if name is not None and table.get("name") != name:
        raise ConfigError(
            f"vehicle.name = {name!r} but the vehicle file {str(path)!r} is of vehicle "
            f"{table.get('name')!r}: give one of them"
        )
    kind = table.get("name", DEFAULT_VEHICLE) if file is None else table.get("name")
    if overrides:
        table = deep_merge(table, overrides)
        _carry_layouts(table, overrides)
    data_dir = path.resolve().parent
    return check_vehicle_table({**table, "name": kind}, data_dir, path), data_dir


#: the parts of a vehicle table that :func:`changed_vehicle_table` checks on their own
_LOCAL_PARTS = ("contact", "suspension")


def changed_vehicle_table(
    params: Mapping, changes: Mapping, data_dir: Path, where: str | Path
) -> dict:
    """A checked vehicle table with ``changes`` merged in (its key order kept) and
    checked again: a change of only the contact or the suspension re-checks that part,
    with the same checks a whole table gets; any other change, the whole table."""
    table = deep_merge(params, changes, keep_order=True)
    _carry_layouts(table, changes)
    if not set(changes) <= set(_LOCAL_PARTS):
        return check_vehicle_table(table, data_dir, where)
    cls = vehicle_class(params["name"])
    if "contact" in changes:
        table["contact"] = validate(table["contact"], cls.SCHEMA["contact"], "vehicle.contact.")
    if "suspension" in changes:
        table["suspension"] = _check_suspension(cls, table["suspension"])
    return table


def build_vehicle(
    params: Mapping,
    speed: float,
    timestep: float,
    integrator: str = "rk4",
    data_dir: str | Path | None = None,
):
    """Build the vehicle of a resolved parameter table (``data_dir``: the folder of its
    data file, ``RunConfig.data_dir``; default the shipped vehicle's)."""
    return vehicle_class(params["name"])(params, speed, timestep, integrator, data_dir)
