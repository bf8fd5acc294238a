"""Design geometry and discrete events: kinds ``curve`` and ``kink``.

Both are defined for every s (a curve is straight before and after itself, a kink is
zero outside its length); piecewise-linear quantities have right-continuous slopes
(at a breakpoint the slope of the segment that starts there).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from railmj.core.constants import GRAVITY
from railmj.core.errors import ParameterError, TrackError
from railmj.core.schema import check_finite, check_kind_keys, check_positive

from .base import Track, TrackSample, keyword_factory

#: Nominal lateral distance between the rail contact points [m] for cant heights.
TRACK_WIDTH = 1.5
#: the largest cant railmj takes [rad]: anything larger is surely a unit error (mm as rad)
MAX_CANT = 0.5
_MAX_CANT_HEIGHT = 0.25  # m; railways allow up to ~0.2 m: more is a height in mm
#: plausible curve radii [m]: below, a wheelset cannot run; above, a radius in mm
_RADIUS_RANGE = (10.0, 1e5)
#: the longest curve segment railmj takes [m] (100 km): more is a length in mm
_MAX_SEGMENT = 1e5
_MAX_KINK = 0.1  # m; likewise for a kink amplitude given in mm


def cant_angle(height: float, track_width: float = TRACK_WIDTH) -> float:
    """Cant angle [rad] of a cant ``height`` [m] over ``track_width`` [m].

    >>> round(cant_angle(0.100), 6)  # 100 mm over 1.5 m
    0.066716
    """
    height = check_finite("height", height, "m")
    track_width = check_positive("track_width", track_width, "m")
    if abs(height) >= track_width:
        raise ParameterError(
            f"height must be below track_width = {track_width!r} m, got {height!r} m"
        )
    return math.asin(height / track_width)


def cant_height(cant: float, track_width: float = TRACK_WIDTH) -> float:
    """Cant height [m] over ``track_width`` [m] of a cant angle ``cant`` [rad] (the
    inverse of :func:`cant_angle`).

    >>> round(cant_height(cant_angle(0.100)), 12)
    0.1
    """
    cant = check_finite("cant", cant, "rad")
    track_width = check_positive("track_width", track_width, "m")
    return track_width * math.sin(cant)


def cant_deficiency(
    speed: float,
    radius: float,
    cant: float,
    track_width: float = TRACK_WIDTH,
    gravity: float = GRAVITY,
) -> float:
    """Cant deficiency [m]: ``track_width (V²/(g|R|) − sin cant)``.

    Parameters
    ----------
    speed : float
        Vehicle speed V [m/s].
    radius : float
        Curve radius R [m] (sign ignored).
    cant : float
        Applied cant [rad].
    """
    v = check_finite("speed", speed, "m/s")
    r = check_finite("radius", radius, "m")
    if r == 0:
        raise ParameterError("radius must be nonzero [m], got 0 m")
    return track_width * (v * v / (gravity * abs(r)) - math.sin(cant))


class Curve(Track):
    """Straight, linear transition, steady curve, linear transition, straight.

    Curvature and cant rise linearly in s over the entry transition from 0 to
    ``1/radius`` and ``cant``, stay constant over ``steady``, and fall linearly to 0
    over the exit transition.  ``curvature_ds`` is the exact (piecewise constant)
    slope.  Before s = 0 and after the exit transition the track is straight.

    Parameters
    ----------
    radius : float
        Steady radius [m]; the sign gives the direction (positive = left curve).
    cant : float
        Steady cant [rad], >= 0, banked towards the inside of the curve; the sample's
        ``cant`` carries the curve's sign. A config may give ``cant_height`` [m] instead
        (:func:`cant_from`).
    straight_in, transition_in, steady, transition_out, straight_out : float
        Segment lengths [m]; transitions must be > 0, the others >= 0.

    Examples
    --------
    The seed's curve test: 2 s straight, 1 s ramp, 6 s steady, 1 s ramp back.

    >>> c = Curve.from_times(20.0, [2, 1, 6, 1], radius=-500.0, cant=0.1)
    >>> steady = c.sample(100.0)  # 40 m straight, 20 m ramp, 120 m steady at 20 m/s
    >>> float(steady.curvature), float(steady.cant)
    (-0.002, -0.1)
    """

    kind = "curve"

    def __init__(
        self,
        *,
        radius: float,
        cant: float = 0.0,
        straight_in: float = 0.0,
        transition_in: float,
        steady: float,
        transition_out: float,
        straight_out: float = 0.0,
    ) -> None:
        self.radius = check_finite("curve.radius", radius, "m")
        lo, hi = _RADIUS_RANGE
        if not lo <= abs(self.radius) <= hi:
            raise ParameterError(
                f"curve.radius must be {lo:g} to {hi:g} m in magnitude (sign = direction), "
                f"got {radius!r} m" + (" (a radius in mm?)" if abs(self.radius) > hi else "")
            )
        self.cant = check_positive("curve.cant", cant, "rad", allow_zero=True)
        if self.cant >= MAX_CANT:
            raise ParameterError(
                f"curve.cant must be < {MAX_CANT} [rad], got {cant!r} rad "
                "(for a height give curve.cant_height [m])"
            )

        def length(name: str, v: float, zero: bool) -> float:
            x = check_positive(f"curve.{name}", v, "m", allow_zero=zero)
            if x > _MAX_SEGMENT:
                raise ParameterError(
                    f"curve.{name} must be <= {_MAX_SEGMENT:g} [m], got {v!r} m (a length in mm?)"
                )
            return x

        self.straight_in = length("straight_in", straight_in, True)
        self.transition_in = length("transition_in", transition_in, False)
        self.steady = length("steady", steady, True)
        self.transition_out = length("transition_out", transition_out, False)
        self.straight_out = length("straight_out", straight_out, True)
        a = self.straight_in
        b = a + self.transition_in
        c = b + self.steady
        d = c + self.transition_out
        k = 1.0 / self.radius
        self._knots = np.array([a, b, c, d])
        self._kappa = np.array([0.0, k, k, 0.0])
        self._cant = math.copysign(self.cant, self.radius) * np.array([0.0, 1.0, 1.0, 0.0])
        self._kappa_slopes = np.array(
            [0.0, k / self.transition_in, 0.0, -k / self.transition_out, 0.0]
        )

    @classmethod
    def from_times(
        cls, speed: float, times: Sequence[float], *, radius: float, cant: float = 0.0
    ) -> Curve:
        """Curve whose segments take ``times`` [s] at ``speed`` [m/s].

        ``times`` is ``[straight_in, transition_in, steady, transition_out]`` with an
        optional fifth ``straight_out``; each length is ``speed × time``.
        """
        v = check_positive("curve.speed", speed, "m/s")
        if isinstance(times, (str, bytes, Mapping)) or not isinstance(times, Sequence):
            raise TrackError(f"curve.times must be a list of 4 or 5 durations [s], got {times!r}")
        if len(times) not in (4, 5):
            raise TrackError(
                "curve.times must list [straight_in, transition_in, steady, "
                f"transition_out(, straight_out)] in s, got {len(times)} values "
                f"{list(times)!r}"
            )
        names = ("straight_in", "transition_in", "steady", "transition_out", "straight_out")
        lengths = {
            n: v * check_positive(f"curve.times[{i}] ({n})", t, "s", allow_zero=True)
            for i, (n, t) in enumerate(zip(names, times, strict=False))
        }
        return cls(radius=radius, cant=cant, **lengths)

    @property
    def steady_range(self) -> tuple[float, float]:
        """Where the curvature and cant are at their steady values, ``(s0, s1)`` [m]."""
        return float(self._knots[1]), float(self._knots[2])

    @property
    def length(self) -> float:
        """Total length of the five segments [m]."""
        return float(self._knots[-1] + self.straight_out)

    def sample(self, s: np.ndarray) -> TrackSample:
        s = np.asarray(s, dtype=float)
        z = np.zeros(s.shape)
        z.flags.writeable = False
        kappa = np.interp(s, self._knots, self._kappa)
        kappa_ds = self._kappa_slopes[np.searchsorted(self._knots, s, side="right")]
        cant = np.interp(s, self._knots, self._cant)
        return TrackSample(z, z, z, z, z, kappa, kappa_ds, cant)

    def describe(self) -> dict[str, Any]:
        return {
            "kind": "curve",
            "radius": self.radius,
            "cant": self.cant,
            "straight_in": self.straight_in,
            "transition_in": self.transition_in,
            "steady": self.steady,
            "transition_out": self.transition_out,
            "straight_out": self.straight_out,
        }


_CURVE_BY_LENGTHS = keyword_factory(Curve, "curve")


def cant_from(config: Mapping[str, Any], where: str) -> Mapping[str, Any]:
    """``config`` with its cant as ``cant`` [rad]: railmj takes the cant either as the
    angle ``cant`` [rad] or as the height ``cant_height`` [m] of the outer rail over
    :data:`TRACK_WIDTH` (``cant = asin(cant_height / TRACK_WIDTH)``), not both; ``where``
    names the table in errors."""
    if "cant_height" not in config:
        return config
    if "cant" in config:
        raise ParameterError(
            f"{where}cant [rad] and {where}cant_height [m] are two ways of giving one cant: "
            f"give one, got both ({config['cant']!r} rad and {config['cant_height']!r} m)"
        )
    height = check_positive(f"{where}cant_height", config["cant_height"], "m", allow_zero=True)
    if height > _MAX_CANT_HEIGHT:
        raise ParameterError(
            f"{where}cant_height must be <= {_MAX_CANT_HEIGHT} [m], got {height!r} m "
            "(a height in mm?)"
        )
    out = {k: v for k, v in config.items() if k != "cant_height"}
    out["cant"] = cant_angle(height)
    return out


def curve_factory(config: Mapping[str, Any]) -> Curve:
    """Build a ``curve`` from lengths [m] or from ``speed`` [m/s] and ``times`` [s]; its
    cant as ``cant`` [rad] or ``cant_height`` [m] (:func:`cant_from`)."""
    config = cant_from(config, "curve.")
    if "times" in config or "speed" in config:
        check_kind_keys(
            "curve",
            config,
            allowed=("radius", "cant", "speed", "times"),
            required=("radius", "speed", "times"),
        )
        return Curve.from_times(
            config["speed"],
            config["times"],
            radius=config["radius"],
            cant=config.get("cant", 0.0),
        )
    return _CURVE_BY_LENGTHS(config)


class Straight(Track):
    """Straight, perfect track (kind ``straight``, no keys): every channel zero at every
    s. For free responses (a wheelset released from an offset, the decreasing-speed
    hunting test) and as the base of a ``sum``, instead of a curve of huge radius.

    Examples
    --------
    >>> float(Straight().sample(12.0).lateral), Straight().describe()
    (0.0, {'kind': 'straight'})
    """

    kind = "straight"

    def sample(self, s: np.ndarray) -> TrackSample:
        return TrackSample.zeros(np.shape(s))

    def describe(self) -> dict[str, Any]:
        return {"kind": "straight"}


class Kink(Track):
    """Triangular lateral alignment kink (kind ``kink``).

    The alignment rises linearly from 0 at ``start`` to ``amplitude`` at
    ``start + length/2`` and returns linearly to 0 at ``start + length``; elsewhere it
    is zero.  ``lateral_ds`` is ``±2 amplitude / length`` on the two ramps.

    Parameters
    ----------
    amplitude : float
        Peak lateral shift [m], positive left (|amplitude| < 0.1 m).
    start : float
        Position where the kink begins [m].
    length : float
        Total length, up and down [m].

    Examples
    --------
    >>> k = Kink(amplitude=0.0117, start=100.0, length=6.0)
    >>> float(k.sample(103.0).lateral), round(float(k.sample(101.0).lateral_ds), 5)
    (0.0117, 0.0039)
    """

    kind = "kink"

    def __init__(self, *, amplitude: float, start: float, length: float) -> None:
        self.amplitude = check_finite("kink.amplitude", amplitude, "m")
        if abs(self.amplitude) >= _MAX_KINK:
            raise ParameterError(
                f"kink.amplitude must be below {_MAX_KINK} m in magnitude [m], got {amplitude!r} m"
            )
        self.start = check_finite("kink.start", start, "m")
        self.length = check_positive("kink.length", length, "m")
        half = self.length / 2.0
        slope = self.amplitude / half
        self._knots = np.array([self.start, self.start + half, self.start + self.length])
        self._values = np.array([0.0, self.amplitude, 0.0])
        self._slopes = np.array([0.0, slope, -slope, 0.0])

    def sample(self, s: np.ndarray) -> TrackSample:
        s = np.asarray(s, dtype=float)
        z = np.zeros(s.shape)
        z.flags.writeable = False
        lateral = np.interp(s, self._knots, self._values)
        lateral_ds = self._slopes[np.searchsorted(self._knots, s, side="right")]
        return TrackSample(lateral, lateral_ds, z, z, z, z, z, z)

    def describe(self) -> dict[str, Any]:
        return {
            "kind": "kink",
            "amplitude": self.amplitude,
            "start": self.start,
            "length": self.length,
        }
