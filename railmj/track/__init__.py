"""Track inputs: one small interface, built-in kinds, and a plugin registry.

A track maps distances s [m] to a :class:`TrackSample` (irregularities and design
geometry).  Build one from a config with :func:`make_track`::

    >>> from railmj.track import make_track
    >>> track = make_track({"kind": "erri-high", "length": 1000.0, "seed": 3})
    >>> track.sample([10.0, 12.5]).vertical.shape
    (2,)

Built-in kinds and their config keys (SI units unless the name says otherwise):

``random``
    The seed's lateral track ``S(fs) = al / fs²``: ``length`` [m] (6000), ``seed`` (0),
    ``al`` [m] (1.886e-9), ``wavelength_min`` / ``wavelength_max`` [m] (1, 100),
    ``h1`` (false), ``speed`` [m/s] (required with ``h1``), ``n_harmonics``,
    ``grid_step`` [m], ``evaluation`` ("grid" or "direct").  See :class:`RandomTrack`.
``erri-low``, ``erri-high``, ``fra-1`` … ``fra-6``
    Four-channel spectral tracks: ``length``, ``seed``, ``wavelength_min`` /
    ``wavelength_max`` (3, 150), ``channels`` (all), ``n_harmonics``, ``grid_step``,
    ``evaluation``.  See :class:`SpectralTrack`.
``measured``
    ``path`` of a CSV file (``s`` [m], ``lateral_mm``, ``vertical_mm``, ``gauge_mm``,
    ``cross_level_mrad``).  See :mod:`railmj.track.measured`.
``curve``
    ``radius`` [m] (signed), ``cant`` [rad] (0) and the lengths ``straight_in`` (0),
    ``transition_in``, ``steady``, ``transition_out``, ``straight_out`` (0) [m]; or
    ``radius``, ``cant``, ``speed`` [m/s] and ``times`` [s] (4 or 5 durations).
``kink``
    ``amplitude`` [m], ``start`` [m], ``length`` [m] (triangular, up and down).
``sum``
    ``tracks``: a list of configs; the channels add.

Third-party kinds: an entry point in group ``railmj.tracks`` whose name is the kind and
whose object is a factory ``factory(config) -> Track`` (config without ``"kind"``).
"""

from __future__ import annotations

from .base import (
    ENTRY_POINT_GROUP,
    GridTrack,
    SumTrack,
    Track,
    TrackSample,
    keyword_factory,
    make_track,
    register_track_kind,
    track_kinds,
)
from .geometry import Curve, Kink, Straight, cant_angle, cant_deficiency, curve_factory
from .measured import MeasuredTrack, read_measured_csv, write_measured_csv
from .random_tracks import SPECTRA, Harmonics, RandomTrack, SpectralTrack, draw_harmonics
from .spectra import (
    CHANNELS,
    SEED_AL,
    Spectrum,
    erri_psd,
    fra_psd,
    h1_shaping,
    rms_in_band,
    seed_lateral_psd,
    to_cycles_per_metre,
)

__all__ = [
    "CHANNELS",
    "ENTRY_POINT_GROUP",
    "SEED_AL",
    "Curve",
    "GridTrack",
    "Harmonics",
    "Kink",
    "Straight",
    "MeasuredTrack",
    "RandomTrack",
    "SpectralTrack",
    "Spectrum",
    "SumTrack",
    "Track",
    "TrackSample",
    "cant_angle",
    "cant_deficiency",
    "draw_harmonics",
    "erri_psd",
    "fra_psd",
    "h1_shaping",
    "make_track",
    "read_measured_csv",
    "register_track_kind",
    "rms_in_band",
    "seed_lateral_psd",
    "to_cycles_per_metre",
    "track_kinds",
    "write_measured_csv",
]


def _register_builtins() -> None:
    register_track_kind("random", keyword_factory(RandomTrack, "random"), replace=True)
    for name in SPECTRA:
        register_track_kind(name, keyword_factory(SpectralTrack, name, spectrum=name), replace=True)
    register_track_kind("measured", keyword_factory(MeasuredTrack, "measured"), replace=True)
    register_track_kind("curve", curve_factory, replace=True)
    register_track_kind("kink", keyword_factory(Kink, "kink"), replace=True)
    register_track_kind("straight", keyword_factory(Straight, "straight"), replace=True)
    register_track_kind("sum", keyword_factory(SumTrack, "sum"), replace=True)


_register_builtins()
