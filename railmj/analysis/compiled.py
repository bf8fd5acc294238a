"""Compiled vehicles for linear analysis, reused across calls: :func:`vehicle_at` keeps,
per thread, the last few compiled vehicles by everything but their suspension element
values and contact values (:func:`_reuse_key`), and updates a kept one in place instead
of rebuilding it.
"""

from __future__ import annotations

import copy
import functools
import json
import math
import threading
from collections.abc import Mapping
from pathlib import Path

from railmj.core.errors import RailmjError
from railmj.core.schema import check_positive
from railmj.core.tables import tree_copy
from railmj.vehicles import build_vehicle
from railmj.vehicles.base import Vehicle

__all__ = ["vehicle_at"]

_LOCAL = threading.local()  # one cache per thread: a vehicle is mutated when reused


def _cache() -> dict:
    if not hasattr(_LOCAL, "vehicles"):
        _LOCAL.vehicles = {}
    return _LOCAL.vehicles


def _reuse_key(params: Mapping) -> tuple[str, dict]:
    """(cache key, element values per site): the key holds everything but the element
    values (with each site's simplified topology) and the linear contact's values."""
    rest = {k: v for k, v in params.items() if k not in ("suspension", "contact")}
    # the contact's kind and profile pair decide the model's structure (its outputs and
    # force tables); only the linear contact's values are updated in place
    contact = params.get("contact", {})
    rest["contact"] = [contact.get("kind", "linear"), contact.get("profiles")]
    sig, values = {}, {}
    for site, sus in params["suspension"].items():
        vals = {k: float(v) for k, v in sus.items() if k != "layout"}
        # the simplified topology depends on the values only through which are 0 or inf
        pattern = tuple(
            sorted((k, v if v == 0.0 or math.isinf(v) else 1.0) for k, v in vals.items())
        )
        # the pattern itself too: two patterns can simplify to the same topology with
        # different elements in it (GN1 with k1 = inf or with k2 = inf is one spring)
        limits = [[k, repr(v)] for k, v in pattern if v != 1.0]
        sig[site] = [sus["layout"], _signature_of(sus["layout"], pattern), sorted(vals), limits]
        values[site] = vals
    return json.dumps([rest, sig], sort_keys=True, default=repr), values


@functools.lru_cache(maxsize=256)
def _signature_of(layout: str, pattern: tuple) -> str:
    from railmj.networks.layouts import layout as make_layout

    return repr(make_layout(layout, **dict(pattern)).signature())


def vehicle_at(
    params: Mapping, speed: float, reuse: bool = True, data_dir: str | Path | None = None
) -> Vehicle:
    """The compiled vehicle at ``speed`` (the time step does not enter the Jacobian);
    ``data_dir`` is the folder of the vehicle's data file (``RunConfig.data_dir``;
    default: the shipped vehicle's).

    With ``reuse``, a vehicle compiled earlier in this thread with the same parameters
    apart from the suspension element values (same simplified topologies) and the
    contact values is updated in place — element values through the compiled model's
    fields, speed and contact through the contact models — instead of being rebuilt:
    what an optimiser evaluating many candidates of one layout wants.
    ``tests/analysis/test_compiled.py`` checks that a reused vehicle linearises exactly as a fresh
    build.
    """
    if not reuse:
        return build_vehicle(copy.deepcopy(dict(params)), speed, 1e-3, "rk4", data_dir)
    key, values = _reuse_key(params)
    key = (key, None if data_dir is None else str(data_dir))
    cache = _cache()
    veh = cache.get(key)
    if veh is not None:
        try:
            for site, vals in values.items():
                if vals != {
                    k: float(v) for k, v in veh.params["suspension"][site].items() if k != "layout"
                }:
                    veh.set_site(site, **vals)
            speed = check_positive("speed", speed, "m/s")
            if veh.params["contact"] != params["contact"] or veh.speed != speed:
                veh.params["contact"] = tree_copy(dict(params["contact"]))
                veh.speed = speed
                veh.refresh_contact()
            else:
                veh._attach_static_loads()  # the element values may move the static loads
            return veh
        except RailmjError:
            cache.pop(key, None)
    veh = build_vehicle(copy.deepcopy(dict(params)), speed, 1e-3, "rk4", data_dir)
    if len(cache) >= 4:
        cache.pop(next(iter(cache)))
    cache[key] = veh
    return veh
