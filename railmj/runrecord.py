"""Rerun recordings of two-axle runs for offline replay (``rerun run.rrd``).

:func:`record_run` turns a :class:`~railmj.simulate.RunResult` into the bodies, track
lines and plots of :func:`railmj.recording.run_part` and writes them with
:func:`railmj.recording.write_recording` (atomically: temporary file, then rename).

From track coordinates to the world
-----------------------------------
The run's coordinates are track-following: each body's lateral displacement and yaw
are measured from the design centre line at its own station ``s``. The recording puts
the centre line into the world by integrating the design heading
``theta(s) = int kappa ds`` and the position ``P(s) = int (cos theta, sin theta) ds``
(trapezoidal rule on a grid of at most 5 cm), starting at the carbody's first
station with ``theta = 0`` (the run starts along +x). A body at station ``s`` with
lateral displacement ``y`` and yaw ``psi`` is drawn at

    ``P(s) + e y n(s)``,  yaw ``theta(s) + e psi``,  ``n = (-sin theta, cos theta)``,

with the exaggeration factor ``e`` (default 50: lateral motions are millimetres). The
carbody CoG is drawn 1.6 m above the rail top, the axles at the rolling radius r0.
The flywheels of inerter networks are carried with the carbody at their axle boxes
(carbody frame ``x = +-lwx``, ``y = +-lx``, height r0; flywheels of longitudinal
networks 0.35 m inboard of those of lateral ones, a network's second flywheel 6 cm
outboard of its first) and turn about their own axis by ``e`` times their hinge angle
(a flywheel's angle is a suspension extension divided by its radius, so it is
exaggerated with the displacements); a dark bar across each disc makes the turning
visible. The rails are drawn at ``+-half_gauge`` from a centre line that
carries the lateral alignment irregularity, exaggerated by the same factor, so the
wheelset-to-rail offset on screen is ``e (y - y_track)``. The plots are true scale.

Positions are logged relative to the carbody's first position (horizontally; z stays
the height above the rail top) because rerun stores them as 32-bit floats.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from railmj.errors import ConfigError, ParameterError, check_positive
from railmj.recording import BodyTrace, run_part, write_recording
from railmj.simulate import RunResult
from railmj.track import Track, make_track
from railmj.vehicle.two_axle import WHEEL_NAMES, TwoAxleVehicle

__all__ = ["DEFAULT_EXAGGERATION", "MAX_FRAMES", "UNITS", "record_run"]

DEFAULT_EXAGGERATION = 50.0
"""Default factor on lateral displacements, yaws and flywheel angles in the 3D view."""

MAX_FRAMES = 20_000
"""Frames written when ``decimate`` is not given: every k-th sample, k the smallest
that keeps the count at or below this."""

UNITS = {
    "accel": "m/s²",
    "creep_fy": "N",
    "creep_fx": "N",
    "tgamma": "N",
    "displacement": "mm",
    "yaw": "mrad",
}
"""Unit of each plot group of a run recording."""

# Drawing sizes [m]: the carbody matches the visual geom of mjcf/two_axle/vehicle.xml.
_CARBODY_HALF_SIZE = (6.5, 1.4, 1.0)
_CARBODY_HEIGHT = 1.6  # CoG above the rail top
_WHEEL_OVERHANG = 0.1  # each wheel's tread beyond its contact point
_FLYWHEEL_LENGTH = 0.04  # the realised flywheel geom (railmj.realise) is 2 x 0.02 m
_FLYWHEEL_STACK = 0.06  # lateral pitch of a network's second, third ... flywheel
_LX_SETBACK = 0.35  # longitudinal flywheels sit this far inboard of the axle
_HEADING_STEP = 0.05  # grid of the heading integration
_LINE_STEP = 0.25  # spacing of the track line points (shortest random wavelength 1 m)
_MAX_GRID = 1_000_000
_MAX_LINE_POINTS = 100_000
_LINE_MARGIN = 2.0  # track drawn this far beyond the carbody ends
_FLYWHEEL_NAME = re.compile(r"^l([yx])([12])([lr])/(flywheel\d+)$")

_CARBODY_COLOR = (190, 200, 212)
_WHEELSET_COLOR = (70, 70, 75)
_FLYWHEEL_COLOR = (230, 150, 25)
_SPOKE_COLOR = (60, 40, 10)


@dataclass(frozen=True)
class _Geometry:
    lwx: float  # semi-wheelbase
    lwy: float  # half gauge
    lx: float  # lateral semi-spacing of the axle boxes
    r0: float  # rolling radius
    flywheel_radius: float


def _geometry(result: RunResult, vehicle: TwoAxleVehicle | None) -> _Geometry:
    try:
        g = result.config["vehicle"]["geometry"]
        lwx = float(g["semi_wheelbase"])
        config_geometry = _Geometry(
            lwx=lwx,
            lwy=float(g["half_gauge"]),
            lx=float(g["long_semi_spacing"]),
            r0=float(g["rolling_radius"]),
            flywheel_radius=float(result.config["vehicle"].get("inerter", {}).get("radius", 0.1)),
        )
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(
            f"result.config must hold the run's vehicle.geometry (semi_wheelbase, "
            f"half_gauge, long_semi_spacing, rolling_radius) [m]; missing or bad: {exc}"
        ) from None
    if vehicle is None:
        return config_geometry
    if not isinstance(vehicle, TwoAxleVehicle):
        raise ParameterError(f"vehicle must be a TwoAxleVehicle, got {type(vehicle).__name__}")
    if not math.isclose(vehicle.lwx, lwx, rel_tol=1e-12):
        # The wheelsets ran at track_s +- lwx of the run's own vehicle.
        raise ParameterError(
            f"vehicle.lwx must equal the run's vehicle.geometry.semi_wheelbase = {lwx} m, "
            f"got {vehicle.lwx} m"
        )
    radius = (
        vehicle.networks[0].coupling.radius if vehicle.networks else config_geometry.flywheel_radius
    )
    return _Geometry(vehicle.lwx, vehicle.lwy, vehicle.lx, vehicle.r0, float(radius))


def _check_result(result: object) -> int:
    """Check the arrays :func:`record_run` reads; return the number of samples."""
    if not isinstance(result, RunResult):
        raise ParameterError(f"result must be a RunResult, got {type(result).__name__}")
    t = np.asarray(result.time)
    if t.ndim != 1 or t.size < 2:
        raise ParameterError(f"result.time must have shape (n,) with n >= 2 [s], got {t.shape}")
    n = t.size
    shapes = {
        "track_s": (n,),
        "y": (n, 2),
        "psi": (n, 2),
        "yc": (n,),
        "psic": (n,),
        "accel": (n,),
        "creep_fy": (n, 4),
        "creep_fx": (n, 4),
        "tgamma": (n, 4),
    }
    for name, shape in shapes.items():
        a = np.asarray(getattr(result, name))
        if a.shape != shape:
            want = "(n,)" if len(shape) == 1 else f"(n, {shape[1]})"
            raise ParameterError(
                f"result.{name} must have shape {want} with n = len(result.time) = {n}, "
                f"got {a.shape}"
            )
    for name, a in result.flywheels.items():
        if np.shape(a) != (n,):
            raise ParameterError(
                f"result.flywheels[{name!r}] must have shape (n,) with n = "
                f"len(result.time) = {n} [rad], got {np.shape(a)}"
            )
    return n


def _decimation(decimate: object, n: int) -> int:
    if decimate is None:
        return max(1, math.ceil(n / MAX_FRAMES))
    if isinstance(decimate, bool) or not isinstance(decimate, (int, np.integer)) or decimate < 1:
        raise ParameterError(
            f"decimate must be an integer >= 1 (keep every k-th sample) or None, got {decimate!r}"
        )
    return int(decimate)


def _cumtrapz(values: np.ndarray, step: float) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(0.5 * step * (values[1:] + values[:-1]))])


class _Centreline:
    """The design centre line in the world: heading and position as functions of s."""

    def __init__(self, track: Track, s_lo: float, s_hi: float, s_ref: float) -> None:
        num = int(math.ceil((s_hi - s_lo) / _HEADING_STEP)) + 1
        num = min(max(num, 2), _MAX_GRID)
        self.s = np.linspace(s_lo, s_hi, num)
        step = float(self.s[1] - self.s[0])
        theta = _cumtrapz(track.sample(self.s).curvature, step)
        theta -= np.interp(s_ref, self.s, theta)
        x = _cumtrapz(np.cos(theta), step)
        y = _cumtrapz(np.sin(theta), step)
        self.theta = theta
        self.x = x - np.interp(s_ref, self.s, x)
        self.y = y - np.interp(s_ref, self.s, y)

    def place(self, s: np.ndarray, lateral: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World ``(x, y)`` points of shape ``(len(s), 2)`` and headings [rad] of
        points ``lateral`` [m] to the left of the centre line at stations ``s`` [m]."""
        theta = np.interp(s, self.s, self.theta)
        x = np.interp(s, self.s, self.x) - np.sin(theta) * lateral
        y = np.interp(s, self.s, self.y) + np.cos(theta) * lateral
        return np.column_stack([x, y]), theta


def _yaw_quat(yaw: np.ndarray) -> np.ndarray:
    """Rotations about z, ``(n, 4)`` in MuJoCo order ``(w, x, y, z)``."""
    half = 0.5 * yaw
    z = np.zeros_like(half)
    return np.column_stack([np.cos(half), z, z, np.sin(half)])


def _yaw_then_spin_quat(yaw: np.ndarray, spin: np.ndarray) -> np.ndarray:
    """``q_z(yaw) * q_y(spin)``: turn about the body's own y axis, then yaw, (n, 4)."""
    cz, sz = np.cos(0.5 * yaw), np.sin(0.5 * yaw)
    cy, sy = np.cos(0.5 * spin), np.sin(0.5 * spin)
    return np.column_stack([cz * cy, -sz * sy, cz * sy, sz * cy])


def _with_height(xy: np.ndarray, z: float) -> np.ndarray:
    return np.column_stack([xy, np.full(len(xy), z)])


def _flywheel_offset(name: str, geo: _Geometry, index_in_box: int) -> tuple[float, float]:
    """Carbody-frame ``(x, y)`` [m] of flywheel ``name`` (e.g. ``"ly1l/flywheel0"``)."""
    match = _FLYWHEEL_NAME.match(name)
    if match is None:
        raise ParameterError(
            f"flywheel body name must be 'ly<1|2><l|r>/flywheel<k>' or "
            f"'lx<1|2><l|r>/flywheel<k>' (network at an axle box), got {name!r}"
        )
    direction, wheelset, side, _ = match.groups()
    sign = 1.0 if wheelset == "1" else -1.0
    side_sign = 1.0 if side == "l" else -1.0
    x = sign * (geo.lwx - (_LX_SETBACK if direction == "x" else 0.0))
    y = side_sign * (geo.lx + index_in_box * _FLYWHEEL_STACK)
    return x, y


def _bodies(
    result: RunResult,
    keep: np.ndarray,
    line: _Centreline,
    geo: _Geometry,
    e: float,
) -> tuple[list[BodyTrace], np.ndarray]:
    """Carbody, wheelsets and flywheels; returns them and the origin subtracted."""
    s = np.asarray(result.track_s, dtype=float)[keep]
    yc = np.asarray(result.yc, dtype=float)[keep]
    psic = np.asarray(result.psic, dtype=float)[keep]
    y = np.asarray(result.y, dtype=float)[keep]
    psi = np.asarray(result.psi, dtype=float)[keep]

    car_xy, car_theta = line.place(s, e * yc)
    origin = car_xy[0].copy()
    car_yaw = car_theta + e * psic
    bodies = [
        BodyTrace(
            "carbody",
            "box",
            _CARBODY_HALF_SIZE,
            _with_height(car_xy - origin, _CARBODY_HEIGHT),
            _yaw_quat(car_yaw),
            color=_CARBODY_COLOR,
        )
    ]
    wheelset_size = (geo.r0, 2.0 * (geo.lwy + _WHEEL_OVERHANG))
    for j, station in enumerate((geo.lwx, -geo.lwx)):
        xy, theta = line.place(s + station, e * y[:, j])
        bodies.append(
            BodyTrace(
                f"wheelset_{j + 1}",
                "cylinder",
                wheelset_size,
                _with_height(xy - origin, geo.r0),
                _yaw_quat(theta + e * psi[:, j]),
                color=_WHEELSET_COLOR,
            )
        )

    cos_c, sin_c = np.cos(car_yaw), np.sin(car_yaw)
    per_box: dict[str, int] = {}
    r = geo.flywheel_radius
    for name in sorted(result.flywheels):
        box = name.split("/", 1)[0]
        k = per_box.get(box, 0)
        per_box[box] = k + 1
        dx, dy = _flywheel_offset(name, geo, k)
        xy = car_xy - origin + np.column_stack([cos_c * dx - sin_c * dy, sin_c * dx + cos_c * dy])
        pos = _with_height(xy, geo.r0)
        quat = _yaw_then_spin_quat(car_yaw, e * np.asarray(result.flywheels[name])[keep])
        bodies.append(
            BodyTrace(
                f"flywheel/{name}",
                "cylinder",
                (r, _FLYWHEEL_LENGTH),
                pos,
                quat,
                color=_FLYWHEEL_COLOR,
            )
        )
        # A spinning disc looks still; a bar across its faces shows the turning.
        bodies.append(
            BodyTrace(
                f"flywheel/{name}_spoke",
                "box",
                (0.9 * r, 0.5 * _FLYWHEEL_LENGTH + 0.005, 0.15 * r),
                pos,
                quat,
                color=_SPOKE_COLOR,
            )
        )
    return bodies, origin


def _track_lines(
    track: Track,
    line: _Centreline,
    s_lo: float,
    s_hi: float,
    geo: _Geometry,
    e: float,
    origin: np.ndarray,
) -> tuple[np.ndarray, list[np.ndarray]]:
    num = int(math.ceil((s_hi - s_lo) / _LINE_STEP)) + 1
    s = np.linspace(s_lo, s_hi, min(max(num, 2), _MAX_LINE_POINTS))
    alignment = e * track.sample(s).lateral
    centre, _ = line.place(s, alignment)
    left, _ = line.place(s, alignment + geo.lwy)
    right, _ = line.place(s, alignment - geo.lwy)
    return (
        _with_height(centre - origin, 0.0),
        [_with_height(left - origin, 0.0), _with_height(right - origin, 0.0)],
    )


def _scalars(result: RunResult, keep: np.ndarray) -> dict[str, np.ndarray]:
    out = {"accel/carbody_lateral": np.asarray(result.accel)[keep]}
    for group in ("creep_fy", "creep_fx", "tgamma"):
        values = np.asarray(getattr(result, group))[keep]
        for j, wheel in enumerate(WHEEL_NAMES):
            out[f"{group}/{wheel}"] = values[:, j]
    y, psi = np.asarray(result.y)[keep], np.asarray(result.psi)[keep]
    out["displacement/y1"] = 1e3 * y[:, 0]
    out["displacement/y2"] = 1e3 * y[:, 1]
    out["displacement/yc"] = 1e3 * np.asarray(result.yc)[keep]
    out["yaw/psi1"] = 1e3 * psi[:, 0]
    out["yaw/psi2"] = 1e3 * psi[:, 1]
    out["yaw/psic"] = 1e3 * np.asarray(result.psic)[keep]
    return out


def record_run(
    result: RunResult,
    path: str | os.PathLike[str],
    *,
    vehicle: TwoAxleVehicle | None = None,
    exaggeration: float = DEFAULT_EXAGGERATION,
    decimate: int | None = None,
    meta: Mapping[str, Any] | None = None,
    extra_parts: Sequence[Any] = (),
) -> Path:
    """Write a rerun recording of a two-axle run for offline replay.

    Parameters
    ----------
    result : RunResult
        From :func:`railmj.simulate.simulate`; its ``config`` must hold the track and
        the vehicle geometry the run used.
    path : str or os.PathLike
        Destination ``.rrd`` file (its directory must exist); written atomically.
    vehicle : TwoAxleVehicle, optional
        The run's vehicle, for drawing sizes (gauge, rolling radius, flywheel radius);
        by default they are read from ``result.config["vehicle"]``.
    exaggeration : float
        Factor [-] on lateral displacements, yaws and flywheel angles in the 3D view
        (stated in the recording's ``info``). Plots are true scale.
    decimate : int, optional
        Keep every k-th sample; by default the smallest k that writes at most
        :data:`MAX_FRAMES` frames. Samples are picked, not filtered.
    meta : mapping, optional
        Extra rows for the ``info`` table (after the run summary).
    extra_parts : sequence of RecordingPart
        Further parts for the same file (e.g. an optimiser's convergence curves,
        :func:`railmj.recording.convergence_part`).

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ParameterError
        If ``exaggeration`` is not positive, ``decimate`` is not a positive integer, an
        array of ``result`` has the wrong shape or a flywheel name does not name an
        axle box.
    ConfigError
        If ``result.config`` lacks the track or the vehicle geometry.

    Notes
    -----
    Entities on the timeline ``time``: ``world/carbody`` (box), ``world/wheelset_1``
    (front) and ``world/wheelset_2`` (cylinders), ``world/flywheel/<network>/<flywheel>``
    (e.g. ``world/flywheel/ly1l/flywheel0``, with a ``..._spoke`` bar); static
    ``world/track/{centreline,rail_left,rail_right}``;
    plots ``plots/accel/carbody_lateral`` [m/s²], ``plots/creep_fy/<wheel>``,
    ``plots/creep_fx/<wheel>``, ``plots/tgamma/<wheel>`` [N],
    ``plots/displacement/{y1,y2,yc}`` [mm], ``plots/yaw/{psi1,psi2,psic}`` [mrad];
    wheels ``front_left, front_right, rear_left, rear_right``.
    """
    n = _check_result(result)
    e = check_positive("exaggeration", exaggeration, "-")
    k = _decimation(decimate, n)
    geo = _geometry(result, vehicle)
    try:
        track = make_track(result.config["track"])
    except KeyError:
        raise ConfigError("result.config must hold the run's 'track' config") from None

    s_c = np.asarray(result.track_s, dtype=float)
    reach = max(geo.lwx, _CARBODY_HALF_SIZE[0]) + _LINE_MARGIN
    s_lo, s_hi = float(s_c.min()) - reach, float(s_c.max()) + reach
    if track.s_range is not None:  # the run itself stayed inside, the drawing must too
        s_lo, s_hi = max(s_lo, track.s_range[0]), min(s_hi, track.s_range[1])
    line = _Centreline(track, s_lo, s_hi, float(s_c[0]))

    keep = np.arange(0, n, k)
    bodies, origin = _bodies(result, keep, line, geo, e)
    centre, rails = _track_lines(track, line, s_lo, s_hi, geo, e, origin)
    part = run_part(
        np.asarray(result.time, dtype=float)[keep],
        bodies,
        _scalars(result, keep),
        track_centreline=centre,
        rails=rails,
        units=UNITS,
        name="run",
    )
    info: dict[str, Any] = {
        "exaggeration": (
            f"{e:g}x on lateral displacements, yaws and flywheel angles in the 3D view "
            "(rails include the alignment irregularity, also exaggerated); plots are "
            "true scale"
        ),
        "frames": f"{keep.size} of {n} samples (every k-th, k = {k}; picked, not filtered)",
        "world": (
            "x along the track at t = 0, y to the left, z up from the rail top [m]; "
            f"origin at the carbody's first position (track s = {s_c[0]:.3f} m); "
            f"carbody CoG at {_CARBODY_HEIGHT} m, axles at r0 = {geo.r0} m"
        ),
        **result.summary(),
        "track_config": dict(result.config["track"]),
        **(meta or {}),
    }
    return write_recording(path, [*extra_parts, part], meta=info)
