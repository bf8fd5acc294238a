"""Power spectral densities of track irregularities.

Every PSD here is **one-sided**, a function of the spatial angular frequency
``omega`` [rad/m], in units of (channel unit)² per (rad/m): m²/(rad/m) for the
lateral (alignment), vertical and gauge channels, rad²/(rad/m) for cross-level.
The mean square of a channel over a wavelength band is the integral of its PSD over
the band (:func:`rms_in_band`).  To compare with tables quoted per cycle/m use
:func:`to_cycles_per_metre`, ``S_f(f) = 2π S_Ω(2π f)``.

The spectra are

* the seed's random lateral track, ``S(fs) = Al / fs²`` per cycle/m, i.e.
  ``S_Ω(Ω) = 2π Al / Ω²`` (:func:`seed_lateral_psd`), optionally shaped by the
  seed's filter ``H1`` (:func:`h1_shaping`);
* ERRI B176 low / high disturbance (:func:`erri_psd`);
* US FRA track classes 1–6 (:func:`fra_psd`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from railmj.core.errors import ParameterError, TrackError
from railmj.core.schema import check_positive

PsdFunction = Callable[[np.ndarray], np.ndarray]

#: Irregularity channels in a fixed order (also fixes the per-channel seed index).
CHANNELS = ("lateral", "vertical", "gauge", "cross_level")
# --- the seed's random lateral track --------------------------------------------------
#: Roughness coefficient Al [m] of ``S(fs) = Al / fs²`` (fs in cycles/m).
SEED_AL = 1.886e-9
#: Numerator of the seed's H1(s) (descending powers of s, s in rad/s).
H1_NUMERATOR = (21.69, 105.6, 14.42)
#: Denominator of the seed's H1(s) (descending powers of s, s in rad/s).
H1_DENOMINATOR = (1.0, 30.64, 24.07, 0.0)

# --- ERRI B176 ---------------------------------------------------------------------------
ERRI_OMEGA_C = 0.8246  # rad/m
ERRI_OMEGA_R = 0.0206  # rad/m
ERRI_OMEGA_S = 0.438  # rad/m
ERRI_HALF_DISTANCE = 0.75  # m, b: half the lateral distance between rail contact points
#: ERRI coefficients [m·rad]: vertical ``A_v``, alignment ``A_a``, gauge ``A_g``.
ERRI_LEVELS = MappingProxyType(
    {
        "low": MappingProxyType({"A_v": 4.032e-7, "A_a": 2.119e-7, "A_g": 5.32e-8}),
        "high": MappingProxyType({"A_v": 1.080e-6, "A_a": 6.125e-7, "A_g": 1.032e-7}),
    }
)

# --- US FRA classes ----------------------------------------------------------------------
FRA_K = 0.25
FRA_OMEGA_C = 0.8245  # rad/m
#: Per class: ``A_v``, ``A_a`` [cm²·rad/m] and ``Omega_s`` [rad/m].
FRA_CLASSES = MappingProxyType(
    {
        1: (1.2107, 3.3634, 0.6046),
        2: (1.0181, 1.2107, 0.9308),
        3: (0.6816, 0.4128, 0.8520),
        4: (0.5376, 0.3027, 1.1312),
        5: (0.2095, 0.0762, 0.8209),
        6: (0.0339, 0.0339, 0.4380),
    }
)
_CM2 = 1e-4  # m² per cm²


def _check_channel(channel: str, allowed: tuple[str, ...] = CHANNELS) -> None:
    if channel not in allowed:
        raise TrackError(f"channel must be one of {list(allowed)}, got {channel!r}")


def seed_lateral_psd(omega: np.ndarray, al: float = SEED_AL) -> np.ndarray:
    """One-sided lateral PSD of the seed's random track, ``2π Al / Ω²`` [m²/(rad/m)].

    This is ``S(fs) = Al / fs²`` per cycle/m converted to rad/m
    (``S_Ω(Ω) = S_f(Ω / 2π) / 2π``).

    >>> bool(np.isclose(to_cycles_per_metre(seed_lateral_psd, 0.5), SEED_AL / 0.25))
    True
    """
    omega = np.asarray(omega, dtype=float)
    return 2.0 * math.pi * al / omega**2


def h1_shaping(omega_time: np.ndarray) -> np.ndarray:
    """Complex gain ``G(jω) = jω H1(jω)`` of the seed's shaping filter, dimensionless.

    ``H1(s) = (21.69 s² + 105.6 s + 14.42) / (s³ + 30.64 s² + 24.07 s)`` maps the
    (white) lateral track *velocity* [m/s] to the shaped lateral *displacement* [m];
    applied to the unshaped displacement it is therefore ``G(s) = s H1(s)``, which
    rises from 0.599 at low frequency to 21.69 at high frequency.

    Parameters
    ----------
    omega_time : array_like
        Temporal angular frequency [rad/s]; for a vehicle at speed V on spatial
        frequency Ω [rad/m], ``omega_time = V Ω``.
    """
    jw = 1j * np.asarray(omega_time, dtype=float)
    num = np.polyval(H1_NUMERATOR, jw)
    den = np.polyval(H1_DENOMINATOR[:-1], jw)  # (s³ + a s² + b s) / s
    return num / den


def erri_psd(omega: np.ndarray, channel: str, level: str) -> np.ndarray:
    """One-sided ERRI B176 PSD of ``channel`` at disturbance ``level`` ("low"/"high").

    With Ωc = 0.8246, Ωr = 0.0206, Ωs = 0.438 rad/m and b = 0.75 m:

    * vertical ``A_v Ωc² / ((Ω²+Ωr²)(Ω²+Ωc²))``, lateral the same with ``A_a``
      [m²/(rad/m)];
    * cross-level ``(A_v/b²) Ωc² Ω² / ((Ω²+Ωr²)(Ω²+Ωc²)(Ω²+Ωs²))`` [rad²/(rad/m)];
    * gauge ``A_g Ωc² Ω² / ((Ω²+Ωr²)(Ω²+Ωc²)(Ω²+Ωs²))`` [m²/(rad/m)].

    >>> f = 0.1  # cycles/m; published high-level value 1.086e-5 m²/(1/m)
    >>> round(float(to_cycles_per_metre(lambda w: erri_psd(w, "vertical", "high"), f)), 8)
    1.086e-05
    """
    _check_channel(channel)
    if level not in ERRI_LEVELS:
        raise TrackError(f"ERRI level must be one of {list(ERRI_LEVELS)}, got {level!r}")
    a = ERRI_LEVELS[level]
    w2 = np.asarray(omega, dtype=float) ** 2
    wc2, wr2, ws2 = ERRI_OMEGA_C**2, ERRI_OMEGA_R**2, ERRI_OMEGA_S**2
    base = wc2 / ((w2 + wr2) * (w2 + wc2))
    if channel == "vertical":
        return a["A_v"] * base
    if channel == "lateral":
        return a["A_a"] * base
    shape = base * w2 / (w2 + ws2)
    if channel == "cross_level":
        return a["A_v"] / ERRI_HALF_DISTANCE**2 * shape
    return a["A_g"] * shape


def fra_psd(
    omega: np.ndarray,
    channel: str,
    track_class: int,
    rail_distance: float = 2 * ERRI_HALF_DISTANCE,
) -> np.ndarray:
    """One-sided US FRA PSD of ``channel`` for ``track_class`` 1–6, converted to SI.

    The FRA formulas are in cm²/(rad/m) with k = 0.25, Ωc = 0.8245 rad/m:
    profile (vertical) ``k A_v Ωc² / (Ω²(Ω²+Ωc²))``, alignment (lateral) the same
    with ``A_a``, cross-level and gauge ``4 k A_v Ωc² / ((Ω²+Ωc²)(Ω²+Ωs²))``.  They
    are multiplied by 1e-4 (cm² → m²).  FRA cross-level is an elevation difference
    between the rails; it is turned into an angle [rad] by dividing by
    ``rail_distance`` [m] (default 1.5 m, the ERRI 2b), i.e. the PSD by its square.
    """
    _check_channel(channel)
    if track_class not in FRA_CLASSES:
        raise TrackError(f"FRA class must be one of {list(FRA_CLASSES)}, got {track_class!r}")
    a_v, a_a, w_s = FRA_CLASSES[track_class]
    w2 = np.asarray(omega, dtype=float) ** 2
    wc2 = FRA_OMEGA_C**2
    if channel in ("vertical", "lateral"):
        a = a_v if channel == "vertical" else a_a
        return FRA_K * a * wc2 / (w2 * (w2 + wc2)) * _CM2
    s = 4.0 * FRA_K * a_v * wc2 / ((w2 + wc2) * (w2 + w_s**2)) * _CM2
    if channel == "cross_level":
        return s / rail_distance**2
    return s


@dataclass(frozen=True)
class Spectrum:
    """A named set of one-sided PSDs, one per irregularity channel it defines.

    Attributes
    ----------
    name : str
        Track kind name, e.g. ``"erri-high"``.
    psd : Mapping[str, PsdFunction]
        Channel name → PSD function of Ω [rad/m] (units as in the module docstring).
    phase : Mapping[str, Callable] or None
        Optional channel name → complex transfer function of Ω whose argument is
        added to the harmonic phases (used by the H1-shaped random track so that its
        realisation is the filter's steady-state output).
    """

    name: str
    psd: Mapping[str, PsdFunction]
    phase: Mapping[str, Callable[[np.ndarray], np.ndarray]] | None = None


def erri_spectrum(level: str) -> Spectrum:
    """The four-channel ERRI B176 spectrum at ``level`` ("low" or "high")."""
    if level not in ERRI_LEVELS:
        raise TrackError(f"ERRI level must be one of {list(ERRI_LEVELS)}, got {level!r}")
    return Spectrum(
        f"erri-{level}",
        MappingProxyType({ch: (lambda w, ch=ch: erri_psd(w, ch, level)) for ch in CHANNELS}),
    )


def fra_spectrum(track_class: int) -> Spectrum:
    """The four-channel US FRA spectrum of ``track_class`` (1–6)."""
    if track_class not in FRA_CLASSES:
        raise TrackError(f"FRA class must be one of {list(FRA_CLASSES)}, got {track_class!r}")
    return Spectrum(
        f"fra-{track_class}",
        MappingProxyType({ch: (lambda w, ch=ch: fra_psd(w, ch, track_class)) for ch in CHANNELS}),
    )


def seed_spectrum(al: float = SEED_AL, speed: float | None = None) -> Spectrum:
    """Lateral-only spectrum of the seed's random track, shaped by H1 if ``speed``.

    Without ``speed`` the PSD is ``2π Al / Ω²`` [m²/(rad/m)].  With ``speed`` V [m/s]
    it is ``|G(jVΩ)|² 2π Al / Ω²`` with ``G = s H1(s)`` (:func:`h1_shaping`), and
    the harmonic phases are shifted by ``arg G(jVΩ)``.
    """
    al = check_positive("al", al, "m")
    if speed is None:
        return Spectrum("random", MappingProxyType({"lateral": lambda w: seed_lateral_psd(w, al)}))
    v = check_positive("speed", speed, "m/s")

    def shaped(w: np.ndarray) -> np.ndarray:
        return np.abs(h1_shaping(v * np.asarray(w, dtype=float))) ** 2 * seed_lateral_psd(w, al)

    return Spectrum(
        "random",
        MappingProxyType({"lateral": shaped}),
        MappingProxyType({"lateral": lambda w: h1_shaping(v * np.asarray(w, dtype=float))}),
    )


def check_band(wavelength_min: float, wavelength_max: float, name: str = "") -> tuple[float, float]:
    """Validate a wavelength band [m] and return it as floats."""
    prefix = f"{name}." if name else ""
    lo = check_positive(f"{prefix}wavelength_min", wavelength_min, "m")
    hi = check_positive(f"{prefix}wavelength_max", wavelength_max, "m")
    if not lo < hi:
        raise ParameterError(
            f"{prefix}wavelength_min must be < {prefix}wavelength_max [m], "
            f"got {wavelength_min!r} m and {wavelength_max!r} m"
        )
    return lo, hi


def rms_in_band(psd_fn: PsdFunction, wavelength_min: float, wavelength_max: float) -> float:
    """RMS of a one-sided PSD (per rad/m) over a wavelength band [m].

    Returns ``sqrt(∫ psd_fn(Ω) dΩ)`` for Ω from ``2π/wavelength_max`` to
    ``2π/wavelength_min``, integrated in log Ω (the spectra span decades) by adaptive
    quadrature to a relative accuracy of 1e-10.

    >>> round(rms_in_band(lambda w: erri_psd(w, "vertical", "low"), 3, 25) * 1e3, 2)
    0.98
    """
    lo, hi = check_band(wavelength_min, wavelength_max)
    u0, u1 = math.log(2 * math.pi / hi), math.log(2 * math.pi / lo)

    def integrand(u: float) -> float:
        w = math.exp(u)
        return float(psd_fn(np.asarray(w))) * w

    from scipy import integrate

    value, _ = integrate.quad(integrand, u0, u1, epsabs=0.0, epsrel=1e-10, limit=200)
    return math.sqrt(value)


def to_cycles_per_metre(psd_fn: PsdFunction, f: np.ndarray) -> np.ndarray:
    """Convert a PSD per rad/m to per cycle/m: ``S_f(f) = 2π S_Ω(2π f)``, f [1/m]."""
    f = np.asarray(f, dtype=float)
    return 2.0 * math.pi * psd_fn(2.0 * math.pi * f)
