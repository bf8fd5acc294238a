"""The frequency-domain ride: the linearised vehicle on the run's track, for any vehicle.

``railmj run --method frequency`` evaluates a run through the FRF of the linearised
vehicle (:mod:`railmj.analysis.linear`): every track component that the track carries
(alignment, vertical profile, cross-level) goes through its FRF with the wheelsets'
geometric delays, and

* for a track with a PSD, the RMS comes from the PSD over the track's band
  (``RMS² = sum over components of ∫ |H(ω = V Ω)|² S(Ω) dΩ``, components independent);
* for every grid track, the realisation itself is Fourier-transformed (the generated
  tracks are periodic by construction; a measured record is treated as one period),
  each harmonic goes through the FRF and the inverse transform gives every signal as a
  function of the front wheelset's position: the same summary as a time-domain run
  (:mod:`railmj.sim.metrics`), over the same metrics window.

Straight track only: a curve is refused with a clear error.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Mapping, Sequence

import numpy as np
import scipy.fft as sp_fft

from railmj.analysis.linear import COMPONENTS, VehicleStateSpace, linearise, vehicle_at
from railmj.core.errors import ParameterError, SimulationError, check_finite_tree
from railmj.core.keys import (
    LEAST_DAMPED_MODE,
    LEAST_DAMPING_RATIO,
    RMS_LATERAL_ACCEL,
    RMS_LATERAL_ACCEL_PSD,
    RMS_LATERAL_ACCEL_WD_PSD,
)
from railmj.sim.metrics import en12299, summarise
from railmj.sim.runconfig import RunConfig, resolve_config
from railmj.track import make_track

__all__ = ["frequency_run", "psd_rms", "realisation_response", "ride_evaluation"]


def _component_spectrum(track, channel: str):
    """``(X, L, n)``: the rfft of one channel over the track's period, or None when the
    track does not carry it (computed once per track object)."""
    cache = track.__dict__.setdefault("_railmj_spectra", {})
    if channel not in cache:
        cache[channel] = _spectrum_of(track, channel)
    return cache[channel]


def _spectrum_of(track, channel: str):
    s, x = track.realisation(channel)
    if not np.any(x):
        return None
    ds = float(s[1] - s[0])
    if not np.allclose(np.diff(s), ds, rtol=1e-6):
        raise ParameterError("the frequency method needs a track on a uniform grid")
    harm = getattr(track, "harmonics", {}).get(channel)
    if harm is not None and float(s[0]) == 0.0:
        # generated tracks: the harmonics on the Fourier lattice of the track length are
        # the spectrum itself (no FFT of the grid needed)
        L = float(harm.length)
        n = int(round(L / ds))
        X = np.zeros(int(harm.index.max()) + 1, dtype=complex)
        X[harm.index] = 0.5 * n * harm.amplitude * np.exp(1j * harm.phase)
    else:
        n = s.size - 1 if np.isclose(x[0], x[-1]) and s.size % 2 == 1 else s.size
        L = n * ds
        X = np.fft.rfft(x[:n])
    return X, L, n


def _response_plan(track, points_per_wavelength: int):
    """``(s0, L, n_out, {component: (harmonic numbers, amplitudes / n)})`` of a track's
    realisation (None if it is flat), computed once per track object."""
    cache = track.__dict__.setdefault("_railmj_plans", {})
    if points_per_wavelength in cache:
        return cache[points_per_wavelength]
    parts = {c: _component_spectrum(track, c) for c in COMPONENTS}
    parts = {c: p for c, p in parts.items() if p is not None}
    s0 = float(track.realisation("lateral")[0][0])
    if not parts:
        cache[points_per_wavelength] = None
        return None
    Ls = {round(p[1], 6) for p in parts.values()}
    if len(Ls) != 1:
        raise ParameterError(f"the track's channels have different periods {sorted(Ls)} m")
    L = next(iter(parts.values()))[1]
    kmax = 1
    spectra = {}
    for c, (X, _, n) in parts.items():
        k = np.arange(X.size)
        keep = (k > 0) & (np.abs(X) > 1e-9 * np.abs(X).max(initial=0.0))
        if getattr(track, "band", None):  # generated tracks carry nothing outside their band
            lo, hi = track.band
            Om = 2 * np.pi * k / L
            keep &= (Om >= 2 * np.pi / hi * (1 - 1e-9)) & (Om <= 2 * np.pi / lo * (1 + 1e-9))
        if keep.any():
            kmax = max(kmax, int(k[keep].max()))
            spectra[c] = (k[keep], X[keep] / n)
    # output grid: far fewer points than the track's own grid
    n_out = sp_fft.next_fast_len(max(points_per_wavelength * kmax + 2, 64), real=True)
    cache[points_per_wavelength] = (s0, L, n_out, spectra)
    return cache[points_per_wavelength]


def realisation_response(
    lin: VehicleStateSpace,
    track,
    outputs: Sequence[str],
    weighting: Mapping | None = None,
    points_per_wavelength: int = 8,
) -> tuple[np.ndarray, np.ndarray]:
    """Steady-state outputs along a grid track's realisation.

    Returns ``(s, Y)``: positions of the front wheelset [m] (n,) and the outputs
    (n, nout), sampled ``points_per_wavelength`` times per shortest wavelength in the
    band (8 by default: products such as Tγ need more than Nyquist's 2; a mean square
    over a long window needs 4). ``weighting`` maps output names to an EN 12299
    weighting (``"Wd"``, ``"Wb"``) applied to their spectra.
    """
    prep = _response_plan(track, points_per_wavelength)
    if prep is None:
        s, _ = track.realisation("lateral")
        return s, np.zeros((s.size, len(outputs)))
    s0, L, n_out, spectra = prep
    Z = np.zeros((len(outputs), n_out // 2 + 1), dtype=complex)
    for c, (kk, Xn) in spectra.items():
        f = lin.speed * (2 * np.pi * kk / L) / (2 * np.pi)
        H = lin.frf(f, outputs, component=c)
        if weighting:
            for j, o in enumerate(outputs):
                if o in weighting:
                    H[:, j] = H[:, j] * en12299(f, weighting[o])
        Z[:, kk] += (Xn[:, None] * H).T * n_out
    out = sp_fft.irfft(Z, n_out, axis=1).T
    return _output_grid(s0, L, n_out), out


@functools.lru_cache(maxsize=8)
def _output_grid(s0: float, L: float, n_out: int) -> np.ndarray:
    s = s0 + np.arange(n_out) * (L / n_out)
    s.flags.writeable = False
    return s


def psd_rms(
    lin: VehicleStateSpace,
    track,
    output: str,
    weighting: str | None = None,
    npts: int = 2000,
) -> float:
    """RMS of ``output`` for a track given by its one-sided PSDs (band of the track).

    ``RMS² = sum_c ∫ |H_c(ω)|² S_c(Ω) dΩ`` with ω = V Ω over the track's band, the
    components independent, integrated on a log-spaced grid (trapezoid, ``npts``).
    """
    if not getattr(track, "has_psd", False):
        raise ParameterError(f"track kind {track.kind!r} has no PSD; use its realisation")
    lo, hi = track.band or (1.0, 100.0)
    Om = np.geomspace(2 * np.pi / hi, 2 * np.pi / lo, npts)
    f = lin.speed * Om / (2 * np.pi)
    total = 0.0
    for c in COMPONENTS:
        S = track.psd(c, Om)
        if not np.any(S):
            continue
        H = lin.frf(f, [output], component=c)[:, 0]
        if weighting:
            H = H * en12299(f, weighting)
        total += float(np.trapezoid(np.abs(H) ** 2 * S, Om))
    return float(np.sqrt(total))


def _check_straight(track) -> None:
    from railmj.track import SpectralTrack

    if isinstance(track, SpectralTrack):
        return
    lo, hi = track.s_range or (0.0, 1000.0)
    samp = track.sample(np.linspace(lo, hi, 2001))
    if np.any(samp.curvature) or np.any(samp.cant):
        raise ParameterError(
            "--method frequency handles straight track with irregularities; this track has "
            "curvature: use --method time"
        )


def _prepare(config, outputs=None):
    """Resolve, linearise (only ``outputs``, or all), check stability and the track:
    ``(cfg, veh, lin, weak, track, window positions)``."""
    cfg = resolve_config(config)
    sim = cfg.simulation
    V = cfg.speed
    veh = vehicle_at(cfg.vehicle, V, data_dir=cfg.data_dir)
    names = None if outputs is None else list(outputs(veh))
    lin = linearise(veh, outputs=names)
    weak = lin.least_damped()
    if weak.damping_ratio <= 0:
        exc = SimulationError(
            f"the vehicle is unstable at {V} m/s: least damping ratio {weak.damping_ratio:.4f} "
            f"({weak.label}, {weak.frequency:.3f} Hz); a ride RMS would be meaningless"
        )
        exc.damping_ratio = weak.damping_ratio  # an optimiser ranks unstable candidates by it
        raise exc
    track = make_track(cfg.track)
    _check_straight(track)
    stations = [ws.body.station for ws in veh.wheelsets]
    x_front = max(stations)
    all_st = [b.station for b in veh.bodies.values()]
    s0 = -min(all_st) if sim["start"] == "auto" else float(sim["start"])
    t_end = float(sim["duration"])
    win = sim["metrics_window"] or [sim["settle"], t_end]
    sf0 = s0 + x_front
    s_hi = sf0 + V * t_end
    lo, hi = getattr(track, "s_range", None) or (-np.inf, np.inf)
    if s_hi > hi + 1e-9 or s0 + min(stations) < lo - 1e-9:
        raise ParameterError(
            f"the run needs the track up to s = {s_hi:.1f} m, but the track covers "
            f"{lo:.1f} .. {hi:.1f} m: shorten simulation.duration or lengthen track.length"
        )
    span = (sf0 + V * win[0], sf0 + V * win[1])
    return cfg, veh, lin, weak, track, span, [float(win[0]), float(win[1])]


def _window_mask(s_grid, span, win) -> slice:
    """The samples of the (ascending) grid with ``span[0] <= s <= span[1]``, as a slice."""
    a, b = np.searchsorted(s_grid, span[0], "left"), np.searchsorted(s_grid, span[1], "right")
    if b - a < 10:
        raise ParameterError(f"the metrics window {win} s covers too little of the track")
    return slice(int(a), int(b))


def ride_evaluation(config: Mapping | RunConfig) -> dict:
    """What an optimiser needs of one candidate, and nothing more: the ride measure
    (``rms_lateral_accel``, body-fixed lateral acceleration averaged over the vehicle's
    ride points, over the run's window on the track's realisation) and the least
    damping ratio.

    Only the ride points' outputs are built and transformed; the compiled vehicle is
    reused and updated in place (:func:`railmj.analysis.linear.vehicle_at`); one
    eigendecomposition serves the stability check and the modal FRF. Raises
    :class:`~railmj.core.errors.SimulationError` for an unstable vehicle.
    """
    cfg, veh, lin, weak, track, span, win = _prepare(
        config, lambda v: [f"a_y@{p}" for p in v.ride_points]
    )
    names = lin.output_names
    s_grid, series = realisation_response(lin, track, names)
    mask = _window_mask(s_grid, span, win)
    rms = np.sqrt(np.mean(series[mask] ** 2, axis=0))
    check_finite_tree(rms, "the frequency-domain ride")
    return {
        RMS_LATERAL_ACCEL: float(np.mean(rms)),
        "points": {n.split("@", 1)[1]: float(r) for n, r in zip(names, rms, strict=True)},
        LEAST_DAMPING_RATIO: weak.damping_ratio,
        LEAST_DAMPED_MODE: weak.label,
        "modal": lin.modal,
        "speed": cfg.speed,
    }


def frequency_run(config: Mapping | RunConfig, psd: bool = True) -> dict:
    """``railmj run --method frequency``: the linear ride on the run's track, with the
    same summary keys as a time-domain run (see the module docstring); with ``psd`` also
    the PSD-based ride RMS for tracks that have a PSD."""
    t0 = time.perf_counter()
    cfg, veh, lin, weak, track, span, win = _prepare(config)
    V = cfg.speed
    names = [o for o in lin.output_names if "@" in o]
    s_grid, series = realisation_response(lin, track, names)
    mask = _window_mask(s_grid, span, win)
    signals = {o: series[mask, j] for j, o in enumerate(names)}
    static_q = veh.static_wheel_loads().ravel()
    for j, w in enumerate(veh.wheel_names):
        signals[f"Q@{w}"] = signals[f"Q@{w}"] + static_q[j]
        signals[f"tgamma@{w}"] = np.abs(signals[f"Fx@{w}"] * signals[f"xi_x@{w}"]) + np.abs(
            signals[f"Fy@{w}"] * signals[f"xi_y@{w}"]
        )
    dt = float(s_grid[1] - s_grid[0]) / V
    info = {
        "speed": V,
        "duration": float(cfg.simulation["duration"]),
        "metrics_window": win,
        "steps": 0,
        "timestep": dt,
        "integrator": "linear frequency domain",
        "wall_time": 0.0,
        "real_time_factor": None,
        "track": cfg.track.get("kind"),
        LEAST_DAMPING_RATIO: weak.damping_ratio,
        LEAST_DAMPED_MODE: weak.label,
        "modal": lin.modal,
    }
    out = summarise(signals, vehicle=veh, dt=dt, info=info)
    if psd and getattr(track, "has_psd", False):
        ride = veh.ride_points
        out[RMS_LATERAL_ACCEL_PSD] = float(np.mean([psd_rms(lin, track, f"a_y@{p}") for p in ride]))
        out[RMS_LATERAL_ACCEL_WD_PSD] = float(
            np.mean([psd_rms(lin, track, f"a_y@{p}", "Wd") for p in ride])
        )
    out["wall_time"] = time.perf_counter() - t0
    check_finite_tree(out, "the frequency-domain run")
    return out
