"""Reading wheel and rail profiles from files: SIMPACK ``.prw``/``.prr`` and CSV.

:func:`read_profile` returns a :class:`~railmj.contact.profiles.Profile` in railmj's
profile axes (see :mod:`railmj.contact.profiles`).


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
"""

from __future__ import annotations

import hashlib
import math
import re
from pathlib import Path

import numpy as np

from railmj.contact.profile_checks import FLANGE_HEIGHT_MIN, MIN_POINTS, check_points
from railmj.contact.profiles import PROFILE_KINDS, Profile
from railmj.core.errors import ConfigError, ParameterError

__all__ = ["read_profile"]

_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eEdD][-+]?\d+)?"
_KEYVAL = re.compile(r"^\s*([A-Za-z_][\w.]*)\s*=\s*(.*?)\s*$")


_DATA_DIR = Path(__file__).resolve().parent / "data"
SHIPPED_PROFILES = {
    "S1002": ("MBench_S1002_v3.prw", "wheel", 0.0),
    "UIC60": ("MBench_UIC60_v3.prr", "rail", 1.0 / 40.0),
}
"""Shipped profiles: name -> (file in ``railmj/contact/data``, kind, rail inclination
already in the data as a slope). Both are the Manchester contact benchmark's (v3), as
distributed with the CONTACT package (Apache-2.0; see ``data/README.md``)."""


_DIGESTS: dict[str, tuple[str, float]] = {}


def shipped_digests() -> dict[str, tuple[str, float]]:
    """SHA-256 of each shipped data file -> (its name, its rail inclination)."""
    if not _DIGESTS:
        for key, (fname, _, incl) in SHIPPED_PROFILES.items():
            f = _DATA_DIR / fname
            if f.is_file():
                _DIGESTS[hashlib.sha256(f.read_bytes()).hexdigest()] = (key, incl)
    return _DIGESTS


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
        and z.max() - z[low] > FLANGE_HEIGHT_MIN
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
    >>> from railmj.contact.shipped_profiles import SHIPPED_PROFILES, _DATA_DIR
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
    check_points(y, z, where, kind, lines, "m")
    if kind == "wheel" and y[int(np.argmin(z))] > 0.0 and not how.startswith("SIMPACK"):
        y, z, lines = -y[::-1], z[::-1], lines[::-1]
        how += ", mirrored (flange moved to the track-centre side)"
    known = shipped_digests().get(digest)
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
