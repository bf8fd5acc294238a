"""Measured track irregularities from a CSV file (kind ``measured``).

File format: UTF-8 text (a leading BOM is ignored); one header row, then one row per
position, comma separated; blank lines and lines starting with ``#`` are ignored.

=====================  ======  ==========================================
column                 unit    channel
=====================  ======  ==========================================
``s``                  m       distance along the track (required, strictly increasing)
``lateral_mm``         mm      alignment, positive left
``vertical_mm``        mm      vertical profile, positive up
``gauge_mm``           mm      gauge variation from nominal
``cross_level_mrad``   mrad    cross-level angle
=====================  ======  ==========================================

At least one irregularity column is required; missing ones are zero.  Unknown or
duplicated columns are errors.  Every value must be finite; an irregularity beyond
±:data:`MAX_IRREGULARITY` mm (mrad for cross-level) is refused as a unit error, and so
is an ``s`` beyond ±:data:`MAX_POSITION` m or a step of ``s`` below :data:`MIN_STEP` m.
The mm/mrad values are converted to SI by shifting the decimal exponent
(``"1.25e-2"`` mm is read as the decimal ``1.25e-5`` m), so the value read is the
double nearest to the exact decimal in the file; together with
:func:`write_measured_csv`, which writes each SI value's shortest round-trip decimal
with its exponent shifted by 3, a write/read round trip is bit-exact.

Between rows each channel is the not-a-knot cubic spline through the rows (C²,
``lateral_ds`` its exact derivative; linear when there are only two rows).  The track
is defined for s in [first s, last s]; sampling outside raises :class:`TrackError`.
Design geometry is not part of the file; add a ``curve`` with a ``sum`` track.
"""

from __future__ import annotations

import csv
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from railmj.core.errors import TrackError

from .base import GridTrack, TrackSample
from .spectra import CHANNELS

#: CSV column of each channel (values in the unit named by the suffix).
COLUMNS = {
    "lateral": "lateral_mm",
    "vertical": "vertical_mm",
    "gauge": "gauge_mm",
    "cross_level": "cross_level_mrad",
}
_CHANNEL_OF = {col: ch for ch, col in COLUMNS.items()}

#: largest |irregularity| accepted [mm, or mrad for cross-level]: 1 m of alignment,
#: profile or gauge, 1 rad of cross-level, is no track; a file in µm (or a spreadsheet
#: artefact such as 1e300) is refused naming line, column and value
MAX_IRREGULARITY = 1000.0
#: largest |s| accepted [m] (doubles still resolve a millimetre there)
MAX_POSITION = 1.0e9
#: smallest step of s accepted [m] (the spline's derivatives blow up below)
MIN_STEP = 1.0e-3


def _milli_to_si(text: str) -> float:
    """Parse a decimal in milli-units and return the double nearest to it × 1e-3."""
    t = text.strip()
    mantissa, sep, exponent = t.lower().partition("e")
    return float(f"{mantissa}e{int(exponent) - 3 if sep else -3}")


def _si_to_milli(value: float) -> str:
    """Shortest decimal of ``value`` with the exponent shifted by +3 (SI → milli)."""
    text = np.format_float_scientific(value, unique=True, trim="-", exp_digits=1)
    mantissa, _, exponent = text.partition("e")
    return f"{mantissa}e{int(exponent) + 3}"


def read_measured_csv(
    path: str | os.PathLike[str],
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Read and validate a measured-track CSV (module docstring).

    Returns
    -------
    s : ndarray, shape (n,)
        Positions [m].
    channels : dict of str to ndarray, shape (n,)
        SI values of the channels present in the file.

    Raises
    ------
    DataFileNotFoundError
        If ``path`` does not exist.
    TrackError
        On a bad header, a row of the wrong width, a non-numeric or non-finite cell
        (naming line and column), fewer than two rows, or s not strictly increasing
        (naming the line).
    """
    from railmj.core.paths import input_file

    path = input_file(path, "measured track file (track.path)")
    try:
        text = path.read_text(encoding="utf-8-sig")  # tolerate a spreadsheet's BOM
    except (OSError, UnicodeDecodeError) as exc:
        raise TrackError(f"cannot read measured track file {str(path)!r}: {exc}") from None
    where = f"measured track file {str(path)!r}"
    header: list[str] | None = None
    header_line = 0
    rows: list[tuple[int, list[str]]] = []
    for line_no, cells in _numbered_rows(text):
        if cells[0].lstrip().startswith("#"):
            continue
        if header is None:
            header, header_line = [c.strip() for c in cells], line_no
            continue
        rows.append((line_no, cells))
    if header is None:
        raise TrackError(f"{where} has no header row (expected columns like 's,lateral_mm')")
    _check_header(header, header_line, where)
    if len(rows) < 2:
        raise TrackError(f"{where} needs at least 2 data rows, got {len(rows)}")

    data = np.empty((len(rows), len(header)))
    for r, (line_no, cells) in enumerate(rows):
        if len(cells) != len(header):
            raise TrackError(
                f"{where}, line {line_no}: expected {len(header)} cells "
                f"({','.join(header)}), got {len(cells)}"
            )
        for c, (name, cell) in enumerate(zip(header, cells, strict=True)):
            try:
                if "_" in cell:  # Python's float() reads 1_0 as 10; a CSV number has no _
                    raise ValueError(cell)
                value = float(cell)
            except ValueError:
                raise TrackError(
                    f"{where}, line {line_no}, column {name!r}: not a number: {cell!r}"
                ) from None
            if not math.isfinite(value):
                raise TrackError(
                    f"{where}, line {line_no}, column {name!r}: value must be finite, "
                    f"got {cell.strip()!r}"
                )
            unit = "m" if name == "s" else name.rsplit("_", 1)[1]
            limit = MAX_POSITION if name == "s" else MAX_IRREGULARITY
            if abs(value) > limit:
                raise TrackError(
                    f"{where}, line {line_no}, column {name!r}: {cell.strip()} {unit} is "
                    f"beyond the plausible ±{limit:g} {unit} (a unit error?)"
                )
            data[r, c] = value if name == "s" else _milli_to_si(cell)
    s = data[:, header.index("s")]
    steps = np.diff(s)
    if np.any(steps <= 0):
        r = int(np.argmax(steps <= 0)) + 1
        raise TrackError(
            f"{where}, line {rows[r][0]}: s must be strictly increasing, got "
            f"{float(s[r])!r} m after {float(s[r - 1])!r} m"
        )
    short = steps < MIN_STEP * (1.0 - 1e-9)  # 1 mm spacing written in metres is 0.000999...
    if np.any(short):
        r = int(np.argmax(short)) + 1
        raise TrackError(
            f"{where}, line {rows[r][0]}: s steps by {float(steps[r - 1])!r} m from the line "
            f"before, less than the smallest step {MIN_STEP:g} m"
        )
    channels = {_CHANNEL_OF[n]: data[:, i].copy() for i, n in enumerate(header) if n != "s"}
    return s.copy(), channels


def _numbered_rows(text: str):
    """Yield (1-based line number, cells) of the non-blank lines of ``text``."""
    for line_no, line in enumerate(text.splitlines(), start=1):
        if line.strip():
            yield line_no, next(csv.reader([line]))


def _check_header(header: list[str], line_no: int, where: str) -> None:
    known = ["s", *COLUMNS.values()]
    for name in header:
        if name not in known:
            raise TrackError(
                f"{where}, line {line_no}: unknown column {name!r}; columns are "
                f"{', '.join(known)} (s in m, irregularities in mm / mrad)"
            )
    dup = {n for n in header if header.count(n) > 1}
    if dup:
        raise TrackError(f"{where}, line {line_no}: duplicated column {sorted(dup)[0]!r}")
    if "s" not in header:
        raise TrackError(f"{where}, line {line_no}: missing column 's' [m]")
    if len(header) < 2:
        raise TrackError(
            f"{where}, line {line_no}: needs at least one of {', '.join(COLUMNS.values())}"
        )


def write_measured_csv(path: str | os.PathLike[str], s: np.ndarray, sample: TrackSample) -> None:
    """Write ``sample`` (taken at positions ``s`` [m]) as a measured-track CSV.

    All four irregularity columns are written, in mm / mrad, with the shortest
    decimals that read back bit-exactly; design geometry is not written.  The file is
    written to a temporary file in the same directory and renamed, so a failure never
    leaves a half-written file.
    """
    s = np.asarray(s, dtype=float)
    if s.ndim != 1 or s.size < 2:
        raise TrackError(f"s must be a 1-D array of at least 2 positions, got shape {s.shape}")
    if not np.all(np.isfinite(s)) or np.any(np.diff(s) <= 0):
        raise TrackError("s must be finite and strictly increasing [m]")
    cols = []
    for ch in CHANNELS:
        v = np.asarray(getattr(sample, ch), dtype=float)
        if v.shape != s.shape:
            raise TrackError(f"sample.{ch} must have the shape of s {s.shape}, got {v.shape}")
        if not np.all(np.isfinite(v)):
            raise TrackError(f"sample.{ch} must be finite")
        cols.append(v)
    lines = ["s," + ",".join(COLUMNS[ch] for ch in CHANNELS)]
    for i in range(s.size):
        lines.append(",".join([repr(float(s[i]))] + [_si_to_milli(float(c[i])) for c in cols]))
    from railmj.core.files import atomic_write

    text = "\n".join(lines) + "\n"
    atomic_write(path, lambda p: p.write_text(text, encoding="utf-8", newline=""))


class MeasuredTrack(GridTrack):
    """Irregularities read from a CSV file (kind ``measured``, config key ``path``).

    Parameters
    ----------
    path : str or path-like
        CSV file in the format of the module docstring.
    """

    kind = "measured"

    def __init__(self, path: str | os.PathLike[str]) -> None:
        if not isinstance(path, (str, os.PathLike)):
            raise TrackError(f"measured.path must be a file path, got {path!r}")
        self.path = Path(path)
        from scipy.interpolate import CubicSpline

        s, channels = read_measured_csv(self.path)
        grid = {}
        for ch, y in channels.items():
            grid[ch] = (y, CubicSpline(s, y)(s, 1))
        self._set_grid(s, grid)

    def describe(self) -> dict[str, Any]:
        return {"kind": "measured", "path": str(self.path.resolve())}
