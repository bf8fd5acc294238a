"""Headless CMA-ES searches of suspension parameters (``railmj optimise JOB.toml``).

A job file (TOML) names a base run config, the searches (one per layout, each with its
parameters, physical bounds and units), the objective, the constraints, the evaluation
method and the CMA-ES options::

    [job]
    name = "two-axle ride, study 1"
    method = "frequency"          # frequency (linear, fast) | time (time-domain run)
    objective = "rms"             # rms | P | element | weighted | target_frf
    [base]                        # a run config (railmj run): vehicle, track, simulation
    ...
    [[search]]
    name = "Ly4"
    layout = "Ly4"                # sets vehicle.suspension.lateral.layout
    [search.parameters]           # dotted paths under vehicle (lateral. = suspension.lateral.)
    "lateral.k" = {min = 1e4, max = 1e7, unit = "N/m", log = true}
    "lateral.c" = {min = 1e3, max = 1e5, unit = "N s/m"}
    "lateral.bp" = {min = 1.0, max = 2e4, unit = "kg"}
    # generic networks: limits = true lets a spring also be 0 or inf (the ends of its
    # normalised range, 5 % each); the result names the layout the optimum collapsed to
    # seed = 2                    # optional: this search's CMA-ES seed (default cma.seed):
                                  # run a multimodal search from several seeds
    # restarts = 4                # optional: this search's restarts (default cma.restarts)
    [constraints.grid]            # RMS at each (speed, conicity) <= ratio x the default's
    speeds = [11.2, 22.4, 33.5]   # m/s
    conicities = [0.1, 0.3, 0.5]
    max_ratio = 1.1               # >= 1, or a matrix [speeds][conicities]: RMS / base RMS
    [constraints.stability]       # least damping ratio >= min_damping at every
    up_to_speed = 36.85           # speed step, 2 step, ... up to up_to_speed [m/s]
    conicities = [0.1, 0.3, 0.5]  # at each conicity [-]
    step = 5.0                    # m/s (default 5)
    min_damping = 0.0             # [-] (default 0)
    [constraints.static_stiffness]  # a site's static (zero-frequency) stiffness
    "primary_lateral" = {max = 1.77e6, unit = "N/m"}   # at most this
    [sweep]                       # optional: repeat every search at each combination
    "longitudinal.Kx" = {values = [5e5, 1e6, 2e6], unit = "N/m"}
    "contact.creep" = {values = ["full", "half"]}   # a setting: no unit
    [assess.curving]              # optional: evaluate each search's best design (and
    track = {kind = "curve", radius = 1000.0, cant = 0.1047, speed = 31.0,
             times = [2.0, 1.0, 14.0, 1.0]}        # the base vehicle) once more
    simulation = {speed = 31.0, duration = 17.0, metrics_window = [13.0, 16.5]}
    method = "time"               # time (default) | frequency
    outputs = ["tgamma_mean"]     # run-summary keys to report
    [assess.stability]
    kind = "stability"            # critical speed at each conicity (railmj.analysis.linear)
    up_to_speed = 36.85           # m/s: "stable" means no critical speed up to here
    conicities = [0.1, 0.3, 0.5]
    [cma]
    popsize = 8
    sigma0 = 0.25                 # in normalised (0..1) units
    seed = 1
    max_evals = 400               # per search, over all its runs (a generation is asked
                                  # only if all of it fits)
    restarts = 0                  # IPOP-CMA-ES: a search that stops before its budget
                                  # starts again from a random point, twice the
                                  # population, the next seed (also per [[search]])

Search variables are normalised to [0, 1] between the bounds, on a log scale where
``log = true`` (the default when max/min > 100: element values that span decades).
Candidates that are unstable (least damping ratio <= 0) or diverge are infeasible,
with the reason in the history; they never stop the job. Constraints go to pycma as
``tell(X, F, constraints_values=G)`` (``G <= 0`` feasible); the result is the best
*feasible* design over all evaluations; ``summary.json`` gives each best design's
constraint values by name and the *binding* one (least margin).

**Sweeps.** ``[sweep]`` maps vehicle values (the paths and units of search
parameters, or the settings in ``_VEHICLE_CHOICES`` such as ``contact.creep``, which
take no unit) to lists of values; every ``[[search]]`` is repeated at every
combination (the first key outermost), named ``"<search> [Kx=5e+05, creep=half]"``.
A swept value may be neither searched nor fixed by a search. The expanded searches
are ordinary searches: one journal, one ``--resume``, one ``summary.json``; each
carries ``group`` (its search) and ``sweep`` (its values), and ``searches.csv`` has one
row per search. Reference values (constraint grid, ``P``) are those of the base
vehicle, not swept.

**Assessments.** ``[assess.<name>]`` evaluates the best design of every search, and
the base vehicle (``reference_assess``), once more after the searches: a run
(``track``/``simulation``/``vehicle`` merged onto the design's config, ``method``,
the summary ``outputs`` to keep) or ``kind = "stability"`` (critical speed at each
conicity, sweep ``step`` then bisection to ``tol``, up to ``v_max``, and ``stable``:
none up to ``up_to_speed``). Assessments are a pure function of the designs: a
resumed job recomputes them.

**Progress.** One line per generation on stderr: search i/N, generation,
evaluations, best, feasible share, elapsed time, and the most time left in the search
and in the job at the rate so far (every remaining search at its full budget).

Determinism: every evaluation is a pure function of the candidate; CMA-ES's random
numbers come from its seed. The same job therefore gives the same result with 1 or
N worker processes or on a Dask cluster, and a job resumed from its checkpoint (a
journal of the generations, ``checkpoint.jsonl``, replayed through a new strategy that
must ask the recorded candidates again) finishes with the same result as an
uninterrupted one.
"""

from __future__ import annotations

import copy
import csv
import importlib
import io
import json
import math
import os
import sys
import threading
import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from railmj.core.constants import BLAS_THREAD_VARS
from railmj.core.errors import ConfigError, RailmjError
from railmj.core.files import atomic_write, write_json
from railmj.core.schema import Choice, Flag, Int, Num, NumList, Table, Text, validate
from railmj.core.tables import deep_merge, load_toml, to_toml, tree_copy
from railmj.networks.layouts import LAYOUTS, collapsed_layout, layout

__all__ = [
    "DaskExecutor",
    "Job",
    "Parameter",
    "ProcessExecutor",
    "SerialExecutor",
    "ThreadExecutor",
    "evaluate",
    "evaluate_many",
    "load_job",
    "run_job",
]

OBJECTIVES = ("rms", "P", "element", "weighted", "target_frf")
METHODS = ("frequency", "time")
PENALTY = 1.0e9
"""Objective of an infeasible (unstable or diverged) candidate, so that it ranks after
every feasible one; an unstable candidate's is ``PENALTY (1 - zeta)`` with ``zeta < 0``
its least damping ratio, so a generation of unstable candidates still ranks them,
the least unstable first (a flat penalty would end a search started in an unstable
region at once, by pycma's ``tolfun``); a diverged run's is ``2 PENALTY``."""


def _penalty(exc: Exception) -> float:
    zeta = getattr(exc, "damping_ratio", None)
    if zeta is None or not math.isfinite(zeta):
        return 2.0 * PENALTY
    return PENALTY * (1.0 + min(max(-float(zeta), 0.0), 1.0))


# ------------------------------------------------------------------------ job file


@dataclass(frozen=True)
class Parameter:
    """A searched vehicle value: dotted path under ``vehicle``, bounds, unit, scale."""

    path: str
    min: float
    max: float
    unit: str
    log: bool
    initial: float | None = None
    limits: bool = False  # the ends of the range stand for 0 and inf (generic networks)

    #: with ``limits``: normalised values below LIMIT_BAND mean 0, above 1 - LIMIT_BAND inf
    LIMIT_BAND = 0.05

    def to_physical(self, u: float) -> float:
        u = min(max(float(u), 0.0), 1.0)
        if self.limits:
            b = self.LIMIT_BAND
            if u < b:
                return 0.0
            if u > 1.0 - b:
                return math.inf
            u = (u - b) / (1.0 - 2.0 * b)
        if self.log:
            return float(
                math.exp(math.log(self.min) + u * (math.log(self.max) - math.log(self.min)))
            )
        return float(self.min + u * (self.max - self.min))

    def to_unit(self, x: float) -> float:
        if self.log:
            u = (math.log(x) - math.log(self.min)) / (math.log(self.max) - math.log(self.min))
        else:
            u = (x - self.min) / (self.max - self.min)
        if self.limits:
            return self.LIMIT_BAND + u * (1.0 - 2.0 * self.LIMIT_BAND)
        return u


@dataclass
class Search:
    name: str
    overrides: dict  # vehicle overrides that define the design (layout, fixed values)
    parameters: list[Parameter]
    static: str | None = None  # static spring set aside when naming a collapsed GN layout
    group: str = ""  # the [[search]] it was expanded from (its name without a sweep)
    sweep: dict = field(default_factory=dict)  # swept vehicle value -> value here
    seed: int | None = None  # this search's CMA-ES seed (default: the job's cma.seed)
    restarts: int | None = None  # this search's restarts (default: the job's cma.restarts)


@dataclass
class Job:
    """A validated job (see the module docstring)."""

    name: str
    method: str
    objective: dict
    base: dict
    searches: list[Search]
    constraints: dict
    cma: dict
    source: dict = field(default_factory=dict)
    sweep: dict = field(default_factory=dict)  # path -> {"values", "unit", "label"}
    assess: dict = field(default_factory=dict)  # name -> validated assessment spec

    def resolved(self) -> dict:
        """The job as run (defaults filled in), for ``job.toml`` in the output folder."""
        return self.source


#: vehicle values other than suspension elements that a search may vary, with units
_VEHICLE_UNITS = {"contact.conicity": "-", "contact.mu": "-"}
#: vehicle settings (not numbers) that a sweep may vary, with their choices
_VEHICLE_CHOICES = {"contact.creep": ("full", "half")}

_CMA_DEFAULTS = {
    "popsize": 8,
    "sigma0": 0.25,
    "seed": 1,
    "max_evals": 400,
    "tolx": 1e-4,
    "restarts": 0,
}
#: most restarts of one search (each doubles the population)
MAX_RESTARTS = 10
#: the tables of a job file, checked once (railmj.core.schema): type, unit, range
_JOB_SCHEMA = {
    "name": Text(default="railmj job"),
    "method": Choice(METHODS, default="frequency"),
    "objective": Text(default=None),
}
_CMA_SCHEMA = {
    "popsize": Int(default=_CMA_DEFAULTS["popsize"], lo=2, hi=100_000),
    "sigma0": Num("-", default=_CMA_DEFAULTS["sigma0"], lo=0.0, lo_open=True, hi=1.0),
    # pycma takes seed 0 as "seed from the clock": a job is reproducible, so >= 1
    "seed": Int(default=_CMA_DEFAULTS["seed"], lo=1, hi=2**32 - 1),
    "max_evals": Int(default=_CMA_DEFAULTS["max_evals"], lo=1, hi=10**9),
    "tolx": Num("-", default=_CMA_DEFAULTS["tolx"], lo=0.0, lo_open=True),
    # IPOP restarts: a search that stops before its budget (converged, flat) starts
    # again from a random point with twice the population, within the same max_evals
    "restarts": Int(default=_CMA_DEFAULTS["restarts"], lo=0, hi=MAX_RESTARTS),
}
_SEARCH_SCHEMA = {
    "name": Text(default=None),
    "layout": Text(default=None),
    "site": Text(default=None),
    "layouts": Table(default=None),
    "longitudinal_layout": Text(default=None),
    "fixed": Table(default=None),
    "parameters": Table(default=None),
    "static": Text(default=None),
    # a search of its own seed: a multimodal search (a generic network) run from
    # several seeds, each its own [[search]]
    "seed": Int(default=None, lo=1, hi=2**32 - 1),
    "restarts": Int(default=None, lo=0, hi=MAX_RESTARTS),
}
#: most points of a constraint grid along each axis
MAX_GRID_POINTS = 100
_GRID_SCHEMA = {
    "speeds": NumList(
        Num("m/s", lo=0.0, lo_open=True, hi=200.0), min_length=1, max_length=MAX_GRID_POINTS
    ),
    "conicities": NumList(
        Num("-", lo=0.0, hi=1.0, lo_open=True, hi_open=True),
        min_length=1,
        max_length=MAX_GRID_POINTS,
    ),
    "reference": Table(default=None),
}
_SECTIONS = ("job", "base", "constraints", "cma", "objective", "sweep", "assess")


def _check_sections(src: Mapping) -> None:
    """Every section of a job file is a table, ``search`` one table or a list of them."""
    for key in _SECTIONS:
        if key in src:
            Table().check(key, src[key])
    s = src.get("search", [])
    tables = isinstance(s, list) and all(isinstance(x, Mapping) for x in s)
    if not (isinstance(s, Mapping) or tables):
        raise ConfigError(f"search must be [[search]] tables, got {s!r}")


def _ratio_matrix(grid: Mapping, ns: int, nc: int) -> list:
    """``constraints.grid.max_ratio``: one number >= 1 or a [speeds][conicities] matrix
    (the base vehicle's ratio is 1: a lower limit leaves the grid no feasible default)."""
    where = "constraints.grid.max_ratio"
    if "max_ratio" not in grid:
        raise ConfigError(f"{where} [-] is missing")
    r = grid["max_ratio"]
    num = Num("-", lo=0.0, lo_open=True)

    def check(name, v):
        v = num.check(name, v)
        if v < 1.0:
            # the ratios are RMS / the base vehicle's RMS: the base vehicle is exactly 1
            raise ConfigError(
                f"{name} = {v:g} [-] is below 1: the base vehicle, whose RMS is the reference "
                "of these ratios, would violate its own limit, so the grid has no feasible "
                "default design; give limits of at least 1 (1.0 = as good as the base vehicle)"
            )
        return v

    if not isinstance(r, list):
        return [[check(where, r)] * nc for _ in range(ns)]
    if len(r) != ns or not all(isinstance(row, list) and len(row) == nc for row in r):
        raise ConfigError(
            f"{where} must be a number or a {ns} x {nc} matrix [speeds][conicities] [-], got {r!r}"
        )
    return [[check(f"{where}[{i}][{j}]", v) for j, v in enumerate(row)] for i, row in enumerate(r)]


_UNIT_BY_KIND = {"spring": "N/m", "damper": "N s/m", "inerter": "kg"}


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


def _parameter(search: str, path: str, spec: Any, design: Mapping) -> Parameter:
    where = f"search {search!r}, parameter {path!r}"
    if not isinstance(spec, Mapping):
        raise ConfigError(f"{where}: expected a table {{min, max, unit}}, got {spec!r}")
    unknown = set(spec) - {"min", "max", "unit", "log", "initial", "limits"}
    if unknown:
        raise ConfigError(
            f"{where}: unknown keys {sorted(unknown)} "
            "(allowed: min, max, unit, log, initial, limits)"
        )
    # the unit must be stated, and must be the element's unit where it is one
    full, expected = _value_unit(where, path, design)
    if "unit" not in spec:
        raise ConfigError(
            f"{where}: 'unit' is missing (expected {expected or 'its SI unit'}); "
            "units are required so a bound cannot be read in the wrong one"
        )
    unit = Text().check(f"{where}: unit", spec["unit"])
    if expected is not None and unit != expected:
        raise ConfigError(f"{where}: unit must be {expected!r} for this element, got {unit!r}")
    for key in ("min", "max"):
        if key not in spec:
            raise ConfigError(f"{where}: {key!r} [{unit}] is missing")
        Num(unit).check(f"{where}: {key}", spec[key])
    lo, hi = float(spec["min"]), float(spec["max"])
    if not lo < hi:
        raise ConfigError(
            f"{where}: lower bound {lo:g} {unit} is not below upper bound {hi:g} {unit}"
        )
    log = Flag().check(f"{where}: log", spec.get("log", lo > 0 and hi / lo > 100.0))
    if log and lo <= 0:
        raise ConfigError(f"{where}: a log-scaled parameter needs min > 0 [{unit}], got {lo:g}")
    init = spec.get("initial")
    if init is not None:
        init = Num(unit, lo=lo, hi=hi).check(f"{where}: initial", init)
    limits = spec.get("limits", False)
    if not isinstance(limits, bool):
        raise ConfigError(f"{where}: limits must be true or false, got {limits!r}")
    if limits and unit not in ("N/m", "N m/rad"):
        raise ConfigError(
            f"{where}: 'limits' (0 or inf at the ends of the range) is for "
            f"springs [N/m], got unit {unit!r}"
        )
    return Parameter(full, lo, hi, unit, log, None if init is None else float(init), limits)


def load_job(job: str | Path | Mapping) -> Job:
    """Read and validate a job (file path or dict) before any evaluation."""
    from railmj.core.tables import check_keys
    from railmj.sim.runconfig import absolute_paths, resolve_config
    from railmj.track import make_track

    src = load_toml(job, "job file") if isinstance(job, str | Path) else copy.deepcopy(dict(job))
    base_dir = Path(job).resolve().parent if isinstance(job, str | Path) else Path.cwd()
    check_keys(
        src,
        {
            "job": None,
            "base": None,
            "search": None,
            "constraints": None,
            "cma": None,
            "objective": None,
            "sweep": None,
            "assess": None,
        },
    )
    _check_sections(src)
    head = validate(src.get("job", {}), _JOB_SCHEMA, "job.")
    method = head["method"]
    objective = dict(src.get("objective", {}))
    if isinstance(head.get("objective"), str):
        if "kind" in objective and objective["kind"] != head["objective"]:
            raise ConfigError(
                f"job.objective = {head['objective']!r} contradicts objective.kind = "
                f"{objective['kind']!r}: give the objective once"
            )
        objective = {**objective, "kind": head["objective"]}
    kind = objective.get("kind", "rms")
    if kind not in OBJECTIVES:
        raise ConfigError(f"unknown objective {kind!r}; objectives: {', '.join(OBJECTIVES)}")
    objective = {"kind": kind, **{k: v for k, v in objective.items() if k != "kind"}}
    base = absolute_paths(copy.deepcopy(src.get("base", {})), base_dir)
    try:
        # the base itself must be a valid run, its track too
        make_track(resolve_config(base).track)
    except RailmjError as exc:
        raise type(exc)(f"base: {exc}") from None
    searches_src = src.get("search", [])
    if isinstance(searches_src, Mapping):
        searches_src = [searches_src]
    if not searches_src:
        raise ConfigError("a job needs at least one [[search]] with parameters")
    searches = []
    for i, s in enumerate(searches_src):
        s = validate(s, _SEARCH_SCHEMA, f"search[{i}].")
        name = s.get("name") or s.get("layout") or f"search{i}"
        over: dict = {}
        raw = _vehicle_table(base, {})
        cls_sites = [x.name for x in _vehicle_cls(raw).SITES]
        site = s.get("site", cls_sites[0])
        if site not in cls_sites:
            raise ConfigError(
                f"search {name!r}: site {site!r} is not a suspension site of the "
                f"{raw['name']} vehicle; its sites: {cls_sites}"
            )
        layouts = dict(s.get("layouts") or {})
        if "layout" in s:
            layouts[site] = s["layout"]
        if "longitudinal_layout" in s:
            layouts["longitudinal"] = s["longitudinal_layout"]
        for st, lay in layouts.items():
            if lay not in LAYOUTS:
                raise ConfigError(
                    f"search {name!r}: unknown layout {lay!r}; known: {', '.join(LAYOUTS)}"
                )
            if st not in cls_sites:
                raise ConfigError(
                    f"search {name!r}: site {st!r} is not a suspension site of the "
                    f"{raw['name']} vehicle; its sites: {cls_sites}"
                )
            over = deep_merge(over, {"suspension": {st: {"layout": lay}}})
        for path, value in (s.get("fixed") or {}).items():
            _set(over, _expand(path, tuple(cls_sites)), value)
        design = _vehicle_table(base, over)
        params_src = s.get("parameters") or {}
        if not params_src:
            raise ConfigError(f"search {name!r} has no parameters")
        params = [_parameter(name, p, spec, design) for p, spec in params_src.items()]
        # every element of every layout needs a value: searched, fixed, or the base's
        for st, sus in design["suspension"].items():
            lay = LAYOUTS[sus["layout"]]
            searched = {
                p.path.split(".")[-1] for p in params if p.path.startswith(f"suspension.{st}.")
            }
            missing = [
                q
                for q in lay.topology.params()
                if q not in sus and q not in searched and q not in lay.defaults
            ]
            if missing:
                raise ConfigError(
                    f"search {name!r}: {st} layout {sus['layout']} element(s) {missing} have "
                    "no value: search them or give them under 'fixed'"
                )
        # the design itself must be a valid vehicle, at mid-range and at both bounds
        try:
            for u in (0.5, 0.0, 1.0):
                probe = candidate_config(base, over, params, [p.to_physical(u) for p in params])
                resolve_config(probe)
        except RailmjError as exc:
            raise type(exc)(f"search {name!r}: {exc}") from None
        searches.append(
            Search(
                str(name),
                over,
                params,
                s.get("static"),
                group=str(name),
                seed=s.get("seed"),
                restarts=s.get("restarts"),
            )  # fmt: skip
        )
    sweep = _sweep_spec(src.get("sweep", {}), searches, base)
    if sweep:
        searches = _expand_sweep(sweep, searches, base)
    constraints = copy.deepcopy(src.get("constraints", {}))
    check_keys(
        constraints, {"grid": None, "stability": None, "static_stiffness": None}, "constraints."
    )
    if "stability" in constraints:
        constraints["stability"] = _stability_spec(
            "constraints.stability", constraints["stability"]
        )
    if "static_stiffness" in constraints:
        constraints["static_stiffness"] = _static_spec(constraints["static_stiffness"], base)
    if "grid" in constraints:
        g = constraints["grid"]
        check_keys(
            g,
            {"speeds": None, "conicities": None, "max_ratio": None, "reference": None},
            "constraints.grid.",
        )
        g.update(
            validate(
                {k: v for k, v in g.items() if k != "max_ratio"}, _GRID_SCHEMA, "constraints.grid."
            )
        )
        g["max_ratio"] = _ratio_matrix(g, len(g["speeds"]), len(g["conicities"]))
    cma_opts = validate(src.get("cma", {}), _CMA_SCHEMA, "cma.")
    if kind == "element":
        target = objective.get("parameter")
        for s in searches:
            if target is None or _expand(target, _sites_of(base)) not in [
                p.path for p in s.parameters
            ]:
                raise ConfigError(
                    f"objective 'element' needs 'parameter' naming a searched "
                    f"parameter of every search; got {target!r}"
                )
    if kind == "target_frf" and "target" not in objective:
        raise ConfigError("objective 'target_frf' needs 'target': element values to match")
    if kind == "P" and len(objective.get("tracks", [])) < 1:
        raise ConfigError("objective 'P' needs 'tracks': a list of track configs")
    if kind == "weighted":
        terms = objective.get("terms", {})
        if not terms:
            raise ConfigError("objective 'weighted' needs 'terms' (e.g. {rms = 1.0, tgamma = 0.1})")
        for t in terms:
            if t not in ("rms", "tgamma"):
                raise ConfigError(f"unknown weighted objective term {t!r}; terms: rms, tgamma")
    assess_src = src.get("assess", {})
    if not isinstance(assess_src, Mapping):
        raise ConfigError(f"assess must be tables [assess.<name>], got {assess_src!r}")
    assess = {str(k): _assess_spec(str(k), v, base) for k, v in assess_src.items()}
    resolved = {
        "job": {"name": head.get("name", "railmj job"), "method": method},
        "objective": objective,
        "base": base,
        "search": searches_src,
        "constraints": constraints,
        "cma": cma_opts,
    }
    if sweep:
        resolved["sweep"] = {k: {"values": v["values"], **_unit_of(v)} for k, v in sweep.items()}
    if assess:
        resolved["assess"] = assess
    return Job(
        head.get("name", "railmj job"),
        method,
        objective,
        base,
        searches,
        constraints,
        cma_opts,
        resolved,
        sweep,
        assess,
    )


def _unit_of(spec: Mapping) -> dict:
    return {"unit": spec["unit"]} if spec.get("unit") is not None else {}


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


def _range_text(lo: float, hi: float) -> str:
    if lo == -math.inf:
        return ""
    return f" > {lo:g}" if hi == math.inf else f" in ({lo:g}, {hi:g})"


def _num_list(where: str, values: Any, unit: str, lo: float, hi: float = math.inf) -> list:
    """A non-empty list of finite numbers in (lo, hi), or a ConfigError naming them."""
    ok = isinstance(values, list | tuple) and len(values) > 0
    if not ok or not all(_is_number(v) and lo < float(v) < hi for v in values):
        raise ConfigError(
            f"{where} must be a non-empty list of finite numbers{_range_text(lo, hi)} [{unit}], "
            f"got {values!r}"
        )
    return [float(v) for v in values]


def _num(where: str, value: Any, unit: str, lo: float, hi: float = math.inf) -> float:
    """A finite number in (lo, hi), or a ConfigError naming it."""
    if not (_is_number(value) and lo < float(value) < hi):
        raise ConfigError(
            f"{where} must be a finite number{_range_text(lo, hi)} [{unit}], got {value!r}"
        )
    return float(value)


def _sweep_spec(src: Any, searches: Sequence[Search], base: Mapping) -> dict:
    """Validate ``[sweep]``: ``{full path: {"values", "unit", "label", "path"}}``."""
    if not src:
        return {}
    if not isinstance(src, Mapping):
        raise ConfigError(f"sweep must be a table of vehicle values, got {src!r}")
    out: dict = {}
    for path, spec in src.items():
        where = f"sweep {path!r}"
        if not isinstance(spec, Mapping):
            raise ConfigError(f"{where}: expected a table {{values = [...], unit = ...}}")
        unknown = set(spec) - {"values", "unit"}
        if unknown:
            raise ConfigError(f"{where}: unknown keys {sorted(unknown)} (allowed: values, unit)")
        if "values" not in spec:
            raise ConfigError(f"{where}: 'values' is missing")
        values = spec["values"]
        full0 = _expand(path, _sites_of(base))
        if full0 in _VEHICLE_CHOICES:
            choices = _VEHICLE_CHOICES[full0]
            if "unit" in spec:
                raise ConfigError(f"{where}: a setting has no unit, got unit {spec['unit']!r}")
            if (
                not isinstance(values, list)
                or not values
                or any(not isinstance(v, str) or v not in choices for v in values)
            ):
                raise ConfigError(
                    f"{where}: values must be a list of {list(choices)}, got {values!r}"
                )
            full, unit = full0, None
        else:
            units = set()
            for se in searches:
                design = _vehicle_table(base, se.overrides)
                full, expected = _value_unit(f"{where} (search {se.name!r})", path, design)
                units.add(expected)
            (expected,) = units if len(units) == 1 else (None,)
            if "unit" not in spec:
                raise ConfigError(
                    f"{where}: 'unit' is missing (expected {expected}); units are required "
                    "so a value cannot be read in the wrong one"
                )
            unit = str(spec["unit"])
            if expected is not None and unit != expected:
                raise ConfigError(f"{where}: unit must be {expected!r}, got {unit!r}")
            values = _num_list(f"{where}: values", values, unit, -math.inf)
        if len(set(map(str, values))) != len(values):
            raise ConfigError(f"{where}: values repeat: {values!r}")
        for se in searches:
            if full in [p.path for p in se.parameters]:
                raise ConfigError(
                    f"{where}: search {se.name!r} also searches it: a value is either "
                    "searched or swept"
                )
            try:
                _get(se.overrides, full)
            except KeyError:
                pass
            else:
                raise ConfigError(f"{where}: search {se.name!r} fixes it too: give the value once")
        out[full] = {"values": list(values), "unit": unit, "path": str(path)}
    # short labels for names: the last part of each path, unless two share it
    lasts = [k.rsplit(".", 1)[-1] for k in out]
    for v, last in zip(out.values(), lasts, strict=True):
        v["label"] = last if lasts.count(last) == 1 else v["path"]
    return out


def _sweep_label(sweep: Mapping, point: Mapping) -> str:
    return ", ".join(
        f"{sweep[k]['label']}={v:g}" if isinstance(v, float) else f"{sweep[k]['label']}={v}"
        for k, v in point.items()
    )


def _expand_sweep(sweep: Mapping, searches: Sequence[Search], base: Mapping) -> list[Search]:
    """Every search at every combination of the swept values (first key outermost)."""
    import itertools

    from railmj.sim.runconfig import resolve_config

    keys = list(sweep)
    out = []
    for combo in itertools.product(*(sweep[k]["values"] for k in keys)):
        point = dict(zip(keys, combo, strict=True))
        label = _sweep_label(sweep, point)
        for se in searches:
            over = tree_copy(se.overrides)
            for k, v in point.items():
                _set(over, k, v)
            name = f"{se.name} [{label}]"
            new = Search(
                name, over, se.parameters, se.static, group=se.group, sweep=point, seed=se.seed,
                restarts=se.restarts,
            )  # fmt: skip
            probe = candidate_config(
                base, over, se.parameters, [p.to_physical(0.5) for p in se.parameters]
            )
            try:
                resolve_config(probe)
            except RailmjError as exc:
                raise ConfigError(f"sweep, search {name!r}: {exc}") from None
            out.append(new)
    return out


def _stability_spec(where: str, spec: Any, assess: bool = False) -> dict:
    """Validate a stability table, as a constraint (``up_to_speed``, ``conicities``,
    ``step``, ``min_damping``) or an assessment (``up_to_speed``, ``conicities``,
    ``step``, ``tol``, ``v_max``); speeds in m/s, conicities in (0, 1)."""
    from railmj.core.tables import check_keys

    if not isinstance(spec, Mapping):
        raise ConfigError(f"{where} must be a table {{up_to_speed, conicities, ...}}")
    extra = ("kind", "tol", "v_max") if assess else ("min_damping",)
    check_keys(spec, dict.fromkeys(("up_to_speed", "conicities", "step", *extra)), f"{where}.")
    for key in ("up_to_speed", "conicities"):
        if key not in spec:
            raise ConfigError(f"{where}.{key} is missing")

    def speed(key: str, default: float) -> float:
        return _num(f"{where}.{key}", spec.get(key, default), "m/s", 0.0)

    out = {
        "up_to_speed": speed("up_to_speed", 0.0),
        "conicities": _num_list(f"{where}.conicities", spec["conicities"], "-", 0.0, 1.0),
        "step": speed("step", 2.0 if assess else 5.0),
    }
    if assess:
        out["tol"] = speed("tol", 0.05)
        out["v_max"] = speed("v_max", 2.0 * out["up_to_speed"])
        if out["v_max"] <= out["up_to_speed"]:
            raise ConfigError(
                f"{where}.v_max ({out['v_max']:g} m/s) must exceed up_to_speed "
                f"({out['up_to_speed']:g} m/s)"
            )
    else:
        zmin = spec.get("min_damping", 0.0)
        if not isinstance(zmin, int | float) or isinstance(zmin, bool) or not 0 <= zmin < 1:
            raise ConfigError(f"{where}.min_damping must be a number in [0, 1) [-], got {zmin!r}")
        out["min_damping"] = float(zmin)
    return out


def _static_spec(spec: Any, base: Mapping) -> dict:
    """Validate ``[constraints.static_stiffness]``: ``{site: {max, unit}}`` with the
    site's spring unit."""
    from railmj.vehicles.base import element_unit

    where = "constraints.static_stiffness"
    if not isinstance(spec, Mapping) or not spec:
        raise ConfigError(f"{where} must be a table {{<site> = {{max = ..., unit = ...}}}}")
    sites = {x.name: x for x in _vehicle_cls(_vehicle_table(base, {})).SITES}
    out = {}
    for site, lim in spec.items():
        w = f"{where}.{site}"
        if site not in sites:
            raise ConfigError(f"{w}: not a suspension site of the vehicle; sites: {list(sites)}")
        unit = element_unit("spring", sites[site].unit)
        if not isinstance(lim, Mapping) or set(lim) - {"max", "unit"}:
            raise ConfigError(f"{w} must be a table {{max = ..., unit = {unit!r}}}, got {lim!r}")
        if lim.get("unit") != unit:
            raise ConfigError(f"{w}.unit must be {unit!r}, got {lim.get('unit')!r}")
        if "max" not in lim:
            raise ConfigError(f"{w}.max [{unit}] is missing")
        out[site] = {"max": _num(f"{w}.max", lim["max"], unit, 0.0), "unit": unit}
    return out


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


def _site_static(cfg: Mapping, site: str) -> float:
    sus = _vehicle_table(cfg, {})["suspension"][site]
    net = layout(sus["layout"], **{k: v for k, v in sus.items() if k != "layout"})
    return static_stiffness(net.topology, net.values)


def stability_speeds(spec: Mapping) -> list[float]:
    """The speeds a stability constraint checks [m/s]: ``up_to_speed`` and every
    ``step`` below it down to the first positive one."""
    top, step = float(spec["up_to_speed"]), float(spec["step"])
    n = int(math.floor(top / step - 1e-9))
    return [top - k * step for k in range(n + 1) if top - k * step > 0]


_ASSESS_RUN_KEYS = {"kind", "track", "simulation", "vehicle", "method", "outputs"}


def _assess_spec(name: str, spec: Any, base: Mapping) -> dict:
    """Validate ``[assess.<name>]`` (see the module docstring)."""
    from railmj.sim.runconfig import resolve_config

    where = f"assess.{name}"
    if not isinstance(spec, Mapping):
        raise ConfigError(f"{where} must be a table")
    kind = spec.get("kind", "run")
    if kind == "stability":
        return {"kind": "stability", **_stability_spec(where, spec, assess=True)}
    if kind != "run":
        raise ConfigError(f"{where}.kind must be 'run' or 'stability', got {kind!r}")
    unknown = set(spec) - _ASSESS_RUN_KEYS
    if unknown:
        raise ConfigError(
            f"{where}: unknown keys {sorted(unknown)} (allowed: {sorted(_ASSESS_RUN_KEYS)})"
        )
    method = spec.get("method", "time")
    if method not in METHODS:
        raise ConfigError(f"{where}.method must be one of {list(METHODS)}, got {method!r}")
    outputs = spec.get("outputs")
    if not isinstance(outputs, list) or not outputs or not all(isinstance(o, str) for o in outputs):
        raise ConfigError(
            f"{where}.outputs must be a list of run-summary keys (e.g. ['tgamma_mean']), "
            f"got {outputs!r}"
        )
    out = {"kind": "run", "method": method, "outputs": list(outputs)}
    for key in ("track", "simulation", "vehicle"):
        if key in spec:
            if not isinstance(spec[key], Mapping):
                raise ConfigError(f"{where}.{key} must be a table, got {spec[key]!r}")
            out[key] = copy.deepcopy(dict(spec[key]))
    try:
        resolve_config(_assess_config(base, out))
    except RailmjError as exc:
        raise type(exc)(f"{where}: {exc}") from None
    return out


def _assess_config(cfg: Mapping, spec: Mapping) -> dict:
    """A design's run config for an assessment: its track replaced, its simulation and
    vehicle tables merged with the assessment's."""
    out = tree_copy(cfg)
    if "track" in spec:
        out["track"] = tree_copy(spec["track"])
    for key in ("simulation", "vehicle"):
        if key in spec:
            out[key] = deep_merge(out.get(key, {}), spec[key])
    return out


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


# ---------------------------------------------------------------------- evaluation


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


def _ride(cfg: Mapping, method: str, track: Mapping | None = None, full: bool = False) -> dict:
    """The ride measure of one run by the job's method (``rms_lateral_accel``); with
    ``full`` the whole summary (T-gamma too). The frequency method computes only what
    is asked for (:func:`railmj.analysis.frequency.ride_evaluation`)."""
    from railmj.analysis.frequency import frequency_run, ride_evaluation
    from railmj.sim.simulate import simulate

    if track is not None:
        cfg = {**cfg, "track": track}
    if method == "frequency":
        return frequency_run(cfg, psd=False) if full else ride_evaluation(cfg)
    return simulate(cfg).summary()


def _grid_configs(cfg: Mapping, grid: Mapping) -> list[dict]:
    """The run configs of a speed x conicity grid (speeds outer, conicities inner)."""
    out = []
    for V in grid["speeds"]:
        for lam in grid["conicities"]:
            c = tree_copy(cfg)
            c.setdefault("simulation", {})["speed"] = float(V)
            c.setdefault("vehicle", {}).setdefault("contact", {})["conicity"] = float(lam)
            out.append(c)
    return out


def _grid_rms(cfg: Mapping, grid: Mapping, method: str) -> np.ndarray:
    shape = (len(grid["speeds"]), len(grid["conicities"]))
    vals = [_ride(c, method)["rms_lateral_accel"] for c in _grid_configs(cfg, grid)]
    return np.array(vals).reshape(shape)


def _target_frf_error(cfg: Mapping, target: Mapping) -> float:
    """RMS over 0.5-20 Hz of log|H| - log|H_target| (carbody acceleration FRF)."""
    from railmj.analysis.linear import linearise, vehicle_at
    from railmj.sim.runconfig import resolve_config

    f = np.geomspace(0.5, 20.0, 60)

    def H(c):
        rc = resolve_config(c)
        veh = vehicle_at(rc.vehicle, rc.speed)
        lin = linearise(veh)
        return np.abs(lin.frf(f, [f"a_y@{veh.ride_points[0]}"])[:, 0])

    tcfg = copy.deepcopy(dict(cfg))
    for path, v in target.items():
        _set(tcfg.setdefault("vehicle", {}), _expand(path, _sites_of(cfg)), float(v))
    key = json.dumps(tcfg, sort_keys=True, default=repr)
    if key not in _TARGET_CACHE:  # the target's FRF is the same for every candidate
        _TARGET_CACHE.clear()
        _TARGET_CACHE[key] = H(tcfg)
    return float(np.sqrt(np.mean((np.log(H(cfg)) - np.log(_TARGET_CACHE[key])) ** 2)))


_TARGET_CACHE: dict[str, np.ndarray] = {}


def _sites_of(cfg: Mapping) -> tuple[str, ...]:
    return tuple(s.name for s in _vehicle_cls(_vehicle_table(cfg, {})).SITES)


_FAILURES = ("SimulationError", "ParameterError", "NetworkError")


def _is_failure(x) -> bool:
    return isinstance(x, Exception) and type(x).__name__ in _FAILURES


def _plan(task: Mapping) -> list[tuple[dict, bool]]:
    """The runs a candidate needs, ``(config, whole summary needed)``, in the order
    :func:`_reduce` reads them: the ride (or one per track for ``P``), then one per
    point of a constraint grid."""
    cfg = task["config"]
    kind = task["objective"]["kind"]
    runs: list[tuple[dict, bool]] = []
    if kind == "P":
        runs += [({**cfg, "track": tr}, False) for tr in task["objective"]["tracks"]]
    elif kind != "target_frf":
        runs.append((cfg, kind == "weighted"))
    grid = task["constraints"].get("grid")
    if grid:
        runs += [(c, False) for c in _grid_configs(cfg, grid)]
    return runs


def _reduce(task: Mapping, results: Sequence) -> dict:
    """A candidate's objective, constraints and feasibility from its runs' results
    (summaries, or the error a run ended with), in :func:`_plan`'s order."""
    cfg = task["config"]
    kind = task["objective"]["kind"]
    out = {"x": list(task["x"]), "reason": "", "rms": float("nan"), "tgamma": float("nan")}
    ng = task["n_constraints"]
    try:
        failed = next((r for r in results if _is_failure(r)), None)
        if failed is not None:
            raise failed
        k = 0
        if kind == "target_frf":
            obj = _target_frf_error(cfg, task["objective"]["target"])
        elif kind == "P":
            refs = task["reference"]["tracks"]
            n = len(refs)
            vals = [results[i]["rms_lateral_accel"] / refs[i] for i in range(n)]
            k = n
            obj = float(np.mean(vals))
            out["rms"] = obj
        else:
            ride = results[0]
            k = 1
            out["rms"] = float(ride["rms_lateral_accel"])
            out["tgamma"] = float(ride.get("tgamma_mean", float("nan")))
            if kind == "rms":
                obj = out["rms"]
            elif kind == "element":
                obj = float(
                    _get(cfg["vehicle"], _expand(task["objective"]["parameter"], _sites_of(cfg)))
                )
            else:  # weighted
                terms = task["objective"]["terms"]
                obj = sum(
                    float(w) * {"rms": out["rms"], "tgamma": out["tgamma"]}[t]
                    for t, w in terms.items()
                )
        g = []
        if "grid" in task["constraints"]:
            grid = task["constraints"]["grid"]
            shape = (len(grid["speeds"]), len(grid["conicities"]))
            rms = np.array([r["rms_lateral_accel"] for r in results[k:]]).reshape(shape)
            ref = np.asarray(task["reference"]["grid"])
            g = list((rms / ref - np.asarray(grid["max_ratio"])).ravel())
        if "stability" in task["constraints"]:
            spec = task["constraints"]["stability"]
            g += [spec["min_damping"] - z for z in least_damping(cfg, spec)]
        for site, lim in task["constraints"].get("static_stiffness", {}).items():
            g.append(_site_static(cfg, site) / lim["max"] - 1.0)
        out.update(
            objective=float(obj), constraints=[float(v) for v in g], feasible=all(v <= 0 for v in g)
        )
        if not all(v <= 0 for v in g):
            out["reason"] = "constraint violated"
    except Exception as exc:
        if not _is_failure(exc):
            raise
        out.update(
            objective=_penalty(exc),
            constraints=[1.0] * ng,
            feasible=False,
            reason=str(exc).split(";")[0][:200],
        )
    return out


def least_damping(cfg: Mapping, spec: Mapping) -> list[float]:
    """The least damping ratio of the linearised vehicle over :func:`stability_speeds`,
    at each of ``spec["conicities"]`` (one value per conicity) [-]."""
    from railmj.analysis.linear import linearise, vehicle_at
    from railmj.sim.runconfig import resolve_config

    out = []
    speeds = stability_speeds(spec)
    for lam in spec["conicities"]:
        c = tree_copy(cfg)
        c.setdefault("vehicle", {}).setdefault("contact", {})["conicity"] = float(lam)
        params = resolve_config(c).vehicle
        z = math.inf
        for V in speeds:
            # eigenvalues only (no modes to label): as VehicleStateSpace.least_damped,
            # neutral drift modes (|lambda| <= 1e-6) left out
            lam = np.linalg.eigvals(linearise(vehicle_at(params, V), outputs=[]).A)
            lam = lam[np.abs(lam) > 1e-6]
            z = min(z, float(np.min(-lam.real / np.abs(lam))))
        out.append(float(z))
    return out


def _assess_one(task: Mapping) -> dict:
    """A design's assessments (a picklable task ``{"config", "assess"}``): per name the
    requested summary values, or the critical speed per conicity, or ``{"error"}``."""
    from railmj.analysis.linear import critical_speed
    from railmj.sim.runconfig import resolve_config

    out: dict = {}
    for name, spec in task["assess"].items():
        try:
            if spec["kind"] == "stability":
                crit = {}
                for lam in spec["conicities"]:
                    c = tree_copy(task["config"])
                    c.setdefault("vehicle", {}).setdefault("contact", {})["conicity"] = lam
                    cs = critical_speed(
                        resolve_config(c).vehicle,
                        v_min=spec["step"],
                        v_max=spec["v_max"],
                        step=spec["step"],
                        tol=spec["tol"],
                    )
                    crit[f"{lam:g}"] = {
                        "critical_speed": cs.speed,
                        "mode": cs.mode.label if cs.mode else None,
                    }
                stable = all(
                    v["critical_speed"] is None or v["critical_speed"] > spec["up_to_speed"]
                    for v in crit.values()
                )
                out[name] = {
                    "stable": stable,
                    "up_to_speed": spec["up_to_speed"],
                    "v_max": spec["v_max"],
                    "tolerance": spec["tol"],
                    "conicities": crit,
                }
            else:
                cfg = _assess_config(task["config"], spec)
                summary = _ride(cfg, spec["method"], full=True)
                missing = [o for o in spec["outputs"] if o not in summary]
                if missing:
                    raise ConfigError(
                        f"assess.{name}.outputs: {missing} are not run-summary keys; keys: "
                        + ", ".join(sorted(summary))
                    )
                out[name] = {o: summary[o] for o in spec["outputs"]}
        except Exception as exc:
            if not _is_failure(exc):
                raise
            out[name] = {"error": str(exc).split(";")[0][:200]}
    return out


def evaluate(task: Mapping) -> dict:
    """Evaluate one candidate (a picklable task dict; runs in any worker).

    Returns ``objective``, ``constraints`` (list, <= 0 feasible), ``feasible``,
    ``reason`` (why infeasible), ``rms`` and the physical parameter values.
    """
    results = []
    for cfg, full in _plan(task):
        try:
            results.append(_ride(cfg, task["method"], full=full))
        except Exception as exc:
            if not _is_failure(exc):
                raise
            results.append(exc)
            break
    return _reduce(task, results)


def evaluate_many(tasks: Sequence[Mapping], threads: int | None = None) -> list[dict]:
    """Evaluate a population: the time-domain runs of every candidate stepped at once on
    threads (:func:`railmj.sim.simulate.simulate_many`); other methods one by one."""
    from railmj.sim.simulate import simulate_many

    if not tasks or tasks[0]["method"] != "time":
        return [evaluate(t) for t in tasks]
    plans = [_plan(t) for t in tasks]
    flat = [cfg for plan in plans for cfg, _ in plan]
    runs = simulate_many(flat, threads=threads)
    out, k = [], 0
    for task, plan in zip(tasks, plans, strict=True):
        results = [r if _is_failure(r) else r.summary() for r in runs[k : k + len(plan)]]
        for r in runs[k : k + len(plan)]:
            if isinstance(r, Exception) and not _is_failure(r):
                raise r
        k += len(plan)
        out.append(_reduce(task, results))
    return out


# ------------------------------------------------------------------------ executors


class SerialExecutor:
    """Evaluate in this process."""

    workers = 1

    def map(self, fn: Callable, tasks: Sequence) -> list:
        return [fn(t) for t in tasks]

    def close(self) -> None:
        pass


def _worker_init(parent: int | None = None) -> None:
    """A worker process: Ctrl-C is the parent's to handle; MuJoCo's warnings go to
    railmj; and the worker ends when its parent does, however the parent ended (kill
    -9 included): a watchdog thread polls the parent's pid (:func:`_watch_parent`)."""
    import signal

    from railmj.core.errors import install_mujoco_warnings

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    install_mujoco_warnings()
    if parent is not None:
        threading.Thread(
            target=_watch_parent, args=(parent,), daemon=True, name="railmj-watchdog"
        ).start()


#: how often a worker checks that its parent is alive [s]
WATCHDOG_INTERVAL = 0.25


def _watch_parent(parent: int) -> None:
    """End this process as soon as ``parent`` is no longer its parent (it died: the
    orphan was handed to init or a subreaper)."""
    while True:
        if os.getppid() != parent:
            os._exit(1)
        time.sleep(WATCHDOG_INTERVAL)


def max_workers() -> int:
    """Most local worker processes (or threads) a job may ask for: four per core."""
    return 4 * max(1, os.cpu_count() or 1)


_SCHEMES = ("tcp", "tls", "ws", "wss", "ucx", "inproc")


def check_executor_args(
    workers: int | None = None, scheduler: str | None = None, threads: bool = False
) -> None:
    """Check ``--workers`` and ``--scheduler`` before anything runs: workers an integer
    in [1, :func:`max_workers`]; the scheduler ``local`` or ``scheme://host:port`` and,
    for ``tcp``, reachable (a connection is tried, 5 s at most)."""
    from railmj.core.schema import Int

    if workers is not None:
        Int(lo=1, hi=max_workers(), unit="processes").check("--workers", workers)
    if scheduler is None:
        return
    if threads:
        raise ConfigError("--threads evaluates in this process: it excludes --scheduler")
    if not isinstance(scheduler, str) or not scheduler.strip():
        raise ConfigError(f"--scheduler must be 'local' or tcp://host:port, got {scheduler!r}")
    if scheduler == "local":
        return
    from urllib.parse import urlsplit

    u = urlsplit(scheduler)
    try:
        port = u.port
    except ValueError:
        port = None
    if u.scheme not in _SCHEMES or not u.hostname or port is None or u.path not in ("", "/"):
        raise ConfigError(
            f"--scheduler must be 'local' or scheme://host:port with a scheme of "
            f"{list(_SCHEMES)} and a port number, got {scheduler!r}"
        )
    if u.scheme == "tcp":
        import socket

        try:
            socket.create_connection((u.hostname, port), timeout=5.0).close()
        except OSError as exc:
            raise ConfigError(
                f"--scheduler {scheduler!r}: no Dask scheduler reachable there "
                f"({exc.strerror or exc}); start one (dask scheduler) or use "
                "--scheduler local"
            ) from None


def _ping(i: int) -> int:
    return i


class ProcessExecutor:
    """Evaluate on ``workers`` local processes (default: all cores)."""

    def __init__(self, workers: int | None = None):
        check_executor_args(workers)
        self.workers = workers or os.cpu_count() or 1
        import multiprocessing as mp

        # one BLAS thread per worker (see BLAS_THREAD_VARS); spawned children read
        # these at start-up
        saved = {k: os.environ.get(k) for k in BLAS_THREAD_VARS}
        os.environ.update({k: "1" for k, v in saved.items() if v is None})
        try:
            self._pool = ProcessPoolExecutor(
                self.workers,
                mp_context=mp.get_context("spawn"),
                initializer=_worker_init,
                initargs=(os.getpid(),),
            )
            # start the workers now, while the environment says one thread
            list(self._pool.map(_ping, range(self.workers)))
        finally:
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v

    def map(self, fn: Callable, tasks: Sequence) -> list:
        # one message per worker and generation: a frequency-domain candidate takes a
        # few milliseconds, comparable to a round trip through the pool's queues
        chunk = max(1, math.ceil(len(tasks) / self.workers))
        return list(self._pool.map(fn, tasks, chunksize=chunk))

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)


class DaskExecutor:
    """Evaluate on a Dask cluster: ``address`` of a scheduler (``tcp://host:port``) or
    ``"local"`` for a local cluster (needs the ``[dist]`` extra)."""

    def __init__(self, address: str, workers: int | None = None):
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError:
            raise ConfigError(
                "the Dask backend needs dask[distributed]: pip install -e '.[dist]'"
            ) from None
        check_executor_args(workers, address)
        if address == "local":
            self._cluster = LocalCluster(
                n_workers=workers or 2, threads_per_worker=1, processes=True
            )
            self._client = Client(self._cluster)
        else:
            self._cluster = None
            try:
                self._client = Client(address, timeout=10)
            except (OSError, TimeoutError) as exc:
                raise ConfigError(
                    f"--scheduler {address!r}: cannot connect to a Dask scheduler there: {exc}"
                ) from None
        # a local cluster's worker processes watch this process themselves (Dask's
        # nanny) and end with it; a remote cluster's workers are the cluster's
        self.workers = len(self._client.scheduler_info().get("workers", {})) or 1

    def map(self, fn: Callable, tasks: Sequence) -> list:
        futures = self._client.map(fn, list(tasks), pure=False)
        return self._client.gather(futures)

    def close(self) -> None:
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()


class ThreadExecutor:
    """Evaluate a population in this process, its time-domain runs stepped at once on
    ``workers`` threads (native force path; frequency-domain candidates are evaluated
    one by one, they are too short to gain)."""

    def __init__(self, workers: int | None = None):
        self.workers = workers or os.cpu_count() or 1

    def map(self, fn: Callable, tasks: Sequence) -> list:
        if fn is evaluate:
            return evaluate_many(list(tasks), threads=self.workers)
        return [fn(t) for t in tasks]

    def close(self) -> None:
        pass


def make_executor(workers: int | None = None, scheduler: str | None = None, threads: bool = False):
    """The executor of ``--workers``/``--scheduler``/``--threads`` (checked first:
    :func:`check_executor_args`)."""
    check_executor_args(workers, scheduler or None, threads)
    if scheduler:
        return DaskExecutor(scheduler, workers)
    if threads:
        return ThreadExecutor(workers)
    if workers == 1:
        return SerialExecutor()
    return ProcessExecutor(workers)


# ---------------------------------------------------------------------------- search


@dataclass
class SearchState:
    """A search in progress: pycma's strategy and what the job reports of it. Its
    checkpoint is the journal of its generations (:class:`Journal`), from which
    :func:`_replay` rebuilds it."""

    index: int
    es: Any
    generation: int = 0
    evaluations: int = 0
    best: dict | None = None
    history: list = field(default_factory=list)
    done: bool = False
    stop: dict = field(default_factory=dict)  # why the search ended (pycma's or the budget)
    #: the strategy's runs (with restarts, more than one): popsize, seed, first
    #: evaluation, evaluations and why each ended
    runs: list = field(default_factory=list)


CHECKPOINT = "checkpoint.jsonl"
_JOURNAL_VERSION = 2


class Journal:
    """The job's checkpoint: a JSON-lines file, one line per finished generation
    (its candidates ``X`` as pycma asked them, their objectives ``F``, constraint values
    ``G`` and history rows) and one per finished search, after a header naming the
    format version, the job's digest, the pycma version and the reference values.

    Appending a line per generation costs microseconds, not a pickle of the whole
    strategy; nothing in it is executable. A line cut short by a kill is ignored on
    resume (that generation is evaluated again)."""

    def __init__(self, path: Path):
        self.path = path

    def start(self, digest: str, reference: dict) -> None:
        import cma

        head = {
            "format": "railmj optimise checkpoint",
            "version": _JOURNAL_VERSION,
            "job": digest,
            "cma": cma.__version__,
            "reference": reference,
        }
        atomic_write(self.path, lambda p: p.write_text(json.dumps(head) + "\n"))

    def append(self, record: dict) -> None:
        with self.path.open("a") as f:
            f.write(json.dumps(record) + "\n")
            f.flush()

    def read(self, digest: str) -> tuple[dict, list[dict]]:
        """``(header, records)``; a clear error for another job, format or pycma."""
        import cma

        try:
            lines = self.path.read_text(encoding="utf-8").splitlines()
        except UnicodeDecodeError:
            raise ConfigError(
                f"{self.path} is not a railmj optimise checkpoint (not UTF-8 text): start afresh"
            ) from None
        except OSError as exc:
            raise ConfigError(f"checkpoint {self.path} cannot be read: {exc}") from None
        head = _json_line(lines[0]) if lines else None
        if not isinstance(head, dict):
            head = {}
        if head.get("format") != "railmj optimise checkpoint":
            raise ConfigError(f"{self.path} is not a railmj optimise checkpoint")
        if head.get("version") != _JOURNAL_VERSION:
            raise ConfigError(
                f"{self.path} has checkpoint format version {head.get('version')!r}; this "
                f"railmj reads version {_JOURNAL_VERSION}: start afresh in a new --out folder"
            )
        if head.get("job") != digest:
            raise ConfigError(
                f"{self.path} was written by a different job (the job file changed since): "
                "start afresh in a new --out folder, or restore the original job file"
            )
        if head.get("cma") != cma.__version__:
            raise ConfigError(
                f"{self.path} was written with pycma {head.get('cma')}, this is pycma "
                f"{cma.__version__}: its searches cannot be replayed exactly; start afresh"
            )
        if not isinstance(head.get("reference"), dict):
            raise ConfigError(f"{self.path} has no reference values in its header: start afresh")
        records = []
        for i, line in enumerate(lines[1:], 2):
            rec = _json_line(line)
            if rec is _DAMAGED:
                if i == len(lines):
                    continue  # the last line, cut short by a kill: evaluated again
                raise ConfigError(f"{self.path} line {i} is damaged: start afresh")
            why = _record_problem(rec)
            if why:
                raise ConfigError(f"{self.path} line {i} is damaged ({why}): start afresh")
            records.append(rec)
        return head, records


_DAMAGED = object()


def _json_line(line: str):
    """One journal line as data (JSON only: nothing in it can run), or ``_DAMAGED``."""
    try:
        return json.loads(line)
    except (ValueError, RecursionError):
        return _DAMAGED


def _is_number(v) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def _numbers(v) -> bool:
    return isinstance(v, list) and all(_is_number(x) for x in v)


#: what a journal record's results must carry (what the replay reads), and its check
_RESULT_KEYS = {
    "objective": _is_number,
    "feasible": lambda v: isinstance(v, bool),
    "reason": lambda v: isinstance(v, str),
    "rms": _is_number,
    "x": _numbers,
}


def _record_problem(rec) -> str:
    """Why a journal record is not one railmj wrote ("" if it is well formed)."""
    if not isinstance(rec, dict):
        return f"a record is a table, got {type(rec).__name__}"
    si = rec.get("search")
    if not isinstance(si, int) or isinstance(si, bool) or si < 0:
        return f"search must be a search index, got {si!r}"
    if rec.get("done") is True:
        return "" if isinstance(rec.get("stop", {}), dict) else "stop must be a table"
    X, results = rec.get("X"), rec.get("results")
    if not (isinstance(X, list) and X and all(_numbers(x) for x in X)):
        return "X must be a list of candidates (lists of numbers)"
    if not (isinstance(results, list) and len(results) == len(X)):
        return "results must be a list with one result per candidate of X"
    for r in results:
        if not isinstance(r, dict):
            return "each result must be a table"
        for key, ok in _RESULT_KEYS.items():
            if key not in r or not ok(r[key]):
                return f"a result's {key!r} is missing or malformed"
        if "constraints" in r and not _numbers(r["constraints"]):
            return "a result's 'constraints' must be a list of numbers"
    return ""


def _reference(job: Job, executor) -> dict:
    """Reference values of the default (base) vehicle: grid RMS, per-track RMS."""
    from railmj.core.errors import SimulationError

    ref: dict = {}
    base = job.base
    try:
        if "grid" in job.constraints:
            ref["grid"] = _grid_rms(base, job.constraints["grid"], job.method).tolist()
        if job.objective["kind"] == "P":
            ref["tracks"] = [
                _ride(base, job.method, tr)["rms_lateral_accel"] for tr in job.objective["tracks"]
            ]
    except SimulationError as exc:
        raise ConfigError(
            f"the reference (base) vehicle of the job cannot be evaluated: {exc}"
        ) from None
    return ref


def _progress(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def _job_digest(job: Job) -> str:
    import hashlib

    text = json.dumps(job.resolved(), sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()


def _strategy_run(job: Job, si: int, run: int) -> dict:
    """Population, seed and start of run ``run`` of search ``si`` (0: the first; each
    restart doubles the population and takes the next seed, IPOP-CMA-ES)."""
    seed = job.searches[si].seed or job.cma["seed"]
    return {"run": run, "popsize": int(job.cma["popsize"]) * 2**run, "seed": int(seed) + run}


def _new_strategy(job: Job, si: int, run: int = 0, budget: int | None = None):
    """pycma's strategy for run ``run`` of search ``si`` with ``budget`` evaluations
    left (default the whole ``max_evals``). The first run starts from the parameters'
    initial values (or mid-range); a restart from a point drawn uniformly in the
    normalised box with its own seed, so that it leaves the basin the last run ended in."""
    import cma

    params = job.searches[si].parameters
    opts = job.cma
    spec = _strategy_run(job, si, run)
    if run == 0:
        x0 = [p.to_unit(p.initial) if p.initial is not None else 0.5 for p in params]
    else:
        x0 = np.random.default_rng([spec["seed"], run]).uniform(0.0, 1.0, len(params)).tolist()
    # pycma needs at least two variables; a one-parameter search gets an inert second
    # coordinate (it affects nothing and is dropped from every candidate)
    x0 = x0 + [0.5] if len(params) == 1 else x0
    # pycma seeds NumPy's global generator from its seed: a search is a pure function of
    # the job and the objective values it is told
    return cma.CMAEvolutionStrategy(
        x0,
        float(opts["sigma0"]),
        {
            "bounds": [0.0, 1.0],
            "seed": spec["seed"],
            "popsize": spec["popsize"],
            "verbose": -9,
            "tolx": float(opts["tolx"]),
            "maxfevals": int(opts["max_evals"]) if budget is None else int(budget),
        },
    )


def _new_state(job: Job, si: int) -> SearchState:
    return SearchState(si, _new_strategy(job, si), runs=[{**_strategy_run(job, si, 0), "start": 0}])


def _restarts(job: Job, si: int) -> int:
    r = job.searches[si].restarts
    return int(job.cma["restarts"] if r is None else r)


def _go_on(job: Job, state: SearchState) -> bool:
    """At a generation boundary: whether the search asks another generation. A run that
    stopped before the budget, with restarts left, gives way to a restart (a new
    strategy); otherwise the search ends (``state.done``, ``state.stop``: pycma's reason,
    or the budget). A restart needs room for one whole generation of its population and
    stops where its last whole generation fits, so ``max_evals`` holds for the search.
    The same decision on resume, so a replay restarts where the run did."""
    budget = int(job.cma["max_evals"])
    stop = state.es.stop()
    if not stop and state.evaluations + state.runs[-1]["popsize"] <= budget:
        return True
    why = (
        {k: (v if isinstance(v, int | float | str) else repr(v)) for k, v in stop.items()}
        if stop
        else {"max_evals": budget}
    )
    last = state.runs[-1]
    last["evaluations"] = state.evaluations - last["start"]
    last["stop"] = why
    run = len(state.runs)
    spec = _strategy_run(job, state.index, run)
    # whole generations of the new population that the budget still holds
    left = (budget - state.evaluations) // spec["popsize"] * spec["popsize"]
    if stop and left > 0 and run <= _restarts(job, state.index):
        state.es = _new_strategy(job, state.index, run, left)
        state.runs.append({**spec, "start": state.evaluations})
        return True
    state.done, state.stop = True, why
    return False


def _tell(es, X, results, ng: int) -> None:
    F = [r["objective"] for r in results]
    if ng:
        with warnings.catch_warnings():
            # pycma's constraint handler offers an optional convergence tracker
            # (moarchiving) it does not need; its notice is not the user's business
            warnings.filterwarnings("ignore", message=".*moarchiving")
            # and a notice of its multiplier update when objective and constraints
            # differ in scale by orders of magnitude (an element objective in N/m
            # against RMS ratios): the augmented Lagrangian adapts to it
            warnings.filterwarnings("ignore", message=r"iqr\(f\), iqr\(G\)")
            es.tell(X, F, constraints_values=[r["constraints"] for r in results])
    else:
        es.tell(X, F)


def _record(job: Job, state: SearchState, results: Sequence[Mapping]) -> list[dict]:
    """Add a generation's results to the state's history and best; the new rows."""
    search = job.searches[state.index]
    state.generation += 1
    rows = []
    for r in results:
        state.evaluations += 1
        row = {
            "search": search.name,
            "generation": state.generation,
            "evaluation": state.evaluations,
            "objective": r["objective"],
            "rms": r["rms"],
            "feasible": r["feasible"],
            "reason": r["reason"],
            **{p.path: v for p, v in zip(search.parameters, r["x"], strict=True)},
        }
        rows.append(row)
        state.history.append(row)
        if r["feasible"] and (state.best is None or r["objective"] < state.best["objective"]):
            state.best = {**row, "x": list(r["x"]), "constraints": list(r.get("constraints", []))}
    return rows


def _replay(job: Job, si: int, records: Sequence[Mapping], ng: int) -> SearchState:
    """Rebuild a search from its journal records: a new strategy asked and told the
    recorded generations again (it must ask exactly the recorded candidates)."""
    state = _new_state(job, si)
    for rec in records:
        if not _go_on(job, state):
            if rec.get("done"):
                break
            raise ConfigError(
                f"the checkpoint of search {job.searches[si].name!r} cannot be replayed "
                f"(the search ends after generation {state.generation} here, the checkpoint "
                "goes on): start afresh"
            )
        if rec.get("done"):
            raise ConfigError(
                f"the checkpoint of search {job.searches[si].name!r} cannot be replayed "
                f"(it ended after generation {state.generation}, the replay goes on): "
                "start afresh"
            )
        X = state.es.ask()
        if not np.array_equal(np.asarray(X), np.asarray(rec["X"])):
            raise ConfigError(
                f"the checkpoint of search {job.searches[si].name!r} cannot be replayed "
                f"(generation {state.generation + 1} asks other candidates): start afresh"
            )
        results = rec["results"]
        _tell(state.es, X, results, ng)
        _record(job, state, results)
    return state


def run_search(
    job: Job,
    si: int,
    state: SearchState | None,
    executor,
    reference: dict,
    journal: Journal | None,
    log: Callable[[str], None],
    clock: _Clock | None = None,
) -> SearchState:
    search = job.searches[si]
    params = search.parameters
    opts = job.cma
    ng = _n_constraints(job, reference)
    state = state if state is not None else _new_state(job, si)
    clock = clock if clock is not None else _Clock(time.perf_counter())
    while not state.done:
        if not _go_on(job, state):
            if journal is not None:
                journal.append({"search": si, "done": True, "stop": state.stop})
            break
        es = state.es
        X = es.ask()
        phys = [
            [p.to_physical(u) for p, u in zip(params, x[: len(params)], strict=True)] for x in X
        ]
        tasks = [
            {
                "config": candidate_config(job.base, search.overrides, params, xp),
                "x": xp,
                "objective": job.objective,
                "method": job.method,
                "constraints": job.constraints,
                "reference": reference,
                "n_constraints": ng,
            }
            for xp in phys
        ]
        results = executor.map(evaluate, tasks)
        _tell(es, X, results, ng)
        _record(job, state, results)
        if journal is not None:
            keep = ("objective", "constraints", "feasible", "reason", "rms", "x")
            journal.append(
                {
                    "search": si,
                    "X": [list(map(float, x)) for x in X],
                    "results": [{k: r[k] for k in keep if k in r} for r in results],
                }
            )
        clock.evaluations += len(results)
        budget = int(opts["max_evals"])
        left = max(budget - state.evaluations, 0)
        later = sum(1 for k in range(si + 1, len(job.searches)) if k not in clock.finished)
        best = f"{state.best['objective']:.6g}" if state.best else "none feasible yet"
        nfeas = sum(r["feasible"] for r in results)
        run = f"  run {len(state.runs)}" if len(state.runs) > 1 else ""
        log(
            f"[{search.name}] search {si + 1}/{len(job.searches)}{run}  gen {state.generation:3d}  "
            f"evals {state.evaluations:5d}  best {best}  feasible {nfeas}/{len(results)}  "
            f"elapsed {clock.elapsed():.0f} s  left <= {clock.time_for(left):.0f} s (search), "
            f"<= {clock.time_for(left + later * budget):.0f} s (job)"
        )
    return state


@dataclass
class _Clock:
    """A job's progress: its start, the evaluations of this session and the searches
    already finished (from the checkpoint); the time left is at the session's rate."""

    start: float
    evaluations: int = 0
    finished: set = field(default_factory=set)

    def elapsed(self) -> float:
        return time.perf_counter() - self.start

    def time_for(self, evaluations: int) -> float:
        rate = self.evaluations / max(self.elapsed(), 1e-9)
        return evaluations / rate if rate > 0 else float("nan")


def run_job(
    job: Job | str | Path | Mapping,
    out: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    threads: bool = False,
    resume: bool = False,
    log: Callable[[str], None] = _progress,
    replay: bool = True,
) -> dict:
    """Run every search of ``job``; write the outputs to ``out`` (see ``railmj optimise``).

    Worker processes are started with ``spawn``: a script that calls this with
    ``workers`` other than 1 must guard its entry point with
    ``if __name__ == "__main__":`` (the usual multiprocessing rule).
    """
    job = job if isinstance(job, Job) else load_job(job)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    # pycma takes ~1 s to import (it pulls in scipy.stats and matplotlib): do it while
    # the workers start and the reference is evaluated
    importer = threading.Thread(target=importlib.import_module, args=("cma",), daemon=True)
    importer.start()
    journal = Journal(out / CHECKPOINT)
    digest = _job_digest(job)
    t0 = time.perf_counter()
    executor = make_executor(workers, scheduler, threads)
    try:
        importer.join()
        states: list[SearchState | None] = [None] * len(job.searches)
        if resume and journal.path.is_file():
            head, records = journal.read(digest)
            reference = head["reference"]
            ng = _n_constraints(job, reference)
            for si in range(len(job.searches)):
                mine = [r for r in records if r.get("search") == si]
                if mine:
                    states[si] = _replay(job, si, mine, ng)
            n = sum(s.evaluations for s in states if s)
            log(f"resuming from {journal.path} ({n} evaluations)")
        else:
            if resume:
                log(f"no checkpoint in {out}: starting afresh")
            reference = _reference(job, executor)
            journal.start(digest, reference)
        atomic_write(out / "job.toml", lambda p: p.write_text(to_toml(job.resolved())))
        # the base vehicle's assessments first: a bad output name fails now, not at the end
        ref_assess = _assess_one({"config": tree_copy(job.base), "assess": job.assess})
        clock = _Clock(t0, finished={i for i, st in enumerate(states) if st and st.done})
        for si in range(len(job.searches)):
            if states[si] is not None and states[si].done:
                continue
            states[si] = run_search(job, si, states[si], executor, reference, journal, log, clock)
            clock.finished.add(si)
        assessed = _assess_all(job, states, executor, log)
        if job.assess:
            assessed[None] = ref_assess
    finally:
        executor.close()
    wall = time.perf_counter() - t0
    return _write_outputs(job, states, reference, out, wall, replay, log, assessed)


def _assess_all(job: Job, states, executor, log) -> dict:
    """The assessments of every search's best design (key: search index), evaluated on
    the job's executor."""
    if not job.assess:
        return {}
    keys: list = []
    tasks = []
    for si, (st, search) in enumerate(zip(states, job.searches, strict=True)):
        if st.best is not None:
            keys.append(si)
            cfg = candidate_config(job.base, search.overrides, search.parameters, st.best["x"])
            tasks.append({"config": cfg, "assess": job.assess})
    t = time.perf_counter()
    res = executor.map(_assess_one, tasks)
    took = time.perf_counter() - t
    log(f"assessed {len(tasks)} designs ({', '.join(job.assess)}) in {took:.0f} s")
    return dict(zip(keys, res, strict=True))


def _n_constraints(job: Job, reference: Mapping) -> int:
    n = len(np.asarray(reference.get("grid", [])).ravel()) if "grid" in job.constraints else 0
    n += len(job.constraints.get("stability", {}).get("conicities", []))
    return n + len(job.constraints.get("static_stiffness", {}))


def _constraint_table(job: Job, g: Sequence[float]) -> list[dict]:
    """The constraint values ``g`` (<= 0 feasible) of a design by name, with the
    measured value, its limit and the margin (limit side positive)."""
    rows = []
    k = 0
    grid = job.constraints.get("grid")
    if grid:
        for i, V in enumerate(grid["speeds"]):
            for j, lam in enumerate(grid["conicities"]):
                lim = float(grid["max_ratio"][i][j])
                rows.append(
                    {
                        "name": f"grid rms ratio at {V:g} m/s, conicity {lam:g}",
                        "value": g[k] + lim,
                        "limit": lim,
                        "unit": "- (RMS / base vehicle's RMS, at most)",
                        "margin": -g[k],
                    }
                )
                k += 1
    st = job.constraints.get("stability")
    if st:
        for lam in st["conicities"]:
            rows.append(
                {
                    "name": f"least damping ratio up to {st['up_to_speed']:g} m/s, "
                    f"conicity {lam:g}",
                    "value": st["min_damping"] - g[k],
                    "limit": st["min_damping"],
                    "unit": "- (at least)",
                    "margin": -g[k],
                }
            )
            k += 1
    for site, lim in job.constraints.get("static_stiffness", {}).items():
        rows.append(
            {
                "name": f"static stiffness of {site}",
                "value": (g[k] + 1.0) * lim["max"],
                "limit": lim["max"],
                "unit": f"{lim['unit']} (at most)",
                "margin": -g[k],
            }
        )
        k += 1
    return rows


def _file_name(search_name: str) -> str:
    """``best_<search>.toml`` with anything but letters, digits and ``._+=-`` as ``_``."""
    import re

    return re.sub(r"[^A-Za-z0-9._+=-]+", "_", f"best_{search_name}").rstrip("_") + ".toml"


def _write_outputs(
    job: Job,
    states,
    reference,
    out: Path,
    wall: float,
    replay: bool,
    log,
    assessed: Mapping | None = None,
) -> dict:
    assessed = assessed or {}
    rows = []
    for si, (st, search) in enumerate(zip(states, job.searches, strict=True)):
        best = st.best
        entry = {
            "search": search.name,
            "evaluations": st.evaluations,
            "generations": st.generation,
            "stop": st.stop,
            "feasible": best is not None,
        }
        if _restarts(job, si):
            entry["runs"] = [dict(r) for r in st.runs]
        if job.sweep:
            entry["group"] = search.group
            entry["sweep"] = dict(search.sweep)
        if best is not None:
            entry["objective"] = best["objective"]
            entry["rms"] = best["rms"]
            entry["parameters"] = {
                p.path: {"value": v, "unit": p.unit}
                for p, v in zip(search.parameters, best["x"], strict=True)
            }
            if best.get("constraints"):
                table = _constraint_table(job, best["constraints"])
                entry["constraints"] = table
                entry["binding_constraint"] = min(table, key=lambda r: r["margin"])
            if si in assessed:
                entry["assess"] = assessed[si]
            cfg = candidate_config(job.base, search.overrides, search.parameters, best["x"])
            table = _vehicle_table(cfg, {})
            for site, sus in table["suspension"].items():
                if str(sus.get("layout", "")).startswith("GN"):
                    vals = {k: v for k, v in sus.items() if k != "layout"}
                    net = layout(sus["layout"], **vals)
                    entry.setdefault("collapsed_layouts", {})[site] = collapsed_layout(
                        net, search.static or "ky"
                    )
            if len(entry.get("collapsed_layouts", {})) == 1:
                entry["collapsed_layout"] = next(iter(entry["collapsed_layouts"].values()))
            name = _file_name(search.name)
            atomic_write(out / name, lambda p, c=cfg: p.write_text(to_toml(c)))
            entry["vehicle_config"] = name
        rows.append(entry)
    feasible = [r for r in rows if r["feasible"]]
    feasible.sort(key=lambda r: r["objective"])
    first = next((r for r in rows if r["feasible"]), None)
    for rank, r in enumerate(feasible, 1):
        r["rank"] = rank
        if first is not None and first["objective"] > 0:
            r["improvement_over_first_search"] = 1.0 - r["objective"] / first["objective"]
    summary = {
        "job": job.name,
        "method": job.method,
        "objective": job.objective["kind"],
        "wall_time": wall,
        "reference": reference,
        "searches": rows,
        "ranking": [r["search"] for r in feasible],
        "units": {"objective": _objective_unit(job), "wall_time": "s"},
    }
    if job.sweep:
        summary["sweep"] = {k: {"values": v["values"], **_unit_of(v)} for k, v in job.sweep.items()}
    if None in assessed:
        summary["reference_assess"] = assessed[None]
    _write_search_table(job, rows, out)
    # history CSV
    keys: list[str] = []
    for st in states:
        for row in st.history:
            for k in row:
                if k not in keys:
                    keys.append(k)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=keys)
    w.writeheader()
    for st in states:
        for row in st.history:
            w.writerow(row)
    atomic_write(out / "history.csv", lambda p: p.write_text(buf.getvalue()))
    if replay and feasible:
        try:
            _write_recording(job, states, feasible[0], out)
            summary["recording"] = "optimise.rrd"
        except RailmjError as exc:  # a replay failure must not lose the results
            summary["recording_error"] = str(exc)
            log(f"recording skipped: {exc}")
    write_json(out / "summary.json", summary)
    return summary


def _objective_unit(job: Job) -> str:
    kind = job.objective["kind"]
    if kind == "rms":
        return "m/s^2"
    if kind == "element":
        target = _expand(job.objective["parameter"], _sites_of(job.base))
        units = {p.unit for se in job.searches for p in se.parameters if p.path == target}
        return units.pop() if len(units) == 1 else "the element's unit"
    if kind == "P":
        return "- (relative to the base vehicle)"
    return "see the job"


def _flat(prefix: str, value, out: dict) -> None:
    if isinstance(value, Mapping):
        for k, v in value.items():
            _flat(f"{prefix}.{k}" if prefix else str(k), v, out)
    else:
        out[prefix] = value


def _write_search_table(job: Job, rows: Sequence[Mapping], out: Path) -> None:
    """``searches.csv``: one row per search (sweep values, result, binding constraint,
    collapsed layout, parameters, assessments), for tables and plots."""
    table = []
    for r in rows:
        row: dict = {"search": r["search"]}
        if job.sweep:
            row["group"] = r["group"]
            for k, v in r["sweep"].items():
                row[k] = v
        row.update(
            {
                "feasible": r["feasible"],
                "objective": r.get("objective", ""),
                "rms": r.get("rms", ""),
                "evaluations": r["evaluations"],
                "stop": ";".join(f"{k}={v}" for k, v in r["stop"].items()),
            }
        )
        if "binding_constraint" in r:
            b = r["binding_constraint"]
            row["binding_constraint"] = b["name"]
            row["binding_margin"] = b["margin"]
        if "collapsed_layout" in r:
            row["collapsed_layout"] = r["collapsed_layout"]
        for path, pv in r.get("parameters", {}).items():
            row[f"{path} [{pv['unit']}]"] = pv["value"]
        _flat("assess", r.get("assess", {}), row)
        table.append(row)
    keys: list[str] = []
    for row in table:
        keys += [k for k in row if k not in keys]
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=keys)
    w.writeheader()
    w.writerows(table)
    atomic_write(out / "searches.csv", lambda p: p.write_text(buf.getvalue()))


def _write_recording(job: Job, states, best_row: Mapping, out: Path) -> None:
    from railmj.io.recording import convergence_part
    from railmj.io.run_recording import record_run
    from railmj.sim.simulate import simulate

    hist = {}
    for st, search in zip(states, job.searches, strict=True):
        if not st.history:
            continue
        obj = np.array([h["objective"] for h in st.history], dtype=float)
        obj[obj >= PENALTY] = np.nan
        best = np.fmin.accumulate(np.where(np.isnan(obj), np.inf, obj))
        best[np.isinf(best)] = np.nan
        hist[f"{search.name}/objective"] = obj
        hist[f"{search.name}/best"] = best
    n = max(len(v) for v in hist.values())
    padded = {k: np.concatenate([v, np.full(n - len(v), np.nan)]) for k, v in hist.items()}
    padded["evaluations"] = np.arange(1, n + 1)
    conv = convergence_part(padded, x_key="evaluations")
    si = [s.name for s in job.searches].index(best_row["search"])
    search = job.searches[si]
    cfg = candidate_config(job.base, search.overrides, search.parameters, states[si].best["x"])
    sim = cfg.setdefault("simulation", {})
    sim["duration"] = min(float(sim.get("duration", 30.0)), 20.0)
    sim["settle"] = min(float(sim.get("settle", 5.0)), 0.5 * sim["duration"])
    sim["metrics_window"] = []
    result = simulate(cfg)
    record_run(
        result,
        out / "optimise.rrd",
        extra_parts=[conv],
        meta={"job": job.name, "best design": best_row["search"]},
    )
