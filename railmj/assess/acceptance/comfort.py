"""Ride comfort after EN 12299: the mean comfort N_MV and the continuous comfort Cc(t)."""

from __future__ import annotations

from typing import Any

import numpy as np

from railmj.assess.acceptance._inputs import _fmt, _signal
from railmj.core.errors import ParameterError
from railmj.core.schema import check_positive

# -------------------------------------------------------------------- ride comfort


def _block_samples(fs: float, block: float, name: str = "block") -> int:
    nb = int(round(block * fs))
    if nb < 1:
        raise ParameterError(f"{name} = {_fmt(block)} s holds no sample at fs = {_fmt(fs)} Hz [s]")
    return nb


def continuous_comfort(a_w, fs: float, window: float = 5.0):
    """Continuous comfort Cc(t): the running RMS of a weighted acceleration [m/s^2].

    ``a_w`` [m/s^2] an already-weighted acceleration (Wd or Wb) sampled at ``fs`` [Hz].
    ``Cc(t_i) = sqrt(mean of a_w² over the n samples ending at sample i)``, n =
    round(window fs) (the 5 s trailing window), defined from the n-th sample on; t is
    the time of the window's last sample, the record's first sample being t = 0.
    Returns ``(t [s], Cc [m/s^2])``.
    """
    fs = check_positive("fs", fs, "Hz")
    a = _signal("a_w", a_w, "m/s^2")
    w = check_positive("window", window, "s")
    nb = _block_samples(fs, w, "window")
    if nb > a.size:
        raise ParameterError(
            f"window = {_fmt(w)} s is longer than the record ({a.size} samples = "
            f"{_fmt(a.size / fs)} s) [s]"
        )
    c = np.concatenate([[0.0], np.cumsum(a * a)])
    ms = (c[nb:] - c[:-nb]) / nb
    t = (np.arange(ms.size) + nb - 1) / fs
    return t, np.sqrt(np.maximum(ms, 0.0))


def comfort_nmv(
    ax_wd,
    ay_wd,
    az_wb,
    fs: float,
    *,
    block: float = 5.0,
    min_blocks: int = 60,
) -> dict[str, Any]:
    """EN 12299 simplified mean comfort ``N_MV = 6 sqrt(ax95² + ay95² + az95²)``.

    ``ax_wd``, ``ay_wd`` [m/s^2] longitudinal and lateral accelerations already weighted
    with Wd, ``az_wb`` [m/s^2] vertical weighted with Wb, at the floor, all sampled at
    ``fs`` [Hz]. The record is cut into consecutive non-overlapping blocks of
    n = round(block fs) samples from the first sample (5 s blocks; leftover samples at
    the end are not used); a95 is the 95th percentile of the blocks' RMS values (linear
    interpolation between the sorted values, NumPy's default).

    The standard evaluates 5 minutes, 60 blocks: a shorter record raises
    :class:`ParameterError` unless ``min_blocks`` is lowered (the result then is not
    the standard's N_MV, only an estimate from fewer blocks).

    Returns ``N_MV``, ``band`` (:func:`comfort_band`), ``a95`` (x, y, z [m/s^2]),
    ``block_rms`` (an array of shape (3, blocks) [m/s^2]), ``n_blocks``, and the
    continuous comfort ``cc_t`` [s], ``cc_x``, ``cc_y``, ``cc_z`` [m/s^2]
    (:func:`continuous_comfort` over ``block`` s).
    """
    fs = check_positive("fs", fs, "Hz")
    ax = _signal("ax_wd", ax_wd, "m/s^2")
    ay = _signal("ay_wd", ay_wd, "m/s^2", n=ax.size)
    az = _signal("az_wb", az_wb, "m/s^2", n=ax.size)
    b = check_positive("block", block, "s")
    if isinstance(min_blocks, bool) or not isinstance(min_blocks, (int, np.integer)):
        raise ParameterError(f"min_blocks must be a whole number of blocks, got {min_blocks!r}")
    if min_blocks < 1:
        raise ParameterError(f"min_blocks must be >= 1 block, got {min_blocks}")
    nb = _block_samples(fs, b)
    n_blocks = ax.size // nb
    if n_blocks < min_blocks:
        raise ParameterError(
            f"the record lasts {_fmt(ax.size / fs)} s ({ax.size} samples at {_fmt(fs)} Hz), "
            f"but N_MV needs min_blocks = {min_blocks} blocks of {_fmt(nb / fs)} s = "
            f"{_fmt(min_blocks * nb / fs)} s (lower min_blocks to accept a shorter record)"
        )
    used = np.stack([ax, ay, az])[:, : n_blocks * nb].reshape(3, n_blocks, nb)
    block_rms = np.sqrt(np.mean(used * used, axis=2))
    a95 = np.percentile(block_rms, 95.0, axis=1)
    n_mv = 6.0 * float(np.sqrt(np.sum(a95 * a95)))
    t, ccx = continuous_comfort(ax, fs, b)
    _, ccy = continuous_comfort(ay, fs, b)
    _, ccz = continuous_comfort(az, fs, b)
    return {
        "N_MV": n_mv,
        "band": comfort_band(n_mv),
        "a95": tuple(float(v) for v in a95),
        "block_rms": block_rms,
        "n_blocks": int(n_blocks),
        "cc_t": t,
        "cc_x": ccx,
        "cc_y": ccy,
        "cc_z": ccz,
    }


def comfort_band(n_mv: float) -> str:
    """EN 12299's words for a mean comfort value: < 1 very comfortable, 1–2
    comfortable, 2–4 medium, 4–5 uncomfortable, >= 5 very uncomfortable."""
    n = check_positive("n_mv", n_mv, "-", allow_zero=True)
    for upper, word in (
        (1, "very comfortable"),
        (2, "comfortable"),
        (4, "medium"),
        (5, "uncomfortable"),
    ):
        if n < upper:
            return word
    return "very uncomfortable"
