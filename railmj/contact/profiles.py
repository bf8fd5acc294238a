"""Wheel and rail cross-section profiles: reading, checking, smooth interpolation.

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

File formats
------------
* SIMPACK profiles ``.prw`` (wheel) and ``.prr`` (rail): ``header.begin/end`` with
  ``type`` (1 wheel, 0 rail), a ``spline.begin/end`` block with processing flags
  (``shift.y``, ``shift.z``, ``mirror.y``, ``mirror.z``, ``inversion``,
  ``units.len.f`` = user length units per metre, ...) and ``point.begin`` ...
  ``point.end`` with one ``y z [weight]`` line per point. ``!`` starts a comment; a
  point line starting with ``!`` is commented out. SIMPACK's own profile axes have z
  **down**; the reader applies the file's flags and then turns z up.
* CSV: a header line naming the columns with their units (``y_mm,z_mm``, ``y [mm],
  z [mm]`` or ``y_m,z_m``) and then one point per line, in the axes above (z up, y
  towards the field side; a wheel whose flange lies at positive y is mirrored and the
  mirroring recorded in ``source``). ``#`` starts a comment.

The smooth interpolant
----------------------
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
import re
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
from scipy.interpolate import splev, splprep

from railmj.core.errors import ConfigError, DataFileNotFoundError, ParameterError

__all__ = [
    "MIN_POINTS",
    "MIN_POINT_DISTANCE",
    "PROFILE_KINDS",
    "SHIPPED_PROFILES",
    "Profile",
    "read_profile",
    "shipped_profile",
]

PROFILE_KINDS = ("wheel", "rail")
"""The two kinds of profile."""

MIN_POINTS = 20
"""Fewest points a profile may have (after commented-out points are dropped)."""

MIN_POINT_DISTANCE = 1e-5
"""Points closer than this to the previous kept point are dropped [m] (0.01 mm)."""

# Plausible sizes [m] of a profile's lateral extent; outside them the length unit is
# probably wrong (mm read as m or m read as mm).
_EXTENT_MIN = 0.02
_EXTENT_MAX = 0.5
# A wheel's flange rises 20-40 mm above its tread (28 mm for S1002).
_FLANGE_HEIGHT_MIN = 0.010
_FLANGE_HEIGHT_MAX = 0.060
# Dense resampling of the spline used for look-ups and by the contact search [m].
_DENSE_STEP = 2e-5
SIMPACK_FLANGE_BACK = -0.070
"""Flange-back position of a wheel profile in the SIMPACK/UIC convention [m]: the
profile's origin (tape circle) is 70 mm from the flange back."""

_DATA_DIR = Path(__file__).resolve().parent / "data"
SHIPPED_PROFILES = {
    "S1002": ("MBench_S1002_v3.prw", "wheel", 0.0),
    "UIC60": ("MBench_UIC60_v3.prr", "rail", 1.0 / 40.0),
}
"""Shipped profiles: name -> (file in ``railmj/contact/data``, kind, rail inclination
already in the data as a slope). Both are the Manchester contact benchmark's (v3), as
distributed with the CONTACT package (Apache-2.0; see ``data/README.md``)."""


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
        _check_points(y, z, where, self.kind, _lines_or_index(self._lines, y.size), "m")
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
            _check_wheel(self)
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


# ---------------------------------------------------------------------------------------
# Checks
# ---------------------------------------------------------------------------------------


def _check_points(y, z, where: str, kind: str, lines: tuple, unit: str) -> None:
    """Finite, enough points, strictly increasing y, plausible extent (values in m)."""
    if y.size < MIN_POINTS:
        raise ParameterError(
            f"profile {where}: needs at least {MIN_POINTS} points, got {y.size}"
            + (" (empty)" if y.size == 0 else "")
        )
    for name, arr in (("y", y), ("z", z)):
        bad = ~np.isfinite(arr)
        if np.any(bad):
            i = int(np.argmax(bad))
            raise ParameterError(
                f"profile {where}, {lines[i]}: {name} must be finite [mm], got {float(arr[i])!r}"
            )
    dy = np.diff(y)
    if np.any(dy <= 0):
        i = int(np.argmax(dy <= 0))
        raise ParameterError(
            f"profile {where}, {lines[i + 1]}: y must increase strictly along the "
            f"profile (the contact search needs a height function z(y); crop a re-entrant "
            f"flank to the running surface), got y = {1e3 * y[i + 1]:.6g} mm after "
            f"{1e3 * y[i]:.6g} mm ({lines[i]})"
        )
    extent = float(y[-1] - y[0])
    if extent > _EXTENT_MAX:
        hint = (
            " - the values look like millimetres read as metres; check the length unit"
            if _EXTENT_MIN <= extent / 1000.0 <= _EXTENT_MAX
            else ""
        )
        raise ParameterError(
            f"profile {where}: lateral extent {extent:.6g} m is implausible for a {kind} "
            f"(expected {1e3 * _EXTENT_MIN:.0f}-{1e3 * _EXTENT_MAX:.0f} mm){hint}"
        )
    if extent < _EXTENT_MIN:
        hint = (
            " - the values look like metres read as millimetres; check the length unit"
            if _EXTENT_MIN <= extent * 1000.0 <= _EXTENT_MAX
            else ""
        )
        raise ParameterError(
            f"profile {where}: lateral extent {1e3 * extent:.6g} mm is implausible for a "
            f"{kind} (expected {1e3 * _EXTENT_MIN:.0f}-{1e3 * _EXTENT_MAX:.0f} mm){hint}"
        )


def _check_wheel(p: Profile) -> None:
    where = p.source or p.name
    sgn = -1.0 if p.mirrored else 1.0  # mirrored: flange at positive y
    if not (p.y[0] <= 0.0 <= p.y[-1]):
        raise ParameterError(
            f"wheel profile {where}: the origin (tape circle, y = 0) must lie within the "
            f"profile, got y from {1e3 * p.y[0]:.3f} to {1e3 * p.y[-1]:.3f} mm"
        )
    z0 = float(np.interp(0.0, p.y, p.z))
    i_tip = int(np.argmin(p.z))
    height = z0 - float(p.z[i_tip])
    y_tip = sgn * float(p.y[i_tip])
    if not (_FLANGE_HEIGHT_MIN <= height <= _FLANGE_HEIGHT_MAX) or y_tip >= 0.0:
        raise ParameterError(
            f"wheel profile {where}: no flange found on the track-centre side: lowest "
            f"point {1e3 * height:.3f} mm below the tape circle at "
            f"y = {1e3 * p.y[i_tip]:.3f} mm (a flange is "
            f"{1e3 * _FLANGE_HEIGHT_MIN:.0f}-{1e3 * _FLANGE_HEIGHT_MAX:.0f} mm deep, at "
            f"y < 0 in the profile's axes); is z measured downwards?"
        )
    fb = sgn * float(p.flange_back)
    if not math.isfinite(fb) or not (-0.2 < fb < y_tip):
        raise ParameterError(
            f"wheel profile {where}: flange_back must lie beyond the flange tip "
            f"(y < {1e3 * y_tip:.3f} mm) and within 200 mm, got {1e3 * sgn * fb:.3f} mm"
        )
    y_end = float(p.y[0]) if sgn > 0 else -float(p.y[-1])
    if y_end < fb - 5e-4:
        raise ParameterError(
            f"wheel profile {where}: points at y = {1e3 * sgn * y_end:.3f} mm lie beyond "
            f"the flange back at {1e3 * sgn * fb:.3f} mm; give the profile's flange_back [m]"
        )


# ---------------------------------------------------------------------------------------
# Reading
# ---------------------------------------------------------------------------------------

_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eEdD][-+]?\d+)?"
_KEYVAL = re.compile(r"^\s*([A-Za-z_][\w.]*)\s*=\s*(.*?)\s*$")


def _strip_comment(line: str) -> str:
    i = line.find("!")
    return line if i < 0 else line[:i]


def _parse_simpack(path: Path, text: str):
    """Header values and point rows ``(lineno, y, z)`` of a SIMPACK profile file."""
    values: dict[str, str] = {}
    rows: list[tuple[int, float, float]] = []
    in_points = False
    saw_points = False
    section: list[str] = []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        stripped = raw.strip()
        low = _strip_comment(stripped).strip().lower()
        if low.startswith("point.begin"):
            in_points, saw_points = True, True
            continue
        if low.startswith("point.end"):
            in_points = False
            continue
        if re.fullmatch(r"[a-z_][\w]*\.begin", low):
            section.append(low[: -len(".begin")])
            continue
        if re.fullmatch(r"[a-z_][\w]*\.end", low):
            if section:
                section.pop()
            continue
        if in_points:
            if not stripped or stripped.startswith("!"):
                continue  # a comment or a commented-out point
            parts = re.split(r"[\s,;]+", _strip_comment(stripped).strip())
            try:
                y, z = float(parts[0].replace("D", "E")), float(parts[1].replace("D", "E"))
            except (IndexError, ValueError):
                raise ConfigError(
                    f"{path}, line {lineno}: a point line needs two numbers 'y z' "
                    f"(in the file's length unit), got {stripped!r}"
                ) from None
            rows.append((lineno, y, z))
            continue
        m = _KEYVAL.match(_strip_comment(raw))
        if m:
            key = ".".join([*section[-1:], m.group(1).lower()])
            values[key] = m.group(2).strip().strip("'\"")
    if not saw_points:
        raise ConfigError(
            f"{path}: no 'point.begin' ... 'point.end' block found; is this a SIMPACK "
            f"profile (.prw/.prr)?"
        )
    return values, rows


def _number(values: dict, key: str, default: float, path: Path) -> float:
    if key not in values:
        return default
    try:
        v = float(values[key].replace("D", "E"))
    except ValueError:
        raise ConfigError(f"{path}: {key} must be a number, got {values[key]!r}") from None
    if not math.isfinite(v):
        raise ConfigError(f"{path}: {key} must be finite, got {values[key]!r}")
    return v


def _flag(values: dict, key: str, path: Path) -> bool:
    v = _number(values, key, 0.0, path)
    if v not in (0.0, 1.0):
        raise ConfigError(f"{path}: {key} must be 0 or 1, got {values[key]!r}")
    return v == 1.0


def _read_simpack(path: Path, text: str, kind: str | None):
    values, rows = _parse_simpack(path, text)
    ftype = values.get("header.type")
    file_kind = {"1": "wheel", "0": "rail"}.get(ftype or "", None)
    ext_kind = {".prw": "wheel", ".prr": "rail"}.get(path.suffix.lower())
    if ftype is not None and file_kind is None:
        raise ConfigError(f"{path}: header type must be 0 (rail) or 1 (wheel), got {ftype!r}")
    found = file_kind or ext_kind
    if kind is not None and found is not None and kind != found:
        raise ConfigError(
            f"{path}: the file describes a {found} profile (header type {ftype}, "
            f"extension {path.suffix!r}), but kind={kind!r} was asked for"
        )
    kind = kind or found
    if kind is None:
        raise ConfigError(f"{path}: cannot tell wheel from rail; give kind='wheel' or 'rail'")
    factor = _number(values, "spline.units.len.f", 1.0, path)
    if factor <= 0:
        raise ConfigError(
            f"{path}: units.len.f (length units per metre) must be > 0, got {factor!r}"
        )
    if _number(values, "spline.rotate", 0.0, path) != 0.0:
        raise ConfigError(
            f"{path}: rotate = {values['spline.rotate']} (angle units) is not supported; "
            f"rotate the points before loading (or give a rail's inclination instead)"
        )
    for key in ("spline.bound.y.min", "spline.bound.z.min"):
        lo = _number(values, key, 1.0, path)
        hi = _number(values, key.replace("min", "max"), 0.0, path)
        if lo < hi:
            raise ConfigError(
                f"{path}: {key[:-4]} bounds [{lo}, {hi}] are set; cropping is not "
                f"supported - crop the points before loading"
            )
    lines = tuple(f"line {r[0]}" for r in rows)
    y = np.array([r[1] for r in rows], dtype=float)
    z = np.array([r[2] for r in rows], dtype=float)
    y = y + _number(values, "spline.shift.y", 0.0, path)
    z = z + _number(values, "spline.shift.z", 0.0, path)
    notes = [f"units.len.f={factor:g}"]
    if _flag(values, "spline.mirror.y", path):
        y = -y
        notes.append("mirror.y")
    if _flag(values, "spline.mirror.z", path):
        z = -z
        notes.append("mirror.z")
    if _flag(values, "spline.inversion", path):
        y, z, lines = y[::-1], z[::-1], lines[::-1]
        notes.append("inversion")
    # SIMPACK's profile z points down; railmj's up.
    y_m, z_m = y / factor, -z / factor
    return kind, y_m, z_m, lines, "SIMPACK " + ", ".join(notes)


_CSV_UNIT = re.compile(r"^([yz])\s*(?:_|\[|\()?\s*(mm|m)\s*[\])]?$", re.IGNORECASE)


def _split_csv(line: str) -> list[str]:
    parts = [p.strip() for p in re.split(r"[,;\t]", line)]
    if len(parts) == 1:
        parts = line.split()
    return [p for p in parts if p]


def _read_csv(path: Path, text: str):
    header = None
    ys, zs, lines = [], [], []
    unit = "mm"
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        parts = _split_csv(line)
        if header is None:
            if re.fullmatch(_NUM, parts[0]):
                raise ConfigError(
                    f"{path}, line {lineno}: a CSV profile needs a header naming the "
                    f"columns and their unit, e.g. 'y_mm,z_mm' (or 'y_m,z_m'), got {raw!r}"
                )
            found = [_CSV_UNIT.match(c) for c in parts[:2]]
            if (
                len(found) < 2
                or not all(found)
                or [m.group(1).lower() for m in found] != ["y", "z"]
                or found[0].group(2).lower() != found[1].group(2).lower()
            ):
                raise ConfigError(
                    f"{path}, line {lineno}: header must name y then z with one length "
                    f"unit, 'y_mm,z_mm' or 'y_m,z_m', got {raw.strip()!r}"
                )
            header = parts
            unit = found[0].group(2).lower()
            continue
        try:
            ys.append(float(parts[0]))
            zs.append(float(parts[1]))
        except (IndexError, ValueError):
            raise ConfigError(
                f"{path}, line {lineno}: expected two numbers y, z [{unit}], got {raw.strip()!r}"
            ) from None
        lines.append(f"line {lineno}")
    factor = 1000.0 if unit == "mm" else 1.0
    return np.array(ys) / factor, np.array(zs) / factor, tuple(lines), f"CSV [{unit}]"


def _guess_kind(z: np.ndarray) -> str | None:
    """Rail if its top is inside and both ends drop away; wheel if a deep minimum (a
    flange tip) lies inside with the profile rising again beyond it (the flange back)."""
    n = z.size
    top, low = int(np.argmax(z)), int(np.argmin(z))
    rail = 3 <= top < n - 3 and min(z[top] - z[0], z[top] - z[-1]) > 0.003
    wheel = (
        3 <= low < n - 3
        and z.max() - z[low] > _FLANGE_HEIGHT_MIN
        and min(z[0], z[-1]) - z[low] > 0.002
    )
    if rail != wheel:
        return "rail" if rail else "wheel"
    return None


def read_profile(
    path,
    kind: str | None = None,
    *,
    inclination: float | None = None,
    flange_back: float | None = None,
    smoothing: float = 0.0,
    name: str | None = None,
) -> Profile:
    """Read a wheel or rail profile from a SIMPACK ``.prw``/``.prr`` or a CSV file.

    Parameters
    ----------
    path : str or Path
        The file. ``.prw``/``.prr`` (or any file with a ``point.begin`` block) is read
        as SIMPACK, anything else as CSV (see the module docstring for both formats).
    kind : {"wheel", "rail"}, optional
        Expected kind; by default taken from the SIMPACK header/extension, or for CSV
        from the shape (a deep minimum at one end is a flange). A mismatch with the
        file is an error.
    inclination : float, optional
        Rails: the inclination already in the data, as a slope [-] (e.g. 1/40). The
        default is 0 except for the shipped benchmark UIC60 file (recognised by its
        content), which is inclined 1:40.
    flange_back : float, optional
        Wheels: flange-back position in the profile's axes [m]; default -0.070 (the
        SIMPACK/UIC convention, tape circle 70 mm from the flange back).
    smoothing : float
        Noise standard deviation for a smoothing spline [m]; 0 interpolates.
    name : str, optional
        Short name; default the file's stem.

    Returns
    -------
    Profile
        In railmj's profile axes (metres, z up, y towards the field side).

    Raises
    ------
    DataFileNotFoundError
        The file does not exist.
    ConfigError
        The file is malformed (no header or points block, bad numbers, wrong kind).
    ParameterError
        The points fail the checks (non-finite, too few, not monotonic, implausible
        size - a file in metres read as mm or vice versa is named as such - or a wheel
        without a flange). Messages name the file, the line and the value.

    Examples
    --------
    >>> from railmj.contact.profiles import SHIPPED_PROFILES, _DATA_DIR
    >>> p = read_profile(_DATA_DIR / SHIPPED_PROFILES["S1002"][0])
    >>> p.kind, round(1e3 * p.flange_back, 1), round(1e3 * p.flange_tip, 1)
    ('wheel', -70.0, -54.9)
    """
    from railmj.core.paths import input_file

    path = input_file(path, "profile file")
    if kind is not None and kind not in PROFILE_KINDS:
        raise ParameterError(f"kind must be one of {list(PROFILE_KINDS)}, got {kind!r}")
    raw = path.read_bytes()
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    digest = hashlib.sha256(raw).hexdigest()
    if path.suffix.lower() in (".prw", ".prr") or "point.begin" in text.lower():
        kind, y, z, lines, how = _read_simpack(path, text, kind)
    else:
        y, z, lines, how = _read_csv(path, text)
        if kind is None:
            kind = _guess_kind(z) if y.size >= MIN_POINTS else None
            if kind is None and y.size >= MIN_POINTS:
                raise ConfigError(
                    f"{path}: cannot tell from its shape whether this is a wheel or a "
                    f"rail; give kind='wheel' or kind='rail'"
                )
    where = str(path)
    # Orientation: increasing y; a wheel's flange at negative y.
    if y.size >= 2 and y[-1] < y[0]:
        y, z, lines = y[::-1], z[::-1], lines[::-1]
    _check_points(y, z, where, kind, lines, "m")
    if kind == "wheel" and y[int(np.argmin(z))] > 0.0 and not how.startswith("SIMPACK"):
        y, z, lines = -y[::-1], z[::-1], lines[::-1]
        how += ", mirrored (flange moved to the track-centre side)"
    known = _shipped_digests().get(digest)
    if inclination is None:
        inclination = known[1] if known else 0.0
    return Profile(
        y=y,
        z=z,
        kind=kind,
        name=name or (known[0] if known else path.stem),
        source=f"{path} ({how})",
        inclination=float(inclination) if kind == "rail" else 0.0,
        flange_back=flange_back if kind == "wheel" else None,
        smoothing=smoothing,
        _lines=lines,
    )


_DIGESTS: dict[str, tuple[str, float]] = {}


def _shipped_digests() -> dict[str, tuple[str, float]]:
    if not _DIGESTS:
        for key, (fname, _, incl) in SHIPPED_PROFILES.items():
            f = _DATA_DIR / fname
            if f.is_file():
                _DIGESTS[hashlib.sha256(f.read_bytes()).hexdigest()] = (key, incl)
    return _DIGESTS


_SHIPPED_CACHE: dict[str, Profile] = {}


def shipped_profile(name: str) -> Profile:
    """One of the shipped profiles: ``"S1002"`` (wheel) or ``"UIC60"`` (rail, 1:40).

    Parameters
    ----------
    name : str
        ``"S1002"`` or ``"UIC60"`` (case-insensitive; ``"60E1"`` is accepted for UIC60).

    Returns
    -------
    Profile
        The Manchester contact benchmark profile (v3). The UIC60 rail is already
        inclined 1:40 (``inclination = 0.025``).

    Raises
    ------
    ParameterError
        Unknown name.
    DataFileNotFoundError
        The data file is missing from the installation.

    Examples
    --------
    >>> r = shipped_profile("UIC60")
    >>> r.kind, r.inclination
    ('rail', 0.025)
    """
    key = str(name).strip().upper().replace("-", "").replace(" ", "")
    key = {"60E1": "UIC60", "UIC60E1": "UIC60"}.get(key, key)
    if key not in SHIPPED_PROFILES:
        raise ParameterError(
            f"shipped profile must be one of {sorted(SHIPPED_PROFILES)}, got {name!r}"
        )
    if key not in _SHIPPED_CACHE:
        fname, kind, incl = SHIPPED_PROFILES[key]
        path = _DATA_DIR / fname
        if not path.is_file():
            raise DataFileNotFoundError(
                f"shipped profile {key!r}: data file {str(path)!r} is missing from the "
                f"installation (package data railmj/contact/data)"
            )
        _SHIPPED_CACHE[key] = read_profile(path, kind, inclination=incl, name=key)
    return _SHIPPED_CACHE[key]


def is_shipped_name(spec) -> bool:
    """Whether ``spec`` names a shipped profile (rather than a file)."""
    if not isinstance(spec, str):
        return False
    key = spec.strip().upper().replace("-", "").replace(" ", "")
    return {"60E1": "UIC60", "UIC60E1": "UIC60"}.get(key, key) in SHIPPED_PROFILES


def load_profile(spec: str, kind: str, base_dir=None, field: str = "profile") -> Profile:
    """A profile given by a shipped name (``"S1002"``, ``"UIC60"``) or a file path
    (relative paths from ``base_dir``), checked to be of ``kind`` (``"wheel"`` or
    ``"rail"``); ``field`` names the config key in errors."""
    if not isinstance(spec, str) or not spec.strip():
        raise ConfigError(f"{field} must be a shipped profile name or a file path, got {spec!r}")
    if is_shipped_name(spec):
        prof = shipped_profile(spec)
    else:
        path = Path(spec)
        if not path.is_absolute() and base_dir is not None:
            path = Path(base_dir) / path
        if not path.exists():
            raise DataFileNotFoundError(
                f"{field} = {spec!r}: no such file ({str(path)!r}) and not a shipped profile "
                f"(shipped: {sorted(SHIPPED_PROFILES)})"
            )
        prof = read_profile(path, kind)
    if prof.kind != kind:
        raise ConfigError(f"{field} = {spec!r} is a {prof.kind} profile, not a {kind} profile")
    return prof
