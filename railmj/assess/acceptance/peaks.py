"""Peak counting of the carbody's lateral acceleration against an acceptance line."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from railmj.assess.acceptance._inputs import _fmt, _signal
from railmj.core.constants import STANDARD_GRAVITY
from railmj.core.errors import ParameterError
from railmj.core.schema import check_finite, check_positive

#: standard acceleration of gravity [m/s^2], used to express accelerations in g
G = STANDARD_GRAVITY


# ----------------------------------------------------------------- peak counting


def _half_wave_peaks(x: np.ndarray, hysteresis: float) -> np.ndarray:
    """|x| peak of every complete half-wave of ``x`` (see :func:`peak_distribution`)."""
    state = np.where(x > hysteresis, 1, np.where(x < -hysteresis, -1, 0))
    idx = np.flatnonzero(state)
    if idx.size == 0:
        return np.empty(0)
    # carry the last side crossed over the samples inside the dead band
    filled = state[idx][np.searchsorted(idx, np.arange(idx[0], x.size), side="right") - 1]
    xs = np.abs(x[idx[0] :])
    starts = np.concatenate([[0], np.flatnonzero(np.diff(filled)) + 1])
    peaks = np.maximum.reduceat(xs, starts)
    # the first and last half-waves may be cut by the ends of the record
    return peaks[1:-1]


def peak_distribution(x, levels, *, hysteresis: float = 0.0) -> dict[str, Any]:
    """Peaks of ``x`` and the percentage of them above each of ``levels``.

    A peak is the largest |x| of a half-wave: a positive half-wave's maximum or a
    negative half-wave's minimum (its magnitude). So each half-cycle of an oscillation
    gives one peak whatever ripple rides on it, and both directions count (a lateral
    acceleration is as severe to the left as to the right). A positive half-wave
    starts at the first sample above ``+hysteresis`` and lasts until the first sample
    below ``-hysteresis``, where a negative one starts, and so on (``hysteresis`` >= 0,
    unit of x; 0 gives plain zero crossings, a sample exactly 0 then belongs to the
    half-wave before it). A small dead band stops noise around zero from making many
    tiny half-waves that would dilute the distribution. The first and last half-waves
    are discarded: the ends of the record may have cut them.

    Returns ``peaks`` (in the unit of x), ``n_peaks``, ``levels`` and
    ``percent_exceeding`` (100 × the fraction of peaks strictly above each level).
    Raises :class:`ParameterError` when there is no complete half-wave.
    """
    xa = _signal("x", x, "unit of x")
    h = check_positive("hysteresis", hysteresis, "unit of x", allow_zero=True)
    lv = _signal("levels", np.atleast_1d(np.asarray(levels, dtype=float)), "unit of x", min_size=1)
    if np.any(lv < 0):
        i = int(np.flatnonzero(lv < 0)[0])
        raise ParameterError(f"levels must be >= 0 [unit of x]; levels[{i}] = {_fmt(lv[i])}")
    peaks = _half_wave_peaks(xa, h)
    if peaks.size == 0:
        raise ParameterError(
            "x has no complete half-wave (it needs three crossings of the "
            f"±{_fmt(h)} band) so no peak can be counted"
        )
    pct = 100.0 * np.count_nonzero(peaks[None, :] > lv[:, None], axis=1) / peaks.size
    return {"peaks": peaks, "n_peaks": int(peaks.size), "levels": lv, "percent_exceeding": pct}


def validate_acceptance_line(acceptance_line) -> list[tuple[float, float]]:
    """An acceptance line as ``[(level_g, max_percent), ...]``, checked.

    Levels [g] must be >= 0 and strictly increasing, allowed percentages within
    [0, 100] and non-increasing (fewer peaks may exceed a higher level), else
    :class:`ParameterError` naming the offending pair.
    """
    try:
        pairs = [tuple(p) for p in acceptance_line]
    except TypeError:
        raise ParameterError(
            "acceptance_line must be a list of (level_g, max_percent) pairs [g, %], "
            f"got {acceptance_line!r}"
        ) from None
    if not pairs:
        raise ParameterError("acceptance_line must hold at least one (level_g, max_percent) pair")
    out: list[tuple[float, float]] = []
    for k, p in enumerate(pairs):
        if len(p) != 2:
            raise ParameterError(
                f"acceptance_line pair {k} must be (level_g, max_percent) [g, %], got {p!r}"
            )
        lev = check_finite(f"acceptance_line pair {k} level", p[0], "g")
        pct = check_finite(f"acceptance_line pair {k} percent", p[1], "%")
        if lev < 0:
            raise ParameterError(
                f"acceptance_line pair {k} ({_fmt(lev)} g, {_fmt(pct)} %) must have a level >= 0 g"
            )
        if not 0.0 <= pct <= 100.0:
            raise ParameterError(
                f"acceptance_line pair {k} ({_fmt(lev)} g, {_fmt(pct)} %) must allow "
                "between 0 and 100 %"
            )
        if out and lev <= out[-1][0]:
            raise ParameterError(
                f"acceptance_line levels must be strictly increasing [g]; pair {k} "
                f"({_fmt(lev)} g, {_fmt(pct)} %) does not rise above pair {k - 1} "
                f"({_fmt(out[-1][0])} g, {_fmt(out[-1][1])} %)"
            )
        if out and pct > out[-1][1]:
            raise ParameterError(
                f"acceptance_line percentages must not increase with level [%]; pair {k} "
                f"({_fmt(lev)} g, {_fmt(pct)} %) allows more than pair {k - 1} "
                f"({_fmt(out[-1][0])} g, {_fmt(out[-1][1])} %)"
            )
        out.append((lev, pct))
    return out


def peak_counting(
    a,
    levels_g: Sequence[float],
    *,
    acceptance_line: Sequence[tuple[float, float]] | None = None,
    hysteresis_g: float = 0.0,
) -> dict[str, Any]:
    """Lateral acceleration peak distribution in g, against an optional acceptance line.

    ``a`` [m/s^2] (carbody lateral acceleration), ``levels_g`` the levels [g] of the
    reported distribution; peaks as :func:`peak_distribution` (``hysteresis_g`` [g]).
    ``acceptance_line`` ``[(level_g, max_percent), ...]`` (checked by
    :func:`validate_acceptance_line`) is evaluated at its own levels: a level passes
    when the percentage of peaks above it is at most its ``max_percent``.

    Returns ``peaks_g``, ``n_peaks``, ``levels_g``, ``percent_exceeding`` [%], and with
    a line ``line`` (one dict per pair: ``level_g``, ``max_percent``, ``percent``,
    ``passed``) and ``passed`` (every level passes); without one ``line`` is None and
    ``passed`` None.
    """
    aa = _signal("a", a, "m/s^2")
    hg = check_positive("hysteresis_g", hysteresis_g, "g", allow_zero=True)
    line = None if acceptance_line is None else validate_acceptance_line(acceptance_line)
    lv = _signal("levels_g", np.atleast_1d(np.asarray(levels_g, dtype=float)), "g", min_size=1)
    d = peak_distribution(aa / G, lv, hysteresis=hg)
    out: dict[str, Any] = {
        "peaks_g": d["peaks"],
        "n_peaks": d["n_peaks"],
        "levels_g": d["levels"],
        "percent_exceeding": d["percent_exceeding"],
        "line": None,
        "passed": None,
    }
    if line is not None:
        lev = np.array([p[0] for p in line])
        pct = 100.0 * np.count_nonzero(d["peaks"][None, :] > lev[:, None], axis=1) / d["n_peaks"]
        rows = [
            {"level_g": lg, "max_percent": mp, "percent": float(pc), "passed": bool(pc <= mp)}
            for (lg, mp), pc in zip(line, pct, strict=True)
        ]
        out["line"] = rows
        out["passed"] = all(r["passed"] for r in rows)
    return out
