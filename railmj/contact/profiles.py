"""Wheel and rail cross-section profiles: the profile and its smooth interpolant.

Profile axes
------------
Every :class:`Profile` holds its points in its **own axes**, in metres:

* ``y`` lateral, **positive towards the field side** (away from the track centre), so
  a wheel's flange and a rail's gauge face lie at negative ``y``. These are railmj's
  track axes (x forward, y left, z up) for the *left* wheel and rail; the right-hand
  ones are their mirror images (:meth:`Profile.mirror` gives the mirror image).
* ``z`` vertical, **up**. A rail's ``z`` is the height of its running surface (rail
  material below the curve); a wheel's ``z`` is the height of its tread surface above
  the lowest point of the nominal rolling circle (wheel material above the curve), so
  the rolling radius at lateral position ``y`` is ``r0 - z(y)`` and the flange tip has
  ``z`` about -28 mm for an S1002 wheel.
* a wheel's origin is its tape (nominal rolling) circle; ``flange_back`` is the lateral
  position of its flange back face (-70 mm in the SIMPACK/UIC convention).
* ``y`` must be strictly monotonic along the file's points for both kinds: the contact
  search treats each profile as a height function ``z(y)`` (a vertical gap), which a
  re-entrant curve (an undercut gauge face, a worn lip) cannot be; crop such profiles to
  the running surface.

Reading SIMPACK and CSV files is :mod:`railmj.contact.profile_files`, the checks on a
profile's points :mod:`railmj.contact.profile_checks`, the shipped S1002 and UIC60
:mod:`railmj.contact.shipped_profiles`.

The points are joined by a parametric cubic spline ``(y(s), z(s))`` in chord length
``s`` (FITPACK ``splprep``), interpolating by default. A parametric spline stays well
conditioned on the near-vertical flange back and gauge face, where ``z(y)`` is almost
singular and a spline in ``y`` overshoots; it is C2, so slope and curvature are
continuous. Interpolation (no smoothing) suits the shipped profiles, which are samples
of analytic definitions to about 1e-7 mm; for measured profiles give ``smoothing``,
the standard deviation of the measurement noise [m], and the spline's residual is
bounded by ``n smoothing²``. Points closer than :data:`MIN_POINT_DISTANCE` to their
predecessor are dropped first: at 8 significant figures their spacing is rounding noise
and would make the slope there noise too.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from scipy.interpolate import splev, splprep

from railmj.contact.profile_checks import check_points, check_wheel
from railmj.core.errors import ParameterError

__all__ = [
    "MIN_POINT_DISTANCE",
    "PROFILE_KINDS",
    "SIMPACK_FLANGE_BACK",
    "Profile",
]

PROFILE_KINDS = ("wheel", "rail")
"""The two kinds of profile."""

MIN_POINT_DISTANCE = 1e-5
"""Points closer than this to the previous kept point are dropped [m] (0.01 mm)."""

# Dense resampling of the spline used for look-ups and by the contact search [m].
_DENSE_STEP = 2e-5
SIMPACK_FLANGE_BACK = -0.070
"""Flange-back position of a wheel profile in the SIMPACK/UIC convention [m]: the
profile's origin (tape circle) is 70 mm from the flange back."""


@dataclass(frozen=True, eq=False)
class Profile:
    """A wheel or rail cross-section in its own axes (see the module docstring).

    Parameters
    ----------
    y, z : array_like, shape (n,)
        Lateral (positive towards the field side) and vertical (up) coordinates [m],
        ``y`` strictly increasing.
    kind : str
        ``"wheel"`` or ``"rail"``.
    name : str
        Short name (e.g. ``"S1002"``).
    source : str
        Where the points came from (file, processing applied).
    inclination : float
        Rails only: the inclination (cant) already in the data, as a slope [-]
        (1/40 for the shipped, pre-inclined UIC60); positive tilts the rail head
        towards the track centre.
    flange_back : float or None
        Wheels only: lateral position of the flange back face in the profile's axes
        [m]; ``None`` for rails.
    smoothing : float
        Standard deviation of the noise the spline may smooth out [m]; 0 interpolates.
    mirrored : bool
        True for a mirror image (:meth:`mirror`): ``y`` then points towards the track
        centre (the right-hand profile in track axes) and a wheel's flange lies at
        positive ``y``. The contact geometry takes unmirrored profiles only.

    Raises
    ------
    ParameterError
        Non-finite, too few or non-increasing points, implausible sizes, a wheel
        without a flange.
    """

    y: np.ndarray
    z: np.ndarray
    kind: str
    name: str = "profile"
    source: str = ""
    inclination: float = 0.0
    flange_back: float | None = None
    smoothing: float = 0.0
    mirrored: bool = False
    _lines: tuple = field(default=(), repr=False)

    def __post_init__(self):
        if self.kind not in PROFILE_KINDS:
            raise ParameterError(f"kind must be one of {list(PROFILE_KINDS)}, got {self.kind!r}")
        y = np.array(self.y, dtype=float).ravel()
        z = np.array(self.z, dtype=float).ravel()
        where = self.source or self.name
        if y.shape != z.shape:
            raise ParameterError(
                f"profile {where}: y and z must have the same length, got {y.size} and {z.size}"
            )
        check_points(y, z, where, self.kind, _lines_or_index(self._lines, y.size), "m")
        y.flags.writeable = False
        z.flags.writeable = False
        object.__setattr__(self, "y", y)
        object.__setattr__(self, "z", z)
        if not math.isfinite(self.smoothing) or self.smoothing < 0:
            raise ParameterError(f"smoothing must be >= 0 [m], got {self.smoothing!r} m")
        if not math.isfinite(self.inclination) or abs(self.inclination) > 0.2:
            raise ParameterError(
                f"inclination must be a slope in [-0.2, 0.2] [-] (1/40 = 0.025), "
                f"got {self.inclination!r}"
            )
        if self.kind == "wheel":
            fb = SIMPACK_FLANGE_BACK if self.flange_back is None else float(self.flange_back)
            object.__setattr__(self, "flange_back", fb)
            check_wheel(self)
        elif self.flange_back is not None:
            raise ParameterError(f"flange_back is for wheels only, got {self.flange_back!r} m")

    # -- identity ---------------------------------------------------------------------

    def content_hash(self) -> str:
        """SHA-256 of the points and every attribute that changes the geometry."""
        h = hashlib.sha256()
        h.update(self.kind.encode())
        h.update(np.ascontiguousarray(self.y).tobytes())
        h.update(np.ascontiguousarray(self.z).tobytes())
        h.update(repr((self.inclination, self.flange_back, self.smoothing)).encode())
        return h.hexdigest()

    def __repr__(self) -> str:
        return (
            f"Profile(kind={self.kind!r}, name={self.name!r}, n={self.y.size}, "
            f"y=[{1e3 * self.y[0]:.2f}, {1e3 * self.y[-1]:.2f}] mm, source={self.source!r})"
        )

    # -- transformations ---------------------------------------------------------------

    def mirror(self) -> Profile:
        """The mirror image ``y -> -y`` (e.g. the right-hand profile in track axes).

        The points stay in increasing ``y``; ``mirrored`` toggles. Use it for plotting
        or exporting: :mod:`railmj.contact.geometry` takes the unmirrored profile and
        mirrors the right side itself.
        """
        fb = None if self.flange_back is None else -self.flange_back
        return _replace(
            self, y=-self.y[::-1], z=self.z[::-1], mirrored=not self.mirrored, flange_back=fb
        )

    # -- the smooth interpolant ---------------------------------------------------------

    @cached_property
    def _spline(self):
        y, z = _thin(self.y, self.z)
        s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(y), np.diff(z)))])
        sm = self.smoothing
        tck, _ = splprep([y, z], u=s, k=3, s=y.size * sm * sm, quiet=1)
        return tck, float(s[-1])

    @cached_property
    def dense(self) -> dict[str, np.ndarray]:
        """The spline sampled every 0.02 mm of arc length.

        Returns
        -------
        dict
            ``s`` arc length [m], ``y``, ``z`` [m], ``angle`` slope angle
            ``atan2(dz, dy)`` [rad], ``curvature`` signed curvature [1/m] (positive
            where the curve is concave up), each of shape (m,). ``y`` is made
            non-decreasing (the spline may wobble by < 1e-9 m on near-vertical
            flanks).
        """
        tck, length = self._spline
        n = max(int(math.ceil(length / _DENSE_STEP)) + 1, 8)
        s = np.linspace(0.0, length, n)
        y, z = splev(s, tck)
        dy, dz = splev(s, tck, der=1)
        ddy, ddz = splev(s, tck, der=2)
        curv = (dy * ddz - dz * ddy) / np.maximum(np.hypot(dy, dz), 1e-300) ** 3
        y = np.maximum.accumulate(np.asarray(y))
        out = {
            "s": s,
            "y": y,
            "z": np.asarray(z),
            "angle": np.arctan2(dz, dy),
            "curvature": curv,
        }
        for v in out.values():
            v.flags.writeable = False
        return out

    def _arc_of(self, y: np.ndarray) -> np.ndarray:
        """Arc length at lateral positions ``y`` (Newton on ``y(s)``, 3 steps)."""
        d = self.dense
        tck, length = self._spline
        s = np.interp(y, d["y"], d["s"])
        for _ in range(3):
            ys = splev(s, tck)[0]
            dys = splev(s, tck, der=1)[0]
            s = np.clip(s - (ys - y) / np.where(np.abs(dys) > 1e-6, dys, 1e-6), 0.0, length)
        return s

    def _check_inside(self, y, what: str) -> np.ndarray:
        arr = np.asarray(y, dtype=float)
        lo, hi = self.y[0], self.y[-1]
        bad = ~np.isfinite(arr) | (arr < lo - 1e-12) | (arr > hi + 1e-12)
        if np.any(bad):
            first = float(np.asarray(arr)[bad].flat[0])
            raise ParameterError(
                f"{what}: y must lie within the {self.kind} profile {self.name!r}, "
                f"[{1e3 * lo:.3f}, {1e3 * hi:.3f}] mm, got {1e3 * first:.3f} mm"
            )
        return arr

    def height(self, y):
        """Height ``z(y)`` of the spline [m] at lateral positions ``y`` [m]."""
        arr = self._check_inside(y, "height")
        z = splev(self._arc_of(arr.ravel()), self._spline[0])[1]
        return np.reshape(z, arr.shape)[()]

    def slope(self, y):
        """Slope ``dz/dy`` [-] of the spline at ``y`` [m]."""
        arr = self._check_inside(y, "slope")
        dy, dz = splev(self._arc_of(arr.ravel()), self._spline[0], der=1)
        return np.reshape(np.asarray(dz) / np.asarray(dy), arr.shape)[()]

    def curvature(self, y):
        """Signed curvature [1/m] at ``y`` [m]: ``z'' / (1 + z'^2)^1.5``.

        Positive where the profile is concave up: a convex wheel tread (material above,
        bulging down) and a hollow rail have positive curvature, a rail crown negative.
        """
        arr = self._check_inside(y, "curvature")
        s = self._arc_of(arr.ravel())
        tck = self._spline[0]
        dy, dz = splev(s, tck, der=1)
        ddy, ddz = splev(s, tck, der=2)
        k = (np.asarray(dy) * ddz - np.asarray(dz) * ddy) / np.hypot(dy, dz) ** 3
        return np.reshape(k, arr.shape)[()]

    @property
    def flange_tip(self) -> float:
        """Wheels: lateral position of the flange tip (lowest point) [m]."""
        if self.kind != "wheel":
            raise ParameterError(f"flange_tip is defined for wheels, not a {self.kind}")
        return float(self.y[int(np.argmin(self.z))])


def _replace(p: Profile, **changes) -> Profile:
    kw = {
        "y": p.y,
        "z": p.z,
        "kind": p.kind,
        "name": p.name,
        "source": p.source,
        "inclination": p.inclination,
        "flange_back": p.flange_back,
        "smoothing": p.smoothing,
        "mirrored": p.mirrored,
    }
    kw.update(changes)
    return Profile(**kw)


def _thin(y: np.ndarray, z: np.ndarray):
    keep = [0]
    for i in range(1, y.size):
        j = keep[-1]
        if math.hypot(y[i] - y[j], z[i] - z[j]) >= MIN_POINT_DISTANCE:
            keep.append(i)
    if keep[-1] != y.size - 1:
        keep[-1] = y.size - 1
    idx = np.asarray(keep)
    return y[idx], z[idx]


def _lines_or_index(lines, n) -> tuple:
    return tuple(lines) if len(lines) == n else tuple(f"point {i + 1}" for i in range(n))
