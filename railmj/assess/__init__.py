"""Nonlinear re-check of a vehicle design against the acceptance checks.

``railmj assess CONFIG`` takes a run config or a tuned vehicle config (an optimiser's
``best_<search>.toml``) and runs the design through the acceptance set of
``docs/acceptance.md``, with real wheel and rail profiles and saturating creep unless
the config chooses the contact itself:

* **ride**: RMS floor accelerations against speed (time-domain runs over the config's
  irregular track at every speed of the sweep; the linearised vehicle's frequency-domain
  value beside each for comparison), the PSD of the ride points' accelerations, and a
  spectrogram at 33.5 and 40 m/s;
* **peak counting**: the distribution of lateral acceleration peaks (percentage above
  each level in g) against an acceptance line the user supplies;
* **curve transition**: Y, Q and Y/Q of the leading wheels and the track-shift force
  through a tight curve with its transitions;
* **kink**: the track-shift force (2 m sliding mean after a 20 Hz low-pass) against
  ``10 kN + P/3`` and Y/Q against 0.8 and Nadal's flange-climb value across a lateral
  kink in a steady curve;
* **stability**: the sliding RMS of every wheelset's sum of guiding forces at the
  highest speed of the sweep, band-passed around the hunting frequency, and the linear
  critical speed;
* **track friendliness**: Tγ and the RCF damage index per wheel in steady curves of
  several radii, and their change against the default vehicle of the same kind.

The signal processing is :mod:`railmj.assess.acceptance`'s, the runs are
:func:`railmj.sim.simulate.simulate`'s and their summaries :mod:`railmj.sim.metrics`'s; this
module chooses the cases, runs them and collects every number with its unit, limit
and verdict (:func:`assess`). An unstable design (linear critical speed below the
highest sweep speed, or a run that diverges or stops with a wheel lift) is reported as
unstable, with the reason, and never as numbers.
"""

from __future__ import annotations

import copy
import math
import re
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from railmj.assess import acceptance as acc
from railmj.core.errors import ConfigError, DataFileNotFoundError, ParameterError, SimulationError

__all__ = [
    "ASSESS_FILES",
    "ASSESS_SCHEMA",
    "PARTS",
    "Plan",
    "assess",
    "flange_angle",
    "peak_check",
    "prepare",
    "read_acceptance_line",
    "wheel_force_checks",
    "write_assessment",
]

#: the files of an assessment's output folder
ASSESS_FILES = ("assessment.json", "assessment.npz", "assessment_config.toml")

#: the parts of an assessment (``--only``)
PARTS = ("ride", "peaks", "curve", "kink", "stability", "friendliness")

#: ride sweep speeds [m/s]: 20 to 100 mph in steps of 10 mph (rounded to 0.1 m/s),
#: with 33.5 m/s (the four-axle vehicle's top speed) and 40 m/s in place of 40.2
DEFAULT_SPEEDS = [8.9, 13.4, 17.9, 22.4, 26.8, 31.3, 33.5, 35.8, 40.0, 44.7]
#: speeds of the spectrograms [m/s] (added to the sweep)
SPECTROGRAM_SPEEDS = (33.5, 40.0)

#: straight track ahead of the front wheelset at the start of a curve case [m]: every
#: wheelset starts on straight track, at rest, and the front one enters the transition
#: within the first second, the part of the run whose accelerations the time-step
#: check compares (:func:`railmj.sim.simulate.choose_timestep`; on a quiet straight it
#: would compare rounding noise)
LEAD_IN = 2.0

#: the quick variant (``--quick``): what is shortened, and to what
QUICK = {
    "distance": 200.0,  # m of track assessed per ride run (full: assess.distance)
    "settle_distance": 50.0,  # m before it
    "settle_time": 2.0,  # s, at least
    "psd_segment": 4.0,  # s
    "spectrogram_segment": 1.0,  # s
    "curve_steady": 40.0,  # m of steady curve in the curve-transition case
    "friendliness_decay": 1.5,  # s after the rear wheelset enters the steady curve
    "friendliness_window": 2.0,  # s of steady curving averaged
    "critical_speed_step": 4.0,  # m/s
    "kink_into_curve": 110.0,  # m of steady curve before the kink, at most
    "friendliness_radii": "the first and the last",
}
FULL = {
    "settle_time": 5.0,
    "psd_segment": 10.0,
    "spectrogram_segment": 2.0,
    "friendliness_decay": 3.0,
    "friendliness_window": 5.0,
    "critical_speed_step": 2.0,
}


def _schema() -> dict:
    from railmj.core.schema import Choice, Num, NumList

    speed = Num("m/s", lo=0.5, hi=200.0)
    radius = Num("m", lo=50.0, hi=1e5)
    cant = Num("m", lo=0.0, hi=0.2)
    return {
        "speeds": NumList(speed, default=list(DEFAULT_SPEEDS), min_length=1, max_length=50),
        "distance": Num("m", default=1000.0, lo=150.0, hi=1e5),
        "settle_distance": Num("m", default=100.0, lo=0.0, hi=1e4),
        "ride": {"method": Choice(("time",), default="time")},
        "peak_counting": {
            "levels": NumList(
                Num("g", lo=0.0, hi=2.0),
                default=[round(0.01 * k, 2) for k in range(1, 16)],
                min_length=1,
                max_length=200,
            ),
            "hysteresis": Num("g", default=0.005, lo=0.0, hi=0.5),
            "lowpass": Num("Hz", default=10.0, lo=0.0, hi=200.0),
            "speed": Num("m/s", default="auto", auto=True, lo=0.5, hi=200.0),
        },
        "curve": {
            "radius": Num("m", default=200.0, lo=50.0, hi=1e5),
            "cant_height": Num("m", default=0.100, lo=0.0, hi=0.2),
            "speed": Num("m/s", default=18.0, lo=0.5, hi=200.0),
            "transition": Num("m", default=40.0, lo=1.0, hi=1e4),
            "steady": Num("m", default=100.0, lo=10.0, hi=1e4),
            "yq_limit": Num("-", default="auto", auto=True, lo=0.1, hi=5.0),
        },
        "kink": {
            "radius": Num("m", default=600.0, lo=50.0, hi=1e5),
            "cant_height": Num("m", default=0.128, lo=0.0, hi=0.2),
            "speed": Num("m/s", default=33.5, lo=0.5, hi=200.0),
            "amplitude": Num("m", default=0.0117, lo=0.0, lo_open=True, hi=0.05),
            "length": Num("m", default=6.0, lo=0.5, hi=100.0),
            "start": Num("m", default=300.0, lo=150.0, hi=1e4),
            "yq_limit": Num("-", default=0.8, lo=0.1, hi=5.0),
        },
        "stability": {
            "half_width": Num("Hz", default=2.0, lo=0.1, hi=10.0),
            "critical_speed_max": Num("m/s", default="auto", auto=True, lo=1.0, hi=500.0),
        },
        "friendliness": {
            "radii": NumList(radius, default=[300.0, 600.0, 1000.0, 2000.0], min_length=1),
            "cant_heights": NumList(cant, default=[0.150, 0.150, 0.150, 0.085], min_length=1),
            "speeds": NumList(speed, default=[17.9, 26.8, 31.3, 33.5], min_length=1),
        },
    }


#: the ``[assess]`` table of a config (checked by :func:`railmj.core.schema.validate`;
#: ``peak_counting.line`` by :func:`railmj.assess.acceptance.validate_acceptance_line`)
ASSESS_SCHEMA = None  # built on first use (railmj.core.schema is imported lazily)


def _assess_schema() -> dict:
    global ASSESS_SCHEMA
    if ASSESS_SCHEMA is None:
        ASSESS_SCHEMA = _schema()
    return ASSESS_SCHEMA


# --------------------------------------------------------------------- acceptance line


def _line_error(where: str, exc: Exception, rows: Sequence[int] | None = None) -> ParameterError:
    msg = str(exc)
    if rows is not None:
        msg = re.sub(r"pair (\d+)", lambda m: f"pair {m[1]} (line {rows[int(m[1])]})", msg)
    return ParameterError(f"{where}: {msg}")


def check_acceptance_line(line: Any, where: str) -> list[tuple[float, float]]:
    """``line`` ``[[level_g, max_percent], ...]`` checked (levels rising, allowed
    percentages not rising), else :class:`ParameterError` starting with ``where``."""
    try:
        return acc.validate_acceptance_line(line)
    except ParameterError as exc:
        raise _line_error(where, exc) from None


def read_acceptance_line(path: str | Path) -> list[tuple[float, float]]:
    """An acceptance line from a CSV file: one ``level_g,max_percent`` pair per line
    (levels in g, allowed percentages of peaks above the level in %), an optional
    header line, ``#`` comments. Checked as :func:`check_acceptance_line`; errors name
    the file and the line."""
    from railmj.core.paths import input_file

    p = input_file(path, "--acceptance-line")
    try:
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"--acceptance-line {str(p)!r} is not UTF-8 text: {exc}") from None
    where = f"--acceptance-line {str(p)!r}"
    pairs, rows = [], []
    for no, raw in enumerate(text.splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        cells = [c.strip() for c in line.split(",")]
        try:
            vals = [float(c) for c in cells]
        except ValueError:
            if not pairs and not rows and re.search("[A-Za-z]", line):  # a header line
                rows.append(0)
                continue
            raise ParameterError(
                f"{where} line {no}: expected two numbers level_g,max_percent [g, %], got {raw!r}"
            ) from None
        if len(vals) != 2:
            raise ParameterError(
                f"{where} line {no}: expected two numbers level_g,max_percent [g, %], got {raw!r}"
            )
        pairs.append(vals)
        rows.append(no)
    rows = [r for r in rows if r]
    if not pairs:
        raise ParameterError(f"{where}: no (level_g, max_percent) pair in the file")
    try:
        return acc.validate_acceptance_line(pairs)
    except ParameterError as exc:
        raise _line_error(where, exc, rows) from None


# ------------------------------------------------------------------------------ plan


@dataclass
class Plan:
    """A checked assessment: the run config (contact decided), the ``[assess]``
    settings, and what the checks need of the vehicle."""

    run_config: dict
    settings: dict
    params: dict
    kind: str
    contact: dict
    flange: dict
    mu: float
    axle_loads: dict[str, float]
    wheelsets: list[dict]
    ride_points: list[str]
    mass: float
    span: float
    source: str = ""
    line_source: str | None = None
    notes: list[str] = field(default_factory=list)


def _contact_given(config: Mapping) -> dict:
    """The contact keys the config itself sets: its ``vehicle.contact`` table and, for
    a vehicle file of one's own, that file's ``contact`` table."""
    from railmj.core.tables import deep_merge, load_toml

    veh = config.get("vehicle") or {}
    given: dict = {}
    file = veh.get("file") if isinstance(veh, Mapping) else None
    if isinstance(file, str):
        try:
            given = dict(load_toml(file, "vehicle.file").get("contact") or {})
        except DataFileNotFoundError:
            given = {}  # resolve_config names the missing file
    table = veh.get("contact") if isinstance(veh, Mapping) else None
    if isinstance(table, Mapping):
        given = deep_merge(given, dict(table))
    return given


def flange_angle(params: Mapping) -> dict:
    """The flange angle of Nadal's limit for a resolved vehicle table.

    With profile contact: the steepest slope of the wheel profile's flange face, the
    running side of the flange between its tip and the tread (the profile's spline,
    :attr:`railmj.contact.profiles.Profile.dense`, sampled every 0.02 mm); also the
    largest contact angle the wheel reaches in its contact table with the rail
    (informative). With linear contact there is no flange geometry: 70°.
    """
    contact = params["contact"]
    if contact.get("kind", "linear") != "profiles":
        return {
            "value": math.radians(70.0),
            "degrees": 70.0,
            "unit": "rad",
            "source": "70 deg: linear contact has no flange geometry",
        }
    from railmj.contact.profiles import load_profile

    pc = contact["profiles"]
    wheel = load_profile(pc["wheel"], "wheel", params.get("_dir"), "vehicle.contact.profiles.wheel")
    d = wheel.dense
    face = (d["y"] > wheel.flange_tip) & (d["y"] < 0.0)
    gamma = float(np.max(d["angle"][face]))
    return {
        "value": gamma,
        "degrees": math.degrees(gamma),
        "unit": "rad",
        "source": f"steepest slope of the {wheel.name} wheel's flange face",
        "y_at_max_m": float(d["y"][face][int(np.argmax(d["angle"][face]))]),
    }


def _table_max_contact_angle(veh) -> float | None:
    """Largest contact angle [rad] in the profile contact table (None: linear)."""
    if veh.contact_kind != "profiles":
        return None
    tab = veh.wheelsets[0].contact.table
    st = tab.at(tab.y)
    return float(np.nanmax(st.contact_angle))


def _merge_assess(raw: dict, line: Sequence | None, line_source: str | None) -> dict:
    from railmj.core.schema import validate

    table = raw.get("assess", {})
    if not isinstance(table, Mapping):
        raise ConfigError(f"assess must be a table, got {table!r}")
    table = copy.deepcopy(dict(table))
    pk = table.get("peak_counting", {})
    if not isinstance(pk, Mapping):
        raise ConfigError(f"assess.peak_counting must be a table, got {pk!r}")
    pk = dict(pk)
    cfg_line = pk.pop("line", None)
    table["peak_counting"] = pk
    settings = validate(table, _assess_schema(), "assess.")
    if cfg_line is not None:
        settings["peak_counting"]["line"] = check_acceptance_line(
            cfg_line, "assess.peak_counting.line"
        )
        settings["peak_counting"]["line_source"] = "assess.peak_counting.line"
    if line is not None:  # the command line wins
        settings["peak_counting"]["line"] = [tuple(p) for p in line]
        settings["peak_counting"]["line_source"] = line_source or "--acceptance-line"
    settings["peak_counting"].setdefault("line", None)
    settings["peak_counting"].setdefault("line_source", None)
    fr = settings["friendliness"]
    n = {len(fr["radii"]), len(fr["cant_heights"]), len(fr["speeds"])}
    if len(n) != 1:
        raise ConfigError(
            "assess.friendliness.radii [m], cant_heights [m] and speeds [m/s] must have "
            f"the same length, got {len(fr['radii'])}, {len(fr['cant_heights'])} and "
            f"{len(fr['speeds'])} values"
        )
    return settings


def prepare(
    config: Mapping,
    *,
    acceptance_line: Sequence | None = None,
    line_source: str | None = None,
    source: str = "",
) -> Plan:
    """Check a config for an assessment before anything runs: the ``[assess]`` table,
    the run config (the contact decided: profiles, Polach, μ = 0.32 unless the config
    sets them), the vehicle (built once: profiles loaded, static loads solved) and the
    ride track (long enough for the sweep). Bad input raises a
    :class:`~railmj.core.errors.RailmjError` naming the field, the value and the unit."""
    from railmj.sim.runconfig import resolve_config
    from railmj.track import make_track
    from railmj.vehicles import build_vehicle

    if not isinstance(config, Mapping):
        raise ConfigError(f"an assessment config must be a table, got {type(config).__name__}")
    raw = copy.deepcopy(dict(config))
    settings = _merge_assess(raw, acceptance_line, line_source)
    notes = []
    for key in ("assess", "output", "method"):
        if raw.pop(key, None) is not None and key == "method":
            notes.append("the config's method is not used: the assessment runs in the time domain")
    given = _contact_given(raw)
    veh = raw.setdefault("vehicle", {})
    if not isinstance(veh, Mapping):
        raise ConfigError(f"vehicle must be a table, got {veh!r}")
    contact = veh.setdefault("contact", {})
    if not isinstance(contact, Mapping):
        raise ConfigError(f"vehicle.contact must be a table, got {contact!r}")
    decided = {}
    if "kind" not in given:
        contact["kind"] = "profiles"
        decided["kind"] = "profiles"
    kind_c = contact.get("kind", given.get("kind"))
    if kind_c == "profiles" and "law" not in (given.get("profiles") or {}):
        contact.setdefault("profiles", {})["law"] = "polach"
        decided["profiles.law"] = "polach"
    if "mu" not in given:
        contact["mu"] = 0.32
        decided["mu"] = 0.32
    rc = resolve_config(raw)
    params = rc.vehicle
    sim = rc.simulation
    vehicle = build_vehicle(params, rc.speed, 1e-3, "rk4")
    track = make_track(rc.track)
    if rc.track.get("kind") in ("curve", "kink"):
        raise ConfigError(
            "the ride sweep runs on the config's irregular track (random, erri-low, "
            f"erri-high, fra-N, measured, or a sum with one), got track.kind = "
            f"{rc.track.get('kind')!r}"
        )
    loads = vehicle.static_wheel_loads()
    stations = [b.station for b in vehicle.bodies.values()]
    span = float(max(stations) - min(stations))
    wheelsets = [
        {"name": ws.name, "wheels": list(ws.wheels), "station": float(ws.body.station)}
        for ws in vehicle.wheelsets
    ]
    c = params["contact"]
    contact_info = {
        "kind": c.get("kind", "linear"),
        "mu": float(c["mu"]),
        "decided_by_assessment": decided,
    }
    if contact_info["kind"] == "profiles":
        pc = c["profiles"]
        contact_info.update(wheel=pc["wheel"], rail=pc["rail"], law=pc["law"])
        lg = vehicle.wheelsets[0].contact.linear_geometry()
        contact_info["equivalent_conicity_1mm"] = float(lg.conicity)
    else:
        contact_info.update(law=c.get("law", "linear"), conicity=float(c["conicity"]))
    flange = flange_angle(params)
    tmax = _table_max_contact_angle(vehicle)
    if tmax is not None:
        flange["contact_table_max_rad"] = tmax
        flange["contact_table_max_degrees"] = math.degrees(tmax)
    # the ride track must hold the longest ride run
    need = float(settings["settle_distance"]) + float(settings["distance"]) + span
    rng = getattr(track, "s_range", None)
    if rng is not None and rng[1] - rng[0] + 1e-9 < need and "length" in rc.track:
        raise ParameterError(
            f"assess.distance = {settings['distance']:g} m plus assess.settle_distance = "
            f"{settings['settle_distance']:g} m and the vehicle's {span:g} m need a track of "
            f"at least {need:g} m; track.length = {rc.track['length']:g} m: lengthen "
            "track.length or shorten assess.distance"
        )
    kink_min = _kink_steady_start(span) + 100.0
    if settings["kink"]["start"] < kink_min:
        raise ParameterError(
            f"assess.kink.start must be >= {kink_min:g} m [m] (100 m into the steady curve, "
            f"which starts at {kink_min - 100.0:g} m for this vehicle), got "
            f"{settings['kink']['start']:g} m"
        )
    run_config = rc.to_dict()
    run_config["simulation"]["metrics_window"] = []
    del sim
    return Plan(
        run_config=run_config,
        settings=settings,
        params=params,
        kind=vehicle.kind,
        contact=contact_info,
        flange=flange,
        mu=float(c["mu"]),
        axle_loads={ws.name: float(loads[i].sum()) for i, ws in enumerate(vehicle.wheelsets)},
        wheelsets=wheelsets,
        ride_points=list(vehicle.ride_points),
        mass=float(sum(b.mass for b in vehicle.bodies.values())),
        span=span,
        source=source,
        line_source=settings["peak_counting"]["line_source"],
        notes=notes,
    )


# ----------------------------------------------------------------- the checks' parts


def _check(
    group: str,
    name: str,
    value: float | None,
    unit: str,
    limit: float | None = None,
    *,
    bound: str = "max",
    where: str | None = None,
    status: str = "ok",
    reason: str | None = None,
    **extra,
) -> dict:
    """One row of the checks table. ``bound`` "max": passes when value <= limit (ratio
    value/limit); "min": passes when value >= limit (ratio limit/value). Without a
    limit the row is informative (passed None); without a value (an unstable design,
    a stopped run) it fails and says why."""
    row: dict[str, Any] = {"group": group, "name": name, "value": value, "unit": unit}
    row["limit"] = limit
    row["bound"] = bound if limit is not None else None
    if value is None:
        row.update(ratio=None, passed=False if status != "skipped" else None)
    elif limit is None:
        row.update(ratio=None, passed=None)
    elif bound == "max":
        row.update(ratio=value / limit, passed=bool(value <= limit))
    else:
        row.update(ratio=(limit / value) if value else math.inf, passed=bool(value >= limit))
    row["status"] = status
    if where is not None:
        row["where"] = where
    if reason is not None:
        row["reason"] = reason
    row.update(extra)
    return row


def _wheel_sides(plan_wheelsets: Sequence[Mapping]) -> list[tuple[str, str, int]]:
    """(wheelset, wheel, sign towards its flange: +1 left, -1 right)."""
    out = []
    for ws in plan_wheelsets:
        left, right = ws["wheels"]
        out += [(ws["name"], left, 1), (ws["name"], right, -1)]
    return out


def wheel_force_checks(
    result,
    wheelsets: Sequence[Mapping],
    axle_loads: Mapping[str, float],
    *,
    yq_limit: float,
    flange_angle_rad: float,
    mu: float,
    s_range: tuple[float, float] | None = None,
    yq: bool = True,
) -> dict:
    """Track-shift force and derailment quotient of a run (:class:`RunResult`-like:
    ``time``, ``track_s``, ``signals``), per wheelset and wheel of ``wheelsets``
    (``name``, ``wheels`` = (left, right), ``station`` [m] from the carbody centre).

    Each wheelset's samples are placed on its own position along the track,
    ``track_s + station`` [m] (``track_s`` the carbody centre's), optionally cut to
    ``s_range`` [m] of that position. ΣY goes through
    :func:`railmj.assess.acceptance.track_shift_force_check` (20 Hz low-pass, 2 m sliding mean
    every 0.5 m, limit ``10 kN + P/3`` with P = ``axle_loads[name]`` [N]); each wheel's
    Y/Q through :func:`railmj.assess.acceptance.yq_check` towards its flange (left wheel
    +Y/Q, right wheel −Y/Q) against ``yq_limit`` and Nadal's value for
    ``flange_angle_rad`` and ``mu``. Returns ``{"sumY": {ws: result}, "yq": {wheel:
    result}, "Y": {wheel: max |Y| [N]}, "Q": {wheel: (min, max) [N]}}``.
    """
    t = np.asarray(result.time, dtype=float)
    out: dict[str, dict] = {"sumY": {}, "yq": {}, "Y": {}, "Q": {}}
    for ws in wheelsets:
        s = np.asarray(result.track_s, dtype=float) + float(ws["station"])
        m = np.ones(s.size, dtype=bool)
        if s_range is not None:
            m = (s >= s_range[0]) & (s <= s_range[1])
        if np.count_nonzero(m) < 10:
            raise ParameterError(
                f"wheelset {ws['name']} has fewer than 10 samples in s = "
                f"{s_range[0]:g} .. {s_range[1]:g} m [m]: the run is too short for the case"
            )
        name = ws["name"]
        out["sumY"][name] = acc.track_shift_force_check(
            s[m], result.signals[f"sumY@{name}"][m], t[m], axle_loads[name]
        )
        if not yq:
            continue
        for wheel, sign in zip(ws["wheels"], (1, -1), strict=True):
            Y, Q = result.signals[f"Y@{wheel}"][m], result.signals[f"Q@{wheel}"][m]
            out["yq"][wheel] = acc.yq_check(
                s[m],
                Y,
                Q,
                t[m],
                limit=yq_limit,
                flange_angle_rad=flange_angle_rad,
                mu=mu,
                sign=sign,
            )
            out["yq"][wheel]["sign"] = sign
            out["Y"][wheel] = float(np.max(np.abs(Y)))
            out["Q"][wheel] = (float(np.min(Q)), float(np.max(Q)))
    return out


def peak_check(a_by_point: Mapping[str, np.ndarray], fs: float, settings: Mapping) -> dict:
    """Peak counting of lateral accelerations ``a_by_point`` [m/s²] sampled at ``fs``
    [Hz]: each is low-passed (``settings["lowpass"]`` Hz, 0: not filtered) and its
    half-wave peaks counted above ``settings["hysteresis"]`` g by
    :func:`railmj.assess.acceptance.peak_counting` at ``settings["levels"]`` [g], judged
    against ``settings["line"]`` (or None). Returns ``{point: result}``."""
    out = {}
    for p, a in a_by_point.items():
        x = np.asarray(a, dtype=float)
        if settings["lowpass"] > 0:
            x = acc.lowpass(x, fs, min(float(settings["lowpass"]), 0.45 * fs))
        out[p] = acc.peak_counting(
            x,
            settings["levels"],
            acceptance_line=settings["line"],
            hysteresis_g=settings["hysteresis"],
        )
    return out


def _hunting_mode(params: Mapping, V: float) -> dict | None:
    """The least damped mode of the linearised vehicle at ``V`` whose participation in
    the wheelsets' lateral and yaw coordinates is at least 30 % (hunting), or None."""
    from railmj.analysis.linear import linearise, vehicle_at

    veh = vehicle_at(params, V)
    ws_coords = {j for ws in veh.wheelsets for k, j in ws.body.joints.items() if k in ("y", "psi")}
    best = None
    for mo in linearise(veh, outputs=[]).modes():
        if mo.eigenvalue.imag <= 0:
            continue
        share = sum(v for k, v in mo.participation.items() if k in ws_coords)
        if share >= 0.3 and (best is None or mo.damping_ratio < best[0].damping_ratio):
            best = (mo, share)
    if best is None:
        return None
    mo, share = best
    return {
        "frequency": float(mo.frequency),
        "damping_ratio": float(mo.damping_ratio),
        "label": mo.label,
        "wheelset_share": float(share),
    }


def _least_damped(params: Mapping, V: float) -> dict:
    from railmj.analysis.linear import least_damped, linearise, vehicle_at

    mo = least_damped(linearise(vehicle_at(params, V), outputs=[]).modes())
    return {"least_damping_ratio": float(mo.damping_ratio), "least_damped_mode": mo.label}


def _decimate(x: np.ndarray, n: int = 4000) -> np.ndarray:
    step = max(1, int(math.ceil(x.size / n)))
    return np.asarray(x[::step], dtype=float)


def _f32(x) -> np.ndarray:
    return np.asarray(x, dtype=np.float32)


# ------------------------------------------------------------------------ assessment


class _Runner:
    """Runs the cases of one assessment and collects rows, arrays and reasons."""

    def __init__(self, plan: Plan, quick: bool, log: Callable[[str], None]):
        self.plan = plan
        self.quick = quick
        self.log = log
        self.opt = QUICK if quick else {**FULL, "distance": None, "settle_distance": None}
        self.checks: list[dict] = []
        self.arrays: dict[str, np.ndarray] = {}
        self.unstable: list[dict] = []
        self.runs: list[dict] = []
        self.v_crit: float | None = None

    # -- runs
    def config(self, track: Mapping, speed: float, duration: float, settle: float, window=None):
        cfg = copy.deepcopy(self.plan.run_config)
        cfg["track"] = copy.deepcopy(dict(track))
        cfg["simulation"].update(
            speed=float(speed),
            duration=float(duration),
            settle=float(settle),
            metrics_window=list(window) if window else [],
            start="auto",
        )
        return cfg

    def run(self, what: str, cfg: Mapping, speed: float):
        """A time-domain run, or None (recorded as unstable) if the vehicle is above its
        linear critical speed or the run stops (divergence, wheel lift, flange climb)."""
        from railmj.sim.simulate import simulate

        if self.v_crit is not None and speed >= self.v_crit:
            reason = (
                f"{speed:g} m/s is above the linear critical speed {self.v_crit:.2f} m/s: not run"
            )
            self.runs.append({"case": what, "speed": speed, "status": "unstable", "reason": reason})
            return None, reason
        t0 = time.perf_counter()
        try:
            r = simulate(cfg)
        except SimulationError as exc:
            reason = str(exc).split("; no result", 1)[0]
            self.unstable.append({"what": f"{what} at {speed:g} m/s", "reason": reason})
            self.runs.append({"case": what, "speed": speed, "status": "stopped", "reason": reason})
            self.log(f"  {what} at {speed:g} m/s: stopped: {reason}")
            return None, reason
        wall = time.perf_counter() - t0
        self.runs.append(
            {
                "case": what,
                "speed": speed,
                "status": "ok",
                "wall_time": wall,
                "steps": int(r.steps),
                "timestep": float(r.timestep),
            }
        )
        self.log(f"  {what} at {speed:g} m/s: {r.steps} steps, {wall:.1f} s")
        return r, None

    def unstable_checks(self, group: str, names: Iterable[tuple[str, str]], reason: str, **kw):
        for name, unit in names:
            self.checks.append(
                _check(group, name, None, unit, status="unstable", reason=reason, **kw)
            )

    # -- stability (linear)
    def linear_stability(self, vmax: float) -> dict:
        from railmj.analysis.linear import critical_speed

        st = self.plan.settings["stability"]
        hi = st["critical_speed_max"]
        hi = 3.0 * vmax if hi == "auto" else float(hi)
        lo = 1.0
        t0 = time.perf_counter()
        cs = critical_speed(self.plan.params, lo, hi, self.opt["critical_speed_step"], 0.05)
        self.v_crit = cs.speed
        out = {
            "critical_speed": cs.speed,
            "tolerance": cs.tolerance,
            "range": [lo, hi],
            "mode": cs.mode.label if cs.mode else None,
            "mode_frequency": float(cs.mode.frequency) if cs.mode else None,
            "sweep": [{"speed": v, "least_damping_ratio": z} for v, z in cs.sweep],
            "wall_time": time.perf_counter() - t0,
            "units": {"critical_speed": "m/s", "tolerance": "m/s", "mode_frequency": "Hz"},
        }
        self.arrays["stability__sweep_speed"] = np.array([v for v, _ in cs.sweep])
        self.arrays["stability__sweep_zeta"] = np.array([z for _, z in cs.sweep])
        if cs.speed is not None and cs.speed < vmax:
            self.unstable.append(
                {
                    "what": "linear critical speed",
                    "reason": f"{cs.speed:.2f} m/s ({cs.mode.label}, {cs.mode.frequency:.2f} "
                    f"Hz) is below the highest sweep speed {vmax:g} m/s",
                }
            )
        shown = cs.speed if cs.speed is not None else None
        self.checks.append(
            _check(
                "stability",
                "linear critical speed",
                shown,
                "m/s",
                vmax,
                bound="min",
                where=(
                    f"stable up to {hi:g} m/s (searched)"
                    if cs.speed is None
                    else f"mode {cs.mode.label}, {cs.mode.frequency:.2f} Hz"
                ),
                **({"value_text": f"> {hi:g}"} if cs.speed is None else {}),
            )
        )
        if cs.speed is None:  # stable over the searched range: the bound passes
            self.checks[-1].update(passed=True, ratio=vmax / hi, status="ok")
        return out


def _speed_list(settings: Mapping, plan: Plan, quick: bool, parts: set[str]) -> tuple[list, float]:
    speeds = sorted({float(v) for v in settings["speeds"]})
    pk_speed = settings["peak_counting"]["speed"]
    pk_speed = float(plan.run_config["simulation"]["speed"]) if pk_speed == "auto" else pk_speed
    if quick:
        speeds = sorted({speeds[0], speeds[-1]})
    vmax = max(speeds)
    want: set[float] = set()
    if "ride" in parts:
        want |= set(speeds) | {v for v in SPECTROGRAM_SPEEDS if speeds[0] <= v <= vmax}
    if "peaks" in parts:
        want.add(pk_speed)
    if "stability" in parts:
        want.add(vmax)
    return sorted(want), pk_speed


def _ride(runner: _Runner, speeds: Sequence[float], pk_speed: float, vmax: float, parts) -> dict:
    """The ride sweep; peak counting, spectrograms and the stability check take their
    runs from it."""
    from railmj.analysis.frequency import frequency_run

    plan, st = runner.plan, runner.plan.settings
    quick = runner.quick
    distance = QUICK["distance"] if quick else float(st["distance"])
    settle_d = QUICK["settle_distance"] if quick else float(st["settle_distance"])
    settle_t = runner.opt["settle_time"]
    points = plan.ride_points
    rows = []
    peak = None
    stability = None
    spectro = {}
    for V in speeds:
        settle = max(settle_d / V, settle_t)
        cfg = runner.config(plan.run_config["track"], V, settle + distance / V, settle)
        row: dict[str, Any] = {"speed": V, **_least_damped(plan.params, V)}
        r, reason = runner.run("ride", cfg, V)
        if r is None:
            row.update(status="unstable", reason=reason)
            rows.append(row)
            continue
        s = r.summary()
        row["status"] = "ok"
        row["distance"] = distance
        for key in (
            "rms_lateral_accel",
            "rms_lateral_accel_wd",
            "rms_vertical_accel",
            "rms_vertical_accel_wb",
            "peak_lateral_accel",
        ):
            row[key] = s[key]
        row["points"] = {
            p: {k: s["points"][p][k] for k in ("rms_a_y", "rms_a_y_wd", "rms_a_z", "rms_a_z_wb")}
            for p in points
        }
        try:
            lin = frequency_run(cfg, psd=False)
            row["rms_lateral_accel_linear"] = lin["rms_lateral_accel"]
            row["rms_vertical_accel_linear"] = lin["rms_vertical_accel"]
        except (SimulationError, ParameterError) as exc:
            row["rms_lateral_accel_linear"] = None
            row["linear_note"] = str(exc)
        m = r.mask()
        fs = 1.0 / r.timestep
        T = float(np.count_nonzero(m)) / fs
        seg = min(runner.opt["psd_segment"], T / 4.0)
        key = f"{V:g}"
        for p in points:
            for q in ("a_y", "a_z"):
                f, P = acc.psd(r.signals[f"{q}@{p}"][m], fs, segment=seg)
                keep = f <= 30.0
                runner.arrays[f"psd__{q}@{p}__{key}__f"] = _f32(f[keep])
                runner.arrays[f"psd__{q}@{p}__{key}__P"] = _f32(P[keep])
        if "ride" in parts and any(abs(V - v) < 1e-9 for v in SPECTROGRAM_SPEEDS):
            a = r.signals[f"a_y@{points[0]}"][m]
            f, t, S = acc.spectrogram(a, fs, segment=runner.opt["spectrogram_segment"])
            keep = f <= 20.0
            runner.arrays[f"spectrogram__{key}__f"] = _f32(f[keep])
            runner.arrays[f"spectrogram__{key}__t"] = _f32(t + r.window[0])
            runner.arrays[f"spectrogram__{key}__S"] = _f32(S[keep])
            spectro[key] = {
                "point": points[0],
                "signal": f"a_y@{points[0]}",
                "speed": V,
                "segment": runner.opt["spectrogram_segment"],
            }
        if "peaks" in parts and abs(V - pk_speed) < 1e-9:
            peak = _peaks(runner, r, m, fs, V)
        if "stability" in parts and abs(V - vmax) < 1e-9:
            stability = _stability_run(runner, r, m, V)
        rows.append(row)
        del r
    out = {
        "method": "time domain, the config's track at every speed, the same distance",
        "rows": rows,
        "speeds": list(speeds),
        "spectrograms": spectro,
        "psd_keys": "psd__<signal>__<speed>__f / __P",
        "units": {
            "speed": "m/s",
            "distance": "m",
            "rms_lateral_accel": "m/s^2 (mean over the ride points)",
            "rms_lateral_accel_wd": "m/s^2 (EN 12299 Wd)",
            "rms_vertical_accel": "m/s^2",
            "rms_vertical_accel_wb": "m/s^2 (EN 12299 Wb)",
            "rms_lateral_accel_linear": "m/s^2 (linearised vehicle, frequency domain)",
            "psd": "(m/s^2)^2/Hz",
        },
    }
    if "ride" in parts:
        ok = [r for r in rows if r["status"] == "ok"]
        if ok:
            w = max(ok, key=lambda r: r["rms_lateral_accel_wd"])
            runner.checks.append(
                _check(
                    "ride",
                    "largest RMS lateral floor acceleration (Wd)",
                    w["rms_lateral_accel_wd"],
                    "m/s^2",
                    where=f"{w['speed']:g} m/s",
                )
            )
            w = max(ok, key=lambda r: r["rms_vertical_accel_wb"])
            runner.checks.append(
                _check(
                    "ride",
                    "largest RMS vertical floor acceleration (Wb)",
                    w["rms_vertical_accel_wb"],
                    "m/s^2",
                    where=f"{w['speed']:g} m/s",
                )
            )
        bad = [r for r in rows if r["status"] != "ok"]
        if bad:
            runner.checks.append(
                _check(
                    "ride",
                    "ride at every sweep speed",
                    None,
                    "m/s^2",
                    status="unstable",
                    reason="; ".join(f"{r['speed']:g} m/s: {r['reason']}" for r in bad),
                )
            )
        runner.arrays["ride__speed"] = np.array([r["speed"] for r in rows])
        for q in (
            "rms_lateral_accel",
            "rms_lateral_accel_wd",
            "rms_vertical_accel",
            "rms_vertical_accel_wb",
            "rms_lateral_accel_linear",
        ):
            runner.arrays[f"ride__{q}"] = np.array(
                [np.nan if r.get(q) is None else r[q] for r in rows]
            )
    return {"ride": out, "peaks": peak, "stability_run": stability}


def _peaks(runner: _Runner, r, m, fs: float, V: float) -> dict:
    plan = runner.plan
    pk = plan.settings["peak_counting"]
    res = peak_check({p: r.signals[f"a_y@{p}"][m] for p in plan.ride_points}, fs, pk)
    out = {
        "speed": V,
        "levels_g": list(pk["levels"]),
        "hysteresis_g": pk["hysteresis"],
        "lowpass_hz": pk["lowpass"],
        "line": pk["line"],
        "line_source": pk["line_source"],
        "points": {},
    }
    runner.arrays["peaks__levels_g"] = np.asarray(pk["levels"], dtype=float)
    for p, d in res.items():
        runner.arrays[f"peaks__{p}__percent"] = np.asarray(d["percent_exceeding"])
        runner.arrays[f"peaks__{p}__peaks_g"] = _f32(d["peaks_g"])
        out["points"][p] = {
            "n_peaks": d["n_peaks"],
            "percent_exceeding": [float(x) for x in d["percent_exceeding"]],
            "largest_peak_g": float(np.max(d["peaks_g"])),
            "line": d["line"],
            "passed": d["passed"],
        }
        if d["line"] is None:
            runner.checks.append(
                _check(
                    "peaks",
                    f"peak counting {p}: largest peak",
                    float(np.max(d["peaks_g"])),
                    "g",
                    where=f"{V:g} m/s, {d['n_peaks']} peaks; no acceptance line given",
                )
            )
            continue
        worst = max(d["line"], key=lambda row: row["percent"] / max(row["max_percent"], 1e-12))
        row = _check(
            "peaks",
            f"peak counting {p}: peaks above {worst['level_g']:g} g",
            worst["percent"],
            "%",
            worst["max_percent"],
            where=f"{V:g} m/s, {d['n_peaks']} peaks (worst level of the line)",
        )
        row["passed"] = bool(d["passed"])
        runner.checks.append(row)
    return out


def _stability_run(runner: _Runner, r, m, V: float) -> dict:
    """Sliding RMS of each wheelset's ΣY at the highest sweep speed."""
    plan = runner.plan
    st = plan.settings["stability"]
    mode = _hunting_mode(plan.params, V)
    t = r.time[m]
    lead = plan.wheelsets[0]["name"]
    f_psd = acc.dominant_frequency(
        r.signals[f"sumY@{lead}"][m],
        1.0 / r.timestep,
        1.0,
        20.0,
        segment=min(runner.opt["psd_segment"], (t[-1] - t[0]) / 4.0),
    )
    if mode is not None and mode["frequency"] > 1.0:
        f0, f0_source = mode["frequency"], f"linearised vehicle's hunting mode ({mode['label']})"
    else:
        f0, f0_source = f_psd, f"PSD peak of wheelset {lead}'s sum of guiding forces (1-20 Hz)"
    hw = min(float(st["half_width"]), 0.8 * f0)
    out = {
        "speed": V,
        "f0": f0,
        "f0_source": f0_source,
        "f0_psd_peak": f_psd,
        "hunting_mode": mode,
        "half_width": hw,
        "wheelsets": {},
        "units": {"f0": "Hz", "half_width": "Hz", "max": "N", "limit": "N", "s": "m"},
    }
    for ws in plan.wheelsets:
        name = ws["name"]
        s = r.track_s[m] + ws["station"]
        res = acc.stability_check(
            s, r.signals[f"sumY@{name}"][m], t, f0, plan.axle_loads[name], half_width=hw
        )
        runner.arrays[f"stability__{name}__s"] = _f32(res["s"])
        runner.arrays[f"stability__{name}__rms"] = _f32(res["values"])
        out["wheelsets"][name] = {
            k: res[k] for k in ("max", "s_at_max", "limit", "ratio", "passed")
        }
        runner.checks.append(
            _check(
                "stability",
                f"sliding RMS of ΣY, wheelset {name}",
                res["max"],
                "N",
                res["limit"],
                where=f"{V:g} m/s, s = {res['s_at_max']:.0f} m, f0 = {f0:.2f} Hz",
            )
        )
    return out


def _force_rows(runner: _Runner, group: str, res: dict, wheelsets, where: str, nadal: float):
    for ws in wheelsets:
        d = res["sumY"][ws["name"]]
        runner.checks.append(
            _check(
                group,
                f"track-shift force ΣY, wheelset {ws['name']}",
                d["max"],
                "N",
                d["limit"],
                where=f"{where}, s = {d['s_at_max']:.1f} m",
            )
        )
    for wheel, d in res["yq"].items():
        runner.checks.append(
            _check(
                group,
                f"Y/Q {wheel}",
                d["max"],
                "-",
                d["limit"],
                where=f"{where}, s = {d['s_at_max']:.1f} m",
            )
        )
        runner.checks.append(
            _check(
                group,
                f"Y/Q {wheel} against Nadal",
                d["max"],
                "-",
                nadal,
                where=f"flange angle {math.degrees(runner.plan.flange['value']):.2f} deg, "
                f"mu {runner.plan.mu:g}",
            )
        )


def _store_forces(runner: _Runner, prefix: str, res: dict) -> dict:
    arrays = {}
    for name, d in res["sumY"].items():
        arrays[name] = {"s": f"{prefix}__sumY__{name}__s", "values": f"{prefix}__sumY__{name}"}
        runner.arrays[arrays[name]["s"]] = _f32(d["s"])
        runner.arrays[arrays[name]["values"]] = _f32(d["values"])
    for wheel, d in res["yq"].items():
        arrays[wheel] = {"s": f"{prefix}__yq__{wheel}__s", "values": f"{prefix}__yq__{wheel}"}
        runner.arrays[arrays[wheel]["s"]] = _f32(d["s"])
        runner.arrays[arrays[wheel]["values"]] = _f32(d["sign"] * d["values"])  # towards the flange
    return arrays


def _summ(res: dict) -> dict:
    keys = ("max", "s_at_max", "limit", "ratio", "passed")
    out = {
        "sumY": {k: {q: v[q] for q in keys} for k, v in res["sumY"].items()},
        "yq": {
            k: {**{q: v[q] for q in keys}, "nadal": v["nadal"], "nadal_ratio": v["nadal_ratio"]}
            for k, v in res["yq"].items()
        },
    }
    if res["Y"]:
        out["Y_max_abs"] = res["Y"]
        out["Q_min_max"] = {k: list(v) for k, v in res["Q"].items()}
    return out


def _curve(runner: _Runner) -> dict:
    from railmj.track.geometry import cant_angle, cant_deficiency

    plan = runner.plan
    c = plan.settings["curve"]
    R, V = float(c["radius"]), float(c["speed"])
    cant = cant_angle(c["cant_height"])
    steady = QUICK["curve_steady"] if runner.quick else float(c["steady"])
    tr = float(c["transition"])
    lengths = {
        "straight_in": plan.span + LEAD_IN,  # every wheelset starts on straight track
        "transition_in": tr,
        "steady": steady,
        "transition_out": tr,
        "straight_out": 20.0 + plan.span,
    }
    track = {"kind": "curve", "radius": R, "cant": cant, **lengths}
    total = lengths["straight_in"] + 2 * tr + steady + 20.0
    cfg = runner.config(track, V, total / V, min(0.5, 0.25 * total / V))
    yq_limit = c["yq_limit"]
    yq_limit = (1.2 if R < 250.0 else 0.8) if yq_limit == "auto" else float(yq_limit)
    nadal = acc.nadal_limit(plan.flange["value"], plan.mu)
    lead = [ws for ws in plan.wheelsets if ws["station"] > 0] or plan.wheelsets[:1]
    out = {
        "radius": R,
        "cant": cant,
        "cant_height": c["cant_height"],
        "speed": V,
        "cant_deficiency": cant_deficiency(V, R, cant),
        **lengths,
        "yq_limit": yq_limit,
        "nadal_limit": nadal,
        "leading_wheelsets": [w["name"] for w in lead],
        "wheels": {w["name"]: list(w["wheels"]) for w in lead},
        "units": {
            "radius": "m",
            "cant": "rad",
            "cant_height": "m",
            "speed": "m/s",
            "cant_deficiency": "m",
            "lengths": "m",
            "Y": "N",
            "Q": "N",
            "sumY": "N",
        },
    }
    r, reason = runner.run("curve transition", cfg, V)
    if r is None:
        names = [(f"track-shift force ΣY, wheelset {w['name']}", "N") for w in lead]
        names += [(f"Y/Q {w}", "-") for ws in lead for w in ws["wheels"]]
        runner.unstable_checks("curve", names, reason)
        out.update(status="unstable", reason=reason)
        return out
    res = wheel_force_checks(
        r,
        lead,
        plan.axle_loads,
        yq_limit=yq_limit,
        flange_angle_rad=plan.flange["value"],
        mu=plan.mu,
    )
    where = f"R {R:g} m, {V:g} m/s"
    _force_rows(runner, "curve", res, lead, where, nadal)
    for ws in lead:
        for wheel in ws["wheels"]:
            qmin, qmax = res["Q"][wheel]
            runner.checks.append(
                _check("curve", f"largest |Y| {wheel}", res["Y"][wheel], "N", where=where)
            )
            runner.checks.append(
                _check(
                    "curve",
                    f"smallest Q {wheel}",
                    qmin,
                    "N",
                    where=f"{where}; largest {qmax:.0f} N",
                )
            )
    out["status"] = "ok"
    out.update(_summ(res))
    out["arrays"] = _store_forces(runner, "curve", res)
    for ws in lead:
        s = r.track_s + ws["station"]
        runner.arrays[f"curve__{ws['name']}__s_raw"] = _f32(_decimate(s))
        for wheel in ws["wheels"]:
            runner.arrays[f"curve__Y__{wheel}"] = _f32(_decimate(r.signals[f"Y@{wheel}"]))
            runner.arrays[f"curve__Q__{wheel}"] = _f32(_decimate(r.signals[f"Q@{wheel}"]))
    return out


def _kink_steady_start(span: float) -> float:
    """Where the kink case's steady curve starts [m]: :data:`LEAD_IN` of straight ahead
    of the front wheelset at the start, then a 60 m transition."""
    return span + LEAD_IN + 60.0


def _kink(runner: _Runner) -> dict:
    from railmj.track.geometry import cant_angle, cant_deficiency

    plan = runner.plan
    k = plan.settings["kink"]
    R, V = float(k["radius"]), float(k["speed"])
    cant = cant_angle(k["cant_height"])
    start, length = float(k["start"]), float(k["length"])
    steady_start = _kink_steady_start(plan.span)
    if runner.quick:
        start = min(start, steady_start + QUICK["kink_into_curve"])
    curve = {
        "kind": "curve",
        "radius": R,
        "cant": cant,
        "straight_in": steady_start - 60.0,  # every wheelset starts on straight track
        "transition_in": 60.0,
        "steady": max(400.0, start + length + 50.0 - steady_start),
        "transition_out": 60.0,
        "straight_out": 30.0 + plan.span,
    }
    track = {
        "kind": "sum",
        "tracks": [
            curve,
            {"kind": "kink", "amplitude": -float(k["amplitude"]), "start": start, "length": length},
        ],
    }
    s_range = (start - 100.0, start + length + 15.0)
    duration = (s_range[1] + 1.0) / V  # the rear wheelset (at s = 0 at t = 0) passes it
    cfg = runner.config(track, V, duration, 0.5)
    nadal = acc.nadal_limit(plan.flange["value"], plan.mu)
    out = {
        "radius": R,
        "cant": cant,
        "cant_height": k["cant_height"],
        "speed": V,
        "cant_deficiency": cant_deficiency(V, R, cant),
        "amplitude": k["amplitude"],
        "direction": "outwards (to the right in the left-hand curve)",
        "start": start,
        "length": length,
        "assessed_range": list(s_range),
        "yq_limit": k["yq_limit"],
        "nadal_limit": nadal,
        "flange_angle": plan.flange,
        "mu": plan.mu,
        "axle_loads": plan.axle_loads,
        "units": {
            "radius": "m",
            "cant": "rad",
            "cant_height": "m",
            "speed": "m/s",
            "cant_deficiency": "m",
            "amplitude": "m",
            "start": "m",
            "length": "m",
            "assessed_range": "m (each wheelset's own position)",
            "sumY": "N",
            "axle_loads": "N",
        },
    }
    r, reason = runner.run("kink", cfg, V)
    if r is None:
        names = [(f"track-shift force ΣY, wheelset {w['name']}", "N") for w in plan.wheelsets]
        names += [(f"Y/Q {w}", "-") for ws in plan.wheelsets for w in ws["wheels"]]
        runner.unstable_checks("kink", names, reason)
        out.update(status="unstable", reason=reason)
        return out
    res = wheel_force_checks(
        r,
        plan.wheelsets,
        plan.axle_loads,
        yq_limit=float(k["yq_limit"]),
        flange_angle_rad=plan.flange["value"],
        mu=plan.mu,
        s_range=s_range,
    )
    _force_rows(runner, "kink", res, plan.wheelsets, f"R {R:g} m, {V:g} m/s", nadal)
    out["status"] = "ok"
    out.update(_summ(res))
    out["arrays"] = _store_forces(runner, "kink", res)
    return out


def steady_curve(
    run: Callable,
    config_of: Callable,
    radius: float,
    cant_height: float,
    speed: float,
    span: float,
    mass: float,
    decay: float,
    window: float,
) -> dict:
    """One steady-curve case of the track-friendliness check: a left-hand curve of
    ``radius`` [m] with ``cant_height`` [m] of cant at ``speed`` [m/s]; 10 m of straight,
    a 2 s transition and a steady curve long enough that the metrics window (from
    ``decay`` [s] after the rear wheelset enters the steady curve, for ``window`` [s],
    the front wheelset still in it) fits. ``run(cfg, speed)`` runs a config made by
    ``config_of(track, speed, duration, settle, window)``.

    Returns Tγ [N] and the RCF damage index per wheel (run summary), their means, and the
    quasi-static balance: ΣY summed over all wheelsets (mean over the window) [N] and
    the steady-curving value ``-m (V²/R - g sin c)`` of the vehicle's mass m [kg]
    (suspension forces are internal, so in a steady curve the rails carry the whole
    vehicle's unbalanced lateral force).
    """
    from railmj.core.constants import GRAVITY
    from railmj.track.geometry import cant_angle, cant_deficiency

    cant = cant_angle(cant_height)
    V = float(speed)
    L_in, L_tr = span + LEAD_IN, 2.0 * V  # every wheelset starts on straight track
    L_st = span + V * (decay + window) + 1.0
    t_enter = (L_in + L_tr) / V
    t_end = (L_in + L_tr + L_st - span) / V
    track = {
        "kind": "curve",
        "radius": float(radius),
        "cant": cant,
        "straight_in": L_in,
        "transition_in": L_tr,
        "steady": L_st,
        "transition_out": L_tr,
        "straight_out": 10.0 + span,
    }
    cfg = config_of(track, V, t_end, t_enter, (t_enter + decay, t_end))
    row = {
        "radius": float(radius),
        "cant_height": float(cant_height),
        "cant": cant,
        "speed": V,
        "cant_deficiency": cant_deficiency(V, radius, cant),
        "window": [t_enter + decay, t_end],
    }
    r, reason = run(cfg, V)
    if r is None:
        return {**row, "status": "unstable", "reason": reason}
    s = r.summary()
    m = r.mask()
    total = sum(float(np.mean(r.signals[f"sumY@{ws.name}"][m])) for ws in r.vehicle.wheelsets)
    expected = -mass * (V * V / float(radius) - GRAVITY * math.sin(cant))
    return {
        **row,
        "status": "ok",
        "tgamma": dict(s["tgamma_per_wheel"]),
        "tgamma_mean": float(s["tgamma_mean"]),
        "rcf_damage": dict(s["rcf_damage_per_wheel"]),
        "rcf_damage_mean": float(np.mean(list(s["rcf_damage_per_wheel"].values()))),
        "sumY_total": total,
        "sumY_expected": expected,
    }


def _default_run_config(plan: Plan) -> dict | None:
    """The default vehicle of the design's kind with the design's contact table, or
    None if the design is that vehicle."""
    from railmj.sim.runconfig import resolve_config

    cfg = copy.deepcopy(plan.run_config)
    cfg["vehicle"] = {"name": plan.kind, "contact": copy.deepcopy(plan.params["contact"])}
    rc = resolve_config(cfg)

    def strip(p):
        return {k: v for k, v in p.items() if not k.startswith("_") and k != "file"}

    if strip(rc.vehicle) == strip(plan.params):
        return None
    return rc.to_dict()


def _friendliness(runner: _Runner) -> dict:
    plan = runner.plan
    fr = plan.settings["friendliness"]
    base = _default_run_config(plan)
    decay, window = runner.opt["friendliness_decay"], runner.opt["friendliness_window"]
    rows = []
    cases = list(zip(fr["radii"], fr["cant_heights"], fr["speeds"], strict=True))
    if runner.quick and len(cases) > 2:
        cases = [cases[0], cases[-1]]
    for R, h, V in cases:

        def design(track, speed, duration, settle, win):
            return runner.config(track, speed, duration, settle, win)

        def default(track, speed, duration, settle, win, _base=base):
            cfg = design(track, speed, duration, settle, win)
            cfg["vehicle"] = copy.deepcopy(_base["vehicle"])
            return cfg

        def run(cfg, speed, what=f"steady curve R {R:g} m"):
            return runner.run(what, cfg, speed)

        row = {"design": steady_curve(run, design, R, h, V, plan.span, plan.mass, decay, window)}
        if base is None:
            row["default"] = row["design"]
            row["default_is_design"] = True
        else:

            def run_d(cfg, speed, what=f"steady curve R {R:g} m, default vehicle"):
                return runner.run(what, cfg, speed)

            row["default"] = steady_curve(
                run_d, default, R, h, V, plan.span, plan.mass, decay, window
            )
        d, b = row["design"], row["default"]
        for k in ("radius", "cant_height", "cant", "speed", "cant_deficiency"):
            row[k] = d[k]
        if d["status"] == "ok" and b["status"] == "ok":
            row["tgamma_change"] = {w: _change(d["tgamma"][w], b["tgamma"][w]) for w in d["tgamma"]}
            row["tgamma_mean_change"] = _change(d["tgamma_mean"], b["tgamma_mean"])
            row["rcf_damage_mean_change"] = _change(d["rcf_damage_mean"], b["rcf_damage_mean"])
        rows.append(row)
        where = f"{V:g} m/s, cant {1e3 * h:g} mm"
        if d["status"] != "ok":
            runner.checks.append(
                _check(
                    "friendliness",
                    f"mean Tγ, R {R:g} m",
                    None,
                    "N",
                    status="unstable",
                    reason=d["reason"],
                )
            )
            continue
        runner.checks.append(
            _check(
                "friendliness",
                f"mean Tγ, R {R:g} m",
                d["tgamma_mean"],
                "N",
                where=where,
                default=b.get("tgamma_mean"),
                change_percent=row.get("tgamma_mean_change"),
            )
        )
        runner.checks.append(
            _check(
                "friendliness",
                f"mean RCF damage index, R {R:g} m",
                d["rcf_damage_mean"],
                "- per axle passage",
                where=where,
                default=b.get("rcf_damage_mean"),
                change_percent=row.get("rcf_damage_mean_change"),
            )
        )
    wheels = [w for ws in plan.wheelsets for w in ws["wheels"]]
    ok = [r for r in rows if r["design"]["status"] == "ok" and r["default"]["status"] == "ok"]
    if ok:
        runner.arrays["friendliness__radius"] = np.array([r["radius"] for r in ok])
        for who in ("design", "default"):
            runner.arrays[f"friendliness__tgamma__{who}"] = np.array(
                [[r[who]["tgamma"][w] for w in wheels] for r in ok]
            )
            runner.arrays[f"friendliness__rcf__{who}"] = np.array(
                [[r[who]["rcf_damage"][w] for w in wheels] for r in ok]
            )
    return {
        "rows": rows,
        "wheels": wheels,
        "default_vehicle": f"the shipped {plan.kind} vehicle with the design's contact"
        + (" (the design is the default vehicle)" if base is None else ""),
        "units": {
            "radius": "m",
            "cant_height": "m",
            "cant": "rad",
            "speed": "m/s",
            "cant_deficiency": "m",
            "tgamma": "N",
            "rcf_damage": "- per axle passage",
            "tgamma_change": "%",
            "sumY_total": "N",
            "sumY_expected": "N",
        },
    }


def _change(new: float, old: float) -> float | None:
    return None if old == 0 else 100.0 * (new / old - 1.0)


def assess(
    config: Mapping | Plan,
    *,
    quick: bool = False,
    only: Iterable[str] | None = None,
    log: Callable[[str], None] | None = None,
    acceptance_line: Sequence | None = None,
) -> tuple[dict, dict[str, np.ndarray]]:
    """Assess a design (a run config, or a :class:`Plan` from :func:`prepare`).

    ``quick`` shortens everything (:data:`QUICK`); ``only`` limits the parts
    (:data:`PARTS`). Returns ``(assessment, arrays)``: the JSON-able assessment (every
    check with value, unit, limit, ratio and verdict, the cases' details, the overall
    ``status``: "passed", "failed" or "unstable") and the arrays for the figures.
    """
    log = log or (lambda msg: None)
    plan = config if isinstance(config, Plan) else prepare(config, acceptance_line=acceptance_line)
    parts = set(PARTS if only is None else only)
    unknown = parts - set(PARTS)
    if unknown:
        raise ConfigError(f"unknown assessment part {sorted(unknown)[0]!r}; parts: {list(PARTS)}")
    t0 = time.perf_counter()
    runner = _Runner(plan, quick, log)
    speeds, pk_speed = _speed_list(plan.settings, plan, quick, parts)
    sweep = sorted({float(v) for v in plan.settings["speeds"]})
    vmax = max(sweep)
    out: dict[str, Any] = {}
    log(f"linear stability up to {vmax:g} m/s and beyond")
    out["linear_stability"] = runner.linear_stability(vmax)
    if speeds:
        log(f"ride runs at {', '.join(f'{v:g}' for v in speeds)} m/s")
        ride = _ride(runner, speeds, pk_speed, vmax, parts)
        if "ride" in parts:
            out["ride"] = ride["ride"]
        if "peaks" in parts:
            out["peak_counting"] = ride["peaks"] or {
                "status": "unstable",
                "speed": pk_speed,
                "reason": _reason(ride, pk_speed),
            }
            if ride["peaks"] is None:
                runner.checks.append(
                    _check(
                        "peaks",
                        "peak counting",
                        None,
                        "%",
                        status="unstable",
                        reason=_reason(ride, pk_speed),
                    )
                )
        if "stability" in parts:
            stab = ride["stability_run"]
            if stab is None:
                reason = _reason(ride, vmax)
                runner.unstable_checks(
                    "stability",
                    [(f"sliding RMS of ΣY, wheelset {w['name']}", "N") for w in plan.wheelsets],
                    reason,
                )
                stab = {"status": "unstable", "speed": vmax, "reason": reason}
            out["stability"] = stab
    if "curve" in parts:
        log("curve transition")
        out["curve_transition"] = _curve(runner)
    if "kink" in parts:
        log("kink in a steady curve")
        out["kink"] = _kink(runner)
    if "friendliness" in parts:
        log("track friendliness in steady curves")
        out["track_friendliness"] = _friendliness(runner)
    failed = [c for c in runner.checks if c["passed"] is False]
    status = "unstable" if runner.unstable else ("failed" if failed else "passed")
    result = {
        "assessment": "railmj assess",
        "config": plan.source,
        "quick": bool(quick),
        "parts": [p for p in PARTS if p in parts],
        "status": status,
        "unstable": runner.unstable,
        "vehicle": {
            "kind": plan.kind,
            "title": plan.params.get("title"),
            "suspension": {k: dict(v) for k, v in plan.params["suspension"].items()},
            "mass": plan.mass,
            "axle_loads": plan.axle_loads,
            "track_shift_limits": {k: acc.track_shift_limit(v) for k, v in plan.axle_loads.items()},
            "ride_points": plan.ride_points,
            "units": {"mass": "kg", "axle_loads": "N", "track_shift_limits": "N"},
        },
        "contact": {
            **plan.contact,
            "flange_angle": plan.flange,
            "nadal_limit": acc.nadal_limit(plan.flange["value"], plan.mu),
        },
        "ride_track": plan.run_config["track"],
        "checks": runner.checks,
        **out,
        "runs": runner.runs,
        "notes": plan.notes,
        "wall_time": time.perf_counter() - t0,
        "units": {"wall_time": "s"},
    }
    check_outputs_finite(result)
    return result, runner.arrays


INPUT_KEYS = ("config", "vehicle", "ride_track", "checks")
"""Keys of an assessment that hold its inputs (where an infinite value is legitimate: a
generic network's rigid spring) or the checks table (verdicts), not computed outputs."""


def check_outputs_finite(result: dict) -> None:
    """Raise :class:`~railmj.core.errors.SimulationError` naming the first non-finite computed
    output of an assessment (its inputs, :data:`INPUT_KEYS`, are not outputs)."""
    from railmj.core.errors import check_finite_tree

    check_finite_tree({k: v for k, v in result.items() if k not in INPUT_KEYS}, "the assessment")


def _reason(ride: dict, V: float) -> str:
    for row in ride["ride"]["rows"]:
        if abs(row["speed"] - V) < 1e-9 and row.get("reason"):
            return row["reason"]
    return f"no run at {V:g} m/s"


def write_assessment(folder, result: Mapping, arrays: Mapping, run_config: Mapping) -> dict:
    """Write ``assessment.npz``, ``assessment_config.toml`` (the run config as assessed,
    the contact decided) and ``assessment.json`` (last: its presence marks a complete
    assessment) into an open :class:`railmj.core.files.OutputFolder`."""
    from railmj.core.files import json_writer, npz_writer, toml_writer

    return folder.commit(
        {
            "assessment.npz": npz_writer(arrays),
            "assessment_config.toml": toml_writer(run_config),
            "assessment.json": json_writer(result),
        }
    )
